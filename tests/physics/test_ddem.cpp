// DDEM (physics/ddem.hpp, design.md §3): the strain coupling's limits and its stability.
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/strain_stability.hpp"
#include "measure/stress.hpp"
#include "experiment/initial_fields.hpp"
#include "io/sample_json.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
using test::ddem_material;
Sample hex_cell() { return test::hex_cell(8); }
double lagged_critical(double a, double nu, Plane plane) {
  return lagged_critical_kn_over_ep(a, nu, plane);
}
double strain_growth(const Material& m, double dt_factor, int steps) {
  StrainStabilityCase c;
  c.scheme = m.strain_scheme;
  c.kt_over_kn = m.kt / m.kn;
  c.nu_p = m.nu_p;
  c.plane = m.plane;
  c.dt_factor = dt_factor;
  c.steps = steps;
  return ddem::strain_growth(c, m.kn / m.ep);
}
}  // namespace

TEST_CASE("ddem: the per-particle lagged spectral radius is the hexagonal closed form") {
  for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
    for (const double a : {0.0, 0.5, 1.0})
      for (const double nu : {0.1, 0.25, 0.45}) {
        const double k = 0.3;
        System s(hex_cell(), ddem_material(a, k, nu, plane, StrainScheme::lagged));
        // Both are 3x3 algebra on the same six bonds: round-off.
        REQUIRE_CLOSE(s.lagged_rho, k / lagged_critical(a, nu, plane), 1e-12);
      }
}

TEST_CASE("ddem: lagged is stable below its critical kn/Ep and diverges above, for any dt, "
          "block_jacobi is stable far beyond", "[slow]") {
  for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
    for (const double a : {0.0, 0.5, 1.0})
      for (const double nu : {0.25, 0.45}) {
        const double crit = lagged_critical(a, nu, plane);
        INFO(to_string(plane) << ", kt/kn = " << a << ", nu_p = " << nu << ", critical kn/Ep = " << crit);
        for (const double dt_factor : {0.8, 0.1}) {
          INFO("dt = " << dt_factor << " dt_cr");
          // Below: the strain error contracts by rho = 0.9 per step at worst: it never exceeds
          // its start by more than the dynamic response it excites (bounded, kStableGrowth).
          REQUIRE(strain_growth(ddem_material(a, 0.9 * crit, nu, plane, StrainScheme::lagged), dt_factor, 1500) < kStableGrowth);
          // Above: it grows by 1.1 per step: past 1e6 within ~150 of the 1500 steps.
          REQUIRE(strain_growth(ddem_material(a, 1.1 * crit, nu, plane, StrainScheme::lagged), dt_factor, 1500) > 1e6);
        }
        REQUIRE(strain_growth(ddem_material(a, 10 * crit, nu, plane, StrainScheme::block_jacobi), 0.8, 1500) < kStableGrowth);
        REQUIRE(strain_growth(ddem_material(a, 100, nu, plane, StrainScheme::block_jacobi), 0.8, 1500) < kStableGrowth);
        REQUIRE(strain_growth(ddem_material(a, 10 * crit, nu, plane, StrainScheme::relaxed), 0.8, 1500) < kStableGrowth);
      }
}

TEST_CASE("ddem: nu_p = 0.5 and 0.499 run without division by zero in both readings") {
  for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
    for (const double nu : {0.5, 0.499}) {
      System s(hex_cell(), ddem_material(0.5, 2.0, nu, plane, StrainScheme::block_jacobi));
      apply_initial_fields(s, {RandomField{1e-7, 2}}, {});
      auto stepper = make_stepper(s, StepperOptions{0.8 * critical_time_step(s).dt_cr, 0, {}});
      stepper->advance(500);
      bool finite = true;
      for (const double e : s.strain) finite = finite && std::isfinite(e);
      for (const double x : s.x) finite = finite && std::isfinite(x);
      REQUIRE(finite);
    }
}

TEST_CASE("ddem: Ep -> infinity reproduces the DEM run on the seed scene") {
  const Sample seed = test::seed_sample();
  for (const double a : {0.0, 0.5}) {
    const Material dem = test::dem_material(a);
    const Material dd = ddem_material(a, 1e-12, 0.3, Plane::plane_strain, StrainScheme::block_jacobi);
    System s1(seed, dem), s2(seed, dd);
    REQUIRE_FALSE(s1.has_strain());
    for (System* s : {&s1, &s2})
      apply_initial_fields(*s, {CosinePulse{Axis::y, 1e-5, 0.01, s->box.xlo}}, {});
    const double dt = 0.8 * critical_time_step(s1).dt_cr;
    auto st1 = make_stepper(s1, StepperOptions{dt, 0, {}});
    auto st2 = make_stepper(s2, StepperOptions{dt, 0, {}});
    REQUIRE(st2->kernel().find("strain") != std::string::npos);
    REQUIRE(st1->kernel().find("strain") == std::string::npos);
    st1->advance(250);  // the seed scene: 1.5e-5 s
    st2->advance(250);
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < s1.n_particles(); ++i) {
      worst = std::max({worst, std::abs(s1.x[i] - s2.x[i]), std::abs(s1.y[i] - s2.y[i])});
      scale = std::max({scale, std::abs(s1.x[i] - s1.x0[i]), std::abs(s1.y[i] - s1.y0[i])});
    }
    // The strains are ~ (kn/Ep) x bond strain ~ 1e-12 x 1e-2: they change the displacements by
    // ~1e-14 of their size, below the round-off of positions (~1e-16 x L / u ~ 1e-13 here).
    INFO("kt/kn = " << a << ": max difference / max displacement = " << worst / scale);
    REQUIRE(worst / scale < 1e-10);
  }
}

namespace {
using test::inverse;

// Macroscopic stiffness (Voigt: e = (xx, yy, gamma) -> s) of a periodic cell brought to static
// equilibrium by damped dynamics under each unit macroscopic strain, ramped through the cell.
Mat3 damped_stiffness(const Sample& cell, const Material& m) {
  const double e = 1e-6;  // small: geometric nonlinearity ~1e-6, far below the 1e-4 checked
  Mat3 c{};
  for (int k = 0; k < 3; ++k) {
    const CellGradient g = test::strain(k, e);  // gamma = e for k = 2
    System s(cell, m);
    CriticalStepOptions cso;
    cso.local_damping = 0.8;
    const double dt = 0.8 * critical_time_step(s, cso).dt_cr;
    const double ramp = 200 * dt;
    StepperOptions o{dt, 0.8, [g, ramp](double t) {
                       const double w = std::min(1.0, t / ramp);
                       return CellGradient{w * g.xx, w * g.xy, w * g.yx, w * g.yy};
                     }};
    auto stepper = make_stepper(s, o);
    stepper->advance(4000);  // local damping 0.8: the residual decays by orders per 100 steps
    const Stress2 sig = average_stress(s, m.thickness);
    c[0 * 3 + k] = sig.xx / e;
    c[1 * 3 + k] = sig.yy / e;
    c[2 * 3 + k] = sig.xy / e;
  }
  return c;
}
}  // namespace

TEST_CASE("ddem: hexagonal cell in static equilibrium follows the series law "
          "S = S_DEM + S_p / (1 - n)", "[slow]") {
  const Sample cell = test::hex_cell(6);
  const double porosity = compute_stats(cell).porosity;
  for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
    for (const double a : {0.0, 0.5, 1.0})
      for (const double k : {0.1, 1.0, 5.0})
        for (const double nu : {0.25, 0.45}) {
          const Material m = ddem_material(a, k, nu, plane, StrainScheme::block_jacobi);
          // DEM lattice (design.md §4): K = (sqrt3/2) kn, mu = (sqrt3/4)(kn + kt);
          // C11 = C22 = K + mu, C12 = K - mu, C66 = mu (Voigt with engineering shear).
          const double kb = std::sqrt(3.0) / 2 * m.kn, mu = std::sqrt(3.0) / 4 * (m.kn + m.kt);
          const Mat3 s_dem = inverse({kb + mu, kb - mu, 0, kb - mu, kb + mu, 0, 0, 0, mu});
          const Mat3 s_p = particle_compliance(m.ep, m.nu_p, plane);
          const Mat3 s_measured = inverse(damped_stiffness(cell, m));
          INFO(to_string(plane) << ", kt/kn = " << a << ", kn/Ep = " << k << ", nu_p = " << nu);
          for (int q : {0, 1, 4, 8}) {  // S11, S12, S22, S66 (the others vanish by symmetry)
            const double expected = s_dem[q] + s_p[q] / (1 - porosity);
            INFO("Voigt entry " << q);
            // 1e-4 (the bound): the damped run leaves a residual far below it and the
            // 1e-6 strain keeps the geometric nonlinearity at ~1e-6.
            REQUIRE_CLOSE(s_measured[q], expected, 1e-4);
          }
        }
}

TEST_CASE("ddem: the particle stiffness inverts the compliance, a pseudo-inverse at nu_p = 0.5") {
  // C S C = C and S C S = S (the Moore-Penrose conditions that matter for the energy), to
  // round-off of a 3x3 eigen-decomposition (1e-12 relative to the entries' scale).
  const auto product = [](const Mat3& a, const Mat3& b) {
    Mat3 c{};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) c[3 * r + k] += a[3 * r + j] * b[3 * j + k];
    return c;
  };
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double nu : {0.0, 0.3, 0.49, 0.5}) {
      const double ep = 2e9;
      const Mat3 s = particle_compliance(ep, nu, plane), c = particle_stiffness(s);
      const Mat3 scs = product(s, product(c, s)), csc = product(c, product(s, c));
      double s_max = 0, c_max = 0;
      for (int k = 0; k < 9; ++k) {
        s_max = std::max(s_max, std::abs(s[k]));
        c_max = std::max(c_max, std::abs(c[k]));
      }
      INFO("nu_p " << nu << (plane == Plane::plane_strain ? " plane strain" : " plane stress"));
      for (int k = 0; k < 9; ++k) {
        CHECK(scs[k] == Approx(s[k]).margin(1e-12 * s_max));
        CHECK(csc[k] == Approx(c[k]).margin(1e-12 * c_max));
      }
      // Invertible except at nu_p = 0.5 in plane strain: there C S = I too.
      if (nu < 0.5 || plane == Plane::plane_stress) {
        const Mat3 cs = product(c, s);
        for (int k = 0; k < 9; ++k) CHECK(cs[k] == Approx(k % 4 == 0 ? 1.0 : 0.0).margin(1e-12));
      }
    }
}

TEST_CASE("ddem: the coupled strain update solves (I + S B) M A / w = S, singular S included") {
  // strain_update's closed form for block_jacobi (w = kBlockJacobiDamping) and equilibrated
  // (w = 1) against its defining equation, for compliances of every reading (singular at
  // nu_p = 0.5 in plane strain) and self-stiffnesses of 1 to 6 bonds in seeded random
  // directions, bonds 1e-3 to 1e3 times stiffer than the particle: 216 cases. The residual of
  // an adjugate solve is round-off of the products: 1e-13 of |P| |M A / w| + |S| (the 3x3
  // products add at most three terms of that size).
  std::uint64_t state = 7;
  const auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  const auto check = [](StrainScheme scheme, const Mat3& s, const Mat3& b, double area) {
    const double w = scheme == StrainScheme::block_jacobi ? kBlockJacobiDamping : 1.0;
    const StrainUpdate u = strain_update(scheme, s, b, area, 0.0);
    const double* m = u.m;
    const Mat3 mf = {m[0], m[1], m[2], m[1], m[3], m[4], m[2], m[4], m[5]};
    Mat3 p{};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        p[3 * r + c] = r == c ? 1.0 : 0.0;
        for (int j = 0; j < 3; ++j) p[3 * r + c] += s[3 * r + j] * b[3 * j + c];
      }
    double p_max = 0, m_max = 0, s_max = 0;
    for (int e = 0; e < 9; ++e) {
      p_max = std::max(p_max, std::abs(p[e]));
      m_max = std::max(m_max, std::abs(mf[e]) * area / w);
      s_max = std::max(s_max, std::abs(s[e]));
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        double pm = 0;
        for (int j = 0; j < 3; ++j) pm += p[3 * r + j] * mf[3 * j + c] * area / w;
        CHECK(std::abs(pm - s[3 * r + c]) <= 1e-13 * (p_max * m_max + s_max));
      }
    const double bu[6] = {b[0], b[1], b[2], b[4], b[5], b[8]};
    for (int e = 0; e < 6; ++e) CHECK(u.x[e] == area * bu[e]);
  };
  int cases = 0;
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double nu : {0.0, 0.3, 0.5})
      for (const double stiffer : {1e-3, 1.0, 1e3})
        for (int bonds = 1; bonds <= 6; ++bonds) {
          const double ep = 3e9, kn = stiffer * ep, kt = 0.4 * kn, area = 2.5e-7;
          double k[6] = {0, 0, 0, 0, 0, 0};
          for (int c = 0; c < bonds; ++c) {
            const double a = 2 * M_PI * uniform();
            double kb[6];
            bond_self_stiffness(std::cos(a), std::sin(a), kn, kt, kb);
            for (int e = 0; e < 6; ++e) k[e] += kb[e];
          }
          INFO("nu_p " << nu << (plane == Plane::plane_strain ? " plane strain" : " plane stress")
                       << ", kn/Ep " << stiffer << ", " << bonds << " bonds");
          for (const StrainScheme scheme : {StrainScheme::block_jacobi, StrainScheme::equilibrated}) {
            check(scheme, particle_compliance(ep, nu, plane), self_stiffness_matrix(1.0, k), area);
            ++cases;
          }
        }
  CHECK(cases == 216);
}
