#pragma once
// Quasi-static compression test (design.md §5, issue 4 "the classic path"): a sample loaded in
// uniaxial compression slowly enough to be quasi-static, with Cundall local damping, E and nu
// from the linear part of the stress–strain response. Explicit leapfrog (solve/stepper.hpp),
// dt = safety * dt_cr with dt_cr = critical_time_step() told the damping, i.e. 2 / (omega_max
// sqrt(1 + alpha)): Cundall's local damping f - alpha |f| sign(v) raises the force by up to
// (1 + alpha), so the undamped limit shrinks by sqrt(1 + alpha) (at alpha = 0.7 a run at 0.8 of
// the undamped dt_cr blows up). The run's DDEM particle strains, if any, are the stepper's
// (its strain scheme, one update per step after the forces): at an equilibrium point the
// forces balance and the strains are stationary, i.e. eps = S_p sigma to the same tolerance.
//
// Loading: a staircase of `increments` equal strain increments up to -strain (compression). Each
// increment is ramped linearly over ramp_crossings wave-crossing times of the sample along the
// loading axis (L / sqrt(kn / rho_p)), then held until equilibrium: the mean unbalanced force of
// the free particles divided by the mean bond force is below `tolerance` (and, periodic cell, the
// lateral stress below `tolerance` times the axial one). Each equilibrium is one point of the
// stress–strain curve; E2 and nu2 are least-squares slopes through the points and the unloaded
// origin (an exact equilibrium): E2 = d sigma_axial / d eps_axial, nu2 = -d eps_lateral /
// d eps_axial. These are the 2D (in-plane, uniaxial-stress) moduli, i.e. the plane-stress
// reading; plane_readings() gives the plane-strain one (nu = nu2 / (1 + nu2), E = E2 (1 - nu^2)).
//
// Two set-ups:
//  * quasi_static_periodic: a cell periodic in x and y. The axial cell strain G.aa is ramped
//    through StepperOptions::cell_motion (images move, particles follow through their bonds).
//    The lateral stress is kept zero by a servo on the lateral cell strain: every servo_every
//    steps, G.ll -= servo_gain * sigma_ll / C_ll^voigt (sigma from measure/stress.hpp, C^voigt
//    the kinematic estimate of the rigid-particle bonds (dem, also for a ddem material), an upper
//    bound of the lateral stiffness, also of the one the servo sees within a step, so that the
//    correction never overshoots statically). The shear cell strain is held zero. Lateral strain = the cell's
//    lateral strain G.ll (measured from the cell); axial stress = Love–Weber average. So the
//    result is the directional uniaxial-stress modulus at zero shear strain, to be compared with
//    uniaxial_stress_moduli(C, axis) of the static path.
//  * quasi_static_platens: a rectangular sample walled in x and y (InputError otherwise; the
//    loading axis is y). The bottom and top layers (centres within layer_width of the lowest /
//    highest centre) are rigid bonded platens: held fixed (Sample::fixed: no lateral slip, no
//    rotation); the bottom one stays, the top one moves down at constant speed during each ramp.
//    Sides free. Axial strain = change of the distance between the platen layers' mean centres /
//    its initial value. Axial stress = platen reaction / (box width * thickness), the mean of top
//    and bottom. Lateral strain = (mean u_x of the right edge layer - mean u_x of the left edge
//    layer) / (distance of their mean reference x), edge layers = centres within layer_width of
//    the extreme x, platen particles excluded, and only those in the middle `side_fraction` of the
//    height (the bonded platens restrain the ends: barrelling). The platens' lateral restraint
//    makes E2 slightly high and nu2 low, by an amount that falls with the aspect ratio H / W.
//
// No global state; each call owns its System.
#include <cstdint>
#include <string>
#include <vector>

#include "experiment/elastic_constants.hpp"
#include "physics/material.hpp"
#include "sample/sample.hpp"
#include "solve/critical_dt.hpp"

namespace ddem {

struct QuasiStaticOptions {
  int axis = 1;                 ///< loading axis of the periodic cell: 0 = x, 1 = y (platens: y)
  double strain = 1e-4;         ///< final axial compression (> 0; applied as -strain)
  int increments = 3;           ///< equilibrated load steps, >= 1
  double local_damping = 0.7;   ///< Cundall alpha in (0, 1)
  double safety = 0.8;          ///< dt = safety * dt_cr, in (0, 1]
  double ramp_crossings = 2;    ///< ramp duration of an increment in wave-crossing times, > 0
  double tolerance = 1e-6;      ///< equilibrium: mean |unbalanced force| / mean |bond force|
  std::int64_t max_steps = 5000000;  ///< NumericalError when an increment does not settle
  double servo_gain = 0.5;      ///< periodic: lateral servo gain, in (0, 1]
  std::int64_t servo_every = 1; ///< periodic: steps between servo updates (stress evaluations)
  double layer_width = 0;       ///< platens: platen and edge layers; <= 0: 1.5 * largest radius
  double side_fraction = 0.5;   ///< platens: middle part of the height used for lateral strain
  CriticalStepOptions critical_step;  ///< its local_damping is replaced by local_damping above
};

/// One equilibrium point of the stress–strain curve (strains dimensionless, stresses Pa,
/// tension positive: compression gives negative axial strain and stress).
struct QuasiStaticPoint {
  double axial_strain = 0, lateral_strain = 0;
  double axial_stress = 0, lateral_stress = 0;
  std::int64_t step = 0;  ///< step at which it was reached
};

struct QuasiStaticResult {
  PlaneReadings moduli;      ///< E, nu in both readings (plane_stress: the 2D pair E2, nu2)
  double e2d = 0, nu2d = 0;  ///< the measured 2D slopes
  std::vector<QuasiStaticPoint> points;  ///< the origin, then one per increment
  /// Largest |deviation| of a point from the fitted line of sigma(eps), relative to the largest
  /// |sigma|: the linearity of the response (geometric nonlinearity ~ strain, plus the residual).
  double fit_residual = 0;
  std::int64_t steps = 0;
  double dt = 0;
  CriticalStep critical;
  std::string kernel;        ///< the stepper's compiled combination
  double wall_seconds = 0;
};

/// Periodic cell under strain control with a lateral stress servo (see above). Sample periodic in
/// x and y (InputError otherwise). Throws NumericalError when an increment does not reach
/// equilibrium within max_steps or the state stops being finite.
QuasiStaticResult quasi_static_periodic(const Sample& sample, const Material& material,
                                        const QuasiStaticOptions& options = {});

/// Rectangular sample between rigid bonded platens, sides free (see above). Sample walled in x
/// and y (InputError otherwise); the loading axis is y.
QuasiStaticResult quasi_static_platens(const Sample& sample, const Material& material,
                                       const QuasiStaticOptions& options = {});

}  // namespace ddem
