#pragma once
// Bonding: join every pair of discs closer than a gap tolerance, across periodic boundaries too.
#include "sample/sample.hpp"

namespace ddem {

/// Replaces s.bonds by a bond for every pair (i, j) whose gap |d| - r_i - r_j is below
/// gap_tolerance (m), d being the branch vector from i to the nearest periodic image of j
/// (img in {-1, 0, 1} on periodic axes, 0 on walled ones). Each bond stores r0 = |d| exactly as
/// reference_branch() computes it, so the sample is stress free by construction (the overlap
/// h0 = r_i + r_j - r0 may be a few % of a radius in dense packings, or negative for a gap).
/// The result is sorted as normalise_bonds() leaves it: (i, j) ascending, i < j, each pair once.
///
/// Preconditions, reported together as InputError (one line each):
///  - x, y, r have equal lengths; radii > 0; gap_tolerance finite with 2 rmax + gap_tolerance > 0;
///  - on a periodic axis every centre lies in [lo, hi) (wrapped) and the length exceeds
///    2 (2 rmax + gap_tolerance), so the nearest image is the only one that can bond.
/// Cost O(N) with a cell grid (measured 0.37 s for 10^6 discs, 2.5e6 bonds, Release build).
/// Thread safe: touches nothing but s.
void make_bonds(Sample& s, double gap_tolerance);

}  // namespace ddem
