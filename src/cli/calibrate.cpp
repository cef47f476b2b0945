// ddem calibrate TARGET.json -o DIR [--tables DIR] [--no-verify] [--jobs N] [-q] (and the
// ddem-calibrate executable, the same code): finds the tables, computes the table points a
// porosity outside them needs, calibrates (calibrate/calibrate.hpp), verifies by direct
// simulation (calibrate/verify.hpp) and writes the output folder:
//
//   DIR/.ddem-output     marks DIR as ddem's (kind: calibration; io/output_dir.hpp)
//   DIR/target.json      the resolved target (every default filled in)
//   DIR/calibrated.json  the answer (io/target_json.hpp); only when the target is reached
//   DIR/scene.json       a scene for `ddem run` with the calibrated material
//   DIR/infeasible.json  instead of the two above when no model reaches the target (exit 4)
//   DIR/tables/...       study folders of computed table points (a cache: a rerun reuses them)
//
// DIR is created if needed; an existing DIR is written to only if ddem calibrate made it
// (claim_folder), and only ddem's own files in it are replaced.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "calibrate/calibrate.hpp"
#include "calibrate/missing_points.hpp"
#include "calibrate/verify.hpp"
#include "cli/commands.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/output_dir.hpp"
#include "io/progress.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "io/study_folder.hpp"
#include "io/study_json.hpp"
#include "io/target_json.hpp"

namespace fs = std::filesystem;

namespace ddem::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The study file text of a typed StudySpec built by missing_points_study (elastic, random cell).
json study_doc(const StudySpec& s, const std::string& description) {
  json axes = json::object();
  for (const auto& a : s.axes) {
    json v = json::array();
    for (const auto& x : a.values) v.push_back(std::get<double>(x));
    axes[a.name] = v;
  }
  return {{"description", description},
          {"experiment", "elastic"},
          {"sample",
           {{"random_cell",
             {{"rmin", s.sample.rmin},
              {"rmax", s.sample.rmax},
              {"n_particles", s.sample.n_particles},
              {"porosity", s.sample.porosity},
              {"bond_tolerance_rmin", s.sample.bond_tolerance_rmin}}}}},
          {"material",
           {{"kn", s.kn},
            {"rho_p", s.rho_p},
            {"plane", std::string(to_string(s.micro.plane))},
            {"particle_area", std::string(to_string(s.micro.particle_area))}}},
          {"axes", axes},
          {"realisations", s.realisations},
          {"first_seed", s.first_seed}};
}

bool covers(const Table& t, double porosity) {
  double lo = INFINITY, hi = -INFINITY;
  bool axis = false;
  for (const auto& r : t.rows)
    for (const auto& c : r.coords)
      if (c.axis == "porosity") {
        axis = true;
        lo = std::min(lo, std::get<double>(c.value));
        hi = std::max(hi, std::get<double>(c.value));
      }
  if (axis) return porosity >= lo && porosity <= hi;
  for (const auto& [k, v] : t.family)
    if (k == "porosity") return std::abs(std::stod(v) - porosity) < 1e-12;
  return false;
}

struct LoadedTable {
  Table table;
  std::string source;
  std::unique_ptr<GridInterpolator> grid;
};

}  // namespace

int calibrate(const CalibrateArgs& args, const std::string& program) {
  const auto t_all = Clock::now();
  const TargetInput in = read_target(args.target);
  const CalibrationTarget& t = in.target;
  if (args.out.empty()) throw InputError(file_problem(program, "give -o DIR (the output folder)"));
  claim_folder(args.out, "calibration", false);  // refused early; created only when something is written
  const std::string command = program + " " + args.target + " -o " + args.out +
                              (args.tables.empty() ? "" : " --tables " + args.tables) +
                              (args.no_verify ? " --no-verify" : "");

  // The folder is created, and marked as ddem's, before the first file in it.
  bool claimed = false;
  auto ensure_folder = [&]() {
    if (claimed) return;
    claim_folder(args.out, "calibration", true);
    const json marker = {{"ddem_calibration_folder", 1}, {"target_file", args.target}, {"target", in.resolved}};
    write_json_file(args.out + "/target.json", marker);
    claimed = true;
  };

  // The tables: shipped (or --tables), or computed for a porosity outside them / a custom family.
  const auto t_tables = Clock::now();
  const std::string dir = args.tables.empty() ? tables_dir() : args.tables;
  const bool want_dem = t.model != ModelChoice::ddem, want_ddem = t.model != ModelChoice::dem;
  // The input files' fingerprints, of the bytes parsed (io/scene_json.hpp's SceneInput::files).
  json prints = json::array({in.file});
  LoadedTable dem, ddem;
  std::vector<std::string> notes;
  auto load = [&](bool is_dem) {
    LoadedTable& lt = is_dem ? dem : ddem;
    const std::string name = is_dem ? "phi-dem" : "phi-ddem";
    const std::string path = dir + "/" + name + ".json";
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      if ((is_dem && t.model == ModelChoice::dem) || (!is_dem && t.model == ModelChoice::ddem))
        throw InputError(file_problem(path, std::string("no such table (model ") + std::string(to_string(t.model)) + " needs it; give --tables DIR)"));
      notes.push_back("no " + name + ".json in " + dir + ": that model is not tried");
      return;
    }
    json print;
    Table table = read_table(path, &print);
    std::string source = path;
    const bool given = !t.sample_file.empty();
    if (t.custom_family || given || !covers(table, t.porosity)) {
      const StudySpec spec = missing_points_study(table, t.porosity, t.custom_family);
      const std::string why = given ? "the given sample " + t.sample_file
                              : t.custom_family ? "the target's own packing family"
                                                : "porosity " + format_number(t.porosity) + " outside " + path;
      const std::string cache = args.out + "/tables";
      const std::string tag = given ? "-sample-" + fs::path(t.sample_file).stem().string()
                                    : "-porosity-" + format_number(t.porosity);
      const std::string sdir = cache + "/" + name + tag;
      const std::string sfile = cache + "/" + name + tag + ".study.json";
      json doc = study_doc(spec, "Table points computed by ddem calibrate for " + in.path + ": " + why);
      std::size_t discs = spec.sample.n_particles;
      if (given) {
        // The given sample's own points: one realisation, no porosity axis (it is the file's).
        const Sample sample = read_referenced(in.path, "/sample/file", t.sample_file, t.sample_file,
                                              [&] { return read_sample_json(t.sample_file); });
        const double n = compute_stats(sample).porosity;
        if (std::abs(n - t.porosity) > 1e-3)
          throw InputError(Problem{"/porosity", format_number(t.porosity), "the sample file " + t.sample_file + " has porosity " + format_number(n), in.path});
        doc["sample"] = {{"file", t.sample_file}};
        doc["experiment"] = sample.box.periodic_x && sample.box.periodic_y ? "elastic" : "strip";
        doc["axes"].erase("porosity");
        doc["realisations"] = 1;
        discs = sample.size();
      }
      StudyInput study = study_from_json(doc, sfile, cache);
      const std::size_t points = study.points.size();
      if (static_cast<double>(points) * static_cast<double>(discs) > kMaxMissingWork) {
        const std::string msg = why + " needs " + std::to_string(points) + " table points of " +
                                std::to_string(discs) +
                                " discs: more than ddem calibrate computes on its own (" +
                                format_number(kMaxMissingWork) + " point-discs); run them with ddem study "
                                "(a study like studies/tables/" + name + ".json for this sample) and "
                                "give its table with --tables";
        if ((is_dem && t.model == ModelChoice::dem) || (!is_dem && t.model == ModelChoice::ddem) ||
            (!is_dem && !want_dem))
          throw InputError(file_problem(in.path, msg));
        notes.push_back(name + ": " + msg + "; that model is not tried");
        return;
      }
      ensure_folder();
      std::error_code mk;
      fs::create_directories(cache, mk);
      write_json_file(sfile, doc);
      study.files.insert(study.files.begin(), file_fingerprint(sfile));  // as read_study lists it
      if (!args.quiet)
        std::cerr << program << ": " << why << ": computing " << points << " table points of "
                  << discs << " discs into " << sdir << "\n";
      StudyRunOptions o;
      o.runner.jobs = args.jobs;
      o.quiet = args.quiet;
      // The folder is this output folder's own cache of computed points: a study changed since
      // (a new table grid) keeps the points both versions have and computes the rest.
      o.extend = true;
      o.command = command;
      const StudyRunResult rr = run_study_folder(study, sdir, o);
      if (!rr.table_written || rr.failed > 0) {
        // One reason on the line (a floppy network at that porosity, say), all in the journal.
        std::string reason;
        for (const auto& [key, row] : read_journal(sdir + "/journal.jsonl"))
          if (!row.ok) {
            reason = " (e.g. " + row.reason + ")";
            break;
          }
        throw NumericalError(std::to_string(rr.failed) + " of " + std::to_string(rr.points) +
                             " computed table points failed" + reason + "; see " + sdir + "/journal.jsonl");
      }
      table = read_table(sdir + "/table.json", &print);
      source = sdir + "/table.json";
    }
    prints.push_back(std::move(print));
    lt.table = std::move(table);
    lt.source = source;
    lt.grid = std::make_unique<GridInterpolator>(lt.table);
  };
  // auto: the DDEM table is read (or computed) only when DEM does not reach the target.
  const bool ddem_only = !t.ep.free() || !t.nu_p.free() ||
                         (t.kn_over_ep.fixed && *t.kn_over_ep.fixed > 0) ||
                         (t.kn_over_ep.min && *t.kn_over_ep.min > 0);
  double inversion_seconds = 0;
  auto run = [&]() {
    // One packing family per calibration (design.md §6): never mix.
    if (dem.grid && ddem.grid) {
      const PackingFamily a = packing_family(dem.table), b = packing_family(ddem.table);
      if (a.rmin != b.rmin || a.rmax != b.rmax || a.bond_tolerance_rmin != b.bond_tolerance_rmin)
        throw InputError(file_problem(dem.source + " and " + ddem.source, "tables of different packing families (radii or bond tolerance differ)"));
    }
    CalibrationTables tabs;
    tabs.dem = dem.grid.get();
    tabs.ddem = ddem.grid.get();
    tabs.dem_source = dem.source;
    tabs.ddem_source = ddem.source;
    const auto t_inv = Clock::now();
    CalibrationResult res = ddem::calibrate(t, tabs);
    inversion_seconds += since(t_inv);
    return res;
  };
  if (want_dem && !(t.model == ModelChoice::automatic && ddem_only)) load(true);
  std::optional<CalibrationResult> result;
  if (t.model == ModelChoice::automatic && dem.grid && !ddem_only) result = run();
  if (!result || (!result->feasible && want_ddem)) {
    if (want_ddem) load(false);
    result = run();
  }
  const CalibrationResult& r = *result;
  const double tables_seconds = since(t_tables) - inversion_seconds;
  const json prov = provenance(command, {{"target", args.target}, {"files", prints}});

  ensure_folder();
  json marker = {{"ddem_calibration_folder", 1}, {"target_file", args.target}, {"target", in.resolved},
                 {"provenance", prov}};
  write_json_file(args.out + "/target.json", marker);
  for (const auto& n : notes)
    if (!args.quiet) std::cerr << program << ": " << n << "\n";

  if (!r.feasible) {
    std::error_code ec;
    for (const char* f : {"calibrated.json", "scene.json"}) fs::remove(fs::path(args.out) / f, ec);
    write_json_file(args.out + "/infeasible.json", infeasible_json(in, r, prov));
    std::cerr << program << ": " << in.path << ": no model reaches the target (best fit: "
              << to_string(r.model) << ", largest residual " << fmt("%.3g", r.answer.max_residual)
              << " tolerances)\n";
    for (const auto& res : r.residuals)
      std::cerr << "  " << res.quantity << ": target " << format_number(res.target) << ", best " << format_number(res.predicted)
                << " (tolerance " << format_number(res.tolerance) << ")\n";
    for (const auto& a : r.attempts)
      for (const auto& rr : a.reachable)
        std::cerr << "  reachable with " << to_string(a.model) << " at porosity " << format_number(t.porosity) << ": "
                  << rr.quantity << " in [" << format_number(rr.min) << ", " << format_number(rr.max) << "]\n";
    for (const auto& s : r.suggestions) std::cerr << "  would reach it: " << s << "\n";
    std::cerr << "  details: " << args.out << "/infeasible.json\n";
    return kExitInfeasible;
  }
  std::error_code ec;
  fs::remove(fs::path(args.out) / "infeasible.json", ec);

  std::optional<Verification> v;
  // Verification needs fresh packings of a family; a given sample has none.
  const bool run_verify = t.verification.enabled && !args.no_verify && t.sample_file.empty();
  if (!t.sample_file.empty() && t.verification.enabled && !args.no_verify && !args.quiet)
    std::cerr << program << ": no verification: a given sample has no fresh realisations to "
                 "verify on (its table points are its own)\n";
  const PackingFamily family = packing_family(r.model == Model::dem ? dem.table : ddem.table);
  if (run_verify) v = verify(t, r, family, args.jobs, args.quiet);

  write_json_file(args.out + "/calibrated.json", calibrated_json(in, r, v ? &*v : nullptr, prov));
  write_json_file(args.out + "/scene.json", calibrated_scene_json(in, r, family));

  // The summary.
  const Candidate& c = r.answer;
  const Uncertainty& u = r.uncertainty;
  std::cout << program << " " << in.path << " -> " << args.out << "/calibrated.json\n";
  std::cout << "  model " << to_string(r.model) << " (table " << r.table << ")"
            << (r.under_determined ? ", under-determined: " + std::to_string(r.family.size()) +
                                         " family members reported, picked by: most interior"
                                   : "")
            << "\n";
  std::cout << "  kn = " << fmt("%.5g", c.kn) << " Pa (+-" << fmt("%.2g", 100 * u.kn_rel) << " %), kt/kn = "
            << fmt("%.4f", c.micro.kt_over_kn) << " (+-" << fmt("%.2g", u.kt_over_kn) << ")";
  if (r.model == Model::ddem)
    std::cout << ", kn/Ep = " << fmt("%.4g", c.micro.kn_over_ep) << " (Ep = " << fmt("%.5g", c.ep)
              << " Pa), nu_p = " << fmt("%.4f", c.micro.nu_p) << " (+-" << fmt("%.2g", u.nu_p) << ")";
  std::cout << ", rho_p = " << fmt("%.6g", r.rho_p) << " kg/m^3\n";
  std::cout << "  within the target's tolerances: kt/kn +-" << fmt("%.2g", u.tolerance_band.kt_over_kn)
            << ", kn +-" << fmt("%.2g", 100 * u.tolerance_band.kn_rel) << " %";
  if (r.model == Model::ddem)
    std::cout << ", kn/Ep +-" << fmt("%.2g", u.tolerance_band.kn_over_ep) << ", nu_p +-"
              << fmt("%.2g", u.tolerance_band.nu_p);
  std::cout << "\n";
  if (u.ill_posed) std::cout << "  warning: " << u.note << "\n";
  std::cout << "  predicted: E = " << fmt("%.5g", r.predicted.E_plane_strain) << " Pa, nu = "
            << fmt("%.4f", r.predicted.nu_plane_strain) << " (plane strain); E = "
            << fmt("%.5g", r.predicted.E_plane_stress) << " Pa, nu = " << fmt("%.4f", r.predicted.nu_plane_stress)
            << " (plane stress); c_l = " << fmt("%.5g", r.predicted.c_l) << " m/s, c_s = "
            << fmt("%.5g", r.predicted.c_s) << " m/s\n";
  for (const auto& s : r.stages) {
    const bool nlopt = s.algorithm.rfind("family", 0) != 0;
    std::cout << "  " << (nlopt ? "nlopt " : "") << s.algorithm << ": " << s.result << ", "
              << s.evaluations << " evaluations\n";
  }
  std::cout << "  time: tables " << fmt("%.2f", tables_seconds) << " s, inversion "
            << fmt("%.3f", inversion_seconds) << " s";
  if (v) {
    std::cout << ", verification " << fmt("%.1f", v->seconds) << " s (static "
              << fmt("%.1f", v->static_check.seconds) << " s";
    for (const auto& w : v->waves) std::cout << ", " << w.kind << " wave " << fmt("%.1f", w.seconds) << " s";
    std::cout << ")";
  }
  std::cout << ", total " << fmt("%.1f", since(t_all)) << " s\n";
  if (v) std::cout << "  verification: " << v->verdict << "\n";
  else std::cout << "  verification: not run\n";
  std::cout << "  scene: " << args.out << "/scene.json (ddem run " << args.out << "/scene.json -o DIR)\n";
  // The answer is written either way (calibrated.json records the verdict); the exit code says
  // whether the direct simulation confirmed it, so a script cannot miss a failed check.
  return v && !v->pass ? kExitVerificationFailed : kExitOk;
}

CLI::App* add_calibrate_options(CLI::App& sub, CalibrateArgs& args) {
  sub.add_option("target", args.target, "Target file (schemas/target.schema.json)")->required();
  sub.add_option("-o,--out", args.out, "Output folder (created; or one that ddem calibrate made)")->required();
  sub.add_option("--tables", args.tables,
                 "Folder with phi-dem.json and phi-ddem.json (default: $DDEM_TABLES_DIR, the installed "
                 "share/ddem/tables, the source tree's results/tables)");
  sub.add_flag("--no-verify", args.no_verify, "Skip the verification by direct simulation");
  sub.add_option("-j,--jobs", args.jobs, "Threads for computed points and verification (default: all cores)");
  sub.add_flag("-q,--quiet", args.quiet, "No progress lines");
  return &sub;
}

CLI::App* add_calibrate(CLI::App& app, CalibrateArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "calibrate", "Calibrate micro parameters to a target (schemas/target.schema.json): ddem calibrate TARGET.json -o DIR");
  return add_calibrate_options(*sub, args);
}

}  // namespace ddem::cli
