#include "experiment/wave.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"
#include "experiment/elastic_constants.hpp"

namespace ddem {
namespace {

const CosinePulse* find_pulse(const Scene& s, std::size_t* index = nullptr) {
  for (std::size_t k = 0; k < s.initial_displacement.size(); ++k)
    if (const auto* p = std::get_if<CosinePulse>(&s.initial_displacement[k])) {
      if (index) *index = k;
      return p;
    }
  return nullptr;
}

double eq1(Axis component, const YoungPoisson& r, double rho) {
  return component == Axis::y
             ? std::sqrt(r.E / (2 * (1 + r.nu) * rho))
             : std::sqrt(r.E * (1 - r.nu) / ((1 + r.nu) * (1 - 2 * r.nu) * rho));
}

// Area of the disc (xc, r) with x <= u.
double disc_area_left_of(double xc, double r, double u) {
  const double d = std::clamp((u - xc) / r, -1.0, 1.0);
  return r * r * (M_PI - std::acos(d) + d * std::sqrt(1 - d * d));
}

// Bulk density of the slab x_a <= x <= x_b over the whole height.
double slab_density(const Sample& sample, double rho_p, double x_a, double x_b) {
  double area = 0;
  for (std::size_t i = 0; i < sample.size(); ++i)
    area += disc_area_left_of(sample.x[i], sample.r[i], x_b) -
            disc_area_left_of(sample.x[i], sample.r[i], x_a);
  return rho_p * area / ((x_b - x_a) * sample.box.ly());
}

double max_radius(const Sample& sample) {
  double rmax = 0;
  for (const double r : sample.r) rmax = std::max(rmax, r);
  return rmax;
}

double mean_x(const Sample& sample, const std::vector<std::int32_t>& ids) {
  double x = 0;
  for (const auto i : ids) x += sample.x[static_cast<std::size_t>(i)];
  return ids.empty() ? NAN : x / static_cast<double>(ids.size());
}

}  // namespace

RegionPrediction predict_region(const Sample& sample, const Material& material,
                                const StripModuli& whole, Axis component, double x_a, double x_b,
                                double w) {
  RegionPrediction out;
  out.x_a = x_a;
  out.x_b = x_b;
  const std::vector<double>& u = component == Axis::y ? whole.uy_c66 : whole.ux_c11;
  double ua = 0, ub = 0, xa = 0, xb = 0;
  std::size_t na = 0, nb = 0;
  for (std::size_t i = 0; i < sample.size() && i < u.size(); ++i) {
    if (std::abs(sample.x[i] - x_a) <= w) {
      ua += u[i];
      xa += sample.x[i];
      ++na;
    }
    if (std::abs(sample.x[i] - x_b) <= w) {
      ub += u[i];
      xb += sample.x[i];
      ++nb;
    }
  }
  const double traction = component == Axis::y ? whole.c66 : whole.c11;  // unit end strain
  if (na && nb) {
    const double strain = (ub / static_cast<double>(nb) - ua / static_cast<double>(na)) /
                          (xb / static_cast<double>(nb) - xa / static_cast<double>(na));
    out.modulus = traction / strain;
  } else {
    out.modulus = NAN;
  }
  out.bulk_density = slab_density(sample, material.rho_p, x_a, x_b);
  out.c = std::sqrt(out.modulus / out.bulk_density);
  return out;
}

namespace {
// The fewest samples per pulse length a receiver may record: the arrival times the estimators
// read are then resolved to 1 % of the pulse's duration before any interpolation.
constexpr double kMinSamplesPerPulse = 100;

// predict_wave from the System of the sample and material (its reference configuration).
WavePrediction predict(const System& sys, const Sample& sample, double rho_p, Axis component) {
  WavePrediction p;
  p.component = component;
  p.bulk_density = compute_stats(sample).bulk_density(rho_p);
  const StripModuli sm = strip_moduli(sys);
  p.modulus = component == Axis::y ? sm.c66 : sm.c11;
  p.c = std::sqrt(p.modulus / p.bulk_density);
  p.readings = sm.isotropic;
  p.strip = sm;
  const ElasticModuli k = kinematic_estimate(sys);
  p.c_kinematic = std::sqrt((component == Axis::y ? k.c66 : k.c11) / p.bulk_density);
  p.c_eq1_plane_stress = eq1(component, sm.isotropic.plane_stress, p.bulk_density);
  return p;
}
}  // namespace

WavePrediction predict_wave(const Sample& sample, const Material& material, Axis component) {
  throw_if_any(material_problems(material, false));
  return predict(System(sample, material), sample, material.rho_p, component);
}

WavePlan plan_wave(const WaveTest& test) {
  // The scene with the particles it holds resolved (receivers are free particles).
  Scene resolved = test.scene;
  {
    std::vector<Problem> problems;
    hold_edges(resolved, problems);
    throw_if_any(problems);
  }
  const Scene& base = resolved;
  std::size_t pulse_index = 0;
  const CosinePulse* pulse = find_pulse(base, &pulse_index);
  if (!pulse && !base.velocity_pulse)
    throw InputError(Problem{"/initial/displacement", "", "a wave test needs a pulse field or /boundary/velocity_pulse"});
  // No signal, no measurement: a zero pulse would give speeds read off round-off.
  if (pulse && !(pulse->amplitude != 0 && std::isfinite(pulse->amplitude)))
    throw InputError(Problem{std::string("/initial/displacement/") + std::to_string(pulse_index) + "/pulse/amplitude", format_number(pulse->amplitude), "a wave test needs a nonzero pulse"});
  if (!pulse && !(base.velocity_pulse->amplitude != 0))
    throw InputError(Problem{"/boundary/velocity_pulse/amplitude", "0", "a wave test needs a nonzero pulse"});
  const Box& box = base.sample.box;
  if (box.periodic_x || !box.periodic_y)
    throw InputError(Problem{"/sample", "", "a wave test needs a strip walled in x and periodic in y"});

  WavePlan plan;
  WaveResult& out = plan.result;
  const Axis component = pulse ? pulse->component : base.velocity_pulse->component;
  // The one System of the wave point: the predictions read its reference configuration, then
  // the run advances it.
  throw_if_any(material_problems(base.material, true));
  auto system = std::make_unique<System>(base.sample, base.material);
  out.prediction = predict(*system, base.sample, base.material.rho_p, component);
  const double c = out.prediction.c;
  // Spatial length of the pulse and where it starts: the field's, or a driven edge's c T.
  const double len = pulse ? pulse->wavelength : c * base.velocity_pulse->duration;
  const double x_start = pulse ? pulse->x_start : box.xlo;
  double rmax = 0;
  for (const double r : base.sample.r) rmax = std::max(rmax, r);
  const double x_right = box.xhi;
  const double x_lo = test.receivers.x_min.value_or(x_start + 0.5 * len);
  const double x_hi = test.receivers.x_max.value_or(x_right - 0.5 * len);
  if (!(x_hi > x_lo))
    throw InputError(Problem{"/wave", "", std::string("no room for receivers between x = ") + format_number(x_lo) + " and " + format_number(x_hi) + " m (x_min, x_max; the strip must exceed the wavelength)"});

  // Receiver pairs among the free particles.
  std::vector<double> cx, cy;
  std::vector<std::int32_t> cid;
  std::vector<std::uint8_t> fixed(base.sample.size(), 0);
  for (const auto f : base.sample.fixed) fixed[static_cast<std::size_t>(f)] = 1;
  for (std::size_t i = 0; i < base.sample.size(); ++i)
    if (!fixed[i] && base.sample.x[i] >= x_lo && base.sample.x[i] <= x_hi) {
      cx.push_back(base.sample.x[i]);
      cy.push_back(base.sample.y[i]);
      cid.push_back(static_cast<std::int32_t>(i));
    }
  PairSelectionOptions po;
  po.n_pairs = test.receivers.n_pairs;
  po.max_separation = x_hi - x_lo;
  po.min_separation = test.receivers.min_separation.value_or(0.25 * po.max_separation);
  po.y_min = box.ylo;
  po.height = box.ly();
  po.seed = test.receivers.seed;
  out.pairs = select_pairs(cx, cy, po);
  if (!out.pairs.valid) throw InputError(Problem{"/wave/receivers", "", out.pairs.reason});

  // Probes: the scene's own first (probes.csv keeps them), then the pair particles, then every
  // band's members; plan indices count from the first receiver probe.
  Scene scene = base;
  const std::size_t own = scene.probes.size();
  std::vector<std::int32_t> probes;
  auto probe_index = [&](std::int32_t particle) {
    const auto it = std::find(probes.begin(), probes.end(), particle);
    if (it != probes.end()) return own + static_cast<std::size_t>(it - probes.begin());
    probes.push_back(particle);
    return own + probes.size() - 1;
  };
  const double half = test.receivers.band_half_width_rmax * rmax;
  std::vector<std::size_t>& pair_probe = plan.pair_probe;                 // [2k], [2k+1]: a, b of pair k
  std::vector<std::vector<std::size_t>>& band_probes = plan.band_probes;  // same layout
  for (const ReceiverPair& rp : out.pairs.pairs)
    for (const std::size_t cand : {rp.a, rp.b}) {
      pair_probe.push_back(probe_index(cid[cand]));
      std::vector<std::size_t> members;
      std::vector<std::int32_t> ids;
      for (std::size_t i = 0; i < base.sample.size(); ++i)
        if (!fixed[i] && std::abs(base.sample.x[i] - cx[cand]) <= half) {
          members.push_back(probe_index(static_cast<std::int32_t>(i)));
          ids.push_back(static_cast<std::int32_t>(i));
        }
      band_probes.push_back(members);
      out.bands.push_back(ids);
    }
  // Region predictions: per pair, and the interior density over the receivers' range.
  for (const ReceiverPair& rp : out.pairs.pairs)
    out.prediction.pairs.push_back(
        predict_region(base.sample, base.material, out.prediction.strip, component, rp.x_a,
                       rp.x_b, half));
  out.prediction.interior_density = slab_density(base.sample, base.material.rho_p, x_lo, x_hi);
  // Strip-fit bands at regular x over the receivers' range.
  std::vector<std::vector<std::size_t>>& fit_probes = plan.fit_probes;
  const std::size_t n_fit = test.receivers.strip_fit_bands;
  for (std::size_t k = 0; k < n_fit && n_fit >= 2; ++k) {
    const double xk = x_lo + (x_hi - x_lo) * static_cast<double>(k) / static_cast<double>(n_fit - 1);
    std::vector<std::size_t> members;
    std::vector<std::int32_t> ids;
    for (std::size_t i = 0; i < base.sample.size(); ++i)
      if (!fixed[i] && std::abs(base.sample.x[i] - xk) <= half) {
        members.push_back(probe_index(static_cast<std::int32_t>(i)));
        ids.push_back(static_cast<std::int32_t>(i));
      }
    if (members.empty()) continue;
    fit_probes.push_back(members);
    out.strip_fit_x.push_back(mean_x(base.sample, ids));
  }
  for (const auto p : probes) scene.probes.push_back(Probe{p, {}});
  scene.probe_every = 0;  // every step, unless the receivers' histories would exceed their budget

  // Duration: the pulse's tail past the farthest receiver at 1/1.3 of the predicted speed,
  // unless the scene says otherwise.
  double x_far = 0;
  for (const ReceiverPair& rp : out.pairs.pairs) x_far = std::max(x_far, rp.x_b);
  for (const double xk : out.strip_fit_x) x_far = std::max(x_far, xk);
  if (!scene.duration && !scene.steps) scene.duration = 1.3 * (x_far - x_start + len) / c;
  out.duration = scene.duration ? *scene.duration : 0;

  const bool given = scene.duration || scene.steps;
  PreparedScene prepared = prepare_scene(std::move(scene), std::move(system));
  // A run given by the scene must last at least until the pulse's peak (at x_start, moving at
  // the predicted speed) reaches the farthest receiver, or that receiver measures no arrival.
  const double needed = (x_far - x_start) / c;
  if (given && static_cast<double>(prepared.steps) * prepared.dt < needed)
    throw InputError(Problem{std::string(prepared.scene.duration ? "/time/duration" : "/time/steps"), "", std::string("the run lasts ") + format_number(static_cast<double>(prepared.steps) * prepared.dt) + " s, too short for the receivers: the pulse's peak reaches the farthest one after " + format_number(needed) + " s at the predicted speed " + format_number(c) + " m/s"});
  // The receivers must resolve the pulse in time: a cadence coarser than a step (only when their
  // histories would exceed kAutoHistoryBytes: long runs with many receivers) must leave at
  // least kMinSamplesPerPulse samples per pulse length.
  const double steps_per_pulse = len / c / prepared.dt;
  const auto k_max = std::max<std::int64_t>(1, static_cast<std::int64_t>(steps_per_pulse / kMinSamplesPerPulse));
  if (prepared.scene.probe_every > k_max)
    throw InputError(Problem{"/wave", "", "the receivers' histories fit their budget (" + format_number(kAutoHistoryBytes) + " bytes) only when sampled every " + std::to_string(prepared.scene.probe_every) + " steps, " + format_number(steps_per_pulse / static_cast<double>(prepared.scene.probe_every)) + " samples per pulse, below " + format_number(kMinSamplesPerPulse) + ": fewer receivers (pairs, strip_fit_bands, band_half_width_rmax) or a shorter run"});
  // The signal that carries the bump: the displacement for a displacement pulse, the velocity
  // for a velocity pulse (whose displacement is a step).
  plan.quantity = (component == Axis::y ? 1 : 0) + (pulse ? 0 : 2);  // uy/ux or vy/vx
  plan.prepared = std::move(prepared);
  return plan;
}

WaveResult measure_wave(const WaveTest& test, const WavePlan& plan, SceneResult run) {
  const Scene& base = test.scene;
  WaveResult out = plan.result;
  const Axis component = out.prediction.component;
  const double c = out.prediction.c;
  const double half = test.receivers.band_half_width_rmax * max_radius(base.sample);
  const auto& pair_probe = plan.pair_probe;
  const auto& band_probes = plan.band_probes;
  const auto& fit_probes = plan.fit_probes;
  out.run = std::move(run);
  if (out.run.probes.particles != plan.prepared.probe_particles)
    throw std::logic_error("measure_wave: the history's particles are not the plan's probes");
  if (!out.duration) out.duration = static_cast<double>(out.run.steps) * out.run.dt;

  // Estimates.
  const std::size_t q = plan.quantity;
  const ProbeHistory& h = out.run.probes;
  for (const bool bands : {false, true}) {
    std::vector<PairSignals> signals;
    for (std::size_t k = 0; k < out.pairs.pairs.size(); ++k) {
      const ReceiverPair& rp = out.pairs.pairs[k];
      auto series = [&](std::size_t end) {
        return bands ? band_average(h, band_probes[2 * k + end], q)
                     : probe_series(h, pair_probe[2 * k + end], q);
      };
      // Band receivers at their members' centroid, particles at their own x.
      const double xa = bands ? mean_x(base.sample, out.bands[2 * k]) : rp.x_a;
      const double xb = bands ? mean_x(base.sample, out.bands[2 * k + 1]) : rp.x_b;
      signals.push_back(
          PairSignals{make_signal(h.time, series(0)), make_signal(h.time, series(1)), xa, xb});
    }
    for (const Estimator e :
         {Estimator::kPeakToPeak, Estimator::kCrossCorrelation, Estimator::kFirstArrival}) {
      WaveEstimate we;
      we.estimator = e;
      we.bands = bands;
      we.velocity = average_velocity(e, signals, test.receivers.estimator);
      we.error_whole = we.velocity.valid ? we.velocity.mean / c - 1 : NAN;
      double local = 0;
      std::size_t n_local = 0;
      for (std::size_t k = 0; k < we.velocity.pairs.size(); ++k)
        if (we.velocity.pairs[k].valid && k < out.prediction.pairs.size()) {
          local += we.velocity.pairs[k].c / out.prediction.pairs[k].c - 1;
          ++n_local;
        }
      we.error = n_local ? local / static_cast<double>(n_local) : we.error_whole;
      we.error_kinematic =
          we.velocity.valid ? we.velocity.mean / out.prediction.c_kinematic - 1 : NAN;
      out.estimates.push_back(we);
    }
  }
  // Strip fits over the regular bands.
  if (out.strip_fit_x.size() >= 2) {
    std::vector<Signal> fit_signals;
    for (const auto& members : fit_probes) fit_signals.push_back(make_signal(h.time, band_average(h, members, q)));
    const RegionPrediction region =
        predict_region(base.sample, base.material, out.prediction.strip, component,
                       out.strip_fit_x.front(), out.strip_fit_x.back(), half);
    // Predicted arrivals band to band, regressed like the measured ones.
    std::vector<double> t_pred{0.0};
    for (std::size_t k = 0; k + 1 < out.strip_fit_x.size(); ++k) {
      const RegionPrediction seg =
          predict_region(base.sample, base.material, out.prediction.strip, component,
                         out.strip_fit_x[k], out.strip_fit_x[k + 1], half);
      t_pred.push_back(t_pred.back() + (out.strip_fit_x[k + 1] - out.strip_fit_x[k]) / seg.c);
    }
    double xb = 0, tb = 0;
    const double nf = static_cast<double>(t_pred.size());
    for (std::size_t k = 0; k < t_pred.size(); ++k) {
      xb += out.strip_fit_x[k] / nf;
      tb += t_pred[k] / nf;
    }
    double sxx = 0, sxt = 0;
    for (std::size_t k = 0; k < t_pred.size(); ++k) {
      sxx += (out.strip_fit_x[k] - xb) * (out.strip_fit_x[k] - xb);
      sxt += (out.strip_fit_x[k] - xb) * (t_pred[k] - tb);
    }
    const double c_local = sxx / sxt;
    for (const Estimator e : kEstimators) {
      WaveStripFit f;
      f.fit = strip_fit(e, fit_signals, out.strip_fit_x, test.receivers.estimator);
      f.region = region;
      f.c_local = c_local;
      f.error = f.fit.valid ? f.fit.c / c_local - 1 : NAN;
      f.error_whole = f.fit.valid ? f.fit.c / c - 1 : NAN;
      out.strip_fits.push_back(f);
    }
  }
  // A measurement without signal is an error, never a number.
  if (std::none_of(out.estimates.begin(), out.estimates.end(),
                   [](const WaveEstimate& e) { return e.velocity.valid; }) &&
      std::none_of(out.strip_fits.begin(), out.strip_fits.end(),
                   [](const WaveStripFit& f) { return f.fit.valid; }))
    throw NumericalError("the wave test measured no speed: " + out.estimates.front().velocity.reason);
  return out;
}

WaveResult run_wave(const WaveTest& test, SceneObserver* observer) {
  WavePlan plan = plan_wave(test);
  SceneResult run = run_scene(plan.prepared, observer);
  return measure_wave(test, plan, std::move(run));
}

}  // namespace ddem
