#pragma once
// The watchdog of every explicit run (run_scene): at a stated cadence and after the last step it
// checks that
//  1. the state is finite (positions, velocities, rotations, DDEM strains), and
//  2. for a run that nothing drives (no boundary velocity pulse, no imposed cell motion), the
//     conserved energy has not grown: the leapfrog invariant I_n (measure/energy.hpp), exactly
//     conserved by the central-difference scheme on a linear system and lowered by damping, stays
//     below kEnergyGrowthBound times its initial value (plus a floor for a run that starts at
//     rest). Physics cannot gain energy without a source: I_n varies only by the geometric
//     nonlinearity of finite kinematics (orders of magnitude below the bound for elastic waves)
//     and, for a dissipative strain scheme, falls. An unstable mode grows exponentially, so the
//     bound only decides how soon it is caught, not whether. Driven runs gain energy by design;
//     they get the finiteness check only.
// A violation is a NumericalError naming the step, the time, the particle and the quantity.
#include <cstdint>

#include "solve/system.hpp"

namespace ddem {

inline constexpr double kEnergyGrowthBound = 2.0;

class Watchdog {
 public:
  /// Records the initial invariant of `s` (forces must be those of its configuration).
  Watchdog(const System& s, bool driven, double dt_cr);
  /// Throws NumericalError if `s` violates a check (see the header).
  void check(const System& s) const;
  /// Steps between checks for n particles: about 1e7 particle-steps, so its cost stays below
  /// 1 % of the run's.
  static std::int64_t cadence(std::size_t n_particles);

 private:
  bool driven_;
  double dt_cr_;
  double initial_ = 0, floor_ = 0;
};

}  // namespace ddem
