#pragma once
// Energy and momentum of a System at its current step (design.md §7: computed only when a scene
// asks for them, never inside the time-step loop).
//
// Kinetic energies use the full-step velocities v_n = v_{n-1/2} + dt/2 f_n / m, so the total is
// the leapfrog's energy at step n. For an undamped run it is not exactly constant: it oscillates
// by O((omega dt)^2) around the conserved "shadow" energy, but has no secular drift.
#include "solve/system.hpp"

namespace ddem {

struct Energies {
  double kinetic = 0;     ///< sum m v^2 / 2 (J)
  double rotational = 0;  ///< sum I omega^2 / 2
  double normal = 0;      ///< sum kn h^2 / 2 over bonds
  double tangential = 0;  ///< sum kt u_t^2 / 2 over bonds
  /// DDEM particle strain energy sum A_i eps_i.C_p.eps_i / 2 (physics/ddem.hpp), a function of
  /// the state in every scheme (at balance it equals sum eps_i.tau_i / 2, never negative).
  double particle = 0;
  double total() const { return kinetic + rotational + normal + tangential + particle; }
};

/// Energies at the current step. Precondition: forces are those of the current configuration.
Energies energies(const System& s);

/// The leapfrog's discrete energy at step n:
///   I_n = sum m v_{n-1/2} . v_{n+1/2} / 2 + sum I w_{n-1/2} w_{n+1/2} / 2 + U(x_n)
///       = kinetic + rotational + U - dt^2/8 sum (|f|^2 / m + M^2 / I).
/// For a linear(ised) system it is exactly conserved by the central-difference scheme, so it
/// shows a secular drift free of the bounded O((omega dt)^2) oscillation of the full-step energy.
/// With the geometric nonlinearity of finite amplitudes it is conserved up to that nonlinearity.
double leapfrog_invariant(const System& s);

struct Momentum {
  double px = 0, py = 0;  ///< linear momentum (kg m/s)
  double lz = 0;          ///< angular momentum about the origin: sum (x p_y - y p_x) + I omega
};

/// Momentum at the current step (full-step velocities), free particles only.
Momentum momentum(const System& s);

}  // namespace ddem
