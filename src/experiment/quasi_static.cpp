#include "experiment/quasi_static.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "experiment/scene.hpp"
#include "measure/stress.hpp"
#include "solve/stepper.hpp"
#include "solve/system.hpp"

namespace ddem {
namespace {

using Clock = std::chrono::steady_clock;

// Steps between equilibrium checks (each costs one pass over the bonds).
constexpr std::int64_t kCheckEvery = 20;
// Periodic cell: |sigma_lateral| <= kLateralRel |sigma_axial| at an equilibrium point. nu2 is
// then off by about kLateralRel (sigma_axial / C_ll) / eps_axial ~ 1e-4, far below the 0.01
// the static and quasi-static paths must agree to.
constexpr double kLateralRel = 1e-4;

void check_options(const QuasiStaticOptions& o, std::vector<Problem>& problems) {
  auto rule = [&](bool ok, const char* name, const std::string& value, const char* what) {
    if (!ok) problems.push_back({std::string("options/") + name, value, what});
  };
  rule(o.axis == 0 || o.axis == 1, "axis", std::to_string(o.axis), "must be 0 (x) or 1 (y)");
  rule(o.strain > 0 && o.strain < 0.1, "strain", format_number(o.strain), "must be in (0, 0.1)");
  rule(o.increments >= 1, "increments", std::to_string(o.increments), "must be >= 1");
  rule(o.local_damping > 0 && o.local_damping < 1, "local_damping", format_number(o.local_damping),
       "must be in (0, 1)");
  rule(o.safety > 0 && o.safety <= 1, "safety", format_number(o.safety), "must be in (0, 1]");
  rule(o.ramp_crossings > 0, "ramp_crossings", format_number(o.ramp_crossings), "must be > 0");
  rule(o.tolerance > 0 && o.tolerance < 1, "tolerance", format_number(o.tolerance), "must be in (0, 1)");
  rule(o.max_steps > 0, "max_steps", std::to_string(o.max_steps), "must be > 0");
  rule(o.servo_gain > 0 && o.servo_gain <= 1, "servo_gain", format_number(o.servo_gain), "must be in (0, 1]");
  rule(o.servo_every >= 1, "servo_every", std::to_string(o.servo_every), "must be >= 1");
  rule(o.side_fraction > 0 && o.side_fraction <= 1, "side_fraction", format_number(o.side_fraction),
       "must be in (0, 1]");
}

// Mean |unbalanced force| of the free particles (moments as forces at the rim, M / r) over the
// mean |bond force|: Itasca's "mean force ratio", dimensionless and independent of scale.
double force_ratio(const System& s) {
  double unbalanced = 0;
  std::size_t n_free = 0;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (s.inv_mass[i] == 0) continue;
    ++n_free;
    unbalanced += std::hypot(s.fx(i), s.fy(i));
    if (s.has_rotation()) unbalanced += std::abs(s.torque[i]) / s.r[i];
  }
  double bond = 0;
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const BondResponse f = s.evaluate_bond(b);
    bond += std::hypot(f.fx, f.fy);
  }
  if (n_free == 0 || bond == 0) return 0;
  return (unbalanced / static_cast<double>(n_free)) / (bond / static_cast<double>(s.n_bonds()));
}

bool finite_state(const System& s) {
  for (std::size_t i = 0; i < s.n_particles(); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.fx(i)) ||
        !std::isfinite(s.fy(i)))
      return false;
  return true;
}

// Least-squares slope of y(x) with intercept.
double slope(const std::vector<double>& x, const std::vector<double>& y, double* intercept) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    mx += x[k] / n;
    my += y[k] / n;
  }
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxy += (x[k] - mx) * (y[k] - my);
    sxx += (x[k] - mx) * (x[k] - mx);
  }
  const double b = sxx > 0 ? sxy / sxx : 0;
  if (intercept) *intercept = my - b * mx;
  return b;
}

void fit(QuasiStaticResult& r) {
  std::vector<double> ea, el, sa;
  for (const auto& p : r.points) {
    ea.push_back(p.axial_strain);
    el.push_back(p.lateral_strain);
    sa.push_back(p.axial_stress);
  }
  double a0 = 0;
  r.e2d = slope(ea, sa, &a0);
  r.nu2d = -slope(ea, el, nullptr);
  double dev = 0, scale = 0;
  for (std::size_t k = 0; k < ea.size(); ++k) {
    dev = std::max(dev, std::abs(sa[k] - (a0 + r.e2d * ea[k])));
    scale = std::max(scale, std::abs(sa[k]));
  }
  r.fit_residual = scale > 0 ? dev / scale : 0;
  r.moduli = plane_readings(r.e2d, r.nu2d);
}

// Drives one simulation: time step, stepper and the step budget.
struct Run {
  System& s;
  const QuasiStaticOptions& o;
  std::unique_ptr<Stepper> stepper;
  std::int64_t ramp_steps = 1;
  std::int64_t budget = 0;

  void step() {
    stepper->advance(1);
    if (++budget > o.max_steps) {
      std::ostringstream m;
      m << "quasi-static test: no equilibrium within max_steps = " << o.max_steps
        << " steps (mean force ratio " << force_ratio(s) << ", tolerance " << o.tolerance << ")";
      throw NumericalError(m.str());
    }
  }
  void check_finite() const {
    if (!finite_state(s)) throw NumericalError("quasi-static test: the state stopped being finite");
  }
};

// Cundall's local damping f - alpha |f| sign(v) scales the force by up to (1 + alpha), i.e.
// the stiffness the leapfrog sees, so the stable step shrinks by sqrt(1 + alpha): at alpha = 0.7
// a run at 0.8 of the undamped dt_cr blows up (0.8 sqrt(1.7) = 1.04 > 1; seen in this test's
// development). critical_time_step includes that factor when told the damping.
CriticalStep damped_critical_step(const System& s, const Material& material, const QuasiStaticOptions& o) {
  CriticalStepOptions co = o.critical_step;
  co.local_damping = o.local_damping;
  const CriticalStep critical = critical_time_step(s, co);
  require_stable_step(critical, material);
  return critical;
}

double wave_crossing_steps(double length, const Material& m, double dt) {
  return length / std::sqrt(m.kn / m.rho_p) / dt;
}

}  // namespace

QuasiStaticResult quasi_static_periodic(const Sample& sample, const Material& material,
                                        const QuasiStaticOptions& o) {
  const auto t0 = Clock::now();
  std::vector<Problem> problems;
  check_options(o, problems);
  for (Problem& p : material_problems(material, true)) problems.push_back(std::move(p));
  if (!(sample.box.periodic_x && sample.box.periodic_y))
    problems.push_back({"sample", "", "must be periodic in x and y (quasi-static periodic cell)"});
  throw_if_any(problems);

  Sample free_sample = sample;
  free_sample.fixed.clear();  // the periodic cell has no held particles
  System s(free_sample, material);
  QuasiStaticResult r;
  r.critical = damped_critical_step(s, material, o);
  r.dt = scaled_step(o.safety, r.critical.dt_cr, "options/safety");

  // The lateral servo's stiffness scale: the kinematic estimate bounds C_ll from above, so a
  // gain <= 1 never overshoots the static correction. It is the rigid-particle (dem) estimate
  // also for ddem: the servo acts every step, before the centres can follow, and the stress
  // that answers a cell move then is set by the bonds (the massless particle strains relax it
  // only partly); the much softer ddem estimate made the loop diverge (kn/Ep = 5, gain 0.5).
  Material rigid = material;
  rigid.model = Model::dem;
  const ElasticModuli voigt = kinematic_estimate(sample, rigid);
  const int ax = o.axis, lat = 1 - o.axis;
  const double c_lat = lat == 0 ? voigt.c11 : voigt.c22;

  // The cell gradient the stepper reads at every step (cell_motion ignores the time: this
  // function sets the gradient between steps).
  auto cell = std::make_shared<CellGradient>();
  StepperOptions so;
  so.dt = r.dt;
  so.local_damping = o.local_damping;
  so.cell_motion = [cell](double) { return *cell; };
  Run run{s, o, make_stepper(s, so)};
  r.kernel = run.stepper->kernel();
  const double length = ax == 0 ? sample.box.lx() : sample.box.ly();
  run.ramp_steps = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(o.ramp_crossings * wave_crossing_steps(length, material, r.dt))));

  auto axial = [&](CellGradient& g) -> double& { return ax == 0 ? g.xx : g.yy; };
  auto lateral = [&](CellGradient& g) -> double& { return lat == 0 ? g.xx : g.yy; };
  auto component = [](const Stress2& st, int k) { return k == 0 ? st.xx : st.yy; };
  auto servo = [&]() {
    if (run.budget % o.servo_every) return;
    const Stress2 st = average_stress(s);
    lateral(*cell) -= o.servo_gain * component(st, lat) / c_lat;
  };

  r.points.push_back(QuasiStaticPoint{});
  for (int inc = 1; inc <= o.increments; ++inc) {
    const double e0 = axial(*cell), e1 = -o.strain * inc / o.increments;
    for (std::int64_t k = 1; k <= run.ramp_steps; ++k) {
      axial(*cell) = e0 + (e1 - e0) * static_cast<double>(k) / static_cast<double>(run.ramp_steps);
      run.step();
      servo();
    }
    run.check_finite();
    for (;;) {
      run.step();
      servo();
      if (run.budget % kCheckEvery) continue;
      run.check_finite();
      const Stress2 st = average_stress(s);
      const double sa = component(st, ax), sl = component(st, lat);
      if (force_ratio(s) <= o.tolerance && std::abs(sl) <= kLateralRel * std::abs(sa)) {
        r.points.push_back(QuasiStaticPoint{axial(*cell), lateral(*cell), sa, sl, s.step});
        break;
      }
    }
  }
  r.steps = s.step;
  fit(r);
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

QuasiStaticResult quasi_static_platens(const Sample& sample, const Material& material,
                                       const QuasiStaticOptions& o) {
  const auto t0 = Clock::now();
  std::vector<Problem> problems;
  check_options(o, problems);
  for (Problem& p : material_problems(material, true)) problems.push_back(std::move(p));
  if (sample.box.periodic_x || sample.box.periodic_y)
    problems.push_back({"sample", "", "must be walled in x and y (quasi-static platens)"});
  if (o.axis != 1) problems.push_back({"axis", std::to_string(o.axis), "the loading axis of platens is y (axis = 1)"});
  if (sample.size() == 0) problems.push_back({"sample", "", "has no particles"});
  throw_if_any(problems);

  double width = o.layer_width;
  if (!(width > 0)) width = 1.5 * *std::max_element(sample.r.begin(), sample.r.end());
  const double ymin = *std::min_element(sample.y.begin(), sample.y.end());
  const double ymax = *std::max_element(sample.y.begin(), sample.y.end());
  const double xmin = *std::min_element(sample.x.begin(), sample.x.end());
  const double xmax = *std::max_element(sample.x.begin(), sample.x.end());
  std::vector<std::int32_t> bottom, top, left, right;
  const double ymid = 0.5 * (ymin + ymax), half = 0.5 * o.side_fraction * (ymax - ymin);
  for (std::size_t p = 0; p < sample.size(); ++p) {
    const auto id = static_cast<std::int32_t>(p);
    if (sample.y[p] < ymin + width) {
      bottom.push_back(id);
    } else if (sample.y[p] > ymax - width) {
      top.push_back(id);
    } else if (std::abs(sample.y[p] - ymid) <= half) {
      if (sample.x[p] < xmin + width) left.push_back(id);
      if (sample.x[p] > xmax - width) right.push_back(id);
    }
  }
  if (bottom.empty() || top.empty() || left.empty() || right.empty() || ymax - ymin <= 2 * width)
    throw InputError(Problem{"layer_width", format_number(width) + " m", "leaves no separate platen and edge layers in this sample"});

  Sample held = sample;
  held.fixed = bottom;
  held.fixed.insert(held.fixed.end(), top.begin(), top.end());
  std::sort(held.fixed.begin(), held.fixed.end());
  System s(held, material);
  QuasiStaticResult r;
  r.critical = damped_critical_step(s, material, o);
  r.dt = scaled_step(o.safety, r.critical.dt_cr, "options/safety");
  StepperOptions so;
  so.dt = r.dt;
  so.local_damping = o.local_damping;
  Run run{s, o, make_stepper(s, so)};
  r.kernel = run.stepper->kernel();
  run.ramp_steps = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(
             std::ceil(o.ramp_crossings * wave_crossing_steps(sample.box.ly(), material, r.dt))));

  auto mean = [&](const std::vector<std::int32_t>& set, const std::vector<double>& v) {
    double sum = 0;
    for (const auto p : set) sum += v[static_cast<std::size_t>(p)];
    return sum / static_cast<double>(set.size());
  };
  const double h0 = mean(top, s.y0) - mean(bottom, s.y0);
  const double w0 = mean(right, s.x0) - mean(left, s.x0);
  const double scale = 1.0 / (sample.box.lx() * material.thickness);
  auto point = [&]() {
    QuasiStaticPoint q;
    q.axial_strain = (mean(top, s.y) - mean(bottom, s.y)) / h0 - 1;
    const double ul = mean(left, s.x) - mean(left, s.x0), ur = mean(right, s.x) - mean(right, s.x0);
    q.lateral_strain = (ur - ul) / w0;
    double ftop = 0, fbot = 0;
    for (const auto p : top) ftop += s.fy(static_cast<std::size_t>(p));
    for (const auto p : bottom) fbot += s.fy(static_cast<std::size_t>(p));
    q.axial_stress = 0.5 * (fbot - ftop) * scale;
    q.lateral_stress = average_stress(s).xx;
    q.step = s.step;
    return q;
  };

  r.points.push_back(point());
  double e_now = 0;
  for (int inc = 1; inc <= o.increments; ++inc) {
    const double e1 = -o.strain * inc / o.increments;
    // The top platen moves at constant speed for the ramp: fixed particles keep their velocity.
    const double v = (e1 - e_now) * h0 / (static_cast<double>(run.ramp_steps) * r.dt);
    for (const auto p : top) s.vy[static_cast<std::size_t>(p)] = v;
    for (std::int64_t k = 0; k < run.ramp_steps; ++k) run.step();
    for (const auto p : top) s.vy[static_cast<std::size_t>(p)] = 0;
    e_now = e1;
    run.check_finite();
    for (;;) {
      run.step();
      if (run.budget % kCheckEvery) continue;
      run.check_finite();
      if (force_ratio(s) <= o.tolerance) break;
    }
    r.points.push_back(point());
  }
  r.steps = s.step;
  fit(r);
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace ddem
