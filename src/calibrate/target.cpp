#include "calibrate/target.hpp"

#include <cmath>

#include "core/format.hpp"

namespace ddem {

std::string_view to_string(ModelChoice m) {
  switch (m) {
    case ModelChoice::dem: return "dem";
    case ModelChoice::ddem: return "ddem";
    case ModelChoice::automatic: return "auto";
  }
  return "auto";
}

std::optional<ModelChoice> parse_model_choice(std::string_view s) {
  for (const ModelChoice m : {ModelChoice::dem, ModelChoice::ddem, ModelChoice::automatic})
    if (to_string(m) == s) return m;
  return std::nullopt;
}

std::vector<std::string> model_choice_names() { return {"dem", "ddem", "auto"}; }

double CalibrationTarget::rho() const {
  return bulk_density ? *bulk_density : *particle_density * (1 - porosity);
}

double CalibrationTarget::rho_p() const {
  return particle_density ? *particle_density : *bulk_density / (1 - porosity);
}

std::vector<Problem> check_target(const CalibrationTarget& t) {
  std::vector<Problem> p;
  auto positive = [&](const std::optional<TargetValue>& v, const char* name) {
    if (!v) return;
    if (!(v->value > 0)) p.push_back({std::string("/") + name, format_number(v->value), "must be > 0"});
    if (!(v->tolerance > 0))
      p.push_back({std::string("/") + name + "_tolerance", format_number(v->tolerance), "must be > 0"});
  };
  positive(t.E, "E");
  positive(t.c_l, "c_l");
  positive(t.c_s, "c_s");
  if (t.nu) {
    const double hi = t.plane == Plane::plane_strain ? 0.5 : 1.0;
    if (!(t.nu->value < hi) || !(t.nu->value > -1))
      p.push_back({"/nu", format_number(t.nu->value),
                   "must be in (-1, " + format_number(hi) + ") in the " + std::string(to_string(t.plane)) +
                       " reading"});
    if (!(t.nu->tolerance > 0)) p.push_back({"/nu_tolerance", format_number(t.nu->tolerance), "must be > 0"});
  }
  if (!t.E && !t.c_l && !t.c_s) p.push_back({"/", "", "missing E, c_l or c_s: one of them must set the scale kn"});
  if (t.bulk_density && t.particle_density)
    p.push_back({"/density", "", "give the bulk or the particle density, not both"});
  if (!t.bulk_density && !t.particle_density)
    p.push_back({"/density", "", "missing: give bulk (rho) or particle (rho_p), kg/m^3"});
  for (const auto* d : {&t.bulk_density, &t.particle_density})
    if (*d && !(**d > 0)) p.push_back({"/density", format_number(**d), "must be > 0"});
  if (!(t.porosity >= 0 && t.porosity < 1)) p.push_back({"/porosity", format_number(t.porosity), "must be in [0, 1)"});
  if (t.c_l && t.c_s && !(t.c_s->value < t.c_l->value))
    p.push_back({"/c_s", format_number(t.c_s->value),
                 "must be < c_l = " + format_number(t.c_l->value) + " (a stable isotropic solid)"});
  const std::pair<const KnownParameter*, const char*> known[] = {
      {&t.kt_over_kn, "kt_over_kn"}, {&t.kn_over_ep, "kn_over_ep"}, {&t.ep, "Ep"}, {&t.nu_p, "nu_p"}};
  for (const auto& [k, name] : known) {
    const std::string at = std::string("/known/") + name;
    if (k->fixed && (k->min || k->max)) p.push_back({at, "", "both fixed and bounded; give a value or min/max, not both"});
    if (k->min && k->max && *k->min > *k->max)
      p.push_back({at + "/min", format_number(*k->min), "must be <= max = " + format_number(*k->max)});
  }
  if (t.model == ModelChoice::dem)
    for (const auto& [k, name] : known)
      if (name != std::string("kt_over_kn") && !k->free() &&
          !(name == std::string("kn_over_ep") && k->fixed && *k->fixed == 0))
        p.push_back({std::string("/known/") + name, "", "applies to the ddem model only (model is dem)"});
  if (t.verification.n_particles < 10)
    p.push_back({"/verification/n_particles", std::to_string(t.verification.n_particles), "must be >= 10"});
  return p;
}

}  // namespace ddem
