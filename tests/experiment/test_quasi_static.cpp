// Quasi-static compression (experiment/quasi_static.hpp), the classic path, against the static
// path (experiment/elastic_constants.hpp) on the same samples: issue 4 asks for agreement
// within 1 % in E and 0.01 in nu.
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <string>

#include "approx.hpp"
#include "core/error.hpp"
#include "experiment/elastic_constants.hpp"
#include "experiment/quasi_static.hpp"
#include "fixtures.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"

using namespace ddem;

namespace {
Material material(double a) {
  Material m;
  m.kn = 1e9;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  return m;
}
Sample random_cell(std::uint64_t seed, std::size_t n) {
  RandomPackingParams p = test::seed_packing(1, 1, true);
  p.n_particles = n;
  p.seed = seed;
  p.fit = PorosityFit::scale_radii;
  return make_random_packing(p);
}
// A hexagonal rectangle walled on all sides: the y-periodic lattice without its wrap-around
// bonds.
Sample hex_block(int nx, int ny) {
  Sample s = test::hex_strip(nx, ny);
  s.box.periodic_y = false;
  std::vector<Bond> kept;
  for (const Bond& b : s.bonds)
    if (b.img_y == 0) kept.push_back(b);
  s.bonds = kept;
  return s;
}
void print(const char* what, const QuasiStaticResult& r) {
  std::cout << what << ": E2/kn = " << r.e2d / 1e9 << ", nu2 = " << r.nu2d << ", " << r.steps
            << " steps, " << r.wall_seconds << " s, fit residual " << r.fit_residual << "\n";
}
}  // namespace

TEST_CASE("quasi-static periodic cell: hexagonal lattice closed form") {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = 8;
  p.ny = 8;
  const Sample s = make_hex_lattice(p);
  for (const double a : {0.0, 0.5}) {
    const QuasiStaticResult r = quasi_static_periodic(s, material(a));
    print("hex", r);
    INFO("kt/kn = " << a);
    const double e = 2 * std::sqrt(3.0) * (1 + a) / (3 + a), nu = (1 - a) / (3 + a);
    // Equilibrium to a mean force ratio of 1e-6 and a geometric nonlinearity ~ strain = 1e-4.
    REQUIRE_CLOSE(r.e2d / 1e9, e, 1e-3);
    REQUIRE(std::abs(r.nu2d - nu) < 1e-3);
    REQUIRE(std::abs(r.moduli.plane_strain.nu - (1 - a) / 4) < 1e-3);
    CHECK(r.points.size() == 4);
    CHECK(r.fit_residual < 1e-3);
  }
}

TEST_CASE("quasi-static and static paths agree on a periodic random packing") {
  const Sample s = random_cell(17, 400);
  for (const double a : {0.0, 0.5}) {
    const ElasticConstants ec = elastic_constants(s, material(a));
    for (const int axis : {0, 1}) {
      QuasiStaticOptions o;
      o.axis = axis;
      const QuasiStaticResult r = quasi_static_periodic(s, material(a), o);
      print(axis ? "random, y" : "random, x", r);
      const PlaneReadings st = uniaxial_stress_moduli(ec.homogenised, axis);
      INFO("kt/kn = " << a << ", axis " << axis << ": static E2/kn = " << st.plane_stress.E / 1e9
                      << ", nu2 = " << st.plane_stress.nu << "; quasi-static " << r.e2d / 1e9
                      << ", " << r.nu2d);
      // Issue 4's acceptance: 1 % in E, 0.01 in nu, in both readings.
      REQUIRE_CLOSE(r.moduli.plane_stress.E, st.plane_stress.E, 0.01);
      REQUIRE_CLOSE(r.moduli.plane_strain.E, st.plane_strain.E, 0.01);
      REQUIRE(std::abs(r.moduli.plane_stress.nu - st.plane_stress.nu) < 0.01);
      REQUIRE(std::abs(r.moduli.plane_strain.nu - st.plane_strain.nu) < 0.01);
    }
  }
}

TEST_CASE("quasi-static and static paths agree on a periodic random packing, ddem") {
  // The static path solves the particle strains with the displacements (one linear problem);
  // the quasi-static one runs them through the explicit stepper's block-Jacobi update. Two
  // independent routes to the same DDEM equilibrium.
  const Sample s = random_cell(17, 400);
  struct Case {
    double kn_over_ep, nu_p;
  };
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const Case c : {Case{1.0, 0.3}, Case{5.0, 0.3}, Case{1.0, 0.5}}) {
      Material m = material(0.5);
      m.model = Model::ddem;
      m.ep = m.kn / c.kn_over_ep;
      m.nu_p = c.nu_p;
      m.plane = plane;
      const ElasticConstants ec = elastic_constants(s, m);
      for (const int axis : {0, 1}) {
        QuasiStaticOptions o;
        o.axis = axis;
        const QuasiStaticResult r = quasi_static_periodic(s, m, o);
        print(axis ? "random ddem, y" : "random ddem, x", r);
        REQUIRE(r.kernel.find("strain") != std::string::npos);
        const PlaneReadings st = uniaxial_stress_moduli(ec.homogenised, axis);
        INFO(to_string(plane) << " particles, kn/Ep = " << c.kn_over_ep << ", nu_p = " << c.nu_p
                              << ", axis " << axis << ": static E2/kn = " << st.plane_stress.E / 1e9
                              << ", nu2 = " << st.plane_stress.nu << "; quasi-static "
                              << r.e2d / 1e9 << ", " << r.nu2d);
        // Issue 4's acceptance: 1 % in E, 0.01 in nu, in both readings (measured: <= 4e-5).
        REQUIRE_CLOSE(r.moduli.plane_stress.E, st.plane_stress.E, 0.01);
        REQUIRE_CLOSE(r.moduli.plane_strain.E, st.plane_strain.E, 0.01);
        REQUIRE(std::abs(r.moduli.plane_stress.nu - st.plane_stress.nu) < 0.01);
        REQUIRE(std::abs(r.moduli.plane_strain.nu - st.plane_strain.nu) < 0.01);
      }
    }
}

TEST_CASE("quasi-static between rigid platens: hexagonal block") {
  // Free sides: the box width is (2 nx + 1) R, but two rows are joined by 2 nx - 1 diagonal
  // bonds where the periodic lattice has 2 nx per 2 nx R: the block carries the bulk stress
  // over an effective width, E2 = E_bulk (2 nx - 1) / (2 nx + 1) (a free-surface effect of
  // O(R / W), stated so that the comparison is exact in the bulk). What remains is the bonded
  // platens' lateral restraint: measured +0.0 .. +1.3 % in E2 for H/W = 2 .. 4 and kt/kn in
  // [0, 1], and up to +0.017 in nu2 from the middle half of the edge layers.
  const int nx = 10, ny = 40;
  const double width_factor = (2.0 * nx - 1) / (2.0 * nx + 1);
  for (const double a : {0.0, 0.5, 1.0}) {
    const QuasiStaticResult r = quasi_static_platens(hex_block(nx, ny), material(a));
    print("platens", r);
    const double e = 2 * std::sqrt(3.0) * (1 + a) / (3 + a) * width_factor, nu = (1 - a) / (3 + a);
    INFO("kt/kn = " << a << ": E2/kn " << r.e2d / 1e9 << " vs " << e << ", nu2 " << r.nu2d
                    << " vs " << nu);
    CHECK(std::abs(r.e2d / 1e9 / e - 1) < 0.02);
    CHECK(std::abs(r.nu2d - nu) < 0.025);
    CHECK(r.points.size() == 4);
    CHECK(r.points.back().axial_strain < 0);  // compression, tension-positive convention
    CHECK(r.points.back().axial_stress < 0);
    if (a < 1) CHECK(r.points.back().lateral_strain > 0);  // the block bulges (nu > 0 for kt < kn)
  }
}

TEST_CASE("quasi-static: input errors") {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = 8;
  p.ny = 8;
  const Sample s = make_hex_lattice(p);
  QuasiStaticOptions o;
  o.strain = -1;
  o.increments = 0;
  try {
    quasi_static_periodic(s, material(0.5), o);
    FAIL("accepted bad options");
  } catch (const InputError& e) {
    CHECK(e.lines().size() == 2);
  }
  CHECK_THROWS_AS(quasi_static_platens(s, material(0.5)), InputError);  // periodic sample
}
