// Elastic constants by static periodic homogenisation (experiment/elastic_constants.hpp):
// design.md §4 closed forms of the hexagonal lattice, scale and numbering invariance, the
// kinematic upper bound on a random packing, and a strip's moduli from its end layers; DDEM:
// the series law of design.md §3 item 5, the Ep -> infinity limit, nu beyond the DEM limit.
#include <catch2/catch.hpp>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numeric>
#include <random>

#include "approx.hpp"
#include "fixtures.hpp"
#include "core/error.hpp"
#include "experiment/elastic_constants.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"
#include "sample/tiling.hpp"

using namespace ddem;

namespace {
Sample hex(int nx = 8, int ny = 8, HexPeriodicity per = HexPeriodicity::xy) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = nx;
  p.ny = ny;
  p.periodicity = per;
  return make_hex_lattice(p);
}
Material material(double a, double kn = 1e9, double rho = 2000) {
  Material m;
  m.kn = kn;
  m.kt = a * kn;
  m.rho_p = rho;
  return m;
}
Sample random_cell(std::uint64_t seed, std::size_t n) {
  RandomPackingParams p;
  p.rmin = 1.003e-4;
  p.rmax = 1.449e-4;
  p.lx = 1;  // n_particles > 0 with scale_radii: only the aspect ratio of the box matters
  p.ly = 1;
  p.porosity = 0.1013;
  p.periodic_x = p.periodic_y = true;
  p.n_particles = n;
  p.seed = seed;
  p.fit = PorosityFit::scale_radii;
  return make_random_packing(p);
}
Sample scaled(const Sample& s, double f) {
  Sample t = s;
  for (auto* v : {&t.x, &t.y, &t.r})
    for (double& e : *v) e *= f;
  t.box.xlo *= f;
  t.box.xhi *= f;
  t.box.ylo *= f;
  t.box.yhi *= f;
  for (Bond& b : t.bonds) b.r0 *= f;
  return t;
}
Sample renumbered(const Sample& s, std::uint64_t seed) {
  std::vector<std::int32_t> perm(s.size());  // new index of old particle k
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937_64 g(seed);
  std::shuffle(perm.begin(), perm.end(), g);
  Sample t = s;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto q = static_cast<std::size_t>(perm[k]);
    t.x[q] = s.x[k];
    t.y[q] = s.y[k];
    t.r[q] = s.r[k];
  }
  for (Bond& b : t.bonds) {
    b.i = perm[static_cast<std::size_t>(b.i)];
    b.j = perm[static_cast<std::size_t>(b.j)];
  }
  normalise_bonds(t);
  return t;
}
}  // namespace

TEST_CASE("elastic constants: periodic hexagonal lattice, design.md §4 closed forms") {
  const double sqrt3 = std::sqrt(3.0);
  for (const double a : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const ElasticConstants ec = elastic_constants(hex(), material(a));
    const ElasticModuli& h = ec.homogenised;
    INFO("kt/kn = " << a);
    // Direct solve of a ~200-dof SPD system and O(10^2)-term stress sums: round-off ~1e-14.
    const double tol = 1e-10, kn = 1e9;
    // K here is the 2D (areal) bulk modulus (s_xx + s_yy) / 2 = K (e_xx + e_yy) =
    // (C11 + C12) / 2 of the isotropic lattice, the convention design.md §4 uses.
    REQUIRE_CLOSE(h.bulk / kn, sqrt3 / 2, tol);
    REQUIRE_CLOSE(h.shear / kn, sqrt3 / 4 * (1 + a), tol);
    REQUIRE_CLOSE(h.isotropic.plane_stress.E / kn, 2 * sqrt3 * (1 + a) / (3 + a), tol);
    REQUIRE(test::close(h.isotropic.plane_stress.nu, (1 - a) / (3 + a), tol, 1));
    REQUIRE(test::close(h.isotropic.plane_strain.nu, (1 - a) / 4, tol, 1));
    // plane strain E = E2 (1 - nu^2) with nu = (1 - a)/4
    const double nu = (1 - a) / 4;
    REQUIRE_CLOSE(h.isotropic.plane_strain.E / kn, 2 * sqrt3 * (1 + a) / (3 + a) * (1 - nu * nu), tol);
    // Hexagonal symmetry: isotropic in-plane stiffness.
    REQUIRE_CLOSE(h.c11, h.c22, tol);
    REQUIRE(test::close(h.c16, 0, tol, kn));
    REQUIRE(test::close(h.c26, 0, tol, kn));
    CHECK(h.anisotropy < 1e-12);
    // The lattice is centro-symmetric: the affine field is exact, so the kinematic estimate
    // (theta = 0, equal to the equilibrium rotation for symmetric strains) is the same tensor.
    REQUIRE_CLOSE(ec.kinematic.c11, h.c11, tol);
    REQUIRE_CLOSE(ec.kinematic.c66, h.c66, tol);
    REQUIRE(test::close(ec.kinematic.c12, h.c12, tol, kn));
    CHECK(ec.mean_coordination == 6);
    CHECK(ec.n_dofs == ec.n_particles * (a > 0 ? 3 : 2) - 2);
    CHECK_FALSE(ec.modes.anchor < 0);
    REQUIRE_CLOSE(ec.porosity, 1 - M_PI / (2 * sqrt3), 1e-12);  // the hexagonal packing fraction
  }
}

TEST_CASE("elastic constants: E/kn and nu do not depend on kn, rho_p or the length scale") {
  const Sample s = random_cell(3, 300);
  struct Change {
    const char* what;
    double length, kn, rho;
  };
  const Change changes[] = {{"kn x 3000", 1, 3e12, 2000},
                            {"rho_p x 3.5", 1, 1e9, 7e3},
                            {"lengths x 1e-3", 1e-3, 1e9, 2000},
                            {"all three", 1e-3, 3e12, 7e3}};
  for (const double a : {0.0, 0.5}) {
    const ElasticConstants ref = elastic_constants(s, material(a));
    for (const Change& c : changes) {
      const ElasticConstants other = elastic_constants(scaled(s, c.length), material(a, c.kn, c.rho));
      INFO("kt/kn = " << a << ", " << c.what);
      // Linear problem: all stiffnesses scale with kn and the lengths cancel; only round-off
      // (a few ulps per operation, amplified by the condition number ~1e4) differs.
      const double tol = 1e-10;
      const ElasticModuli &p = ref.homogenised, &q = other.homogenised;
      REQUIRE_CLOSE(q.isotropic.plane_stress.E / c.kn, p.isotropic.plane_stress.E / 1e9, tol);
      REQUIRE_CLOSE(q.isotropic.plane_stress.nu, p.isotropic.plane_stress.nu, tol);
      REQUIRE_CLOSE(q.isotropic.plane_strain.E / c.kn, p.isotropic.plane_strain.E / 1e9, tol);
      REQUIRE_CLOSE(q.isotropic.plane_strain.nu, p.isotropic.plane_strain.nu, tol);
      REQUIRE_CLOSE(q.c12 / c.kn, p.c12 / 1e9, tol);
      REQUIRE_CLOSE(q.anisotropy, p.anisotropy, 1e-8);  // a difference of nearly equal terms
      REQUIRE_CLOSE(other.porosity, ref.porosity, tol);
      REQUIRE_CLOSE(other.bulk_density / c.rho, ref.bulk_density / 2000, tol);
    }
  }
}

TEST_CASE("elastic constants: renumbering the particles changes nothing") {
  const Sample s = random_cell(5, 300);
  for (const double a : {0.0, 0.5}) {
    const ElasticConstants ref = elastic_constants(s, material(a));
    const ElasticConstants other = elastic_constants(renumbered(s, 99), material(a));
    INFO("kt/kn = " << a);
    // Another anchor and elimination order: the same linear problem, round-off only.
    const double tol = 1e-10, kn = 1e9;
    const ElasticModuli &p = ref.homogenised, &q = other.homogenised;
    REQUIRE_CLOSE(q.c11, p.c11, tol);
    REQUIRE_CLOSE(q.c22, p.c22, tol);
    REQUIRE_CLOSE(q.c12, p.c12, tol);
    REQUIRE_CLOSE(q.c66, p.c66, tol);
    REQUIRE(test::close(q.c16, p.c16, tol, kn));
    REQUIRE(test::close(q.c26, p.c26, tol, kn));
    CHECK(other.modes.dangling_particles.size() == ref.modes.dangling_particles.size());
  }
}

TEST_CASE("elastic constants: a random packing falls below its kinematic estimate") {
  const Sample s = random_cell(7, 400);
  for (const double a : {0.0, 0.25, 1.0}) {
    const ElasticConstants ec = elastic_constants(s, material(a));
    const ElasticModuli &h = ec.homogenised, &v = ec.kinematic;
    INFO("kt/kn = " << a << ": E/kn = " << h.isotropic.plane_stress.E / 1e9 << " (kinematic "
                    << v.isotropic.plane_stress.E / 1e9 << "), nu = " << h.isotropic.plane_stress.nu
                    << ", Z = " << ec.mean_coordination << ", anisotropy " << h.anisotropy);
    CHECK(h.isotropic.plane_stress.E < v.isotropic.plane_stress.E);
    CHECK(h.isotropic.plane_strain.E < v.isotropic.plane_strain.E);
    CHECK(h.bulk < v.bulk);
    CHECK(h.shear < v.shear);
    // The difference is real relaxation, not round-off: design.md §4, "strongly at small kt/kn".
    CHECK(h.isotropic.plane_stress.E < 0.95 * v.isotropic.plane_stress.E);
    // Nearly isotropic at this size, but not exactly.
    CHECK(h.anisotropy < 0.1);
    CHECK(ec.mean_coordination > 4);
    REQUIRE_CLOSE(ec.porosity, 0.1013, 1e-12);  // scale_radii makes it exact
  }
}

TEST_CASE("elastic constants: input errors") {
  CHECK_THROWS_AS(elastic_constants(hex(6, 4, HexPeriodicity::y_only), material(0.5)), InputError);
  CHECK_THROWS_AS(strip_moduli(hex(), material(0.5)), InputError);  // periodic in x
}

TEST_CASE("strip moduli: a hexagonal strip sheared between its end layers") {
  const double sqrt3 = std::sqrt(3.0), kn = 1e9;
  for (const double a : {0.0, 0.25, 0.5, 1.0}) {
    const double k = sqrt3 / 2 * kn, mu = sqrt3 / 4 * (1 + a) * kn;
    // End layers moved with the affine field, rotations included: the affine field is the exact
    // equilibrium of this centro-symmetric lattice, so there is NO end-layer effect and the
    // reactions give the closed form to round-off.
    const StripModuli sm = strip_moduli(hex(12, 8, HexPeriodicity::y_only), material(a));
    INFO("kt/kn = " << a);
    CHECK(sm.left.size() == 8);  // one zigzag column: 8 rows, one disc each
    CHECK(sm.right.size() == 8);
    REQUIRE_CLOSE(sm.c11, k + mu, 1e-10);
    REQUIRE_CLOSE(sm.c66, mu, 1e-10);
    REQUIRE(test::close(sm.c12, k - mu, 1e-10, kn));
    REQUIRE_CLOSE(sm.isotropic.plane_stress.E / kn, 2 * sqrt3 * (1 + a) / (3 + a), 1e-10);
  }
  // Free end-layer rotations (kt > 0): the end discs miss part of their neighbourhood, so their
  // moment balance gives another rotation than the field's spin: a perturbation confined to the
  // end columns, hence an error in mu of order (column width / strip length) = O(1 / nx).
  // It falls with the strip length as 1/nx (each doubling at least halves it, within 20 %).
  StripOptions free_rot;
  free_rot.prescribe_rotation = false;
  double previous = 0;
  for (const int nx : {8, 16, 32}) {
    const double a = 0.5, mu = sqrt3 / 4 * (1 + a) * kn;
    const StripModuli sm = strip_moduli(hex(nx, 8, HexPeriodicity::y_only), material(a), free_rot);
    const double err = std::abs(sm.c66 / mu - 1);
    INFO("nx = " << nx << ": free-rotation end-layer effect on mu " << err);
    CHECK(err < 1.0 / nx);  // at most one column's worth: 2R / (2R nx)
    if (previous > 0) CHECK(err < 0.6 * previous);
    previous = err;
  }
}

TEST_CASE("strip moduli: a random strip's moduli approach the periodic cell's") {
  // A strip made of 3 x 1 copies of a periodic cell (walled in x: the bonds crossing x are
  // dropped) is the same medium as the cell, so its own moduli from rigid end layers differ from
  // the cell's only by the end-layer effect: the rigid layers suppress the non-affine relaxation
  // within a few diameters d of the ends, an error of order (a few d) / Lx (C_voigt - C) / C.
  // Here Lx ~ 60 d; measured: c66 +0.07 %, c11 +0.36 %, c12 -0.6 % (seed 21).
  const Sample cell = random_cell(21, 400);
  const ElasticConstants ec = elastic_constants(cell, material(0.5));
  Sample strip = tile(cell, 3, 1);
  strip.box.periodic_x = false;
  std::vector<Bond> kept;
  for (const Bond& b : strip.bonds)
    if (b.img_x == 0) kept.push_back(b);
  strip.bonds = kept;
  const StripModuli sm = strip_moduli(strip, material(0.5));
  INFO("strip c66 = " << sm.c66 << ", c11 = " << sm.c11 << ", c12 = " << sm.c12
                      << "; periodic cell c66 = " << ec.homogenised.c66 << ", c11 = "
                      << ec.homogenised.c11 << ", c12 = " << ec.homogenised.c12);
  CHECK(std::abs(sm.c66 / ec.homogenised.c66 - 1) < 0.02);
  CHECK(std::abs(sm.c11 / ec.homogenised.c11 - 1) < 0.03);
  CHECK(std::abs(sm.c12 / ec.homogenised.c12 - 1) < 0.05);
  // The rigid layers only stiffen (they constrain the relaxation).
  CHECK(sm.c66 > ec.homogenised.c66);
  CHECK(sm.c11 > ec.homogenised.c11);
}

TEST_CASE("elastic constants: 10^4 discs, tiled cells give the cell's own stiffness", "[slow]") {
  const Sample cell = random_cell(1, 2500);
  const Sample big = tile(cell, 2, 2);
  REQUIRE(big.size() == 10000);
  for (const double a : {0.0, 0.5}) {
    const ElasticConstants ec = elastic_constants(big, material(a));
    std::cout << "static homogenisation of " << big.size() << " discs, kt/kn = " << a << " ("
              << ec.n_dofs << " dofs, " << ec.factor_nonzeros << " nonzeros in L): assembly "
              << ec.assembly_seconds << " s, factorisation " << ec.factorisation_seconds
              << " s, 3 solves " << ec.solve_seconds << " s, total " << ec.wall_seconds << " s\n";
    // Its time is a benchmark figure (ddem bench: static path), not a test: printed only.
    // Tiling 2 x 2 copies of a cell gives the cell's own stiffness (the same periodic medium).
    const ElasticConstants small = elastic_constants(cell, material(a));
    REQUIRE_CLOSE(ec.homogenised.c11, small.homogenised.c11, 1e-9);  // round-off, 3e4-dof solve
    REQUIRE_CLOSE(ec.homogenised.c66, small.homogenised.c66, 1e-9);
  }
}

// ---- DDEM (design.md §3): the particle strains solved with the displacements ----------------

namespace {
Material ddem_material(double a, double kn_over_ep, double nu_p, Plane plane,
                       ParticleArea area = ParticleArea::particle) {
  Material m = material(a);
  m.model = Model::ddem;
  m.ep = m.kn / kn_over_ep;
  m.nu_p = nu_p;
  m.plane = plane;
  m.particle_area = area;
  return m;
}
using Voigt3 = std::array<double, 9>;  // row-major 3x3
Voigt3 stiffness(const ElasticModuli& c) {
  return {c.c11, c.c12, c.c16, c.c12, c.c22, c.c26, c.c16, c.c26, c.c66};
}
using test::inverse;
// S_DEM of the hexagonal lattice (design.md §4): K = (sqrt3/2) kn, mu = (sqrt3/4)(kn + kt).
Voigt3 hex_dem_compliance(double kn, double kt) {
  const double kb = std::sqrt(3.0) / 2 * kn, mu = std::sqrt(3.0) / 4 * (kn + kt);
  return inverse({kb + mu, kb - mu, 0, kb - mu, kb + mu, 0, 0, 0, mu});
}
}  // namespace

TEST_CASE("elastic constants, ddem: hexagonal lattice series law S = S_DEM + S_p / (1 - n)") {
  const Sample cell = hex();
  const double porosity = compute_stats(cell).porosity;
  double worst = 0;
  int cases = 0;
  for (const ParticleArea area : {ParticleArea::particle, ParticleArea::porosity_scaled})
    for (const Plane plane : {Plane::plane_stress, Plane::plane_strain})
      for (const double a : {0.0, 0.5, 1.0})
        for (const double k : {0.1, 1.0, 5.0})
          for (const double nu : {0.25, 0.45, 0.5}) {
            const Material m = ddem_material(a, k, nu, plane, area);
            const ElasticConstants ec = elastic_constants(cell, m);
            const Voigt3 s_dem = hex_dem_compliance(m.kn, m.kt);
            const Mat3 s_p = particle_compliance(m.ep, m.nu_p, plane);
            // design.md §3 item 5: the particle stress is the cell stress / (1 - n) with the
            // particle's own area, the cell stress itself with the porosity-scaled one.
            const double f = area == ParticleArea::particle ? 1 / (1 - porosity) : 1.0;
            const Voigt3 s_macro = inverse(stiffness(ec.homogenised));
            INFO(to_string(area) << ", " << to_string(plane) << ", kt/kn = " << a
                                 << ", kn/Ep = " << k << ", nu_p = " << nu);
            CHECK(ec.strain_rank == (plane == Plane::plane_strain && nu == 0.5 ? 2 : 3));
            for (int q = 0; q < 9; ++q) {
              const double expected = s_dem[static_cast<std::size_t>(q)] +
                                      f * s_p[static_cast<std::size_t>(q)];
              INFO("Voigt entry " << q << ": " << s_macro[static_cast<std::size_t>(q)] << " vs "
                                  << expected);
              // Direct solve of ~600 dofs and 3x3 inverses: round-off (~1e-14); entries that
              // vanish by symmetry are compared with S11.
              const double got = s_macro[static_cast<std::size_t>(q)];
              REQUIRE(test::close(got, expected, 1e-10, std::abs(s_macro[0])));
              worst = std::max(worst, std::abs(got - expected) / std::abs(s_macro[0]));
            }
            // The uniform-strain estimate is exact here (affine centres, equal particle strains).
            REQUIRE_CLOSE(ec.kinematic.c11, ec.homogenised.c11, 1e-10);
            REQUIRE_CLOSE(ec.kinematic.c66, ec.homogenised.c66, 1e-10);
            REQUIRE(test::close(ec.kinematic.c12, ec.homogenised.c12, 1e-10, ec.homogenised.c11));
            ++cases;
          }
  std::cout << "ddem series law on the hexagonal lattice: " << cases
            << " cases, largest |S - S_series| / S11 = " << worst << "\n";
  CHECK(cases == 108);
}

TEST_CASE("elastic constants, ddem: Ep -> infinity gives the DEM constants") {
  const double sqrt3 = std::sqrt(3.0);
  const Sample rnd = random_cell(3, 300);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double a : {0.0, 0.5, 1.0}) {
      INFO(to_string(plane) << ", kt/kn = " << a);
      const Material m = ddem_material(a, 1e-12, 0.3, plane);
      // Hexagonal lattice: design.md §4 closed forms. The particles add a compliance 1e-12 of
      // the bonds'; the solve is round-off (~1e-14).
      const ElasticConstants h = elastic_constants(hex(), m);
      REQUIRE_CLOSE(h.homogenised.isotropic.plane_stress.E / 1e9, 2 * sqrt3 * (1 + a) / (3 + a),
                    1e-10);
      REQUIRE(test::close(h.homogenised.isotropic.plane_stress.nu, (1 - a) / (3 + a), 1e-10, 1));
      REQUIRE(test::close(h.homogenised.isotropic.plane_strain.nu, (1 - a) / 4, 1e-10, 1));
      // Random packing: the DEM result of the same sample.
      const ElasticConstants d = elastic_constants(rnd, material(a));
      const ElasticConstants dd = elastic_constants(rnd, m);
      for (const Plane reading : {Plane::plane_strain, Plane::plane_stress}) {
        REQUIRE_CLOSE(dd.reading(reading).E, d.reading(reading).E, 1e-10);
        REQUIRE(test::close(dd.reading(reading).nu, d.reading(reading).nu, 1e-10, 1));
      }
      REQUIRE_CLOSE(dd.kinematic.c11, d.kinematic.c11, 1e-10);
    }
}

TEST_CASE("elastic constants, ddem: random packing below its kinematic estimate, softer than DEM") {
  const Sample s = random_cell(7, 400);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double a : {0.0, 0.5}) {
      const Material m = ddem_material(a, 1.0, 0.3, plane);
      const ElasticConstants dd = elastic_constants(s, m);
      const ElasticConstants d = elastic_constants(s, material(a));
      const ElasticModuli &h = dd.homogenised, &v = dd.kinematic;
      INFO(to_string(plane) << ", kt/kn = " << a << ": E/kn = " << h.isotropic.plane_stress.E / 1e9
                            << " (kinematic " << v.isotropic.plane_stress.E / 1e9 << ", DEM "
                            << d.homogenised.isotropic.plane_stress.E / 1e9 << ")");
      CHECK(h.bulk < v.bulk);
      CHECK(h.shear < v.shear);
      CHECK(h.isotropic.plane_stress.E < v.isotropic.plane_stress.E);
      CHECK(h.isotropic.plane_stress.E < d.homogenised.isotropic.plane_stress.E);
      CHECK(v.isotropic.plane_stress.E < d.kinematic.isotropic.plane_stress.E);
    }
}

TEST_CASE("elastic constants, ddem: nu beyond the DEM limit needs nu_p above it") {
  // Hexagonal lattice (design.md §3 item 5, exact): nu is a weighted mean of nu_DEM and nu_p in
  // either reading, moving to nu_p as kn/Ep grows. The DEM limit is the kt = 0 value: nu = 1/3
  // (plane stress reading), 1/4 (plane strain).
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress}) {
    const double limit = plane == Plane::plane_strain ? 0.25 : 1.0 / 3.0;
    for (const double a : {0.0, 0.5, 1.0}) {
      const double nu_dem = elastic_constants(hex(), material(a)).reading(plane).nu;
      for (const double nu_p : {0.2, 0.45}) {
        double previous = nu_dem;
        for (const double k : {0.1, 1.0, 5.0, 100.0}) {
          const double nu =
              elastic_constants(hex(), ddem_material(a, k, nu_p, plane)).reading(plane).nu;
          INFO(to_string(plane) << ", kt/kn = " << a << ", nu_p = " << nu_p << ", kn/Ep = " << k
                                << ": nu = " << nu << " (DEM " << nu_dem << ")");
          CHECK(nu >= std::min(nu_dem, nu_p));
          CHECK(nu <= std::max(nu_dem, nu_p));
          CHECK(std::abs(nu - nu_p) < std::abs(previous - nu_p));  // monotone towards nu_p
          if (nu_p < limit) CHECK(nu < limit);  // no way beyond the limit without nu_p above it
          previous = nu;
        }
        if (nu_p > limit) CHECK(previous > limit);
      }
    }
  }
  // A random packing of 400 discs: its own DEM limit (kt = 0) is well above the lattice's
  // (non-affine relaxation softens the shear), 0.33 in the plane strain reading. With kt > 0
  // DDEM behaves like the lattice: nu moves to nu_p and passes the packing's DEM limit when
  // nu_p is above it. (kt = 0 is different: particles loaded by normal forces only; then nu need
  // not tend to nu_p; see the report.)
  const Sample s = random_cell(7, 400);
  const Plane pe = Plane::plane_strain;
  const double limit = elastic_constants(s, material(0.0)).reading(pe).nu;
  for (const double a : {0.5, 1.0}) {
    const double nu_dem = elastic_constants(s, material(a)).reading(pe).nu;
    std::cout << "ddem nu, random packing of 400, plane strain, kt/kn = " << a << " (DEM nu = "
              << nu_dem << ", DEM limit of the packing " << limit << "), nu_p = 0.45:";
    double previous = nu_dem;
    for (const double k : {0.1, 1.0, 5.0, 100.0}) {
      const double nu = elastic_constants(s, ddem_material(a, k, 0.45, pe)).reading(pe).nu;
      std::cout << " kn/Ep = " << k << ": " << nu << ";";
      INFO("kt/kn = " << a << ", kn/Ep = " << k << ": nu = " << nu);
      CHECK(nu > previous);
      CHECK(nu < 0.45);
      previous = nu;
    }
    std::cout << "\n";
    CHECK(previous > limit);
    CHECK(previous > 0.44);  // kn/Ep = 100: within 0.01 of nu_p
  }
}

TEST_CASE("strip moduli, ddem: a hexagonal strip approaches the periodic series law") {
  // The end-layer particles have half a neighbourhood, so their strains differ from the bulk's:
  // an end effect confined to the end columns, O(1 / nx), with the affine centres exact again
  // only as Ep -> infinity.
  const Material m = ddem_material(0.5, 1.0, 0.3, Plane::plane_strain);
  const ElasticConstants cell = elastic_constants(hex(), m);
  double previous = 1;
  for (const int nx : {8, 16, 32}) {
    const StripModuli sm = strip_moduli(hex(nx, 8, HexPeriodicity::y_only), m);
    const double err = std::max(std::abs(sm.c11 / cell.homogenised.c11 - 1),
                                std::abs(sm.c66 / cell.homogenised.c66 - 1));
    INFO("nx = " << nx << ": strip c11 " << sm.c11 << ", c66 " << sm.c66 << " vs cell "
                 << cell.homogenised.c11 << ", " << cell.homogenised.c66 << ": " << err);
    CHECK(err < 2.0 / nx);
    CHECK(err < 0.6 * previous);
    previous = err;
  }
}

TEST_CASE("strip moduli and the kinematic estimate from a System: the same bits as from the sample") {
  // A wave point builds one System and reads its predictions from it (experiment/wave.cpp);
  // the System overloads must compute exactly what the sample ones do, also after the System
  // has moved (they read its reference configuration).
  RandomPackingParams p = test::seed_packing(0.006, 0.003, false);
  const Sample s = make_random_packing(p);
  for (const Material& m :
       {test::dem_material(0.5), test::dem_material(0.0),
        test::ddem_material(0.5, 5, 0.3, Plane::plane_strain, StrainScheme::block_jacobi)}) {
    System sys(s, m);
    for (std::size_t i = 0; i < sys.n_particles(); ++i) sys.x[i] += 1e-7 * static_cast<double>(i % 7);
    const StripModuli a = strip_moduli(s, m), b = strip_moduli(sys);
    CHECK(a.c11 == b.c11);
    CHECK(a.c66 == b.c66);
    CHECK(a.c12 == b.c12);
    CHECK(a.ux_c11 == b.ux_c11);
    const ElasticModuli ka = kinematic_estimate(s, m), kb = kinematic_estimate(sys);
    CHECK(ka.c11 == kb.c11);
    CHECK(ka.c66 == kb.c66);
    CHECK(ka.c12 == kb.c12);
  }
}
