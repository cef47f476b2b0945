// Two bonded discs: the normal and the tangential-rotational oscillations follow the exact
// discrete solution of the central-difference scheme, x_n = a cos(n theta) with
// sin(theta / 2) = omega dt / 2, not the continuous frequency omega.
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
Sample two_discs(double r1, double r2) {
  Sample s;
  s.box = Box{-1e-3, 1e-3, -1e-3, 1e-3, false, false};
  s.x = {0.0, r1 + r2};
  s.y = {0.0, 0.0};
  s.r = {r1, r2};
  s.bonds = {Bond{0, 1, 0, 0, r1 + r2}};
  return s;
}
Material material(double kt_over_kn) {
  Material m;
  m.kn = 1e10;
  m.kt = kt_over_kn * m.kn;
  m.rho_p = 2000;
  return m;
}
// Discrete angular increment per step of the leapfrog for a mode of frequency omega.
double discrete_theta(double omega, double dt) { return 2 * std::asin(0.5 * omega * dt); }
}  // namespace

TEST_CASE("two discs: normal oscillation follows the discrete central-difference solution") {
  const double r1 = 1.0e-4, r2 = 1.4e-4;
  System s(two_discs(r1, r2), material(0.0));
  const double mu = s.mass[0] * s.mass[1] / (s.mass[0] + s.mass[1]);
  const double omega = std::sqrt(s.kn / mu);
  const double dt = 0.5 * 2 / omega;
  const double theta = discrete_theta(omega, dt);
  // Stretch the bond by a: x1 -= a m2/(m1+m2), x2 += a m1/(m1+m2) keeps the centre of mass.
  const double a = 1e-3 * r1;
  const double w1 = s.mass[1] / (s.mass[0] + s.mass[1]), w2 = 1 - w1;
  s.x[0] -= a * w1;
  s.x[1] += a * w2;
  auto stepper = make_stepper(s, StepperOptions{dt, 0, {}});
  double worst = 0;
  for (int n = 1; n <= 20000; ++n) {
    stepper->advance(1);
    const double stretch = s.x[1] - s.x[0] - (r1 + r2);
    worst = std::max(worst, std::abs(stretch - a * std::cos(n * theta)));
  }
  // Along the bond line the normal law is exactly linear, so only round-off separates the run
  // from the closed form: ~1e-16 relative per step on positions of size r, over 2e4 steps,
  // relative to a = 1e-3 r -> about 2e4 * 1e-16 / 1e-3 = 2e-9; allow 1e-8.
  INFO("max deviation / a = " << worst / a);
  REQUIRE(worst / a < 1e-8);
  // The continuous frequency would be 4 % off at this dt: the check above could tell them apart.
  REQUIRE(std::abs(theta / dt - omega) / omega > 0.03);
}

TEST_CASE("two discs: tangential-rotational oscillation follows the discrete solution") {
  const double r1 = 1.0e-4, r2 = 1.4e-4;
  for (const double a_t : {0.3, 1.0}) {
    System s(two_discs(r1, r2), material(a_t));
    // Mode: K = kt g g^T with g over (v1, theta1, v2, theta2) = (-1, -a1, 1, -a2).
    const double a1 = contact_arm_i(r1, r2, r1 + r2), a2 = contact_arm_j(r1, r2, r1 + r2);
    const double g[4] = {-1, -a1, 1, -a2};
    const double minv[4] = {s.inv_mass[0], s.inv_inertia[0], s.inv_mass[1], s.inv_inertia[1]};
    double gmg = 0;
    for (int k = 0; k < 4; ++k) gmg += g[k] * minv[k] * g[k];
    const double omega = std::sqrt(s.kt * gmg);
    const double dt = 0.5 * 2 / omega;
    const double theta = discrete_theta(omega, dt);
    // Start on the mode shape q0 = eps M^{-1} g, so that u_t(n) = eps g^T M^{-1} g cos(n theta).
    const double eps = 1e-7 * r1 / gmg;
    s.y[0] += eps * minv[0] * g[0];
    s.theta[0] += eps * minv[1] * g[1];
    s.y[1] += eps * minv[2] * g[2];
    s.theta[1] += eps * minv[3] * g[3];
    s.cos_theta[0] = std::cos(s.theta[0]);
    s.sin_theta[0] = std::sin(s.theta[0]);
    s.cos_theta[1] = std::cos(s.theta[1]);
    s.sin_theta[1] = std::sin(s.theta[1]);
    auto stepper = make_stepper(s, StepperOptions{dt, 0, {}});
    REQUIRE(stepper->kernel() == "translation+rotation");
    const double ut0 = s.evaluate_bond(0).ut;
    double worst = 0;
    for (int n = 1; n <= 20000; ++n) {
      stepper->advance(1);
      worst = std::max(worst, std::abs(s.evaluate_bond(0).ut - ut0 * std::cos(n * theta)));
    }
    // Geometric nonlinearity enters at O(amplitude / r)^2 ~ 1e-14 relative; round-off over
    // 2e4 steps on positions of size r relative to u_t ~ 1e-7 r gives ~ 2e4 * 1e-16 / 1e-7 =
    // 2e-5 at most (random-walk accumulation is far smaller); allow 1e-5 of the amplitude.
    INFO("kt/kn = " << a_t << ", max deviation / u_t0 = " << worst / std::abs(ut0));
    REQUIRE(worst / std::abs(ut0) < 1e-5);
    REQUIRE(std::abs(theta / dt - omega) / omega > 0.03);
  }
}
