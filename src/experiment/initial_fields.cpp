#include "experiment/initial_fields.hpp"

#include <cmath>

#include "core/random.hpp"

namespace ddem {
namespace {
// Stateless hash of (seed, index, component) -> uniform [-1, 1): reproducible, order independent.
double hashed_unit(std::uint64_t seed, std::uint64_t index, std::uint64_t component) {
  return 2 * unit_interval(mix64(seed * 0x9E3779B97F4A7C15ull + index * 0xD1B54A32D192ED03ull +
                                 component + 1)) -
         1.0;
}

struct FieldVisitor {
  std::size_t i;
  double x, y;
  double& fx;
  double& fy;
  void operator()(const CosinePulse& p) const {
    const double s = x - p.x_start;
    if (s < 0 || s > 0.5 * p.wavelength) return;
    const double v = p.amplitude * (std::cos(2 * M_PI * s / p.wavelength) + 1);
    (p.component == Axis::x ? fx : fy) += v;
  }
  void operator()(const AffineField& a) const {
    const double dx = x - a.origin_x, dy = y - a.origin_y;
    fx += a.gradient.xx * dx + a.gradient.xy * dy;
    fy += a.gradient.yx * dx + a.gradient.yy * dy;
  }
  void operator()(const UniformField& u) const {
    fx += u.x;
    fy += u.y;
  }
  void operator()(const RandomField& r) const {
    fx += r.amplitude * hashed_unit(r.seed, i, 0);
    fy += r.amplitude * hashed_unit(r.seed, i, 1);
  }
};
}  // namespace

std::string_view to_string(Axis a) { return a == Axis::x ? "x" : "y"; }
std::optional<Axis> parse_axis(std::string_view s) {
  if (s == "x") return Axis::x;
  if (s == "y") return Axis::y;
  return std::nullopt;
}

void field_value(const Field& f, std::size_t i, double x, double y, double& fx, double& fy) {
  std::visit(FieldVisitor{i, x, y, fx, fy}, f);
}

void apply_initial_fields(System& s, const std::vector<Field>& displacement,
                          const std::vector<Field>& velocity) {
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (s.fixed[i]) continue;
    for (const auto& f : displacement) field_value(f, i, s.x0[i], s.y0[i], s.x[i], s.y[i]);
    for (const auto& f : velocity) field_value(f, i, s.x0[i], s.y0[i], s.vx[i], s.vy[i]);
  }
}

}  // namespace ddem
