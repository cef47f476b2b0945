#pragma once
// Tiling: replicate a periodic cell into a larger periodic sample (e.g. 10^6 discs from a
// 5000-disc random cell in well under a second).
#include "sample/sample.hpp"

namespace ddem {

/// Returns nx * ny copies of `cell`: copy (tx, ty) is shifted by (tx Lx, ty Ly). A chain of
/// tiles (nx or ny is 1) numbers its particles ((ty nx + tx) N + k), i.e. tile-major, each tile
/// keeping the cell's own (spatially sorted) order; a grid (nx, ny > 1) is numbered for locality
/// over the whole box instead (band_order with bands 2 r_max wide, sample.hpp: bonded particles
/// within ~2 bands' populations, where tile-major puts a tile's upper neighbour nx N further).
/// The box grows to [xlo, xlo + nx Lx) x [ylo, ylo + ny Ly) and stays periodic on the cell's
/// periodic axes.
///
/// Bonds: every cell bond is copied into every tile. A bond whose image points into another tile
/// becomes an internal bond (img 0) to that tile's copy of j; one that crosses the new outer
/// boundary keeps its image. r0 is copied unchanged, so the r0 multiset is the cell's repeated
/// nx ny times, Z and the porosity are preserved, and the sample is stress free to round-off
/// (|r0 - |d|| ~ 1e-16 * nx Lx). fixed is replicated in every tile. Result normalised
/// (normalise_bonds) and valid for check_sample whenever the cell is.
///
/// Preconditions (InputError, one Problem each, at "tile/0", "tile/1" or "tile"): nx, ny >= 1; an
/// axis that is not periodic may only have n = 1; at most kMaxParticles in all.
Sample tile(const Sample& cell, int nx, int ny);

}  // namespace ddem
