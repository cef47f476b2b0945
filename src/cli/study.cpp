// ddem study STUDY.json -o DIR [--jobs N] [--shard K/N] [--retry-failed]: runs (or resumes) a
// study into a study folder (io/study_folder.hpp); ddem study merge DIR... -o DIR joins folders.
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "io/progress.hpp"
#include "io/study_folder.hpp"
#include "study/cluster.hpp"

namespace ddem::cli {
namespace {

void parse_shard(const std::string& text, RunnerOptions& o) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no /");
    std::size_t used = 0;
    const unsigned long k = std::stoul(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("K");
    const std::string rest = text.substr(slash + 1);
    const unsigned long n = std::stoul(rest, &used);
    if (used != rest.size() || n < 1 || k >= n || n > 100000) throw std::invalid_argument("N");
    o.shard = k;
    o.shards = n;
  } catch (const std::exception&) {
    throw InputError(Problem{"--shard", text, "must be K/N with 0 <= K < N <= 100000"});
  }
}

int report(const StudyRunResult& r, const std::string& dir) {
  if (r.follower || cluster_rank() != 0) return kExitOk;  // MPI: rank 0 reports
  std::cout << "ddem study -> " << dir << ": " << r.recorded << " of " << r.points
            << " points done (" << r.report.run << " now, " << r.report.skipped
            << " from the journal" << (r.torn_line ? ", its torn last line redone" : "") << "), "
            << r.failed << " failed; " << format_duration(r.report.seconds) << " on "
            << r.report.jobs << (cluster_size() > 1 ? " MPI rank" : " thread")
            << (r.report.jobs == 1 ? "" : "s") << "\n";
  for (const auto& [revision, n] : r.other_revisions)
    std::cout << "  " << n << " point" << (n == 1 ? " was" : "s were") << " computed by another build ("
              << revision << "; this is " << git_revision()
              << "): --fresh recomputes them, provenance.point_revisions lists every build\n";
  if (r.table_written)
    std::cout << "  table: " << dir << "/table.json, " << dir << "/table.csv\n";
  else
    std::cout << "  no table yet: run the other shards and join them with ddem study merge\n";
  if (r.failed > 0) {
    std::cerr << "ddem study: " << r.failed << " point" << (r.failed == 1 ? "" : "s")
              << " failed; the reasons are in " << dir << "/journal.jsonl"
              << (r.table_written ? " and the table" : "") << "\n";
    return kExitPointsFailed;
  }
  return kExitOk;
}

}  // namespace

int study(const StudyArgs& args, bool merge) {
  if (merge) {
    const StudyRunResult r = merge_study_folders(args.merge_dirs, args.merge_out, "ddem study merge");
    return report(r, args.merge_out);
  }
  StudyRunOptions o;
  o.runner.jobs = args.jobs;
  if (!args.shard.empty()) parse_shard(args.shard, o.runner);
  o.retry_failed = args.retry_failed;
  o.fresh = args.fresh;
  o.extend = args.extend;
  if (o.fresh && o.extend) throw InputError(Problem{"", "", "ddem study: give --fresh or --extend, not both"});
  o.quiet = args.quiet;
  o.command = "ddem study " + args.study + " -o " + args.out +
              (args.shard.empty() ? "" : " --shard " + args.shard);
  const StudyInput in = read_study(args.study);
  return report(run_study_folder(in, args.out, o), args.out);
}

CLI::App* add_study(CLI::App& app, StudyArgs& args) {
  CLI::App* sub = app.add_subcommand(
      "study", "Run a study (schemas/study.schema.json) into a study folder, resumably");
  sub->add_option("study", args.study, "Study file");
  sub->add_option("-o,--out", args.out, "Study folder (created, or resumed if it holds this study)");
  sub->add_option("-j,--jobs", args.jobs, "Threads (default: all cores)");
  sub->add_option("--shard", args.shard, "Run only shard K of N (K/N, 0-based), for job arrays");
  sub->add_flag("--retry-failed", args.retry_failed, "Redo the points the journal records as failed");
  sub->add_flag("--fresh", args.fresh,
                "Start over in a study folder of this study (its journal and tables are discarded)");
  sub->add_flag("--extend", args.extend,
                "The folder holds an earlier version of this study: keep the results of the points "
                "both have, run the rest");
  sub->add_flag("-q,--quiet", args.quiet, "No progress lines");
  CLI::App* merge = sub->add_subcommand("merge", "Join study folders of one study: ddem study merge DIR... -o DIR");
  merge->add_option("dirs", args.merge_dirs, "Study folders (shards)")->required();
  merge->add_option("-o,--out", args.merge_out, "New study folder")->required();
  sub->require_subcommand(0, 1);
  return sub;
}

}  // namespace ddem::cli
