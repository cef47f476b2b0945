// Critical time step of a periodic hexagonal packing (design.md §2, derived):
//   omega_max^2 m / kn = max(6 + 2 kt/kn, 24 kt/kn),
// and the step it gives is sharp: 0.98 dt_cr stays bounded, 1.05 dt_cr blows up.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/initial_fields.hpp"
#include "measure/energy.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/tiling.hpp"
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

TEST_CASE("the Lanczos check: top eigenvalue and Ritz residual of a tridiagonal") {
  // Against a dense eigen solve of the same T: theta is its largest eigenvalue, and for a top
  // eigenvalue apart from the rest the residual is b |s_m| with s its unit eigenvector (the
  // formula the O(k^3) check used). A cluster of two top eigenvalues 1e-13 apart (closer than
  // the inverse iteration's shift) leaves y a mix of the two: any unit vector's residual bounds
  // theta's distance to an eigenvalue, so the mix is as good a Ritz vector; its residual is
  // finite and at most b times the largest last component a unit vector of the cluster has.
  for (const bool cluster : {false, true}) {
    const int m = 60;
    std::vector<double> alpha(m), beta(m - 1);
    for (int k = 0; k < m; ++k) alpha[static_cast<std::size_t>(k)] = 2 + std::sin(1.3 * k);
    for (int k = 0; k + 1 < m; ++k) beta[static_cast<std::size_t>(k)] = 0.5 + 0.3 * std::cos(0.7 * k);
    if (cluster) {  // two copies of T1 = tridiag(1, 2, 1), whose top eigenvector reaches its
      // ends, joined by a weak link
      std::fill(alpha.begin(), alpha.end(), 2.0);
      std::fill(beta.begin(), beta.end(), 1.0);
      beta[static_cast<std::size_t>(m / 2 - 1)] = 1e-13;
    }
    const double b = 0.37;
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(m, m);
    for (int k = 0; k < m; ++k) t(k, k) = alpha[static_cast<std::size_t>(k)];
    for (int k = 0; k + 1 < m; ++k) t(k, k + 1) = t(k + 1, k) = beta[static_cast<std::size_t>(k)];
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(t);
    const RitzPair top = top_ritz_pair(alpha, beta, b);
    INFO((cluster ? "cluster" : "separated") << ": theta " << top.theta << ", residual " << top.residual);
    REQUIRE(top.theta == Approx(es.eigenvalues()(m - 1)).epsilon(1e-13));
    const double dense = b * std::abs(es.eigenvectors()(m - 1, m - 1));
    if (!cluster) {
      REQUIRE(top.residual == Approx(dense).epsilon(1e-8));
    } else {
      const double other = b * std::abs(es.eigenvectors()(m - 1, m - 2));
      REQUIRE(std::isfinite(top.residual));
      REQUIRE(top.residual <= std::hypot(dense, other) * (1 + 1e-8) + 1e-12);
    }
  }
}

TEST_CASE("critical time step of a periodic hexagonal packing") {
  for (const double a : {0.0, 0.25, 0.5, 1.0}) {
    System s(hex_cell(), material(a));
    const CriticalStep cs = critical_time_step(s);
    const double expected = std::max(6 + 2 * a, 24 * a);
    const double got = cs.omega_max * cs.omega_max * s.mass[0] / s.kn;
    INFO("kt/kn = " << a << ": method " << cs.method << ", " << cs.iterations << " iterations");
    REQUIRE(cs.method == "lanczos");
    // Lanczos returns the largest Ritz value plus its residual (below the tolerance times it):
    // never below the closed form (so dt_cr is never above the limit), and above it by at most
    // the residual.
    REQUIRE(got >= expected * (1 - 1e-12));
    REQUIRE(got <= expected * (1 + CriticalStepOptions{}.tolerance));
    // Gershgorin's bound holds and is not absurdly loose.
    const double bound = cs.omega_bound * cs.omega_bound * s.mass[0] / s.kn;
    REQUIRE(bound >= expected * (1 - 1e-12));
    REQUIRE(bound <= 4 * expected);
  }
}

TEST_CASE("Lanczos cut short: the probabilistic bound, above the closed form and within its eps") {
  // A 60 x 60 periodic hex cell, whose top modes cluster (the residual criterion needs more
  // steps than allowed here). Kuczynski & Wozniakowski: theta_k >= (1 - eps_k) lambda_max except
  // with probability 1e-6, eps_k = (ln(1.648 sqrt(N) / 1e-6) / (2k - 1))^2, N free dofs; and
  // theta_k <= lambda_max always. So lambda_max <= estimate <= lambda_max / (1 - eps_k).
  const Sample cell = test::hex_cell(60);
  for (const double a : {0.0, 0.5}) {
    const System s(cell, material(a));
    const double expected = std::max(6 + 2 * a, 24 * a);  // omega_max^2 m / kn, as above
    const double dofs = static_cast<double>(s.n_particles()) * (a > 0 ? 3 : 2);
    for (const int k : {40, 120}) {
      CriticalStepOptions o;
      o.max_iterations = k;
      const CriticalStep cs = critical_time_step(s, o);
      const double got = cs.omega_max * cs.omega_max * s.mass[0] / s.kn;
      const double root = std::log(1.648 * std::sqrt(dofs) / 1e-6) / (2.0 * k - 1), eps = root * root;
      INFO("kt/kn " << a << ", " << k << " steps: " << cs.method << ", omega_max^2 m / kn " << got
                    << " against " << expected << ", eps " << eps);
      REQUIRE(cs.method == "lanczos_bound");
      REQUIRE(cs.iterations == k);
      REQUIRE(got >= expected * (1 - 1e-12));
      REQUIRE(got <= expected / (1 - eps) * (1 + 1e-12));
      REQUIRE(cs.omega_max < cs.omega_bound);
    }
  }
}

TEST_CASE("on a long periodic chain the estimate is never below a tightly converged one") {
  // The seed strip tiled 20 times along its period: the top modes come in near-degenerate
  // clusters, where the top Ritz value creeps up for hundreds of iterations after the default
  // tolerance stops the iteration; the residual added to it must cover that creep.
  const Sample strip = tile(test::seed_sample(), 1, 20);
  for (const double a : {0.0, 0.5}) {
    const System s(strip, material(a));
    CriticalStepOptions tight;
    tight.tolerance = 1e-9;
    tight.max_iterations = 8000;
    const CriticalStep ref = critical_time_step(s, tight);
    REQUIRE(ref.method == "lanczos");
    const double lambda_ref = ref.omega_max * ref.omega_max;  // >= lambda_max (1 - 1e-9)
    for (const std::uint64_t seed : {1, 2, 3}) {
      CriticalStepOptions o;
      o.seed = seed;
      const CriticalStep cs = critical_time_step(s, o);
      INFO("kt/kn " << a << ", start " << seed << ": " << cs.iterations << " iterations against "
                    << ref.iterations);
      REQUIRE(cs.method == "lanczos");
      const double lambda = cs.omega_max * cs.omega_max;
      REQUIRE(lambda >= lambda_ref * (1 - 2 * tight.tolerance));
      REQUIRE(lambda <= lambda_ref * (1 + o.tolerance));
    }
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
