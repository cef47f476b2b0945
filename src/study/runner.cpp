#include "study/runner.hpp"

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"

namespace ddem {
namespace {

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "; ") + l;
  return out;
}

}  // namespace

std::vector<std::vector<std::size_t>> work_units(const std::vector<Point>& points) {
  std::vector<std::vector<std::size_t>> units;
  std::map<std::string, std::size_t> by_sample;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string c = canonical(points[k].sample);
    const auto [it, fresh] = by_sample.emplace(c, units.size());
    if (fresh) units.emplace_back();
    units[it->second].push_back(k);
  }
  return units;
}

RunnerReport run_points(const std::vector<Point>& points, const std::set<std::string>& done,
                        PointSink& sink, const RunnerOptions& options, const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  if (options.shards < 1 || options.shard >= options.shards)
    throw std::logic_error("run_points: shard must be in [0, shards)");
  const auto start = Clock::now();
  // This shard's units, keeping only the points still to do.
  std::vector<std::vector<std::size_t>> todo;
  RunnerReport report;
  const auto units = work_units(points);
  for (std::size_t u = 0; u < units.size(); ++u) {
    if (u % options.shards != options.shard) continue;
    std::vector<std::size_t> left;
    for (const std::size_t k : units[u]) {
      if (done.count(point_key(points[k])))
        ++report.skipped;
      else
        left.push_back(k);
    }
    if (!left.empty()) todo.push_back(std::move(left));
  }
  Progress prog;
  for (const auto& u : todo) prog.total += u.size();

  unsigned jobs = options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(1, todo.size())));
  report.jobs = jobs;
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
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
    prog.elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    prog.eta = prog.done ? prog.elapsed / static_cast<double>(prog.done) *
                               static_cast<double>(prog.total - prog.done)
                         : 0;
    if (progress) progress(prog);
  };
  auto worker = [&]() {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (error) return;
      }
      const std::size_t u = next.fetch_add(1);
      if (u >= todo.size()) return;
      const Point& first = points[todo[u].front()];
      Sample sample;
      std::string sample_problem;
      try {
        sample = make_sample(first.sample);
      } catch (const InputError& e) {
        sample_problem = "rejected input: sample: " + join(e.problems());
      } catch (const NumericalError& e) {
        sample_problem = std::string("numerical failure: sample: ") + e.what();
      }
      for (const std::size_t k : todo[u]) {
        PointOutcome o;
        if (!sample_problem.empty())
          o.reason = sample_problem;
        else
          o = run_point(points[k], sample);
        finish(points[k], o);
      }
    }
  };
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (unsigned t = 0; t < jobs; ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }
  if (error) std::rethrow_exception(error);
  report.run = prog.done;
  report.failed = prog.failed;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace ddem
