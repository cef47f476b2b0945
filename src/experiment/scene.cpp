#include "experiment/scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/format.hpp"
#include "experiment/watchdog.hpp"

namespace ddem {
namespace {

CellGradient lerp(const CellGradient& a, const CellGradient& b, double w) {
  return {a.xx + w * (b.xx - a.xx), a.xy + w * (b.xy - a.xy), a.yx + w * (b.yx - a.yx),
          a.yy + w * (b.yy - a.yy)};
}

std::int32_t nearest_particle(const Sample& s, double px, double py) {
  std::int32_t best = 0;
  double best_d2 = INFINITY;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d2 = (s.x[i] - px) * (s.x[i] - px) + (s.y[i] - py) * (s.y[i] - py);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<std::int32_t>(i);
    }
  }
  return best;
}

// A prescribed cell motion under finite kinematics gets the initial fields' 50 % limit on every
// bond's strain, here the principal stretches of F = I + G (an inverted cell, det F <= 0, is
// beyond it). Small strain: linear at any amplitude.
void check_cell_motion_strain(const Scene& scene, std::vector<Problem>& problems) {
  if (scene.material.kinematics != Kinematics::finite) return;
  for (std::size_t k = 0; k < scene.cell_motion.gradients.size(); ++k) {
    const CellGradient& g = scene.cell_motion.gradients[k];
    const double a = 1 + g.xx, b = g.xy, c = g.yx, d = 1 + g.yy;
    const double sum = a * a + b * b + c * c + d * d, det = a * d - b * c;
    const double s_max = std::sqrt(0.5 * (sum + std::sqrt(std::max(0.0, sum * sum - 4 * det * det))));
    const double strain = det > 0 ? std::max(s_max - 1, 1 - det / s_max) : INFINITY;
    if (!(strain <= kInitialStrainLimit))
      problems.push_back({"/boundary/cell_motion/gradients/" + std::to_string(k),
                          "[" + format_number(g.xx) + ", " + format_number(g.xy) + ", " + format_number(g.yx) + ", " + format_number(g.yy) + "]",
                          det > 0 ? "strains the bonds by up to " + format_number(strain) + " (principal stretches of I + G): more than " + format_number(kInitialStrainLimit) + ", beyond any elastic regime of a bonded contact"
                                  : "inverts the cell (det(I + G) = " + format_number(det) + " <= 0)"});
  }
}

}  // namespace

CellGradient CellMotion::at(double t) const {
  if (times.empty()) return {};
  if (t <= times.front()) return gradients.front();
  if (t >= times.back()) return gradients.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) -
                                          times.begin());
  const double w = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return lerp(gradients[k - 1], gradients[k], w);
}

double VelocityPulse::at(double t) const {
  if (t < 0 || t > duration) return 0.0;
  return 0.5 * amplitude * (1 - std::cos(2 * M_PI * t / duration));
}

void require_stable_step(const CriticalStep& critical, const Material& material) {
  // dt_cr = 2 / omega_max: stiffness over mass beyond double precision leaves no step (0 s).
  if (!(critical.dt_cr > 0))
    throw InputError(Problem{"/material/kn", format_number(material.kn), "the critical time step dt_cr = " + format_number(critical.dt_cr) + " s (omega_max = " + format_number(critical.omega_max) + " rad/s): the bonds' stiffness over the discs' masses overflows double precision; choose units that keep kn / (rho_p r^2) below 1e300"});
  if (critical.stable_step_exists) return;
  throw InputError(Problem{"/material/strain_scheme", std::string("\"") + std::string(to_string(material.strain_scheme)) + "\"", std::string("unstable at every time step on this sample (kn/Ep = ") + format_number(material.kn / material.ep) + " is above the scheme's limit); use equilibrated (stable at DEM's step for any kn/Ep)"});
}

double scaled_step(double safety, double dt_cr, const std::string& path) {
  const double dt = safety * dt_cr;
  // A fraction so small that dt underflows (5e-324 of dt_cr): no step to take.
  if (!(dt > 0) && dt_cr > 0)
    throw InputError(Problem{path, format_number(safety), "gives dt = " + format_number(safety) + " x dt_cr = 0 s (dt_cr = " + format_number(dt_cr) + " s): below the smallest double; use a larger fraction of dt_cr"});
  return dt;
}

void check_initial_strain(const System& s, const Material& material,
                          std::vector<Problem>& warnings) {
  if (material.kinematics != Kinematics::finite) return;  // small strain: linear at any amplitude
  double worst = 0;
  std::size_t worst_b = 0;
  for (std::size_t b = 0; b < s.bi.size(); ++b) {
    double dx, dy;
    s.branch(b, dx, dy);
    const double e = std::abs(std::hypot(dx, dy) / s.r0[b] - 1);
    if (!(e <= worst)) {
      worst = e;
      worst_b = b;
    }
  }
  if (worst <= kInitialStrainWarning) return;
  const std::string what = "the initial fields strain bond " + std::to_string(worst_b) + " (particles " +
                           std::to_string(s.bi[worst_b]) + " and " + std::to_string(s.bj[worst_b]) + ") by " +
                           format_number(worst);
  if (!(worst <= kInitialStrainLimit))
    throw InputError(Problem{"/initial", "",
                             what + ": more than " + format_number(kInitialStrainLimit) +
                                 ", beyond any elastic regime of a bonded contact (discs pass through each "
                                 "other or tear apart); reduce the amplitude"});
  warnings.push_back({"/initial", "",
                      what + ", more than " + format_number(kInitialStrainWarning) +
                          ": with finite kinematics the response is geometrically nonlinear, not the "
                          "linear elasticity that the tables and wave predictions assume"});
}

std::vector<std::int32_t> hold_edges(Scene& scene, std::vector<Problem>& problems) {
  Sample& sample = scene.sample;
  std::vector<std::int32_t> driven;
  // An edge along a periodic axis does not exist: fixing or driving "the left edge" of a sample
  // periodic in x would pick an arbitrary band of discs inside the material.
  auto no_edge = [&](Edge e, const std::string& where) {
    const bool along_x = e == Edge::left || e == Edge::right;
    if (along_x ? sample.box.periodic_x : sample.box.periodic_y)
      problems.push_back({where, std::string("\"") + std::string(edge_name(e)) + "\"", std::string("the sample is periodic in ") + (along_x ? "x" : "y") + ", so it has no " + std::string(edge_name(e)) + " edge"});
  };
  for (std::size_t k = 0; k < scene.fixed_edges.size(); ++k)
    no_edge(scene.fixed_edges[k], "/boundary/fixed_edges/" + std::to_string(k));
  if (scene.velocity_pulse) no_edge(scene.velocity_pulse->edge, "/boundary/velocity_pulse/edge");
  if (scene.velocity_pulse) {
    // Driven particles are held like fixed ones (inv_mass = 0) and moved by the stepper's drive.
    driven = particles_at_edge(sample, scene.velocity_pulse->edge, scene.edge_tolerance);
    for (const auto i : driven) sample.fixed.push_back(i);
  }

  for (const Edge e : scene.fixed_edges)
    for (const auto i : particles_at_edge(sample, e, scene.edge_tolerance))
      sample.fixed.push_back(i);
  std::sort(sample.fixed.begin(), sample.fixed.end());
  sample.fixed.erase(std::unique(sample.fixed.begin(), sample.fixed.end()), sample.fixed.end());
  return driven;
}

PreparedScene prepare_scene(Scene scene, std::unique_ptr<System> system) {
  std::vector<Problem> problems;
  for (Problem& q : material_problems(scene.material, true)) {  // a library caller's too
    q.where = "/" + q.where;
    problems.push_back(std::move(q));
  }
  Sample& sample = scene.sample;
  const std::vector<std::int32_t> driven = hold_edges(scene, problems);
  if (!scene.duration && !scene.steps) problems.push_back({"/time", "", "needs a duration or a step count"});

  if (!scene.cell_motion.empty() && !(sample.box.periodic_x || sample.box.periodic_y))
    problems.push_back({"/boundary/cell_motion", "", "needs a sample periodic in x or y"});
  check_cell_motion_strain(scene, problems);

  PreparedScene p;
  const auto n = static_cast<std::int64_t>(sample.size());
  if (n == 0) problems.push_back({"/sample", "", "has no particles"});
  // Probe k by index is /probes/particles/k of a scene file (listed before those by position).
  std::size_t by_index = 0, by_position = 0;
  // A probe `near` a point must lie within the box grown by the largest radius.
  const double reach = n > 0 ? *std::max_element(sample.r.begin(), sample.r.end()) : 0.0;
  for (const Probe& probe : scene.probes) {
    if (probe.particle) {
      if (*probe.particle < 0 || *probe.particle >= n)
        problems.push_back({std::string("/probes/particles/") + std::to_string(by_index), std::to_string(*probe.particle), std::string("no such particle; expected 0 to ") + std::to_string(n - 1)});
      else
        p.probe_particles.push_back(*probe.particle);
      ++by_index;
    } else if (probe.near && n > 0) {
      // A point outside the box (by more than a disc) has no particle near it: far enough
      // away, every distance overflows and the pick would be particle 0.
      const auto [px, py] = *probe.near;
      const Box& b = sample.box;
      if (!(px >= b.xlo - reach && px <= b.xhi + reach && py >= b.ylo - reach && py <= b.yhi + reach))
        problems.push_back({"/probes/near/" + std::to_string(by_position), "[" + format_number(px) + ", " + format_number(py) + "]",
                            "outside the sample's box [" + format_number(b.xlo) + ", " + format_number(b.xhi) + "] x [" +
                                format_number(b.ylo) + ", " + format_number(b.yhi) + "] m (by more than its largest radius)"});
      else
        p.probe_particles.push_back(nearest_particle(sample, px, py));
      ++by_position;
    }
  }
  // Masses are formed in double: scales (rho_p, thickness, radii) that make one 0 or infinite
  // leave no dynamics to integrate (a zero mass reads as no critical step, an infinite one too).
  if (n > 0) {
    double m_lo = INFINITY, m_hi = 0;
    for (const double r : sample.r) {
      const double m = scene.material.mass(r);
      m_lo = std::min(m_lo, m);
      m_hi = std::max(m_hi, m);
    }
    if (!(m_lo >= std::numeric_limits<double>::min() && m_hi <= std::numeric_limits<double>::max()))
      problems.push_back({"/material/rho_p", format_number(scene.material.rho_p), "the discs' masses rho_p pi r^2 thickness span [" + format_number(m_lo) + ", " + format_number(m_hi) + "] kg per disc: not a finite, normal double; choose units that keep them between about 1e-308 and 1e308"});
  }
  throw_if_any(problems);
  p.driven = driven;

  if (system) {
    if (system->n_particles() != sample.size() || system->n_bonds() != sample.bonds.size())
      throw std::logic_error("prepare_scene: the system is not the scene's");
    system->hold(sample.fixed);
    p.system = std::move(system);
  } else {
    p.system = std::make_unique<System>(sample, scene.material);
  }
  System& s = *p.system;
  CriticalStepOptions cso = scene.critical_step;
  cso.local_damping = scene.local_damping;
  p.critical = critical_time_step(s, cso);
  require_stable_step(p.critical, scene.material);
  if (scene.dt) {
    if (*scene.dt > p.critical.dt_cr)
      throw InputError(Problem{"/time/dt", format_number(*scene.dt), std::string("above the critical time step dt_cr = ") + format_number(p.critical.dt_cr) + " s (" + p.critical.method + "); use dt <= dt_cr, e.g. 0.8 dt_cr = " + format_number(0.8 * p.critical.dt_cr) + " s"});
    p.dt = *scene.dt;
  } else {
    p.dt = scaled_step(scene.safety, p.critical.dt_cr, "/time/safety");
  }
  if (!std::isfinite(p.dt))
    throw InputError(Problem{"/time", "", "no free particle is held by a bond (every particle fixed, or no bonds), so there is no critical time step to set dt; give time.dt"});
  // Counts are formed in double and range-checked before any conversion to an integer.
  const double steps = scene.steps ? static_cast<double>(*scene.steps)
                                   : std::ceil(*scene.duration / p.dt - 1e-9);
  if (!(steps >= 0 && steps <= static_cast<double>(kMaxSteps)))
    throw InputError(Problem{std::string(scene.steps ? "/time/steps" : "/time/duration"), format_number(scene.steps ? static_cast<double>(*scene.steps) : *scene.duration), format_number(steps) + " steps of " + format_number(p.dt) + " s; at most " + format_number(static_cast<double>(kMaxSteps)) + " steps"});
  p.steps = static_cast<std::int64_t>(steps);
  for (std::size_t k = 0; k < scene.snapshot_times.size(); ++k) {
    const double t = scene.snapshot_times[k];
    if (!(t >= 0 && t <= static_cast<double>(p.steps) * p.dt * (1 + 1e-12)))
      throw InputError(Problem{std::string("/outputs/snapshots/") + std::to_string(k), format_number(t), std::string("must be within the run, [0, ") + format_number(static_cast<double>(p.steps) * p.dt) + "] s"});
    p.snapshot_steps.push_back(std::min(p.steps, static_cast<std::int64_t>(std::llround(t / p.dt))));
  }
  std::sort(p.snapshot_steps.begin(), p.snapshot_steps.end());
  p.snapshot_steps.erase(std::unique(p.snapshot_steps.begin(), p.snapshot_steps.end()),
                         p.snapshot_steps.end());

  // Recorded histories are bounded: refused here, never a failure for memory mid-run. Samples
  // at steps 0, k, 2k, ... <= steps; energies also at the last step.
  const double steps_d = static_cast<double>(p.steps);
  const double per_sample = static_cast<double>(p.probe_particles.size()) *
                            static_cast<double>(make_probe_history(s, {}).quantities.size() * sizeof(double));
  if (scene.probe_every == 0)
    scene.probe_every = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::ceil((steps_d + 1) * per_sample / kAutoHistoryBytes)));
  const double probe_bytes =
      per_sample * (std::floor(steps_d / static_cast<double>(std::max<std::int64_t>(1, scene.probe_every))) + 1);
  const double energy_bytes =
      scene.energy_every > 0
          ? static_cast<double>(sizeof(EnergySample)) *
                (std::floor(steps_d / static_cast<double>(scene.energy_every)) + 2)
          : 0.0;
  p.history_bytes = probe_bytes + energy_bytes;
  if (probe_bytes + energy_bytes > kMaxHistoryBytes) {
    const bool probes = probe_bytes >= energy_bytes;
    throw InputError(Problem{probes ? "/probes/every" : "/outputs/energy_every", format_number(static_cast<double>(probes ? scene.probe_every : scene.energy_every)), "the run would record " + format_number(probe_bytes + energy_bytes) + " bytes of histories (" + (probes ? std::to_string(p.probe_particles.size()) + " probes" : std::string("energies")) + " over " + std::to_string(p.steps) + " steps); at most " + format_number(kMaxHistoryBytes) + ": sample less often"});
  }

  if (!scene.cell_motion.empty()) s.set_cell(scene.cell_motion.at(0.0));
  apply_initial_fields(s, scene.initial_displacement, scene.initial_velocity);
  check_initial_strain(s, scene.material, p.warnings);
  p.scene = std::move(scene);
  return p;
}

SceneResult run_scene(PreparedScene& p, SceneObserver* observer) {
  using Clock = std::chrono::steady_clock;
  System& s = *p.system;
  const Scene& scene = p.scene;
  SceneResult r;
  r.dt = p.dt;
  r.critical = p.critical;
  r.stats = compute_stats(scene.sample);
  r.bulk_density = r.stats.bulk_density(scene.material.rho_p);

  StepperOptions options;
  options.dt = p.dt;
  options.local_damping = scene.local_damping;
  options.threads = scene.threads;
  if (!scene.cell_motion.empty()) {
    const CellMotion motion = scene.cell_motion;
    options.cell_motion = [motion](double t) { return motion.at(t); };
  }
  if (scene.velocity_pulse) {
    const VelocityPulse pulse = *scene.velocity_pulse;
    const std::vector<std::int32_t> driven = p.driven;
    options.drive = [pulse, driven](System& sys, double t) {
      const double v = pulse.at(t);
      for (const auto i : driven) (pulse.component == Axis::x ? sys.vx : sys.vy)[static_cast<std::size_t>(i)] = v;
    };
  }
  auto stepper = make_stepper(s, options);
  r.kernel = stepper->kernel();
  r.bytes_per_particle = bytes_per_particle(s, *stepper);
  r.probes = make_probe_history(s, p.probe_particles);
  r.probes.values.reserve(static_cast<std::size_t>(
      (p.steps / std::max<std::int64_t>(1, scene.probe_every) + 1) *
      static_cast<std::int64_t>(p.probe_particles.size() * r.probes.quantities.size())));

  // Event steps: probes, energies, snapshots. The loop advances straight to the next event.
  const bool probing = !p.probe_particles.empty();
  const std::int64_t pe = std::max<std::int64_t>(1, scene.probe_every);
  const std::int64_t ee = scene.energy_every;
  std::size_t next_snapshot = 0;
  std::size_t snapshot_index = 0;
  auto observe = [&]() {
    const std::int64_t k = s.step;
    if (probing && k % pe == 0) record(s, r.probes);
    if (ee > 0 && (k % ee == 0 || k == p.steps))
      r.energy.push_back({s.time, energies(s), leapfrog_invariant(s)});
    while (next_snapshot < p.snapshot_steps.size() && p.snapshot_steps[next_snapshot] == k) {
      r.snapshot_times.push_back(s.time);
      if (observer) observer->snapshot(s, snapshot_index);
      ++snapshot_index;
      ++next_snapshot;
    }
  };
  auto next_event = [&](std::int64_t k) {
    std::int64_t next = p.steps;
    if (probing) next = std::min(next, (k / pe + 1) * pe);
    if (ee > 0) next = std::min(next, (k / ee + 1) * ee);
    if (next_snapshot < p.snapshot_steps.size())
      next = std::min(next, p.snapshot_steps[next_snapshot]);
    return next;
  };

  if (ee > 0) {
    r.initial_energy = energies(s);
    r.initial_invariant = leapfrog_invariant(s);
  }
  observe();
  const auto start = Clock::now();
  auto last_report = start;
  const bool driven = scene.velocity_pulse || !scene.cell_motion.empty();
  if (driven)
    r.invariant_not_conserved = "driven (a boundary pulse or imposed cell motion feeds energy in)";
  else if (scene.local_damping > 0)
    r.invariant_not_conserved = "local damping removes energy";
  else if (s.has_strain() && s.strain_scheme != StrainScheme::equilibrated)
    r.invariant_not_conserved = "the lagged DDEM strains dissipate, first order in dt";
  const Watchdog watchdog(s, driven, p.critical.dt_cr);
  // The watchdog at its own cadence and after the last step, not at every event (a wave's
  // receivers sample every step, and a check costs about a step).
  const std::int64_t check_every = Watchdog::cadence(s.n_particles());
  std::int64_t next_check = s.step + check_every;
  while (s.step < p.steps) {
    const std::int64_t target = std::min(next_event(s.step), next_check);
    stepper->advance(target - s.step);
    if (s.step >= next_check || s.step == p.steps) {
      watchdog.check(s);
      next_check = s.step + check_every;
    }
    observe();
    const auto now = Clock::now();
    if (observer && now - last_report > std::chrono::seconds(1)) {
      observer->progress(s.step, p.steps);
      last_report = now;
    }
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.steps = s.step;
  r.particle_steps_per_second =
      r.wall_seconds > 0 ? static_cast<double>(s.n_particles()) * static_cast<double>(r.steps) /
                               r.wall_seconds
                         : 0.0;
  if (ee > 0) {
    r.final_energy = energies(s);
    r.final_invariant = leapfrog_invariant(s);
  }
  return r;
}

}  // namespace ddem
