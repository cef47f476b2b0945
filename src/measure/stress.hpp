#pragma once
// Love–Weber average stress of a bonded-disc System in its current state (design.md §1).
//
//   sigma = (1 / (A t)) sum_bonds sym( l (x) f_i ) = -(1 / (A t)) sum_bonds sym( l (x) f_j ),
//
// l the current branch vector from i to the (current) periodic image of j, f_i the bond's force
// on i (f_j = -f_i). Sign: tension positive (continuum convention): a stretched bond pulls i
// towards j, f_i parallel to l, a positive contribution. Exactly the volume average of the
// stress in a sample in equilibrium (for a non-periodic one, the boundary forces' sum of x (x) F
// over A); out of equilibrium it is the bond part of the stress (no kinetic term: quasi-static
// use). The tangential forces make l (x) f non-symmetric only out of moment equilibrium;
// the symmetric part is returned.
//
// Units: System's kn, kt already include the thickness t, so bond forces are N over the whole
// thickness; dividing by t (System::thickness, the material's) gives stress per unit thickness
// in Pa.
//
// Area A (current configuration):
//   both axes periodic: |a1 x a2| of the current cell (System::a1, a2);
//   one axis periodic: the current cell vector on that axis crossed with the reference box
//     length on the walled one (e.g. y only: |(Lx, 0) x a2|);
//   no periodic axis: the reference box area (the box is not moved with the particles).
#include "solve/stress2.hpp"
#include "solve/system.hpp"

namespace ddem {

/// Area (m^2 per unit thickness) that average_stress divides by (rules above).
double love_weber_area(const System& s);

/// Love–Weber average stress (Pa, tension positive) of the current configuration.
/// Precondition: none beyond a constructed System; no forces need to be current (the bonds are
/// evaluated here with System::evaluate_bond, O(n_bonds), from positions, rotations and, for
/// DDEM, the particle strains).
Stress2 average_stress(const System& s);
/// The same with an explicit thickness t (m, > 0) in place of System::thickness (kept for
/// callers written before System carried its thickness, e.g. tests/physics/test_ddem.cpp).
Stress2 average_stress(const System& s, double thickness);

}  // namespace ddem
