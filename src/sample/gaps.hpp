#pragma once
// Gaps between disc surfaces, g = |d| - r_i - r_j (negative: overlap), of bonded pairs and of the
// nearest unbonded neighbours: whether an inflation of every radius by the same amount can make
// exactly the bonded pairs overlap (io/lammps_export.hpp uses it for granular contacts).
#include "sample/sample.hpp"

namespace ddem {

struct BondGaps {
  double max_bonded = 0;    ///< largest gap of a bonded pair (m), reference configuration
  /// smallest gap of an unbonded pair within 3 rmax (m); +infinity if there is none
  double min_unbonded = 0;
};

/// Precondition: check_sample(s) is empty (coordinates inside periodic boxes longer than 6 rmax).
BondGaps bond_gaps(const Sample& s);

}  // namespace ddem
