#include "measure/velocity.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/format.hpp"
#include "core/random.hpp"

namespace ddem {

namespace {

// Sample times may differ from a uniform grid by this many sample intervals: far below the
// estimators' resolution, far above the round-off of a solver's accumulated time (k eps t).
constexpr double kTimeTolerance = 1e-3;

// Why `s` cannot be used ("" if it can).
std::string signal_problem(const Signal& s) {
  if (!s.problem.empty()) return s.problem;
  if (s.values.empty()) return "empty signal";
  if (!std::isfinite(s.t0)) return "t0 = " + format_number(s.t0) + ": must be finite";
  if (!(s.dt > 0) || !std::isfinite(s.dt)) return "dt = " + format_number(s.dt) + ": must be > 0";
  if (s.values.size() < 3) return "only " + std::to_string(s.values.size()) + " samples: need >= 3";
  for (std::size_t k = 0; k < s.values.size(); ++k)
    if (!std::isfinite(s.values[k])) return "sample " + std::to_string(k) + " is not finite";
  return {};
}

std::string options_problem(const EstimatorOptions& o) {
  auto in01 = [](double f) { return f > 0 && f < 1; };
  if (!in01(o.strong_fraction))
    return "options: strong_fraction = " + format_number(o.strong_fraction) + ": must be in (0, 1)";
  if (!in01(o.lobe_fraction) || !(o.lobe_fraction < o.strong_fraction))
    return "options: lobe_fraction = " + format_number(o.lobe_fraction) +
           ": must be in (0, strong_fraction)";
  if (o.fit_half_width < 1) return "options: fit_half_width = 0: must be >= 1";
  if (!in01(o.threshold_fraction))
    return "options: threshold_fraction = " + format_number(o.threshold_fraction) + ": must be in (0, 1)";
  if (!std::isfinite(o.max_lag)) return "options: max_lag = " + format_number(o.max_lag) + ": must be finite";
  if (!std::isfinite(o.window_half_width))
    return "options: window_half_width = " + format_number(o.window_half_width) + ": must be finite";
  return {};
}

std::string sampling_mismatch(const Signal& a, const Signal& b) {
  if (a.values.size() != b.values.size())
    return "signals a and b differ in length (" + std::to_string(a.values.size()) + " vs " +
           std::to_string(b.values.size()) + " samples)";
  const double n1 = static_cast<double>(a.values.size() - 1);
  const double tol = kTimeTolerance * a.dt;
  if (std::abs(a.t0 - b.t0) > tol || std::abs((a.t0 + n1 * a.dt) - (b.t0 + n1 * b.dt)) > tol)
    return "signals a and b are sampled at different times (t0 " + format_number(a.t0) + " vs " +
           format_number(b.t0) + " s, dt " + format_number(a.dt) + " vs " + format_number(b.dt) + " s)";
  return {};
}

// The main peak on the (already smoothed) samples s; positions in samples from s[0].
struct PeakPick {
  std::string reason;       // empty if found
  std::size_t index = 0;    // the largest sample sigma s_k of the main lobe
  int sign = 1;             // sigma
  double position = 0.0;    // refined, in samples
  double amplitude = 0.0;   // refined, sigma-signed (> 0)
};

// Least-squares parabola y = a + b j + c j^2 through s[centre + j], |j| <= m.
struct Parabola {
  double a = 0, b = 0, c = 0;
};
Parabola fit_parabola(const std::vector<double>& s, int sign, std::size_t centre, std::size_t m) {
  // Symmetric abscissae: sum j = sum j^3 = 0, so b decouples from (a, c).
  double n = 0, s2 = 0, s4 = 0, sy = 0, sjy = 0, sj2y = 0;
  for (std::size_t i = centre - m; i <= centre + m; ++i) {
    const double j = static_cast<double>(i) - static_cast<double>(centre);
    const double y = sign * s[i];
    n += 1;
    s2 += j * j;
    s4 += j * j * j * j;
    sy += y;
    sjy += j * y;
    sj2y += j * j * y;
  }
  Parabola p;
  p.b = sjy / s2;
  const double det = n * s4 - s2 * s2;
  p.c = (n * sj2y - s2 * sy) / det;
  p.a = (sy - p.c * s2) / n;
  return p;
}

PeakPick pick_peak(const std::vector<double>& s, const EstimatorOptions& o) {
  PeakPick r;
  const std::size_t n = s.size();
  auto excursion = [&](std::size_t k) {
    switch (o.polarity) {
      case Polarity::kPositive: return s[k];
      case Polarity::kNegative: return -s[k];
      case Polarity::kAuto: break;
    }
    return std::abs(s[k]);
  };
  double big = 0;
  for (std::size_t k = 0; k < n; ++k) big = std::max(big, excursion(k));
  if (!(big > 0)) {
    r.reason = o.polarity == Polarity::kAuto ? "no arrival: the signal is identically zero"
               : o.polarity == Polarity::kPositive
                   ? "no arrival: the signal has no positive excursion"
                   : "no arrival: the signal has no negative excursion";
    return r;
  }
  std::size_t i0 = 0;
  while (excursion(i0) < o.strong_fraction * big) ++i0;  // terminates: the max qualifies
  r.sign = o.polarity == Polarity::kNegative ? -1
           : o.polarity == Polarity::kPositive ? 1
           : (s[i0] > 0 ? 1 : -1);
  std::size_t end = i0;
  while (end + 1 < n && r.sign * s[end + 1] >= o.lobe_fraction * big) ++end;
  std::size_t ip = i0;
  for (std::size_t k = i0 + 1; k <= end; ++k)
    if (r.sign * s[k] > r.sign * s[ip]) ip = k;
  r.index = ip;
  if (ip == 0) {
    r.reason = "main peak at the first sample (the record starts inside the pulse)";
    return r;
  }
  if (ip == n - 1) {
    r.reason = "main peak at the last sample (the record ends inside the pulse)";
    return r;
  }
  // Sub-sample refinement; with m > 1 the noisy argmax may sit off the fit's vertex, so the
  // window is recentred on the vertex (a few times at most). Noise can make the vertex flip
  // between two neighbouring centres: the fit whose vertex is nearest its centre is kept.
  std::size_t centre = ip, best_centre = ip, best_m = 1;
  Parabola best;
  double best_delta = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 4; ++iter) {
    const std::size_t m = std::min({o.fit_half_width, centre, n - 1 - centre});
    const Parabola p = fit_parabola(s, r.sign, centre, m);
    if (!(p.c < 0)) {
      r.reason = "flat or non-concave main peak (parabola curvature >= 0)";
      return r;
    }
    const double delta = -p.b / (2 * p.c);
    if (std::abs(delta) < std::abs(best_delta)) {
      best = p;
      best_delta = delta;
      best_centre = centre;
      best_m = m;
    }
    if (std::abs(delta) <= 0.5 || m == 1) break;
    const double moved = std::round(static_cast<double>(centre) + delta);
    const auto next = static_cast<std::size_t>(std::clamp(moved, 1.0, static_cast<double>(n - 2)));
    if (next == centre) break;
    centre = next;
  }
  if (std::abs(best_delta) > static_cast<double>(best_m)) {
    r.reason = "main peak's parabola has its vertex outside the fitted samples";
    return r;
  }
  r.position = static_cast<double>(best_centre) + best_delta;
  r.amplitude = best.a + best.b * best_delta + best.c * best_delta * best_delta;
  return r;
}

// First arrival on the (smoothed) samples: position in samples, or a reason.
struct OnsetPick {
  std::string reason;
  double position = 0.0;
};
OnsetPick pick_onset(const std::vector<double>& s, const PeakPick& peak, double fraction) {
  OnsetPick r;
  const double level = fraction * peak.amplitude;
  const int sg = peak.sign;
  std::size_t k = peak.index;
  if (sg * s[k] < level) {
    r.reason = "threshold above the main peak's largest sample";
    return r;
  }
  while (sg * s[k] >= level) {
    if (k == 0) {
      r.reason = "signal at or above the threshold from the first sample (no quiet lead-in)";
      return r;
    }
    --k;
  }
  const double lo = sg * s[k], hi = sg * s[k + 1];  // lo < level <= hi
  r.position = static_cast<double>(k) + (level - lo) / (hi - lo);
  return r;
}

// Shared preamble of the single-signal estimators: the problem, or "" and the smoothed samples.
std::string prepare(const Signal& s, const EstimatorOptions& o, std::vector<double>& smoothed) {
  std::string why = options_problem(o);
  if (why.empty()) why = signal_problem(s);
  if (why.empty()) smoothed = moving_average(s.values, o.smoothing_half_width);
  return why;
}

std::string pair_problem(const Signal& a, const Signal& b, const EstimatorOptions& o) {
  if (auto why = options_problem(o); !why.empty()) return why;
  if (auto why = signal_problem(a); !why.empty()) return "signal a: " + why;
  if (auto why = signal_problem(b); !why.empty()) return "signal b: " + why;
  return sampling_mismatch(a, b);
}

Delay invalid_delay(std::string reason) {
  Delay d;
  d.reason = std::move(reason);
  return d;
}

template <class T>
void shuffle(std::vector<T>& v, std::mt19937_64& g) {  // Fisher–Yates, our own index mapping
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[uniform_index(g, i)]);
}

}  // namespace

// --- Signals ---------------------------------------------------------------------------------

Signal make_signal(const std::vector<double>& time, std::vector<double> values) {
  Signal s;
  s.values = std::move(values);
  if (time.empty() || s.values.empty()) {
    s.problem = "empty signal";
    return s;
  }
  if (time.size() != s.values.size()) {
    s.problem = std::to_string(time.size()) + " sample times for " +
                std::to_string(s.values.size()) + " values";
    return s;
  }
  if (time.size() < 2) {
    s.problem = "a single sample time: the sample interval is undefined";
    return s;
  }
  const std::size_t n = time.size();
  s.t0 = time.front();
  s.dt = (time.back() - time.front()) / static_cast<double>(n - 1);
  if (!(s.dt > 0) || !std::isfinite(s.dt) || !std::isfinite(s.t0)) {
    s.problem = "sample times not increasing (t0 = " + format_number(time.front()) +
                " s, t_last = " + format_number(time.back()) + " s)";
    return s;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double expected = s.t0 + static_cast<double>(k) * s.dt;
    if (!(std::abs(time[k] - expected) <= kTimeTolerance * s.dt)) {
      s.problem = "sample times not uniform: t_" + std::to_string(k) + " = " + format_number(time[k]) +
                  " s, expected " + format_number(expected) + " s for dt = " + format_number(s.dt) + " s";
      return s;
    }
  }
  return s;
}

std::vector<double> probe_series(const ProbeHistory& h, std::size_t probe, std::size_t quantity) {
  return band_average(h, {probe}, quantity);
}

std::vector<double> band_average(const ProbeHistory& h, const std::vector<std::size_t>& probes,
                                 std::size_t quantity) {
  const std::size_t np = h.particles.size(), nq = h.quantities.size(), nt = h.time.size();
  if (probes.empty() || quantity >= nq || h.values.size() != nt * np * nq) return {};
  for (const auto p : probes)
    if (p >= np) return {};
  std::vector<double> mean(nt, 0.0);
  const double inv = 1.0 / static_cast<double>(probes.size());
  for (std::size_t t = 0; t < nt; ++t) {
    double sum = 0;
    for (const auto p : probes) sum += h.at(t, p, quantity);
    mean[t] = sum * inv;
  }
  return mean;
}

std::vector<double> moving_average(const std::vector<double>& s, std::size_t half_width) {
  if (half_width == 0 || s.size() < 2) return s;
  const std::size_t n = s.size();
  // Prefix sums: O(n) for any width.
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + s[k];
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t lo = k >= half_width ? k - half_width : 0;
    const std::size_t hi = std::min(n - 1, k + half_width);
    out[k] = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi + 1 - lo);
  }
  return out;
}

// --- Estimators ------------------------------------------------------------------------------

std::string_view to_string(Estimator e) {
  switch (e) {
    case Estimator::kPeakToPeak: return "peak_to_peak";
    case Estimator::kCrossCorrelation: return "cross_correlation";
    case Estimator::kFirstArrival: return "first_arrival";
  }
  return "unknown";
}

std::optional<Estimator> estimator_from_string(std::string_view name) {
  for (const auto e : kEstimators)
    if (to_string(e) == name) return e;
  return std::nullopt;
}

std::string estimator_names() {
  std::string out;
  for (const auto e : kEstimators) {
    if (!out.empty()) out += ", ";
    out += to_string(e);
  }
  return out;
}

Arrival main_peak(const Signal& s, const EstimatorOptions& o) {
  Arrival r;
  std::vector<double> v;
  r.reason = prepare(s, o, v);
  if (!r.reason.empty()) return r;
  const PeakPick p = pick_peak(v, o);
  r.reason = p.reason;
  if (!r.reason.empty()) return r;
  r.valid = true;
  r.time = s.t0 + p.position * s.dt;
  r.amplitude = p.sign * p.amplitude;
  return r;
}

Arrival first_arrival(const Signal& s, const EstimatorOptions& o) {
  Arrival r;
  std::vector<double> v;
  r.reason = prepare(s, o, v);
  if (!r.reason.empty()) return r;
  const PeakPick p = pick_peak(v, o);
  r.reason = p.reason;
  if (!r.reason.empty()) return r;
  const OnsetPick on = pick_onset(v, p, o.threshold_fraction);
  r.reason = on.reason;
  if (!r.reason.empty()) return r;
  r.valid = true;
  r.time = s.t0 + on.position * s.dt;
  r.amplitude = p.sign * p.amplitude;
  return r;
}

Delay peak_to_peak_delay(const Signal& a, const Signal& b, const EstimatorOptions& o) {
  if (auto why = pair_problem(a, b, o); !why.empty()) return invalid_delay(why);
  const Arrival pa = main_peak(a, o), pb = main_peak(b, o);
  if (!pa.valid) return invalid_delay("signal a: " + pa.reason);
  if (!pb.valid) return invalid_delay("signal b: " + pb.reason);
  if ((pa.amplitude > 0) != (pb.amplitude > 0))
    return invalid_delay("main peaks of opposite sign (a: " + format_number(pa.amplitude) +
                         ", b: " + format_number(pb.amplitude) + ")");
  Delay d;
  d.valid = true;
  d.tau = pb.time - pa.time;
  return d;
}

Delay first_arrival_delay(const Signal& a, const Signal& b, const EstimatorOptions& o) {
  if (auto why = pair_problem(a, b, o); !why.empty()) return invalid_delay(why);
  const Arrival fa = first_arrival(a, o), fb = first_arrival(b, o);
  if (!fa.valid) return invalid_delay("signal a: " + fa.reason);
  if (!fb.valid) return invalid_delay("signal b: " + fb.reason);
  Delay d;
  d.valid = true;
  d.tau = fb.time - fa.time;
  return d;
}

Delay cross_correlation_delay(const Signal& a, const Signal& b, const EstimatorOptions& o) {
  if (auto why = pair_problem(a, b, o); !why.empty()) return invalid_delay(why);
  const std::vector<double> va = moving_average(a.values, o.smoothing_half_width);
  const std::vector<double> vb = moving_average(b.values, o.smoothing_half_width);
  const auto n = static_cast<std::ptrdiff_t>(va.size());
  const double dt = a.dt;

  std::ptrdiff_t lag_max = n - 1;
  if (o.max_lag > 0)
    lag_max = std::min<std::ptrdiff_t>(n - 1, static_cast<std::ptrdiff_t>(
                                                  std::floor(o.max_lag / dt + 1e-9)));
  if (lag_max < 2)
    return invalid_delay("max_lag = " + format_number(o.max_lag) + " s: shorter than 2 sample intervals");

  // Windows [lo, hi] (sample indices) outside which a signal counts as zero.
  std::ptrdiff_t lo_a = 0, hi_a = n - 1, lo_b = 0, hi_b = n - 1;
  if (o.window) {
    auto window = [&](const std::vector<double>& v, std::ptrdiff_t& lo, std::ptrdiff_t& hi) {
      const PeakPick p = pick_peak(v, o);
      if (!p.reason.empty()) return "window: " + p.reason;
      double h = o.window_half_width / dt;
      if (!(o.window_half_width > 0)) {
        const OnsetPick on = pick_onset(v, p, o.threshold_fraction);
        if (!on.reason.empty()) return "window: " + on.reason;
        h = 1.5 * (p.position - on.position);
      }
      lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(std::ceil(p.position - h)));
      hi = std::min<std::ptrdiff_t>(n - 1,
                                    static_cast<std::ptrdiff_t>(std::floor(p.position + h)));
      return std::string{};
    };
    if (auto why = window(va, lo_a, hi_a); !why.empty()) return invalid_delay("signal a: " + why);
    if (auto why = window(vb, lo_b, hi_b); !why.empty()) return invalid_delay("signal b: " + why);
  }

  auto corr = [&](std::ptrdiff_t lag) {
    const std::ptrdiff_t k0 = std::max(lo_a, lo_b - lag), k1 = std::min(hi_a, hi_b - lag);
    double sum = 0;
    for (std::ptrdiff_t k = k0; k <= k1; ++k)
      sum += va[static_cast<std::size_t>(k)] * vb[static_cast<std::size_t>(k + lag)];
    return sum;
  };
  // Only lags at which the windows overlap can be non-zero.
  const std::ptrdiff_t first = std::max<std::ptrdiff_t>(0, lo_b - hi_a);
  const std::ptrdiff_t last = std::min(lag_max, hi_b - lo_a);
  if (first > last)
    return invalid_delay("no positive correlation: the windows do not overlap at lags 0.." +
                         std::to_string(lag_max));
  std::ptrdiff_t best = first;
  double best_r = corr(first);
  for (std::ptrdiff_t lag = first + 1; lag <= last; ++lag) {
    const double r = corr(lag);
    if (r > best_r) {
      best_r = r;
      best = lag;
    }
  }
  if (!(best_r > 0))
    return invalid_delay("no positive correlation at lags 0.." + std::to_string(lag_max));
  if (best == 0) return invalid_delay("cross-correlation maximum at lag 0 (no positive delay)");
  if (best == lag_max)
    return invalid_delay("cross-correlation maximum at the largest lag " +
                         std::to_string(lag_max) + " (max_lag too short?)");
  const double rm = corr(best - 1), rp = corr(best + 1);
  const double curvature = rm - 2 * best_r + rp;  // < 0 unless R is flat at its maximum
  const double delta = curvature < 0 ? 0.5 * (rm - rp) / curvature : 0.0;
  Delay d;
  d.valid = true;
  d.tau = (static_cast<double>(best) + delta) * dt;
  return d;
}

Delay estimate_delay(Estimator e, const Signal& a, const Signal& b, const EstimatorOptions& o) {
  switch (e) {
    case Estimator::kPeakToPeak: return peak_to_peak_delay(a, b, o);
    case Estimator::kCrossCorrelation: return cross_correlation_delay(a, b, o);
    case Estimator::kFirstArrival: return first_arrival_delay(a, b, o);
  }
  return invalid_delay("unknown estimator");
}

// --- Velocities over receiver pairs ----------------------------------------------------------

VelocityEstimate pair_velocity(Estimator e, const Signal& a, const Signal& b, double x_a,
                               double x_b, const EstimatorOptions& o) {
  VelocityEstimate v;
  v.distance = x_b - x_a;
  if (!std::isfinite(x_a) || !std::isfinite(x_b) || !(x_b > x_a)) {
    v.reason = "x_b = " + format_number(x_b) + " m: must be finite and > x_a = " + format_number(x_a) + " m";
    return v;
  }
  const Delay d = estimate_delay(e, a, b, o);
  v.tau = d.tau;
  if (!d.valid) {
    v.reason = d.reason;
    return v;
  }
  if (!(d.tau > 0)) {
    v.reason = "non-positive delay tau = " + format_number(d.tau) + " s: no wave from a to b";
    return v;
  }
  v.valid = true;
  v.c = v.distance / d.tau;
  return v;
}

VelocityAverage average_velocity(Estimator e, const std::vector<PairSignals>& pairs,
                                 const EstimatorOptions& o) {
  VelocityAverage r;
  r.estimator = e;
  if (pairs.empty()) {
    r.reason = "no pairs";
    return r;
  }
  double sum = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& p = pairs[i];
    r.pairs.push_back(pair_velocity(e, p.a, p.b, p.x_a, p.x_b, o));
    if (r.pairs.back().valid) {
      ++r.n_valid;
      sum += r.pairs.back().c;
    } else {
      if (!r.reason.empty()) r.reason += "; ";
      r.reason += "pair " + std::to_string(i) + ": " + r.pairs.back().reason;
    }
  }
  r.valid = r.n_valid > 0;
  if (!r.valid) return r;
  r.mean = sum / static_cast<double>(r.n_valid);
  if (r.n_valid > 1) {
    double ss = 0;
    for (const auto& v : r.pairs)
      if (v.valid) ss += (v.c - r.mean) * (v.c - r.mean);
    r.stddev = std::sqrt(ss / static_cast<double>(r.n_valid - 1));
  }
  return r;
}

// --- Pair selection --------------------------------------------------------------------------

PairSelection select_pairs(const std::vector<double>& x, const std::vector<double>& y,
                           const PairSelectionOptions& o) {
  PairSelection r;
  auto fail = [&](std::string why) {
    r.pairs.clear();
    r.reason = std::move(why);
    return r;
  };
  if (x.size() != y.size())
    return fail(std::to_string(x.size()) + " x positions for " + std::to_string(y.size()) +
                " y positions");
  if (o.n_pairs < 1) return fail("n_pairs = 0: must be >= 1");
  if (!(o.min_separation > 0) || !std::isfinite(o.min_separation))
    return fail("min_separation = " + format_number(o.min_separation) + " m: must be > 0");
  if (!(o.max_separation >= o.min_separation) || !std::isfinite(o.max_separation))
    return fail("max_separation = " + format_number(o.max_separation) +
                " m: must be finite and >= min_separation = " + format_number(o.min_separation) + " m");
  if (!(o.height > 0) || !std::isfinite(o.height) || !std::isfinite(o.y_min))
    return fail("height = " + format_number(o.height) + " m (y_min = " + format_number(o.y_min) +
                " m): must be > 0 and finite");
  if (!(o.x_max >= o.x_min))
    return fail("x_max = " + format_number(o.x_max) + " m: must be >= x_min = " + format_number(o.x_min) + " m");

  const std::size_t nb = o.n_pairs;
  const double band_h = o.height / static_cast<double>(nb);
  std::vector<std::vector<std::size_t>> bands(nb);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    if (x[i] < o.x_min || x[i] > o.x_max) continue;
    const double rel = y[i] - o.y_min;
    if (rel < 0 || rel > o.height) continue;
    const auto k = std::min(nb - 1, static_cast<std::size_t>(rel / band_h));
    bands[k].push_back(i);
  }

  std::mt19937_64 gen(o.seed);
  std::vector<std::size_t> stratum(nb);
  for (std::size_t k = 0; k < nb; ++k) stratum[k] = k;
  shuffle(stratum, gen);
  const double width = (o.max_separation - o.min_separation) / static_cast<double>(nb);

  for (std::size_t k = 0; k < nb; ++k) {
    std::vector<std::size_t> order = bands[k];
    shuffle(order, gen);
    const double s_lo = o.min_separation + static_cast<double>(stratum[k]) * width;
    const double s_hi = stratum[k] + 1 == nb ? o.max_separation : s_lo + width;
    bool found = false;
    for (int attempt = 0; attempt < 2 && !found; ++attempt) {
      const double lo = attempt == 0 ? s_lo : o.min_separation;
      const double hi = attempt == 0 ? s_hi : o.max_separation;
      for (const auto a : order) {
        std::vector<std::size_t> partners;
        for (const auto b : bands[k]) {
          const double d = x[b] - x[a];
          if (d >= lo && d <= hi) partners.push_back(b);
        }
        if (partners.empty()) continue;
        const auto b = partners[uniform_index(gen, partners.size())];
        r.pairs.push_back({a, b, x[a], y[a], x[b], y[b], k});
        found = true;
        break;
      }
    }
    if (!found)
      return fail("band " + std::to_string(k) + " (y in [" +
                  format_number(o.y_min + static_cast<double>(k) * band_h) + ", " +
                  format_number(o.y_min + static_cast<double>(k + 1) * band_h) + "] m, " +
                  std::to_string(bands[k].size()) +
                  " candidates): no two receivers with x separation in [" +
                  format_number(o.min_separation) + ", " + format_number(o.max_separation) + "] m");
  }
  r.valid = true;
  return r;
}

StripFit strip_fit(Estimator e, const std::vector<Signal>& receivers, const std::vector<double>& x,
                   const EstimatorOptions& o) {
  StripFit out;
  out.estimator = e;
  if (receivers.size() != x.size()) {
    out.reason = "receivers and positions differ in number";
    return out;
  }
  if (receivers.size() < 2) {
    out.reason = "fewer than two receivers";
    return out;
  }
  std::size_t ref = 0;
  for (std::size_t k = 1; k < x.size(); ++k)
    if (x[k] < x[ref]) ref = k;
  std::ostringstream why;
  for (std::size_t k = 0; k < receivers.size(); ++k) {
    double t = 0;
    bool ok = std::isfinite(x[k]);
    std::string reason = ok ? "" : "position not finite";
    if (ok && e == Estimator::kPeakToPeak) {
      const Arrival a = main_peak(receivers[k], o);
      ok = a.valid;
      t = a.time;
      reason = a.reason;
    } else if (ok && e == Estimator::kFirstArrival) {
      const Arrival a = first_arrival(receivers[k], o);
      ok = a.valid;
      t = a.time;
      reason = a.reason;
    } else if (ok && k != ref) {
      const Delay d = cross_correlation_delay(receivers[ref], receivers[k], o);
      ok = d.valid;
      t = d.tau;
      reason = d.reason;
    }
    if (!ok) {
      why << (why.tellp() > 0 ? "; " : "") << "receiver " << k << ": " << reason;
      continue;
    }
    out.x.push_back(x[k]);
    out.t.push_back(t);
  }
  out.reason = why.str();
  const std::size_t n = out.x.size();
  out.n_used = n;
  if (n < 2) {
    out.reason = "fewer than two valid arrivals" + (out.reason.empty() ? "" : ": " + out.reason);
    return out;
  }
  double xbar = 0, tbar = 0;
  for (std::size_t k = 0; k < n; ++k) {
    xbar += out.x[k] / static_cast<double>(n);
    tbar += out.t[k] / static_cast<double>(n);
  }
  double sxx = 0, sxt = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (out.x[k] - xbar) * (out.x[k] - xbar);
    sxt += (out.x[k] - xbar) * (out.t[k] - tbar);
  }
  if (!(sxx > 0)) {
    out.reason = "receivers at one position";
    return out;
  }
  out.slowness = sxt / sxx;
  out.intercept = tbar - out.slowness * xbar;
  double rss = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = out.t[k] - out.intercept - out.slowness * out.x[k];
    rss += r * r;
  }
  out.residual_rms = std::sqrt(rss / static_cast<double>(n));
  out.slowness_stderr = n >= 3 ? std::sqrt(rss / static_cast<double>(n - 2) / sxx) : NAN;
  if (!(out.slowness > 0)) {
    out.reason = "arrival times do not increase with x";
    return out;
  }
  out.c = 1 / out.slowness;
  out.c_stderr = out.slowness_stderr / (out.slowness * out.slowness);
  out.valid = true;
  return out;
}

}  // namespace ddem
