#include "io/study_json.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/version.hpp"
#include "experiment/initial_fields.hpp"
#include "io/json_file.hpp"
#include "io/json_schema.hpp"
#include "io/sample_json.hpp"
#include "io/scene_json.hpp"

namespace ddem {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double number_or_nan(const json& v) { return v.is_number() ? v.get<double>() : kNaN; }

json values_json(const std::vector<double>& v) {
  json out = json::array();
  for (const double x : v) out.push_back(number_or_null(x));
  return out;
}
std::vector<double> values_of(const json& a) {
  std::vector<double> out;
  for (const auto& x : a) out.push_back(number_or_nan(x));
  return out;
}

json coords_json(const std::vector<Coordinate>& coords) {
  json o = json::object();
  for (const auto& c : coords)
    o[c.axis] = std::holds_alternative<double>(c.value) ? json(std::get<double>(c.value))
                                                        : json(std::get<std::string>(c.value));
  return o;
}

// Coordinates of an object in canonical axis order.
std::vector<Coordinate> coords_of(const json& o) {
  std::vector<Coordinate> out;
  for (const auto& name : axis_names())
    if (o.contains(name)) {
      const json& v = o[name];
      out.push_back({name, v.is_string() ? AxisValue(v.get<std::string>()) : AxisValue(v.get<double>())});
    }
  return out;
}

// Expanded values of an axis given as a list or {"linear"|"log": [from, to, count]}.
std::vector<AxisValue> axis_values(const std::string& name, const json& spec, const std::string& file,
                                   std::vector<Problem>& problems) {
  std::vector<AxisValue> out;
  if (spec.is_array()) {
    for (const auto& v : spec)
      out.push_back(v.is_string() ? AxisValue(v.get<std::string>()) : AxisValue(v.get<double>()));
    return out;
  }
  const bool log = spec.contains("log");
  const json& r = log ? spec["log"] : spec["linear"];
  const double a = r[0], b = r[1];
  const auto n = r[2].get<std::size_t>();
  if (log && !(a > 0 && b > 0)) {
    problems.push_back({"/axes/" + name + "/log", "", "from and to must be > 0", file});
    return out;
  }
  for (std::size_t k = 0; k < n; ++k) {
    // (a (m - k) + b k) / m with one final division: {"linear": [0, 1, 11]} gives 0.1, 0.2, 0.3
    // exactly as those literals read (0.3, not 0.30000000000000004).
    const double m = n == 1 ? 1.0 : static_cast<double>(n - 1), kk = static_cast<double>(k);
    double v = log ? std::exp((std::log(a) * (m - kk) + std::log(b) * kk) / m)
                   : (a * (m - kk) + b * kk) / m;
    if (k == n - 1 && n > 1) v = b;  // the ends exactly as written
    if (k == 0) v = a;
    out.emplace_back(std::in_place_index<0>, v);
  }
  return out;
}


}  // namespace

StudyInput study_from_json(const json& raw, const std::string& file, const std::string& base_dir) {
  StudyInput in;
  in.path = file;
  in.resolved = validated(raw, "study", file);
  json& j = in.resolved;
  StudySpec& s = in.spec;
  std::vector<Problem> problems;

  if (j.contains("description")) s.description = j["description"];
  s.experiment = *parse_experiment(j["experiment"].get<std::string>());

  // Material: the scale and the fixed micro values.
  const json& m = j["material"];
  s.kn = m["kn"];
  s.rho_p = m["rho_p"];
  s.base.thickness = m["thickness"];
  s.base.kinematics = *parse_kinematics(m["kinematics"].get<std::string>());
  s.base.strain_scheme = *parse_strain_scheme(m["strain_scheme"].get<std::string>());
  s.micro.plane = *parse_plane(m["plane"].get<std::string>());
  s.micro.particle_area = *parse_particle_area(m["particle_area"].get<std::string>());
  s.micro.kt_over_kn = m["kt_over_kn"];
  s.micro.kn_over_ep = m["kn_over_ep"];
  s.micro.nu_p = m["nu_p"];

  // Sample template.
  const json& sj = j["sample"];
  SampleTemplate& t = s.sample;
  for (const char* kind : {"random_cell", "random_strip"})
    if (sj.contains(kind)) {
      const json& r = sj[kind];
      t.kind = std::string(kind) == "random_cell" ? SampleTemplate::Kind::random_cell
                                                  : SampleTemplate::Kind::random_strip;
      t.rmin = r["rmin"];
      t.rmax = r["rmax"];
      t.n_particles = r["n_particles"];
      t.porosity = r["porosity"];
      t.bond_tolerance_rmin = r["bond_tolerance_rmin"];
      if (t.kind == SampleTemplate::Kind::random_strip) {
        t.length = r["length"];
        t.height = r["height"];
      }
      if (t.rmax < t.rmin)
        problems.push_back({"/sample/" + std::string(kind) + "/rmax", display_value(r["rmax"]),
                            "must be >= rmin = " + display_value(r["rmin"]), file});
    }
  if (sj.contains("file") || sj.contains("hex")) {
    t.kind = SampleTemplate::Kind::fixed;
    t.fixed = read_sample_spec(sj, file, base_dir, in.files);
    const Sample built = build_sample(t.fixed, file, "/sample");
    t.rmin = INFINITY;
    t.rmax = 0;
    for (const double r : built.r) {
      t.rmin = std::min(t.rmin, r);
      t.rmax = std::max(t.rmax, r);
    }
  }
  if (sj.contains("tile")) {
    t.tile_x = sj["tile"][0];
    t.tile_y = sj["tile"][1];
  }

  // Experiment settings.
  const json& w = j["wave"];
  s.wave.amplitude = w["amplitude"];
  s.wave.wavelength = w["wavelength"];
  if (w.contains("wavelength_over_diameter"))
    s.wave.wavelength_over_diameter = w["wavelength_over_diameter"].get<double>();
  s.wave.length_over_wavelength = w["length_over_wavelength"];
  s.wave.safety = w["safety"];
  s.wave.receivers.n_pairs = w["pairs"];
  s.wave.receivers.seed = w["seed"];
  s.wave.receivers.band_half_width_rmax = w["band_half_width_rmax"];
  const json& q = j["quasi_static"];
  s.quasi_static.axis = *parse_axis(q["axis"].get<std::string>()) == Axis::x ? 0 : 1;
  s.quasi_static.strain = q["strain"];
  s.quasi_static.increments = q["increments"];
  s.quasi_static.local_damping = q["local_damping"];
  s.quasi_static.safety = q["safety"];
  s.quasi_static.tolerance = q["tolerance"];
  const json& st = j["stability"];
  s.stability.steps = st["steps"];
  s.stability.dt_factor = st["dt_factor"];
  s.stability.cells = st["cells"];
  s.stability.kn_over_ep_lo = st["kn_over_ep_range"][0];
  s.stability.kn_over_ep_hi = st["kn_over_ep_range"][1];
  if (!(s.stability.kn_over_ep_hi > s.stability.kn_over_ep_lo))
    problems.push_back({"/stability/kn_over_ep_range", "", "must have hi > lo", file});

  // Axes and design.
  for (auto it = j["axes"].begin(); it != j["axes"].end(); ++it) {
    StudyAxis a{it.key(), axis_values(it.key(), it.value(), file, problems)};
    json expanded = json::array();
    for (const auto& v : a.values)
      expanded.push_back(std::holds_alternative<double>(v) ? json(std::get<double>(v))
                                                           : json(std::get<std::string>(v)));
    it.value() = expanded;  // the resolved study lists every value
    s.axes.push_back(std::move(a));
  }
  if (s.experiment == ExperimentKind::strain_stability && j["axes"].contains("kn_over_ep"))
    problems.push_back({"/axes/kn_over_ep", "", "strain_stability searches kn/Ep itself", file});
  s.realisations = j["realisations"];
  s.first_seed = j["first_seed"];
  if (j.contains("design")) {
    const json& d = j["design"]["latin_hypercube"];
    LatinHypercube lhs;
    lhs.samples = d["samples"];
    lhs.seed = d["seed"];
    for (auto it = d["ranges"].begin(); it != d["ranges"].end(); ++it)
      lhs.ranges.push_back({it.key(), it.value()["range"][0], it.value()["range"][1],
                            it.value()["scale"] == "log"});
    s.design = lhs;
  }
  throw_if_any(problems);
  try {
    in.points = expand(s);
  } catch (const InputError& e) {
    // A value generated by {"linear" | "log": [a, b, n]} has no pointer of its own in the file:
    // "/axes/NAME/K = v: rule" is reported as "/axes/NAME/linear: value K = v: rule".
    std::vector<Problem> found = e.in_file(file).problems();
    const json axes = raw.value("axes", json::object());
    for (Problem& p : found)
      for (auto it = axes.begin(); it != axes.end(); ++it) {
        const std::string at = "/axes/" + it.key() + "/";
        if (!it.value().is_object() || p.where.rfind(at, 0) != 0) continue;
        const std::string k = p.where.substr(at.size());
        if (k.empty() || !std::isdigit(static_cast<unsigned char>(k[0]))) continue;
        p.where = at + (it.value().contains("log") ? "log" : "linear");
        p.rule = "value " + k + " = " + p.value + ": " + p.rule;
        p.value.clear();
      }
    throw InputError(found);
  }
  return in;
}

StudyInput read_study(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  json print;
  const json doc = read_json_file(path, &print);
  StudyInput in = study_from_json(doc, path, dir.empty() ? "." : dir);
  in.files.insert(in.files.begin(), std::move(print));
  return in;
}

// --- journal ---------------------------------------------------------------------------------

namespace {

PointRow row_of_line(const json& l) {
  PointRow r;
  r.key = l.at("key").get<std::string>();
  r.ok = l.at("ok").get<bool>();
  r.reason = l.value("reason", "");
  r.values = values_of(l.at("values"));
  r.seconds = l.value("seconds", 0.0);
  r.revision = l.value("revision", "unknown");
  return r;
}

// Parses journal text: complete lines into `out`; returns the length of the complete prefix
// (the offset after the last newline) and whether a torn tail followed it.
std::size_t parse_journal(const std::string& text, const std::string& path,
                          std::map<std::string, PointRow>& out, bool& torn) {
  std::size_t pos = 0, line_no = 0;
  torn = false;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      torn = true;  // no newline: the write was cut
      break;
    }
    ++line_no;
    const std::string line = text.substr(pos, nl - pos);
    json l;
    try {
      l = json::parse(line);
      PointRow r = row_of_line(l);
      out.emplace(r.key, std::move(r));
    } catch (const json::exception& e) {
      if (nl + 1 == text.size()) {  // the last line: torn by a kill mid-write
        torn = true;
        break;
      }
      throw InputError(Problem{std::to_string(line_no), "",
                               std::string("not a journal line (the journal was edited or damaged): ") + e.what(), path});
    }
    pos = nl + 1;
  }
  return pos;
}

std::string read_all(int fd, const std::string& path) {
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(file_problem(path, std::string("cannot read: ") + std::strerror(errno)));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace

Journal::Journal(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(file_problem(path, std::string("cannot open the journal: ") + std::strerror(errno)));
  const std::string text = read_all(fd_, path);
  const std::size_t keep = parse_journal(text, path, records_, torn_);
  if (keep < text.size() && ::ftruncate(fd_, static_cast<off_t>(keep)) != 0)
    throw InputError(file_problem(path, std::string("cannot cut the torn last line: ") + std::strerror(errno)));
  if (::lseek(fd_, 0, SEEK_END) < 0)
    throw InputError(file_problem(path, std::string("cannot seek: ") + std::strerror(errno)));
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::record(const Point& point, const std::string& key, const PointOutcome& o) {
  const json line = {{"key", key},         {"index", point.index}, {"ok", o.ok},
                     {"values", values_json(o.values)}, {"reason", o.reason},
                     {"seconds", o.seconds},
                     {"revision", o.revision.empty() ? std::string(git_revision()) : o.revision}};
  const std::string text = json_text(line) + "\n";
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(file_problem(path_, std::string("cannot write the journal: ") + std::strerror(errno)));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0)
    throw InputError(file_problem(path_, std::string("cannot sync the journal: ") + std::strerror(errno)));
  PointRow r = row_of_line(line);
  records_[key] = std::move(r);
}

std::map<std::string, PointRow> read_journal(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(file_problem(path, std::string("cannot open the journal: ") + std::strerror(errno)));
  std::string text;
  try {
    text = read_all(fd, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  std::map<std::string, PointRow> out;
  bool torn = false;
  parse_journal(text, path, out, torn);
  return out;
}

Table table_from_records(const StudyInput& study, const std::map<std::string, PointRow>& records) {
  std::vector<PointRow> rows;
  std::size_t missing = 0;
  for (const Point& p : study.points) {
    const std::string key = point_key(p);
    const auto it = records.find(key);
    if (it == records.end()) {
      ++missing;
      continue;
    }
    PointRow r = it->second;
    r.coords = p.coords;
    const std::size_t columns = experiment_columns(p.experiment).size();
    if (r.ok && r.values.size() != columns)
      throw InputError(file_problem(study.path, "the journal's line of point " + key + " has " +
                                                    std::to_string(r.values.size()) + " values where the experiment has " +
                                                    std::to_string(columns) +
                                                    " columns: it was written by another version of ddem (rerun with --fresh)"));
    rows.push_back(std::move(r));
  }
  if (missing > 0)
    throw InputError(file_problem(study.path, std::to_string(missing) + " of the " + std::to_string(study.points.size()) +
                                                  " points have no result yet (run or resume the study, or merge every shard)"));
  return make_table(study.spec, study.points, rows);
}

// --- tables ----------------------------------------------------------------------------------

json table_json(const Table& t, const json& study, const json& provenance, double wall_seconds,
                unsigned jobs) {
  json family = json::object();
  for (const auto& [k, v] : t.family) family[k] = v;
  json axes = json::array();
  for (const auto& name : t.axes) {
    json values = json::array();
    for (const auto& r : t.rows)
      for (const auto& c : r.coords)
        if (c.axis == name) {
          const json v = std::holds_alternative<double>(c.value) ? json(std::get<double>(c.value))
                                                                 : json(std::get<std::string>(c.value));
          if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
        }
    axes.push_back({{"name", name}, {"values", values}});
  }
  json columns = json::array();
  for (const auto& c : t.columns) columns.push_back({{"name", c.name}, {"description", c.description}});
  json rows = json::array(), row_seconds = json::array();
  for (const auto& r : t.rows) {
    rows.push_back({{"coords", coords_json(r.coords)},
                    {"n", r.n_ok},
                    {"failed", r.n_failed},
                    {"failures", r.failures},
                    {"mean", values_json(r.mean)},
                    {"sd", values_json(r.sd)},
                    {"se", values_json(r.se)}});
    row_seconds.push_back(r.seconds);
  }
  json points = json::array(), point_seconds = json::array();
  for (const auto& p : t.points) {
    points.push_back({{"key", p.key},
                      {"coords", coords_json(p.coords)},
                      {"ok", p.ok},
                      {"reason", p.reason},
                      {"values", values_json(p.values)}});
    point_seconds.push_back(p.seconds);
  }
  json loo = nullptr;
  try {
    const GridInterpolator grid(t);
    loo = json::object();
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      const LooStats s = grid.leave_one_out(static_cast<int>(c));
      if (s.nodes == 0) continue;
      auto errors = [](const LooErrors& e) {
        return json{{"nodes", e.nodes}, {"max_abs", e.max_abs}, {"rms_abs", e.rms_abs},
                    {"max_rel", e.max_rel}, {"rms_rel", e.rms_rel},
                    {"median_over_sd", number_or_null(e.median_over_sd)},
                    {"share_above_sd", number_or_null(e.share_above_sd)}};
      };
      json by_axis = json::object();
      for (const auto& [axis, e] : s.by_axis) by_axis[axis] = errors(e);
      json& out = loo[t.columns[c].name] = errors(s);
      out["by_axis"] = by_axis;
      out["median_sd"] = number_or_null(s.median_sd);
      out["median_se"] = number_or_null(s.median_se);
      out["rms_sd"] = number_or_null(s.rms_sd);
      out["rms_se"] = number_or_null(s.rms_se);
    }
  } catch (const InputError& e) {
    loo = {{"not_a_grid", joined_lines(e)}};
  }
  double point_total = 0;
  for (const auto& p : t.points) point_total += p.seconds;
  return {{"table", "ddem study table"},
          {"experiment", std::string(to_string(t.experiment))},
          {"family", family},
          {"realisations", t.realisations},
          {"axes", axes},
          {"columns", columns},
          {"rows", rows},
          {"points", points},
          {"leave_one_out",
           {{"method", "each node interior to an axis with >= 3 nodes predicted by PCHIP from its "
                       "grid line without it (twice the spacing: conservative); a node's error is "
                       "its largest over the axes, by_axis the same along each axis alone (refine "
                       "the axis whose errors stand above the realisation scatter); median_over_sd is the median over the "
                       "nodes of each one's error over its own realisation standard deviation, share_above_sd "
                       "the share of nodes whose error exceeds it"},
            {"columns", loo}}},
          {"timing",
           {{"note", "wall times vary between runs; the values above do not"},
            {"wall_seconds", wall_seconds},
            {"jobs", jobs},
            {"point_seconds_total", point_total},
            {"seconds_per_point", t.points.empty() ? 0.0 : point_total / static_cast<double>(t.points.size())},
            {"rows_seconds", row_seconds},
            {"points_seconds", point_seconds}}},
          {"study", study},
          {"provenance", provenance}};
}

std::string table_csv(const Table& t, const json& provenance) {
  std::ostringstream o;
  o << "# " << json_text(provenance) << "\n";
  for (const auto& a : t.axes) o << a << ",";
  for (const auto& c : t.columns) o << c.name << "," << c.name << "_sd," << c.name << "_se,";
  o << "n,failed,seconds\n";
  auto put = [&](double v) {
    if (std::isfinite(v)) o << format_number(v);
  };
  for (const auto& r : t.rows) {
    for (const auto& a : t.axes) {
      for (const auto& c : r.coords)
        if (c.axis == a) {
          if (std::holds_alternative<double>(c.value))
            put(std::get<double>(c.value));
          else
            o << std::get<std::string>(c.value);
        }
      o << ",";
    }
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      put(r.mean[c]);
      o << ",";
      put(r.sd[c]);
      o << ",";
      put(r.se[c]);
      o << ",";
    }
    o << r.n_ok << "," << r.n_failed << "," << format_number(r.seconds) << "\n";
  }
  return o.str();
}

std::string points_csv(const Table& t, const json& provenance) {
  std::ostringstream o;
  o << "# " << json_text(provenance) << "\n";
  std::vector<std::string> axes = t.axes;
  if (t.realisations > 1) axes.push_back("realisation");
  for (const auto& a : axes) o << a << ",";
  o << "ok,";
  for (const auto& c : t.columns) o << c.name << ",";
  o << "seconds,reason\n";
  for (const auto& p : t.points) {
    for (const auto& a : axes) {
      for (const auto& c : p.coords)
        if (c.axis == a) {
          if (std::holds_alternative<double>(c.value)) {
            if (std::isfinite(std::get<double>(c.value))) o << format_number(std::get<double>(c.value));
          } else {
            o << std::get<std::string>(c.value);
          }
        }
      o << ",";
    }
    o << (p.ok ? 1 : 0) << ",";
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (p.ok && std::isfinite(p.values[c])) o << format_number(p.values[c]);
      o << ",";
    }
    std::string reason = p.reason;
    for (char& ch : reason)
      if (ch == '"') ch = '\'';
    o << format_number(p.seconds) << ",\"" << reason << "\"\n";
  }
  return o.str();
}

Table read_table(const std::string& path, json* fingerprint) {
  const json j = read_json_file(path, fingerprint);
  if (!j.is_object() || j.value("table", "") != "ddem study table")
    throw InputError(file_problem(path, "not a ddem table (written by ddem study)"));
  check_schema(j, "table", path);  // the keys read below, typed and bounded: one line each
  try {
    Table t;
    const auto kind = parse_experiment(j.at("experiment").get<std::string>());
    if (!kind) throw InputError(Problem{"/experiment", display_value(j.at("experiment")), "unknown", path});
    t.experiment = *kind;
    for (auto it = j.at("family").begin(); it != j.at("family").end(); ++it)
      t.family.emplace_back(it.key(), it.value().get<std::string>());
    t.realisations = j.at("realisations");
    for (const auto& a : j.at("axes")) t.axes.push_back(a.at("name"));
    for (const auto& c : j.at("columns")) {  // quantity and derivation from its declaration
      const std::string name = c.at("name");
      const Column* declared = declared_column(t.experiment, name);
      t.columns.emplace_back(name, c.at("description").get<std::string>(),
                             declared ? declared->quantity : Quantity::other,
                             declared ? declared->derived : Derivation{});
    }
    for (const auto& r : j.at("rows")) {
      AggregateRow row;
      row.coords = coords_of(r.at("coords"));
      row.n_ok = r.at("n");
      row.n_failed = r.at("failed");
      row.failures = r.at("failures").get<std::vector<std::string>>();
      row.mean = values_of(r.at("mean"));
      row.sd = values_of(r.at("sd"));
      row.se = values_of(r.at("se"));
      for (const auto& [what, v] : {std::pair<const char*, const std::vector<double>*>{"mean", &row.mean},
                                    {"sd", &row.sd}, {"se", &row.se}})
        if (v->size() != t.columns.size())
          throw InputError(file_problem(path, std::string("a row's ") + what + " has " + std::to_string(v->size()) +
                                                  " values for " + std::to_string(t.columns.size()) + " columns"));
      t.rows.push_back(std::move(row));
    }
    const json& secs = j.at("timing").at("points_seconds");
    std::size_t k = 0;
    for (const auto& p : j.at("points")) {
      PointRow row;
      row.key = p.at("key");
      row.coords = coords_of(p.at("coords"));
      row.ok = p.at("ok");
      row.reason = p.at("reason");
      row.values = values_of(p.at("values"));
      row.seconds = k < secs.size() ? secs[k].get<double>() : 0.0;
      ++k;
      t.points.push_back(std::move(row));
    }
    return t;
  } catch (const json::exception& e) {
    throw InputError(file_problem(path, std::string("not a ddem table: ") + e.what()));
  }
}

}  // namespace ddem
