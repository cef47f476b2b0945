#pragma once
// Critical time step of the central-difference scheme: dt_cr = 2 / omega_max, with omega_max^2
// the largest eigenvalue of M^{-1/2} K M^{-1/2}, K the stiffness of the bonded network
// linearised about the reference configuration (physics/bond_law.hpp: linear_bond), over the
// free degrees of freedom (fixed particles excluded; rotations only when kt > 0).
//
// omega_max^2 is estimated by power iteration; its Rayleigh quotient approaches the eigenvalue
// from below, so the estimate is checked against a guaranteed upper bound (Gershgorin's circle
// theorem on the same matrix). If the iteration does not converge the bound is used instead.
//
// Cundall local damping with coefficient alpha scales a force by up to (1 + alpha) while it
// decelerates a particle, so the damped scheme's step is dt_cr / sqrt(1 + alpha): with
// options.local_damping the returned dt_cr includes that factor.
#include <cstdint>
#include <string>

#include "solve/system.hpp"

namespace ddem {

struct CriticalStepOptions {
  int max_iterations = 3000;
  double tolerance = 1e-7;  ///< stop when the Rayleigh quotient changes less than this (relative)
  std::uint64_t seed = 1;   ///< start vector (deterministic)
  double local_damping = 0; ///< Cundall alpha of the run: dt_cr is divided by sqrt(1 + alpha)
};

struct CriticalStep {
  double dt_cr = 0;               ///< 2 / (omega_max sqrt(1 + alpha)) (s)
  double omega_max = 0;           ///< rad/s, from the method below
  double omega_bound = 0;         ///< guaranteed upper bound (Gershgorin), rad/s
  std::string method;             ///< "power_iteration" or "gershgorin_bound"
  int iterations = 0;
  bool converged = false;
};

CriticalStep critical_time_step(const System& system, const CriticalStepOptions& options = {});

/// Gershgorin bound on omega_max^2 (always >= the true value).
double omega_max_squared_bound(const System& system);

}  // namespace ddem
