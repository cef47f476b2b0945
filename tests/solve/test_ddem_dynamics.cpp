// DDEM dynamics (solve/stepper.hpp, solve/strain_condensation.hpp): the equilibrated scheme
// conserves the leapfrog invariant and does not attenuate a pulse; block_jacobi dissipates.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/initial_fields.hpp"
#include "experiment/scene.hpp"
#include "sample/random_packing.hpp"
#include "measure/energy.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"
#include "solve/strain_condensation.hpp"

using namespace ddem;

namespace {
Material ddem_small(double a, double kn_over_ep, double nu_p, StrainScheme scheme,
                    Kinematics k = Kinematics::small_strain) {
  Material m = test::ddem_material(a, kn_over_ep, nu_p, Plane::plane_strain, scheme);
  m.kinematics = k;
  return m;
}

// A deterministic, non-smooth start: every mode excited.
void kick(System& s, double u, double v) {
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    s.x[i] += u * std::sin(1.0 + 3.7 * static_cast<double>(i));
    s.y[i] += u * std::cos(2.0 + 1.3 * static_cast<double>(i));
    s.vx[i] = v * std::sin(0.5 + 2.9 * static_cast<double>(i));
    s.vy[i] = v * std::cos(0.7 + 5.1 * static_cast<double>(i));
    if (s.has_rotation()) s.omega[i] = v / s.r[i] * std::sin(0.3 + 4.3 * static_cast<double>(i));
  }
}

// Relative change of the leapfrog invariant over `steps` steps (mean of the first and last 100).
double invariant_drift(System& s, double safety, std::int64_t steps) {
  const double dt = safety * critical_time_step(s).dt_cr;
  auto stepper = make_stepper(s, StepperOptions{dt});
  double first = 0, last = 0;
  for (int k = 0; k < 100; ++k) {
    first += leapfrog_invariant(s) / 100;
    stepper->advance(1);
  }
  stepper->advance(steps - 200);
  for (int k = 0; k < 100; ++k) {
    last += leapfrog_invariant(s) / 100;
    stepper->advance(1);
  }
  return (last - first) / first;
}
}  // namespace

TEST_CASE("equilibrated DDEM: the strains are those of the static balance") {
  // After make_stepper and after a step, eps_i = S_p sigma_i (particle stress of the current
  // forces), to round-off: the residual of the balance relative to the strains.
  for (const double nu : {0.3, 0.5}) {
    System s(test::hex_cell(6), ddem_small(0.3, 5.0, nu, StrainScheme::equilibrated));
    kick(s, 1e-7, 0.0);
    auto stepper = make_stepper(s, StepperOptions{0.5 * critical_time_step(s).dt_cr});
    for (int pass = 0; pass < 2; ++pass) {
      double worst = 0, size = 0;
      for (std::size_t i = 0; i < s.n_particles(); ++i) {
        const Mat3& c = s.compliance;
        const double* t = &s.tau[3 * i];
        const double a = s.particle_area(i);
        for (int r = 0; r < 3; ++r) {
          const double e = (c[3 * r] * t[0] + c[3 * r + 1] * t[1] + c[3 * r + 2] * t[2]) / a;
          worst = std::max(worst, std::abs(e - s.strain[3 * i + r]));
          size = std::max(size, std::abs(s.strain[3 * i + r]));
        }
      }
      INFO("nu_p = " << nu << ", pass " << pass << ": residual " << worst << " of " << size);
      REQUIRE(size > 0);
      REQUIRE(worst <= 1e-11 * size);  // a direct solve: round-off of a 108-unknown system
      StrainCondensation check(s);
      REQUIRE(check.residual(s) <= 1e-11);  // the same balance in the solver's own measure
      stepper->advance(10);
    }
  }
}

TEST_CASE("equilibrated DDEM conserves the leapfrog invariant over 1e5 steps, block_jacobi "
          "dissipates") {
  // Linear regime (small-strain kinematics): the condensed system is linear and the leapfrog
  // conserves its invariant exactly; what is left is round-off of the solve and the bond loop
  // (measured 8e-11 to 8.7e-10 over 1e5 steps with the blocked solve, whose residual is 2e-15 to
  // 4e-15 like a sparse LU's; 3e-11 to 2.3e-10 with the former scalar one: a round-off random
  // walk either way). Bound 1e-6 (the issue's, as for DEM).
  for (const double a : {0.0, 0.5})
    for (const double nu : {0.45, 0.5}) {
      System s(test::hex_cell(6), ddem_small(a, 5.0, nu, StrainScheme::equilibrated));
      kick(s, 1e-8, 1e-4);
      const double drift = invariant_drift(s, 0.8, 100000);
      WARN("equilibrated, kt/kn " << a << ", kn/Ep 5, nu_p " << nu
                                  << ": invariant drift over 1e5 steps at 0.8 dt_cr " << drift);
      REQUIRE(std::abs(drift) < 1e-6);
    }
  // The same start with block_jacobi: the lagged strains remove energy, first order in dt. At
  // 0.2 dt_cr (stable for this case) over 2e4 steps it loses a large fraction (measured
  // ~-0.9); the bound only asserts that the dissipation is visible (> 1 %).
  System s(test::hex_cell(6), ddem_small(0.0, 5.0, 0.45, StrainScheme::block_jacobi));
  kick(s, 1e-8, 1e-4);
  const double drift = invariant_drift(s, 0.2, 20000);
  WARN("block_jacobi, kt/kn 0, kn/Ep 5, nu_p 0.45: invariant change over 2e4 steps at 0.2 dt_cr "
       << drift);
  REQUIRE(drift < -0.01);
}

TEST_CASE("equilibrated DDEM, finite kinematics at a small amplitude: drift below 1e-6") {
  // Bond strains ~1e-7 (kick 1e-11 m, 1e-4 m/s on 1e-4 m discs, kt/kn 0.5): the drift is that
  // of the linear regime. At larger amplitudes the finite law is nonlinear and the invariant
  // fluctuates by O(dt^2) (the strong-pulse test below); the forces stay conservative (bond
  // forces are the energy gradient, physics/bond_law.hpp; the strains are balanced in every
  // configuration with stress sums work conjugate to them).
  System s(test::hex_cell(6), ddem_small(0.5, 5.0, 0.45, StrainScheme::equilibrated,
                                         Kinematics::finite));
  kick(s, 1e-11, 1e-4);
  const double drift = invariant_drift(s, 0.8, 20000);
  WARN("equilibrated, finite kinematics: invariant drift over 2e4 steps " << drift);
  REQUIRE(std::abs(drift) < 1e-6);
}

TEST_CASE("equilibrated DDEM, finite kinematics: a kt = 0 strip of soft discs under a strong "
          "pulse stays bounded and conservative at the default step") {
  // The case that diverged (issue 8): random strip (seed radii and porosity), kt/kn 0,
  // kn/Ep 10, nu_p 0, shear pulse A = 1e-5 m at 20 mean diameters per wavelength (shear strain
  // 2 pi A / L = 1.3 %). Mechanisms turn bonds far enough that one rest-geometry correction
  // per step no longer contracts: the leapfrog invariant doubled by t = 1.9e-5 s at any safety
  // (exit 3). With the strains balanced to the tolerance in every configuration (and particle
  // stress sums work conjugate to the strains) the system is conservative: the invariant
  // changes by -3.7e-5 over the run, the O(dt^2) fluctuation of a nonlinear system. Bound
  // 1e-3: 27x that, and far below the doubling of the divergence.
  RandomPackingParams p = test::seed_packing(0.014712, 0.005, false);
  p.seed = 1;
  Scene sc;
  sc.sample = make_random_packing(p);
  sc.material = ddem_small(0.0, 10.0, 0.0, StrainScheme::equilibrated, Kinematics::finite);
  sc.fixed_edges = {Edge::right};
  sc.edge_tolerance = 0.05 * p.rmin;
  sc.initial_displacement = {CosinePulse{Axis::y, 1e-5, 0.004904, sc.sample.box.xlo}};
  sc.duration = 4e-5;
  sc.energy_every = 100;
  PreparedScene prepared = prepare_scene(std::move(sc));
  const SceneResult r = run_scene(prepared);
  const double change = (*r.final_invariant - *r.initial_invariant) / *r.initial_invariant;
  WARN("kt = 0 soft strip, finite kinematics, 0.8 dt_cr: invariant change " << change << " over "
                                                                            << r.steps << " steps");
  REQUIRE(std::abs(change) < 1e-3);
}

TEST_CASE("block_jacobi DDEM, finite kinematics: a stiffly coupled strip under a strong pulse "
          "stays bounded", "[slow]") {
  // kt/kn 0, kn/Ep 1000, nu_p 0: with its update matrices from the rest directions the lagged
  // map of block_jacobi grew at every time step tried (0.8, 0.4 and 0.2 of the coupled dt_cr:
  // the invariant doubled after about 300 steps), while the same strip under small strain or a
  // 1000x smaller pulse stayed bounded: the nonlinearity, not the step. With the self-stiffness
  // at the current directions (solve/stepper.cpp) it stays bounded. block_jacobi dissipates;
  // bound: the invariant never 1 % above its start (the divergence doubled it). 2000 steps at
  // the default 0.8 of the coupled dt_cr: 7x the old blow-up time.
  Sample sample = make_random_packing(test::seed_packing(0.014712, 0.005, false));
  System s(sample, ddem_small(0.0, 1000.0, 0.0, StrainScheme::block_jacobi, Kinematics::finite));
  double xmin = INFINITY;
  for (const double x : s.x0) xmin = std::min(xmin, x);
  apply_initial_fields(s, {CosinePulse{Axis::y, 1e-5, 0.004904, xmin}}, {});
  const CriticalStep cs = critical_time_step(s);  // the coupled step of the lagged map
  auto stepper = make_stepper(s, StepperOptions{0.8 * cs.dt_cr});
  const double start = leapfrog_invariant(s);
  double top = start;
  for (int k = 0; k < 20; ++k) {
    stepper->advance(100);
    top = std::max(top, leapfrog_invariant(s));
  }
  INFO("invariant: start " << start << ", largest " << top << ", end " << leapfrog_invariant(s));
  REQUIRE(std::isfinite(top));
  REQUIRE(top <= 1.01 * start);
}

namespace {
// Peak band-mean y displacement at x (band: |X - x| <= 1.01 r, all heights) over a shear pulse
// on a hex strip walled on the right; returns the amplitude at x1 and x2.
std::pair<double, double> pulse_peaks(StrainScheme scheme, double safety, double x1, double x2,
                                      double& seconds) {
  const double r = 1e-4;
  Sample sample = test::hex_strip(200, 4);
  double xmax = -INFINITY;
  for (const double x : sample.x) xmax = std::max(xmax, x);
  for (std::size_t i = 0; i < sample.size(); ++i)
    if (sample.x[i] > xmax - 1e-6) sample.fixed.push_back(static_cast<std::int32_t>(i));
  System s(sample, ddem_small(0.0, 1.0, 0.3, scheme));
  double xmin = INFINITY;
  for (const double x : s.x0) xmin = std::min(xmin, x);
  const double wavelength = 50 * 2 * r;
  apply_initial_fields(s, {CosinePulse{Axis::y, 1e-7, wavelength, xmin}}, {});
  std::vector<std::size_t> b1, b2;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (std::abs(s.x0[i] - x1) <= 1.01 * r) b1.push_back(i);
    if (std::abs(s.x0[i] - x2) <= 1.01 * r) b2.push_back(i);
  }
  const double dt = safety * critical_time_step(s).dt_cr;
  auto stepper = make_stepper(s, StepperOptions{dt});
  auto mean_uy = [&](const std::vector<std::size_t>& band) {
    double u = 0;
    for (const auto i : band) u += s.y[i] - s.y0[i];
    return u / static_cast<double>(band.size());
  };
  // Run until the pulse (width L) has passed x2, before its reflection from the wall returns:
  // c_s is below the DEM hex value sqrt(sqrt3/4 kn / rho), so use the travel at 0.6 of it.
  const double rho = 2000 * M_PI / (2 * std::sqrt(3.0));
  const double c_dem = std::sqrt(std::sqrt(3.0) / 4 * 1e10 / rho);
  const double t_end = (x2 - xmin + wavelength) / (0.6 * c_dem);
  double p1 = 0, p2 = 0;
  const auto start = std::chrono::steady_clock::now();
  while (s.time < t_end) {
    stepper->advance(1);
    p1 = std::max(p1, mean_uy(b1));
    p2 = std::max(p2, mean_uy(b2));
  }
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {p1, p2};
}
}  // namespace

TEST_CASE("DDEM shear pulse on a hex strip: equilibrated keeps its amplitude, block_jacobi "
          "attenuates", "[slow]") {
  // kt/kn 0, kn/Ep 1, nu_p 0.3, pulse 50 spacings long (lattice dispersion ~0.1 %), receivers
  // 8 and 28 mm from the left end of a 40 mm strip (the pulse is formed at 5 mm and its
  // reflection returns after the tail has passed 28 mm... at 36 mm, 32 mm of travel).
  const double x1 = 8e-3, x2 = 28e-3, mm = (x2 - x1) * 1e3;
  double seconds_eq = 0, seconds_bj = 0;
  const auto eq = pulse_peaks(StrainScheme::equilibrated, 0.8, x1, x2, seconds_eq);
  const double att_eq = (1 - eq.second / eq.first) / mm;
  WARN("equilibrated, safety 0.8: amplitude " << eq.first << " -> " << eq.second << ", "
                                              << 100 * att_eq << " % per mm");
  // The bound, 0.05 %/mm: what is left is dispersion (the pulse's peak spreads by
  // ~0.1 % over this distance at 50 spacings per length).
  REQUIRE(std::abs(att_eq) < 5e-4);
  const auto eq2 = pulse_peaks(StrainScheme::equilibrated, 0.2, x1, x2, seconds_eq);
  const double att_eq2 = (1 - eq2.second / eq2.first) / mm;
  WARN("equilibrated, safety 0.2: " << 100 * att_eq2 << " % per mm");
  REQUIRE(std::abs(att_eq2) < 5e-4);
  for (const double safety : {0.8, 0.2}) {
    const auto bj = pulse_peaks(StrainScheme::block_jacobi, safety, x1, x2, seconds_bj);
    const double att_bj = (1 - bj.second / bj.first) / mm;
    WARN("block_jacobi, safety " << safety << ": " << 100 * att_bj << " % per mm");
    // First order in dt: several times the bound at 0.8, still above it at 0.2 (measured).
    if (safety == 0.8) REQUIRE(att_bj > 5e-4);
  }
}

TEST_CASE("cost of the equilibrated scheme against block_jacobi (seed sample)", "[.][bench]") {
  // Not a check: the figure for the issue (run with the [bench] tag). Same dt for both.
  for (const double a : {0.0, 0.5}) {
    double seconds[2] = {0, 0};
    int k = 0;
    for (const auto scheme : {StrainScheme::block_jacobi, StrainScheme::equilibrated}) {
      System s(test::seed_sample(), ddem_small(a, 5.0, 0.45, scheme, Kinematics::finite));
      kick(s, 0.0, 1e-4);
      CriticalStepOptions dem;
      dem.coupled = false;
      auto stepper = make_stepper(s, StepperOptions{0.3 * critical_time_step(s, dem).dt_cr});
      stepper->advance(200);  // warm up
      const auto start = std::chrono::steady_clock::now();
      stepper->advance(4000);
      seconds[k++] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    const StrainCondensation cond(System(test::seed_sample(),
                                         ddem_small(a, 5.0, 0.45, StrainScheme::equilibrated)));
    WARN("seed sample, kt/kn " << a << ": block_jacobi " << seconds[0] / 4000 * 1e6
                               << " us/step, equilibrated " << seconds[1] / 4000 * 1e6
                               << " us/step, ratio " << seconds[1] / seconds[0]
                               << "; Cholesky factor nnz " << cond.factor_nonzeros());
  }
}
