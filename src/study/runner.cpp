#include "study/runner.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <future>
#include <memory>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "core/version.hpp"

namespace ddem {
namespace {

// A built sample, or why it could not be built.

// Samples shared by the work units that need them: the first unit to ask builds it (the others
// wait for it), the last one to release it frees it. Keyed by the canonical SampleSpec.
class SampleCache {
 public:
  void expect(const SampleSpec& spec) { ++entries_[canonical(spec)].users; }
  std::shared_ptr<const BuiltSample> get(const SampleSpec& spec) {
    std::shared_future<std::shared_ptr<const BuiltSample>> f;
    std::promise<std::shared_ptr<const BuiltSample>> mine;
    bool build = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      Entry& e = entries_[canonical(spec)];
      if (!e.future.valid()) {
        e.future = mine.get_future().share();
        build = true;
      }
      f = e.future;
    }
    if (build) mine.set_value(std::make_shared<BuiltSample>(build_study_sample(spec)));
    return f.get();
  }
  void release(const SampleSpec& spec) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(canonical(spec));
    if (it != entries_.end() && --it->second.users == 0) entries_.erase(it);
  }

 private:
  struct Entry {
    std::size_t users = 0;
    std::shared_future<std::shared_ptr<const BuiltSample>> future;
  };
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

}  // namespace

BuiltSample build_study_sample(const SampleSpec& spec) {
  BuiltSample b;
  try {
    b.sample = make_sample(spec);
  } catch (const InputError& e) {
    b.problem = "rejected input: " + joined_lines(e.within("sample"));
  } catch (const NumericalError& e) {
    b.problem = std::string("numerical failure: sample: ") + e.what();
  }
  return b;
}

std::vector<std::vector<std::size_t>> work_units(const std::vector<Point>& points) {
  // Points of one sample, in study order; groups larger than a 64th of the study are cut into
  // equal chunks so that a study of few samples still keeps every thread busy. The cut depends
  // on the points alone (shards of one study agree on it whatever their job counts); the chunks
  // of one sample share one build of it (the runner's sample cache).
  std::vector<std::vector<std::size_t>> groups;
  std::map<std::string, std::size_t> by_sample;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string c = canonical(points[k].sample);
    const auto [it, fresh] = by_sample.emplace(c, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(k);
  }
  const std::size_t most = std::max<std::size_t>(1, (points.size() + 63) / 64);
  // Chunk c of every sample before chunk c + 1 of any: the threads start on different samples
  // and build them side by side, instead of queueing on the first sample's build (with one
  // point per chunk, a study of 8 samples x 5 points ran its packings one at a time).
  std::vector<std::size_t> chunks(groups.size());
  std::size_t most_chunks = 0;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    chunks[k] = (groups[k].size() + most - 1) / most;
    most_chunks = std::max(most_chunks, chunks[k]);
  }
  std::vector<std::vector<std::size_t>> units;
  for (std::size_t c = 0; c < most_chunks; ++c)
    for (std::size_t k = 0; k < groups.size(); ++k) {
      if (c >= chunks[k]) continue;
      const auto& g = groups[k];
      const std::size_t lo = g.size() * c / chunks[k], hi = g.size() * (c + 1) / chunks[k];
      units.emplace_back(g.begin() + static_cast<long>(lo), g.begin() + static_cast<long>(hi));
    }
  return units;
}

std::vector<std::vector<std::size_t>> units_to_run(const std::vector<Point>& points,
                                                   const std::set<std::string>& done,
                                                   const RunnerOptions& options,
                                                   std::size_t& skipped) {
  if (options.shards < 1 || options.shard >= options.shards)
    throw std::logic_error("run_points: shard must be in [0, shards)");
  std::vector<std::vector<std::size_t>> todo;
  const auto units = work_units(points);
  for (std::size_t u = 0; u < units.size(); ++u) {
    if (u % options.shards != options.shard) continue;
    std::vector<std::size_t> left;
    for (const std::size_t k : units[u]) {
      if (done.count(point_key(points[k])))
        ++skipped;
      else
        left.push_back(k);
    }
    if (!left.empty()) todo.push_back(std::move(left));
  }
  return todo;
}

RunnerReport run_points(const std::vector<Point>& points, const std::set<std::string>& done,
                        PointSink& sink, const RunnerOptions& options, const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  RunnerReport report;
  const auto todo = units_to_run(points, done, options, report.skipped);
  Progress prog;
  for (const auto& u : todo) prog.total += u.size();

  unsigned jobs = options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(1, todo.size())));
  report.jobs = jobs;
  SampleCache cache;
  for (const auto& u : todo) cache.expect(points[u.front()].sample);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto report_progress = [&] {  // under the mutex
    prog.at(std::chrono::duration<double>(Clock::now() - start).count());
    if (progress) progress(prog);
  };
  auto finish = [&](const Point& p, const PointOutcome& o) {
    std::lock_guard<std::mutex> lock(mutex);
    if (error) return;
    try {
      sink.record(p, point_key(p), o);
    } catch (...) {
      error = std::current_exception();  // e.g. the journal cannot be written: stop the study
      return;
    }
    ++prog.done;
    if (!o.ok) ++prog.failed;
    report_progress();
  };
  auto work = [&]() {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (error) return;
      }
      const std::size_t u = next.fetch_add(1);
      if (u >= todo.size()) return;
      const Point& first = points[todo[u].front()];
      const std::shared_ptr<const BuiltSample> built = cache.get(first.sample);
      for (const std::size_t k : todo[u]) {
        PointOutcome o;
        if (!built->problem.empty())
          o.reason = built->problem;
        else
          o = run_point(points[k], built->sample);
        finish(points[k], o);
      }
      cache.release(first.sample);
    }
  };
  // The workers run on threads of their own (one included) while this one reports the elapsed
  // time every options.heartbeat; an exception of a worker stops the study as the sink's does.
  std::condition_variable ended;
  unsigned running = jobs;
  auto worker = [&]() {
    try {
      work();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    ended.notify_all();
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < jobs; ++t) threads.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    // A heartbeat only while points are left: after the last point's own report, a worker
    // still on its way out must not repeat it (under AddressSanitizer one did, and the last two
    // reports both said done).
    while (!ended.wait_for(lock, options.heartbeat, [&] { return running == 0; }))
      if (!error && prog.done < prog.total) report_progress();
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  report.run = prog.done;
  report.failed = prog.failed;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

namespace {

// Collects outcomes by point index.
class Collect final : public PointSink {
 public:
  explicit Collect(std::size_t n) : rows(n) {}
  void record(const Point& p, const std::string& key, const PointOutcome& o) override {
    std::lock_guard<std::mutex> lock(m_);
    rows[p.index] = PointRow{key, p.coords, o.ok, o.reason, o.values, o.seconds,
                             o.revision.empty() ? std::string(git_revision()) : o.revision};
  }
  std::vector<PointRow> rows;

 private:
  std::mutex m_;
};

}  // namespace

std::vector<PointRow> run_points_in_memory(const std::vector<Point>& points,
                                           const RunnerOptions& options) {
  Collect sink(points.size());
  run_points(points, {}, sink, options);
  return std::move(sink.rows);
}

}  // namespace ddem
