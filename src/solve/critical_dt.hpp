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
//    step than DEM with the same kn). On request (options.condensed) omega_condensed reports
//    omega*_max (Lanczos on M^{-1/2} K* M^{-1/2}, strains balanced by
//    solve/strain_condensation.hpp), erring upward as DEM's estimate: not converged, the
//    probable bound, at most DEM's omega_max. Scenes do not ask for it, as it sets nothing: on
//    the 5e4-disc bench strip it took 12 s (365 iterations, one Cholesky solve each), against
//    0.1 s for DEM's step.
//  - block_jacobi, relaxed, lagged: the strain update lags the forces by a step, which makes
//    the one-step map of the state (x, v, eps) non-symmetric, and its stability limit can lie
//    below DEM's (the seed strip at kt/kn 0, kn/Ep 5, nu_p 0.45 blows up at 0.8 of DEM's dt_cr).
//    In the strains' compliance form z (eps = D^{1/2} z, solve/strain_condensation.hpp, whose
//    balance is K z = D^{1/2} tau0) each scheme is a preconditioned Richardson step on the
//    balance, z <- z + beta P_s^{-1} (D^{1/2} tau - z): block_jacobi P_s = I + blockdiag(H^),
//    beta = kBlockJacobiDamping; relaxed P_s = I, beta its relaxation; lagged P_s = I, beta = 1.
//    The stepper computes the forces f = -(K_xx x + K_xe eps) and the update from the same
//    (x_n, eps_n), then the leapfrog. For an eigenvalue lambda of the linearised map, with
//    Z = (lambda - 1) P_s + beta K and K^_ex = D^{1/2} K_ex:
//      z = -beta Z^{-1} K^_ex x,   ((lambda - 1)^2 / lambda) M x = -dt^2 K_lambda x,
//      K_lambda = K_xx - beta K^_xe Z^{-1} K^_ex.
//    On the unit circle, lambda = e^{i theta}, the left factor is -4 sin^2(theta / 2) M, real,
//    while Im(x* K_lambda x) = beta sin(theta) w* P_s w with w = Z^{-1} K^_ex x (P_s positive
//    definite): so an eigenvalue reaches the unit circle only at
//    lambda = -1 or 1 (or on a mode that does not touch the strains, which is DEM's). At 1 the
//    condition is K* x = 0 (the condensed stiffness: rigid motions, at any step). At small steps
//    the lag damps every coupled mode (lambda = e^{s dt}: M s^2 + (dt / beta) R s + K* = 0 to
//    first order, R = K^_xe K^{-1} P_s K^{-1} K^_ex positive semidefinite), and the
//    strain update alone, at fixed positions, converges where P = 2 P_s - beta K is positive
//    definite. So the step is stable up to the first dt at which -1 is an eigenvalue:
//      dt^2 K_eff x = 4 M x,   K_eff = K_{-1} = K_xx + beta K^_xe P^{-1} K^_ex  (>= K_xx; Z = -P),
//    dt_cr = 2 / omega_max, omega_max^2 the largest eigenvalue of M^{-1/2} K_eff M^{-1/2}: the
//    Lanczos iteration as for DEM, each step applying P^{-1}: block_jacobi by a Chebyshev
//    polynomial on the interval its damping guarantees, the error bound added upward (23 passes
//    over the bonds, no factor: memory and time linear in the discs); relaxed and lagged by a
//    sparse Cholesky factor of P (critical_dt.cpp lagged_limit_omega says why) (method
//    "lagged_lanczos"; not converged, the probable bound as for DEM, "lagged_lanczos_bound"),
//    never above DEM's step. Where P is not positive definite the
//    update diverges with the positions held (lagged above its kn/Ep limit, exact on a hex
//    lattice: experiment/strain_stability.hpp): no step is stable. Checked against the
//    stepper's own map (tests/solve/test_coupled_critical_dt.cpp: dense eigenvalues of the map,
//    and long runs of the linearised stepper 1 % below and above the limit).
#include <cstdint>
#include <string>
#include <vector>

#include "core/progress_line.hpp"
#include "solve/system.hpp"

namespace ddem {

struct CriticalStepOptions {
  int max_iterations = 3000;
  /// Stop when the Ritz pair's residual is below this (relative). The estimate theta + residual
  /// is then at most (1 + tolerance) theta, so dt_cr is at most tolerance / 2 below the limit:
  /// 5e-6 at 1e-5, far inside the default safety 0.8. A tighter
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
  /// Equilibrated DDEM: also compute omega_condensed (informational, above).
  bool condensed = false;
  /// Where a long estimate stands, one line at a time: at the Lanczos checks from iteration 256
  /// on (its residual against the tolerance); empty: silent. `ddem run` prints them after its
  /// first 2 s.
  ProgressLine progress;
};

struct CriticalStep {
  double dt_cr = 0;               ///< 2 / (omega_max sqrt(1 + alpha)) (s)
  double omega_max = 0;           ///< rad/s, from the method below
  double omega_bound = 0;         ///< guaranteed upper bound (Gershgorin), rad/s
  /// "lanczos", "lanczos_bound", "gershgorin_bound"; lagged DDEM schemes below DEM's step:
  /// "lagged_lanczos" or "lagged_lanczos_bound"
  std::string method;
  int iterations = 0;             ///< Lanczos iterations: DEM's, plus a lagged scheme's own
  bool converged = false;         ///< every Lanczos iteration run converged
  double dt_cr_dem = 0;           ///< DEM's step of the same bonded network (s)
  double omega_condensed = 0;     ///< equilibrated DDEM, options.condensed: omega*_max of K*
  /// false: a lagged scheme whose strain update diverges at fixed positions (above its kn/Ep
  /// limit): no time step runs this system; callers refuse it (experiment/scene.hpp
  /// require_stable_step).
  bool stable_step_exists = true;
};

CriticalStep critical_time_step(const System& system, const CriticalStepOptions& options = {});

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
