#include "sample/gaps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "sample/cell_grid.hpp"

namespace ddem {

BondGaps bond_gaps(const Sample& s) {
  BondGaps g;
  g.max_bonded = -std::numeric_limits<double>::infinity();
  g.min_unbonded = std::numeric_limits<double>::infinity();
  std::unordered_set<std::uint64_t> bonded;
  bonded.reserve(2 * s.bonds.size());
  const auto key = [](std::size_t i, std::size_t j) {
    return (static_cast<std::uint64_t>(std::min(i, j)) << 32) | std::max(i, j);
  };
  for (const Bond& b : s.bonds) {
    double dx = 0, dy = 0;
    reference_branch(s, b, dx, dy);
    g.max_bonded = std::max(g.max_bonded, std::hypot(dx, dy) - s.r[b.i] - s.r[b.j]);
    bonded.insert(key(static_cast<std::size_t>(b.i), static_cast<std::size_t>(b.j)));
  }
  double rmax = 0;
  for (const double r : s.r) rmax = std::max(rmax, r);
  if (s.size() < 2) return g;
  const detail::CellGrid grid(s.box, 3 * rmax, s.x, s.y);
  for (std::size_t i = 0; i < s.size(); ++i)
    grid.for_each_candidate(i, [&](std::size_t j) {
      if (bonded.count(key(i, j))) return;
      double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
      if (s.box.periodic_x) dx += detail::nearest_image(dx, s.box.lx()) * s.box.lx();
      if (s.box.periodic_y) dy += detail::nearest_image(dy, s.box.ly()) * s.box.ly();
      g.min_unbonded = std::min(g.min_unbonded, std::hypot(dx, dy) - s.r[i] - s.r[j]);
    });
  return g;
}

}  // namespace ddem
