#pragma once
// Internal to src/sample: a uniform cell grid over a Box, for O(N) neighbour searches
// (bonding.cpp, random_packing.cpp). Not part of the public sample API.
#include <array>
#include <cstdint>
#include <vector>

#include "sample/sample.hpp"

namespace ddem::detail {

/// Image shift (-1, 0, 1) to add to j so that d + img * length is the nearest image of a
/// coordinate difference d = x_j - x_i with |d| < length (both coordinates wrapped).
inline int nearest_image(double d, double length) {
  if (d > 0.5 * length) return -1;
  if (d < -0.5 * length) return 1;
  return 0;
}

/// Bins points into square-ish cells of side >= cutoff, so every pair closer than cutoff (in the
/// nearest-image sense on periodic axes) lies in the same or adjacent cells.
///
/// Preconditions (callers check them and report InputError): on a periodic axis every coordinate
/// is in [lo, hi) and the length exceeds 2 * cutoff, so the nearest image is the only one within
/// cutoff. Walled (non-periodic) axes accept any finite coordinate (clamped to the edge cells).
/// The number of cells is capped at about 2N so a sparse or huge box costs no memory.
/// The grid copies nothing but its bins; x and y only need to outlive the constructor.
class CellGrid {
 public:
  CellGrid(const Box& box, double cutoff, const std::vector<double>& x,
           const std::vector<double>& y);

  /// Calls f(j) exactly once for every particle j > i in i's cell and its (distinct) neighbours.
  template <class F>
  void for_each_candidate(std::size_t i, F&& f) const {
    const std::int32_t c = cell_of_[i];
    const std::int32_t cx = c % ncx_, cy = c / ncx_;
    const Neighbours& nx = nbx_[cx];
    const Neighbours& ny = nby_[cy];
    for (int a = 0; a < ny.count; ++a) {
      const std::int32_t row = ny.cell[a] * ncx_;
      for (int b = 0; b < nx.count; ++b) {
        const std::int32_t cell = row + nx.cell[b];
        for (std::int32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
          const std::int32_t j = items_[k];
          if (static_cast<std::size_t>(j) > i) f(static_cast<std::size_t>(j));
        }
      }
    }
  }

 private:
  struct Neighbours {
    std::array<std::int32_t, 3> cell{};
    int count = 0;
  };
  static std::vector<Neighbours> neighbour_lines(std::int32_t n, bool periodic);

  std::int32_t ncx_ = 1, ncy_ = 1;
  std::vector<std::int32_t> cell_of_;  ///< cell of each particle
  std::vector<std::int32_t> start_;    ///< CSR offsets into items_, ncx*ncy + 1
  std::vector<std::int32_t> items_;    ///< particle indices grouped by cell, ascending in a cell
  std::vector<Neighbours> nbx_, nby_;  ///< distinct neighbour columns / rows of each column / row
};

}  // namespace ddem::detail
