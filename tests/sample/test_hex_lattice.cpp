// Hexagonal lattice: Z = 6, stress free, exact bond counts and box (design.md §4's reference).
#include <catch2/catch.hpp>
#include <cmath>

#include "approx.hpp"
#include "core/error.hpp"
#include "sample/edges.hpp"
#include "sample/hex_lattice.hpp"

namespace ddem {

TEST_CASE("periodic hexagonal lattice has Z = 6 and is stress free", "[hex]") {
  const double R = 1.5e-4;
  const Sample s = make_hex_lattice({R, 8, 6, HexPeriodicity::xy});
  REQUIRE(s.size() == 48);
  REQUIRE(s.bonds.size() == 3 * 48);
  std::vector<int> count(s.size(), 0);
  for (const Bond& b : s.bonds) {
    ++count[b.i];
    ++count[b.j];
    double dx, dy;
    reference_branch(s, b, dx, dy);
    // Stress free: r0 is |d| computed by the same arithmetic, so it is bit-identical.
    REQUIRE(b.r0 == std::sqrt(dx * dx + dy * dy));
    // Touching: r0 = 2R up to the round-off of coordinates of order 16 R (a few ulp of 16 R,
    // i.e. ~1e-15 relative to 2R): kRoundOff bounds it with a wide margin.
    REQUIRE_CLOSE(b.r0, 2 * R, ::ddem::test::kRoundOff);
  }
  for (int c : count) REQUIRE(c == 6);
  const SampleStats st = compute_stats(s);
  CHECK(st.mean_coordination == 6.0);
  // Solid fraction of the triangular packing pi / (2 sqrt 3), to round-off of one area sum.
  REQUIRE_CLOSE(st.solid_fraction, M_PI / (2 * std::sqrt(3.0)), ::ddem::test::kRoundOff);
  CHECK(check_sample(s).empty());
  CHECK(s.box.periodic_x);
  CHECK(s.box.periodic_y);
}

TEST_CASE("hexagonal lattice periodic in y only", "[hex]") {
  const double R = 1.0;
  const int nx = 5, ny = 4;
  const Sample s = make_hex_lattice({R, nx, ny, HexPeriodicity::y_only});
  CHECK_FALSE(s.box.periodic_x);
  CHECK(s.box.periodic_y);
  // Rows: nx - 1 bonds each; row pairs (ny of them with the periodic one): 2 nx - 1 each.
  CHECK(s.bonds.size() == static_cast<std::size_t>(ny * (nx - 1) + ny * (2 * nx - 1)));
  double xmin = 1e300, xmax = -1e300;
  for (double x : s.x) {
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
  }
  CHECK(s.box.xlo == xmin - R);
  CHECK(s.box.xhi == xmax + R);
  // The walls touch the even rows on the left and the odd rows on the right.
  const auto left = particles_at_edge(s, Edge::left, 1e-9);
  const auto right = particles_at_edge(s, Edge::right, 1e-9);
  CHECK(left == std::vector<std::int32_t>{0, 10});
  CHECK(right == std::vector<std::int32_t>{9, 19});
  CHECK(check_sample(s).empty());
}

TEST_CASE("hexagonal lattice rejects invalid parameters, one line each", "[hex]") {
  try {
    make_hex_lattice({-1.0, 2, 5, HexPeriodicity::xy});
    FAIL("no exception");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 3);
    CHECK_THAT(e.lines()[0], Catch::Contains("radius"));
    CHECK_THAT(e.lines()[1], Catch::Contains("nx = 2"));
    CHECK_THAT(e.lines()[2], Catch::Contains("ny = 5"));
  }
}

}  // namespace ddem

namespace ddem {

TEST_CASE("hex periodicity names round trip", "[hex]") {
  for (auto name : hex_periodicity_names()) {
    const auto p = parse_hex_periodicity(name);
    REQUIRE(p.has_value());
    CHECK(hex_periodicity_name(*p) == name);
  }
  CHECK(hex_periodicity_names()[1] == "y_only");
  CHECK_FALSE(parse_hex_periodicity("x").has_value());
}

}  // namespace ddem
