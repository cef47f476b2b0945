#pragma once
// Regular hexagonal (triangular) lattice of equal touching discs: the closed-form reference
// of design.md §4.
#include <array>
#include <optional>
#include <string_view>

#include "sample/sample.hpp"

namespace ddem {

/// Which axes of the lattice box are periodic.
enum class HexPeriodicity {
  xy,      ///< periodic in x and y: every disc has exactly 6 bonds (Z = 6)
  y_only,  ///< periodic in y, walls in x: the box in x is [xmin - R, xmax + R] of the centres
};

/// "xy", "y_only": the one HexPeriodicity <-> name table.
std::string_view hex_periodicity_name(HexPeriodicity p);
std::optional<HexPeriodicity> parse_hex_periodicity(std::string_view name);
std::array<std::string_view, 2> hex_periodicity_names();

struct HexLatticeParams {
  double radius = 0;  ///< R (m), > 0; centre spacing 2R, rows sqrt(3) R apart
  int nx = 0;         ///< discs per row (columns), >= 1; >= 3 when periodic in x
  int ny = 0;         ///< rows; even and >= 4 when periodic in y (the default always is)
  HexPeriodicity periodicity = HexPeriodicity::xy;
};

/// Builds the lattice. Row j (0-based, y = (j + 1/2) sqrt(3) R) holds nx discs 2R apart; odd
/// rows are shifted by +R in x. Periodic in x: box [0, 2R nx) x [0, sqrt(3) R ny), centres at
/// x = 2R i + R (j mod 2) + R/2. y_only: box [0, 2R nx + R] in x (so xmin - R = 0, xmax + R = xhi
/// for nx >= 1, ny >= 2), centres at x = R + 2R i + R (j mod 2).
/// Particles are numbered row by row (i fastest). Bonds come from make_bonds with a gap
/// tolerance of 1e-6 R, so exactly the touching neighbours are bonded, with r0 = 2R to round-off
/// (stress free). fixed is empty; origin names the parameters.
/// Throws InputError (one line per problem) for invalid parameters.
Sample make_hex_lattice(const HexLatticeParams& p);

}  // namespace ddem
