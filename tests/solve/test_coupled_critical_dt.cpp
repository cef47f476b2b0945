// DDEM critical step from the coupled system (solve/critical_dt.hpp): the condensed stiffness
// of the equilibrated scheme against a dense eigen solve; the lagged schemes' period-doubling
// limit against the dense eigenvalues of their one-step map and against long runs of the
// stepper (tests/solve/step_map_probe.hpp); for every scheme a run at the reported dt_cr that
// stays bounded; the seed strip that blew up at DEM's step with block_jacobi is bounded at the
// default safety; a lagged scheme above its kn/Ep limit has no stable step, exactly where the
// hex lattice's closed form puts it.
#include <catch2/catch.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "approx.hpp"
#include "experiment/strain_stability.hpp"
#include "fixtures.hpp"
#include "measure/energy.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"
#include "step_map_probe.hpp"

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
    CriticalStepOptions condensed;
    condensed.condensed = true;
    const CriticalStep cs = critical_time_step(s, condensed);
    REQUIRE(critical_time_step(s).omega_condensed == 0);  // only on request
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
      CriticalStepOptions few = condensed;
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

namespace {
// Spectral radius of the lagged schemes' one-step map at dt, built densely from its definition
// (physics/ddem.hpp, the stepper's order): from (q_n, v_{n-1/2}, eps_n), the forces and stress
// sums of (q_n, eps_n) (linear_forces), eps_{n+1} = M (tau + X eps) + c eps, then the leapfrog.
// Independent of the period-doubling analysis, which only says where this radius passes 1.
// Velocities are carried as dt v and strains as r eps (lengths, like q): the rigid motions of
// the periodic cell make Jordan blocks at 1, whose computed eigenvalues move by ~sqrt(eps) of
// the map's scale, which this keeps at order 1. A held disc stays where it is (the stepper never
// moves it).
double map_spectral_radius(const System& s, double dt) {
  const int per = s.has_rotation() ? 3 : 2;
  const auto n = static_cast<int>(s.n_particles());
  const int nq = per * n, ne = 3 * n, dim = 2 * nq + ne;
  Eigen::MatrixXd a(dim, dim);
  std::vector<double> q(static_cast<std::size_t>(nq)), e(static_cast<std::size_t>(ne)), f, tau;
  for (int c = 0; c < dim; ++c) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(dim);
    z[c] = 1;
    for (int i = 0; i < nq; ++i) q[static_cast<std::size_t>(i)] = z[i];
    for (int k = 0; k < ne; ++k) e[static_cast<std::size_t>(k)] = z[2 * nq + k] / s.r[static_cast<std::size_t>(k / 3)];
    linear_forces(s, q, e, f, tau);
    std::vector<double> next = e;
    for (int i = 0; i < n; ++i)
      apply_strain_update(s.strain_updates[static_cast<std::size_t>(i)], s.strain_carry,
                          &tau[3 * static_cast<std::size_t>(i)], &next[3 * static_cast<std::size_t>(i)]);
    Eigen::VectorXd out(dim);
    for (int i = 0; i < nq; ++i) {
      const auto p = static_cast<std::size_t>(i / per);
      const double inv_m = per == 3 && i % 3 == 2 ? s.inv_inertia[p] : s.inv_mass[p];
      const double dv = z[nq + i] + dt * dt * f[static_cast<std::size_t>(i)] * inv_m;  // dt v
      out[nq + i] = inv_m > 0 ? dv : 0.0;  // a held particle stays where it is
      out[i] = inv_m > 0 ? z[i] + dv : z[i];
    }
    for (int k = 0; k < ne; ++k) out[2 * nq + k] = next[static_cast<std::size_t>(k)] * s.r[static_cast<std::size_t>(k / 3)];
    a.col(c) = out;
  }
  return Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues().cwiseAbs().maxCoeff();
}
}  // namespace

TEST_CASE("lagged DDEM schemes: dt_cr where the one-step map's spectral radius passes 1") {
  // Below dt_cr every eigenvalue of the map lies on or inside the unit circle (to 1e-6: the
  // rigid motions' Jordan blocks at 1 and the Lanczos estimate, which errs downward in dt by at
  // most 5e-6); 1 % above it one lies outside by far more (an eigenvalue leaves through -1 as
  // fast as the square root of the excess, or linearly). Random cells of 50 to 60 discs at stiff
  // couplings, where every scheme's limit lies below DEM's step (down to 0.55 of it), a hex
  // strip with held discs, and the plain lagged update below its kn/Ep limit.
  struct Case {
    const char* name;
    Sample sample;
    double a, kn_over_ep, nu_p;
    StrainScheme scheme;
    std::vector<std::int32_t> held;
  };
  const Case cases[] = {
      {"random", test::small_random(3, 60), 0.0, 5.0, 0.45, StrainScheme::block_jacobi, {}},
      {"random", test::small_random(3, 60), 0.5, 5.0, 0.45, StrainScheme::block_jacobi, {}},
      {"random", test::small_random(3, 60), 0.0, 5.0, 0.45, StrainScheme::relaxed, {}},
      {"random", test::small_random(3, 60), 0.5, 5.0, 0.45, StrainScheme::relaxed, {}},
      {"random", test::small_random(5, 50), 0.0, 1000.0, 0.49, StrainScheme::block_jacobi, {}},
      {"random", test::small_random(5, 50), 100.0, 1000.0, 0.49, StrainScheme::block_jacobi, {}},
      {"random", test::small_random(5, 50), 100.0, 1000.0, 0.3, StrainScheme::relaxed, {}},
      {"random", test::small_random(5, 50), 0.5, 5.0, 0.5, StrainScheme::block_jacobi, {}},  // S_p singular
      {"random", test::small_random(3, 60), 0.0, 0.3, 0.3, StrainScheme::lagged, {}},
      {"hex strip, 4 discs held", test::hex_strip(8, 6), 0.5, 5.0, 0.45, StrainScheme::block_jacobi, {0, 1, 2, 3}},
  };
  for (const Case& c : cases) {
    System s(c.sample, dd_material(c.a, c.kn_over_ep, c.nu_p, c.scheme));
    s.hold(c.held);
    const CriticalStep cs = critical_time_step(s);
    const double below = map_spectral_radius(s, cs.dt_cr * (1 - 1e-6));
    const double above = map_spectral_radius(s, cs.dt_cr * 1.01);
    INFO(c.name << ", " << to_string(c.scheme) << " kt/kn " << c.a << " kn/Ep " << c.kn_over_ep
                << " nu_p " << c.nu_p << ": dt_cr " << cs.dt_cr / cs.dt_cr_dem << " of DEM's ("
                << cs.method << "), spectral radius " << below << " below, " << above << " 1 % above");
    REQUIRE(cs.stable_step_exists);
    REQUIRE(cs.method == "lagged_lanczos");
    CHECK(below <= 1 + 1e-6);
    CHECK(above > 1 + 1e-3);
  }
}

TEST_CASE("seed strip, DDEM kt/kn 0, kn/Ep 5, nu_p 0.45, block_jacobi: bounded at 0.8 dt_cr",
          "[slow]") {
  // The case that blew up at step 560 at 0.8 of DEM's dt_cr (issue 11). The coupled dt_cr is
  // below DEM's (0.8657 of it with block_jacobi's damping, 0.770 without: physics/ddem.hpp);
  // the stepper's linearised map is stable at dt_cr over 8000 steps and grows 1 % above it and
  // at 0.95 of DEM's step; at 0.8 dt_cr a run stays bounded over 3000 steps.
  System s(test::seed_sample(), dd_material(0.0, 5.0, 0.45, StrainScheme::block_jacobi));
  const CriticalStep cs = critical_time_step(s);
  WARN("seed strip block_jacobi: dt_cr " << cs.dt_cr << " = " << cs.dt_cr / cs.dt_cr_dem
                                         << " of DEM's " << cs.dt_cr_dem << " (" << cs.method
                                         << ", " << cs.iterations << " iterations)");
  REQUIRE(cs.dt_cr < cs.dt_cr_dem);
  REQUIRE(test::step_map_grows(s, 0.95 * cs.dt_cr_dem, 8000));
  REQUIRE_FALSE(test::step_map_grows(s, cs.dt_cr, 8000));
  REQUIRE(test::step_map_grows(s, 1.01 * cs.dt_cr, 8000));
  REQUIRE(growth(s, 0.8 * cs.dt_cr, 3000) < 50);
  // The equilibrated scheme runs the same case at 0.8 of DEM's step.
  System e(test::seed_sample(), dd_material(0.0, 5.0, 0.45, StrainScheme::equilibrated));
  const CriticalStep ce = critical_time_step(e);
  REQUIRE(ce.dt_cr == ce.dt_cr_dem);
  REQUIRE(growth(e, 0.8 * ce.dt_cr, 3000) < 50);
}

TEST_CASE("a lagged scheme above its kn/Ep limit: no stable time step, below it, one") {
  // The plain lagged update diverges at any step once kn/Ep exceeds its limit, where its
  // period-doubling matrix P = 2 I - K of the strains stops being positive definite. On a hex
  // lattice that limit is the closed form of experiment/strain_stability.hpp (the uniform
  // strain mode's spectral radius reaches 1): 1 % either side of it, for kt/kn 0 and 0.5 and
  // both plane readings. Above it the stepper's map grows even at 1/64 of DEM's step; below
  // it the map is stable 0.1 % below the reported dt_cr, DEM's step there (at DEM's limit
  // itself, to the Lanczos tolerance, the leapfrog's top pair of eigenvalues meets at -1, and
  // the probe's 5 % criterion reads the beat of the nearly coinciding pair as growth: the
  // map's dense spectral radius there is 1 + 2e-8 on this cell, and 1.028 at 1.0001 dt_cr).
  for (const double a : {0.0, 0.5})
    for (const Plane plane : {Plane::plane_strain, Plane::plane_stress}) {
      const double limit = lagged_critical_kn_over_ep(a, 0.3, plane);
      const auto material = [&](double kn_over_ep) {
        return test::ddem_material(a, kn_over_ep, 0.3, plane, StrainScheme::lagged);
      };
      System above(test::hex_cell(8), material(1.01 * limit));
      System below(test::hex_cell(8), material(0.99 * limit));
      const CriticalStep ca = critical_time_step(above), cb = critical_time_step(below);
      INFO("kt/kn " << a << ", " << to_string(plane) << ": limit kn/Ep " << limit << ", below it dt_cr "
                    << cb.dt_cr / cb.dt_cr_dem << " of DEM's (" << cb.method << ")");
      REQUIRE_FALSE(ca.stable_step_exists);
      REQUIRE(cb.stable_step_exists);
      if (a == 0 && plane == Plane::plane_strain) {
        REQUIRE(test::step_map_grows(above, ca.dt_cr_dem / 64, 8000));
        REQUIRE_FALSE(test::step_map_grows(below, 0.999 * cb.dt_cr, 8000));
      }
    }
}
