// ddem run SCENE.json [-o DIR]: one explicit dynamic run, outputs written whole or not at all.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "io/json_file.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/progress.hpp"
#include "io/scene_json.hpp"
#include "io/vtk.hpp"

namespace ddem::cli {
namespace {

class Writer final : public SceneObserver {
 public:
  // snapshots: how many the run writes; history_bytes: what the CSV histories written after them
  // take at most.
  Writer(const OutputDir& dir, const VtkOptions& vtk, bool csv, bool quiet, std::size_t snapshots,
         double history_bytes)
      : dir_(dir), vtk_(vtk), csv_(csv), quiet_(quiet), snapshots_(snapshots), history_bytes_(history_bytes) {}
  void snapshot(const System& s, std::size_t index) override {
    char name[64];
    std::snprintf(name, sizeof name, "snapshot_%04zu.vtp", index);
    const std::string vtp = vtp_snapshot(s, vtk_);
    std::string csv;
    if (csv_) {
      std::ostringstream o;
      o.precision(10);
      o << "# t = " << s.time << " s\nx,y,r,ux,uy,vx,vy\n";
      for (std::size_t i = 0; i < s.n_particles(); ++i)
        o << s.x0[i] << "," << s.y0[i] << "," << s.r[i] << "," << s.x[i] - s.x0[i] << ","
          << s.y[i] - s.y0[i] << "," << s.full_vx(i) << "," << s.full_vy(i) << "\n";
      csv = o.str();
    }
    // This snapshot's size times the number still to write, and the histories: the disk must
    // hold them (a 1e6-disc sample takes ~0.25 GB a snapshot, and 10000 are allowed).
    const std::size_t left = snapshots_ - index, bytes = vtp.size() + csv.size();
    require_space(dir_.final_path(), static_cast<double>(bytes) * static_cast<double>(left) + history_bytes_,
                  "the " + std::to_string(left) + " snapshots still to write (" + std::to_string(bytes) +
                      " bytes this one) and the histories");
    write_text_file(dir_.file(name), vtp);
    entries.emplace_back(s.time, name);
    if (csv_) {
      std::snprintf(name, sizeof name, "snapshot_%04zu.csv", index);
      write_text_file(dir_.file(name), csv);
    }
  }
  void progress(std::int64_t step, std::int64_t total) override {
    if (quiet_) return;
    std::cerr << "ddem run: step " << step << " / " << total << " ("
              << (100 * step) / std::max<std::int64_t>(1, total) << " %)\n";
  }
  std::vector<std::pair<double, std::string>> entries;

 private:
  const OutputDir& dir_;
  VtkOptions vtk_;
  bool csv_, quiet_;
  std::size_t snapshots_;
  double history_bytes_;
};

std::string default_out(const std::string& scene) {
  return std::filesystem::path(scene).stem().string() + "-out";
}

}  // namespace

int run(const RunArgs& args) {
  // Both count their 2 s from here, the command's start.
  const ProgressLine sample_progress = args.quiet ? ProgressLine{} : late_progress("ddem run: sample");
  const ProgressLine step_progress = args.quiet ? ProgressLine{} : late_progress("ddem run: critical time step");
  SceneInput in = read_scene(args.scene, sample_progress);
  if (args.threads > 0) {
    in.scene.threads = args.threads;
    in.resolved["time"]["threads"] = args.threads;  // the echoed input says what ran
  }
  in.scene.critical_step.progress = step_progress;
  // The output folder is checked (and its partial folder made) before any computation; --check
  // writes nothing.
  std::optional<OutputDir> out;
  if (!args.check) out.emplace(args.out.empty() ? default_out(args.scene) : args.out, fingerprint_paths(in.files));
  const VtkOptions vtk{in.resolved["outputs"]["vtk_bonds"], in.resolved["outputs"]["particle_strain"]};
  // A wave test's plan prepares the scene (one System, one critical step); a plain run
  // prepares it directly.
  std::optional<WaveTest> test;
  std::optional<WavePlan> plan;
  std::optional<PreparedScene> plain;
  try {
    if (in.wave) {
      test.emplace(WaveTest{in.scene, *in.wave});
      plan.emplace(plan_wave(*test));
    } else {
      plain.emplace(prepare_scene(std::move(in.scene)));
    }
  } catch (const InputError& e) {
    throw e.in_file(args.scene);
  }
  PreparedScene& prepared = plan ? plan->prepared : *plain;
  for (const auto& w : prepared.warnings) std::cerr << args.scene << ": warning: " << w.line() << "\n";
  if (args.check) {
    std::cout << args.scene << ": valid; " << prepared.system->n_particles() << " particles, "
              << prepared.system->n_bonds() << " bonds, dt " << prepared.dt << " s (dt_cr "
              << prepared.critical.dt_cr << " s), " << prepared.steps << " steps\n";
    return kExitOk;
  }
  // The histories are written at the end, as CSV: at most 20 characters a double (12 digits).
  const double history_bytes = 2.5 * prepared.history_bytes;
  require_space(out->final_path(), history_bytes, "the probe and energy histories");
  Writer writer(*out, vtk, in.resolved["outputs"]["snapshot_csv"], args.quiet, prepared.snapshot_steps.size(),
                history_bytes);
  std::optional<WaveResult> wave;
  if (plan) {
    try {
      wave = measure_wave(*test, *plan, run_scene(prepared, &writer));
    } catch (const InputError& e) {
      throw e.in_file(args.scene);
    }
  }
  const SceneResult result = wave ? wave->run : run_scene(prepared, &writer);

  const nlohmann::json prov = provenance("ddem run " + args.scene, {{"files", in.files}});
  nlohmann::json resolved = in.resolved;
  resolved["derived"] = {{"kt", prepared.scene.material.kt},
                         {"dt", prepared.dt},
                         {"dt_cr", prepared.critical.dt_cr},
                         {"steps", prepared.steps},
                         {"n_fixed", prepared.scene.sample.fixed.size()},
                         {"probe_particles", prepared.probe_particles},
                         {"sample_origin", prepared.scene.sample.origin}};
  resolved["provenance"] = prov;
  write_json_file(out->file("scene.resolved.json"), resolved);
  nlohmann::json summary = summary_json(result);
  summary["provenance"] = prov;
  write_json_file(out->file("summary.json"), summary);
  if (!result.probes.particles.empty())
    write_text_file(out->file("probes.csv"), probes_csv(result.probes));
  if (!result.energy.empty()) write_text_file(out->file("energy.csv"), energy_csv(result.energy));
  if (!writer.entries.empty()) write_text_file(out->file("snapshots.pvd"), pvd_collection(writer.entries));
  if (wave) {
    nlohmann::json wj = wave_json(*wave);
    wj["provenance"] = prov;
    write_json_file(out->file("wave.json"), wj);
  }
  out->commit();

  std::cout << "ddem run " << args.scene << " -> " << out->final_path() << "\n"
            << "  particles " << result.stats.n_particles << ", bonds " << result.stats.n_bonds
            << ", porosity " << result.stats.porosity << ", Z " << result.stats.mean_coordination
            << "\n"
            << "  kernel " << result.kernel << ", dt " << result.dt << " s = "
            << result.dt / result.critical.dt_cr << " dt_cr (dt_cr " << result.critical.dt_cr
            << " s, " << result.critical.method << ")\n"
            << "  steps " << result.steps << ", wall " << result.wall_seconds << " s, "
            << result.particle_steps_per_second << " particle-steps/s, "
            << result.bytes_per_particle << " bytes/particle\n";
  if (result.final_energy)
    std::cout << "  full-step energy initial " << result.initial_energy->total() << " J, final "
              << result.final_energy->total() << " J\n";
  if (result.final_invariant)
    std::cout << "  leapfrog invariant ("
              << (result.invariant_not_conserved.empty() ? "conserved"
                                                          : "not conserved: " + result.invariant_not_conserved)
              << ") initial " << *result.initial_invariant << " J, final "
              << *result.final_invariant << " J\n";
  if (wave) {
    const WavePrediction& p = wave->prediction;
    std::cout << "  wave test (" << (p.component == Axis::y ? "shear" : "longitudinal")
              << "): predicted c " << p.c << " m/s (strip moduli, rho " << p.bulk_density
              << "), kinematic " << p.c_kinematic << " m/s\n";
    for (const WaveEstimate& e : wave->estimates)
      std::printf("    %-18s %-9s c = %9.2f +- %7.2f m/s  (%zu pairs)  error %+7.2f %%\n",
                  std::string(to_string(e.estimator)).c_str(), e.bands ? "bands" : "particles",
                  e.velocity.mean, e.velocity.stddev, e.velocity.n_valid, 100 * e.error);
    for (const WaveStripFit& f : wave->strip_fits)
      std::printf("    %-18s %-9s c = %9.2f +- %7.2f m/s  (%zu bands) error %+7.2f %% (whole %+7.2f %%)\n",
                  std::string(to_string(f.fit.estimator)).c_str(), "strip fit", f.fit.c,
                  f.fit.c_stderr, f.fit.n_used, 100 * f.error, 100 * f.error_whole);
    std::cout << "  (errors against the material between the receivers; whole strip: "
              << p.c << " m/s)\n";
  }
  return kExitOk;
}

CLI::App* add_run(CLI::App& app, RunArgs& args) {
  CLI::App* sub = app.add_subcommand("run", "Run a scene: ddem run SCENE.json [-o DIR]");
  sub->add_option("scene", args.scene, "Scene file (schemas/scene.schema.json)")->required();
  sub->add_option("-o,--out", args.out, "Output folder (default: <scene name>-out)");
  sub->add_flag("-q,--quiet", args.quiet, "No progress lines");
  sub->add_option("--threads", args.threads,
                  "Threads of the stepper (default: the scene's time.threads, else 1); results "
                  "are bit-identical for any count")
      ->check(CLI::Range(1, 256));
  sub->add_flag("--check", args.check,
                "Only validate the scene and build its sample (exit 0 or 2); write nothing");
  return sub;
}

}  // namespace ddem::cli
