// The bond law (physics/bond_law.hpp): objectivity, and forces that derive from its energy.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "approx.hpp"
#include "fixtures.hpp"
#include "experiment/initial_fields.hpp"
#include "sample/hex_lattice.hpp"
#include "solve/stepper.hpp"

using namespace ddem;

namespace {
// A free (non-periodic) bonded cluster: hexagonal patch, kt/kn = 0.7.
System cluster() {
  return System(test::cut_free(test::hex_cell(6, HexPeriodicity::y_only)), test::dem_material(0.7));
}
void set_rotation(System& s, std::size_t i, double th) {
  s.theta[i] = th;
  s.cos_theta[i] = std::cos(th);
  s.sin_theta[i] = std::sin(th);
}
}  // namespace

TEST_CASE("objectivity: a rigid 90-degree rotation in many small steps keeps the bond forces") {
  System s = cluster();
  // Pre-deform: random displacements of 1e-3 r and rotations of 1e-3 rad give every bond a
  // normal and a tangential force.
  apply_initial_fields(s, {RandomField{1e-3 * s.r[0], 3}}, {});
  for (std::size_t i = 0; i < s.n_particles(); ++i) set_rotation(s, i, 1e-3 * std::sin(1.0 + i));
  std::vector<double> fn0, ft0;
  double fscale = 0;
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const BondResponse r = s.evaluate_bond(b);
    fn0.push_back(s.kn * r.h);
    ft0.push_back(s.kt * r.ut);
    fscale = std::max({fscale, std::abs(fn0.back()), std::abs(ft0.back())});
  }
  // Rotate positions about the centroid and every disc by d = (pi/2)/N, N times.
  const int n_steps = 1000;
  const double d = 0.5 * M_PI / n_steps, c = std::cos(d), sn = std::sin(d);
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    cx += s.x[i] / s.n_particles();
    cy += s.y[i] / s.n_particles();
  }
  double worst = 0;
  for (int k = 0; k < n_steps; ++k) {
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      const double dx = s.x[i] - cx, dy = s.y[i] - cy;
      s.x[i] = cx + c * dx - sn * dy;
      s.y[i] = cy + sn * dx + c * dy;
      set_rotation(s, i, s.theta[i] + d);
    }
    for (std::size_t b = 0; b < s.n_bonds(); ++b) {
      const BondResponse r = s.evaluate_bond(b);
      worst = std::max({worst, std::abs(s.kn * r.h - fn0[b]), std::abs(s.kt * r.ut - ft0[b])});
    }
  }
  // Round-off: each rotation step perturbs positions of size L ~ 10 r by ~1e-16 L; after 1000
  // steps (random walk to linear growth) ~1e-13 L = 1e-12 r, against bond deformations of
  // ~1e-3 r: ~1e-9 of the force scale. An incremental, non-objective law would be off by
  // O(d^2) ~ 1e-6 per step.
  INFO("max force change / force scale = " << worst / fscale);
  REQUIRE(worst / fscale < 1e-9);
}

TEST_CASE("bond forces and moments are minus the gradient of the bond energy") {
  System s = cluster();
  apply_initial_fields(s, {RandomField{2e-3 * s.r[0], 5}}, {});
  for (std::size_t i = 0; i < s.n_particles(); ++i) set_rotation(s, i, 2e-3 * std::cos(2.0 + i));
  const std::size_t b = s.n_bonds() / 2;
  const auto i = static_cast<std::size_t>(s.bi[b]);
  const BondResponse r = s.evaluate_bond(b);
  auto energy = [&]() { return bond_energy(s.evaluate_bond(b), s.kn, s.kt); };
  // Central differences with step e: truncation O(e^2 U''') ~ (e / r)^2 relative; e = 1e-7 r
  // gives ~1e-14, and cancellation in U(+e) - U(-e) ~ eps U / e ~ 1e-16 / 1e-7 relative of the
  // force scale ~1e-9. Allow 1e-6.
  const double e = 1e-7 * s.r[0];
  const double x = s.x[i];
  s.x[i] = x + e;
  const double up = energy();
  s.x[i] = x - e;
  const double um = energy();
  s.x[i] = x;
  REQUIRE_CLOSE(-(up - um) / (2 * e), r.fx, 1e-6);
  const double th = s.theta[i], et = 1e-7;
  set_rotation(s, i, th + et);
  const double tp = energy();
  set_rotation(s, i, th - et);
  const double tm = energy();
  set_rotation(s, i, th);
  REQUIRE_CLOSE(-(tp - tm) / (2 * et), r.mi, 1e-6);
}

TEST_CASE("rotation_cos_sin is within one ulp of the library's cos and sin") {
  // The finite law's disc rotations (physics/bond_law.hpp). One ulp of the result below
  // |theta| = 1e3, two up to the exact-reduction range (measured: the reduction's last bits);
  // the library itself beyond it. Exact at 0, where a disc starts.
  auto ulps = [](double a, double b) {
    const double gap = std::nextafter(std::abs(b), INFINITY) - std::abs(b);
    return std::abs(a - b) / gap;
  };
  double c = 0, s = 1;
  rotation_cos_sin(0.0, c, s);
  REQUIRE(c == 1.0);
  REQUIRE(s == 0.0);
  std::uint64_t state = 12345;
  for (const double range : {1e-6, 1e-2, 1.0, 10.0, 1e3, 1e5, 1e7}) {
    double worst = 0;
    for (int k = 0; k < 20000; ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const double theta = range * (2.0 * static_cast<double>(state >> 11) * 0x1p-53 - 1.0);
      rotation_cos_sin_any(theta, c, s);
      worst = std::max({worst, ulps(c, std::cos(theta)), ulps(s, std::sin(theta))});
    }
    INFO("range " << range);
    REQUIRE(worst <= (range <= 1e3 ? 1.0 : 2.0));
  }
}

TEST_CASE("DDEM with finite kinematics: bond forces are minus the gradient of the bond energy with the "
          "particle strains held") {
  // The strain terms of h_eff and ut_eff depend on the current bond direction; their share of the
  // force is tangential and of relative size r eps / L: with strains of 1e-2 a force without it
  // is off by ~1e-2, far outside the 1e-6 of the finite differences (see the DEM case above).
  for (const double kt_over_kn : {0.0, 0.7}) {
    INFO("kt/kn = " << kt_over_kn);
    System s(test::cut_free(test::hex_cell(6, HexPeriodicity::y_only)),
             test::ddem_material(kt_over_kn, 2, 0.3, Plane::plane_strain, StrainScheme::block_jacobi));
    apply_initial_fields(s, {RandomField{2e-3 * s.r[0], 5}}, {});
    REQUIRE(s.has_strain());
    for (std::size_t k = 0; k < s.strain.size(); ++k) s.strain[k] = 1e-2 * std::sin(1.0 + 0.7 * static_cast<double>(k));
    const std::size_t b = s.n_bonds() / 2;
    const auto i = static_cast<std::size_t>(s.bi[b]);
    const BondResponse r = s.evaluate_bond(b);
    auto energy = [&]() { return bond_energy(s.evaluate_bond(b), s.kn, s.kt); };
    const double e = 1e-7 * s.r[0];
    for (double* coord : {&s.x[i], &s.y[i]}) {
      const double c = *coord;
      *coord = c + e;
      const double up = energy();
      *coord = c - e;
      const double um = energy();
      *coord = c;
      REQUIRE_CLOSE(-(up - um) / (2 * e), coord == &s.x[i] ? r.fx : r.fy, 1e-6);
    }
  }
}
