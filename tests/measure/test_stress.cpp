// Love–Weber average stress (measure/stress.hpp) on a periodic hexagonal lattice under affine
// strains, against the closed forms of design.md §4 (K = (sqrt 3 / 2) kn, mu = (sqrt 3 / 4)
// (kn + kt)), in Pa per unit thickness, tension positive.
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "measure/stress.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/system.hpp"

using namespace ddem;

namespace {
Sample hex(HexPeriodicity per = HexPeriodicity::xy) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = 8;
  p.ny = 8;
  p.periodicity = per;
  return make_hex_lattice(p);
}
Material material(double a, double thickness) {
  Material m;
  m.kn = 1e9;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  m.thickness = thickness;
  return m;
}
// Moves every particle and the cell with x = (I + G) X and rotates the discs by `spin`.
void deform_affinely(System& s, const CellGradient& g, double spin) {
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    s.x[i] = s.x0[i] + g.xx * s.x0[i] + g.xy * s.y0[i];
    s.y[i] = s.y0[i] + g.yx * s.x0[i] + g.yy * s.y0[i];
    if (s.has_rotation()) {
      s.theta[i] = spin;
      s.cos_theta[i] = std::cos(spin);
      s.sin_theta[i] = std::sin(spin);
    }
  }
  s.set_cell(g);
}
}  // namespace

TEST_CASE("average stress: the reference state is stress free") {
  System s(hex(), material(0.5, 1));
  const Stress2 sig = average_stress(s);
  // Bond overlaps are r0 - |d| ~ 1e-16 r0 (stress free to round-off): stress ~ kn 1e-16.
  CHECK(std::abs(sig.xx) < 1e-5);
  CHECK(std::abs(sig.yy) < 1e-5);
  CHECK(std::abs(sig.xy) < 1e-5);
}

TEST_CASE("average stress: exact isotropic expansion of the hexagonal lattice") {
  // Every bond stretched by (1 + e) with no slip: f_i = kn t r0 e n, l = r0 (1 + e) n, A =
  // (1 + e)^2 A0, 3 bonds per disc of area 2 sqrt3 R^2, sum n n = (3/2) I per disc:
  //   sigma = sqrt 3 kn e / (1 + e) I  (exactly; the linear part is 2 K e).
  for (const double a : {0.0, 0.5}) {
    for (const double t : {1.0, 0.01}) {
      for (const double e : {1e-6, 1e-3, -2e-3}) {
        System s(hex(), material(a, t));
        CellGradient g;
        g.xx = g.yy = e;
        deform_affinely(s, g, 0);
        const Stress2 sig = average_stress(s);
        const double expected = std::sqrt(3.0) * 1e9 * e / (1 + e);
        INFO("kt/kn = " << a << ", t = " << t << ", e = " << e);
        // ~10^2 bond terms each with a relative round-off of ~1e-16 / |e| in its overlap.
        REQUIRE_CLOSE(sig.xx, expected, 1e-8);
        REQUIRE_CLOSE(sig.yy, expected, 1e-8);
        CHECK(std::abs(sig.xy) < 1e-8 * std::abs(expected));
      }
    }
  }
}

TEST_CASE("average stress: small affine strains give the hexagonal closed form, tension positive") {
  const double sqrt3 = std::sqrt(3.0);
  for (const double a : {0.0, 0.25, 1.0}) {
    const double kn = 1e9, k = sqrt3 / 2 * kn, mu = sqrt3 / 4 * (kn + a * kn);
    const double eps = 1e-7;
    // The discs rotate with the field's spin (their equilibrium rotation in this
    // centro-symmetric lattice, design.md §4); a rigid rotation adds no stress.
    struct Case {
      CellGradient g;
      double sxx, syy, sxy;
    };
    const Case cases[] = {
        {{eps, 0, 0, 0}, (k + mu) * eps, (k - mu) * eps, 0},        // uniaxial strain xx
        {{0, 0, 0, eps}, (k - mu) * eps, (k + mu) * eps, 0},        // uniaxial strain yy
        {{0, eps / 2, eps / 2, 0}, 0, 0, mu * eps},                 // pure shear, gamma = eps
        {{0, 0, eps, 0}, 0, 0, mu * eps},                           // simple shear u_y = eps x
        {{0, -eps, eps, 0}, 0, 0, 0},                               // rigid rotation
    };
    for (const auto& c : cases) {
      System s(hex(), material(a, 1));
      deform_affinely(s, c.g, 0.5 * (c.g.yx - c.g.xy));
      const Stress2 sig = average_stress(s);
      INFO("kt/kn = " << a << ", G = (" << c.g.xx << ", " << c.g.xy << "; " << c.g.yx << ", "
                      << c.g.yy << ")");
      // Relative error O(eps) = 1e-7 from the geometric nonlinearity, plus ~1e-9 round-off in
      // the overlaps (1e-16 / eps); zero entries are compared with the stress scale kn eps.
      const double tol = 1e-6, scale = kn * eps;
      REQUIRE(test::close(sig.xx, c.sxx, tol, scale));
      REQUIRE(test::close(sig.yy, c.syy, tol, scale));
      REQUIRE(test::close(sig.xy, c.sxy, tol, scale));
    }
  }
}

TEST_CASE("average stress: area rule of a strip periodic in y only") {
  System s(hex(HexPeriodicity::y_only), material(0.5, 1));
  REQUIRE_CLOSE(love_weber_area(s), s.box.area(), test::kRoundOff);  // exact at G = 0
  CellGradient g;
  g.yy = 1e-3;
  s.set_cell(g);
  // The walled axis keeps its box length; the periodic one follows the cell: Lx (1 + g.yy) Ly.
  REQUIRE_CLOSE(love_weber_area(s), s.box.lx() * s.box.ly() * (1 + 1e-3), test::kRoundOff);
}
