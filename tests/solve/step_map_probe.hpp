#pragma once
// An independent check of the lagged DDEM schemes' critical step (solve/critical_dt.hpp): the
// linearised (small-strain) copy of a system advanced by the stepper itself at dt from a seeded
// random state, renormalised every window of 200 steps (the map is linear). Unstable when the
// norm's window maximum grows by more than 5 % over the second half of the run (or by 1e6 at
// any time). The critical step derived its limit from the map's eigenvalues; this runs the map.
// (Before the limit was derived, a search over such probes set it: 8000 steps each, one to two
// stable ones per search, 17 to 35 s at 5e4 discs.)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/random.hpp"
#include "solve/stepper.hpp"
#include "solve/system.hpp"

namespace ddem::test {

inline bool step_map_grows(const System& system, double dt, int steps, std::uint64_t seed = 1) {
  const auto unit = [](std::uint64_t& st) { return unit_interval(splitmix64(st)) - 0.5; };

  System s = system;
  s.kinematics = Kinematics::small_strain;
  if (s.rest.size() != s.n_bonds()) {
    s.rest.resize(s.n_bonds());
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      double nx, ny;
      s.rest_direction(b, nx, ny);
      const double ri = s.r[static_cast<std::size_t>(s.bi[b])], rj = s.r[static_cast<std::size_t>(s.bj[b])];
      s.rest[b] = TangentialRest{nx, ny, contact_arm_i(ri, rj, s.r0[b]), contact_arm_j(ri, rj, s.r0[b])};
    }
  }
  s.set_cell(CellGradient{});
  s.step = 0;
  s.time = 0;
  // A seeded random state (the map is linear: the amplitude is arbitrary).
  std::uint64_t state = seed;
  double rmin = INFINITY;
  for (const double r : s.r) rmin = std::min(rmin, r);
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    const bool free = s.inv_mass[i] > 0;
    s.x[i] = s.x0[i] + (free ? 1e-6 * rmin * unit(state) : 0.0);
    s.y[i] = s.y0[i] + (free ? 1e-6 * rmin * unit(state) : 0.0);
    s.vx[i] = s.vy[i] = 0;
    if (s.has_rotation()) {
      s.theta[i] = free ? 1e-6 * unit(state) : 0.0;
      s.omega[i] = 0;
      s.cos_theta[i] = 1;
      s.sin_theta[i] = 0;
    }
  }
  std::fill(s.strain.begin(), s.strain.end(), 0.0);
  auto stepper = make_stepper(s, StepperOptions{dt});
  for (double& e : s.strain) e += 1e-6 * unit(state);
  // The state's norm: kinetic (mass-weighted velocities) plus strains.
  auto norm = [&]() {
    double v2 = 0, e2 = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      v2 += s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
      if (s.has_rotation() && s.inv_inertia[i] > 0) v2 += s.omega[i] * s.omega[i] / s.inv_inertia[i];
    }
    for (const double e : s.strain) e2 += e * e;
    return std::sqrt(v2) + std::sqrt(e2);
  };
  auto rescale = [&](double c) {
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      s.x[i] = s.x0[i] + c * (s.x[i] - s.x0[i]);
      s.y[i] = s.y0[i] + c * (s.y[i] - s.y0[i]);
      s.vx[i] *= c;
      s.vy[i] *= c;
      if (s.has_rotation()) {
        s.theta[i] *= c;
        s.omega[i] *= c;
        s.torque[i] *= c;
      }
    }
    for (double& e : s.strain) e *= c;
    for (double& t : s.tau) t *= c;
    for (double& f : s.f) f *= c;
  };
  const int window = 200;
  const int windows = std::max(4, steps / window);
  std::vector<double> log_max;
  double log_scale = 0;
  for (int w = 0; w < windows; ++w) {
    double top = 0;
    for (int k = 0; k < window; ++k) {
      stepper->advance(1);
      top = std::max(top, norm());
    }
    if (!std::isfinite(top)) return true;
    log_max.push_back(log_scale + std::log(top));
    if (log_max.back() - log_max.front() > std::log(1e6)) return true;  // plainly growing
    if (top > 0) {
      rescale(1 / top);
      log_scale += std::log(top);
    }
  }
  return log_max.back() - log_max[log_max.size() / 2] > std::log(1.05);
}

}  // namespace ddem::test
