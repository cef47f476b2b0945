// Sample invariants: normalise_bonds, check_sample's one-liners, compute_stats.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "sample/sample.hpp"

namespace ddem {
namespace {

/// Three discs on a periodic-x line: 0-1 touching, 1-2 overlapping by 0.1, 2-0 across x.
Sample three() {
  Sample s;
  s.box = Box{0, 6, 0, 2, true, false};
  s.x = {0.5, 2.5, 4.4};
  s.y = {1, 1, 1};
  s.r = {1, 1, 1};
  s.bonds = {Bond{0, 1, 0, 0, 2.0}, Bond{0, 2, -1, 0, 2.1}, Bond{1, 2, 0, 0, 1.9}};
  return s;
}

}  // namespace

TEST_CASE("normalise_bonds orders (i, j) and flips reversed images", "[sample]") {
  Sample s = three();
  s.bonds = {Bond{2, 1, 0, 0, 1.9}, Bond{2, 0, 1, 0, 2.1}, Bond{0, 1, 0, 0, 2.0}};
  normalise_bonds(s);
  REQUIRE(s.bonds.size() == 3);
  CHECK((s.bonds[0].i == 0 && s.bonds[0].j == 1 && s.bonds[0].img_x == 0));
  CHECK((s.bonds[1].i == 0 && s.bonds[1].j == 2 && s.bonds[1].img_x == -1));
  CHECK((s.bonds[2].i == 1 && s.bonds[2].j == 2));
  CHECK(check_sample(s).empty());
}

TEST_CASE("check_sample reports one problem per violation, at the sample file's pointers", "[sample]") {
  REQUIRE(check_sample(three()).empty());
  Sample s = three();
  s.r[1] = -1;       // 1: radius (the distances do not involve it)
  s.x.push_back(3);  // 2: an unbonded disc 3 centred outside the walled y range
  s.y.push_back(2.5);
  s.r.push_back(0.1);
  s.bonds[1].r0 = 1.5;                       // 3: not stress free (|d| = 2.1)
  s.bonds.push_back(Bond{1, 0, 0, 1, 2.0});  // 4: i > j, 5: img_y on a walled axis, 6: unsorted
  s.fixed = {2, 2};                          // 7: not unique
  const auto lines = check_sample(s);
  INFO([&] {
    std::string t;
    for (const auto& l : lines) t += l.line() + "\n";
    return t;
  }());
  REQUIRE(lines.size() == 7);
  CHECK_THAT(lines[0].line(), Catch::StartsWith("particles/1 = r = -1: must be > 0"));
  CHECK_THAT(lines[1].line(), Catch::StartsWith("particles/3 = y = 2.5: must lie in [0, 2]"));
  CHECK_THAT(lines[2].line(), Catch::StartsWith("bonds/1 = r0 = 1.5: differs"));
  CHECK_THAT(lines[3].line(), Catch::StartsWith("bonds/3 = (1, 0): must have i < j"));
  CHECK_THAT(lines[4].line(), Catch::Contains("not periodic in y"));
  CHECK_THAT(lines[5].line(), Catch::Contains("sorted"));
  CHECK_THAT(lines[6].line(), Catch::StartsWith("fixed/1 = 2: list must be sorted"));
}

TEST_CASE("compute_stats: porosity, Z, overlaps, under-bonded discs", "[sample]") {
  Sample s = three();
  s.bonds.erase(s.bonds.begin() + 1);  // drop 0-2: discs 0 and 2 keep one bond each
  const SampleStats st = compute_stats(s);
  CHECK(st.n_particles == 3);
  CHECK(st.n_bonds == 2);
  CHECK(st.mean_coordination == 4.0 / 3.0);
  // 3 pi / 12, one compensated sum and one division.
  REQUIRE_CLOSE(st.solid_fraction, 3 * M_PI / 12, ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.porosity, 1 - 3 * M_PI / 12, ::ddem::test::kRoundOff);
  CHECK(st.under_two_bonds == std::vector<std::int32_t>{0, 2});
  // One overlapping bond, h0 = 0.1 (2 - 1.9, one rounding) relative to r = 1.
  REQUIRE_CLOSE(st.mean_overlap_rel, 0.1, ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.max_overlap_rel, 0.1, ::ddem::test::kRoundOff);
  CHECK(st.bulk_density(2000) == 2000 * st.solid_fraction);
}

TEST_CASE("total_disc_area does not depend on the order of the radii", "[sample]") {
  std::vector<double> r;
  for (int k = 0; k < 10000; ++k) r.push_back(1e-4 * (1 + 0.4 * std::sin(k * 0.37)));
  const double a = total_disc_area(r);
  std::reverse(r.begin(), r.end());
  const double b = total_disc_area(r);
  // Compensated summation: both within ~1 ulp of the exact sum of the rounded terms.
  REQUIRE_CLOSE(a, b, 4e-16);
}

}  // namespace ddem
