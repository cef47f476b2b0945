#pragma once
// Elastic constants of a bonded-disc sample (issue 4, design.md §1, §4, §5): the static path.
//
// Stiffness in Voigt form with engineering shear strain gamma = 2 eps_xy:
//   [s_xx]   [C11 C12 C16] [eps_xx]
//   [s_yy] = [C12 C22 C26] [eps_yy]      (Pa, per unit thickness, tension positive)
//   [s_xy]   [C16 C26 C66] [gamma ]
// Column k is the Love–Weber average stress of the equilibrium under the unit macroscopic strain
// k (xx: G.xx = 1; yy: G.yy = 1; shear: G.xy = G.yx = 1/2), imposed through the periodic images
// (solve/static_solver.hpp); the three loads share one factorisation. The computed C is
// symmetric to round-off (the network is conservative); the stored C12, C16, C26 are the means
// of the two off-diagonal entries.
//
// Isotropic projection (the standard orthogonal projection in the Frobenius norm of the
// fourth-order tensor, i.e. of the Mandel matrix [C11 C12 r C16; C12 C22 r C26; r C16 r C26 2 C66],
// r = sqrt 2, onto 2 K J + 2 mu (I - J), J = (1/2) I (x) I):
//   K  = (C11 + C22 + 2 C12) / 4            2D (areal) bulk modulus: (s_xx + s_yy)/2 = K (eps_xx + eps_yy)
//   mu = (C11 + C22 - 2 C12 + 4 C66) / 8    shear modulus
// so an isotropic C has C11 = C22 = K + mu, C12 = K - mu, C66 = mu. This is the K of design.md §4
// (hexagonal lattice: K = (sqrt 3 / 2) kn, mu = (sqrt 3 / 4)(kn + kt)).
// Isotropy measure: anisotropy = ||C - C_iso||_F / ||C||_F of the Mandel matrices (0: isotropic).
//
// E and nu in both plane readings (design.md §1), from K and mu:
//   plane_stress: E = 4 K mu / (K + mu),   nu = (K - mu) / (K + mu)    (the 2D in-plane moduli)
//   plane_strain: E = mu (3 K - mu) / K,   nu = (K - mu) / (2 K)       (C11 = E(1-nu)/((1+nu)(1-2nu)))
//
// Kinematic (uniform-strain, Voigt) estimate: every particle moves with the macroscopic
// displacement field, u = G X, and does not rotate (theta = 0); each bond's stretch and slip are
// then linear_bond()'s g_n . q and g_t . q with that q, which gives
//   C_voigt = (1/A) sum_b [kn l^2 n n n n + kt l^2 sym(t n) sym(t n)]  (l = r0 at rest).
// It is the energy of an admissible field, hence an upper bound of C in the PSD order (design.md
// §4); K, mu and E of its projection bound those of the homogenised one.
// DDEM (model ddem): the same affine centres without rotation, plus ONE uniform particle strain e
// for all particles, the one of least energy (bonds: stretch pn.(l E - (r_i + r_j) e), slip
// likewise; particles: the compliance law of physics/ddem.hpp with the total particle area). Still
// an admissible field of the DDEM energy, so still an upper bound; exact for the hexagonal
// lattice (it is design.md §3 item 5's series law there). It reduces to the DEM estimate as
// Ep -> infinity.
//
// DDEM throughout: elastic_constants and strip_moduli solve the particle strains exactly with
// the displacements (solve/static_solver.hpp); the stress is the Love–Weber average of the
// effective bond forces.
//
// No global state: every function is a typed call, safe to run in parallel.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "physics/material.hpp"
#include "sample/sample.hpp"
#include "solve/static_solver.hpp"

namespace ddem {

/// E (Pa) and nu of one plane reading.
struct YoungPoisson {
  double E = 0, nu = 0;
};

/// A 2D (in-plane) Young's modulus and Poisson ratio read in both conventions:
/// plane_stress is the 2D pair itself; plane_strain: nu = nu2 / (1 + nu2), E = E2 (1 - nu^2).
struct PlaneReadings {
  YoungPoisson plane_strain, plane_stress;
  const YoungPoisson& reading(Plane p) const {
    return p == Plane::plane_strain ? plane_strain : plane_stress;
  }
};
PlaneReadings plane_readings(double e2d, double nu2d);
/// The readings of an isotropic 2D stiffness of bulk modulus K and shear modulus mu (header).
PlaneReadings isotropic_readings(double bulk, double shear);

/// A stiffness, its isotropic projection and its E, nu readings.
struct ElasticModuli {
  double c11 = 0, c22 = 0, c12 = 0, c66 = 0, c16 = 0, c26 = 0;  ///< Voigt (Pa)
  double bulk = 0;        ///< K of the isotropic projection (2D areal bulk modulus, Pa)
  double shear = 0;       ///< mu of the isotropic projection (Pa)
  double anisotropy = 0;  ///< ||C - C_iso||_F / ||C||_F (Mandel), dimensionless
  PlaneReadings isotropic;  ///< E, nu from (K, mu)
};

/// Fills the projection, the isotropy measure and the readings from the six Voigt entries.
ElasticModuli moduli_from_voigt(double c11, double c22, double c12, double c66, double c16,
                                double c26);

/// Directional moduli under uniaxial stress along x (axis 0) or y (axis 1) with the transverse
/// normal stress zero and the shear STRAIN held at zero (the periodic-cell compression test of
/// experiment/quasi_static.hpp holds the cell's shear): e.g. along y,
///   E2 = C22 - C12^2 / C11,  nu2 = C12 / C11  (lateral contraction / axial strain),
/// returned in both plane readings.
PlaneReadings uniaxial_stress_moduli(const ElasticModuli& c, int axis);

struct ElasticConstantsOptions {
  StaticOptions solver;
};

struct ElasticConstants {
  ElasticModuli homogenised;  ///< static periodic homogenisation
  ElasticModuli kinematic;    ///< uniform-strain (Voigt) estimate, an upper bound
  // The sample, as every result records it (design.md §1)
  double porosity = 0;           ///< 1 - sum(pi r^2) / box area
  double bulk_density = 0;       ///< rho_p (1 - porosity), kg/m^3
  double mean_coordination = 0;  ///< Z = 2 bonds / particles of the sample
  double mean_coordination_active = 0;  ///< Z of the load-bearing network (after removals)
  std::size_t n_particles = 0, n_bonds = 0;
  ZeroEnergyModes modes;  ///< what the solver removed
  std::size_t n_dofs = 0, factor_nonzeros = 0;
  int strain_rank = 0;  ///< DDEM strain unknowns per particle (solve/static_solver.hpp); 0: dem
  // Wall times (s)
  double assembly_seconds = 0, factorisation_seconds = 0, solve_seconds = 0, wall_seconds = 0;
  double ordering_seconds = 0;  ///< part of factorisation_seconds: ordering and symbolic analysis
  /// E, nu of the homogenised isotropic projection in a chosen reading.
  const YoungPoisson& reading(Plane p) const { return homogenised.isotropic.reading(p); }
};

/// Static periodic homogenisation of a sample periodic in x and y (InputError otherwise;
/// NumericalError for a network that is still singular after the removals). Material: kn > 0,
/// kt >= 0, thickness > 0 (E, C scale with kn; the result does not depend on rho_p except
/// bulk_density). Sample::fixed is ignored (the cell's boundary is the periodic one).
ElasticConstants elastic_constants(const Sample& sample, const Material& material,
                                   const ElasticConstantsOptions& options = {});

/// Kinematic (uniform-strain) estimate alone, of any sample (area: the box); for ddem the
/// uniform-particle-strain one above (InputError for ep <= 0 or nu_p outside [0, 0.5]).
ElasticModuli kinematic_estimate(const Sample& sample, const Material& material);
/// The same from a System's reference configuration and constants.
ElasticModuli kinematic_estimate(const System& system);

// ---- A strip's own moduli from prescribed end layers ------------------------------------------

struct StripOptions {
  /// End layers: the particles whose centres lie within layer_width of the smallest (left) and
  /// largest (right) centre x. <= 0: 1.5 times the largest radius (a hexagonal strip's end
  /// zigzag column; one or two discs deep in a random packing).
  double layer_width = 0;
  /// kt > 0: the end layers also rotate with the affine field's spin (else they rotate freely).
  bool prescribe_rotation = true;
  StaticOptions solver;
};

struct StripModuli {
  /// sigma_xx / eps_xx under u = (eps x, 0) on both end layers, the height held (uniaxial STRAIN:
  /// the longitudinal-wave modulus rho c_l^2).
  double c11 = 0;
  /// sigma_xy / gamma under simple shear u = (0, gamma x) of the end layers: the strip's shear
  /// modulus (rho c_s^2).
  double c66 = 0;
  /// sigma_xx / eps_yy under u = (0, eps y) of the end layers and the periodic images.
  double c12 = 0;
  /// E, nu assuming isotropy, from c11 and c66 (K = c11 - c66, mu = c66); c12 is the check
  /// (isotropic: c12 = c11 - 2 c66).
  PlaneReadings isotropic;
  std::vector<std::int32_t> left, right;  ///< the end layers, ascending
  /// The static displacement fields of the unit loads (per particle, m per unit strain): ux of
  /// the c11 case, uy of the c66 case. The traction is uniform along a strip (equilibrium), so
  /// the local modulus between two x is the traction over the local slope of these fields.
  std::vector<double> ux_c11, uy_c66;
  ZeroEnergyModes modes;
  double wall_seconds = 0;
};

/// The strip's moduli: stresses from the reaction forces on the end layers (sigma e_x =
/// mean of (R_right, -R_left) / (Ly t), Ly the box height), strains from the prescribed affine
/// field (exact: the layers move as u = G X). The layers are rigid, so the result includes the
/// end-layer effect (see the report: zero for a hexagonal lattice with prescribed rotation,
/// ~ d / Lx otherwise; DDEM: also with prescribed rotation, the end particles' strains differ
/// from the bulk's, O(1 / nx)). Sample walled in x (InputError otherwise).
StripModuli strip_moduli(const Sample& sample, const Material& material,
                         const StripOptions& options = {});
/// The same from a System's reference configuration (a caller that has one builds no second).
StripModuli strip_moduli(const System& system, const StripOptions& options = {});

}  // namespace ddem
