#pragma once
// The wave test (design.md §5, the seed paper's experiment): a strip walled in x and periodic in
// y, the seed's cosine pulse as initial displacement (y: shear wave, x: longitudinal), the right
// edge fixed, no damping; receivers pick up the pulse, estimators measure its speed, and the
// continuum predicts it from the strip's own moduli and bulk density.
//
// Pulse kinematics (d'Alembert with the free left edge): the initial half bump
// A (cos(2 pi x / L) + 1), 0 <= x - x0 <= L/2, becomes one right-going raised-cosine pulse of
// width L and peak A, its peak at x0 + c t, fully formed once c t >= L/2. It reflects (inverted)
// at the fixed right edge x_R. So the receivers sit in [x0 + L/2, x_R - L/2] by default, where
// the incident pulse has formed and passes before its reflection returns, and the run lasts
// until the pulse's tail has passed the farthest receiver (with a 30 % margin on the predicted
// speed, never past the moment the reflection's front reaches that receiver at the predicted
// speed plus the margin).
//
// The receivers' signal is the displacement component of the pulse, or its velocity component
// for a boundary velocity pulse (whose displacement is a step, not a bump).
//
// Receivers: n pairs of single particles chosen by measure/velocity.hpp's select_pairs (seeded,
// spread over heights and distances, as the seed paper did), and the same x positions as band
// receivers: the mean over all particles within band_half_width of that x across the height.
// Every estimator is reported for both.
//
// Prediction: rho c_s^2 = C66 and rho c_l^2 = C11 of the strip between prescribed end layers
// (experiment/elastic_constants.hpp strip_moduli; design.md §1: in the plane-strain reading the
// seed's Eq. 1 gives exactly these, and so does the plane-stress reading with the 2D formulas),
// rho = rho_p (1 - n); beside it the kinematic (uniform-strain) estimate's speed, and, as the
// pitfall to avoid, Eq. 1 fed with the plane-stress E and nu.
#include <string>
#include <vector>

#include "experiment/elastic_constants.hpp"
#include "experiment/scene.hpp"
#include "measure/velocity.hpp"

namespace ddem {

struct WaveReceivers {
  std::size_t n_pairs = 4;
  std::uint64_t seed = 1;
  std::optional<double> x_min, x_max;       ///< receiver range (m); defaults above
  std::optional<double> min_separation;     ///< m; default (x_max - x_min) / 4
  double band_half_width_rmax = 1.0;        ///< band half width in units of the largest radius
  std::size_t strip_fit_bands = 16;         ///< band receivers of the strip fit over [x_min, x_max]
  EstimatorOptions estimator;
};

struct WaveTest {
  /// Its first CosinePulse displacement field is the pulse, or else its boundary velocity pulse
  /// (then the pulse's length is c duration, from the driven edge); duration optional.
  Scene scene;
  WaveReceivers receivers;
};

struct WaveEstimate {
  Estimator estimator = Estimator::kPeakToPeak;
  bool bands = false;          ///< band receivers (else single particles)
  VelocityAverage velocity;
  /// Against the prediction for the region measured: the mean over valid pairs of
  /// c_pair / c_local(pair) - 1 (WavePrediction::pairs); = error_whole if there is none.
  double error = 0;
  double error_whole = 0;      ///< mean / prediction.c - 1 (the whole strip's moduli)
  double error_kinematic = 0;  ///< mean / kinematic - 1
};

/// The continuum prediction for the material between two receiver positions x_a < x_b, from the
/// whole strip's static solution (strip_moduli): the traction of a unit end strain is uniform
/// along the strip, so the local modulus is that traction over the local strain, the difference
/// of the mean static displacement of the particles within w (the band half width) of x_b and of
/// x_a over the difference of their centroids: what band receivers there see. The bulk density
/// is that of the slab x_a <= x <= x_b (disc area inside the slab, exact circle-slab
/// intersections, over the slab's area).
struct RegionPrediction {
  double x_a = 0, x_b = 0;   ///< m
  double bulk_density = 0;   ///< kg/m^3
  double modulus = 0;        ///< C66 or C11 of the sub-strip (Pa)
  double c = 0;              ///< sqrt(modulus / bulk_density), m/s
};

/// A strip fit over band receivers at regular x (measure/velocity.hpp strip_fit), their x the
/// bands' actual centroids.
struct WaveStripFit {
  StripFit fit;
  /// The local prediction for this fit: arrival times predicted from the region predictions
  /// between consecutive bands (t_{k+1} = t_k + (x_{k+1} - x_k) / c_k), regressed on the
  /// bands' x like the measured ones: what the fit would read in the static material.
  double c_local = 0;
  double error = 0;        ///< c / c_local - 1
  double error_whole = 0;  ///< c / prediction.c - 1
  RegionPrediction region;  ///< end-to-end prediction between the first and last band
};

struct WavePrediction {
  Axis component = Axis::y;
  double bulk_density = 0;  ///< rho_p (1 - n), kg/m^3
  double modulus = 0;       ///< C66 (shear) or C11 (longitudinal) of the strip (Pa)
  double c = 0;             ///< sqrt(modulus / rho): the continuum prediction (m/s)
  double c_kinematic = 0;   ///< from the kinematic estimate (m/s)
  double c_eq1_plane_stress = 0;  ///< the seed's Eq. 1 fed with plane-stress E, nu (a pitfall)
  PlaneReadings readings;   ///< the strip's E, nu (isotropic from C11, C66)
  StripModuli strip;        ///< the whole strip's static solution
  /// Interior bulk density: disc area within the receivers' range over its area (the box
  /// density above counts the strip's ragged ends as material-free).
  double interior_density = 0;
  std::vector<RegionPrediction> pairs;  ///< per receiver pair, in WaveResult::pairs order
};

struct WaveResult {
  WavePrediction prediction;
  std::vector<WaveEstimate> estimates;  ///< every estimator, particles then bands
  std::vector<WaveStripFit> strip_fits;  ///< every estimator, on the strip-fit bands
  std::vector<double> strip_fit_x;       ///< centroids of the strip-fit bands (m)
  PairSelection pairs;
  std::vector<std::vector<std::int32_t>> bands;  ///< particles of each band receiver (per pair: a, b)
  SceneResult run;
  double duration = 0;
};

/// The continuum prediction for a strip sample (walled in x, periodic in y).
WavePrediction predict_wave(const Sample& sample, const Material& material, Axis component);

/// The prediction for the material between x_a and x_b (RegionPrediction).
RegionPrediction predict_region(const Sample& sample, const Material& material,
                                const StripModuli& whole, Axis component, double x_a, double x_b,
                                double band_half_width);

/// A wave test set up but not run: the prediction and receivers (result, without run,
/// estimates and strip fits), the prepared scene whose probes (prepared.probe_particles: the
/// scene's own, then the receivers') the measurement needs, and where each receiver's members
/// sit among those probes.
struct WavePlan {
  WaveResult result;
  PreparedScene prepared;
  std::vector<std::size_t> pair_probe;                 ///< [2k], [2k+1]: a, b of pair k
  std::vector<std::vector<std::size_t>> band_probes;  ///< same layout: members of the bands
  std::vector<std::vector<std::size_t>> fit_probes;   ///< members of each strip-fit band
  std::size_t quantity = 1;  ///< ProbeHistory quantity carrying the bump (ux, uy, vx or vy)
};

/// Prepares the wave test (receivers, duration, probes); InputError for an unusable setup (no
/// pulse, sample not a strip, no admissible receiver pairs, a run too short).
WavePlan plan_wave(const WaveTest& test);

/// The measurements of a run of the plan: every estimator on the plan's receivers in
/// run.probes, which must hold plan.prepared.probe_particles in that order (any sampling that
/// make_signal accepts). Used by run_wave and for histories computed elsewhere (the LAMMPS
/// export, io/lammps_export.hpp). NumericalError when no estimator measures a speed.
WaveResult measure_wave(const WaveTest& test, const WavePlan& plan, SceneResult run);

/// plan_wave, run_scene, measure_wave.
WaveResult run_wave(const WaveTest& test, SceneObserver* observer = nullptr);

}  // namespace ddem
