#include "sample/tiling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace ddem {
namespace {

/// Tile index and image after following image `img` from tile t on an axis of n tiles:
/// inside the big box the image becomes 0; past its edge it wraps and keeps its sign.
void follow(int t, int img, int n, int& t_out, int& img_out) {
  const int u = t + img;
  if (u < 0) {
    t_out = u + n;
    img_out = img;
  } else if (u >= n) {
    t_out = u - n;
    img_out = img;
  } else {
    t_out = u;
    img_out = 0;
  }
}

/// x + shift, kept inside [lo, hi) of the tiled box: the sum can round up to hi when x is within
/// an ulp of the cell's upper edge; stepping down one ulp keeps the wrap invariant and is far
/// below the stress-free round-off quoted in the header.
double shifted(double x, double shift, double hi, bool periodic) {
  const double v = x + shift;
  return (periodic && v >= hi) ? std::nextafter(hi, -std::numeric_limits<double>::infinity()) : v;
}

}  // namespace

Sample tile(const Sample& cell, int nx, int ny) {
  std::vector<Problem> problems;
  if (nx < 1) problems.push_back({"tile/0", std::to_string(nx), "must be >= 1"});
  if (ny < 1) problems.push_back({"tile/1", std::to_string(ny), "must be >= 1"});
  if (nx > 1 && !cell.box.periodic_x)
    problems.push_back({"tile/0", std::to_string(nx), "the sample is not periodic in x; only 1 is allowed"});
  if (ny > 1 && !cell.box.periodic_y)
    problems.push_back({"tile/1", std::to_string(ny), "the sample is not periodic in y; only 1 is allowed"});
  const double total = static_cast<double>(cell.size()) * std::max(nx, 1) * std::max(ny, 1);
  if (total > static_cast<double>(kMaxParticles))
    problems.push_back({"tile", "[" + std::to_string(nx) + ", " + std::to_string(ny) + "]",
                        format_number(total) + " particles tiled are more than the " +
                            std::to_string(kMaxParticles) + " a sample may have"});
  throw_if_any(problems);

  const std::size_t n = cell.size();
  const std::size_t ntile = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  const double lx = cell.box.lx(), ly = cell.box.ly();

  Sample out;
  out.box = cell.box;
  out.box.xhi = nx == 1 ? cell.box.xhi : cell.box.xlo + nx * lx;
  out.box.yhi = ny == 1 ? cell.box.yhi : cell.box.ylo + ny * ly;
  out.x.reserve(n * ntile);
  out.y.reserve(n * ntile);
  out.r.reserve(n * ntile);
  out.bonds.reserve(cell.bonds.size() * ntile);
  out.fixed.reserve(cell.fixed.size() * ntile);

  for (int ty = 0; ty < ny; ++ty) {
    for (int tx = 0; tx < nx; ++tx) {
      const std::int32_t base =
          static_cast<std::int32_t>((static_cast<std::size_t>(ty) * nx + tx) * n);
      for (std::size_t k = 0; k < n; ++k) {
        out.x.push_back(shifted(cell.x[k], tx * lx, out.box.xhi, out.box.periodic_x && nx > 1));
        out.y.push_back(shifted(cell.y[k], ty * ly, out.box.yhi, out.box.periodic_y && ny > 1));
        out.r.push_back(cell.r[k]);
      }
      for (const Bond& b : cell.bonds) {
        int jx, jy, ix, iy;
        follow(tx, b.img_x, nx, jx, ix);
        follow(ty, b.img_y, ny, jy, iy);
        Bond c;
        c.i = base + b.i;
        c.j = static_cast<std::int32_t>((static_cast<std::size_t>(jy) * nx + jx) * n) + b.j;
        c.img_x = static_cast<std::int8_t>(ix);
        c.img_y = static_cast<std::int8_t>(iy);
        c.r0 = b.r0;
        out.bonds.push_back(c);
      }
      for (std::int32_t f : cell.fixed) out.fixed.push_back(base + f);
    }
  }
  // A grid of tiles: a tile's neighbour above is nx tiles further in the tile-major order, so
  // the stepper would fetch its particles from far out of cache (perf on the 20 x 20 tiles of
  // 2500 discs of `ddem bench`'s 1e6 case: a quarter of the DEM bond pass on the loads of end
  // j's forces). Bands across the whole box instead (as a random packing is numbered): bonded
  // particles at most ~2 bands apart. That case's DEM finite kt = 0 row went from 5.0e7 to
  // 9.6e7 particle-steps/s (results/bench/solver.json at 482b1ee and at 4ab26ba).
  if (nx > 1 && ny > 1 && n > 0) {
    const double rmax = *std::max_element(out.r.begin(), out.r.end());
    renumber(out, band_order(out.box, 2 * rmax, out.x, out.y));  // normalises the bonds
  } else {
    normalise_bonds(out);
  }
  out.origin = cell.origin + " | tile " + std::to_string(nx) + "x" + std::to_string(ny);
  return out;
}

}  // namespace ddem
