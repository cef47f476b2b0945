#pragma once
// The measured stability limit of the explicit time step, beside the critical step ddem reports
// (solve/critical_dt.hpp): the largest dt / dt_cr for which a small random perturbation of a
// sample stays bounded, found by bisection. ddem's promise is that this ratio is >= 1 for every
// accepted scene (a reported dt_cr above the measured limit would let a default run blow up),
// and that the default safety is stable; the extreme-case sweep (studies/extreme-cases/) checks
// it over kt/kn, kn/Ep, nu_p, every strain scheme and several samples.
//
// Stability test at a factor f: the sample at rest plus random velocities (a perturbation of
// all modes), stepped `steps` steps at dt = f dt_cr without damping; unstable when the energy
// grows by more than kUnstableGrowth (or stops being finite). Near the limit an unstable mode
// grows like |lambda|^n with |lambda| - 1 ~ sqrt(f / f_limit - 1): with 4000 steps and a growth
// threshold of 1e4 the bisection resolves the limit to ~1e-5 relative, below its tolerance.
#include <cstdint>

#include "physics/material.hpp"
#include "sample/sample.hpp"

namespace ddem {

struct StepLimitOptions {
  int steps = 4000;
  double lo = 0.25, hi = 2.0;  ///< bracket of dt / dt_cr
  double rel = 1e-3;           ///< relative width of the final bracket
  double default_safety = 0.8;
  std::uint64_t seed = 1;
};

struct StepLimit {
  double dt_cr = 0;               ///< reported critical step (s)
  /// The measured limit over dt_cr: the middle of the final bisection bracket (its relative
  /// width is `rel`; lo, hi when the limit lies outside the search range).
  double measured_over_reported = 0;
  bool capped = false;            ///< stable up to `hi`
  bool unstable_below = false;    ///< unstable at `lo` already
  bool stable_at_default = false; ///< a run at default_safety x dt_cr stays bounded
  /// A run at kJustBelow x dt_cr stays bounded: the reported dt_cr is not above the limit (to
  /// within 1 - kJustBelow). At exactly the limit the marginal mode grows linearly, so the test
  /// sits just below it.
  bool stable_just_below = false;
  int runs = 0;
};

/// An energy growth beyond this factor is instability (a bounded linear response keeps the
/// energy of its initial perturbation).
constexpr double kUnstableGrowth = 1e4;
constexpr double kJustBelow = 0.999;

/// Whether a perturbation of `sample` stays bounded at dt = factor x dt_cr.
bool stable_at(const Sample& sample, const Material& material, double dt_cr, double factor,
               const StepLimitOptions& options = {});

StepLimit measure_step_limit(const Sample& sample, const Material& material,
                             const StepLimitOptions& options = {});

}  // namespace ddem
