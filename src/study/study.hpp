#pragma once
// A study: one experiment run over a grid (or a Latin hypercube) of micro parameters and sample
// parameters, as typed C++ (no JSON: io/study_json.* reads study files into this).
//
//   StudySpec --expand--> points --runner (study/runner.hpp)--> journal --> Table (table.hpp)
//
// A point = experiment kind + MicroParameters + SampleSpec (+ the experiment's settings). Its
// stable key is the SHA-256 of its canonical text (every field that changes its result, numbers
// in shortest round-trip form), so a study can be resumed, sharded and merged by key.
//
// Axes (the names used by study files and tables; canonical order below, the first axis varying
// slowest): the experiment's own (safety, wavelength_over_diameter), the sample's (porosity,
// n_particles, refinement), the micro parameters (kt_over_kn, kn_over_ep, nu_p, plane,
// strain_scheme), then realisation (packing seed = first_seed + realisation) fastest.
// kn_over_ep = 0 is the standard DEM (rigid particles).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "experiment/quasi_static.hpp"
#include "experiment/step_limit.hpp"
#include "experiment/strain_stability.hpp"
#include "experiment/wave.hpp"
#include "physics/material.hpp"
#include "sample/sample_spec.hpp"

namespace ddem {

/// What a point measures.
enum class ExperimentKind {
  elastic,            ///< static periodic homogenisation of a cell periodic in x and y (default)
  strip,              ///< a strip's own moduli between prescribed end layers
  quasi_static,       ///< damped uniaxial compression of a periodic cell, beside the static path
  shear_wave,         ///< the seed's wave test, shear pulse
  longitudinal_wave,  ///< the same with a longitudinal pulse
  strain_stability,   ///< DDEM strain-coupling stability on a hexagonal cell: largest stable kn/Ep
  step_limit,         ///< measured largest stable dt / reported dt_cr of the sample (step_limit.hpp)
};
std::string_view to_string(ExperimentKind k);
std::optional<ExperimentKind> parse_experiment(std::string_view s);
std::vector<std::string> experiment_names();
bool is_wave(ExperimentKind k);

/// How a point's sample is made from the sample axes.
struct SampleTemplate {
  enum class Kind {
    fixed,         ///< `fixed` as it is (a file or a hexagonal lattice); no sample axes
    random_cell,   ///< periodic_cell(rmin, rmax, porosity, n_particles, seed)
    random_strip,  ///< a strip walled in x, periodic in y: length x height (height adjusted)
  };
  Kind kind = Kind::random_cell;
  SampleSpec fixed;
  double rmin = 1.003e-4, rmax = 1.449e-4;  ///< m (the seed's radii)
  double bond_tolerance_rmin = 0.05;
  double porosity = 0.1013;           ///< default when not an axis
  std::size_t n_particles = 4000;     ///< cell: exactly; strip: 0 = from the box
  double length = 0;  ///< strip (m); 0: length_over_wavelength x the wave's wavelength
  double height = 0;  ///< strip (m), nominal (adjusted for the exact porosity)
  int tile_x = 1, tile_y = 1;
};

/// Wave-test settings (experiment/wave.hpp) of a study.
struct WaveSettings {
  double amplitude = 1e-5;   ///< m (the seed's A)
  double wavelength = 0.01;  ///< m (the seed's L) unless wavelength_over_diameter is set
  std::optional<double> wavelength_over_diameter;  ///< L / mean diameter (or an axis)
  double length_over_wavelength = 3;  ///< random strip length when the template's is 0
  WaveReceivers receivers;
  double safety = 0.8;  ///< dt / dt_cr (or an axis)
};

/// Settings of the strain-stability experiment (experiment/strain_stability.hpp).
struct StabilitySettings {
  int steps = 1500;
  double dt_factor = 0.8;
  int cells = 8;
  double kn_over_ep_lo = 1e-3, kn_over_ep_hi = 1e3;
};

using AxisValue = std::variant<double, std::string>;

struct StudyAxis {
  std::string name;
  std::vector<AxisValue> values;
};

/// Latin hypercube design: `samples` points over the numeric ranges of `ranges` (each axis cut
/// into `samples` equal strata in its scale, one point per stratum, strata paired by seeded
/// permutations; the point sits at a seeded uniform position within its stratum).
struct LatinHypercube {
  struct Range {
    std::string name;
    double lo = 0, hi = 0;
    bool log = false;
  };
  std::vector<Range> ranges;
  std::size_t samples = 0;
  std::uint64_t seed = 1;
};

struct StudySpec {
  std::string description;
  ExperimentKind experiment = ExperimentKind::elastic;
  SampleTemplate sample;
  MicroParameters micro;  ///< values of the micro axes that are not varied
  Material base;          ///< kinematics, strain scheme, thickness (to_material's base)
  double kn = 1e10;       ///< the absolute scale of the runs (Pa); results are dimensionless
  double rho_p = 2000;    ///< kg/m^3
  WaveSettings wave;
  QuasiStaticOptions quasi_static;
  StabilitySettings stability;
  std::vector<StudyAxis> axes;          ///< a grid: the product of their values
  std::optional<LatinHypercube> design; ///< instead of (or on top of) the grid axes
  std::size_t realisations = 1;
  std::uint64_t first_seed = 1;
};

/// Every axis name, in canonical order; realisation last.
const std::vector<std::string>& axis_names();
/// Whether `name` is an axis, and whether its values are strings (plane, strain_scheme).
bool is_axis(std::string_view name);
bool is_string_axis(std::string_view name);
/// One-line rule for an axis value, or empty when valid (range, enum).
std::string check_axis_value(std::string_view name, const AxisValue& v);

struct Coordinate {
  std::string axis;
  AxisValue value;
};

/// Everything one point needs to run.
struct Point {
  std::size_t index = 0;  ///< position in the study's expansion
  ExperimentKind experiment = ExperimentKind::elastic;
  std::vector<Coordinate> coords;  ///< the varied axes, canonical order, realisation last
  std::size_t realisation = 0;
  MicroParameters micro;
  Material material;  ///< to_material(micro, kn, rho_p, base), strain scheme applied
  SampleSpec sample;
  WaveTest wave;      ///< wave kinds: scene template (material, pulse, boundary; no sample)
  QuasiStaticOptions quasi_static;
  StabilitySettings stability;
  StrainScheme strain_scheme = StrainScheme::block_jacobi;
};

/// Most points one study expands to (grid values x design samples x realisations): a point takes
/// about 2 KB before it runs (an elastic study of 2e5 points: 0.39 GB), so 2 GB at most; a
/// grid of 1000 values on each of four axes would otherwise take the memory before any check.
constexpr double kMaxStudyPoints = 1e6;

/// The points of a study in their canonical order. Throws InputError (lines "/axes/NAME/K = v:
/// rule", "/design/...") for values an axis does not take or combinations the experiment cannot
/// run (e.g. a porosity axis on a fixed sample), and for more than kMaxStudyPoints points.
std::vector<Point> expand(const StudySpec& spec);

/// Canonical text of a point, and its key (the first 16 hex digits of its SHA-256).
std::string canonical(const Point& p);
std::string point_key(const Point& p);

/// A text that identifies the whole study (its points' keys in order, hashed): a resumed or
/// merged study must have the same.
std::string study_digest(const std::vector<Point>& points);

}  // namespace ddem
