#pragma once
// Critical time step of the central-difference scheme: dt_cr = 2 / omega_max, with omega_max^2
// the largest eigenvalue of M^{-1/2} K M^{-1/2}, K the stiffness of the bonded network
// linearised about the reference configuration (physics/bond_law.hpp: linear_bond), over the
// free degrees of freedom (fixed particles excluded; rotations only when kt > 0).
//
// omega_max^2 is estimated by the Lanczos iteration (critical_dt.cpp): the largest Ritz value
// plus the residual norm of its Ritz pair, so the estimate errs upward, by at most the
// tolerance; it is checked against a guaranteed upper bound (Gershgorin's circle theorem on the
// same matrix). If the iteration does not converge within its steps (the clustered top of a
// large perfect lattice), the largest Ritz value over (1 - eps): above omega_max^2 with
// probability 1 - 1e-6 over the random start whatever the spectrum, eps ~ 1.5e-5 after 3000
// steps (Kuczynski & Wozniakowski; method "lanczos_bound"); the Gershgorin bound only where that
// is larger.
//
// Cundall local damping with coefficient alpha scales a force by up to (1 + alpha) while it
// decelerates a particle, so the damped scheme's step is dt_cr / sqrt(1 + alpha): with
// options.local_damping the returned dt_cr includes that factor.
//
// DDEM (the coupled system, strain update included):
//  - equilibrated scheme: the stepper integrates the condensed system, whose stiffness
//    K* = K_xx - K_xe (K_ee)^{-1} K_ex is below DEM's K_xx (a Schur complement of a PSD matrix),
//    so omega*_max <= omega_max and DEM's dt_cr is safe (and is used: DDEM never allows a larger
//    step than DEM with the same kn). omega_condensed reports omega*_max (Lanczos on
//    M^{-1/2} K* M^{-1/2}, strains balanced by solve/strain_condensation.hpp), erring upward as
//    DEM's estimate: not converged, the probable bound, at most DEM's omega_max.
//  - block_jacobi, relaxed, lagged: the lagged strain update makes the one-step map of the
//    state (x, v, eps) non-symmetric and its stability limit can lie below DEM's (the seed strip
//    at kt/kn 0, kn/Ep 5, nu_p 0.45 blows up at 0.8 of DEM's dt_cr). The limit is measured on
//    the operator the stepper applies: the linearised (small-strain) copy of the system is
//    advanced by the stepper itself from a seeded random state, renormalised every window (the
//    map is linear), and a safety s of DEM's step is unstable when the velocity norm's window
//    maximum grows by more than 5 % over the second half of the probe (a per-step growth of
//    ~1e-5: far below any blow-up within a run). A search on s in [1/64, 0.99] from the top,
//    guided by the probes' growth rates, brackets the limit to 1 % (critical_dt.cpp); dt_cr is
//    the stable end (method "step_map_probe"), 0.99 of DEM's step at most: the extreme-case
//    sweep (studies/extreme-cases/) measured limits down to 0.991 of DEM's step on random
//    packings where the probe found 0.99 stable, so DEM's own step is not claimed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/progress_line.hpp"
#include "solve/system.hpp"

namespace ddem {

struct CriticalStepOptions {
  int max_iterations = 3000;
  /// Stop when the Ritz pair's residual is below this (relative). The estimate theta + residual
  /// is then at most (1 + tolerance) theta, so dt_cr is at most tolerance / 2 below the limit:
  /// 5e-6 at 1e-5, far inside the default safety 0.8 and the probes' 1 % bracket. A tighter
  /// tolerance resolves the clustered top of long periodic chains for nothing: the seed strip
  /// tiled 1000 times (682 000 discs, kt = 0) took 2377 iterations (23 s) at 1e-7, 229 (1.2 s)
  /// at 1e-5; tiled 73 times 1671 against 102. On the strip tiled 1 to 73 times (both
  /// kinematics, kt/kn 0 and 0.5, 6 start vectors) omega_max at 1e-5 was 1.4e-7 to 3.4e-6 above
  /// its value at 1e-9, never below (test_critical_dt.cpp checks a subset).
  double tolerance = 1e-5;
  std::uint64_t seed = 1;   ///< start vector (deterministic)
  double local_damping = 0; ///< Cundall alpha of the run: dt_cr is divided by sqrt(1 + alpha)
  /// DDEM: account for the strain update (above). false: DEM's step of the same network (the
  /// strain stability study measures against it).
  bool coupled = true;
  int probe_steps = 8000;   ///< steps of one step-map probe (lagged schemes)
  /// Stepper threads of the probes (StepperOptions::threads: the same result for any count).
  /// The probes cost most of a large lagged-scheme scene: 7 probes of up to 8000 steps, one of
  /// them stable (the costly kind), took 35 s for studies/bench/scene-5e4-kt0.json's strip as
  /// DDEM (block_jacobi, kn/Ep 5; critical_dt.cpp).
  int threads = 1;
  /// Where a long estimate stands, one line at a time: at the Lanczos checks from iteration 256
  /// on (its residual against the tolerance) and before every step-map probe (which safety);
  /// empty: silent. `ddem run` prints them after its first 2 s (a lagged DDEM scheme's probes
  /// take ~35 s at 5e4 discs).
  ProgressLine progress;
};

struct CriticalStep {
  double dt_cr = 0;               ///< 2 / (omega_max sqrt(1 + alpha)) (s)
  double omega_max = 0;           ///< rad/s, from the method below
  double omega_bound = 0;         ///< guaranteed upper bound (Gershgorin), rad/s
  std::string method;             ///< "lanczos", "lanczos_bound", "gershgorin_bound" or "step_map_probe"
  int iterations = 0;
  bool converged = false;
  double dt_cr_dem = 0;           ///< DEM's step of the same bonded network (s)
  double omega_condensed = 0;     ///< equilibrated DDEM: omega*_max of the condensed system
  double probe_safety = 1;        ///< lagged DDEM schemes: dt_cr / dt_cr_dem from the probe
  int probe_runs = 0;             ///< lagged DDEM schemes: probes run by the search
  /// false: unstable even at 1/64 of DEM's step (a lagged scheme above its kn/Ep limit): no
  /// time step runs this system; callers refuse it (experiment/scene.hpp require_stable_step).
  bool stable_step_exists = true;
};

CriticalStep critical_time_step(const System& system, const CriticalStepOptions& options = {});

/// Whether the stepper's one-step map at dt = safety * dem_dt_cr grows on the linearised copy of
/// `system` (above; exposed for tests).
bool step_map_unstable(const System& system, double dt, int steps, std::uint64_t seed = 1,
                       int threads = 1);
/// The same probe with its growth rate: per step, of the natural log of the norm's window
/// maximum, from the middle window of those it ran to the last (+inf if the state overflowed).
struct StepMapProbe {
  bool unstable = false;
  double rate = 0;
};
StepMapProbe step_map_probe(const System& system, double dt, int steps, std::uint64_t seed = 1,
                            int threads = 1);

/// The lagged schemes' search (critical_dt.cpp; exposed for tests): the largest safety in
/// [1/64, 0.99] at which `probe` (of a safety) is stable, to 1 %: `safety` was probed stable and
/// one at most 1 % above it unstable (unless safety = 0.99). stable_exists = false: unstable at
/// every safety tried down to 1/64 (safety is then 1/64).
struct SafetySearch {
  double safety = 0;
  bool stable_exists = true;
};
SafetySearch search_stable_safety(const std::function<StepMapProbe(double)>& probe);

/// The Lanczos check (critical_dt.cpp; exposed for tests): the largest eigenvalue theta of the
/// tridiagonal T (diagonal alpha, off-diagonal beta, one shorter) and the residual norm of its
/// Ritz pair when the next off-diagonal is b.
struct RitzPair {
  double theta = 0, residual = 0;
};
RitzPair top_ritz_pair(const std::vector<double>& alpha, const std::vector<double>& beta, double b);

/// Linear DDEM operator at the rest geometry (physics/bond_law.hpp linear_bond with the strain
/// terms of physics/ddem.hpp): generalised forces f = -dU/dq (per dof of q, M-unscaled) and
/// stress sums tau = -dU/deps for dofs q (ux, uy[, theta] per particle) and strains eps.
void linear_forces(const System& system, const std::vector<double>& q,
                   const std::vector<double>& eps, std::vector<double>& f, std::vector<double>& tau);

/// Gershgorin bound on omega_max^2 (always >= the true value).
double omega_max_squared_bound(const System& system);

}  // namespace ddem
