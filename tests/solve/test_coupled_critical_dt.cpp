// DDEM critical step from the coupled system (solve/critical_dt.hpp): the condensed stiffness
// of the equilibrated scheme against a dense eigen solve, and for every scheme a run at the
// reported dt_cr that stays bounded; the seed strip that blew up at DEM's step with
// block_jacobi is bounded at the default safety; a lagged scheme above its kn/Ep limit has no
// stable step.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "approx.hpp"
#include "fixtures.hpp"
#include "measure/energy.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
Material dd_material(double a, double kn_over_ep, double nu_p, StrainScheme scheme) {
  return test::ddem_material(a, kn_over_ep, nu_p, Plane::plane_strain, scheme);
}

// Largest growth of the kinetic energy over `steps` steps at dt from a small random kick,
// relative to its largest value in the first 100 steps.
double growth(System s, double dt, int steps) {
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (!(s.inv_mass[i] > 0)) continue;
    s.vx[i] = 1e-6 * std::sin(1.0 + 2.3 * static_cast<double>(i));
    s.vy[i] = 1e-6 * std::cos(0.4 + 4.1 * static_cast<double>(i));
  }
  auto stepper = make_stepper(s, StepperOptions{dt});
  double first = 0, top = 0;
  for (int k = 0; k < steps; ++k) {
    stepper->advance(1);
    const double e = energies(s).kinetic;
    if (!std::isfinite(e)) return INFINITY;
    if (k < 100) first = std::max(first, e);
    top = std::max(top, e);
  }
  return top / first;
}
}  // namespace

TEST_CASE("equilibrated DDEM: condensed omega_max against a dense eigen solve, below DEM's") {
  for (const double a : {0.0, 0.5}) {
    System s(test::small_random(3, 60), dd_material(a, 5.0, 0.3, StrainScheme::equilibrated));
    const CriticalStep cs = critical_time_step(s);
    const int per = s.has_rotation() ? 3 : 2;
    const auto nq = static_cast<int>(per * s.n_particles()), ne = static_cast<int>(3 * s.n_particles());
    // Dense Hessian of W = U_bonds + sum A_i eps.C_p.eps / 2 from the linear operator.
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(nq + ne, nq + ne);
    std::vector<double> f, tau;
    for (int c = 0; c < nq + ne; ++c) {
      std::vector<double> q(static_cast<std::size_t>(nq), 0.0), e(static_cast<std::size_t>(ne), 0.0);
      if (c < nq) q[static_cast<std::size_t>(c)] = 1; else e[static_cast<std::size_t>(c - nq)] = 1;
      linear_forces(s, q, e, f, tau);
      for (int r = 0; r < nq; ++r) w(r, c) = -f[static_cast<std::size_t>(r)];
      for (int r = 0; r < ne; ++r) w(nq + r, c) = -tau[static_cast<std::size_t>(r)];
    }
    REQUIRE((w - w.transpose()).norm() <= 1e-9 * w.norm());  // a Hessian: symmetric
    const Mat3 cp = test::inverse(s.compliance);
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      for (int u = 0; u < 3; ++u)
        for (int v = 0; v < 3; ++v)
          w(nq + static_cast<int>(3 * i) + u, nq + static_cast<int>(3 * i) + v) +=
              s.particle_area(i) * cp[static_cast<std::size_t>(3 * u + v)];
    const Eigen::MatrixXd kxx = w.topLeftCorner(nq, nq), kxe = w.topRightCorner(nq, ne),
                          kee = w.bottomRightCorner(ne, ne);
    const Eigen::MatrixXd kstar = kxx - kxe * kee.ldlt().solve(kxe.transpose());
    Eigen::VectorXd ism(nq);
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      ism[per * static_cast<int>(i)] = ism[per * static_cast<int>(i) + 1] = std::sqrt(s.inv_mass[i]);
      if (per == 3) ism[3 * static_cast<int>(i) + 2] = std::sqrt(s.inv_inertia[i]);
    }
    const auto scale = [&](const Eigen::MatrixXd& k) {
      return Eigen::MatrixXd(ism.asDiagonal() * k * ism.asDiagonal());
    };
    const double lam_star = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scale(kstar)).eigenvalues().maxCoeff();
    const double lam_dem = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scale(kxx)).eigenvalues().maxCoeff();
    INFO("kt/kn " << a << ": omega* " << cs.omega_condensed << " dense " << std::sqrt(lam_star)
                  << ", DEM " << cs.omega_max << " dense " << std::sqrt(lam_dem));
    // Lanczos: the largest Ritz value plus its residual (below the tolerance times lambda), so
    // omega* lies at or above the dense value, by at most half the tolerance in relative terms.
    REQUIRE(cs.omega_condensed >= std::sqrt(lam_star) * (1 - 1e-12));
    REQUIRE(cs.omega_condensed <= std::sqrt(lam_star * (1 + CriticalStepOptions{}.tolerance)));
    REQUIRE(lam_star <= lam_dem * (1 + 1e-12));  // the Schur complement is below DEM's K
    REQUIRE(cs.dt_cr == cs.dt_cr_dem);           // DEM's step stands for equilibrated
    REQUIRE(cs.dt_cr <= 2 / std::sqrt(lam_star));
    // Stopped before it converges, the estimate still errs upward: the probable bound (as
    // DEM's), at most DEM's omega_max of the same options.
    for (const int iterations : {3, 6, 12}) {
      CriticalStepOptions few;
      few.max_iterations = iterations;
      const CriticalStep early = critical_time_step(s, few);
      INFO(iterations << " iterations: omega* " << early.omega_condensed << ", DEM " << early.omega_max);
      CHECK(early.omega_condensed >= std::sqrt(lam_star) * (1 - 1e-12));
      CHECK(early.omega_condensed <= early.omega_max);
    }
  }
}

TEST_CASE("DDEM: every scheme bounded at its reported dt_cr on hex and random samples",
          "[slow]") {
  // 0.99 dt_cr, 4000 steps from a random kick: the kinetic energy stays within 50x its early
  // maximum (an undamped leapfrog near its limit amplifies the high modes' kinetic share by
  // 1 / (1 - (omega dt / 2)^2) ~ 25 at 0.99; an instability grows without bound).
  for (const auto scheme :
       {StrainScheme::equilibrated, StrainScheme::block_jacobi, StrainScheme::relaxed})
    for (const bool hex : {true, false})
      for (const double a : {0.0, 0.5}) {
        const Sample sample = hex ? test::hex_cell(8) : test::small_random(5, 100);
        System s(sample, dd_material(a, 5.0, 0.45, scheme));
        const CriticalStep cs = critical_time_step(s);
        const double g = growth(s, 0.99 * cs.dt_cr, 4000);
        INFO(to_string(scheme) << (hex ? " hex" : " random") << " kt/kn " << a << ": dt_cr "
                               << cs.dt_cr << " (" << cs.method << ", " << cs.dt_cr / cs.dt_cr_dem
                               << " of DEM's), growth " << g);
        REQUIRE(g < 50);
      }
}

TEST_CASE("seed strip, DDEM kt/kn 0, kn/Ep 5, nu_p 0.45, block_jacobi: bounded at 0.8 dt_cr",
          "[slow]") {
  // The case that blew up at step 560 at 0.8 of DEM's dt_cr (issue 11). The coupled dt_cr is
  // below DEM's (0.86 of it with block_jacobi's damping, 0.770 without: physics/ddem.hpp);
  // at 0.8 of it the run stays bounded over 3000 steps; at 0.95 of DEM's step the step map
  // grows (so the coupled step is needed, and the check can fail).
  System s(test::seed_sample(), dd_material(0.0, 5.0, 0.45, StrainScheme::block_jacobi));
  const CriticalStep cs = critical_time_step(s);
  WARN("seed strip block_jacobi: dt_cr " << cs.dt_cr << " = " << cs.probe_safety
                                         << " of DEM's " << cs.dt_cr_dem << " (" << cs.method
                                         << ", " << cs.probe_runs << " probes)");
  REQUIRE(cs.dt_cr < cs.dt_cr_dem);
  // The probes on two stepper threads (a scene's time.threads): the same probes, the same step.
  CriticalStepOptions two;
  two.threads = 2;
  const CriticalStep c2 = critical_time_step(s, two);
  REQUIRE(c2.probe_runs == cs.probe_runs);
  REQUIRE(c2.dt_cr == cs.dt_cr);
  REQUIRE(step_map_unstable(s, 0.95 * cs.dt_cr_dem, 8000));
  // The search's bracket (critical_dt.cpp): stable at dt_cr, unstable 1 % above it, and an
  // unstable probe's growth rate is positive (the search's secant reads it).
  REQUIRE_FALSE(step_map_unstable(s, cs.dt_cr, 8000));
  const StepMapProbe above = step_map_probe(s, 1.01 * (1 + 1e-9) * cs.dt_cr, 8000);
  REQUIRE(above.unstable);
  REQUIRE(above.rate > 0);
  REQUIRE(growth(s, 0.8 * cs.dt_cr, 3000) < 50);
  // The equilibrated scheme runs the same case at 0.8 of DEM's step.
  System e(test::seed_sample(), dd_material(0.0, 5.0, 0.45, StrainScheme::equilibrated));
  const CriticalStep ce = critical_time_step(e);
  REQUIRE(ce.dt_cr == ce.dt_cr_dem);
  REQUIRE(growth(e, 0.8 * ce.dt_cr, 3000) < 50);
}

TEST_CASE("a lagged scheme above its kn/Ep limit: no stable time step, below it, one") {
  // The plain lagged update diverges at any step once kn/Ep exceeds its limit (~0.5 at kt/kn 0:
  // results/stability/ddem-coupling; between 0.8 and 1 on this hex cell at nu_p 0.3): every
  // probe down to 1/64 of DEM's step grows, and callers refuse the system
  // (experiment/scene.hpp require_stable_step). Below the limit the same cell runs at 0.99 of
  // DEM's step. (The seed-strip test above exercises a limit inside the bisection.)
  System above(test::hex_cell(8), dd_material(0.0, 5.0, 0.3, StrainScheme::lagged));
  CriticalStepOptions with_progress;
  std::vector<std::string> lines;
  with_progress.progress = [&](const std::string& line) { lines.push_back(line); };
  const CriticalStep ca = critical_time_step(above, with_progress);
  INFO("kn/Ep 5: probe_safety " << ca.probe_safety << ", " << ca.probe_runs << " probes");
  REQUIRE_FALSE(ca.stable_step_exists);
  REQUIRE(ca.probe_safety == 1.0 / 64);
  // Progress: one line before every probe, the last at the smallest safety.
  REQUIRE(lines.size() == static_cast<std::size_t>(ca.probe_runs));
  CHECK(lines.front().find("step-map probe 1 (8000 steps at 0.99 of DEM's step)") != std::string::npos);
  CHECK(lines.back().find("at 0.015625 of DEM's step") != std::string::npos);
  REQUIRE(step_map_unstable(above, ca.dt_cr_dem / 64, 8000));
  System below(test::hex_cell(8), dd_material(0.0, 0.5, 0.3, StrainScheme::lagged));
  const CriticalStep cb = critical_time_step(below);
  REQUIRE(cb.stable_step_exists);
  REQUIRE(cb.probe_safety == 0.99);
  REQUIRE_FALSE(step_map_unstable(below, cb.dt_cr, 8000));
}

TEST_CASE("the lagged schemes' search: a 1 % bracket of the limit for any growth law") {
  // A synthetic probe: unstable above the limit L, its growth rate one of the shapes the search
  // may read (the square root and the line it is built for, a convex law, none, an overflow, a
  // NaN, one that falls as the step grows). The bracket must hold for every one: the safety
  // found is at or below L and within 1 % of it. Stable probes run all their steps, so their
  // number is the search's cost: with a root to follow (square root, line) at most 2, where
  // bisection of [1/64, 0.99] takes 4.7 on average and up to 9 over these limits; without
  // (no usable rate), at most 9 as by bisection.
  struct Law {
    const char* name;
    double (*rate)(double s, double limit);
    int most_stable;  ///< stable probes allowed
  };
  const Law laws[] = {
      {"square root", [](double s, double l) { return 0.5 * std::sqrt(s - l); }, 2},
      {"linear", [](double s, double l) { return 2 * (s - l); }, 2},
      {"convex", [](double s, double l) { return 3 * (s - l) * (s - l); }, 9},
      {"no rate", [](double, double) { return 0.0; }, 9},
      {"overflow", [](double, double) { return static_cast<double>(INFINITY); }, 9},
      {"nan", [](double, double) { return static_cast<double>(NAN); }, 9},
      {"falling", [](double s, double l) { return 1 / (s - l); }, 9},
  };
  for (const Law& law : laws) {
    int most = 0, most_probes = 0;
    for (double limit = 0.02; limit < 0.99; limit *= 1.013) {
      int probes = 0, stable = 0;
      const SafetySearch r = search_stable_safety([&](double s) {
        ++probes;
        const bool unstable = s > limit;
        stable += unstable ? 0 : 1;
        return StepMapProbe{unstable, unstable ? law.rate(s, limit) : 0.0};
      });
      INFO(law.name << ", limit " << limit << ": safety " << r.safety << ", " << probes
                    << " probes, " << stable << " stable");
      REQUIRE(r.stable_exists);
      REQUIRE(r.safety <= limit);
      REQUIRE(r.safety * 1.01 * (1 + 1e-12) >= limit);
      most = std::max(most, stable);
      most_probes = std::max(most_probes, probes);
    }
    INFO(law.name << ": at most " << most << " stable probes of " << most_probes);
    CHECK(most <= law.most_stable);
  }
  // Stable at 0.99: one probe. Unstable down to 1/64: no stable step.
  int probes = 0;
  SafetySearch r = search_stable_safety([&](double) { return ++probes, StepMapProbe{false, 0.0}; });
  REQUIRE(r.safety == 0.99);
  REQUIRE(probes == 1);
  r = search_stable_safety([&](double s) { return StepMapProbe{true, 2 * s}; });
  REQUIRE_FALSE(r.stable_exists);
  REQUIRE(r.safety == 1.0 / 64);
}
