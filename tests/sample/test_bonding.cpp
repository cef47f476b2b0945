// make_bonds: the bond rule |d| - r_i - r_j < tol with the nearest periodic image.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>

#include "approx.hpp"
#include "core/error.hpp"
#include "sample/bonding.hpp"

namespace ddem {
namespace {

Sample two_discs(double x0, double y0, double x1, double y1, double r, double L, bool px, bool py) {
  Sample s;
  s.box = Box{0, L, 0, L, px, py};
  s.x = {x0, x1};
  s.y = {y0, y1};
  s.r = {r, r};
  return s;
}

}  // namespace

TEST_CASE("make_bonds joins two discs across a periodic boundary", "[bonding]") {
  SECTION("across x: j's image to the left") {
    Sample s = two_discs(0.5, 5, 8.5, 5, 1.0, 10, true, true);
    make_bonds(s, 1e-6);
    REQUIRE(s.bonds.size() == 1);
    const Bond& b = s.bonds[0];
    CHECK(b.i == 0);
    CHECK(b.j == 1);
    CHECK(b.img_x == -1);
    CHECK(b.img_y == 0);
    // 8.5 - 10 - 0.5 = -2 is exact in binary, so r0 is exactly 2 (touching, h0 = 0).
    CHECK(b.r0 == 2.0);
    CHECK(check_sample(s).empty());
  }
  SECTION("numbered the other way the image flips sign") {
    Sample s = two_discs(8.5, 5, 0.5, 5, 1.0, 10, true, true);
    make_bonds(s, 1e-6);
    REQUIRE(s.bonds.size() == 1);
    CHECK(s.bonds[0].img_x == 1);
    CHECK(s.bonds[0].r0 == 2.0);
  }
  SECTION("across the corner: both images, overlapping") {
    Sample s = two_discs(0.5, 0.5, 9.5, 9.5, 1.0, 10, true, true);
    make_bonds(s, 0.0);
    REQUIRE(s.bonds.size() == 1);
    CHECK(s.bonds[0].img_x == -1);
    CHECK(s.bonds[0].img_y == -1);
    // d = (-1, -1): |d| = sqrt(2) to one rounding of the square root.
    REQUIRE_CLOSE(s.bonds[0].r0, std::sqrt(2.0), ::ddem::test::kRoundOff);
  }
  SECTION("a walled axis has no images: the same pair is not bonded") {
    Sample s = two_discs(0.5, 5, 8.5, 5, 1.0, 10, false, true);
    make_bonds(s, 1e-6);
    CHECK(s.bonds.empty());
  }
}

TEST_CASE("make_bonds applies the gap rule strictly", "[bonding]") {
  const double tol = 0.1;
  // Gaps of 0.09 and 0.11 are 0.01 away from the tolerance: far beyond the round-off of
  // coordinates of order 10 (~1e-15).
  Sample near = two_discs(2, 5, 4.09, 5, 1.0, 10, false, false);
  make_bonds(near, tol);
  REQUIRE(near.bonds.size() == 1);
  REQUIRE_CLOSE(near.bonds[0].r0, 2.09, ::ddem::test::kRoundOff);
  Sample far = two_discs(2, 5, 4.11, 5, 1.0, 10, false, false);
  make_bonds(far, tol);
  CHECK(far.bonds.empty());
}

TEST_CASE("make_bonds rejects boxes where the bonding image is not unique", "[bonding]") {
  // L = 3.9 < 2 (2 rmax + tol) = 4: a disc could bond to two images of the same neighbour.
  Sample s = two_discs(0.5, 0.5, 2.5, 2.0, 0.5 * 2.0, 3.9, true, false);
  s.box.yhi = 10;
  CHECK_THROWS_AS(make_bonds(s, 0.0), InputError);
  try {
    make_bonds(s, 0.0);
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 1);
    CHECK_THAT(e.lines()[0], Catch::StartsWith("box/lx = ") && Catch::Contains("must exceed"));
  }
  Sample unwrapped = two_discs(0.5, 5, 10.5, 5, 1.0, 10, true, false);  // x = 10.5 not in [0, 10)
  CHECK_THROWS_AS(make_bonds(unwrapped, 0.0), InputError);
}

TEST_CASE("make_bonds equals a brute-force search over all images", "[bonding]") {
  // 600 random discs, periodic in x, walled in y, at a density where many pairs touch.
  std::mt19937_64 g(7);
  auto u = [&] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  Sample s;
  s.box = Box{-1.0, 29.0, 2.0, 22.0, true, false};
  for (int k = 0; k < 600; ++k) {
    s.x.push_back(s.box.xlo + u() * s.box.lx());
    s.y.push_back(s.box.ylo + u() * s.box.ly());
    s.r.push_back(0.4 + 0.2 * u());
  }
  const double tol = 0.05;
  make_bonds(s, tol);

  std::vector<Bond> brute;
  for (std::int32_t i = 0; i < 600; ++i)
    for (std::int32_t j = i + 1; j < 600; ++j)
      for (int ix = -1; ix <= 1; ++ix) {
        Bond b;
        b.i = i;
        b.j = j;
        b.img_x = static_cast<std::int8_t>(ix);
        double dx, dy;
        reference_branch(s, b, dx, dy);
        const double d = std::sqrt(dx * dx + dy * dy);
        if (d - s.r[i] - s.r[j] < tol) {
          b.r0 = d;
          brute.push_back(b);
        }
      }
  REQUIRE(brute.size() > 300);  // the case must exercise bonding, not pass on empty lists
  REQUIRE(s.bonds.size() == brute.size());
  std::size_t n_periodic = 0;
  for (std::size_t k = 0; k < brute.size(); ++k) {
    const Bond& a = s.bonds[k];
    const Bond& b = brute[k];
    REQUIRE(std::tie(a.i, a.j, a.img_x, a.img_y) == std::tie(b.i, b.j, b.img_x, b.img_y));
    REQUIRE(a.r0 == b.r0);  // both from reference_branch: bit-identical
    n_periodic += a.img_x != 0;
  }
  CHECK(n_periodic > 0);
  CHECK(check_sample(s).empty());
}

}  // namespace ddem
