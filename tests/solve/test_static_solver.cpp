// Linear static solver (solve/static_solver.hpp): periodic homogenisation of the hexagonal
// lattice against design.md §4, first-order agreement with the nonlinear System, zero-energy
// modes (dangling discs, kt = 0 rotations, floppy clusters) and prescribed displacements.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>

#include "approx.hpp"
#include "fixtures.hpp"
#include "core/error.hpp"
#include "measure/stress.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/bonding.hpp"
#include "sample/random_packing.hpp"
#include "solve/static_solver.hpp"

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
Material material(double a) {
  Material m;
  m.kn = 1e9;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  return m;
}
using test::strain;
using test::small_random;
}  // namespace

TEST_CASE("static solver: periodic hexagonal lattice, closed-form stiffness columns") {
  const double sqrt3 = std::sqrt(3.0);
  for (const double a : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const Sample s = hex();
    const StaticSolver solver(s, material(a));
    const double kn = 1e9, k = sqrt3 / 2 * kn, mu = sqrt3 / 4 * (1 + a) * kn;
    const auto sol = solver.solve({StaticLoad{strain(0), {}, {}, {}},
                                   StaticLoad{strain(1), {}, {}, {}},
                                   StaticLoad{strain(2), {}, {}, {}}});
    INFO("kt/kn = " << a);
    // A direct solve of a well-conditioned SPD system of ~200 dofs: round-off ~1e-14 relative;
    // entries that vanish are compared with the modulus scale kn.
    const double tol = 1e-10;
    REQUIRE_CLOSE(sol[0].stress.xx, k + mu, tol);
    REQUIRE(test::close(sol[0].stress.yy, k - mu, tol, kn));  // k - mu = 0 at kt = kn
    REQUIRE(test::close(sol[0].stress.xy, 0, tol, kn));
    REQUIRE_CLOSE(sol[1].stress.yy, k + mu, tol);
    REQUIRE(test::close(sol[1].stress.xx, k - mu, tol, kn));
    REQUIRE_CLOSE(sol[2].stress.xy, mu, tol);
    REQUIRE(test::close(sol[2].stress.xx, 0, tol, kn));
    const ZeroEnergyModes& m = solver.modes();
    CHECK(m.dangling_particles.empty());
    CHECK(m.isolated_particles.empty());
    CHECK(m.rigid_translations == 2);
    CHECK(m.anchor == 0);
    CHECK(m.free_rotations == (a == 0 ? s.size() : 0));
    CHECK(solver.n_dofs() == s.size() * (a == 0 ? 2 : 3) - 2);
  }
}

TEST_CASE("static solver: linear stress = average_stress of the displaced System to first order") {
  const Sample s = small_random(11);
  for (const double a : {0.0, 0.5}) {
    const Material m = material(a);
    StaticSolver solver(s, m);  // kt = 0 included: this packing is rigid as a central network
    for (int k = 0; k < 3; ++k) {
      const double eps = 1e-7;
      const StaticSolution lin = solver.solve(StaticLoad{strain(k, eps), {}, {}, {}});
      System sys(s, m);
      apply_solution(lin, sys);
      const Stress2 nl = average_stress(sys);
      INFO("kt/kn = " << a << ", strain " << k);
      // First order in eps = 1e-7 (relative error ~ eps times the fluctuation gradient, << 1e-4)
      // plus overlap round-off 1e-16 / (eps * r0 / r0) ~ 1e-9; scale: kn eps.
      const double tol = 1e-4, scale = m.kn * eps;
      REQUIRE(test::close(nl.xx, lin.stress.xx, tol, scale));
      REQUIRE(test::close(nl.yy, lin.stress.yy, tol, scale));
      REQUIRE(test::close(nl.xy, lin.stress.xy, tol, scale));
      // ... and the displaced System is in equilibrium to the same order: every unbalanced
      // force is << kn eps r.
      double fmax = 0;
      for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
        const BondResponse f = sys.evaluate_bond(b);
        fmax = std::max(fmax, std::hypot(f.fx, f.fy));
      }
      std::vector<double> fx(sys.n_particles(), 0), fy(sys.n_particles(), 0);
      for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
        const BondResponse f = sys.evaluate_bond(b);
        fx[static_cast<std::size_t>(sys.bi[b])] += f.fx;
        fy[static_cast<std::size_t>(sys.bi[b])] += f.fy;
        fx[static_cast<std::size_t>(sys.bj[b])] -= f.fx;
        fy[static_cast<std::size_t>(sys.bj[b])] -= f.fy;
      }
      double rmax = 0;
      for (std::size_t i = 0; i < sys.n_particles(); ++i) rmax = std::max(rmax, std::hypot(fx[i], fy[i]));
      // Nonlinear residual ~ eps * bond force; round-off ~ 1e-9 of it.
      CHECK(rmax < 1e-4 * fmax);
    }
  }
}

TEST_CASE("static solver: dangling discs are removed iteratively and reported") {
  // A periodic lattice with a two-disc chain hanging off it: disc A bonded to one lattice disc,
  // disc B bonded only to A. Both dangle (B first, then A) and carry no force.
  Sample s = hex();
  const double r = 1e-4;
  const std::int32_t n0 = static_cast<std::int32_t>(s.size());
  // Put A, B in a hole: remove nothing, just add them with bonds by index (geometry only needs
  // r0 = |d|: place them at distinct points and set r0 from the branch).
  const double ax = s.x[0] + 0.3 * r, ay = s.y[0] + 0.9 * r;  // near disc 0 (inside the cell)
  s.x.push_back(ax);
  s.y.push_back(ay);
  s.r.push_back(0.2 * r);
  s.x.push_back(ax + 0.3 * r);
  s.y.push_back(ay + 0.1 * r);
  s.r.push_back(0.2 * r);
  auto add_bond = [&](std::int32_t i, std::int32_t j) {
    Bond b;
    b.i = i;
    b.j = j;
    b.r0 = std::hypot(s.x[static_cast<std::size_t>(j)] - s.x[static_cast<std::size_t>(i)],
                      s.y[static_cast<std::size_t>(j)] - s.y[static_cast<std::size_t>(i)]);
    s.bonds.push_back(b);
  };
  add_bond(0, n0);
  add_bond(n0, n0 + 1);
  normalise_bonds(s);
  for (const double a : {0.0, 0.5}) {
    const StaticSolver solver(s, material(a));
    const ZeroEnergyModes& m = solver.modes();
    REQUIRE(m.dangling_particles == std::vector<std::int32_t>{n0, n0 + 1});
    CHECK(m.removed_bonds == 2);
    CHECK(m.active_particles == s.size() - 2);
    // The lattice's stiffness is unchanged (closed form K + mu), and the removed discs follow
    // their neighbour so that the whole System is in equilibrium with unstressed chain bonds.
    const StaticSolution sol = solver.solve(StaticLoad{strain(0, 1e-7), {}, {}, {}});
    const double k = std::sqrt(3.0) / 2 * 1e9, mu = std::sqrt(3.0) / 4 * (1 + a) * 1e9;
    REQUIRE_CLOSE(sol.stress.xx, (k + mu) * 1e-7, 1e-10);  // direct solve: round-off only
    System sys(s, material(a));
    apply_solution(sol, sys);
    for (std::size_t b = 0; b < sys.n_bonds(); ++b)
      if (sys.bj[b] >= n0) {
        const BondResponse f = sys.evaluate_bond(b);
        // second order in the 1e-7 strain: |f| << kn * 1e-7 * r
        CHECK(std::hypot(f.fx, f.fy) < 1e-6 * 1e9 * 1e-7 * r);
      }
  }
}

TEST_CASE("static solver: a load-free mechanism is deflated and reported, the moduli are unchanged") {
  // kt = 0 and a pair of discs (A, B) bonded to each other and each to one lattice disc: a
  // three-bar chain between lattice discs 0 and 1, with one zero-energy mode (kt = 0) that no
  // degree rule sees (A and B have two bonds each). It carries no load: the lattice's moduli.
  Sample s = hex();
  const double r = 1e-4;
  const auto n0 = static_cast<std::int32_t>(s.size());
  s.x.push_back(s.x[0] + 0.5 * r);
  s.y.push_back(s.y[0] + 0.8 * r);
  s.r.push_back(0.1 * r);
  s.x.push_back(s.x[1] - 0.5 * r);
  s.y.push_back(s.y[1] + 0.8 * r);
  s.r.push_back(0.1 * r);
  auto add_bond = [&](std::int32_t i, std::int32_t j) {
    Bond b;
    b.i = i;
    b.j = j;
    b.r0 = std::hypot(s.x[static_cast<std::size_t>(j)] - s.x[static_cast<std::size_t>(i)],
                      s.y[static_cast<std::size_t>(j)] - s.y[static_cast<std::size_t>(i)]);
    s.bonds.push_back(b);
  };
  add_bond(0, n0);
  add_bond(n0, n0 + 1);
  add_bond(1, n0 + 1);
  normalise_bonds(s);
  const StaticSolver plain(hex(), material(0.0));
  const StaticSolver linked(s, material(0.0));
  REQUIRE(plain.modes().mechanisms == 0);
  REQUIRE(linked.modes().mechanisms == 1);
  const auto& moving = linked.modes().mechanism_particles;
  CHECK(std::find(moving.begin(), moving.end(), n0) != moving.end());
  CHECK(std::find(moving.begin(), moving.end(), n0 + 1) != moving.end());
  for (int k = 0; k < 3; ++k) {
    const StaticSolution a = plain.solve(StaticLoad{strain(k), {}, {}, {}});
    const StaticSolution b = linked.solve(StaticLoad{strain(k), {}, {}, {}});
    // The chain's bonds stay unstressed, so the stress is the lattice's to round-off of the
    // factorisation (~1e-15 relative; 1e-10 leaves room for the deflated direction's alpha).
    const double scale = std::abs(a.stress.xx) + std::abs(a.stress.yy) + std::abs(a.stress.xy);
    CHECK(std::abs(a.stress.xx - b.stress.xx) <= 1e-10 * scale);
    CHECK(std::abs(a.stress.yy - b.stress.yy) <= 1e-10 * scale);
    CHECK(std::abs(a.stress.xy - b.stress.xy) <= 1e-10 * scale);
  }
  // With kt > 0 the same linkage is rigid (tangential springs and disc rotations).
  CHECK(StaticSolver(s, material(0.5)).modes().mechanisms == 0);
}

namespace {
// An n x n square lattice of touching discs of radius r, periodic in x and y, bonded.
Sample square_lattice(int n, double r) {
  Sample s;
  s.box = Box{0, 2 * r * n, 0, 2 * r * n, true, true};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.x.push_back(r + 2 * r * i);
      s.y.push_back(r + 2 * r * j);
      s.r.push_back(r);
    }
  make_bonds(s, 1e-6 * r);
  return s;
}
}  // namespace

TEST_CASE("static solver: extended mechanisms (square lattice, kt = 0) are deflated: closed forms") {
  // A square lattice with kt = 0 is floppy along every row and column (rows slide at no energy):
  // 2 (n - 1) extended mechanisms once the anchor fixes a translation. They carry no load, so
  // the stiffness is the lattice's own: each disc has one x and one y bond of length l = 2R in a
  // cell area l^2 per disc, C11 = C22 = kn l^2 / l^2 = kn, C12 = 0, and C66 = 0 (shear is a
  // mechanism of the lattice itself).
  const double r = 1e-4;
  const int n = 20;
  const Sample s = square_lattice(n, r);
  const Material m = material(0.0);
  const StaticSolver solver(s, m);
  CHECK(solver.modes().mechanisms == 2 * (n - 1));
  CHECK(solver.modes().mechanism_particles.size() == static_cast<std::size_t>(n * n - 1));  // not the anchor
  const auto sol = solver.solve({StaticLoad{strain(0), {}, {}, {}}, StaticLoad{strain(1), {}, {}, {}},
                                 StaticLoad{strain(2), {}, {}, {}}});
  // Round-off of the refined solve: 1e-12 of kn.
  const double tol = 1e-12 * m.kn;
  CHECK(std::abs(sol[0].stress.xx - m.kn) <= tol);
  CHECK(std::abs(sol[0].stress.yy) <= tol);
  CHECK(std::abs(sol[1].stress.yy - m.kn) <= tol);
  CHECK(std::abs(sol[2].stress.xy) <= tol);
  // Under xx strain every x bond stretches by l: the equilibrium's stretches are the affine
  // ones (the solution itself is K^+ f: rows may sit shifted by a mechanism, at no energy).
  for (int j = 0; j < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = static_cast<std::size_t>(j * n + i), b = a + 1;
      CHECK(std::abs(sol[0].ux[b] - sol[0].ux[a] - 2 * r) <= 1e-12 * r);
    }
}

TEST_CASE("static solver: the supernodal L L^T and the LDL^T path give the same solution") {
  // Random periodic packings, DEM and DDEM, kt = 0 and kt > 0: the fast path (nested
  // dissection, CHOLMOD) against SimplicialLDLT with AMD, the path it replaced for rigid
  // networks, to round-off.
  for (const std::uint64_t seed : {3u, 11u}) {
    const Sample s = small_random(seed, 400);
    for (const bool ddem : {false, true})
      for (const double a : {0.0, 0.5}) {
        Material m = material(a);
        if (ddem) {
          m.model = Model::ddem;
          m.ep = m.kn;
          m.nu_p = 0.3;
        }
        StaticOptions ldlt;
        ldlt.supernodal = false;
        const StaticSolver fast(s, m), reference(s, m, StaticBoundary{}, ldlt);
        INFO("seed " << seed << (ddem ? " ddem" : " dem") << " kt/kn " << a);
        REQUIRE(fast.modes().mechanisms == reference.modes().mechanisms);
        const std::vector<StaticLoad> loads{StaticLoad{strain(0), {}, {}, {}},
                                            StaticLoad{strain(1), {}, {}, {}},
                                            StaticLoad{strain(2), {}, {}, {}}};
        const auto x = fast.solve(loads), y = reference.solve(loads);
        for (std::size_t l = 0; l < loads.size(); ++l) {
          const double scale = std::abs(y[l].stress.xx) + std::abs(y[l].stress.yy) +
                               std::abs(y[l].stress.xy);
          CHECK(std::abs(x[l].stress.xx - y[l].stress.xx) <= 1e-12 * scale);
          CHECK(std::abs(x[l].stress.yy - y[l].stress.yy) <= 1e-12 * scale);
          CHECK(std::abs(x[l].stress.xy - y[l].stress.xy) <= 1e-12 * scale);
          double du = 0, u = 0;
          for (std::size_t p = 0; p < s.size(); ++p) {
            du = std::max(du, std::hypot(x[l].ux[p] - y[l].ux[p], x[l].uy[p] - y[l].uy[p]));
            u = std::max(u, std::hypot(y[l].ux[p], y[l].uy[p]));
          }
          CHECK(du <= 1e-10 * u);
        }
      }
  }
}

TEST_CASE("static solver: a floppy network (too many mechanisms) is a NumericalError") {
  // The square lattice of the test above at n = 100: 2 (n - 1) = 198 mechanisms, more than the
  // 64 + 10^4 / 100 = 164 that are deflated. The supernodal L L^T fails or shows near-zero
  // pivots, and the LDL^T path counts them and refuses the network rather than solve it.
  const Sample s = square_lattice(100, 1e-4);
  try {
    const StaticSolver solver(s, material(0.0));
    FAIL("a floppy network was solved");
  } catch (const NumericalError& e) {
    CHECK(std::string(e.what()).find("floppy") != std::string::npos);
  }
  // With kt > 0 the lattice is rigid but for one mechanism: the discs counter-rotating like
  // meshed gears (theta = +/- theta0 in a checkerboard, no slip at any contact).
  CHECK(StaticSolver(s, material(0.5)).modes().mechanisms == 1);
}

TEST_CASE("static solver: a sample without a load-bearing bond is a NumericalError, never zero moduli") {
  // No bonds: a periodic cell, and a strip with prescribed end layers; the moduli would be 0/0.
  Sample none = hex();
  none.bonds.clear();
  Sample strip = hex(8, 8, HexPeriodicity::y_only);
  strip.bonds.clear();
  for (const Sample* s : {&none, &strip}) {
    try {
      StaticBoundary b;
      if (!s->box.periodic_x)
        for (std::size_t i = 0; i < s->size(); ++i)
          if (s->x[i] < s->box.xlo + 1.5e-4 || s->x[i] > s->box.xhi - 1.5e-4) b.prescribed.push_back(static_cast<std::int32_t>(i));
      const StaticSolver solver(*s, material(0.5), b);
      FAIL("a network without bonds was solved");
    } catch (const NumericalError& e) {
      CHECK(std::string(e.what()).find("no load-bearing network") != std::string::npos);
    }
  }
}

TEST_CASE("static solver: prescribed affine end layers of a hexagonal strip give the affine field") {
  // Walled in x, periodic in y; the two end zigzag columns prescribed u = G X (rotation: spin).
  // The lattice is centro-symmetric, so the affine field is the exact equilibrium everywhere.
  const Sample s = hex(10, 8, HexPeriodicity::y_only);
  const double xmin = *std::min_element(s.x.begin(), s.x.end());
  const double xmax = *std::max_element(s.x.begin(), s.x.end());
  StaticBoundary bc;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.x[p] < xmin + 1.5e-4 || s.x[p] > xmax - 1.5e-4) bc.prescribed.push_back(static_cast<std::int32_t>(p));
  for (const double a : {0.0, 0.5}) {
    const StaticSolver solver(s, material(a), bc);
    CHECK(!solver.periodic_mode());
    CHECK(solver.modes().rigid_translations == 0);
    for (const CellGradient g : {strain(0, 1e-3), strain(1, 1e-3), CellGradient{0, 0, 1e-3, 0}}) {
      const StaticSolution sol = solver.solve(StaticLoad{g, {}, {}, {}});
      double err = 0, scale = 0;
      for (std::size_t p = 0; p < s.size(); ++p) {
        const double ux = g.xx * s.x[p] + g.xy * s.y[p], uy = g.yx * s.x[p] + g.yy * s.y[p];
        err = std::max(err, std::hypot(sol.ux[p] - ux, sol.uy[p] - uy));
        scale = std::max(scale, std::hypot(ux, uy));
        if (a > 0) err = std::max(err, std::abs(sol.theta[p] - 0.5 * (g.yx - g.xy)) * s.r[p]);
      }
      INFO("kt/kn = " << a);
      CHECK(err < 1e-10 * scale);  // direct solve of ~200 dofs: round-off
      // Equilibrium: the reactions balance.
      double rx = 0, ry = 0, rs = 0;
      for (std::size_t k = 0; k < sol.rx.size(); ++k) {
        rx += sol.rx[k];
        ry += sol.ry[k];
        rs += std::abs(sol.rx[k]) + std::abs(sol.ry[k]);
      }
      CHECK(std::abs(rx) < 1e-10 * rs);
      CHECK(std::abs(ry) < 1e-10 * rs);
    }
  }
}

TEST_CASE("static solver: invalid boundaries are input errors") {
  const Sample strip = hex(6, 4, HexPeriodicity::y_only);
  CHECK_THROWS_AS(StaticSolver(strip, material(0.5)), InputError);  // not doubly periodic
  StaticBoundary bad;
  bad.prescribed = {0, 0, 1000};
  try {
    StaticSolver(strip, material(0.5), bad);
    FAIL("accepted a bad boundary");
  } catch (const InputError& e) {
    CHECK(e.lines().size() == 2);  // repeated 0, out-of-range 1000
  }
  StaticBoundary ok;
  ok.prescribed = {0, 1};
  const StaticSolver solver(strip, material(0.5), ok);
  StaticLoad wrong;
  wrong.ux = {0.0};
  CHECK_THROWS_AS(solver.solve(wrong), InputError);
}
