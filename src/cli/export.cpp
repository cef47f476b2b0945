// ddem export lammps SCENE_OR_CALIBRATED.json -o DIR: a scene (or the scene ddem calibrate wrote
// beside calibrated.json) as a LAMMPS data file, input script and README (io/lammps_export.hpp).
// ddem wave-compare DIR [-o OUT] [--dump FILE]: the LAMMPS run's receiver histories measured by
// ddem's own wave estimators (experiment/wave.hpp measure_wave) beside ddem's run of the scene.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/json_schema.hpp"
#include "io/lammps_export.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/progress.hpp"
#include "io/scene_json.hpp"

namespace ddem::cli {
namespace fs = std::filesystem;
namespace {

/// The scene and, for a wave test, its plan: the prepared scene whose probes are the receivers.
struct Planned {
  SceneInput in;
  std::optional<WavePlan> wave;
  std::optional<PreparedScene> plain;  ///< a scene without a wave block
  PreparedScene& prepared() { return wave ? wave->prepared : *plain; }
};

Planned plan(const std::string& scene) {
  const ProgressLine step_progress = late_progress("ddem export: critical time step");  // from here
  Planned p{read_scene(scene, late_progress("ddem export: sample")), {}, {}};
  p.in.scene.critical_step.progress = step_progress;
  try {
    if (p.in.wave)
      p.wave.emplace(plan_wave(WaveTest{p.in.scene, *p.in.wave}));  // prepares the scene
    else
      p.plain.emplace(prepare_scene(p.in.scene));
  } catch (const InputError& e) {
    throw e.in_file(scene);
  }
  return p;
}

/// A calibrated.json stands for the scene ddem calibrate wrote beside it.
std::string scene_of(const std::string& input, nlohmann::json& print) {
  const nlohmann::json j = read_json_file(input, &print);
  if (!j.is_object() || !j.contains("ddem_calibration")) return input;
  const fs::path scene = fs::path(input).parent_path() / "scene.json";
  std::error_code ec;
  const fs::file_status st = fs::status(scene, ec);
  if (!fs::is_regular_file(st))
    throw InputError(file_problem(input, std::string("a calibrated.json, but its scene ") + scene.string() +
                     " (written by ddem calibrate beside it) " +
                     (fs::exists(st) ? "is not a regular file" : "is missing")));
  return scene.string();
}

std::string readme(const std::string& scene, const LammpsFiles& f, const PreparedScene& p,
                   bool wave) {
  std::ostringstream o;
  o << "# LAMMPS export of " << scene << "\n\n"
    << "Written by `ddem export lammps` (docs/lammps.md states the mapping term by term).\n\n"
    << "| file | content |\n| --- | --- |\n"
    << "| `" << kLammpsData << "` | " << p.system->n_particles() << " discs (atom_style hybrid sphere "
    << "bond; type 1 free, 2 fixed, 3 receivers), " << p.system->n_bonds() << " harmonic bonds in "
    << f.bond_types << " bond types (one per distinct rest length) |\n"
    << "| `" << kLammpsInput << "` | the same experiment: initial displacement in the positions, dt = "
    << format_number(p.dt) << " s, " << p.steps << " steps, fixed discs held, dump of the receivers |\n"
    << "| `" << kLammpsManifest << "` | what ddem exported (scene and its SHA-256, receivers, dt, steps, provenance) |\n\n"
    << "Run it in this folder:\n\n"
    << "```\nlmp -in " << kLammpsInput << "                    # serial\n"
    << "mpirun -np 4 lmp -in " << kLammpsInput << "       # 4 MPI ranks, the same result\n```\n\n"
    << "Both write `" << kLammpsDump << "` (`-var dump FILE` for another name): the receivers' "
    << "unwrapped positions and velocities every " << std::max<std::int64_t>(1, p.scene.probe_every)
    << " step(s), 17 digits.\n";
  if (wave)
    o << "\nThen measure the wave speed with ddem's own estimators beside ddem's run of the scene:\n\n"
      << "```\nddem wave-compare .        # writes wave-compare.json, wave-compare.csv here\n```\n";
  return o.str();
}

}  // namespace

int export_lammps(const ExportArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json input_print;
  const std::string scene = scene_of(args.input, input_print);
  Planned p = plan(scene);
  nlohmann::json prints = p.in.files;  // as read (io/scene_json.hpp)
  if (scene != args.input) prints.push_back(input_print);  // the calibrated.json
  const double prepare_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const LammpsTangential tangential =
      args.tangential == "granular" ? LammpsTangential::granular : LammpsTangential::refuse;
  const auto problems = lammps_export_problems(p.prepared(), tangential);
  if (!problems.empty()) throw InputError(problems).in_file(scene);
  std::vector<std::string> inputs = fingerprint_paths(prints);
  OutputDir out(args.out, inputs);
  const nlohmann::json prov = provenance("ddem export lammps " + args.input, {{"files", prints}});
  const LammpsFiles files = lammps_files(
      p.prepared(), "# ddem export lammps " + args.input + " (ddem git " +
                        prov.value("git_revision", std::string("unknown")) + ")",
      tangential);
  const bool approximate = files.inflation > 0;
  write_text_file(out.file(kLammpsData), files.data);
  write_text_file(out.file(kLammpsInput), files.input);
  std::string text = readme(scene, files, p.prepared(), p.wave.has_value());
  if (approximate)
    text += "\n**Approximate:** the tangential springs (kt > 0) are granular contacts "
            "(pair_style granular, linear_history; radii inflated by " + format_number(files.inflation) +
            " m, smallest bonded overlap " + format_number(files.min_overlap) + " m, " +
            std::to_string(files.bonds_opened) +
            " bonds opened by the initial field). docs/lammps.md states the differences and the "
            "measured agreement.\n";
  write_text_file(out.file("README.md"), text);
  const PreparedScene& pr = p.prepared();
  nlohmann::json manifest = {
      {"ddem_lammps_export", 1},
      // Relative to the export folder, so the folder and its scene can move together.
      {"scene", fs::relative(fs::absolute(scene), fs::absolute(out.final_path())).generic_string()},
      {"scene_as_given", scene},
      {"scene_sha256", p.in.files[0]["sha256"]},  // the scene as read
      {"wave", p.wave.has_value()},
      {"n_particles", pr.system->n_particles()},
      {"n_bonds", pr.system->n_bonds()},
      {"bond_types", files.bond_types},
      {"tangential", approximate ? "granular (approximate)" : "none (kt = 0, exact)"},
      {"radius_inflation", files.inflation},
      {"min_bonded_overlap", files.min_overlap},
      {"bonds_opened_by_initial_field", files.bonds_opened},
      {"dt", pr.dt},
      {"steps", pr.steps},
      {"probe_every", std::max<std::int64_t>(1, pr.scene.probe_every)},
      {"probes", pr.probe_particles},
      {"prepare_seconds", prepare_seconds},
      {"provenance", prov}};
  write_json_file(out.file(kLammpsManifest), manifest);
  out.commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "ddem export lammps " << args.input << " -> " << out.final_path() << "\n"
            << "  " << pr.system->n_particles() << " discs, " << pr.system->n_bonds() << " bonds ("
            << files.bond_types << " bond types), " << pr.probe_particles.size() << " receivers, dt "
            << pr.dt << " s, " << pr.steps << " steps; " << seconds << " s (" << prepare_seconds
            << " s reading and preparing the scene as ddem run does, " << seconds - prepare_seconds
            << " s writing)\n";
  if (approximate)
    std::cout << "  APPROXIMATE tangential springs (granular contacts): radii inflated by "
              << files.inflation << " m, smallest bonded overlap " << files.min_overlap << " m, "
              << files.bonds_opened << " bonds opened by the initial field (docs/lammps.md)\n";
  std::cout
            << "  run: cd " << out.final_path() << " && lmp -in " << kLammpsInput
            << "   (or mpirun -np N lmp -in " << kLammpsInput << ")\n";
  return kExitOk;
}

int wave_compare(const WaveCompareArgs& args) {
  const fs::path dir(args.dir);
  const std::string manifest_path = (dir / kLammpsManifest).string();
  nlohmann::json manifest_print;
  const nlohmann::json m = read_json_file(manifest_path, &manifest_print);
  if (!m.is_object() || !m.contains("ddem_lammps_export") || !m.contains("scene"))
    throw InputError(file_problem(manifest_path, "not a ddem LAMMPS export (ddem export lammps writes it)"));
  check_schema(m, "lammps_export", manifest_path);  // the keys read below, typed and bounded
  // The scene relative to the folder, else as given to the export (a folder moved alone).
  std::string scene = (dir / m["scene"].get<std::string>()).lexically_normal().string();
  if (!fs::is_regular_file(scene) && m.contains("scene_as_given"))
    scene = m["scene_as_given"].get<std::string>();
  if (!m.value("wave", false))
    throw InputError(Problem{"/wave", "", "missing; wave-compare needs an exported wave scene", scene});
  if (file_fingerprint(scene)["sha256"] != m["scene_sha256"])
    throw InputError(file_problem(scene, std::string("changed since the export (SHA-256 differs from ") + manifest_path +
                     "); export again"));
  Planned p = plan(scene);
  WavePlan& wp = *p.wave;
  const PreparedScene& pr = wp.prepared;
  if (m["probes"].get<std::vector<std::int32_t>>() != pr.probe_particles ||
      m["steps"].get<std::int64_t>() != pr.steps || m["dt"].get<double>() != pr.dt)
    throw InputError(file_problem(manifest_path, "receivers, dt or steps differ from the scene's plan; export again"));
  const std::string dump = args.dump.empty() ? (dir / kLammpsDump).string() : args.dump;
  std::vector<std::string> inputs = fingerprint_paths(p.in.files);
  inputs.push_back(manifest_path);
  inputs.push_back(dump);
  std::optional<OutputDir> out;
  const std::string json_name = "wave-compare.json", csv_name = "wave-compare.csv";
  if (!args.out.empty()) {
    out.emplace(args.out, inputs);
  } else {
    if (!is_ddem_folder(args.dir))
      throw InputError(file_problem(args.dir, "not a folder ddem wrote; give -o OUT"));
    check_output_file((dir / json_name).string(), inputs);
    check_output_file((dir / csv_name).string(), inputs);
  }
  auto target = [&](const std::string& name) {
    return out ? out->file(name) : (dir / name).string();
  };

  // LAMMPS's histories first (the plan's system is still at the initial state), then ddem's run.
  SceneResult lammps_run;
  lammps_run.dt = pr.dt;
  lammps_run.steps = pr.steps;
  lammps_run.probes = read_lammps_dump(dump, *pr.system, pr.probe_particles, pr.dt);
  nlohmann::json prints = p.in.files;  // as read, before ddem's run
  prints.push_back(manifest_print);
  prints.push_back(file_fingerprint(dump));  // streamed by its reader, so read again here
  // measure_wave reads the sample and receiver options of the scene the plan was made from.
  const WaveTest measured{pr.scene, *p.in.wave};
  const WaveResult lw = measure_wave(measured, wp, lammps_run);
  SceneResult ddem_run = run_scene(wp.prepared);
  const WaveResult dw = measure_wave(measured, wp, std::move(ddem_run));

  // Histories: the largest difference of ux, uy over every receiver and sample, against the
  // largest |u| of ddem's run.
  const ProbeHistory& hl = lw.run.probes;
  const ProbeHistory& hd = dw.run.probes;
  if (hl.time.size() != hd.time.size())
    throw InputError(file_problem(dump, std::to_string(hl.time.size()) + " samples, ddem's run has " +
                     std::to_string(hd.time.size()) + "; not this export's run"));
  for (std::size_t t = 0; t < hd.time.size(); ++t)  // both step * dt: the same bits
    if (hl.time[t] != hd.time[t])
      throw InputError(file_problem(dump, "sample " + std::to_string(t) + " at t = " + format_number(hl.time[t]) +
                       " s, ddem's run samples at t = " + format_number(hd.time[t]) + " s; not this export's run"));
  double max_diff = 0, max_u = 0;
  for (std::size_t t = 0; t < hd.time.size(); ++t)
    for (std::size_t k = 0; k < hd.particles.size(); ++k)
      for (std::size_t q = 0; q < 2; ++q) {
        max_diff = std::max(max_diff, std::abs(hl.at(t, k, q) - hd.at(t, k, q)));
        max_u = std::max(max_u, std::abs(hd.at(t, k, q)));
      }

  const char* wave_kind = lw.prediction.component == Axis::y ? "shear" : "longitudinal";
  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream csv;
  csv.precision(12);
  const nlohmann::json prov = provenance("ddem wave-compare " + args.dir, {{"files", prints}});
  csv << "# " << json_text(prov) << "\n"
      << "wave,estimator,receivers,c_ddem,c_lammps,relative_difference,c_predicted\n";
  auto row = [&](const std::string& est, const std::string& kind, bool valid_d, double cd,
                 bool valid_l, double cl) {
    const double rel = valid_d && valid_l ? cl / cd - 1 : NAN;
    rows.push_back({{"estimator", est}, {"receivers", kind},
                    {"c_ddem", valid_d ? nlohmann::json(cd) : nlohmann::json()},
                    {"c_lammps", valid_l ? nlohmann::json(cl) : nlohmann::json()},
                    {"relative_difference", std::isfinite(rel) ? nlohmann::json(rel) : nlohmann::json()}});
    csv << wave_kind << "," << est << "," << kind << "," << cd << "," << cl << "," << rel << ","
        << dw.prediction.c << "\n";
    std::printf("  %-18s %-10s ddem %10.3f  lammps %10.3f m/s  difference %+.2e\n", est.c_str(),
                kind.c_str(), cd, cl, rel);
  };
  std::cout << "ddem wave-compare " << args.dir << ": " << wave_kind << " wave, predicted "
            << dw.prediction.c << " m/s\n";
  for (std::size_t k = 0; k < dw.estimates.size(); ++k) {
    const WaveEstimate& d = dw.estimates[k];
    const WaveEstimate& l = lw.estimates[k];
    row(std::string(to_string(d.estimator)), d.bands ? "bands" : "particles", d.velocity.valid,
        d.velocity.mean, l.velocity.valid, l.velocity.mean);
  }
  for (std::size_t k = 0; k < dw.strip_fits.size(); ++k) {
    const WaveStripFit& d = dw.strip_fits[k];
    const WaveStripFit& l = lw.strip_fits[k];
    row(std::string(to_string(d.fit.estimator)), "strip_fit", d.fit.valid, d.fit.c, l.fit.valid,
        l.fit.c);
  }
  std::cout << "  histories: max |u_lammps - u_ddem| = " << max_diff << " m over "
            << hd.particles.size() << " receivers x " << hd.time.size()
            << " samples; max |u| = " << max_u << " m (ratio " << max_diff / max_u << ")\n";
  nlohmann::json result = {
      {"wave", wave_kind},
      {"c_predicted", dw.prediction.c},
      {"speeds", rows},
      {"histories",
       {{"max_abs_difference", max_diff},
        {"max_abs_displacement", max_u},
        {"relative", max_diff / max_u},
        {"receivers", hd.particles.size()},
        {"samples", hd.time.size()},
        {"units", "m; ux and uy of every receiver at every sample"}}},
      {"export", m},
      {"provenance", prov}};
  result["export"].erase("probes");
  write_json_file(target(json_name), result);
  write_text_file(target(csv_name), csv.str());
  if (out) out->commit();
  const fs::path where = out ? fs::path(out->final_path()) : dir;
  std::cout << "  wrote " << (where / json_name).string() << ", " << (where / csv_name).string() << "\n";
  return kExitOk;
}

CLI::App* add_export(CLI::App& app, ExportArgs& args) {
  CLI::App* sub = app.add_subcommand("export", "Export a scene to another code: ddem export lammps SCENE.json -o DIR");
  sub->require_subcommand(1);
  CLI::App* lammps = sub->add_subcommand(
      "lammps", "A scene (or calibrated.json) as a LAMMPS data file, input script and README");
  lammps->add_option("input", args.input, "Scene file, or the calibrated.json of ddem calibrate")->required();
  lammps->add_option("-o,--out", args.out, "Output folder")->required();
  lammps->add_option("--tangential", args.tangential,
                     "kt > 0: refuse (default; the export is then exact) or granular (an "
                     "approximation by granular contacts, docs/lammps.md)")
      ->check(CLI::IsMember({"refuse", "granular"}));
  return sub;
}

CLI::App* add_wave_compare(CLI::App& app, WaveCompareArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "wave-compare", "Wave speeds of a LAMMPS run of an export beside ddem's: ddem wave-compare DIR");
  sub->add_option("dir", args.dir, "Folder written by ddem export lammps, after LAMMPS ran in it")->required();
  sub->add_option("--dump", args.dump, "LAMMPS dump file (default DIR/probes.dump)");
  sub->add_option("-o,--out", args.out, "Output folder (default: write into DIR)");
  return sub;
}

}  // namespace ddem::cli
