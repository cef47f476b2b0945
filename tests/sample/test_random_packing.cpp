// Random dense packing: the seed-like 682-disc strip, exact nominal porosity, determinism.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "approx.hpp"
#include "core/error.hpp"
#include "sample/random_packing.hpp"

namespace ddem {
namespace {

constexpr double kRhoParticle = 2000;  // kg/m^3, the seed paper's
constexpr double kRhoBulk = 1797.36;   // kg/m^3, the seed paper's bulk density
/// The seed's nominal porosity 1 - 1797.36 / 2000 = 0.10132 (seed682.json: solid fraction
/// 0.89868); design.md quotes it rounded as 0.1013.
constexpr double kSeedPorosity = 1 - kRhoBulk / kRhoParticle;

/// The seed paper's sample (data/seed682.json's description).
RandomPackingParams seed_like(std::uint64_t seed) {
  RandomPackingParams p;
  p.rmin = 1.003e-4;
  p.rmax = 1.449e-4;
  p.lx = 16.5e-3;
  p.ly = 0;  // adjusted: Ly = sum(pi r^2) / ((1 - n) Lx)
  p.porosity = kSeedPorosity;
  p.periodic_x = false;
  p.periodic_y = true;
  p.n_particles = 682;
  p.seed = seed;
  return p;
}

bool identical(const Sample& a, const Sample& b) {
  if (a.x != b.x || a.y != b.y || a.r != b.r || a.bonds.size() != b.bonds.size()) return false;
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    const Bond &p = a.bonds[k], &q = b.bonds[k];
    if (p.i != q.i || p.j != q.j || p.img_x != q.img_x || p.img_y != q.img_y || p.r0 != q.r0)
      return false;
  }
  return a.box.xhi == b.box.xhi && a.box.yhi == b.box.yhi && a.origin == b.origin;
}

}  // namespace

TEST_CASE("seed-like 682-disc strip: porosity, Z, density as reported", "[random_packing]") {
  const RandomPackingParams p = seed_like(20190682);
  RandomPackingReport rep;
  const Sample s = make_random_packing(p, &rep);
  REQUIRE(rep.converged);
  REQUIRE(rep.residual < p.fire_tolerance);
  REQUIRE(s.size() == 682);
  REQUIRE(check_sample(s).empty());
  CHECK(s.box.xlo == 0);
  CHECK(s.box.xhi == p.lx);
  CHECK_FALSE(s.box.periodic_x);
  CHECK(s.box.periodic_y);

  // Independent recomputation (plain sums, not compute_stats).
  double area = 0;
  for (double r : s.r) {
    area += M_PI * r * r;
    REQUIRE(r >= p.rmin);
    REQUIRE(r < p.rmax);
  }
  const double solid = area / (s.box.lx() * s.box.ly());
  // The fit makes sum(pi r^2) / (Lx Ly) = 1 - n up to a few roundings of O(700) positive
  // terms and one division: ~1e-13 relative at worst, inside kRoundOff.
  REQUIRE_CLOSE(solid, 1 - p.porosity, ::ddem::test::kRoundOff);
  std::vector<int> count(s.size(), 0);
  for (const Bond& b : s.bonds) {
    ++count[b.i];
    ++count[b.j];
  }
  int under_two = 0;
  for (int c : count) under_two += c < 2;
  const double z = 2.0 * static_cast<double>(s.bonds.size()) / static_cast<double>(s.size());

  const SampleStats st = compute_stats(s);
  CHECK(st.mean_coordination == z);  // same integers, same division
  CHECK(st.under_two_bonds.size() == static_cast<std::size_t>(under_two));
  REQUIRE_CLOSE(st.porosity, p.porosity, ::ddem::test::kRoundOff);  // 1 - solid, see above
  REQUIRE_CLOSE(st.porosity, 0.10132, ::ddem::test::kRoundOff);     // the literal, same round-off
  // Bulk density rho_p (1 - n) = 1797.36 kg/m^3 (the seed paper's value), to round-off.
  REQUIRE_CLOSE(st.bulk_density(kRhoParticle), kRhoBulk, ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.bulk_density(kRhoParticle), kRhoParticle * solid, ::ddem::test::kRoundOff);

  // Z band: 12 seeds of this generator gave 4.903 ... 4.965, the seed file 4.924; +-0.12 around
  // 4.92 leaves room for other compilers (the relaxation is chaotic, so a different build gives
  // a different, equally valid packing).
  INFO("Z = " << z << ", under two bonds: " << under_two);
  CHECK(z > 4.80);
  CHECK(z < 5.04);
  CHECK(under_two <= 3);  // 0 or 1 for every seed measured; the seed file has 0
  // Overlaps of a few % of r, as in the seed (mean 4.87 %, max 16.7 %).
  CHECK(st.mean_overlap_rel > 0.03);
  CHECK(st.mean_overlap_rel < 0.07);
  CHECK(st.max_overlap_rel < 0.3);

  // Centres inside the walls, periodic coordinates wrapped.
  for (std::size_t i = 0; i < s.size(); ++i) {
    REQUIRE(s.x[i] >= s.box.xlo);
    REQUIRE(s.x[i] <= s.box.xhi);
    REQUIRE(s.y[i] >= s.box.ylo);
    REQUIRE(s.y[i] < s.box.yhi);
  }
  // Spatial order: bands across the strip, so a bond joins discs a few bands apart in index.
  // One band of width 2 rmax holds ~ 2.2 mm * 0.29 mm * 0.9 / (pi r^2) ~ 12 discs; 4 bands
  // bound any bond between neighbours (measured max: ~30).
  std::int32_t max_gap = 0;
  for (const Bond& b : s.bonds) max_gap = std::max(max_gap, b.j - b.i);
  CHECK(max_gap < 60);
}

TEST_CASE("random packing: same seed gives the same sample, another seed another",
          "[random_packing]") {
  const Sample a = make_random_packing(seed_like(5));
  const Sample b = make_random_packing(seed_like(5));
  const Sample c = make_random_packing(seed_like(6));
  CHECK(identical(a, b));
  CHECK_FALSE(identical(a, c));
  CHECK(a.r != c.r);

  // Thread safe: concurrent runs give what the serial one gave.
  Sample t1, t2;
  std::thread th1([&] { t1 = make_random_packing(seed_like(5)); });
  std::thread th2([&] { t2 = make_random_packing(seed_like(6)); });
  th1.join();
  th2.join();
  CHECK(identical(t1, a));
  CHECK(identical(t2, c));
}

TEST_CASE("random packing: progress lines as it relaxes, the same sample", "[random_packing]") {
  std::vector<std::string> lines;
  RandomPackingReport rep;
  const Sample s = make_random_packing(seed_like(5), &rep,
                                       [&](const std::string& line) { lines.push_back(line); });
  INFO(rep.iterations << " FIRE iterations");
  REQUIRE(rep.iterations >= kProgressIterations);  // the seed strip: ~2500
  // One line as it starts, then one per kProgressIterations iterations.
  REQUIRE(lines.size() == 1 + rep.iterations / kProgressIterations);
  CHECK(lines.front() == "relaxing the overlaps of 682 discs (FIRE)");
  CHECK(lines[1].rfind("FIRE iteration 2000: force residual ", 0) == 0);
  CHECK(identical(s, make_random_packing(seed_like(5))));
}

TEST_CASE("random packing: fully periodic cell with N from the box", "[random_packing]") {
  RandomPackingParams p;
  p.rmin = 1.0e-3;
  p.rmax = 1.5e-3;
  p.lx = 0.03;
  p.ly = 0.02;
  p.porosity = 0.12;
  p.periodic_x = p.periodic_y = true;
  p.seed = 3;
  p.n_particles = 0;
  const Sample s = make_random_packing(p);
  REQUIRE(check_sample(s).empty());
  // N: cumulative area closest to (1 - n) lx ly, i.e. N ~ that / (pi E[r^2]) = 102.6.
  const double mean_r2 = (p.rmin * p.rmin + p.rmin * p.rmax + p.rmax * p.rmax) / 3;
  const double expected_n = (1 - p.porosity) * p.lx * p.ly / (M_PI * mean_r2);
  CHECK(std::abs(static_cast<double>(s.size()) - expected_n) < 0.2 * expected_n);
  // Adjust_ly moves Ly by at most about one disc area / Lx.
  CHECK(std::abs(s.box.ly() - p.ly) < M_PI * p.rmax * p.rmax / p.lx);
  CHECK(s.box.lx() == p.lx);
  // Exact porosity to round-off (see the strip case).
  REQUIRE_CLOSE(compute_stats(s).porosity, p.porosity, ::ddem::test::kRoundOff);
  for (std::size_t i = 0; i < s.size(); ++i) {
    REQUIRE(s.x[i] < s.box.xhi);
    REQUIRE(s.y[i] < s.box.yhi);
  }
  bool crosses_x = false, crosses_y = false;
  for (const Bond& b : s.bonds) {
    crosses_x = crosses_x || b.img_x != 0;
    crosses_y = crosses_y || b.img_y != 0;
  }
  CHECK(crosses_x);
  CHECK(crosses_y);
}

TEST_CASE("random packing: scale_radii keeps the box and scales the radii", "[random_packing]") {
  RandomPackingParams p = seed_like(9);
  p.ly = 2.2e-3;
  p.fit = PorosityFit::scale_radii;
  const Sample s = make_random_packing(p);
  CHECK(s.box.lx() == p.lx);
  CHECK(s.box.ly() == p.ly);
  REQUIRE_CLOSE(compute_stats(s).porosity, p.porosity, ::ddem::test::kRoundOff);
  REQUIRE(check_sample(s).empty());
}

TEST_CASE("random packing: the bond tolerance is taken as given, 0 included", "[random_packing]") {
  // A tolerance of 0 bonds only the pairs that touch or overlap after the relaxation; it used to
  // be read as "use the default 0.05 rmin". More tolerance can only add bonds on the same packing.
  RandomPackingParams p = seed_like(7);
  p.bond_tolerance_rmin = 0;
  const Sample tight = make_random_packing(p);
  p.bond_tolerance_rmin = 0.05;
  const Sample usual = make_random_packing(p);
  p.bond_tolerance_rmin = 0.2;
  const Sample loose = make_random_packing(p);
  CHECK(tight.x == usual.x);  // the packing itself does not depend on the tolerance
  CHECK(tight.bonds.size() < usual.bonds.size());
  CHECK(usual.bonds.size() < loose.bonds.size());
  p.bond_tolerance_rmin = -0.01;
  CHECK_THROWS_AS(make_random_packing(p), InputError);
}

TEST_CASE("random packing rejects invalid parameters, one line each", "[random_packing]") {
  RandomPackingParams p = seed_like(1);
  p.rmin = -1;
  p.porosity = 1.5;
  p.fire_tolerance = 0;
  try {
    make_random_packing(p);
    FAIL("no exception");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 3);
    CHECK_THAT(e.lines()[0], Catch::StartsWith("rmin = -1: must be > 0"));
    CHECK_THAT(e.lines()[1], Catch::StartsWith("porosity = 1.5: must be in (0, 1)"));
    CHECK_THAT(e.lines()[2], Catch::StartsWith("fire_tolerance = 0: must be > 0"));
  }
  RandomPackingParams tiny = seed_like(1);
  tiny.n_particles = 4;  // Ly ~ 0.02 mm: shorter than 2 (2 rmax + skin)
  CHECK_THROWS_AS(make_random_packing(tiny), InputError);
}

}  // namespace ddem

namespace ddem {

TEST_CASE("porosity fit names round trip", "[random_packing]") {
  for (auto name : porosity_fit_names()) {
    const auto f = parse_porosity_fit(name);
    REQUIRE(f.has_value());
    CHECK(porosity_fit_name(*f) == name);
  }
  CHECK(porosity_fit_names()[0] == "adjust_ly");
  CHECK_FALSE(parse_porosity_fit("adjust_lz").has_value());
}

}  // namespace ddem
