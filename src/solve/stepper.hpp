#pragma once
// Explicit central-difference (leapfrog) integration of a System.
//
// Per step:  v_{n+1/2} = v_{n-1/2} + dt f_n / m,  x_{n+1} = x_n + dt v_{n+1/2},  f_{n+1} = F(x_{n+1}),
// and the same for rotations when the system has them. Fixed particles have inv_mass = 0.
//
// What a scene needs is derived once (Features) and dispatched once to a kernel compiled for
// that combination (design.md §7): make_stepper picks one template instantiation; advance() is
// one virtual call for any number of steps; the bond loop has no per-bond branch on features.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "solve/system.hpp"

namespace ddem {

/// The compiled axes. Kept small on purpose: kinematics (finite or small strain), rotation
/// (kt > 0), DDEM particle strains, and damping (quasi-static runs).
struct Features {
  bool small_strain = false;   ///< geometrically linear bond kinematics (physics/bond_law.hpp)
  bool rotation = false;       ///< disc rotations and tangential bond forces
  bool strain = false;         ///< DDEM particle strains (physics/ddem.hpp)
  bool local_damping = false;  ///< Cundall's non-viscous local damping
};

struct StepperOptions {
  StepperOptions(double dt_ = 0, double local_damping_ = 0,
                 std::function<CellGradient(double)> cell_motion_ = {},
                 std::function<void(System&, double)> drive_ = {})
      : dt(dt_), local_damping(local_damping_), cell_motion(std::move(cell_motion_)),
        drive(std::move(drive_)) {}
  double dt = 0;             ///< time step (s), > 0; the caller checks it against dt_cr
  double local_damping = 0;  ///< Cundall coefficient alpha in [0, 1): f -= alpha |f| sign(v)
  /// Prescribed cell gradient G(t) of a periodic sample (empty: the cell does not move).
  std::function<CellGradient(double)> cell_motion;
  /// Prescribed motion: called once per step with the mid-step time t_{n+1/2}, before the
  /// drift, to set the velocities of driven particles (which must have inv_mass = 0, like fixed
  /// ones, so that no force changes them). Empty: none.
  std::function<void(System&, double)> drive;
  /// Threads of advance(), >= 1. Above 1: blocks of particles, each summing its own
  /// particles' bond responses in the one-thread loop's order, so the results are bit-identical
  /// to one thread's (stepper.cpp, build_blocks; tests/solve/test_stepper.cpp). Default 1: the
  /// study runner already runs one point per core, so a point must not start threads of its
  /// own. The equilibrated DDEM scheme always runs on one thread (its strain solve is serial).
  int threads = 1;
};

/// Features a system and its options need (the one place where they are decided).
Features required_features(const System& system, const StepperOptions& options);

class Stepper {
 public:
  virtual ~Stepper() = default;
  /// Advances `steps` steps. Afterwards x, f are at the new step n and v at n - 1/2.
  virtual void advance(std::int64_t steps) = 0;
  /// Recomputes the forces (and moments) of the current configuration.
  virtual void compute_forces() = 0;
  /// DDEM: brings the strains into balance with the configuration (to 1e-14 relative or the
  /// round-off floor, StrainCondensation::balance) and returns the residual left; DEM: -1.
  virtual double equilibrate() = 0;
  /// Name of the compiled combination, e.g. "translation+rotation" or "translation".
  virtual std::string kernel() const = 0;
  virtual const Features& features() const = 0;
  /// Bytes of the arrays the stepper holds besides the System's: stream copies of System data
  /// in its kernel's layout, thread blocks, incidence lists, the equilibrated scheme's factor.
  virtual std::size_t own_bytes() const = 0;
};

/// Memory of a run per particle: the System's arrays and the stepper's own.
double bytes_per_particle(const System& system, const Stepper& stepper);

/// Builds the stepper for `system` (which it references; the system must outlive it).
/// Takes the system's velocities as the full-step velocities at t = system.time, computes the
/// forces and shifts the velocities to the half step, so that advance() can start.
/// DDEM: first brings the particle strains into equilibrium with the initial configuration
/// (equilibrate(): conjugate gradients preconditioned by the scheme's factor, or by the 3x3
/// diagonal blocks for the other schemes), so that a run starts from its own static strain
/// state; a balance that does not converge is a NumericalError.
///
/// DDEM strain schemes (System::strain_scheme, from the material; this is the one place that
/// acts on it):
///  - equilibrated: after the drift the strains are balanced with the new positions to a
///    relative residual 1e-6 (solve/strain_condensation.hpp: conjugate gradients preconditioned
///    by the rest-geometry factor; refactored at the current geometry when bonds have turned far)
///    and the forces recomputed with them: small-strain kinematics, two bond loops and one sparse
///    triangular solve pair per step; finite kinematics, one more of each per conjugate-gradient
///    iteration (2 to 3 on the seed's DDEM shear scene). The step is the leapfrog of the condensed
///    conservative system: leapfrog_invariant is conserved (linear regime: to round-off), no
///    attenuation, stable at DEM's critical step (linear regime). Cost per step against
///    block_jacobi's, `ddem bench --strain-schemes` (one core, load ~1): small strain 3.5
///    (kt/kn 0.5) to 4.0 (kt/kn 0) on the seed sample, 10 to 14 at 5e4 discs, where the
///    solve's factor (its fill grows faster than the disc count) dominates; finite kinematics
///    4.1 to 6.6 and 14 to 25 (2.4 to 2.7 and 5.3 to 7.1 with the single correction per step
///    that diverged on soft kt = 0 strips); above the 2x that would make it the
///    default. Choose it where amplitudes and energies matter (wave tests).
///  - block_jacobi (default), relaxed, lagged: one update per step from the forces of the previous
///    strains (a one-step lag; block_jacobi damped, physics/ddem.hpp): dissipative, first order
///    in dt. Measured (tests/solve/
///    test_ddem_dynamics.cpp, shear pulse on a hex strip, kt/kn 0, kn/Ep 1, nu_p 0.3): amplitude
///    -0.43 %/mm at 0.8 dt_cr and -0.115 %/mm at 0.2 (equilibrated: 0.00 %/mm at both); on a
///    hex cell (kn/Ep 5) the energy falls by 90 % in 2e4 steps at 0.2 dt_cr. Their stability
///    limit is the coupled one of critical_time_step, which can lie below DEM's. That limit is
///    of the linearised map; with finite kinematics block_jacobi takes its update matrices from
///    the current bond directions (refreshed every 16 steps, +10 % on its step by `ddem bench --strain-schemes`): with those of
///    the rest directions it diverged at any step under 1.3 % shear pulses on random strips at
///    kn/Ep 1000, or kt/kn 100 (extreme-case sweep, study ddem-strip-waves), while small strain
///    or a 1e-3 smaller amplitude stayed bounded; undamped it still diverged there for
///    kt/Ep >= 9e3 (kBlockJacobiDamping, physics/ddem.hpp, says why and what the damping costs).
/// `features` overrides required_features (tests use it to force a kernel); it must include
/// everything required.
std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options);
std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options,
                                      const Features& features);

/// The instruction set of the finite-kinematics passes on this machine: "x86-64-v4" (their
/// AVX-512 clone, stepper.cpp) or "default". Either gives the same bits; only the speed differs.
std::string stepper_isa();

}  // namespace ddem
