#include "study/cluster.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#ifdef DDEM_WITH_MPI
#include <mpi.h>
#endif

namespace ddem {
namespace {

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

#ifdef DDEM_WITH_MPI

namespace {

bool g_started = false;  // MPI_Init was called (the one process-wide state MPI itself has)

constexpr int kTagRequest = 1;  // worker -> master: ready for a unit (carries no data)
constexpr int kTagUnit = 2;     // master -> worker: unit indices (none: stop)
constexpr int kTagResult = 3;   // worker -> master: one point's outcome

// A point's outcome as bytes: index, ok, seconds, values, reason.
std::vector<char> pack(std::size_t index, const PointOutcome& o) {
  const std::uint64_t idx = index, nv = o.values.size(), nr = o.reason.size();
  const std::uint8_t ok = o.ok ? 1 : 0;
  std::vector<char> b(sizeof idx + sizeof ok + sizeof o.seconds + sizeof nv + nv * sizeof(double) +
                      sizeof nr + nr);
  char* p = b.data();
  auto put = [&](const void* src, std::size_t n) {
    std::memcpy(p, src, n);
    p += n;
  };
  put(&idx, sizeof idx);
  put(&ok, sizeof ok);
  put(&o.seconds, sizeof o.seconds);
  put(&nv, sizeof nv);
  put(o.values.data(), nv * sizeof(double));
  put(&nr, sizeof nr);
  put(o.reason.data(), nr);
  return b;
}

std::size_t unpack(const std::vector<char>& b, PointOutcome& o) {
  const char* p = b.data();
  auto get = [&](void* dst, std::size_t n) {
    std::memcpy(dst, p, n);
    p += n;
  };
  std::uint64_t idx = 0, nv = 0, nr = 0;
  std::uint8_t ok = 0;
  get(&idx, sizeof idx);
  get(&ok, sizeof ok);
  get(&o.seconds, sizeof o.seconds);
  get(&nv, sizeof nv);
  o.values.resize(nv);
  get(o.values.data(), nv * sizeof(double));
  get(&nr, sizeof nr);
  o.reason.assign(p, nr);
  o.ok = ok != 0;
  return idx;
}

}  // namespace

void cluster_init(int* argc, char*** argv) {
  if (g_started || !launched_by_mpirun()) return;
  // Funneled: rank 0 runs its own points on a thread of their own while its main thread makes
  // every MPI call (run_points_on_cluster), and a point may start threads (the stepper's).
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  if (provided < MPI_THREAD_FUNNELED) {
    std::fprintf(stderr, "ddem: this MPI library does not support threads (MPI_THREAD_FUNNELED)\n");
    cluster_abort(1);
  }
}

void cluster_finalize() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

void cluster_abort(int code) {
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
  // Not std::exit: rank 0 may abort with its point still running on another thread, which
  // static destructors would pull from under it.
  std::fflush(nullptr);
  std::_Exit(code);
}

int cluster_rank() {
  int r = 0;
  if (g_started) MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int cluster_size() {
  int s = 1;
  if (g_started) MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

bool cluster_agree(bool ok) {
  if (!g_started) return ok;
  int v = ok ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v == 1;
}

RunnerReport run_points_on_cluster(const std::vector<Point>& points,
                                   const std::set<std::string>& done, PointSink& sink,
                                   const RunnerOptions& options, const ProgressFn& progress) {
  if (cluster_size() == 1) return run_points(points, done, sink, options, progress);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  // Every rank derives the same units and the same to-do list (done is broadcast from rank 0).
  int n_done = static_cast<int>(done.size());
  MPI_Bcast(&n_done, 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string keys;
  for (const auto& k : done) keys += k + "\n";
  int bytes = static_cast<int>(keys.size());
  MPI_Bcast(&bytes, 1, MPI_INT, 0, MPI_COMM_WORLD);
  keys.resize(static_cast<std::size_t>(bytes));
  MPI_Bcast(keys.data(), bytes, MPI_CHAR, 0, MPI_COMM_WORLD);
  std::set<std::string> all_done;
  for (std::size_t a = 0, b; (b = keys.find('\n', a)) != std::string::npos; a = b + 1)
    all_done.insert(keys.substr(a, b - a));
  RunnerReport report;
  const auto todo = units_to_run(points, all_done, options, report.skipped);
  const int rank = cluster_rank(), size = cluster_size();
  report.jobs = static_cast<unsigned>(size);
  // Runs one unit here, handing each outcome to `emit`. A rank keeps the sample of its last
  // unit: the next chunk of that sample (dealt to it by affinity, below) reuses it.
  std::vector<std::string> sample_of(todo.size());  // canonical SampleSpec of each unit
  for (std::size_t u = 0; u < todo.size(); ++u) sample_of[u] = canonical(points[todo[u].front()].sample);
  std::string held_key;
  BuiltSample held;
  auto run_unit = [&](std::size_t u, auto&& emit) {
    if (sample_of[u] != held_key) {
      held = build_study_sample(points[todo[u].front()].sample);
      held_key = sample_of[u];
    }
    for (const std::size_t k : todo[u]) {
      PointOutcome o;
      if (!held.problem.empty())
        o.reason = held.problem;
      else
        o = run_point(points[k], held.sample);
      emit(k, o);
    }
  };
  // Rank 0 deals the undealt units of the sample a rank last got, else of the sample of the
  // first undealt unit (unit order starts every sample before continuing any): to another
  // rank all of that sample's undealt units at once (one message per sample, not per unit), to
  // itself one.
  std::vector<char> dealt(todo.size(), 0);
  std::vector<std::string> last_of(static_cast<std::size_t>(size));
  std::size_t first_undealt = 0, n_dealt = 0;
  auto deal = [&](int to) {
    std::vector<long long> out;
    if (n_dealt == todo.size()) return out;
    while (dealt[first_undealt]) ++first_undealt;
    std::string& mine = last_of[static_cast<std::size_t>(to)];
    bool any = false;
    for (std::size_t v = first_undealt; v < todo.size() && !mine.empty() && !any; ++v)
      any = !dealt[v] && sample_of[v] == mine;
    if (!any) mine = sample_of[first_undealt];
    for (std::size_t v = first_undealt; v < todo.size(); ++v)
      if (!dealt[v] && sample_of[v] == mine) {
        dealt[v] = 1;
        ++n_dealt;
        out.push_back(static_cast<long long>(v));
        if (to == 0) break;
      }
    return out;
  };

  if (rank != 0) {
    // The request for the next unit goes out before this one runs, so that rank 0 has dealt it
    // by the time it is needed.
    // Units come in batches (an empty batch: stop).
    auto receive = [&]() {
      MPI_Status st;
      MPI_Probe(0, kTagUnit, MPI_COMM_WORLD, &st);
      int count = 0;
      MPI_Get_count(&st, MPI_LONG_LONG, &count);
      std::vector<long long> batch(static_cast<std::size_t>(count));
      MPI_Recv(batch.data(), count, MPI_LONG_LONG, 0, kTagUnit, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return batch;
    };
    try {
      MPI_Send(nullptr, 0, MPI_CHAR, 0, kTagRequest, MPI_COMM_WORLD);
      std::vector<long long> batch = receive();
      while (!batch.empty()) {
        MPI_Send(nullptr, 0, MPI_CHAR, 0, kTagRequest, MPI_COMM_WORLD);
        for (const long long u : batch)
          run_unit(static_cast<std::size_t>(u), [&](std::size_t k, const PointOutcome& o) {
            std::vector<char> b = pack(k, o);
            MPI_Send(b.data(), static_cast<int>(b.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
          });
        batch = receive();
      }
    } catch (...) {
      cluster_abort(1);  // e.g. out of memory in a point: rank 0 would wait for it forever
    }
    return RunnerReport{};
  }

  // Rank 0: deal units on request, journal every result, and work between messages.
  Progress prog;
  for (const auto& u : todo) prog.total += u.size();
  int stopped = 0;
  auto last_report = Clock::now();
  auto report_progress = [&] {
    last_report = Clock::now();
    prog.at(std::chrono::duration<double>(last_report - start).count());
    if (progress) progress(prog);
  };
  auto record = [&](std::size_t k, const PointOutcome& o) {
    sink.record(points[k], point_key(points[k]), o);
    ++prog.done;
    if (!o.ok) ++prog.failed;
    report_progress();
  };
  // Answers every message waiting, then returns.
  auto serve = [&] {
    for (;;) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (!flag) return;
      if (st.MPI_TAG == kTagRequest) {
        MPI_Recv(nullptr, 0, MPI_CHAR, st.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        const std::vector<long long> batch = deal(st.MPI_SOURCE);
        if (batch.empty()) ++stopped;
        MPI_Send(batch.data(), static_cast<int>(batch.size()), MPI_LONG_LONG, st.MPI_SOURCE, kTagUnit,
                 MPI_COMM_WORLD);
      } else {
        int count = 0;
        MPI_Get_count(&st, MPI_CHAR, &count);
        std::vector<char> b(static_cast<std::size_t>(count));
        MPI_Recv(b.data(), count, MPI_CHAR, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        PointOutcome o;
        const std::size_t k = unpack(b, o);
        record(k, o);
      }
    }
  };
  // Rank 0's own unit runs on a thread while this one answers the other ranks, journals the
  // outcomes (its own unit's as they come) and reports progress every options.heartbeat, so a
  // long point here neither keeps a rank waiting for work nor leaves the study silent; so it
  // does after its last unit, until the other ranks' points are in. Polled (2 ms): a blocking
  // probe would give no heartbeat (and spins in OpenMPI).
  auto tend = [&] {
    serve();
    if (prog.done < prog.total && Clock::now() - last_report >= options.heartbeat) report_progress();
  };
  const auto poll = std::chrono::milliseconds(2);
  auto run_own_unit = [&](std::size_t u) {
    std::mutex mutex;
    std::vector<std::pair<std::size_t, PointOutcome>> finished;
    bool ended = false;
    std::exception_ptr error;
    std::thread worker([&] {
      try {
        run_unit(u, [&](std::size_t k, const PointOutcome& o) {
          const std::lock_guard<std::mutex> lock(mutex);
          finished.emplace_back(k, o);
        });
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ended = true;
    });
    try {
      for (bool last = false; !last;) {
        std::vector<std::pair<std::size_t, PointOutcome>> now;
        {
          const std::lock_guard<std::mutex> lock(mutex);
          now.swap(finished);
          last = ended;
        }
        for (const auto& [k, o] : now) record(k, o);
        tend();
        if (!last) std::this_thread::sleep_for(poll);
      }
    } catch (...) {
      cluster_abort(1);  // as below, with the worker (whose state is this frame's) still running
    }
    worker.join();
    if (error) std::rethrow_exception(error);
  };
  try {
    for (;;) {
      serve();
      const std::vector<long long> mine = deal(0);
      if (mine.empty()) break;
      run_own_unit(static_cast<std::size_t>(mine.front()));
    }
    while (stopped < size - 1 || prog.done < prog.total) {
      tend();
      std::this_thread::sleep_for(poll);
    }
  } catch (...) {
    cluster_abort(1);  // e.g. the journal cannot be written: no rank may go on
  }
  report.run = prog.done;
  report.failed = prog.failed;
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

#else  // no MPI in this build

void cluster_init(int*, char***) {
  if (launched_by_mpirun())
    throw std::runtime_error(
        "this ddem was built without MPI (cmake -DDDEM_WITH_MPI=ON): run it without mpirun");
}
void cluster_finalize() {}
void cluster_abort(int code) { std::exit(code); }
int cluster_rank() { return 0; }
int cluster_size() { return 1; }
bool cluster_agree(bool ok) { return ok; }
RunnerReport run_points_on_cluster(const std::vector<Point>& points,
                                   const std::set<std::string>& done, PointSink& sink,
                                   const RunnerOptions& options, const ProgressFn& progress) {
  return run_points(points, done, sink, options, progress);
}

#endif

}  // namespace ddem
