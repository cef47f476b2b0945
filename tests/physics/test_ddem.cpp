// DDEM (physics/ddem.hpp, design.md §3): the strain coupling's limits and its stability.
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "experiment/initial_fields.hpp"
#include "io/sample_json.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
Sample hex_cell() {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = 8;
  p.ny = 8;
  return make_hex_lattice(p);
}
Material ddem_material(double a, double kn_over_ep, double nu_p, Plane plane, StrainScheme scheme) {
  Material m;
  m.model = Model::ddem;
  m.kn = 1e10;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  m.ep = m.kn / kn_over_ep;
  m.nu_p = nu_p;
  m.plane = plane;
  m.strain_scheme = scheme;
  return m;
}
// Critical kn/Ep of the lagged scheme on a hexagonal packing (design.md §3 item 4):
// rho = (6/pi)(kn/Ep) max(bulk, shear) = 1, with bulk = 1 - nu (plane-stress particles) or
// (1 + nu)(1 - 2 nu) (plane strain, derived the same way from the plane-strain compliance),
// shear = (1 + kt/kn)(1 + nu)/2 in both readings.
double lagged_critical(double a, double nu, Plane plane) {
  const double bulk = plane == Plane::plane_stress ? 1 - nu : (1 + nu) * (1 - 2 * nu);
  const double shear = (1 + a) * (1 + nu) / 2;
  return M_PI / (6 * std::max(bulk, shear));
}
// Largest |strain| over the run, relative to a 1e-6 random strain perturbation put on the
// equilibrated start.
double strain_growth(const Material& m, double dt_factor, int steps) {
  System s(hex_cell(), m);
  const double dt = dt_factor * critical_time_step(s).dt_cr;
  auto stepper = make_stepper(s, StepperOptions{dt, 0, {}});
  for (std::size_t k = 0; k < s.strain.size(); ++k) s.strain[k] += 1e-6 * std::sin(1.0 + 7.0 * k);
  double worst = 0;
  for (int n = 0; n < steps; ++n) {
    stepper->advance(1);
    for (const double e : s.strain) {
      if (!std::isfinite(e)) return INFINITY;
      worst = std::max(worst, std::abs(e) / 1e-6);
    }
    if (worst > 1e6) break;
  }
  return worst;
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

TEST_CASE("ddem: lagged is stable below its critical kn/Ep and diverges above, for any dt; "
          "block_jacobi is stable far beyond", "[slow]") {
  for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
    for (const double a : {0.0, 0.5, 1.0})
      for (const double nu : {0.25, 0.45}) {
        const double crit = lagged_critical(a, nu, plane);
        INFO(to_string(plane) << ", kt/kn = " << a << ", nu_p = " << nu << ", critical kn/Ep = " << crit);
        for (const double dt_factor : {0.8, 0.1}) {
          INFO("dt = " << dt_factor << " dt_cr");
          // Below: the strain error contracts by rho = 0.9 per step at worst: it never exceeds
          // its start by more than the dynamic response it excites (bounded; allow 10).
          REQUIRE(strain_growth(ddem_material(a, 0.9 * crit, nu, plane, StrainScheme::lagged), dt_factor, 1500) < 10);
          // Above: it grows by 1.1 per step: past 1e6 within ~150 of the 1500 steps.
          REQUIRE(strain_growth(ddem_material(a, 1.1 * crit, nu, plane, StrainScheme::lagged), dt_factor, 1500) > 1e6);
        }
        REQUIRE(strain_growth(ddem_material(a, 10 * crit, nu, plane, StrainScheme::block_jacobi), 0.8, 1500) < 10);
        REQUIRE(strain_growth(ddem_material(a, 100, nu, plane, StrainScheme::block_jacobi), 0.8, 1500) < 10);
        REQUIRE(strain_growth(ddem_material(a, 10 * crit, nu, plane, StrainScheme::relaxed), 0.8, 1500) < 10);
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
  const Sample seed = read_sample_json(std::string(DDEM_SHARED_DIR) + "/data/seed682.json");
  for (const double a : {0.0, 0.5}) {
    Material dem;
    dem.kn = 1e10;
    dem.kt = a * dem.kn;
    dem.rho_p = 2000;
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
