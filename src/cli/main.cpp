// ddem: command-line entry point. Subcommands live in cli/<name>.cpp; this file only wires them.
//
// Exit codes (documented in README.md):
//   0 success, 1 internal error (a bug: please report), 2 invalid input, 3 numerical failure,
//   4 calibration: no model reaches the target, 5 some points of a study failed, 6 calibration:
//   the verification by direct simulation missed the target.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "study/cluster.hpp"

namespace {

int dispatch(int argc, char** argv) {
  CLI::App app{"ddem: calibrate bonded-disc DEM and DDEM models of elastic solids"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("ddem ") + ddem::version() + " (git " +
                                        ddem::git_revision() + ")");
  ddem::cli::RunArgs run_args;
  ddem::cli::SampleArgs sample_args;
  ddem::cli::ElasticArgs elastic_args;
  ddem::cli::BenchArgs bench_args;
  ddem::cli::StudyArgs study_args;
  ddem::cli::TableArgs table_args;
  ddem::cli::CalibrateArgs calibrate_args;
  ddem::cli::ExportArgs export_args;
  ddem::cli::WaveCompareArgs wave_compare_args;
  CLI::App* run = ddem::cli::add_run(app, run_args);
  CLI::App* sample = ddem::cli::add_sample(app, sample_args);
  CLI::App* elastic = ddem::cli::add_elastic(app, elastic_args);
  CLI::App* bench = ddem::cli::add_bench(app, bench_args);
  CLI::App* study = ddem::cli::add_study(app, study_args);
  CLI::App* table = ddem::cli::add_table(app, table_args);
  CLI::App* calibrate = ddem::cli::add_calibrate(app, calibrate_args);
  CLI::App* export_ = ddem::cli::add_export(app, export_args);
  CLI::App* wave_compare = ddem::cli::add_wave_compare(app, wave_compare_args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : ddem::cli::kExitInput;
  }
  return ddem::cli::run_command([&] {
    if (run->parsed()) return ddem::cli::run(run_args);
    if (sample->parsed()) return ddem::cli::sample(sample_args);
    if (elastic->parsed()) return ddem::cli::elastic(elastic_args);
    if (bench->parsed()) return ddem::cli::bench(bench_args);
    if (study->parsed()) {
      const bool merge = study->got_subcommand("merge");
      if (!merge && (study_args.study.empty() || study_args.out.empty()))
        throw ddem::InputError(ddem::Problem{"", "", "ddem study: give STUDY.json and -o DIR (or: ddem study merge DIR... -o DIR)"});
      return ddem::cli::study(study_args, merge);
    }
    if (table->parsed()) return ddem::cli::table(table_args);
    if (calibrate->parsed()) return ddem::cli::calibrate(calibrate_args, "ddem calibrate");
    if (export_->parsed()) return ddem::cli::export_lammps(export_args);
    if (wave_compare->parsed()) return ddem::cli::wave_compare(wave_compare_args);
    return ddem::cli::kExitInternal;
  });
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun (a build with DDEM_WITH_MPI), MPI starts here and ends after the command.
  try {
    ddem::cluster_init(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return ddem::cli::kExitInput;
  }
  const int code = dispatch(argc, argv);
  ddem::cluster_finalize();
  return code;
}
