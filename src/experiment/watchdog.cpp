#include "experiment/watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "measure/energy.hpp"

namespace ddem {
namespace {

std::string where(const System& s) {
  return "step " + std::to_string(s.step) + " (t = " + format_number(s.time) + " s)";
}

// The first non-finite entry of `v` (stride entries per particle), or false.
bool first_non_finite(const std::vector<double>& v, std::size_t stride, std::size_t& particle,
                      std::size_t& component) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) {
      particle = k / stride;
      component = k % stride;
      return true;
    }
  return false;
}

// What to change when the energy grows: a lagged strain scheme under finite kinematics has a
// finite-amplitude limit that no step below the linear dt_cr removes (results/stability/
// extreme-cases.csv, study ddem-strip-waves); otherwise the step or the input is at fault.
std::string remedy(const System& s) {
  if (s.has_strain() && !s.small_strain() && s.strain_scheme != StrainScheme::equilibrated)
    return "; the lagged strain schemes lose stability at finite amplitude where the coupling is "
           "stiff: use material.strain_scheme \"equilibrated\" (energy-conserving) or "
           "kinematics \"small_strain\"";
  return "; lower the step (time.safety or time.dt)";
}

}  // namespace

Watchdog::Watchdog(const System& s, bool driven, double dt_cr) : driven_(driven), dt_cr_(dt_cr) {
  if (driven_) return;
  initial_ = leapfrog_invariant(s);
  // A run that starts at rest stays at rest; allow the energy of a displacement of 1e-9 of the
  // mean radius on every bond (far above round-off, far below any signal).
  double rbar = 0;
  for (const double r : s.r) rbar += r;
  rbar /= static_cast<double>(std::max<std::size_t>(1, s.n_particles()));
  floor_ = 0.5 * s.kn * std::pow(1e-9 * rbar, 2) *
           static_cast<double>(std::max<std::size_t>(1, s.n_bonds()));
}

std::int64_t Watchdog::cadence(std::size_t n_particles) {
  return std::max<std::int64_t>(1, 10000000 / std::max<std::int64_t>(1, static_cast<std::int64_t>(n_particles)));
}

void Watchdog::check(const System& s) const {
  struct Field {
    const char* name;
    const std::vector<double>* values;
    std::size_t stride;
  };
  const Field fields[] = {{"x", &s.x, 1},         {"y", &s.y, 1},
                          {"vx", &s.vx, 1},       {"vy", &s.vy, 1},
                          {"theta", &s.theta, 1}, {"omega", &s.omega, 1},
                          {"strain", &s.strain, 3}};
  for (const Field& f : fields) {
    std::size_t i = 0, c = 0;
    if (first_non_finite(*f.values, f.stride, i, c))
      throw NumericalError(where(s) + ", particle " + std::to_string(i) + ": " + f.name +
                           (f.stride > 1 ? "[" + std::to_string(c) + "]" : "") + " = " +
                           format_number((*f.values)[i * f.stride + c]) +
                           ": the state is not finite (unstable); dt = " +
                           format_number(s.dt) + " s, dt_cr = " + format_number(dt_cr_) + " s");
  }
  if (driven_) return;
  const double now = leapfrog_invariant(s);
  const double bound = kEnergyGrowthBound * std::max(initial_, 0.0) + floor_;
  if (std::isfinite(now) && now <= bound) return;
  // Name the particle where the energy sits: the largest kinetic energy.
  std::size_t worst = 0;
  double worst_e = -1;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    const double e = s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    if (e > worst_e) {
      worst_e = e;
      worst = i;
    }
  }
  throw NumericalError(where(s) + ", particle " + std::to_string(worst) +
                       " (largest kinetic energy): leapfrog energy invariant = " +
                       format_number(now) + " J, above " + format_number(kEnergyGrowthBound) +
                       " x its initial " + format_number(initial_) +
                       " J: energy grows without a source (unstable); dt = " +
                       format_number(s.dt) + " s, dt_cr = " + format_number(dt_cr_) + " s" +
                       remedy(s));
}

}  // namespace ddem
