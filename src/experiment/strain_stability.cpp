#include "experiment/strain_stability.hpp"

#include <algorithm>
#include <cmath>

#include "experiment/scene.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

namespace ddem {

double lagged_critical_kn_over_ep(double a, double nu, Plane plane) {
  const double bulk = plane == Plane::plane_stress ? 1 - nu : (1 + nu) * (1 - 2 * nu);
  const double shear = (1 + a) * (1 + nu) / 2;
  return M_PI / (6 * std::max(bulk, shear));
}

double strain_growth(const StrainStabilityCase& c, double kn_over_ep) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = c.cells;
  p.ny = c.cells;
  Material m;
  m.model = Model::ddem;
  m.kn = 1e10;
  m.kt = c.kt_over_kn * m.kn;
  m.rho_p = 2000;
  m.ep = m.kn / kn_over_ep;
  m.nu_p = c.nu_p;
  m.plane = c.plane;
  m.strain_scheme = c.scheme;
  System s(make_hex_lattice(p), m);
  CriticalStepOptions dem_step;
  dem_step.coupled = false;  // dt_factor is relative to DEM's step (strain_stability.hpp)
  const CriticalStep dem = critical_time_step(s, dem_step);
  require_stable_step(dem, m);
  const double dt = scaled_step(c.dt_factor, dem.dt_cr, "/stability/dt_factor");
  auto stepper = make_stepper(s, StepperOptions{dt, 0, {}});
  const double e0 = 1e-6;
  for (std::size_t k = 0; k < s.strain.size(); ++k) s.strain[k] += e0 * std::sin(1.0 + 7.0 * k);
  double worst = 0;
  for (int n = 0; n < c.steps; ++n) {
    stepper->advance(1);
    for (const double e : s.strain) {
      if (!std::isfinite(e)) return INFINITY;
      worst = std::max(worst, std::abs(e) / e0);
    }
    if (worst > 1e6) break;  // far beyond any bounded response
  }
  return worst;
}

StabilityLimit largest_stable_kn_over_ep(const StrainStabilityCase& c, double lo, double hi,
                                         double rel) {
  StabilityLimit out;
  auto stable = [&](double k) {
    ++out.runs;
    return strain_growth(c, k) < kStableGrowth;
  };
  if (stable(hi)) {
    out.largest_stable = hi;
    out.capped = true;
    return out;
  }
  if (!stable(lo)) return out;  // unstable everywhere searched: 0
  while (hi / lo > 1 + rel) {
    const double mid = std::sqrt(lo * hi);
    (stable(mid) ? lo : hi) = mid;
  }
  out.largest_stable = lo;
  return out;
}

}  // namespace ddem
