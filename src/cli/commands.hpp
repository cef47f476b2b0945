#pragma once
// Subcommands of the ddem executable: each registers its options into an args struct owned by
// main() and runs from it.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ddem::cli {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitInput = 2;
constexpr int kExitNumerical = 3;
constexpr int kExitInfeasible = 4;  ///< calibration: no model reaches the target
constexpr int kExitPointsFailed = 5;  ///< a study finished, but some of its points failed
/// calibration: the answer is written, but the verification by direct simulation missed the
/// target's tolerances (the verdict line and calibrated.json say which check).
constexpr int kExitVerificationFailed = 6;

/// Runs a command and maps its errors to the exit codes above (one line per input problem on
/// stderr): the one place that decides them, for every executable.
int run_command(const std::function<int()>& command);

struct RunArgs {
  std::string scene;
  std::string out;
  bool quiet = false;
  bool check = false;  ///< validate and prepare only; write nothing
  int threads = 0;     ///< > 0: overrides the scene's time.threads
};
CLI::App* add_run(CLI::App& app, RunArgs& args);  ///< ddem run SCENE.json [-o DIR]
int run(const RunArgs& args);

struct SampleArgs {
  std::string scene;
  std::string out;
};
CLI::App* add_sample(CLI::App& app, SampleArgs& args);  ///< ddem sample SCENE.json -o FILE
int sample(const SampleArgs& args);

struct ElasticArgs {
  std::string scene;
  std::string out;
};
CLI::App* add_elastic(CLI::App& app, ElasticArgs& args);  ///< ddem elastic SCENE.json [-o FILE]
int elastic(const ElasticArgs& args);

struct StudyArgs {
  std::string study;
  std::string out;
  unsigned jobs = 0;
  std::string shard;  ///< "K/N"
  bool retry_failed = false;
  bool fresh = false;
  bool extend = false;
  bool quiet = false;
  // ddem study merge DIR... -o OUT
  std::vector<std::string> merge_dirs;
  std::string merge_out;
};
/// ddem study STUDY.json -o DIR [--jobs N] [--shard K/N]; ddem study merge DIR... -o DIR
CLI::App* add_study(CLI::App& app, StudyArgs& args);
int study(const StudyArgs& args, bool merge);

struct TableArgs {
  std::string table;
  std::vector<std::pair<std::string, double>> at;  ///< axis values of the query
  std::string points;  ///< --points: a CSV of query points (empty: the one point of `at`)
  std::vector<std::string> columns;
  bool loo = false;  ///< `table loo` (else `table query`)
  std::size_t worst = 0;  ///< `table loo --worst N`: list the N nodes of largest error / sd
};
/// ddem table query TABLE.json --kt-over-kn 0.3 ... [--column NAME];
/// ddem table loo TABLE.json [--column NAME]
CLI::App* add_table(CLI::App& app, TableArgs& args);
int table(const TableArgs& args);

struct CalibrateArgs {
  std::string target;
  std::string out;
  std::string tables;  ///< empty: core/data_dir.hpp's tables_dir()
  bool no_verify = false;
  unsigned jobs = 0;
  bool quiet = false;
};
/// ddem calibrate TARGET.json -o DIR [--tables DIR] [--no-verify] [--jobs N] [-q]
CLI::App* add_calibrate(CLI::App& app, CalibrateArgs& args);
/// The same options on an app of its own (the ddem-calibrate executable).
CLI::App* add_calibrate_options(CLI::App& app, CalibrateArgs& args);
/// `program` names the command in messages ("ddem calibrate", "ddem-calibrate").
int calibrate(const CalibrateArgs& args, const std::string& program);

struct BenchArgs {
  std::string seed_sample;  ///< empty: data/seed682.json of ddem's data folder
  std::string out;
  double seconds = 2.0;
  bool quick = false;
  bool static_only = false;  ///< only the static path rows
  bool strain_schemes = false;  ///< only the DDEM step cost by strain scheme (5e4 discs)
};
CLI::App* add_bench(CLI::App& app, BenchArgs& args);  ///< ddem bench [...]
int bench(const BenchArgs& args);

struct ExportArgs {
  std::string input;  ///< a scene, or the calibrated.json of ddem calibrate
  std::string out;
  std::string tangential = "refuse";  ///< kt > 0: "refuse" or "granular" (io/lammps_export.hpp)
};
/// ddem export lammps SCENE_OR_CALIBRATED.json -o DIR
CLI::App* add_export(CLI::App& app, ExportArgs& args);
int export_lammps(const ExportArgs& args);

struct WaveCompareArgs {
  std::string dir;   ///< folder of ddem export lammps, after LAMMPS ran in it
  std::string dump;  ///< empty: DIR/probes.dump
  std::string out;   ///< empty: write into dir
};
/// ddem wave-compare DIR [--dump FILE] [-o OUT]
CLI::App* add_wave_compare(CLI::App& app, WaveCompareArgs& args);
int wave_compare(const WaveCompareArgs& args);

}  // namespace ddem::cli
