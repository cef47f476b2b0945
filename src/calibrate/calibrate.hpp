#pragma once
// Calibration: invert the micro-macro tables (design.md §6) for a target (calibrate/target.hpp).
//
//   target + tables --inversion (NLopt)--> micro parameters kt/kn, kn/Ep, nu_p, then
//   kn = E / Phi_E (closed form), Ep = kn / (kn/Ep), rho_p = rho / (1 - n)
//
// The unknowns are the table axes the target leaves free (kt_over_kn; for DDEM also kn_over_ep,
// nu_p), at the target's porosity (interpolated between the table's porosities, never
// extrapolated: the caller computes a table for a porosity outside them, see
// missing_points.hpp). For any values of them, kn follows in closed form as the weighted
// least-squares scale of the scale targets (E: log kn = log(E / Phi_E); c: log kn =
// log(rho c^2 / g^2), g = c / sqrt(kn / rho) from the table), so only the shape of the response
// is searched. The misfit is the sum of squared normalised residuals r_i / tol_i of E, nu, c_l,
// c_s; a target is reached when every |r_i / tol_i| <= 1 (and a known Ep within 1e-6 relative,
// or within its bounds).
//
// Algorithms (NLopt's C API; results as words by nlopt_result_word):
//  1. global: GN_DIRECT_L over the free box in the tables' interpolation coordinates (sqrt kt/kn,
//     log10 kn/Ep, nu_p) scaled to [0, 1]: deterministic (no random numbers), needs no gradient
//     and no start, and the box is small (1 to 3 dimensions) with a cheap objective, so a
//     global search costs milliseconds and cannot be trapped by a local minimum of a non-convex
//     misfit (Phi_nu of DDEM folds over kn/Ep). A known Ep enters it as a penalty.
//  2. local polish: LN_COBYLA from several deterministic starts (the DIRECT optimum and the best
//     distinct points of a regular scan of the box): derivative-free (the PCHIP interpolant is
//     C1 but its gradient is not available in closed form, and finite differences at cell
//     boundaries are unreliable), and it is NLopt's local algorithm that takes nonlinear
//     inequality and equality constraints, which a known or bounded Ep is (kn depends on the
//     other parameters). BOBYQA would handle bounds only.
//  The best polished answer wins (ties: the earlier start), so the answer is bit-for-bit
//  reproducible.
//
// Under-determined targets (e.g. DDEM with E and nu only: one shape equation, three unknowns):
// the solution family is sampled (roots of the shape residual along every axis-parallel edge of
// a regular grid over the free box, refined by bisection), reported, and one member is picked
// by a stated rule: the most interior member (largest distance to the free box's faces in the
// scaled coordinates; ties: the earlier one), i.e. the answer furthest from the table's edges,
// where the interpolation is best supported. Known values (fixed or bounded) come first: they
// shrink the box before anything is searched.
//
// Infeasible targets: CalibrationResult::feasible is false, with the best fit, the reachable
// range of each shape quantity at the target's porosity, and what would reach it (DDEM with
// nu_p above the target, other porosities of the table).
//
// Uncertainty: each table column used has, at the answer, the realisation standard deviation
// sd (the scatter of one table-sized sample) and the leave-one-out interpolation error; the
// answer is re-solved (local polish from the answer) with each column shifted by
// sqrt(sd^2 + loo^2), and the parameter shifts add in quadrature. For a family member, the
// re-solve moves only the axis its root was found along. An answer whose shift exceeds 10 %
// of its axis' range is flagged ill-posed (a flat Phi_nu). The same re-solve with each target
// shifted by its tolerance gives the tolerance band: how far the parameters may move while the
// target is still reached.
//
// No global state: calibrate() is a pure function of its arguments.
#include <optional>
#include <string>
#include <vector>

#include "calibrate/target.hpp"
#include "study/interpolate.hpp"

namespace ddem {

/// The tables a calibration may use. Either may be absent (then that model is unavailable).
struct CalibrationTables {
  const GridInterpolator* dem = nullptr;   ///< kn_over_ep = 0 (fixed), axes porosity, kt_over_kn
  const GridInterpolator* ddem = nullptr;  ///< axes porosity, kt_over_kn, kn_over_ep, nu_p
  std::string dem_source, ddem_source;     ///< where they came from (messages, provenance)
};

/// One NLopt stage.
struct NloptStage {
  std::string algorithm;  ///< "GN_DIRECT_L", "LN_COBYLA"
  std::string result;     ///< NLopt's return code as a word ("xtol_reached", ...)
  int evaluations = 0;
  double misfit = 0;  ///< objective at the stage's answer
};

/// The model's predictions at a set of micro parameters (kn included).
struct Prediction {
  double E_plane_strain = 0, nu_plane_strain = 0, E_plane_stress = 0, nu_plane_stress = 0;
  double c_l = 0, c_s = 0;  ///< m/s, continuum (sqrt((K + mu) / rho), sqrt(mu / rho))
};

/// A candidate answer (free and fixed parameters all filled in).
struct Candidate {
  MicroParameters micro;  ///< kt_over_kn, kn_over_ep (0: DEM), nu_p, plane of the table
  double kn = 0;          ///< Pa
  double kt = 0;          ///< Pa
  double ep = 0;          ///< Pa; 0 for DEM
  double misfit = 0;
  double max_residual = 0;  ///< largest |r_i / tol_i|
};

/// 1-sigma uncertainty of the answer (see the header).
struct Uncertainty {
  double kt_over_kn = 0, kn_over_ep = 0, nu_p = 0;  ///< absolute
  double kn_rel = 0, ep_rel = 0;                    ///< relative
  bool ill_posed = false;
  std::string note;  ///< why it is ill-posed, or what the numbers mean
  /// How far the parameters may move while the target is still reached: the same re-solve with
  /// each target shifted by its tolerance (quadrature). Any value within it reproduces the
  /// target as well as the answer does.
  struct Band {
    double kt_over_kn = 0, kn_over_ep = 0, nu_p = 0, kn_rel = 0, ep_rel = 0;
  } tolerance_band;
};

/// A reachable range of a quantity at the target's porosity.
struct ReachableRange {
  std::string quantity;  ///< "nu (plane_strain)", "c_l / c_s", ...
  double target = 0, min = 0, max = 0;
};

struct ModelAttempt {
  Model model = Model::dem;
  std::string table;  ///< source of the table
  bool feasible = false;
  Candidate best;
  std::vector<ReachableRange> reachable;
  std::vector<NloptStage> stages;
};

struct CalibrationResult {
  bool feasible = false;
  Model model = Model::dem;
  Candidate answer;  ///< the calibrated parameters (best fit when infeasible)
  double porosity = 0, rho = 0, rho_p = 0;
  Prediction predicted;
  /// Residuals in the target's own units: (quantity, predicted - target, tolerance in units).
  struct Residual {
    std::string quantity, unit;
    double target = 0, predicted = 0, tolerance = 0;
  };
  std::vector<Residual> residuals;
  Uncertainty uncertainty;
  std::vector<NloptStage> stages;        ///< of the chosen model
  std::vector<ModelAttempt> attempts;    ///< every model tried, in order
  bool under_determined = false;
  std::vector<std::string> free_axes;    ///< the axes searched
  std::vector<Candidate> family;         ///< sampled solution family (under-determined only)
  std::string pick_rule;                 ///< how the answer was chosen from the family
  std::vector<std::string> suggestions;  ///< infeasible: what would reach the target
  std::string table;                     ///< source of the table used
};

/// Calibrates `target` on `tables`. Throws InputError (one line per problem) for a target that
/// the tables cannot be asked about: no table for the requested model, a porosity outside the
/// table (the message says which porosities it covers), fixed or bounded values outside the
/// table's range, mixed families. Infeasible targets are not errors: see feasible.
CalibrationResult calibrate(const CalibrationTarget& target, const CalibrationTables& tables);

/// The predictions of a model table at `micro` with scale kn, porosity n and bulk density rho.
Prediction predict(const GridInterpolator& table, const MicroParameters& micro, double kn,
                   double porosity, double rho);

/// NLopt's return code as a word ("success", "xtol_reached", "roundoff_limited", ...).
std::string nlopt_result_word(int code);

}  // namespace ddem
