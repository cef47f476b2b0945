#pragma once
// Runs the points of a study in-process on a pool of threads (design.md §7: experiments are
// library calls with typed inputs and results, no global state, safe to run in parallel).
//
// Work units: points that share a sample (equal canonical SampleSpec: the same packing, e.g.
// every kt/kn of one porosity and realisation) form one unit; a unit builds its sample once and
// runs its points in study order. Units go to the threads dynamically (the next free thread
// takes the next unit). Every outcome is a deterministic function of its point, so the results
// do not depend on the job count, the order of completion, sharding or resumption.
//
// Sharding (--shard K/N for job-array schedulers): shard K of N runs the units with
// unit index % N == K; `ddem study merge` joins the shards' journals.
//
// Each finished point goes to the PointSink at once (the journal: io/journal.*), serialised by
// the runner; a point whose key is in `done` is skipped (resume).
#include <chrono>
#include <cstddef>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "study/experiments.hpp"
#include "study/study.hpp"
#include "study/table.hpp"

namespace ddem {

/// Receives every finished point (from one thread at a time).
class PointSink {
 public:
  virtual ~PointSink() = default;
  virtual void record(const Point& point, const std::string& key, const PointOutcome& outcome) = 0;
};

struct Progress {
  std::size_t done = 0;    ///< points finished in this run (ok or failed)
  std::size_t failed = 0;  ///< of them, failed
  std::size_t total = 0;   ///< points this run has to do (not counting those already done)
  double elapsed = 0;      ///< s
  double eta = 0;          ///< s, estimated from the mean time per finished point; 0 unknown

  /// Sets elapsed, and eta from it (the local runner and the MPI one).
  void at(double seconds) {
    elapsed = seconds;
    eta = done ? elapsed / static_cast<double>(done) * static_cast<double>(total - done) : 0;
  }
};

/// Receives progress (from one thread at a time) after each point, and every
/// RunnerOptions::heartbeat while points run, so that a long point (a 1e6-disc sample takes
/// minutes) is not silence.
using ProgressFn = std::function<void(const Progress&)>;

struct RunnerOptions {
  unsigned jobs = 0;  ///< threads; 0: all cores (std::thread::hardware_concurrency)
  std::size_t shard = 0, shards = 1;
  std::chrono::milliseconds heartbeat{10000};  ///< progress at least this often while points run
};

struct RunnerReport {
  std::size_t run = 0, failed = 0, skipped = 0;
  double seconds = 0;
  unsigned jobs = 1;
};

/// A study's sample, or why it could not be built: the reason a point records ("rejected
/// input: sample/...", "numerical failure: sample: ..."). The one build of the local runner and
/// of the cluster ranks, so both record the same reasons.
struct BuiltSample {
  Sample sample;
  std::string problem;  ///< empty when built
};
BuiltSample build_study_sample(const SampleSpec& spec);

/// The work units of `points` (index lists into points): the points of one sample in study
/// order, cut into chunks; chunk c of every sample comes before chunk c + 1 of any, so that
/// threads start on different samples and build them in parallel.
std::vector<std::vector<std::size_t>> work_units(const std::vector<Point>& points);

/// The work units this shard still has to run: those with unit index % shards == shard, less the
/// points whose keys are in `done` (counted in `skipped`). Throws std::logic_error for a bad shard.
std::vector<std::vector<std::size_t>> units_to_run(const std::vector<Point>& points,
                                                   const std::set<std::string>& done,
                                                   const RunnerOptions& options,
                                                   std::size_t& skipped);

/// Runs the points of this shard whose keys are not in `done`.
RunnerReport run_points(const std::vector<Point>& points, const std::set<std::string>& done,
                        PointSink& sink, const RunnerOptions& options,
                        const ProgressFn& progress = {});

/// Runs every point in this process, without a journal, and returns the outcomes in point order
/// (for callers that need a handful of points now: calibration's verification, tests).
std::vector<PointRow> run_points_in_memory(const std::vector<Point>& points,
                                           const RunnerOptions& options);

}  // namespace ddem
