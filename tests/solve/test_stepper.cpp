// Dispatch: what a scene needs picks one compiled kernel (design.md §7).
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "experiment/initial_fields.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
// A straight chain along x, periodic in x: a longitudinal pulse never shears a bond.
Sample chain(int n, double r) {
  Sample s;
  s.box = Box{0, 2 * r * n, -r, r, true, false};
  for (int k = 0; k < n; ++k) {
    s.x.push_back(r + 2 * r * k);
    s.y.push_back(0);
    s.r.push_back(r);
  }
  for (int k = 0; k + 1 < n; ++k) s.bonds.push_back(Bond{k, k + 1, 0, 0, 2 * r});
  s.bonds.push_back(Bond{0, n - 1, -1, 0, 2 * r});
  return s;
}
}  // namespace

TEST_CASE("kt = 0 and kt > 0 take different kernels and agree where they must") {
  const double r = 1e-4;
  Material m;
  m.kn = 1e10;
  m.rho_p = 2000;
  System plain(chain(200, r), m);
  m.kt = 0.5 * m.kn;
  System rotating(chain(200, r), m);
  REQUIRE_FALSE(plain.has_rotation());
  REQUIRE(rotating.has_rotation());
  REQUIRE(plain.bytes_per_particle() < rotating.bytes_per_particle());

  const CosinePulse pulse{Axis::x, 1e-3 * r, 60 * r, 0.0};
  apply_initial_fields(plain, {pulse}, {});
  apply_initial_fields(rotating, {pulse}, {});
  const double dt = 0.8 * critical_time_step(plain).dt_cr;
  auto a = make_stepper(plain, StepperOptions{dt, 0, {}});
  auto b = make_stepper(rotating, StepperOptions{dt, 0, {}});
  REQUIRE(a->kernel() == "translation");
  REQUIRE(b->kernel() == "translation+rotation");
  a->advance(3000);
  b->advance(3000);
  // Along the chain t = (0, +-1) and every rotation stays exactly 0, so the tangential terms
  // are exact zeros and the translational trajectories must be identical to the last bit.
  REQUIRE(plain.x == rotating.x);
  REQUIRE(plain.y == rotating.y);
  REQUIRE(plain.vx == rotating.vx);
  // ... and the pulse did travel.
  double moved = 0;
  for (std::size_t i = 0; i < plain.n_particles(); ++i)
    moved = std::max(moved, std::abs(plain.x[i] - plain.x0[i]));
  REQUIRE(moved > 1e-4 * r);
}

TEST_CASE("requested features must cover what the system needs") {
  Material m;
  m.kn = 1e10;
  m.kt = 1e9;
  m.rho_p = 2000;
  System s(chain(10, 1e-4), m);
  REQUIRE_THROWS_AS(make_stepper(s, StepperOptions{1e-9, 0, {}}, Features{false, false}),
                    std::logic_error);
  REQUIRE(make_stepper(s, StepperOptions{1e-9, 0.5, {}})->kernel() ==
          "translation+rotation+local_damping");
}
