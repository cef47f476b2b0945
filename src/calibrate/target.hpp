#pragma once
// What a calibration is asked to reach (typed; io/target_json.* reads target files into this,
// schemas/target.schema.json states their structure and defaults).
//
// Units: SI. E, Ep in Pa; c_l, c_s in m/s; densities in kg/m^3; kt/kn, kn/Ep, nu, nu_p
// dimensionless. Tolerances: relative for E, c_l, c_s (0.03 = 3 %), absolute for nu.
// A target needs at least one of E, c_l, c_s (they set the scale kn) and one density; nu alone
// cannot fix kn. E and nu are read in `plane` (design.md §1); the DDEM particles' nu_p in the
// table's own plane reading (its family records it).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "physics/material.hpp"

namespace ddem {

/// Which model to calibrate. automatic: the standard DEM when it reaches the target, else DDEM.
enum class ModelChoice { dem, ddem, automatic };
std::string_view to_string(ModelChoice m);  ///< "dem", "ddem", "auto"
std::optional<ModelChoice> parse_model_choice(std::string_view s);
std::vector<std::string> model_choice_names();

/// A measured macroscopic value and how closely the calibrated model must reproduce it.
struct TargetValue {
  double value = 0;
  double tolerance = 0;  ///< relative (E, c_l, c_s) or absolute (nu); > 0
};

/// A micro parameter that the user knows: fixed, or bounded (either end optional), or free.
struct KnownParameter {
  std::optional<double> fixed;
  std::optional<double> min, max;
  bool free() const { return !fixed && !min && !max; }
};

/// The packing family of a sample for which no shipped table exists (the generator's random
/// periodic cell with other radii, bond tolerance or size): ddem computes its own table points.
struct CustomFamily {
  double rmin = 1.003e-4, rmax = 1.449e-4;  ///< m
  double bond_tolerance_rmin = 0.05;
  std::size_t n_particles = 2000;
  std::size_t realisations = 3;
};

/// Direct simulation with the calibrated parameters (on by default).
struct VerificationSettings {
  bool enabled = true;
  std::size_t n_particles = 10000;  ///< discs of each fresh periodic cell (the DEM table: 8000)
  std::size_t realisations = 2;    ///< fresh packings (seeds first_seed, first_seed + 1, ...)
  std::uint64_t first_seed = 1001; ///< different from the tables' seeds (1, 2, ...)
  bool waves = true;               ///< shear and longitudinal wave tests
  /// Strip of the wave tests: length and nominal height in pulse wavelengths L, with L in mean
  /// disc diameters (the strip is walled in x, periodic in y).
  double wavelength_over_diameter = 40;
  double length_over_wavelength = 3;
  double height_over_wavelength = 0.5;
  /// Tolerance of a measured wave speed against the continuum prediction of the calibrated
  /// E, nu and rho when the target gives no speed (the method's own dispersion and estimator
  /// error, a few percent at 20 diameters per wavelength; design.md §4).
  double wave_tolerance = 0.05;
};

struct CalibrationTarget {
  std::string name;  ///< for messages (e.g. the target file)
  ModelChoice model = ModelChoice::automatic;
  Plane plane = Plane::plane_strain;  ///< reading of E and nu
  std::optional<TargetValue> E, nu, c_l, c_s;
  std::optional<double> bulk_density, particle_density;  ///< exactly one
  double porosity = 0.1013;
  std::optional<CustomFamily> custom_family;  ///< none: the shipped tables' family
  /// A given sample (a file, path as io/ resolved it): its own table points are computed on it
  /// (one realisation; static periodic homogenisation if it is periodic in x and y, else the
  /// strip's moduli); the porosity must be the file's. Empty: a generated packing.
  std::string sample_file;
  KnownParameter kt_over_kn, kn_over_ep, ep, nu_p;
  VerificationSettings verification;

  double rho() const;    ///< bulk density rho = rho_p (1 - n)
  double rho_p() const;  ///< particle density rho_p = rho / (1 - n)
};

/// The target's problems a schema cannot state (at the target file's pointers):
/// nu >= 0.5 (plane strain) or >= 1 (plane stress), no scale (E, c_l or c_s), no density, a
/// known value both fixed and bounded, min > max, c_s >= c_l. Empty when valid.
std::vector<Problem> check_target(const CalibrationTarget& t);

}  // namespace ddem
