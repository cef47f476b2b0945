#include "study/study.hpp"

#include <algorithm>
#include <map>
#include <cmath>
#include <random>
#include <sstream>

#include "core/digest.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/random.hpp"

namespace ddem {
namespace {

constexpr std::array<std::pair<ExperimentKind, std::string_view>, 7> kKinds{{
    {ExperimentKind::elastic, "elastic"},
    {ExperimentKind::strip, "strip"},
    {ExperimentKind::quasi_static, "quasi_static"},
    {ExperimentKind::shear_wave, "shear_wave"},
    {ExperimentKind::longitudinal_wave, "longitudinal_wave"},
    {ExperimentKind::strain_stability, "strain_stability"},
    {ExperimentKind::step_limit, "step_limit"},
}};

std::string show(const AxisValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return format_number(*d);
  return "\"" + std::get<std::string>(v) + "\"";
}

double number(const AxisValue& v) { return std::get<double>(v); }

// The axis values of one point, by name (absent: not varied).
struct Coords {
  std::vector<Coordinate> list;
  const AxisValue* find(std::string_view name) const {
    for (const auto& c : list)
      if (c.axis == name) return &c.value;
    return nullptr;
  }
  double num_or(std::string_view name, double fallback) const {
    const AxisValue* v = find(name);
    return v ? number(*v) : fallback;
  }
};

void append_micro(std::ostringstream& o, const MicroParameters& m) {
  o << "micro:kt_over_kn=" << format_number(m.kt_over_kn) << ";kn_over_ep=" << format_number(m.kn_over_ep)
    << ";nu_p=" << format_number(m.nu_p) << ";plane=" << to_string(m.plane)
    << ";particle_area=" << to_string(m.particle_area) << "|";
}

void append_material(std::ostringstream& o, const Material& m) {
  o << "material:model=" << to_string(m.model) << ";kn=" << format_number(m.kn) << ";kt=" << format_number(m.kt)
    << ";rho_p=" << format_number(m.rho_p) << ";thickness=" << format_number(m.thickness)
    << ";plane=" << to_string(m.plane) << ";kinematics=" << to_string(m.kinematics);
  if (m.model == Model::ddem)
    o << ";ep=" << format_number(m.ep) << ";nu_p=" << format_number(m.nu_p)
      << ";scheme=" << to_string(m.strain_scheme) << ";area=" << to_string(m.particle_area)
      << ";relaxation=" << (m.relaxation ? format_number(*m.relaxation) : std::string("default"));
  o << "|";
}

void append_estimator(std::ostringstream& o, const EstimatorOptions& e) {
  o << "estimator:polarity=" << static_cast<int>(e.polarity) << ";strong=" << format_number(e.strong_fraction)
    << ";lobe=" << format_number(e.lobe_fraction) << ";fit=" << e.fit_half_width
    << ";threshold=" << format_number(e.threshold_fraction) << ";smoothing=" << e.smoothing_half_width
    << ";max_lag=" << format_number(e.max_lag) << ";window=" << e.window
    << ";window_half_width=" << format_number(e.window_half_width) << "|";
}

}  // namespace

std::string_view to_string(ExperimentKind k) {
  for (const auto& [v, n] : kKinds)
    if (v == k) return n;
  return "?";
}
std::optional<ExperimentKind> parse_experiment(std::string_view s) {
  for (const auto& [v, n] : kKinds)
    if (n == s) return v;
  return std::nullopt;
}
std::vector<std::string> experiment_names() {
  std::vector<std::string> out;
  for (const auto& e : kKinds) out.emplace_back(e.second);
  return out;
}
bool is_wave(ExperimentKind k) {
  return k == ExperimentKind::shear_wave || k == ExperimentKind::longitudinal_wave;
}

const std::vector<std::string>& axis_names() {
  static const std::vector<std::string> names = {
      "safety",     "wavelength_over_diameter", "porosity", "n_particles", "refinement",
      "kt_over_kn", "kn_over_ep",               "nu_p",     "plane",       "strain_scheme",
      "realisation"};
  return names;
}

bool is_axis(std::string_view name) {
  const auto& n = axis_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

bool is_string_axis(std::string_view name) { return name == "plane" || name == "strain_scheme"; }

std::string check_axis_value(std::string_view name, const AxisValue& v) {
  if (is_string_axis(name)) {
    const auto* s = std::get_if<std::string>(&v);
    if (!s) return "must be a string";
    if (name == "plane" && !parse_plane(*s)) return "unknown; expected one of: plane_strain, plane_stress";
    if (name == "strain_scheme" && !parse_strain_scheme(*s)) {
      std::string all;
      for (const auto& n : strain_scheme_names()) all += (all.empty() ? "" : ", ") + n;
      return "unknown; expected one of: " + all;
    }
    return {};
  }
  const auto* d = std::get_if<double>(&v);
  if (!d) return "must be a number";
  const double x = *d;
  if (!std::isfinite(x)) return "must be a finite number";
  if (name == "kt_over_kn")
    return x >= 0 && x <= kMaxKtOverKn ? "" : "must be in [0, " + format_number(kMaxKtOverKn) + "]";
  if (name == "kn_over_ep")
    return x >= 0 && x <= kMaxKnOverEp ? "" : "must be in [0, " + format_number(kMaxKnOverEp) + "] (0: rigid particles, DEM)";
  if (name == "nu_p") return x >= 0 && x <= 0.5 ? "" : "must be in [0, 0.5]";
  if (name == "porosity") return x > 0 && x < 1 ? "" : "must be in (0, 1)";
  if (name == "n_particles")
    return x >= 2 && x <= 1e7 && x == std::floor(x) ? "" : "must be an integer in [2, 10000000]";
  if (name == "refinement") return x > 0 && x <= 100 ? "" : "must be in (0, 100]";
  if (name == "safety") return x > 0 && x <= 1 ? "" : "must be in (0, 1]";
  if (name == "wavelength_over_diameter") return x > 0 && x <= 1e4 ? "" : "must be in (0, 10000]";
  if (name == "realisation") return x >= 0 && x == std::floor(x) ? "" : "must be an integer >= 0";
  return "not an axis";
}

std::vector<Point> expand(const StudySpec& spec) {
  std::vector<Problem> problems;
  // Axes in canonical order.
  std::vector<const StudyAxis*> axes;
  for (const auto& name : axis_names())
    for (const auto& a : spec.axes)
      if (a.name == name) axes.push_back(&a);
  for (const auto& a : spec.axes) {
    if (!is_axis(a.name) || a.name == "realisation") {
      problems.push_back({"/axes/" + a.name, "", "unknown axis"});
      continue;
    }
    if (a.values.empty()) problems.push_back({"/axes/" + a.name, "", "must have at least 1 value"});
    for (std::size_t k = 0; k < a.values.size(); ++k)
      if (const std::string rule = check_axis_value(a.name, a.values[k]); !rule.empty())
        problems.push_back({"/axes/" + a.name + "/" + std::to_string(k), show(a.values[k]), rule});
  }
  if (spec.design) {
    for (std::size_t k = 0; k < spec.design->ranges.size(); ++k) {
      const auto& r = spec.design->ranges[k];
      const std::string at = "/design/latin_hypercube/ranges/" + r.name;
      if (!is_axis(r.name) || is_string_axis(r.name) || r.name == "realisation") {
        problems.push_back({at, "", "not a numeric axis"});  // its ends are no values of it
        continue;
      }
      if (std::any_of(spec.axes.begin(), spec.axes.end(),
                      [&](const StudyAxis& a) { return a.name == r.name; }))
        problems.push_back({at, "", "also a grid axis; give it in one place"});
      for (const double v : {r.lo, r.hi})
        if (const std::string rule = check_axis_value(r.name, v); !rule.empty())
          problems.push_back({at, format_number(v), rule});
      if (!(r.hi > r.lo)) problems.push_back({at, "", "must have hi > lo"});
      if (r.log && !(r.lo > 0)) problems.push_back({at, "", "a log range needs lo > 0"});
    }
    if (spec.design->samples < 1) problems.push_back({"/design/latin_hypercube/samples", "", "must be >= 1"});
  }
  if (spec.realisations < 1) problems.push_back({"/realisations", "", "must be >= 1"});
  {  // counted before anything is built
    double count = static_cast<double>(spec.realisations);
    std::string factors;
    for (const StudyAxis* a : axes) {
      count *= static_cast<double>(a->values.size());
      factors += std::to_string(a->values.size()) + " " + a->name + " x ";
    }
    if (spec.design) {
      count *= static_cast<double>(spec.design->samples);
      factors += std::to_string(spec.design->samples) + " design samples x ";
    }
    if (count > kMaxStudyPoints)
      problems.push_back({"", factors + std::to_string(spec.realisations) + " realisations = " + format_number(count) +
                                  " points", "at most " + format_number(kMaxStudyPoints) + " in one study; split it"});
  }

  // What the experiment and the sample template allow.
  auto varied = [&](std::string_view name) {
    if (std::any_of(spec.axes.begin(), spec.axes.end(), [&](const auto& a) { return a.name == name; }))
      return true;
    return spec.design && std::any_of(spec.design->ranges.begin(), spec.design->ranges.end(),
                                      [&](const auto& r) { return r.name == name; });
  };
  const bool fixed = spec.sample.kind == SampleTemplate::Kind::fixed ||
                     spec.experiment == ExperimentKind::strain_stability;
  for (const char* name : {"porosity", "n_particles", "refinement"})
    if (fixed && varied(name))
      problems.push_back({std::string("/axes/") + name, "", "needs a generated (random) sample"});
  if (fixed && spec.realisations > 1)
    problems.push_back({"/realisations", std::to_string(spec.realisations), "a fixed sample has one realisation"});
  if (!is_wave(spec.experiment))
    for (const char* name : {"safety", "wavelength_over_diameter"})
      if (varied(name)) problems.push_back({std::string("/axes/") + name, "", "wave experiments only"});
  if (spec.sample.kind == SampleTemplate::Kind::random_strip &&
      (spec.experiment == ExperimentKind::elastic || spec.experiment == ExperimentKind::quasi_static))
    problems.push_back({"/sample", "", "the " + std::string(to_string(spec.experiment)) +
                                           " experiment needs a cell periodic in x and y (random_cell)"});
  if (spec.sample.kind == SampleTemplate::Kind::random_cell &&
      (is_wave(spec.experiment) || spec.experiment == ExperimentKind::strip))
    problems.push_back({"/sample", "", "the " + std::string(to_string(spec.experiment)) +
                                           " experiment needs a strip walled in x (random_strip, a file or hex y_only)"});
  throw_if_any(problems);

  // Grid combinations (first axis slowest), then design points, then realisations.
  std::vector<std::vector<Coordinate>> combos{{}};
  for (const StudyAxis* a : axes) {
    std::vector<std::vector<Coordinate>> next;
    for (const auto& c : combos)
      for (const auto& v : a->values) {
        auto e = c;
        e.push_back({a->name, v});
        next.push_back(std::move(e));
      }
    combos.swap(next);
  }
  if (spec.design) {
    const LatinHypercube& d = *spec.design;
    std::mt19937_64 g(d.seed);
    const std::size_t n = d.samples;
    std::vector<std::vector<double>> values(d.ranges.size(), std::vector<double>(n));
    for (std::size_t a = 0; a < d.ranges.size(); ++a) {
      std::vector<std::size_t> perm(n);
      for (std::size_t k = 0; k < n; ++k) perm[k] = k;
      for (std::size_t k = n; k > 1; --k) std::swap(perm[k - 1], perm[uniform_index(g, k)]);
      const auto& r = d.ranges[a];
      const double lo = r.log ? std::log(r.lo) : r.lo, hi = r.log ? std::log(r.hi) : r.hi;
      for (std::size_t k = 0; k < n; ++k) {
        const double u = (static_cast<double>(perm[k]) + uniform01(g)) / static_cast<double>(n);
        double v = lo + u * (hi - lo);
        if (r.log) v = std::exp(v);
        if (r.name == "n_particles") v = std::round(v);
        values[a][k] = v;
      }
    }
    std::vector<std::vector<Coordinate>> next;
    for (const auto& c : combos)
      for (std::size_t k = 0; k < n; ++k) {
        auto e = c;
        for (std::size_t a = 0; a < d.ranges.size(); ++a) e.push_back({d.ranges[a].name, values[a][k]});
        // keep canonical axis order
        std::stable_sort(e.begin(), e.end(), [](const Coordinate& x, const Coordinate& y) {
          const auto& names = axis_names();
          return std::find(names.begin(), names.end(), x.axis) <
                 std::find(names.begin(), names.end(), y.axis);
        });
        next.push_back(std::move(e));
      }
    combos.swap(next);
  }

  std::vector<Point> points;
  for (const auto& combo : combos)
    for (std::size_t r = 0; r < spec.realisations; ++r) {
      Point p;
      p.index = points.size();
      p.experiment = spec.experiment;
      Coords c{combo};
      p.coords = combo;
      p.realisation = r;
      if (spec.realisations > 1)
        p.coords.push_back({"realisation", static_cast<double>(r)});
      p.micro = spec.micro;
      p.micro.kt_over_kn = c.num_or("kt_over_kn", p.micro.kt_over_kn);
      p.micro.kn_over_ep = c.num_or("kn_over_ep", p.micro.kn_over_ep);
      p.micro.nu_p = c.num_or("nu_p", p.micro.nu_p);
      if (const AxisValue* v = c.find("plane")) p.micro.plane = *parse_plane(std::get<std::string>(*v));
      p.strain_scheme = spec.base.strain_scheme;
      if (const AxisValue* v = c.find("strain_scheme"))
        p.strain_scheme = *parse_strain_scheme(std::get<std::string>(*v));
      Material base = spec.base;
      base.strain_scheme = p.strain_scheme;
      p.material = to_material(p.micro, spec.kn, spec.rho_p, base);

      // The sample.
      const SampleTemplate& t = spec.sample;
      const double f = c.num_or("refinement", 1.0);
      const double rmin = t.rmin / f, rmax = t.rmax / f;
      const double porosity = c.num_or("porosity", t.porosity);
      const double n_nominal = c.num_or("n_particles", static_cast<double>(t.n_particles));
      const auto n = static_cast<std::size_t>(std::llround(n_nominal * f * f));
      const std::uint64_t seed = spec.first_seed + r;
      const double wavelength =
          c.find("wavelength_over_diameter")
              ? number(*c.find("wavelength_over_diameter")) * mean_diameter(rmin, rmax)
          : spec.wave.wavelength_over_diameter
              ? *spec.wave.wavelength_over_diameter * mean_diameter(rmin, rmax)
              : spec.wave.wavelength;
      switch (t.kind) {
        case SampleTemplate::Kind::fixed:
          p.sample = t.fixed;
          break;
        case SampleTemplate::Kind::random_cell:
          p.sample.source = periodic_cell(rmin, rmax, porosity, n, seed, t.bond_tolerance_rmin);
          break;
        case SampleTemplate::Kind::random_strip: {
          RandomPackingParams rp;
          rp.rmin = rmin;
          rp.rmax = rmax;
          rp.lx = t.length > 0 ? t.length : spec.wave.length_over_wavelength * wavelength;
          rp.ly = t.height;
          rp.porosity = porosity;
          rp.periodic_x = false;
          rp.periodic_y = true;
          rp.seed = seed;
          rp.n_particles = t.n_particles > 0 ? n : 0;
          rp.fit = PorosityFit::adjust_ly;
          rp.bond_tolerance_rmin = t.bond_tolerance_rmin;
          p.sample.source = rp;
          break;
        }
      }
      if (spec.experiment == ExperimentKind::strain_stability) {
        // Its own periodic hexagonal cell (experiment/strain_stability.cpp), named here so that
        // the key records it.
        HexLatticeParams hex;
        hex.radius = 1e-4;
        hex.nx = hex.ny = spec.stability.cells;
        p.sample = SampleSpec{hex, 1, 1};
      } else if (t.kind != SampleTemplate::Kind::fixed) {
        p.sample.tile_x = t.tile_x;
        p.sample.tile_y = t.tile_y;
      }

      // The experiment's settings.
      p.quasi_static = spec.quasi_static;
      p.stability = spec.stability;
      if (is_wave(spec.experiment)) {
        Scene& sc = p.wave.scene;
        sc.material = p.material;
        sc.fixed_edges = {Edge::right};
        sc.edge_tolerance = 0.05 * rmin;
        sc.safety = c.num_or("safety", spec.wave.safety);
        const Axis comp = spec.experiment == ExperimentKind::shear_wave ? Axis::y : Axis::x;
        // x_start is the sample's left edge, set when the sample is built (study/experiments).
        sc.initial_displacement = {CosinePulse{comp, spec.wave.amplitude, wavelength, 0.0}};
        p.wave.receivers = spec.wave.receivers;
      }
      points.push_back(std::move(p));
    }
  // Two equal points (a value repeated in an axis, or axes that do not change this experiment)
  // would share a key and a journal line.
  std::map<std::string, std::size_t> seen;
  for (const Point& p : points) {
    const auto [it, fresh] = seen.emplace(point_key(p), p.index);
    if (!fresh) {
      std::string where;
      for (const auto& c : p.coords) where += (where.empty() ? "" : ", ") + c.axis + " = " + show(c.value);
      problems.push_back({"/axes", "", "points " + std::to_string(it->second) + " and " + std::to_string(p.index) +
                                           " are the same point (" + where +
                                           "): a value repeats, or an axis does not change this experiment"});
      if (problems.size() >= 10) break;
    }
  }
  throw_if_any(problems);
  return points;
}

std::string canonical(const Point& p) {
  std::ostringstream o;
  o << "ddem-point-v1|experiment=" << to_string(p.experiment)
    << "|strain_scheme=" << to_string(p.strain_scheme) << "|";
  append_micro(o, p.micro);
  append_material(o, p.material);
  o << "sample:" << canonical(p.sample) << "|";
  switch (p.experiment) {
    case ExperimentKind::elastic:
    case ExperimentKind::strip:
      break;
    case ExperimentKind::quasi_static: {
      const QuasiStaticOptions& q = p.quasi_static;
      o << "qs:axis=" << q.axis << ";strain=" << format_number(q.strain) << ";increments=" << q.increments
        << ";damping=" << format_number(q.local_damping) << ";safety=" << format_number(q.safety)
        << ";ramp=" << format_number(q.ramp_crossings) << ";tolerance=" << format_number(q.tolerance)
        << ";max_steps=" << q.max_steps << ";servo_gain=" << format_number(q.servo_gain)
        << ";servo_every=" << q.servo_every << "|";
      break;
    }
    case ExperimentKind::shear_wave:
    case ExperimentKind::longitudinal_wave: {
      const Scene& s = p.wave.scene;
      const auto& pulse = std::get<CosinePulse>(s.initial_displacement.front());
      o << "wave:amplitude=" << format_number(pulse.amplitude) << ";wavelength=" << format_number(pulse.wavelength)
        << ";safety=" << format_number(s.safety) << ";edge_tolerance=" << format_number(s.edge_tolerance) << "|";
      const WaveReceivers& r = p.wave.receivers;
      o << "receivers:pairs=" << r.n_pairs << ";seed=" << r.seed
        << ";x_min=" << (r.x_min ? format_number(*r.x_min) : "default")
        << ";x_max=" << (r.x_max ? format_number(*r.x_max) : "default")
        << ";min_separation=" << (r.min_separation ? format_number(*r.min_separation) : "default")
        << ";band=" << format_number(r.band_half_width_rmax) << "|";
      append_estimator(o, r.estimator);
      break;
    }
    case ExperimentKind::step_limit: {
      const StepLimitOptions st;  // its settings are the defaults
      o << "step_limit:steps=" << st.steps << ";lo=" << format_number(st.lo) << ";hi=" << format_number(st.hi)
        << ";rel=" << format_number(st.rel) << ";safety=" << format_number(st.default_safety) << ";seed=" << st.seed
        << "|";
      break;
    }
    case ExperimentKind::strain_stability: {
      const StabilitySettings& st = p.stability;
      o << "stability:steps=" << st.steps << ";dt_factor=" << format_number(st.dt_factor)
        << ";lo=" << format_number(st.kn_over_ep_lo) << ";hi=" << format_number(st.kn_over_ep_hi) << "|";
      break;
    }
  }
  return o.str();
}

std::string point_key(const Point& p) { return sha256_hex(canonical(p)).substr(0, 16); }

std::string study_digest(const std::vector<Point>& points) {
  std::string all;
  for (const auto& p : points) all += point_key(p) + "\n";
  return sha256_hex(all);
}

}  // namespace ddem
