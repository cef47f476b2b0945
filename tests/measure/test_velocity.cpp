// Wave-velocity estimators (measure/velocity.hpp) on synthetic receiver signals with a known
// delay: the seed's pulse as a time signal, a raised-cosine bump s(t) = A (cos(2 pi (t - tc) / T)
// + 1) for |t - tc| <= T / 2, the second receiver delayed by a non-integer number of samples,
// plus seeded Gaussian noise (Box–Muller on our own uniform mapping) and a reflected copy
// (inverted or not, attenuated) arriving later. Issue 5's acceptance: every estimator recovers
// the delay within one sample interval; noise-free, far better (closed-form bounds below).
// Also band averages, signals from sample times, pair selection and invalid-input flags.
#include <catch2/catch.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>

#include "approx.hpp"
#include "measure/velocity.hpp"

using namespace ddem;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Our own uniform mapping and Box–Muller (std distributions are implementation defined).
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
double gaussian(std::mt19937_64& g) {
  const double u1 = 1.0 - uniform01(g);  // (0, 1]: log is finite
  const double u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

double bump(double t, double tc, double period, double amplitude) {
  const double x = t - tc;
  return std::abs(x) <= 0.5 * period ? amplitude * (std::cos(2 * kPi * x / period) + 1) : 0.0;
}

// Two receivers of a plane pulse travelling in +x towards a reflecting far edge. Times in
// sample intervals: receiver a sees the bump centred at tc_a, b at tc_a + delay; the reflected
// copy (factor `reflection`: < 0 inverted) reaches b `gap` after b's bump and a `delay` later
// still (it travels in -x). Noise: standard deviation noise x the bump's peak 2 A.
struct Scenario {
  double dt = 1e-7;       // s
  double period = 12;     // T, samples
  double tc_a = 40.0;     // samples
  double delay = 23.37;   // samples
  double gap = 18;        // samples from b's bump centre to its reflection's centre
  double reflection = -0.7;
  double noise = 0.0;
  std::size_t n = 0;      // samples; 0: long enough for both reflections
  std::uint64_t seed = 1;
  double amplitude = 1e-5;  // m (A = 0.01 mm as in the seed)
  double t0 = 2e-6;         // s, time of the first sample
};

struct Pair {
  Signal a, b;
};

Pair make_pair(const Scenario& s) {
  const double tc_b = s.tc_a + s.delay;
  const double tr_b = tc_b + s.gap, tr_a = tr_b + s.delay;
  const std::size_t n =
      s.n ? s.n : static_cast<std::size_t>(std::ceil(tr_a + s.period)) + 10;
  std::mt19937_64 gen(s.seed);
  Pair p;
  for (Signal* sig : {&p.a, &p.b}) {
    sig->t0 = s.t0;
    sig->dt = s.dt;
    sig->values.resize(n);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k);
    p.a.values[k] = bump(t, s.tc_a, s.period, s.amplitude) +
                    s.reflection * bump(t, tr_a, s.period, s.amplitude) +
                    s.noise * 2 * s.amplitude * gaussian(gen);
    p.b.values[k] = bump(t, tc_b, s.period, s.amplitude) +
                    s.reflection * bump(t, tr_b, s.period, s.amplitude) +
                    s.noise * 2 * s.amplitude * gaussian(gen);
  }
  return p;
}

// Largest error (samples) of the three-point parabola's vertex on a cosine peak sampled at
// theta = 2 pi dt / T: the vertex lands at tan(theta delta) / (2 tan(theta / 2)) for a true
// offset delta (exact for cos, hence for the raised-cosine bump near its top).
double parabola_bias_bound(double theta) {
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double delta = -0.5 + i / 1000.0;
    worst = std::max(worst, std::abs(std::tan(theta * delta) / (2 * std::tan(theta / 2)) - delta));
  }
  return worst;
}

double error_in_samples(const Delay& d, const Scenario& s) {
  return std::abs(d.tau / s.dt - s.delay);
}

}  // namespace

TEST_CASE("velocity: noise-free bumps: delays to well below a sample", "[velocity]") {
  // Sweep the sub-sample phases of both receivers (the estimators' errors depend on them).
  const double theta = 2 * kPi / 12.0;  // T = 12 samples
  // Peak-to-peak: each peak is off by at most parabola_bias_bound (~0.016 theta^2 = 0.0045
  // samples here), so the delay by at most twice that; 1e-9 covers round-off of the fit.
  const double p2p_tol = 2 * parabola_bias_bound(theta) + 1e-9;
  // First arrival: linear interpolation between samples on the convex foot of the bump puts
  // each crossing early by at most (dt^2 / 8) |s''| / |s'| = theta / 6 samples at the 0.1 level
  // (s''/s' = omega |cot phi|, cos phi = -0.8); both errors have the same sign, so the delay's
  // is at most one of them. 1.25x covers the change of s''/s' across the sample interval and
  // the O(theta^4) error of the refined peak amplitude that sets the level.
  const double onset_tol = 1.25 * theta / 6;
  // Cross-correlation: the sampled correlation of two copies of the bump approximates the
  // bump's autocorrelation, which is flatter at its peak than the bump (curvature / peak
  // omega^2 / 3 against omega^2 / 2), so its parabolic bias stays within the peak's bound.
  const double xcorr_tol = p2p_tol;
  double worst[3] = {0, 0, 0};
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      Scenario s;
      s.tc_a = 40.0 + i / 7.0;
      s.delay = 20.0 + j / 7.0 + 0.05;
      for (const double refl : {-0.7, 0.7}) {
        s.reflection = refl;
        const Pair p = make_pair(s);
        const Delay d0 = peak_to_peak_delay(p.a, p.b);
        const Delay d1 = cross_correlation_delay(p.a, p.b);
        const Delay d2 = first_arrival_delay(p.a, p.b);
        REQUIRE(d0.valid);
        REQUIRE(d1.valid);
        REQUIRE(d2.valid);
        worst[0] = std::max(worst[0], error_in_samples(d0, s));
        worst[1] = std::max(worst[1], error_in_samples(d1, s));
        worst[2] = std::max(worst[2], error_in_samples(d2, s));
      }
    }
  }
  INFO("worst errors (samples): peak " << worst[0] << ", xcorr " << worst[1] << ", onset "
                                       << worst[2]);
  CHECK(worst[0] <= p2p_tol);
  CHECK(worst[1] <= xcorr_tol);
  CHECK(worst[2] <= onset_tol);
}

TEST_CASE("velocity: main peak and first arrival of one bump", "[velocity]") {
  Scenario s;
  s.tc_a = 40.3;
  const Pair p = make_pair(s);
  const Arrival peak = main_peak(p.a);
  REQUIRE(peak.valid);
  const double theta = 2 * kPi / s.period;
  // The vertex error bound of the three-point parabola (see parabola_bias_bound).
  CHECK(std::abs((peak.time - s.t0) / s.dt - s.tc_a) <= parabola_bias_bound(theta) + 1e-9);
  // The parabola's value at its vertex: the cosine's top is flat to O(theta^2 delta^2), and
  // the parabola follows it to O(theta^4): 1e-3 of 2 A is ample at theta = 0.52.
  REQUIRE_CLOSE(peak.amplitude, 2 * s.amplitude, 1e-3);
  const Arrival onset = first_arrival(p.a);
  REQUIRE(onset.valid);
  // The bump reaches 0.1 of its peak at acos(-0.8) / (2 pi) T before its centre; linear
  // interpolation on the convex foot is early by at most theta / 6 samples (with 1.25x, as
  // above).
  const double expected = s.tc_a - std::acos(-0.8) / (2 * kPi) * s.period;
  const double early = expected - (onset.time - s.t0) / s.dt;
  CHECK(early >= -1e-6);
  CHECK(early <= 1.25 * theta / 6);
  // An inverted pulse: the sign is read from the signal.
  Signal neg = p.a;
  for (double& v : neg.values) v = -v;
  const Arrival npk = main_peak(neg);
  REQUIRE(npk.valid);
  CHECK(npk.amplitude < 0);
  CHECK(npk.time == Approx(peak.time).epsilon(1e-12));  // same samples up to sign
}

namespace {
// Delays of `seeds` noisy scenarios (random delays and sub-sample phases, reflection inverted
// and not in turn) by every estimator; returns the worst error (samples) of each.
std::array<double, 3> worst_noisy_errors(Scenario base, const EstimatorOptions& o, int seeds,
                                         double delay_lo, double delay_span) {
  std::mt19937_64 pick(base.seed);
  std::array<double, 3> worst = {0, 0, 0};
  const double tc_a = base.tc_a;
  for (int i = 0; i < seeds; ++i) {
    Scenario s = base;
    s.seed = base.seed * 1000 + static_cast<std::uint64_t>(i);
    s.tc_a = tc_a + uniform01(pick);
    s.delay = delay_lo + delay_span * uniform01(pick);
    s.reflection = i % 2 ? -0.7 : 0.7;
    const Pair p = make_pair(s);
    std::size_t e = 0;
    for (const auto est : kEstimators) {
      const Delay d = estimate_delay(est, p.a, p.b, o);
      INFO(to_string(est) << ", scenario " << i << ": " << d.reason);
      REQUIRE(d.valid);
      worst[e] = std::max(worst[e], error_in_samples(d, s));
      ++e;
    }
  }
  return worst;
}
}  // namespace

// The acceptance below is checked on fixed seeds (so deterministic); the margins quoted are
// from 20000 (coarse) and 5000 (oversampled) random scenarios of the same kind run while
// writing these tests: the largest errors seen, in samples.
TEST_CASE("velocity: noise and a reflected copy: within one sample interval", "[velocity]") {
  // T = 12 samples, a reflection of 0.7 x the incident (inverted or not) half a period after
  // b's bump, 60 scenarios with delays in 15..35 samples.
  Scenario s;
  s.seed = 3;
  SECTION("2 % noise, default options (three-point peak, two-point crossing)") {
    // Largest of 20000: peak 1.15 (once: 5e-5 of the scenarios exceed one sample; the
    // three-point curvature carries the noise of three samples), xcorr 0.18, onset 0.74.
    s.noise = 0.02;
    const auto worst = worst_noisy_errors(s, EstimatorOptions{}, 60, 15, 20);
    INFO("worst (samples): peak " << worst[0] << ", xcorr " << worst[1] << ", onset " << worst[2]);
    CHECK(worst[0] < 1.0);
    CHECK(worst[1] < 1.0);
    CHECK(worst[2] < 1.0);
  }
  SECTION("3 % noise, five-point peak fit and three-point smoothing") {
    // Largest of 20000: peak 0.39, xcorr 0.29, onset 1.21 (once). With default options the
    // three-point peak exceeds one sample in 0.3 % of such scenarios.
    s.noise = 0.03;
    EstimatorOptions o;
    o.fit_half_width = 2;
    o.smoothing_half_width = 1;
    const auto worst = worst_noisy_errors(s, o, 60, 15, 20);
    INFO("worst (samples): peak " << worst[0] << ", xcorr " << worst[1] << ", onset " << worst[2]);
    CHECK(worst[0] < 1.0);
    CHECK(worst[1] < 1.0);
    CHECK(worst[2] < 1.0);
  }
}

TEST_CASE("velocity: oversampled noisy pulse needs the fit and smoothing widths",
          "[velocity]") {
  // T = 60 samples, 3 % noise: the three-point parabola's curvature (pi / 60)^2 per sample and
  // the foot's slope per sample are both small against the noise, so: the peak is fitted over
  // +-10 samples (T / 6), the signals are smoothed over +-10 (T / 6; symmetric, so it moves
  // both receivers' events alike) and the first arrival is taken at 0.3 of the peak, where the
  // bump is steeper than at its foot. Largest of 5000: peak 0.62, xcorr 0.51, onset 0.97 (at
  // the 0.1 level 3.5 % of the scenarios exceed one sample: the onset is the noisiest).
  EstimatorOptions o;
  o.fit_half_width = 10;
  o.smoothing_half_width = 10;
  o.threshold_fraction = 0.3;
  Scenario s;
  s.period = 60;
  s.tc_a = 80.0;
  s.gap = 90;
  s.noise = 0.03;
  s.seed = 11;
  const auto worst = worst_noisy_errors(s, o, 40, 70, 50);
  INFO("worst (samples): peak " << worst[0] << ", xcorr " << worst[1] << ", onset " << worst[2]);
  CHECK(worst[0] < 1.0);
  CHECK(worst[1] < 1.0);
  CHECK(worst[2] < 1.0);
}

TEST_CASE("velocity: the window shuts out a strong same-sign reflection", "[velocity]") {
  // A non-inverted reflection 1.8 x the incident pulse reaching b 1.5 T after its bump: the
  // unwindowed correlation of a's bump with it is 1.8 x the true maximum, at lag
  // delay + gap; the window (half-width 1.5 x rise time = 0.60 T around each main peak) keeps
  // only the incident pulses. (Inverted reflections correlate negatively and cannot win.)
  Scenario s;
  s.reflection = 1.8;
  const Pair p = make_pair(s);
  EstimatorOptions plain;
  plain.window = false;
  const Delay windowed = cross_correlation_delay(p.a, p.b);
  const Delay unwindowed = cross_correlation_delay(p.a, p.b, plain);
  REQUIRE(windowed.valid);
  REQUIRE(unwindowed.valid);
  const double theta = 2 * kPi / s.period;
  // Noise-free, the reflection outside the window: the bound of the first test case.
  CHECK(error_in_samples(windowed, s) <= 2 * parabola_bias_bound(theta) + 1e-9);
  // Unwindowed, the maximum is the reflection's, a whole gap late (within the same bound).
  CHECK(std::abs(error_in_samples(unwindowed, s) - s.gap) <= 2 * parabola_bias_bound(theta) + 1e-9);
  // A fixed half-width works the same way (0.55 T still covers the bump).
  EstimatorOptions fixed;
  fixed.window_half_width = 0.55 * s.period * s.dt;
  const Delay f = cross_correlation_delay(p.a, p.b, fixed);
  REQUIRE(f.valid);
  CHECK(error_in_samples(f, s) <= 2 * parabola_bias_bound(theta) + 1e-9);
}

TEST_CASE("velocity: a reflection stronger than the incident pulse", "[velocity]") {
  // Up to 1 / strong_fraction = 2x the incident, the earliest strong peak is still the
  // incident one; the first-arrival level follows the main peak, not the reflection.
  Scenario s;
  s.reflection = -1.8;
  const Pair p = make_pair(s);
  for (const auto est : kEstimators) {
    const Delay d = estimate_delay(est, p.a, p.b);
    INFO(to_string(est) << ": " << d.reason);
    REQUIRE(d.valid);
    // Noise-free; 0.2 samples is the loosest of the bounds in the first test case (the onset's
    // 1.25 theta / 6 = 0.11 rounded up).
    CHECK(error_in_samples(d, s) < 0.2);
  }
}

TEST_CASE("velocity: pair velocity, averages over pairs", "[velocity]") {
  // Four pairs of a wave at c = 1500 m/s: receivers dx apart see delays dx / c.
  const double c = 1500.0;
  const double dxs[4] = {2e-3, 3.1e-3, 4.4e-3, 5.2e-3};
  std::vector<PairSignals> pairs;
  for (int i = 0; i < 4; ++i) {
    Scenario s;
    s.seed = 10 + static_cast<std::uint64_t>(i);
    s.noise = 0.02;
    s.delay = dxs[i] / c / s.dt;  // 13.3 .. 34.7 samples
    const Pair p = make_pair(s);
    pairs.push_back({p.a, p.b, 1e-3 * i, 1e-3 * i + dxs[i]});
  }
  for (const auto est : kEstimators) {
    const VelocityAverage avg = average_velocity(est, pairs);
    INFO(to_string(est) << ": " << avg.reason);
    REQUIRE(avg.valid);
    REQUIRE(avg.n_valid == 4);
    REQUIRE(avg.pairs.size() == 4);
    double sum = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& v = avg.pairs[i];
      REQUIRE(v.valid);
      // c = distance / tau exactly as computed.
      REQUIRE_CLOSE(v.c, v.distance / v.tau, ddem::test::kRoundOff);
      REQUIRE_CLOSE(v.distance, dxs[i], ddem::test::kRoundOff);
      // Each delay within one sample (2 % noise, default options: the acceptance above).
      CHECK(std::abs(v.tau - dxs[i] / c) < 1e-7);
      sum += v.c;
    }
    REQUIRE_CLOSE(avg.mean, sum / 4, ddem::test::kRoundOff);
    double ss = 0;
    for (const auto& v : avg.pairs) ss += (v.c - avg.mean) * (v.c - avg.mean);
    REQUIRE_CLOSE(avg.stddev, std::sqrt(ss / 3), ddem::test::kRoundOff);
    // Each c is then within dt / tau <= 1 / 13.3 = 7.5 % of c, and so is their mean.
    CHECK(ddem::test::close(avg.mean, c, 0.075));
  }
  // An invalid pair is reported and left out of the statistics.
  pairs[2].b.values.clear();
  const VelocityAverage avg = average_velocity(Estimator::kPeakToPeak, pairs);
  CHECK(avg.valid);
  CHECK(avg.n_valid == 3);
  CHECK_FALSE(avg.pairs[2].valid);
  CHECK(avg.reason.find("pair 2: signal b: empty signal") != std::string::npos);
  CHECK_FALSE(average_velocity(Estimator::kPeakToPeak, {}).valid);
  // x_b <= x_a, and b before a (negative delay).
  const Pair p = make_pair(Scenario{});
  CHECK_FALSE(pair_velocity(Estimator::kPeakToPeak, p.a, p.b, 1e-3, 1e-3).valid);
  const VelocityEstimate back = pair_velocity(Estimator::kPeakToPeak, p.b, p.a, 0, 1e-3);
  CHECK_FALSE(back.valid);
  CHECK(back.reason.find("non-positive delay") != std::string::npos);
  CHECK_FALSE(pair_velocity(Estimator::kFirstArrival, p.b, p.a, 0, 1e-3).valid);
  // The cross-correlation only looks at positive lags: no maximum inside them.
  CHECK_FALSE(pair_velocity(Estimator::kCrossCorrelation, p.b, p.a, 0, 1e-3).valid);
}

TEST_CASE("velocity: invalid inputs are flagged with a reason", "[velocity]") {
  const Pair p = make_pair(Scenario{});
  auto all_invalid = [](const Signal& a, const Signal& b, const std::string& what,
                        const EstimatorOptions& o = {}) {
    for (const auto est : kEstimators) {
      const Delay d = estimate_delay(est, a, b, o);
      INFO(to_string(est) << ": reason \"" << d.reason << "\", expected \"" << what << "\"");
      CHECK_FALSE(d.valid);
      CHECK(d.reason.find(what) != std::string::npos);
    }
  };
  all_invalid(Signal{}, p.b, "signal a: empty signal");
  all_invalid(p.a, Signal{}, "signal b: empty signal");
  Signal shifted = p.b;
  shifted.t0 += 0.5 * shifted.dt;
  all_invalid(p.a, shifted, "sampled at different times");
  Signal other_dt = p.b;
  other_dt.dt *= 1.01;
  all_invalid(p.a, other_dt, "sampled at different times");
  Signal shorter = p.b;
  shorter.values.pop_back();
  all_invalid(p.a, shorter, "differ in length");
  Signal zero = p.b;
  std::fill(zero.values.begin(), zero.values.end(), 0.0);
  all_invalid(p.a, zero, "identically zero");
  Signal nan = p.b;
  nan.values[3] = std::nan("");
  all_invalid(p.a, nan, "sample 3 is not finite");
  // The record ends inside the pulse (truncated before b's peak).
  Scenario cut;
  cut.n = static_cast<std::size_t>(cut.tc_a + cut.delay) - 1;
  const Pair c = make_pair(cut);
  all_invalid(c.a, c.b, "main peak at the last sample");
  CHECK(peak_to_peak_delay(c.a, c.b).reason.rfind("signal b: ", 0) == 0);
  // The record starts inside the pulse: above the threshold from the first sample.
  Signal late = p.a;
  late.values.erase(late.values.begin(), late.values.begin() + 37);
  CHECK_FALSE(first_arrival(late).valid);
  CHECK(first_arrival(late).reason.find("no quiet lead-in") != std::string::npos);
  EstimatorOptions bad;
  bad.lobe_fraction = 0.6;
  all_invalid(p.a, p.b, "options: lobe_fraction = 0.6", bad);
  bad = EstimatorOptions{};
  bad.threshold_fraction = 0;
  all_invalid(p.a, p.b, "options: threshold_fraction = 0", bad);
  // Main peaks of opposite sign (e.g. b saw only the inverted reflection).
  Signal flipped = p.b;
  for (double& v : flipped.values) v = -v;
  const Delay opp = peak_to_peak_delay(p.a, flipped);
  CHECK_FALSE(opp.valid);
  CHECK(opp.reason.find("opposite sign") != std::string::npos);
  // A positive-polarity request on a negative-only signal.
  Signal neg = p.a;
  for (double& v : neg.values) v = -std::abs(v);
  EstimatorOptions pos;
  pos.polarity = Polarity::kPositive;
  CHECK(main_peak(neg, pos).reason.find("no positive excursion") != std::string::npos);
  // max_lag shorter than the delay: the maximum sits at the last lag.
  EstimatorOptions short_lag;
  short_lag.max_lag = 10 * p.a.dt;
  const Delay sl = cross_correlation_delay(p.a, p.b, short_lag);
  CHECK_FALSE(sl.valid);
  short_lag.max_lag = 1.5 * p.a.dt;
  CHECK(cross_correlation_delay(p.a, p.b, short_lag).reason.find("shorter than 2") !=
        std::string::npos);
}

TEST_CASE("velocity: signals from sample times and probe histories", "[velocity]") {
  // Uniform times (accumulated as a solver does: t += dt) are accepted.
  std::vector<double> t;
  double now = 1e-6;
  for (int k = 0; k < 1000; ++k, now += 1e-8) t.push_back(now);
  const Signal s = make_signal(t, std::vector<double>(t.size(), 1.0));
  CHECK(s.problem.empty());
  // Accumulated round-off only: far below the 1e-3 dt tolerance.
  REQUIRE_CLOSE(s.dt, 1e-8, 1e-9);
  CHECK(s.t0 == t.front());
  auto bad_t = t;
  bad_t[500] += 0.01 * 1e-8;
  CHECK(make_signal(bad_t, std::vector<double>(t.size())).problem.find("not uniform") !=
        std::string::npos);
  CHECK_FALSE(make_signal(t, std::vector<double>(3)).problem.empty());
  CHECK_FALSE(make_signal({}, {}).problem.empty());
  const Signal flagged = make_signal(bad_t, std::vector<double>(t.size()));
  CHECK(main_peak(flagged).reason.find("not uniform") != std::string::npos);

  // A history of 3 probes, 4 quantities, 5 times: value = 100 t + 10 p + q.
  ProbeHistory h;
  h.particles = {7, 8, 9};
  h.quantities = {"ux", "uy", "vx", "vy"};
  for (int k = 0; k < 5; ++k) {
    h.time.push_back(1e-7 * k);
    for (int pr = 0; pr < 3; ++pr)
      for (int q = 0; q < 4; ++q) h.values.push_back(100.0 * k + 10.0 * pr + q);
  }
  const auto uy1 = probe_series(h, 1, 1);
  REQUIRE(uy1.size() == 5);
  for (int k = 0; k < 5; ++k) CHECK(uy1[static_cast<std::size_t>(k)] == 100.0 * k + 11.0);
  const auto band = band_average(h, {0, 2}, 1);  // mean of probes 0 and 2: 100 t + 10 + 1
  REQUIRE(band.size() == 5);
  for (int k = 0; k < 5; ++k)
    REQUIRE_CLOSE(band[static_cast<std::size_t>(k)], 100.0 * k + 11.0, ddem::test::kRoundOff);
  CHECK(band_average(h, {}, 1).empty());
  CHECK(band_average(h, {0, 3}, 1).empty());
  CHECK(band_average(h, {0}, 4).empty());
  ProbeHistory broken = h;
  broken.values.pop_back();
  CHECK(band_average(broken, {0}, 1).empty());
  CHECK(make_signal(h.time, band).problem.empty());
}

TEST_CASE("velocity: band receivers of a plane wave through a probe history", "[velocity]") {
  // Probes in two bands (x = 2 mm and 6 mm), three particles each at different heights, a
  // plane shear pulse at c = 1200 m/s with per-particle noise; the band averages recover c.
  const double c = 1200, dt = 1e-7, period = 16 * dt, amplitude = 1e-5;
  const double xs[2] = {2e-3, 6e-3};
  ProbeHistory h;
  h.quantities = {"ux", "uy", "vx", "vy"};
  for (int i = 0; i < 6; ++i) h.particles.push_back(i);
  std::mt19937_64 gen(99);
  const std::size_t n = 700;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    h.time.push_back(t);
    for (int pr = 0; pr < 6; ++pr) {
      const double x = xs[pr / 3];
      const double uy = bump(t, 1e-5 + x / c, period, amplitude) +
                        0.05 * 2 * amplitude * gaussian(gen);
      for (const double v : {0.0, uy, 0.0, 0.0}) h.values.push_back(v);
    }
  }
  PairSignals pair;
  pair.a = make_signal(h.time, band_average(h, {0, 1, 2}, 1));
  pair.b = make_signal(h.time, band_average(h, {3, 4, 5}, 1));
  pair.x_a = xs[0];
  pair.x_b = xs[1];
  // The band mean still carries 5 % / sqrt(3) = 2.9 % noise on a bump of 16 samples: the
  // three-point peak and the 0.1-level onset are too noisy for it (over 1000 seeds, errors up
  // to 5.5 % and 3.1 % in c), so the peak is fitted over +-3 samples (~T / 6), the signals are
  // smoothed over +-2 and the onset taken at 0.2; over 1000 seeds the worst errors in c were
  // then 0.9 % (peak), 0.7 % (xcorr), 1.9 % (onset).
  EstimatorOptions o;
  o.fit_half_width = 3;
  o.smoothing_half_width = 2;
  o.threshold_fraction = 0.2;
  for (const auto est : kEstimators) {
    const VelocityAverage avg = average_velocity(est, {pair}, o);
    INFO(to_string(est) << ": " << avg.reason);
    REQUIRE(avg.valid);
    CHECK(avg.stddev == 0);  // a single pair
    // Delay 33.3 samples recovered within one sample: c within 1 / 33.3 = 3 %.
    CHECK(ddem::test::close(avg.mean, c, 0.03));
  }
}

TEST_CASE("velocity: estimator names", "[velocity]") {
  for (const auto e : kEstimators) CHECK(estimator_from_string(to_string(e)) == e);
  CHECK_FALSE(estimator_from_string("peak-to-peak").has_value());
  CHECK(estimator_names() == "peak_to_peak, cross_correlation, first_arrival");
}

TEST_CASE("velocity: pair selection: seeded, one pair per band, spread distances",
          "[velocity]") {
  // The seed's strip: 16.5 mm x 2 mm, 682 receivers at seeded random positions.
  const double length = 16.5e-3, height = 2e-3;
  std::mt19937_64 gen(5);
  std::vector<double> x, y;
  for (int i = 0; i < 682; ++i) {
    x.push_back(length * uniform01(gen));
    y.push_back(height * uniform01(gen));
  }
  PairSelectionOptions o;
  o.min_separation = 2e-3;
  o.max_separation = 8e-3;
  o.height = height;
  o.x_min = 5e-3;  // beyond the initial pulse (L / 2 = 5 mm)
  o.seed = 42;
  const PairSelection sel = select_pairs(x, y, o);
  INFO(sel.reason);
  REQUIRE(sel.valid);
  REQUIRE(sel.pairs.size() == 4);
  std::set<std::size_t> strata;
  const double band_h = height / 4, stratum_w = (o.max_separation - o.min_separation) / 4;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& p = sel.pairs[k];
    CHECK(p.band == k);
    CHECK(p.x_a == x[p.a]);
    CHECK(p.y_b == y[p.b]);
    for (const double yy : {p.y_a, p.y_b}) {
      CHECK(yy >= band_h * static_cast<double>(k));
      CHECK(yy <= band_h * static_cast<double>(k + 1));
    }
    CHECK(p.x_a >= o.x_min);
    const double d = p.x_b - p.x_a;
    CHECK(d >= o.min_separation);
    CHECK(d <= o.max_separation);
    strata.insert(std::min<std::size_t>(3, static_cast<std::size_t>((d - o.min_separation) /
                                                                    stratum_w)));
  }
  CHECK(strata.size() == 4);  // four different distance strata: spread distances

  // Same seed, same pairs; another seed, other pairs.
  const PairSelection again = select_pairs(x, y, o);
  REQUIRE(again.valid);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(again.pairs[k].a == sel.pairs[k].a);
    CHECK(again.pairs[k].b == sel.pairs[k].b);
  }
  o.seed = 43;
  const PairSelection other = select_pairs(x, y, o);
  REQUIRE(other.valid);
  bool differs = false;
  for (std::size_t k = 0; k < 4; ++k)
    differs = differs || other.pairs[k].a != sel.pairs[k].a || other.pairs[k].b != sel.pairs[k].b;
  CHECK(differs);

  // Invalid: a band with no candidates, mismatched sizes, bad options.
  std::vector<double> low_y = y;
  for (double& v : low_y) v *= 0.5;  // nobody in the upper two bands
  o.seed = 42;
  const PairSelection none = select_pairs(x, low_y, o);
  CHECK_FALSE(none.valid);
  CHECK(none.pairs.empty());
  CHECK(none.reason.find("band 2") != std::string::npos);
  CHECK_FALSE(select_pairs(x, std::vector<double>(3), o).valid);
  PairSelectionOptions bad = o;
  bad.max_separation = 1e-3;
  CHECK(select_pairs(x, y, bad).reason.find("max_separation") != std::string::npos);
  bad = o;
  bad.height = 0;
  CHECK_FALSE(select_pairs(x, y, bad).valid);
  bad = o;
  bad.n_pairs = 0;
  CHECK_FALSE(select_pairs(x, y, bad).valid);
}

namespace {
// Receivers along a strip: a bump of duration T (samples) arriving at t_k = t_a + x_k / c +
// jitter_k; returns the signals and the arrival times put in (s).
std::vector<Signal> strip_receivers(const std::vector<double>& x, double c, double dt,
                                    double period, const std::vector<double>& jitter,
                                    std::vector<double>& arrivals) {
  std::vector<Signal> out;
  arrivals.clear();
  const double t_a = 30 * dt;
  double t_last = 0;
  for (std::size_t k = 0; k < x.size(); ++k) t_last = std::max(t_last, t_a + x[k] / c + jitter[k]);
  const auto n = static_cast<std::size_t>((t_last + period * dt) / dt) + 30;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double tc = t_a + x[k] / c + jitter[k];
    arrivals.push_back(tc);
    Signal s;
    s.dt = dt;
    for (std::size_t i = 0; i < n; ++i)
      s.values.push_back(bump(static_cast<double>(i) * dt, tc, period * dt, 1e-5));
    out.push_back(s);
  }
  return out;
}
}  // namespace

TEST_CASE("strip fit recovers c and its standard error on synthetic arrivals") {
  const double c = 1234.5, dt = 1e-8, period = 40;  // T = 40 samples
  std::vector<double> x;
  for (int k = 0; k < 16; ++k) x.push_back(1e-3 * k + 1e-5 * std::sin(3.0 * k));  // irregular
  SECTION("exact arrivals: c to the sampling error, stderr near zero") {
    std::vector<double> t_in;
    const auto rec = strip_receivers(x, c, dt, period, std::vector<double>(x.size(), 0.0), t_in);
    for (const Estimator e : kEstimators) {
      const StripFit f = strip_fit(e, rec, x);
      INFO(to_string(e) << ": c = " << f.c << " +- " << f.c_stderr << "; " << f.reason);
      REQUIRE(f.valid);
      REQUIRE(f.n_used == x.size());
      // Per-receiver time errors are below 0.02 samples (file comment of velocity.hpp at
      // theta = 2 pi / 40: the vertex bias 0.016 theta^2 and theta/6 |2f - 1| / ... for the
      // crossing, ~0.01 samples); over a travel of 15 mm / c = 1215 samples that is < 2e-5.
      REQUIRE_CLOSE(f.c, c, 2e-5);
      REQUIRE(f.c_stderr < 2e-5 * c);
    }
  }
  SECTION("jittered arrivals: the least-squares slope and its standard error") {
    std::vector<double> jitter, t_in;
    for (std::size_t k = 0; k < x.size(); ++k) jitter.push_back(3 * dt * std::sin(1.7 * k + 0.4));
    const auto rec = strip_receivers(x, c, dt, period, jitter, t_in);
    // The expected fit: ordinary least squares of the times put in.
    double xb = 0, tb = 0;
    const double n = static_cast<double>(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      xb += x[k] / n;
      tb += t_in[k] / n;
    }
    double sxx = 0, sxt = 0, rss = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      sxx += (x[k] - xb) * (x[k] - xb);
      sxt += (x[k] - xb) * (t_in[k] - tb);
    }
    const double slope = sxt / sxx;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double r = t_in[k] - tb - slope * (x[k] - xb);
      rss += r * r;
    }
    const double c_fit = 1 / slope, se = std::sqrt(rss / (n - 2) / sxx) / (slope * slope);
    for (const Estimator e : kEstimators) {
      const StripFit f = strip_fit(e, rec, x);
      INFO(to_string(e) << ": c = " << f.c << " +- " << f.c_stderr << ", expected " << c_fit
                        << " +- " << se);
      REQUIRE(f.valid);
      // The jitter (3 samples rms-ish) dominates the 0.01-sample estimator error by 300x: c
      // to 2e-5 as above, the standard error to 1 % (its own estimator error / jitter).
      REQUIRE_CLOSE(f.c, c_fit, 2e-5);
      REQUIRE_CLOSE(f.c_stderr, se, 0.01);
      // And the fit is a real one: c is off the true speed by about its standard error.
      REQUIRE(std::abs(f.c - c) < 4 * f.c_stderr);
      REQUIRE(std::abs(f.c - c) > 1e-3 * f.c_stderr);
    }
  }
  SECTION("invalid input") {
    std::vector<double> t_in;
    const auto rec = strip_receivers(x, c, dt, period, std::vector<double>(x.size(), 0.0), t_in);
    REQUIRE_FALSE(strip_fit(Estimator::kPeakToPeak, rec, {0.0}).valid);
    REQUIRE_FALSE(strip_fit(Estimator::kPeakToPeak, {rec[0]}, {0.0}).valid);
    REQUIRE_FALSE(strip_fit(Estimator::kPeakToPeak, {rec[0], rec[1]}, {1e-3, 1e-3}).valid);
    // Arrivals decreasing with x: reported as such.
    const StripFit back = strip_fit(Estimator::kPeakToPeak, {rec[0], rec[5]}, {5e-3, 0.0});
    REQUIRE_FALSE(back.valid);
    REQUIRE(back.reason == "arrival times do not increase with x");
  }
}
