#include "calibrate/verify.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>

#include "study/runner.hpp"
#include "study/table.hpp"

namespace ddem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<PointRow> run_all(const std::vector<Point>& pts, unsigned jobs) {
  RunnerOptions o;
  o.jobs = jobs;
  return run_points_in_memory(pts, o);
}

double value(const std::vector<Column>& cols, const PointRow& r, const std::string& name) {
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (cols[c].name == name) return r.values[c];
  throw std::logic_error("verify: no column " + name);
}

StudySpec base_spec(const CalibrationTarget& t, const CalibrationResult& r, const PackingFamily& f) {
  StudySpec s;
  s.micro = r.answer.micro;
  s.kn = r.answer.kn;
  s.rho_p = r.rho_p;
  s.sample.rmin = f.rmin;
  s.sample.rmax = f.rmax;
  s.sample.bond_tolerance_rmin = f.bond_tolerance_rmin;
  s.sample.porosity = t.porosity;
  s.first_seed = t.verification.first_seed;
  // DDEM wave tests with the energy-conserving scheme: block_jacobi dissipates and reads the
  // first arrivals 5-6 % fast on 40-diameter pulses (measured); it does not change the statics.
  s.base.strain_scheme = StrainScheme::equilibrated;
  return s;
}

std::string pct(double v) {
  std::ostringstream o;
  o << std::showpos << std::fixed << std::setprecision(2) << 100 * v << " %";
  return o.str();
}

}  // namespace

PackingFamily packing_family(const Table& table) {
  PackingFamily f;
  for (const auto& [k, v] : table.family) {
    if (k == "rmin") f.rmin = std::stod(v);
    if (k == "rmax") f.rmax = std::stod(v);
    if (k == "bond_tolerance_rmin") f.bond_tolerance_rmin = std::stod(v);
    if (k == "n_particles") f.n_particles = std::stoul(v);
  }
  f.realisations = table.realisations;
  return f;
}

Verification verify(const CalibrationTarget& t, const CalibrationResult& r, const PackingFamily& f,
                    unsigned jobs, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const VerificationSettings& vs = t.verification;
  Verification v;
  const bool strain = t.plane == Plane::plane_strain;
  const std::string reading(to_string(t.plane));

  // Static homogenisation of fresh cells.
  {
    StudySpec s = base_spec(t, r, f);
    s.experiment = ExperimentKind::elastic;
    s.sample.kind = SampleTemplate::Kind::random_cell;
    s.sample.n_particles = vs.n_particles;
    s.realisations = vs.realisations;
    const auto pts = expand(s);
    const auto ts = std::chrono::steady_clock::now();
    const auto rows = run_all(pts, jobs);
    StaticCheck& c = v.static_check;
    c.realisations = rows.size();
    c.n_particles = vs.n_particles;
    const auto& cols = experiment_columns(ExperimentKind::elastic);
    std::vector<double> E, nu, cl, cs;
    for (const auto& row : rows) {
      if (!row.ok) {
        ++c.failed;
        c.failure = row.reason;
        continue;
      }
      E.push_back(s.kn * value(cols, row, "phi_E_" + reading));
      nu.push_back(value(cols, row, "phi_nu_" + reading));
      const double scale = std::sqrt(s.kn / r.rho);
      cl.push_back(scale * value(cols, row, "c_l_over_sqrt_kn_rho"));
      cs.push_back(scale * value(cols, row, "c_s_over_sqrt_kn_rho"));
    }
    auto mean = [](const std::vector<double>& x) {
      double m = 0;
      for (const double y : x) m += y;
      return x.empty() ? kNaN : m / static_cast<double>(x.size());
    };
    auto sd = [&](const std::vector<double>& x) {
      if (x.size() < 2) return kNaN;
      const double m = mean(x);
      double s2 = 0;
      for (const double y : x) s2 += (y - m) * (y - m);
      return std::sqrt(s2 / static_cast<double>(x.size() - 1));
    };
    c.E = mean(E);
    c.E_sd = sd(E);
    c.nu = mean(nu);
    c.nu_sd = sd(nu);
    c.c_l = mean(cl);
    c.c_s = mean(cs);
    c.E_error = t.E ? c.E / t.E->value - 1 : kNaN;
    c.nu_error = t.nu ? c.nu - t.nu->value : kNaN;
    c.pass = c.failed == 0 && (!t.E || std::abs(c.E_error) <= t.E->tolerance) &&
             (!t.nu || std::abs(c.nu_error) <= t.nu->tolerance);
    // Wave-speed targets are checked against the fresh cells' continuum speeds too.
    if (t.c_l && std::abs(c.c_l / t.c_l->value - 1) > t.c_l->tolerance) c.pass = false;
    if (t.c_s && std::abs(c.c_s / t.c_s->value - 1) > t.c_s->tolerance) c.pass = false;
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    if (!quiet)
      std::cerr << "verification: static, " << rows.size() << " fresh cells of " << vs.n_particles
                << " discs: " << std::fixed << std::setprecision(1) << c.seconds << " s\n";
  }

  // Wave tests on a fresh strip.
  if (vs.waves) {
    // Calibrated continuum speeds: C66 = E / (2 (1 + nu)), C11 from E, nu (design.md §1).
    const double E = strain ? r.predicted.E_plane_strain : r.predicted.E_plane_stress;
    const double nu = strain ? r.predicted.nu_plane_strain : r.predicted.nu_plane_stress;
    const double c66 = E / (2 * (1 + nu));
    const double c11 = strain ? E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) : E / (1 - nu * nu);
    for (const ExperimentKind kind : {ExperimentKind::shear_wave, ExperimentKind::longitudinal_wave}) {
      const bool shear = kind == ExperimentKind::shear_wave;
      StudySpec s = base_spec(t, r, f);
      s.experiment = kind;
      s.sample.kind = SampleTemplate::Kind::random_strip;
      s.sample.n_particles = 0;
      const double L = vs.wavelength_over_diameter * mean_diameter(f.rmin, f.rmax);
      s.wave.wavelength = L;
      s.wave.amplitude = 1e-3 * L;  // the seed's A / L
      s.sample.length = vs.length_over_wavelength * L;
      s.sample.height = vs.height_over_wavelength * L;
      const auto pts = expand(s);
      const auto ts = std::chrono::steady_clock::now();
      const auto rows = run_all(pts, jobs);
      WaveCheck w;
      w.kind = shear ? "shear" : "longitudinal";
      w.calibrated = std::sqrt((shear ? c66 : c11) / r.rho);
      const std::optional<TargetValue>& tc = shear ? t.c_s : t.c_l;
      w.target = tc ? tc->value : 0;
      w.tolerance = tc ? tc->tolerance : vs.wave_tolerance;
      const PointRow& row = rows.front();
      w.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
      if (!row.ok) {
        w.failure = row.reason;
        w.pass = false;
      } else {
        const auto& cols = experiment_columns(kind);
        const double bulk = r.rho;  // the strip's porosity is exact (fit adjusts its height)
        const double scale = std::sqrt(s.kn / bulk);
        // The strip fit of first arrivals over the strip's bands: the estimator that agrees with
        // the static prediction for the same bands to 0.1 % at kt/kn >= 0.2 (issue 11's checks;
        // pair estimators read the local heterogeneity of a small strip).
        const std::string tag = "strip_fit_" + std::string(to_string(Estimator::kFirstArrival));
        w.measured = scale * value(cols, row, "c_" + tag + "_over_sqrt_kn_rho");
        w.strip_prediction = scale * value(cols, row, "c_local_strip_fit_over_sqrt_kn_rho");
        w.particles = static_cast<std::size_t>(value(cols, row, "particles"));
        w.wavelength_over_diameter = value(cols, row, "wavelength_over_diameter");
        w.ok = std::isfinite(w.measured);
        w.error_calibrated = w.measured / w.calibrated - 1;
        w.error_strip = w.measured / w.strip_prediction - 1;
        w.error_target = tc ? w.measured / tc->value - 1 : kNaN;
        w.pass = w.ok && std::abs(tc ? w.error_target : w.error_calibrated) <= w.tolerance;
        if (!w.ok) w.failure = "no valid strip fit of the first arrivals";
      }
      if (!quiet)
        std::cerr << "verification: " << w.kind << " wave, strip of " << w.particles
                  << " discs: " << std::fixed << std::setprecision(1) << w.seconds << " s\n";
      v.waves.push_back(w);
    }
  }

  // The verdict.
  std::ostringstream o;
  const StaticCheck& c = v.static_check;
  v.pass = c.pass;
  for (const auto& w : v.waves) v.pass = v.pass && w.pass;
  o << (v.pass ? "PASS" : "FAIL") << ": static (" << c.realisations << " fresh cells of "
    << c.n_particles << " discs)";
  if (c.failed) o << " " << c.failed << " failed (" << c.failure << ")";
  if (t.E) o << " E " << pct(c.E_error) << " (tol " << 100 * t.E->tolerance << " %)";
  if (t.nu) {
    std::ostringstream n;
    n << std::showpos << std::fixed << std::setprecision(4) << c.nu_error;
    o << ", nu " << n.str() << " (tol " << t.nu->tolerance << ")";
  }
  if (t.c_l) o << ", c_l " << pct(c.c_l / t.c_l->value - 1);
  if (t.c_s) o << ", c_s " << pct(c.c_s / t.c_s->value - 1);
  for (const auto& w : v.waves) {
    o << "; " << w.kind << " wave ";
    if (!w.ok)
      o << "failed (" << w.failure << ")";
    else
      o << pct(w.target > 0 ? w.error_target : w.error_calibrated) << " vs "
        << (w.target > 0 ? "target" : "calibrated continuum") << " (tol " << 100 * w.tolerance
        << " %; " << pct(w.error_strip) << " vs the strip's own statics)";
  }
  v.verdict = o.str();
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

}  // namespace ddem
