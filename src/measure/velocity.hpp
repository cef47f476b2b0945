#pragma once
// Wave-velocity estimators on receiver signals (design.md §5, wave test; issue 5).
// Pure signal processing: no solver, no global state, no exceptions for bad data — every
// failure comes back as a result with valid == false and a one-line reason.
//
// Signals. A receiver signal is a uniformly sampled series s_k = s(t0 + k dt): the displacement
// component of the wave (uy for a shear wave, ux for a longitudinal one) of one particle
// (probe_series) or the mean over a band of particles across the sample's width (band_average).
// The wave travels in +x; receiver a sits at x_a < x_b of receiver b; the estimators return the
// delay tau (s) of b behind a and pair_velocity turns it into c = (x_b - x_a) / tau (m/s).
//
// The rules (all fractions are parameters of EstimatorOptions; defaults in brackets):
//
//  Main peak (peak-to-peak, and the reference of the other two). With polarity kAuto the
//   pulse's sign is read from the signal: M = max_k |s_k|, and the first sample with
//   |s_k| >= strong_fraction M [0.5] fixes the sign sigma = sign(s_k) and opens the main lobe.
//   (kPositive / kNegative fix sigma = +1 / -1 and use M = max_k sigma s_k instead.) The lobe
//   runs forward while sigma s_k >= lobe_fraction M [0.25]; the main peak is the largest
//   sigma s_k in it (the maximum of s with the pulse's sign, not of |s|), refined to sub-sample
//   accuracy by a least-squares parabola through the peak sample and fit_half_width [1]
//   neighbours on each side (1 = the three-point parabola through the peak and its two
//   neighbours; recentred on the vertex if it falls more than half a sample away).
//   So the main peak is the earliest strong peak: a later reflection (inverted or not) or an
//   overlap with it does not move it, provided that
//     - the incident pulse reaches at least strong_fraction of the record's largest excursion
//       (a reflection may be up to 1 / strong_fraction times stronger), and
//     - between the incident pulse and a same-sign reflection sigma s drops below
//       lobe_fraction M (an inverted reflection always ends the lobe), and
//     - noise stays below lobe_fraction M (it cannot end the lobe early) and below
//       strong_fraction M (it cannot open one before the pulse).
//
//  Cross-correlation. R(l) = sum_k a_k b_{k+l} for integer lags 0 <= l <= L, with
//   L = floor(max_lag / dt) (max_lag <= 0: the whole record, L = n - 1); the delay is the
//   argmax of R (the positive correlation: an inverted reflection contributes negatively),
//   refined by the three-point parabola through R(l-1), R(l), R(l+1). With window == true
//   [default] each signal is first set to zero outside its own window, centred on its main
//   peak t_p with half-width h = window_half_width if > 0, else h = 1.5 (t_p - t_on), t_on its
//   first arrival (below): for a raised-cosine bump of duration T, t_p - t_on = 0.40 T at the
//   0.1 threshold, so h = 0.60 T covers the whole bump and shuts out a reflection arriving more
//   than 0.1 T after the bump's end. Cost O(W L) multiply-adds (W the window length in
//   samples; W = n without window).
//
//  First arrival. The first time, within the main arrival, that sigma s reaches
//   threshold_fraction [0.1] of the main peak's amplitude P (the refined value, not max |s|,
//   so a stronger reflection does not raise the level): walking back from the main peak to the
//   last sample below the level, linearly interpolated with the next. Isolated noise spikes
//   earlier in the record are therefore ignored.
//
//  Smoothing. smoothing_half_width m [0 = off] replaces both signals by their centred moving
//   average over 2m + 1 samples (fewer at the record's ends) before any estimator. Being
//   symmetric it shifts the peak and onset of identical pulses equally, so it does not bias a
//   delay. Noisy signals: the three-point parabola's curvature and the two-point crossing see
//   the sample-to-sample noise, which grows against the signal's change per sample as dt / T
//   shrinks. For a bump of T / dt = 60 samples with 3 % noise, fit_half_width ~ smoothing ~
//   T / (6 dt) and threshold_fraction = 0.3 keep all three within one sample (tests); at
//   T / dt = 12, 2 % noise needs nothing, 3 % wants fit_half_width = 2 (and smoothing 1). The
//   wider fit's own bias on a noise-free bump is ~0.017 samples at m = T / (6 dt).
//
//  Which to trust: cross-correlation uses the whole pulse and was the least noise-sensitive
//   in the tests; peak-to-peak is the seed's method; the first arrival was the most
//   noise-sensitive (the bump is flat at its foot).
//   Without the window, a same-sign later arrival in b stronger than b's incident pulse wins
//   the correlation (an error of its whole lag).
//
//  Accuracy without noise (raised-cosine bump of duration T, theta = 2 pi dt / T): the
//   three-point vertex of a cosine peak is off by delta theta^2 (delta^2 / 3 - 1 / 12) samples
//   (delta the true sub-sample offset), at most 0.016 theta^2 samples; the linear crossing at
//   level f is off by at most (theta / 8) |2f - 1| / (2 sqrt(f (1 - f))) samples
//   (theta / 6 at f = 0.1). tests/measure/test_velocity.cpp checks these and, with a few
//   per cent of noise and a reflected copy, recovery within one sample interval.
//
// Pair selection (select_pairs), as the seed paper did: four pairs at different heights and
// distances, chosen by a stated, seeded rule (see select_pairs).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "measure/probes.hpp"

namespace ddem {

// --- Signals ---------------------------------------------------------------------------------

/// A uniformly sampled signal s_k = s(t0 + k dt).
struct Signal {
  double t0 = 0.0;             ///< time of the first sample (s)
  double dt = 0.0;             ///< sample interval (s), > 0
  std::vector<double> values;  ///< s_k (signal units, e.g. m)
  std::string problem;         ///< empty for a usable signal; else why not (see make_signal)
};

/// A Signal from sample times `time` (s) and `values` (same length). The times must be uniform:
/// |t_k - (t_0 + k dt)| <= 1e-3 dt with dt = (t_last - t_0) / (n - 1). On failure (empty,
/// different lengths, fewer than 2 times, non-increasing or non-uniform times) the Signal's
/// `problem` says why; every estimator then returns invalid with that reason.
Signal make_signal(const std::vector<double>& time, std::vector<double> values);

/// The history of one quantity of one probe (ProbeHistory::quantities order: ux, uy, vx, vy,
/// [theta]). Returns an empty vector if probe or quantity is out of range.
std::vector<double> probe_series(const ProbeHistory& history, std::size_t probe,
                                 std::size_t quantity);

/// Mean of quantity `quantity` over the probes `probes` (indices into history.particles) at
/// each sample time: a band receiver across the sample's width. Returns an empty vector if
/// `probes` is empty or any index (probe or quantity) is out of range, or if history.values
/// does not hold time.size() x particles.size() x quantities.size() entries.
std::vector<double> band_average(const ProbeHistory& history,
                                 const std::vector<std::size_t>& probes, std::size_t quantity);

/// Centred moving average over 2 half_width + 1 samples; near the ends, over the samples
/// available within that window. half_width = 0 returns the input.
std::vector<double> moving_average(const std::vector<double>& s, std::size_t half_width);

// --- Estimators ------------------------------------------------------------------------------

enum class Estimator { kPeakToPeak, kCrossCorrelation, kFirstArrival };

/// Every estimator, in reporting order.
inline constexpr std::array<Estimator, 3> kEstimators = {
    Estimator::kPeakToPeak, Estimator::kCrossCorrelation, Estimator::kFirstArrival};

/// "peak_to_peak", "cross_correlation", "first_arrival" (the one place these names live).
std::string_view to_string(Estimator e);
/// The inverse of to_string; nullopt for any other string.
std::optional<Estimator> estimator_from_string(std::string_view name);
/// The valid names, comma separated, for error messages.
std::string estimator_names();

/// Which sign the pulse has: read from the signal (kAuto) or given.
enum class Polarity { kAuto, kPositive, kNegative };

/// Parameters of the rules in the file comment. Invalid values (a fraction outside (0, 1),
/// lobe_fraction >= strong_fraction, fit_half_width = 0, a non-finite time) make every
/// estimator return invalid with the reason "options: <name> = <value>: <rule>".
struct EstimatorOptions {
  Polarity polarity = Polarity::kAuto;
  double strong_fraction = 0.5;       ///< of max |s|: opens the main lobe, in (0, 1)
  double lobe_fraction = 0.25;        ///< of max |s|: the main lobe ends below it, < strong
  std::size_t fit_half_width = 1;     ///< peak parabola over 2 m + 1 samples, m >= 1
  double threshold_fraction = 0.1;    ///< of the main peak's amplitude: first arrival, (0, 1)
  std::size_t smoothing_half_width = 0;  ///< moving average before estimating; 0 = off
  double max_lag = 0.0;               ///< s; cross-correlation lags up to it; <= 0: whole record
  bool window = true;                 ///< cross-correlation on the windowed signals
  double window_half_width = 0.0;     ///< s; > 0 fixes h, else h = 1.5 (t_peak - t_onset)
};

/// An event time in one signal.
struct Arrival {
  bool valid = false;
  double time = 0.0;       ///< s
  double amplitude = 0.0;  ///< signed value of the main peak (refined), signal units
  std::string reason;      ///< why not valid; empty if valid
};

/// The main peak of `s` (rule in the file comment). Invalid if: the signal has a problem, is
/// shorter than 3 samples or holds a non-finite value; it is identically zero (or has no
/// excursion of the requested polarity); the peak is at the first or last sample (the record
/// starts or ends inside the pulse); the fitted parabola is not concave (flat top).
Arrival main_peak(const Signal& s, const EstimatorOptions& options = {});

/// The first arrival of `s` (rule in the file comment); amplitude is the main peak's. Invalid if
/// main_peak is, or if the signal is at or above the level from its first sample (no quiet
/// lead-in before the pulse).
Arrival first_arrival(const Signal& s, const EstimatorOptions& options = {});

/// A delay of receiver b behind receiver a.
struct Delay {
  bool valid = false;
  double tau = 0.0;     ///< s; may be <= 0 for a valid peak or first-arrival delay
  std::string reason;   ///< why not valid ("signal a: ...", "signal b: ...", ...)
};

/// Delay by `estimator`. Both signals must be usable and sampled at the same times (same size,
/// |t0_a - t0_b| and the last samples' times within 1e-3 dt), else invalid. Further failures:
///  peak-to-peak: either main peak invalid, or the two main peaks of opposite sign;
///  first arrival: either first arrival invalid;
///  cross-correlation: a window's main peak or first arrival invalid (window == true);
///    L < 2 lags; no positive correlation at lags 0..L; the maximum at lag 0 (no positive
///    delay) or at lag L (max_lag too short).
Delay estimate_delay(Estimator estimator, const Signal& a, const Signal& b,
                     const EstimatorOptions& options = {});
Delay peak_to_peak_delay(const Signal& a, const Signal& b, const EstimatorOptions& options = {});
Delay cross_correlation_delay(const Signal& a, const Signal& b,
                              const EstimatorOptions& options = {});
Delay first_arrival_delay(const Signal& a, const Signal& b, const EstimatorOptions& options = {});

// --- Velocities over receiver pairs ----------------------------------------------------------

/// A velocity over one pair.
struct VelocityEstimate {
  bool valid = false;
  double c = 0.0;         ///< m/s: (x_b - x_a) / tau
  double tau = 0.0;       ///< s
  double distance = 0.0;  ///< m: x_b - x_a
  std::string reason;     ///< why not valid; empty if valid
};

/// c = (x_b - x_a) / tau with tau = estimate_delay(estimator, a, b). Invalid if x_b <= x_a (or
/// either is not finite), if the delay is invalid, or if tau <= 0.
VelocityEstimate pair_velocity(Estimator estimator, const Signal& a, const Signal& b, double x_a,
                               double x_b, const EstimatorOptions& options = {});

/// The two receivers of a pair with their x positions (m).
struct PairSignals {
  Signal a;
  Signal b;
  double x_a = 0.0;
  double x_b = 0.0;
};

/// Velocity averaged over pairs by one estimator.
struct VelocityAverage {
  Estimator estimator = Estimator::kPeakToPeak;
  std::vector<VelocityEstimate> pairs;  ///< one per pair, in input order (valid or not)
  std::size_t n_valid = 0;              ///< pairs that entered the mean
  double mean = 0.0;                    ///< m/s, over the valid pairs
  double stddev = 0.0;                  ///< m/s, sample (n - 1) standard deviation; 0 if n_valid < 2
  bool valid = false;                   ///< n_valid >= 1
  std::string reason;  ///< "pair i: <reason>; ..." for every invalid pair, or "no pairs"
};

/// pair_velocity over every pair, then mean and standard deviation over the valid ones. Invalid
/// pairs are kept (with reasons) and left out of the statistics; the caller decides whether
/// n_valid < pairs.size() is acceptable.
VelocityAverage average_velocity(Estimator estimator, const std::vector<PairSignals>& pairs,
                                 const EstimatorOptions& options = {});

// --- Strip fit -------------------------------------------------------------------------------

/// A speed from many receivers along x: the arrival time t_k of every receiver, regressed on
/// its position by ordinary least squares, t = t_0 + s x, c = 1 / s.
///  Arrival times by estimator: kPeakToPeak the main peak's time, kFirstArrival the first
///  arrival, kCrossCorrelation the cross-correlation delay of receiver k behind the reference
///  receiver (the one at the smallest x; its own time is 0; windowed as above).
///  Standard errors: residual variance sigma^2 = sum r_k^2 / (n - 2), se(s) = sigma / sqrt(Sxx)
///  with Sxx = sum (x_k - xbar)^2, se(c) = se(s) / s^2 (first order; n >= 3, else NaN).
/// Receivers whose arrival is invalid are left out (listed in `reason`); invalid if fewer than
/// two remain, if the x span is zero, or if the slope is <= 0. Unlike a pair, the fit averages
/// the receivers' position errors and a pulse's shape change along the path instead of taking
/// them at two points.
struct StripFit {
  Estimator estimator = Estimator::kPeakToPeak;
  bool valid = false;
  double c = 0.0;          ///< m/s
  double c_stderr = 0.0;   ///< m/s (NaN if n_used < 3)
  double slowness = 0.0;   ///< s/m, the fitted slope
  double slowness_stderr = 0.0;
  double intercept = 0.0;  ///< s
  double residual_rms = 0.0;  ///< s
  std::size_t n_used = 0;
  std::vector<double> x, t;  ///< the receivers used: positions (m) and arrival times (s)
  std::string reason;
};

/// The strip fit of `estimator` over `receivers` at positions `x` (same length; any order).
StripFit strip_fit(Estimator estimator, const std::vector<Signal>& receivers,
                   const std::vector<double>& x, const EstimatorOptions& options = {});

// --- Pair selection --------------------------------------------------------------------------

struct PairSelectionOptions {
  std::size_t n_pairs = 4;       ///< pairs wanted, >= 1
  double min_separation = 0.0;   ///< m, in x, > 0
  double max_separation = 0.0;   ///< m, in x, >= min_separation
  double y_min = 0.0;            ///< m: bottom of the sample
  double height = 0.0;           ///< m: the sample's height, > 0
  double x_min = -std::numeric_limits<double>::infinity();  ///< m: receivers at x >= x_min
  double x_max = std::numeric_limits<double>::infinity();   ///< m: receivers at x <= x_max
  std::uint64_t seed = 1;        ///< std::mt19937_64 seed
};

struct ReceiverPair {
  std::size_t a = 0;  ///< index into the candidates; x_a < x_b
  std::size_t b = 0;
  double x_a = 0.0, y_a = 0.0;  ///< m
  double x_b = 0.0, y_b = 0.0;  ///< m
  std::size_t band = 0;         ///< horizontal band k of the pair
};

struct PairSelection {
  bool valid = false;
  std::vector<ReceiverPair> pairs;  ///< n_pairs pairs, pair k in band k
  std::string reason;               ///< why not valid; empty if valid
};

/// Chooses n_pairs receiver pairs among candidates (x[i], y[i]) (m), spread over heights and
/// distances, deterministically for a seed (and the candidates' order). The rule:
///  1. Bands: [y_min, y_min + height] is cut into n_pairs equal horizontal bands (band k from
///     y_min + k height / n_pairs, the top one closed); pair k has both receivers in band k.
///     Candidates outside the height or outside [x_min, x_max] are not used.
///  2. Distances: [min_separation, max_separation] is cut into n_pairs equal strata; a seeded
///     permutation assigns stratum p(k) to band k, so the pairs' x separations differ.
///  3. In band k the candidates (in input order) are shuffled (seeded Fisher–Yates); the first
///     one that has partners b with x_b - x_a in stratum p(k) becomes a, and b is drawn
///     uniformly among those partners. If no candidate of the band has one, the whole range
///     [min_separation, max_separation] is used instead; if still none, the selection fails.
/// Random numbers: std::mt19937_64(seed), u = (g() >> 11) 2^-53 in [0, 1), an index in [0, n)
/// as floor(u n) — no std::uniform_*_distribution, whose output is implementation defined.
/// Invalid (with reason) if x and y differ in size, an option breaks its rule, or a band has
/// no admissible pair.
PairSelection select_pairs(const std::vector<double>& x, const std::vector<double>& y,
                           const PairSelectionOptions& options);

}  // namespace ddem
