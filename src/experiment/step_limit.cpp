#include "experiment/step_limit.hpp"

#include <cmath>
#include <random>

#include "experiment/scene.hpp"
#include "measure/energy.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"
#include "solve/system.hpp"

namespace ddem {
namespace {

// Random velocities of a small amplitude (1e-9 of the mean radius per characteristic time), so
// finite kinematics stay in their linear regime.
void perturb(System& s, std::uint64_t seed, double dt_cr) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  double rbar = 0;
  for (const double r : s.r) rbar += r;
  rbar /= static_cast<double>(s.n_particles());
  const double v = 1e-9 * rbar / dt_cr;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (s.inv_mass[i] == 0) continue;
    s.vx[i] = v * u(gen);
    s.vy[i] = v * u(gen);
    if (s.has_rotation()) s.omega[i] = v / s.r[i] * u(gen);
  }
}

double total_energy(const System& s) { return energies(s).total(); }

}  // namespace

bool stable_at(const Sample& sample, const Material& material, double dt_cr, double factor,
               const StepLimitOptions& options) {
  System s(sample, material);
  perturb(s, options.seed, dt_cr);
  auto stepper = make_stepper(s, StepperOptions{factor * dt_cr, 0, {}});
  const double e0 = total_energy(s);
  constexpr int kChunk = 50;
  for (int n = 0; n < options.steps; n += kChunk) {
    stepper->advance(kChunk);
    const double e = total_energy(s);
    if (!std::isfinite(e) || e > kUnstableGrowth * e0) return false;
  }
  return true;
}

StepLimit measure_step_limit(const Sample& sample, const Material& material,
                             const StepLimitOptions& options) {
  StepLimit out;
  {
    const System s(sample, material);
    const CriticalStep critical = critical_time_step(s);
    require_stable_step(critical, material);  // ddem refuses such a scene: classified as rejected
    out.dt_cr = critical.dt_cr;
  }
  out.stable_at_default = stable_at(sample, material, out.dt_cr, options.default_safety, options);
  out.stable_just_below = stable_at(sample, material, out.dt_cr, kJustBelow, options);
  double lo = options.lo, hi = options.hi;
  out.runs = 2;
  if (stable_at(sample, material, out.dt_cr, hi, options)) {
    out.capped = true;
    out.measured_over_reported = hi;
    out.runs += 1;
    return out;
  }
  if (!stable_at(sample, material, out.dt_cr, lo, options)) {
    out.unstable_below = true;
    out.measured_over_reported = 0;
    out.runs += 2;
    return out;
  }
  out.runs += 2;
  while (hi / lo - 1 > options.rel) {
    const double mid = std::sqrt(lo * hi);
    (stable_at(sample, material, out.dt_cr, mid, options) ? lo : hi) = mid;
    ++out.runs;
  }
  out.measured_over_reported = std::sqrt(lo * hi);
  return out;
}

}  // namespace ddem
