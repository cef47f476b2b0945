// Critical time step of a periodic hexagonal packing (design.md §2, derived):
//   omega_max^2 m / kn = max(6 + 2 kt/kn, 24 kt/kn),
// and the step it gives is sharp: 0.98 dt_cr stays bounded, 1.05 dt_cr blows up.
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/initial_fields.hpp"
#include "measure/energy.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
Sample hex_cell() { return test::hex_cell(12); }
Material material(double a) { return test::dem_material(a); }
// Largest total energy / initial energy over `steps` steps at dt = factor * dt_cr, from a
// random initial velocity field that excites every mode.
double energy_growth(double a, double factor, int steps) {
  System s(hex_cell(), material(a));
  const CriticalStep cs = critical_time_step(s);
  const double v0 = 1e-6 * s.r[0] * cs.omega_max;  // displacement scale 1e-6 r
  apply_initial_fields(s, {}, {RandomField{v0, 7}});
  if (s.has_rotation())
    for (std::size_t i = 0; i < s.n_particles(); ++i) s.omega[i] = v0 / s.r[0] * ((i % 3) - 1.0);
  auto stepper = make_stepper(s, StepperOptions{factor * cs.dt_cr, 0, {}});
  const double e0 = energies(s).total();
  double worst = 1;
  for (int k = 0; k < steps; ++k) {
    stepper->advance(1);
    const double e = energies(s).total();
    if (!std::isfinite(e)) return INFINITY;
    worst = std::max(worst, e / e0);
    if (worst > 1e12) break;  // blown up
  }
  return worst;
}
}  // namespace

TEST_CASE("critical time step of a periodic hexagonal packing") {
  for (const double a : {0.0, 0.25, 0.5, 1.0}) {
    System s(hex_cell(), material(a));
    const CriticalStep cs = critical_time_step(s);
    const double expected = std::max(6 + 2 * a, 24 * a);
    const double got = cs.omega_max * cs.omega_max * s.mass[0] / s.kn;
    INFO("kt/kn = " << a << ": method " << cs.method << ", " << cs.iterations << " iterations");
    REQUIRE(cs.method == "lanczos");
    // Lanczos returns the largest Ritz value plus its residual (< 1e-7 of it): never below the
    // closed form (so dt_cr is never above the limit), and above it by at most the residual.
    REQUIRE(got >= expected * (1 - 1e-12));
    REQUIRE(got <= expected * (1 + 2e-7));
    // Gershgorin's bound holds and is not absurdly loose.
    const double bound = cs.omega_bound * cs.omega_bound * s.mass[0] / s.kn;
    REQUIRE(bound >= expected * (1 - 1e-12));
    REQUIRE(bound <= 4 * expected);
  }
}

TEST_CASE("a run at 0.98 dt_cr stays bounded, one at 1.05 dt_cr blows up", "[slow]") {
  for (const double a : {0.0, 0.5, 1.0}) {
    INFO("kt/kn = " << a);
    // Bounded: below its stability limit the leapfrog conserves a shadow energy, and the
    // full-step energy of a mode stays within 1 / (1 - (omega dt / 2)^2) <= 1 / (1 - 0.98^2) ~ 25
    // of it; allow 100.
    REQUIRE(energy_growth(a, 0.98, 4000) < 100);
    // Above the limit the top mode grows by |lambda| ~ 1.9 per step (omega dt = 2.1), its energy
    // by ~3.5 per step: 1e12 is passed within a few hundred of the 4000 steps.
    REQUIRE(energy_growth(a, 1.05, 4000) > 1e12);
  }
}

TEST_CASE("local damping lowers the critical step to dt_cr / sqrt(1 + alpha)") {
  // Cundall damping scales a decelerating force by (1 + alpha): the top mode then sees a
  // stiffness (1 + alpha) kn part of each cycle.
  for (const double a : {0.0, 0.5}) {
    auto run = [&](double dt_over_undamped) -> double {
      System s(hex_cell(), material(a));
      apply_initial_fields(s, {RandomField{1e-7 * s.r[0], 3}}, {});
      const double dt = dt_over_undamped * critical_time_step(s).dt_cr;
      auto stepper = make_stepper(s, StepperOptions{dt, 0.8, {}});
      stepper->advance(3000);
      double worst = 0;
      for (std::size_t i = 0; i < s.n_particles(); ++i) {
        const double u = std::abs(s.x[i] - s.x0[i]) / s.r[0];
        if (!std::isfinite(u)) return INFINITY;
        worst = std::max(worst, u);
      }
      return worst;
    };
    System s(hex_cell(), material(a));
    CriticalStepOptions o;
    o.local_damping = 0.8;
    const double ratio = critical_time_step(s, o).dt_cr / critical_time_step(s).dt_cr;
    REQUIRE_CLOSE(ratio, 1 / std::sqrt(1.8), 1e-12);
    INFO("kt/kn = " << a);
    // Damped and below its limit: the 1e-7 r start decays.
    REQUIRE(run(0.95 * ratio) < 1e-6);
    // At 0.8 of the undamped step (above 1/sqrt(1.8) = 0.745) the damped run diverges: the
    // 1e-7 r start grows by more than four orders within the 3000 steps.
    REQUIRE(run(0.8) > 1e-3);
  }
}
