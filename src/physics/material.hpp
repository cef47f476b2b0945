#pragma once
// Material of a bonded-disc scene: the micro parameters the project calibrates.
//
// Units (design.md §1): kn, kt are force per unit thickness per unit displacement, N/m/m = Pa,
// so E/kn is dimensionless. A disc of radius r has mass m = rho_p pi r^2 t and moment of inertia
// I = m r^2 / 2, t the thickness. Bond forces are kn t h and kt t u_t; t cancels in the dynamics
// and only scales extensive outputs (forces, energies).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"

namespace ddem {

/// Particle model. One name per model, used by the JSON keyword and the code alike.
enum class Model { dem, ddem };

/// How 2D results are read as E and nu (design.md §1), for the material and DDEM particles.
enum class Plane { plane_strain, plane_stress };

/// DDEM strain update scheme (physics/ddem.hpp, design.md §3 item 4). `equilibrated` balances
/// the strains within every step (solve/strain_condensation.hpp) and conserves energy, at 3 to 6
/// times block_jacobi's cost per step (seed sample); the others update them once per step from
/// the last forces and dissipate (block_jacobi, the default, and relaxed) or are unstable above a
/// stiffness ratio (lagged).
enum class StrainScheme { equilibrated, block_jacobi, relaxed, lagged };

/// Bond kinematics (physics/bond_law.hpp): finite (geometrically exact, objective under any
/// rotation) or small_strain (linearised about the reference configuration: exactly linear,
/// cheaper, not objective under finite rotations).
enum class Kinematics { finite, small_strain };

/// Area that normalises a DDEM particle's stress: its own (pi r^2 t) or that over (1 - n).
enum class ParticleArea { particle, porosity_scaled };

struct Material {
  Model model = Model::dem;
  double kn = 0;         ///< normal bond stiffness (Pa), > 0
  double kt = 0;         ///< tangential bond stiffness (Pa), >= 0; kt = 0 means no rotations
  double rho_p = 0;      ///< particle density (kg/m^3), > 0
  double thickness = 1;  ///< out-of-plane thickness t (m), > 0
  Plane plane = Plane::plane_strain;
  Kinematics kinematics = Kinematics::finite;
  // DDEM only (model == ddem)
  double ep = 0;    ///< particle Young's modulus (Pa), > 0
  double nu_p = 0;  ///< particle Poisson's ratio, in [0, 0.5]
  StrainScheme strain_scheme = StrainScheme::block_jacobi;
  ParticleArea particle_area = ParticleArea::particle;
  std::optional<double> relaxation;  ///< beta of the relaxed scheme; default: safe_relaxation

  double kt_over_kn() const { return kt / kn; }
  double mass(double r) const;     ///< rho_p pi r^2 t
  double inertia(double r) const;  ///< m r^2 / 2
};

/// The largest kt/kn and kn/Ep an input may give, in a scene's material or on a study's axes:
/// the scene schema's maxima (schemas/scene.schema.json, $defs/material), stated here for the
/// study axes (study/study.cpp check_axis_value); tests/io/test_schema_enums.cpp checks that
/// the two agree.
constexpr double kMaxKtOverKn = 1e6;
constexpr double kMaxKnOverEp = 1e9;

/// The dimensionless micro parameters of a bonded-disc model (the seed's Eqs. 4-5): what the
/// micro-macro tables are functions of (with the sample's porosity) and what calibration finds.
/// E = kn Phi_E(kt/kn, kn/Ep, nu_p, n), nu = Phi_nu(...): kn and the absolute particle size drop
/// out, so one table serves every material.
struct MicroParameters {
  double kt_over_kn = 0;  ///< in [0, kMaxKtOverKn]
  /// kn / Ep, in [0, kMaxKnOverEp]. 0 means rigid particles: the standard DEM (Ep -> infinity);
  /// > 0: DDEM with Ep = kn / kn_over_ep.
  double kn_over_ep = 0;
  double nu_p = 0;  ///< DDEM particle Poisson's ratio in [0, 0.5], read in `plane`
  Plane plane = Plane::plane_strain;
  ParticleArea particle_area = ParticleArea::particle;
  Model model() const { return kn_over_ep > 0 ? Model::ddem : Model::dem; }
};

/// The one place that turns dimensionless micro parameters into a Material: kt = kt_over_kn kn,
/// and for DDEM Ep = kn / kn_over_ep, nu_p, plane, particle_area. kn (Pa) and rho_p (kg/m^3) set
/// the absolute scale; every other Material field keeps its default (finite kinematics,
/// block_jacobi, thickness 1) unless `base` gives it: the result is `base` with the micro
/// parameters and kn, rho_p applied.
Material to_material(const MicroParameters& p, double kn, double rho_p, Material base = {});

/// Every rule a Material breaks, at "material/NAME": kn > 0, kt >= 0, thickness > 0, and
/// rho_p > 0 when the computation has inertia (`dynamic`); for ddem, ep > 0 and nu_p in [0, 0.5].
/// The one place these rules are stated for callers of the library (scene files state them in
/// their schema too).
std::vector<Problem> material_problems(const Material& m, bool dynamic);

/// The inverse: the micro parameters of a Material (kn_over_ep = 0 for dem).
MicroParameters micro_parameters(const Material& m);

// Enum <-> string conversions: the one place that lists the valid names.
std::string_view to_string(Model m);
std::string_view to_string(Plane p);
std::string_view to_string(Kinematics k);
std::optional<Kinematics> parse_kinematics(std::string_view s);
std::vector<std::string> kinematics_names();
std::string_view to_string(StrainScheme s);
std::string_view to_string(ParticleArea a);
std::optional<Model> parse_model(std::string_view s);
std::optional<Plane> parse_plane(std::string_view s);
std::optional<StrainScheme> parse_strain_scheme(std::string_view s);
std::optional<ParticleArea> parse_particle_area(std::string_view s);
std::vector<std::string> model_names();
std::vector<std::string> plane_names();
std::vector<std::string> strain_scheme_names();
std::vector<std::string> particle_area_names();

}  // namespace ddem
