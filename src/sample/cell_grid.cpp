#include "sample/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace ddem::detail {
namespace {

std::int32_t cells_along(double length, double cutoff) {
  const double n = std::floor(length / cutoff);
  if (!(n >= 1)) return 1;
  return n > 1e6 ? 1000000 : static_cast<std::int32_t>(n);
}

std::int32_t bin(double v, double lo, double cell_size, std::int32_t n) {
  const double c = std::floor((v - lo) / cell_size);
  // Clamping keeps walled axes correct (points beyond the box share the edge cell, and clamping
  // never separates two points by more than one cell) and absorbs v == hi round-off on
  // periodic ones.
  if (!(c >= 0)) return 0;
  if (c >= n) return n - 1;
  return static_cast<std::int32_t>(c);
}

}  // namespace

std::vector<CellGrid::Neighbours> CellGrid::neighbour_lines(std::int32_t n, bool periodic) {
  std::vector<Neighbours> out(static_cast<std::size_t>(n));
  for (std::int32_t c = 0; c < n; ++c) {
    Neighbours& nb = out[static_cast<std::size_t>(c)];
    for (std::int32_t d = -1; d <= 1; ++d) {
      std::int32_t k = c + d;
      if (periodic) {
        k = (k + n) % n;
      } else if (k < 0 || k >= n) {
        continue;
      }
      // With one or two cells a periodic line reaches the same cell twice: keep it once.
      if (std::find(nb.cell.begin(), nb.cell.begin() + nb.count, k) == nb.cell.begin() + nb.count)
        nb.cell[static_cast<std::size_t>(nb.count++)] = k;
    }
  }
  return out;
}

CellGrid::CellGrid(const Box& box, double cutoff, const std::vector<double>& x,
                   const std::vector<double>& y) {
  const std::size_t n = x.size();
  ncx_ = cells_along(box.lx(), cutoff);
  ncy_ = cells_along(box.ly(), cutoff);
  const double cap = 2.0 * static_cast<double>(n) + 64.0;
  while (static_cast<double>(ncx_) * ncy_ > cap) {
    if (ncx_ >= ncy_)
      ncx_ = std::max<std::int32_t>(1, ncx_ / 2);
    else
      ncy_ = std::max<std::int32_t>(1, ncy_ / 2);
  }
  const double csx = box.lx() / ncx_, csy = box.ly() / ncy_;

  const std::size_t ncell = static_cast<std::size_t>(ncx_) * static_cast<std::size_t>(ncy_);
  cell_of_.resize(n);
  start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t c = bin(y[i], box.ylo, csy, ncy_) * ncx_ + bin(x[i], box.xlo, csx, ncx_);
    cell_of_[i] = c;
    ++start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  items_.resize(n);
  std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] =
        static_cast<std::int32_t>(i);

  nbx_ = neighbour_lines(ncx_, box.periodic_x);
  nby_ = neighbour_lines(ncy_, box.periodic_y);
}

}  // namespace ddem::detail
