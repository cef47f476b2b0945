#pragma once
// Stability of the DDEM strain coupling (design.md §3 item 4) on a periodic hexagonal cell:
// does a small strain perturbation stay bounded under a scheme, and the largest kn/Ep for which
// it does (by bisection), beside the closed-form prediction.
#include <vector>

#include "physics/material.hpp"

namespace ddem {

struct StrainStabilityCase {
  StrainScheme scheme = StrainScheme::block_jacobi;
  double kt_over_kn = 0;
  double nu_p = 0.25;
  Plane plane = Plane::plane_stress;
  double dt_factor = 0.8;  ///< dt / dt_cr (the DEM critical step)
  int steps = 1500;
  int cells = 8;           ///< hexagonal cell of cells x cells discs
};

/// Largest |strain| over the run relative to a 1e-6 strain perturbation put on the equilibrated
/// start (infinity if the state stops being finite).
double strain_growth(const StrainStabilityCase& c, double kn_over_ep);

/// A perturbation is called stable when its growth stays below this (a contracting iteration
/// leaves it near 1; the dynamic response it excites stays O(1)); an unstable one grows
/// geometrically far past it within the steps run.
constexpr double kStableGrowth = 10;

/// Lagged scheme's predicted critical kn/Ep on a hexagonal packing:
/// (6/pi)(kn/Ep) max(bulk, (1 + kt/kn)(1 + nu_p)/2) = 1, bulk = 1 - nu_p (plane stress) or
/// (1 + nu_p)(1 - 2 nu_p) (plane strain).
double lagged_critical_kn_over_ep(double kt_over_kn, double nu_p, Plane plane);

struct StabilityLimit {
  double largest_stable = 0;  ///< kn/Ep
  bool capped = false;        ///< stable up to the search's upper end
  int runs = 0;
};

/// Bisection (in log kn/Ep) for the largest stable kn/Ep in [lo, hi], to a relative width `rel`.
StabilityLimit largest_stable_kn_over_ep(const StrainStabilityCase& c, double lo = 1e-3,
                                         double hi = 1e3, double rel = 1e-3);

}  // namespace ddem
