// Linear static solver with DDEM particle strains (solve/static_solver.hpp, physics/ddem.hpp):
// the solution is the first-order equilibrium of the nonlinear DDEM System (forces and the
// particle law eps = S_p sigma), incompressible particles (nu_p = 0.5) in both plane readings,
// the Ep -> infinity limit, removed particles, and input errors. The series law of the
// hexagonal lattice is in tests/experiment/test_elastic_constants.cpp.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>

#include "approx.hpp"
#include "fixtures.hpp"
#include "core/error.hpp"
#include "measure/stress.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"
#include "solve/static_solver.hpp"

using namespace ddem;

namespace {
Sample hex(int nx = 8, int ny = 8) {
  HexLatticeParams p;
  p.radius = 1e-4;
  p.nx = nx;
  p.ny = ny;
  return make_hex_lattice(p);
}
Material ddem_material(double a, double kn_over_ep, double nu_p, Plane plane,
                       ParticleArea area = ParticleArea::particle) {
  Material m;
  m.model = Model::ddem;
  m.kn = 1e9;
  m.kt = a * m.kn;
  m.rho_p = 2000;
  m.ep = m.kn / kn_over_ep;
  m.nu_p = nu_p;
  m.plane = plane;
  m.particle_area = area;
  return m;
}
using test::strain;
using test::small_random;
// A hexagonal cell with a two-disc chain hanging off disc 0 (both dangle: B, then A).
Sample hex_with_chain() {
  Sample s = hex();
  const double r = 1e-4;
  const auto n0 = static_cast<std::int32_t>(s.size());
  const double ax = s.x[0] + 0.3 * r, ay = s.y[0] + 0.9 * r;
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
  return s;
}

// Residuals of the nonlinear DDEM System in the state a static solution put it in: the largest
// unbalanced force over the largest bond force, and the largest |eps_i - S_p sigma_i| over the
// largest |eps|, sigma_i from the System's own bond forces (the stepper's particle stress).
struct Residuals {
  double force = 0, strain = 0;
};
Residuals residuals(const System& sys) {
  const std::size_t n = sys.n_particles();
  std::vector<double> fx(n, 0), fy(n, 0), tq(n, 0), tau(3 * n, 0);
  double fmax = 0;
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    const BondResponse f = sys.evaluate_bond(b);
    const auto i = static_cast<std::size_t>(sys.bi[b]), j = static_cast<std::size_t>(sys.bj[b]);
    fx[i] += f.fx;
    fy[i] += f.fy;
    fx[j] -= f.fx;
    fy[j] -= f.fy;
    tq[i] += f.mi;
    tq[j] += f.mj;
    for (std::size_t k = 0; k < 3; ++k) {  // tau = sum_c r sym(n (x) c) at both ends
      tau[3 * i + k] += sys.r[i] * f.dyad[k];
      tau[3 * j + k] += sys.r[j] * f.dyad[k];
    }
    fmax = std::max(fmax, std::hypot(f.fx, f.fy));
  }
  Residuals res;
  double emax = 0, derr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    res.force = std::max({res.force, std::hypot(fx[i], fy[i]), std::abs(tq[i]) / sys.r[i]});
    for (int r = 0; r < 3; ++r) {
      double e = 0;
      for (int c = 0; c < 3; ++c)
        e += sys.compliance[static_cast<std::size_t>(3 * r + c)] *
             tau[3 * i + static_cast<std::size_t>(c)] / sys.particle_area(i);
      derr = std::max(derr, std::abs(sys.strain[3 * i + static_cast<std::size_t>(r)] - e));
      emax = std::max(emax, std::abs(sys.strain[3 * i + static_cast<std::size_t>(r)]));
    }
  }
  res.force /= fmax;
  res.strain = emax > 0 ? derr / emax : 0;
  return res;
}
}  // namespace

TEST_CASE("static ddem: the solution is an equilibrium of the nonlinear DDEM System") {
  const Sample s = small_random(11);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double a : {0.0, 0.5})
      for (const double nu : {0.3, 0.5}) {
        const Material m = ddem_material(a, 1.0, nu, plane);
        const StaticSolver solver(s, m);
        CHECK(solver.strain_rank() == (plane == Plane::plane_strain && nu == 0.5 ? 2 : 3));
        for (int k = 0; k < 3; ++k) {
          const double eps = 1e-7;
          const StaticSolution lin = solver.solve(StaticLoad{strain(k, eps), {}, {}, {}});
          REQUIRE(lin.strain.size() == 3 * s.size());
          System sys(s, m);
          apply_solution(lin, sys);
          const Stress2 nl = average_stress(sys);
          const Residuals res = residuals(sys);
          INFO(to_string(plane) << ", kt/kn = " << a << ", nu_p = " << nu << ", strain " << k
                                << ": force residual " << res.force << ", strain-law residual "
                                << res.strain);
          // First order in eps = 1e-7 (the neglected terms are ~ eps relative, << 1e-4), plus
          // round-off of overlaps ~1e-16 r / (eps r) ~ 1e-9.
          const double tol = 1e-4, scale = m.kn * eps;
          REQUIRE(test::close(nl.xx, lin.stress.xx, tol, scale));
          REQUIRE(test::close(nl.yy, lin.stress.yy, tol, scale));
          REQUIRE(test::close(nl.xy, lin.stress.xy, tol, scale));
          CHECK(res.force < 1e-4);
          CHECK(res.strain < 1e-4);
          // The particles deform: the strains are of the order of the macroscopic strain
          // (kn/Ep = 1), not a negligible correction.
          double emax = 0;
          for (const double e : lin.strain) emax = std::max(emax, std::abs(e));
          CHECK(emax > 0.1 * eps);
          if (plane == Plane::plane_strain && nu == 0.5) {
            // Incompressible particles: every particle strain is isochoric to round-off.
            double vol = 0;
            for (std::size_t p = 0; p < s.size(); ++p)
              vol = std::max(vol, std::abs(lin.strain[3 * p] + lin.strain[3 * p + 1]));
            CHECK(vol < 1e-12 * emax);
          }
        }
      }
}

TEST_CASE("static ddem: nu_p -> 0.5 is continuous in both plane readings") {
  // The plane-strain limit removes the volumetric particle strain (rank 2); just below it the
  // volumetric compliance is tiny but present (rank 3, a stiff direction ~1e9 times the others).
  // The two must agree to first order in (0.5 - nu_p) = 1e-9 (relative change ~1e-9 of the
  // stresses); 1e-7 leaves room for the round-off that the stiff direction amplifies.
  const Sample s = small_random(12);
  for (const Plane plane : {Plane::plane_strain, Plane::plane_stress})
    for (const double a : {0.0, 0.5}) {
      const StaticSolver at(s, ddem_material(a, 2.0, 0.5, plane));
      const StaticSolver below(s, ddem_material(a, 2.0, 0.5 - 1e-9, plane));
      CHECK(below.strain_rank() == 3);
      for (int k = 0; k < 3; ++k) {
        const StaticSolution p = at.solve(StaticLoad{strain(k), {}, {}, {}});
        const StaticSolution q = below.solve(StaticLoad{strain(k), {}, {}, {}});
        INFO(to_string(plane) << ", kt/kn = " << a << ", strain " << k);
        const double scale = 1e9;  // stresses of a unit strain: ~kn
        CHECK(test::close(p.stress.xx, q.stress.xx, 1e-7, scale));
        CHECK(test::close(p.stress.yy, q.stress.yy, 1e-7, scale));
        CHECK(test::close(p.stress.xy, q.stress.xy, 1e-7, scale));
      }
    }
}

TEST_CASE("static ddem: Ep -> infinity gives the DEM solution") {
  const Sample s = small_random(13);
  for (const double a : {0.0, 0.5}) {
    Material dem;
    dem.kn = 1e9;
    dem.kt = a * dem.kn;
    dem.rho_p = 2000;
    const StaticSolver d(s, dem);
    const StaticSolver dd(s, ddem_material(a, 1e-12, 0.3, Plane::plane_strain));
    CHECK(d.strain_rank() == 0);
    CHECK(dd.n_dofs() == d.n_dofs() + 3 * dd.modes().active_particles);
    for (int k = 0; k < 3; ++k) {
      const StaticSolution p = d.solve(StaticLoad{strain(k), {}, {}, {}});
      const StaticSolution q = dd.solve(StaticLoad{strain(k), {}, {}, {}});
      CHECK(p.strain.empty());
      double du = 0, umax = 0;
      for (std::size_t i = 0; i < s.size(); ++i) {
        du = std::max({du, std::abs(p.ux[i] - q.ux[i]), std::abs(p.uy[i] - q.uy[i])});
        umax = std::max({umax, std::abs(p.ux[i]), std::abs(p.uy[i])});
      }
      INFO("kt/kn = " << a << ", strain " << k << ": max |du| / max |u| = " << du / umax);
      // The particle strains are ~1e-12 of the bond strains; the rest is round-off of a
      // ~2000-dof direct solve (condition ~1e4 after diagonal scaling).
      CHECK(du < 1e-10 * umax);
      REQUIRE(test::close(q.stress.xx, p.stress.xx, 1e-10, 1e9));
      REQUIRE(test::close(q.stress.yy, p.stress.yy, 1e-10, 1e9));
      REQUIRE(test::close(q.stress.xy, p.stress.xy, 1e-10, 1e9));
    }
  }
}

TEST_CASE("static ddem: dangling discs carry no force and follow the strained neighbour") {
  const Sample s = hex_with_chain();
  const auto n0 = static_cast<std::int32_t>(s.size() - 2);
  for (const double a : {0.0, 0.5}) {
    const Material m = ddem_material(a, 2.0, 0.3, Plane::plane_stress);
    const StaticSolver solver(s, m);
    REQUIRE(solver.modes().dangling_particles == std::vector<std::int32_t>{n0, n0 + 1});
    const StaticSolution sol = solver.solve(StaticLoad{strain(0, 1e-7), {}, {}, {}});
    CHECK(sol.strain[3 * static_cast<std::size_t>(n0)] == 0.0);
    System sys(s, m);
    apply_solution(sol, sys);
    // Disc 0 is strained (kn/Ep = 2), so the chain's first bond is unstressed only if disc A
    // is placed with disc 0's strain accounted for.
    REQUIRE(std::abs(sol.strain[0]) > 1e-8);
    for (std::size_t b = 0; b < sys.n_bonds(); ++b)
      if (sys.bj[b] >= n0) {
        const BondResponse f = sys.evaluate_bond(b);
        INFO("kt/kn = " << a << ", chain bond " << b << ": |f| = " << std::hypot(f.fx, f.fy));
        // second order in the 1e-7 strain: |f| << kn * 1e-7 * r
        CHECK(std::hypot(f.fx, f.fy) < 1e-6 * 1e9 * 1e-7 * 1e-4);
      }
    const Residuals res = residuals(sys);
    CHECK(res.force < 1e-4);  // first order in 1e-7, as above
    CHECK(res.strain < 1e-4);
  }
}

TEST_CASE("static ddem: prescribed end layers of a strip, strains solved") {
  const Sample s = test::hex_strip(10, 8);
  const double xmin = *std::min_element(s.x.begin(), s.x.end());
  const double xmax = *std::max_element(s.x.begin(), s.x.end());
  StaticBoundary bc;
  for (std::size_t q = 0; q < s.size(); ++q)
    if (s.x[q] < xmin + 1.5e-4 || s.x[q] > xmax - 1.5e-4)
      bc.prescribed.push_back(static_cast<std::int32_t>(q));
  const Material m = ddem_material(0.5, 1.0, 0.3, Plane::plane_strain);
  const StaticSolver solver(s, m, bc);
  const StaticSolution sol = solver.solve(StaticLoad{strain(0, 1e-7), {}, {}, {}});
  System sys(s, m);
  apply_solution(sol, sys);
  // The free particles are in equilibrium and every particle (prescribed ones included) obeys
  // its strain law; the reactions balance.
  const Residuals res = residuals(sys);
  double fmax = 0, rmax = 0;
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    const BondResponse f = sys.evaluate_bond(b);
    fmax = std::max(fmax, std::hypot(f.fx, f.fy));
  }
  std::vector<double> fx(s.size(), 0), fy(s.size(), 0);
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    const BondResponse f = sys.evaluate_bond(b);
    fx[static_cast<std::size_t>(sys.bi[b])] += f.fx;
    fy[static_cast<std::size_t>(sys.bi[b])] += f.fy;
    fx[static_cast<std::size_t>(sys.bj[b])] -= f.fx;
    fy[static_cast<std::size_t>(sys.bj[b])] -= f.fy;
  }
  for (std::size_t q = 0; q < s.size(); ++q)
    if (std::find(bc.prescribed.begin(), bc.prescribed.end(), static_cast<std::int32_t>(q)) ==
        bc.prescribed.end())
      rmax = std::max(rmax, std::hypot(fx[q], fy[q]));
  CHECK(rmax < 1e-4 * fmax);  // first order in the 1e-7 strain
  CHECK(res.strain < 1e-4);
  double rx = 0, rs = 0;
  for (std::size_t k = 0; k < sol.rx.size(); ++k) {
    rx += sol.rx[k];
    rs += std::abs(sol.rx[k]);
  }
  CHECK(std::abs(rx) < 1e-10 * rs);  // direct solve: round-off
}

TEST_CASE("static ddem: invalid particle parameters are input errors") {
  Material m = ddem_material(0.5, 1.0, 0.3, Plane::plane_strain);
  m.ep = 0;
  m.nu_p = 0.6;
  try {
    StaticSolver(hex(), m);
    FAIL("accepted ep = 0, nu_p = 0.6");
  } catch (const InputError& e) {
    CHECK(e.lines().size() == 2);
  }
}
