// Tiling a periodic cell: Z, porosity and the r0 multiset are preserved; bonds across the new
// outer boundary keep their images; the result equals re-bonding the tiled sample.
#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <tuple>

#include "approx.hpp"
#include "core/error.hpp"
#include "sample/bonding.hpp"
#include "sample/random_packing.hpp"
#include "sample/tiling.hpp"

namespace ddem {
namespace {

RandomPackingParams periodic_cell(std::size_t n, std::uint64_t seed) {
  RandomPackingParams p;
  p.rmin = 1.003e-4;
  p.rmax = 1.449e-4;
  p.porosity = 0.1013;
  p.periodic_x = p.periodic_y = true;
  p.n_particles = n;
  p.seed = seed;
  // Square-ish: lx from the expected disc area, ly adjusted to the exact porosity.
  const double mean_r2 = (p.rmin * p.rmin + p.rmin * p.rmax + p.rmax * p.rmax) / 3;
  p.lx = std::sqrt(static_cast<double>(n) * M_PI * mean_r2 / (1 - p.porosity));
  return p;
}

double max_stress_free_error(const Sample& s) {
  double worst = 0;
  for (const Bond& b : s.bonds) {
    double dx, dy;
    reference_branch(s, b, dx, dy);
    worst = std::max(worst, std::abs(std::sqrt(dx * dx + dy * dy) - b.r0) / b.r0);
  }
  return worst;
}

}  // namespace

TEST_CASE("tiling preserves Z, porosity and the bond r0 multiset", "[tiling]") {
  const Sample cell = make_random_packing(periodic_cell(300, 11));
  const int nx = 3, ny = 2;
  const Sample big = tile(cell, nx, ny);
  const std::size_t nt = nx * ny;
  REQUIRE(big.size() == nt * cell.size());
  REQUIRE(big.bonds.size() == nt * cell.bonds.size());
  REQUIRE(check_sample(big).empty());
  CHECK(big.box.periodic_x);
  CHECK(big.box.periodic_y);
  REQUIRE_CLOSE(big.box.lx(), nx * cell.box.lx(), ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(big.box.ly(), ny * cell.box.ly(), ::ddem::test::kRoundOff);

  const SampleStats a = compute_stats(cell), b = compute_stats(big);
  CHECK(a.mean_coordination == b.mean_coordination);  // 2 (6B) / (6N) is the same rational
  // Same discs 6 times over 6 times the area: equal to the round-off of the compensated sum
  // and of nx Lx, ny Ly (a few ulp).
  REQUIRE_CLOSE(a.porosity, b.porosity, ::ddem::test::kRoundOff);
  CHECK(a.under_two_bonds.size() * nt == b.under_two_bonds.size());

  std::vector<double> ra, rb;
  for (const Bond& bd : cell.bonds)
    for (std::size_t t = 0; t < nt; ++t) ra.push_back(bd.r0);
  for (const Bond& bd : big.bonds) rb.push_back(bd.r0);
  std::sort(ra.begin(), ra.end());
  std::sort(rb.begin(), rb.end());
  CHECK(ra == rb);  // r0 is copied, never recomputed: exact

  // Only the bonds crossing the new outer boundary keep an image: one column (row) of tiles.
  std::size_t cell_ix = 0, cell_iy = 0, big_ix = 0, big_iy = 0;
  for (const Bond& bd : cell.bonds) {
    cell_ix += bd.img_x != 0;
    cell_iy += bd.img_y != 0;
  }
  for (const Bond& bd : big.bonds) {
    big_ix += bd.img_x != 0;
    big_iy += bd.img_y != 0;
  }
  REQUIRE(cell_ix > 0);
  REQUIRE(cell_iy > 0);
  CHECK(big_ix == cell_ix * ny);
  CHECK(big_iy == cell_iy * nx);

  // Stress free to round-off: branch components are differences of coordinates up to
  // 3 Lx ~ 120 r, so |d| carries ~ eps * 120 r / r0 ~ 1e-14 relative error; 1e-12 is a bound.
  CHECK(max_stress_free_error(big) < 1e-12);

  // A grid of tiles is numbered in bands across the whole box (band_order): bonded particles
  // lie within ~2 bands' populations in the order (~45 discs a band here), where tile-major
  // numbering puts a tile's neighbour above nx N = 900 further.
  std::int32_t reach = 0;
  for (const Bond& bd : big.bonds)
    if (bd.img_x == 0 && bd.img_y == 0) reach = std::max(reach, bd.j - bd.i);
  CHECK(reach < static_cast<std::int32_t>(cell.size()) / 2);

  // The tiled bonds are exactly what bonding the tiled sample finds (same gap rule).
  Sample rebonded = big;
  make_bonds(rebonded, 0.05 * 1.003e-4);
  REQUIRE(rebonded.bonds.size() == big.bonds.size());
  for (std::size_t k = 0; k < big.bonds.size(); ++k) {
    const Bond &p = big.bonds[k], &q = rebonded.bonds[k];
    REQUIRE(std::tie(p.i, p.j, p.img_x, p.img_y) == std::tie(q.i, q.j, q.img_x, q.img_y));
    REQUIRE(std::abs(p.r0 - q.r0) <= 1e-12 * p.r0);  // the round-off bound above
  }
}

TEST_CASE("tiling 1x1 is the identity and walled axes refuse copies", "[tiling]") {
  RandomPackingParams p = periodic_cell(200, 4);
  p.periodic_x = false;  // a strip, periodic in y only
  Sample cell = make_random_packing(p);
  cell.fixed = {0, 5};
  const Sample same = tile(cell, 1, 1);
  CHECK(same.x == cell.x);
  CHECK(same.y == cell.y);
  CHECK(same.r == cell.r);
  CHECK(same.fixed == cell.fixed);
  REQUIRE(same.bonds.size() == cell.bonds.size());
  for (std::size_t k = 0; k < cell.bonds.size(); ++k) {
    const Bond &a = cell.bonds[k], &b = same.bonds[k];
    REQUIRE(std::tie(a.i, a.j, a.img_x, a.img_y, a.r0) ==
            std::tie(b.i, b.j, b.img_x, b.img_y, b.r0));
  }

  // A grid renumbered: its fixed particles are the copies of the cell's.
  {
    Sample periodic = make_random_packing(periodic_cell(200, 4));
    periodic.fixed = {0, 5};
    const Sample grid = tile(periodic, 2, 2);
    REQUIRE(check_sample(grid).empty());
    std::vector<std::pair<double, double>> want, got;
    for (const std::int32_t f : periodic.fixed)
      for (int t = 0; t < 4; ++t)
        want.emplace_back(periodic.x[f] + (t % 2) * periodic.box.lx(), periodic.y[f] + (t / 2) * periodic.box.ly());
    for (const std::int32_t f : grid.fixed) got.emplace_back(grid.x[f], grid.y[f]);
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    CHECK(got == want);  // the same sums as tile() forms: exact
  }

  const Sample tall = tile(cell, 1, 3);
  CHECK(tall.size() == 3 * cell.size());
  CHECK_FALSE(tall.box.periodic_x);
  CHECK(tall.box.xhi == cell.box.xhi);
  const std::int32_t n = static_cast<std::int32_t>(cell.size());
  CHECK(tall.fixed == std::vector<std::int32_t>{0, 5, n, n + 5, 2 * n, 2 * n + 5});
  CHECK(check_sample(tall).empty());

  try {
    tile(cell, 2, 0);
    FAIL("no exception");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 2);
    CHECK_THAT(e.lines()[0], Catch::Contains("tile/1 = 0"));
    CHECK_THAT(e.lines()[1], Catch::Contains("not periodic in x"));
  }
}

TEST_CASE("10^6 discs by tiling a 5103-disc random cell 14 x 14", "[tiling][slow]") {
  const auto t0 = std::chrono::steady_clock::now();
  const Sample cell = make_random_packing(periodic_cell(5103, 2024));
  const auto t1 = std::chrono::steady_clock::now();
  const Sample big = tile(cell, 14, 14);
  const auto t2 = std::chrono::steady_clock::now();
  const double t_cell = std::chrono::duration<double>(t1 - t0).count();
  const double t_tile = std::chrono::duration<double>(t2 - t1).count();
  WARN("cell " << cell.size() << " discs: " << t_cell << " s; tiled to " << big.size() << " discs, "
               << big.bonds.size() << " bonds: " << t_tile << " s");
  REQUIRE(big.size() == 196 * cell.size());
  CHECK(big.size() >= 1000000);
  CHECK(compute_stats(big).mean_coordination == compute_stats(cell).mean_coordination);
  CHECK(check_sample(big).empty());
}

}  // namespace ddem
