#include "physics/material.hpp"

#include <array>
#include <cmath>
#include <utility>

#include "core/format.hpp"

namespace ddem {
namespace {
constexpr std::array<std::pair<Model, std::string_view>, 2> kModels{{
    {Model::dem, "dem"}, {Model::ddem, "ddem"}}};
constexpr std::array<std::pair<Plane, std::string_view>, 2> kPlanes{{
    {Plane::plane_strain, "plane_strain"}, {Plane::plane_stress, "plane_stress"}}};
constexpr std::array<std::pair<Kinematics, std::string_view>, 2> kKinematics{{
    {Kinematics::finite, "finite"}, {Kinematics::small_strain, "small_strain"}}};
constexpr std::array<std::pair<StrainScheme, std::string_view>, 4> kSchemes{{
    {StrainScheme::block_jacobi, "block_jacobi"},
    {StrainScheme::relaxed, "relaxed"},
    {StrainScheme::lagged, "lagged"},
    {StrainScheme::equilibrated, "equilibrated"}}};
constexpr std::array<std::pair<ParticleArea, std::string_view>, 2> kAreas{{
    {ParticleArea::particle, "particle"}, {ParticleArea::porosity_scaled, "porosity_scaled"}}};

template <class E, std::size_t N>
std::string_view name_of(const std::array<std::pair<E, std::string_view>, N>& table, E e) {
  for (const auto& [v, n] : table)
    if (v == e) return n;
  return "?";
}
template <class E, std::size_t N>
std::optional<E> value_of(const std::array<std::pair<E, std::string_view>, N>& table,
                          std::string_view s) {
  for (const auto& [v, n] : table)
    if (n == s) return v;
  return std::nullopt;
}
template <class E, std::size_t N>
std::vector<std::string> names_of(const std::array<std::pair<E, std::string_view>, N>& table) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.emplace_back(entry.second);
  return out;
}
}  // namespace

std::vector<Problem> material_problems(const Material& m, bool dynamic) {
  std::vector<Problem> out;
  auto rule = [&](bool ok, const char* name, double v, const char* what) {
    if (!ok) out.push_back({std::string("material/") + name, format_number(v), what});
  };
  rule(m.kn > 0 && std::isfinite(m.kn), "kn", m.kn, "must be finite and > 0");
  rule(m.kt >= 0 && std::isfinite(m.kt), "kt", m.kt, "must be finite and >= 0");
  rule(m.thickness > 0 && std::isfinite(m.thickness), "thickness", m.thickness, "must be finite and > 0");
  if (dynamic) rule(m.rho_p > 0 && std::isfinite(m.rho_p), "rho_p", m.rho_p, "must be finite and > 0");
  if (m.model == Model::ddem) {
    rule(m.ep > 0 && std::isfinite(m.ep), "ep", m.ep, "the ddem particle modulus must be finite and > 0");
    rule(m.nu_p >= 0 && m.nu_p <= 0.5, "nu_p", m.nu_p, "must be in [0, 0.5]");
  }
  return out;
}

Material to_material(const MicroParameters& p, double kn, double rho_p, Material base) {
  Material& m = base;
  m.model = p.model();
  m.kn = kn;
  m.kt = p.kt_over_kn * kn;
  m.rho_p = rho_p;
  m.plane = p.plane;
  if (m.model == Model::ddem) {
    m.ep = kn / p.kn_over_ep;
    m.nu_p = p.nu_p;
    m.particle_area = p.particle_area;
  }
  return m;
}

MicroParameters micro_parameters(const Material& m) {
  MicroParameters p;
  p.kt_over_kn = m.kt / m.kn;
  p.plane = m.plane;
  if (m.model == Model::ddem) {
    p.kn_over_ep = m.kn / m.ep;
    p.nu_p = m.nu_p;
    p.particle_area = m.particle_area;
  }
  return p;
}

double Material::mass(double r) const { return rho_p * M_PI * r * r * thickness; }
double Material::inertia(double r) const { return 0.5 * mass(r) * r * r; }

std::string_view to_string(Model m) { return name_of(kModels, m); }
std::string_view to_string(Plane p) { return name_of(kPlanes, p); }
std::string_view to_string(Kinematics k) { return name_of(kKinematics, k); }
std::optional<Kinematics> parse_kinematics(std::string_view s) { return value_of(kKinematics, s); }
std::vector<std::string> kinematics_names() { return names_of(kKinematics); }
std::string_view to_string(StrainScheme s) { return name_of(kSchemes, s); }
std::string_view to_string(ParticleArea a) { return name_of(kAreas, a); }
std::optional<StrainScheme> parse_strain_scheme(std::string_view s) { return value_of(kSchemes, s); }
std::optional<ParticleArea> parse_particle_area(std::string_view s) { return value_of(kAreas, s); }
std::vector<std::string> strain_scheme_names() { return names_of(kSchemes); }
std::vector<std::string> particle_area_names() { return names_of(kAreas); }
std::optional<Model> parse_model(std::string_view s) { return value_of(kModels, s); }
std::optional<Plane> parse_plane(std::string_view s) { return value_of(kPlanes, s); }
std::vector<std::string> model_names() { return names_of(kModels); }
std::vector<std::string> plane_names() { return names_of(kPlanes); }

}  // namespace ddem
