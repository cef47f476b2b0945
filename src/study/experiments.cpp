#include "study/experiments.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "experiment/elastic_constants.hpp"

namespace ddem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The readings columns; with `bulk` and `shear` columns named, each is derived from them.
std::vector<Column> readings_columns(const std::string& prefix, const std::string& what,
                                     const std::string& bulk = "", const std::string& shear = "") {
  auto of = [&](double (*f)(double, double)) {
    return bulk.empty() ? Derivation{} : Derivation{bulk, shear, f};
  };
  return {{prefix + "phi_E_plane_strain", "E / kn, plane-strain reading" + what, Quantity::modulus,
           of([](double k, double mu) { return isotropic_readings(k, mu).plane_strain.E; })},
          {prefix + "phi_nu_plane_strain", "nu, plane-strain reading" + what, Quantity::other,
           of([](double k, double mu) { return isotropic_readings(k, mu).plane_strain.nu; })},
          {prefix + "phi_E_plane_stress", "E / kn, plane-stress reading" + what, Quantity::modulus,
           of([](double k, double mu) { return isotropic_readings(k, mu).plane_stress.E; })},
          {prefix + "phi_nu_plane_stress", "nu, plane-stress reading" + what, Quantity::other,
           of([](double k, double mu) { return isotropic_readings(k, mu).plane_stress.nu; })}};
}

void append(std::vector<Column>& to, const std::vector<Column>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

const std::vector<Column> kSampleColumns = {
    {"porosity", "1 - sum(pi r^2) / box area of the built sample"},
    {"Z", "mean coordination number 2 bonds / particles"},
    {"particles", "particles of the built sample"}};

std::vector<Column> make_elastic_columns() {
  std::vector<Column> c = {
      {"C11_over_kn", "homogenised stiffness (Voigt, engineering shear) over kn", Quantity::modulus},
      {"C22_over_kn", "", Quantity::modulus},
      {"C12_over_kn", ""},
      {"C66_over_kn", "", Quantity::modulus},
      {"C16_over_kn", ""},
      {"C26_over_kn", ""},
      {"K_over_kn", "2D bulk modulus of the isotropic projection over kn", Quantity::modulus},
      {"mu_over_kn", "shear modulus of the isotropic projection over kn", Quantity::modulus},
      {"anisotropy", "||C - C_iso|| / ||C|| (Mandel, Frobenius)"}};
  append(c, readings_columns("", " (isotropic projection)", "K_over_kn", "mu_over_kn"));
  append(c, readings_columns("kinematic_", " of the kinematic (uniform-strain) upper bound"));
  append(c, {{"c_s_over_sqrt_kn_rho", "continuum shear-wave speed sqrt(mu / rho) over sqrt(kn / rho)",
              Quantity::speed,
              {"K_over_kn", "mu_over_kn", [](double, double mu) { return std::sqrt(mu); }}},
             {"c_l_over_sqrt_kn_rho",
              "continuum longitudinal speed sqrt((K + mu) / rho) over sqrt(kn / rho)", Quantity::speed,
              {"K_over_kn", "mu_over_kn", [](double k, double mu) { return std::sqrt(k + mu); }}}});
  append(c, kSampleColumns);
  append(c, {{"Z_active", "Z of the load-bearing network"},
             {"removed_particles", "dangling and isolated particles removed (zero-energy modes)"},
             {"mechanisms", "load-free mechanisms deflated (floppy modes of the network)"}});
  return c;
}

std::vector<Column> make_strip_columns() {
  std::vector<Column> c = {{"C11_over_kn", "strip's uniaxial-strain modulus over kn", Quantity::modulus},
                           {"C66_over_kn", "strip's shear modulus over kn", Quantity::modulus},
                           {"C12_over_kn", ""}};
  append(c, readings_columns("", " (isotropic, from C11 and C66)"));
  append(c, {{"c_s_over_sqrt_kn_rho", "sqrt(C66 / rho) over sqrt(kn / rho)", Quantity::speed},
             {"c_l_over_sqrt_kn_rho", "sqrt(C11 / rho) over sqrt(kn / rho)", Quantity::speed}});
  append(c, kSampleColumns);
  return c;
}

std::vector<Column> make_quasi_static_columns() {
  std::vector<Column> c = readings_columns("", " (quasi-static, directional uniaxial stress)");
  append(c, readings_columns("static_", " (static path, same sample and direction)"));
  append(c, {{"error_E_plane_strain", "quasi-static E / static E - 1 (plane strain)"},
             {"error_nu_plane_strain", "quasi-static nu - static nu (plane strain)"},
             {"fit_residual", "largest deviation from the fitted stress-strain line, relative"},
             {"steps", "explicit steps run"},
             {"static_seconds", "wall time of the static path on the same sample"}});
  append(c, kSampleColumns);
  return c;
}

std::vector<Column> make_wave_columns() {
  std::vector<Column> c = {
      {"c_predicted_over_sqrt_kn_rho", "continuum prediction of the strip's static moduli", Quantity::speed},
      {"c_kinematic_over_sqrt_kn_rho", "from the kinematic (uniform-strain) estimate", Quantity::speed}};
  for (const bool bands : {false, true})
    for (const Estimator e : kEstimators) {
      const std::string tag = std::string(to_string(e)) + (bands ? "_bands" : "_particles");
      c.push_back({"c_" + tag + "_over_sqrt_kn_rho", "measured speed over sqrt(kn / rho)", Quantity::speed});
      c.push_back({"error_" + tag, "measured / predicted - 1"});
      c.push_back({"sd_" + tag + "_over_sqrt_kn_rho", "standard deviation over the pairs"});
    }
  c.push_back({"c_local_strip_fit_over_sqrt_kn_rho",
               "static prediction for the strip fit's bands (region predictions, regressed alike)",
               Quantity::speed});
  for (const Estimator e : kEstimators) {
    const std::string tag = "strip_fit_" + std::string(to_string(e));
    c.push_back({"c_" + tag + "_over_sqrt_kn_rho", "arrival time regressed on band position", Quantity::speed});
    c.push_back({"error_" + tag, "strip fit / its local static prediction - 1"});
    c.push_back({"se_" + tag + "_over_sqrt_kn_rho", "standard error of the fitted speed"});
  }
  append(c, {{"wavelength_over_diameter", "pulse wavelength / mean disc diameter"},
             {"steps", "explicit steps run"},
             {"dt_over_dt_cr", "time step / critical step"}});
  append(c, kSampleColumns);
  return c;
}

std::vector<Column> make_stability_columns() {
  return {{"largest_stable_kn_over_ep", "largest kn/Ep with a bounded strain perturbation"},
          {"capped", "1: stable up to the search's upper end"},
          {"predicted_kn_over_ep", "lagged scheme's closed form; inf for the others"},
          {"measured_over_predicted", ""},
          {"runs", "stability runs of the bisection"}};
}

std::vector<Column> make_step_limit_columns() {
  std::vector<Column> c = {
      {"dt_cr", "critical time step ddem reports for the sample (s)"},
      {"measured_over_reported", "largest stable dt / dt_cr, measured to 0.1 % (>= 1: dt_cr is safe)"},
      {"capped", "1: stable up to the search's upper end (2 dt_cr)"},
      {"unstable_below", "1: unstable already at 0.25 dt_cr (e.g. the lagged scheme)"},
      {"stable_at_default", "1: a run at the default safety 0.8 stays bounded"},
      {"stable_just_below", "1: a run at 0.999 dt_cr stays bounded (dt_cr is not above the limit)"},
      {"runs", "stability runs of the bisection"}};
  append(c, {{"porosity", "1 - sum(pi r^2) / box area of the built sample"},
             {"Z", "mean coordination number 2 bonds / particles"},
             {"particles", "particles of the built sample"}});
  return c;
}

std::vector<double> readings_values(const PlaneReadings& r, double kn) {
  return {r.plane_strain.E / kn, r.plane_strain.nu, r.plane_stress.E / kn, r.plane_stress.nu};
}

void push(std::vector<double>& v, const std::vector<double>& more) {
  v.insert(v.end(), more.begin(), more.end());
}

std::vector<double> sample_values(const Sample& s) {
  const SampleStats st = compute_stats(s);
  return {st.porosity, st.mean_coordination, static_cast<double>(st.n_particles)};
}

std::vector<double> elastic_values(const Point& p, const Sample& s) {
  const double kn = p.material.kn;
  const ElasticConstants ec = elastic_constants(s, p.material);
  const ElasticModuli& h = ec.homogenised;
  std::vector<double> v = {h.c11 / kn, h.c22 / kn, h.c12 / kn, h.c66 / kn, h.c16 / kn,
                           h.c26 / kn, h.bulk / kn, h.shear / kn, h.anisotropy};
  push(v, readings_values(h.isotropic, kn));
  push(v, readings_values(ec.kinematic.isotropic, kn));
  push(v, {std::sqrt(h.shear / kn), std::sqrt((h.bulk + h.shear) / kn)});
  push(v, sample_values(s));
  push(v, {ec.mean_coordination_active,
           static_cast<double>(ec.modes.dangling_particles.size() +
                               ec.modes.isolated_particles.size()),
           static_cast<double>(ec.modes.mechanisms)});
  return v;
}

std::vector<double> strip_values(const Point& p, const Sample& s) {
  const double kn = p.material.kn;
  const StripModuli sm = strip_moduli(s, p.material);
  std::vector<double> v = {sm.c11 / kn, sm.c66 / kn, sm.c12 / kn};
  push(v, readings_values(sm.isotropic, kn));
  push(v, {std::sqrt(sm.c66 / kn), std::sqrt(sm.c11 / kn)});
  push(v, sample_values(s));
  return v;
}

std::vector<double> quasi_static_values(const Point& p, const Sample& s) {
  const double kn = p.material.kn;
  const QuasiStaticResult q = quasi_static_periodic(s, p.material, p.quasi_static);
  const ElasticConstants ec = elastic_constants(s, p.material);
  const PlaneReadings st = uniaxial_stress_moduli(ec.homogenised, p.quasi_static.axis);
  std::vector<double> v = readings_values(q.moduli, kn);
  push(v, readings_values(st, kn));
  push(v, {q.moduli.plane_strain.E / st.plane_strain.E - 1,
           q.moduli.plane_strain.nu - st.plane_strain.nu, q.fit_residual,
           static_cast<double>(q.steps), ec.wall_seconds});
  push(v, sample_values(s));
  return v;
}

std::vector<double> wave_values(const Point& p, const Sample& s) {
  WaveTest t = p.wave;
  t.scene.sample = s;
  for (Field& f : t.scene.initial_displacement)
    if (auto* pulse = std::get_if<CosinePulse>(&f)) pulse->x_start = s.box.xlo;
  const WaveResult w = run_wave(t);
  const double scale = std::sqrt(p.material.kn / w.prediction.bulk_density);
  std::vector<double> v = {w.prediction.c / scale, w.prediction.c_kinematic / scale};
  for (const bool bands : {false, true})
    for (const Estimator e : kEstimators) {
      const WaveEstimate* found = nullptr;
      for (const WaveEstimate& we : w.estimates)
        if (we.estimator == e && we.bands == bands) found = &we;
      if (found && found->velocity.valid)
        push(v, {found->velocity.mean / scale, found->error, found->velocity.stddev / scale});
      else
        push(v, {kNaN, kNaN, kNaN});
    }
  push(v, {w.strip_fits.empty() ? kNaN : w.strip_fits.front().c_local / scale});
  for (const Estimator e : kEstimators) {
    const WaveStripFit* found = nullptr;
    for (const WaveStripFit& f : w.strip_fits)
      if (f.fit.estimator == e) found = &f;
    if (found && found->fit.valid)
      push(v, {found->fit.c / scale, found->error, found->fit.c_stderr / scale});
    else
      push(v, {kNaN, kNaN, kNaN});
  }
  const auto& pulse = std::get<CosinePulse>(t.scene.initial_displacement.front());
  double rmin = INFINITY, rmax = 0;
  for (const double r : s.r) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  push(v, {pulse.wavelength / mean_diameter(rmin, rmax), static_cast<double>(w.run.steps),
           w.run.dt / w.run.critical.dt_cr});
  push(v, sample_values(s));
  return v;
}

std::vector<double> step_limit_values(const Point& p, const Sample& s) {
  const StepLimit l = measure_step_limit(s, p.material);
  std::vector<double> v = {l.dt_cr, l.measured_over_reported, l.capped ? 1.0 : 0.0,
                           l.unstable_below ? 1.0 : 0.0, l.stable_at_default ? 1.0 : 0.0,
                           l.stable_just_below ? 1.0 : 0.0, static_cast<double>(l.runs)};
  push(v, sample_values(s));
  return v;
}

std::vector<double> stability_values(const Point& p) {
  StrainStabilityCase c;
  c.scheme = p.strain_scheme;
  c.kt_over_kn = p.micro.kt_over_kn;
  c.nu_p = p.micro.nu_p;
  c.plane = p.micro.plane;
  c.dt_factor = p.stability.dt_factor;
  c.steps = p.stability.steps;
  c.cells = p.stability.cells;
  const StabilityLimit lim =
      largest_stable_kn_over_ep(c, p.stability.kn_over_ep_lo, p.stability.kn_over_ep_hi);
  const double pred = c.scheme == StrainScheme::lagged
                          ? lagged_critical_kn_over_ep(c.kt_over_kn, c.nu_p, c.plane)
                          : std::numeric_limits<double>::infinity();
  return {lim.largest_stable, lim.capped ? 1.0 : 0.0, pred,
          std::isfinite(pred) ? lim.largest_stable / pred : kNaN, static_cast<double>(lim.runs)};
}

}  // namespace

const std::vector<Column>& experiment_columns(ExperimentKind kind) {
  static const std::vector<Column> elastic = make_elastic_columns(), strip = make_strip_columns(),
                                   qs = make_quasi_static_columns(), wave = make_wave_columns(),
                                   stability = make_stability_columns(),
                                   step_limit = make_step_limit_columns();
  switch (kind) {
    case ExperimentKind::elastic: return elastic;
    case ExperimentKind::strip: return strip;
    case ExperimentKind::quasi_static: return qs;
    case ExperimentKind::shear_wave:
    case ExperimentKind::longitudinal_wave: return wave;
    case ExperimentKind::strain_stability: return stability;
    case ExperimentKind::step_limit: return step_limit;
  }
  return elastic;
}

const Column* declared_column(ExperimentKind kind, const std::string& name) {
  for (const Column& c : experiment_columns(kind))
    if (c.name == name) return &c;
  return nullptr;
}

PointOutcome run_point(const Point& p, const Sample& sample) {
  const auto t0 = std::chrono::steady_clock::now();
  PointOutcome out;
  try {
    switch (p.experiment) {
      case ExperimentKind::elastic: out.values = elastic_values(p, sample); break;
      case ExperimentKind::strip: out.values = strip_values(p, sample); break;
      case ExperimentKind::quasi_static: out.values = quasi_static_values(p, sample); break;
      case ExperimentKind::shear_wave:
      case ExperimentKind::longitudinal_wave: out.values = wave_values(p, sample); break;
      case ExperimentKind::strain_stability: out.values = stability_values(p); break;
      case ExperimentKind::step_limit: out.values = step_limit_values(p, sample); break;
    }
    out.ok = true;
  } catch (const InputError& e) {
    out.reason = "rejected input: " + joined_lines(e);
  } catch (const NumericalError& e) {
    out.reason = std::string("numerical failure: ") + e.what();
  }
  if (out.ok && out.values.size() != experiment_columns(p.experiment).size())
    throw std::logic_error("run_point: value count does not match the columns");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace ddem
