#include "io/study_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/json_file.hpp"
#include "io/output_dir.hpp"
#include "io/progress.hpp"
#include "io/provenance.hpp"
#include "study/cluster.hpp"

namespace fs = std::filesystem;

namespace ddem {
namespace {

using nlohmann::json;

// The absolute folder of a file's path (where its relative paths resolve).
std::string base_dir(const std::string& file) {
  fs::path p = fs::path(file).parent_path();
  if (p.empty()) p = ".";
  return fs::absolute(p).lexically_normal().string();
}

// Claims `dir` for `study` (io/output_dir.hpp's rule, kind "study"), or checks that it already
// holds this study; returns the digest.
std::string claim_study(const StudyInput& study, const std::string& dir, const json& prov,
                        const std::string& shard, bool fresh = false, bool extend = false) {
  const std::string digest = study_digest(study.points);
  const std::string marker = dir + "/study.json";
  claim_folder(dir, "study", true);
  std::error_code ec;
  if (fs::exists(marker, ec)) {
    const json old = read_json_file(marker);
    if (fresh) {
      // Start over: remove ddem's own files only; anything else in the folder stays.
      for (const char* name : {"journal.jsonl", "table.json", "table.csv", "points.csv", "study.json"}) {
        std::error_code rm;
        fs::remove(fs::path(dir) / name, rm);
        if (rm) throw InputError(file_problem(dir + "/" + name, std::string("cannot remove: ") + rm.message()));
      }
    } else if (old.value("digest", "") != digest && !extend) {
      throw InputError(file_problem(dir, std::string("holds another study (") + old.value("study_file", "?") +
                       ", digest " + old.value("digest", "?").substr(0, 12) +
                       "); give -o a new folder to run this one, --extend to keep the results of "
                       "the points both share, or --fresh to replace it"));
    }
    if (!fresh && old.value("digest", "") == digest) return digest;
    // --fresh, or --extend of a changed study: the folder now holds this study. With --extend the
    // journal stays: a line is a point's result by its key, whatever study listed it.
  }
  json doc = {{"ddem_study_folder", 1},
              {"study_file", study.path},
              {"base_dir", base_dir(study.path)},
              {"digest", digest},
              {"points", study.points.size()},
              {"shard", shard},
              {"study", study.resolved},
              {"provenance", prov}};
  write_json_file(marker, doc);
  return digest;
}

// An exclusive lock on the journal for the whole run: a second process is refused.
class Lock {
 public:
  explicit Lock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(file_problem(path, std::string("cannot open: ") + std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError(file_problem(path, "another ddem process is running this study folder"));
    }
  }
  ~Lock() { ::close(fd_); }
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;

 private:
  int fd_ = -1;
};

// How many of the study's recorded points each build computed (its git revision).
std::map<std::string, std::size_t> point_revisions(const StudyInput& study,
                                                   const std::map<std::string, PointRow>& records) {
  std::map<std::string, std::size_t> out;
  for (const Point& p : study.points) {
    const auto it = records.find(point_key(p));
    if (it != records.end()) ++out[it->second.revision];
  }
  return out;
}

void write_table(const StudyInput& study, const std::map<std::string, PointRow>& records,
                 const std::string& dir, json prov, double wall, unsigned jobs) {
  // The builds whose points the table holds: a resumed or merged journal can mix them.
  prov["point_revisions"] = point_revisions(study, records);
  const Table t = table_from_records(study, records);
  write_json_file(dir + "/table.json", table_json(t, study.resolved, prov, wall, jobs), 1);
  write_text_file(dir + "/table.csv", table_csv(t, prov));
  write_text_file(dir + "/points.csv", points_csv(t, prov));
}

// The other ranks' sink: rank 0 journals every point.
class NullSink : public PointSink {
 public:
  void record(const Point&, const std::string&, const PointOutcome&) override {}
};

json study_provenance(const StudyInput& study, const std::string& command) {
  return provenance(command, {{"study", study.path}, {"files", study.files}});
}

}  // namespace

StudyRunResult run_study_folder(const StudyInput& study, const std::string& dir,
                                const StudyRunOptions& o) {
  StudyRunResult res;
  res.points = study.points.size();
  // Under mpirun every rank gets here; rank 0 owns the folder and the journal, the others only
  // compute (study/cluster.hpp).
  if (cluster_rank() != 0) {
    if (!cluster_agree(false)) return res;  // rank 0 refused the folder and says why
    NullSink none;
    res.report = run_points_on_cluster(study.points, {}, none, o.runner);
    res.follower = true;
    return res;
  }
  const json prov = study_provenance(study, o.command);
  const std::string shard =
      std::to_string(o.runner.shard) + "/" + std::to_string(o.runner.shards);
  std::unique_ptr<Lock> lock;
  std::unique_ptr<Journal> journal;
  try {
    claim_study(study, dir, prov, shard, o.fresh, o.extend);
    lock = std::make_unique<Lock>(dir + "/.lock");
    journal = std::make_unique<Journal>(dir + "/journal.jsonl");
  } catch (...) {
    cluster_agree(false);
    throw;
  }
  cluster_agree(true);
  res.torn_line = journal->torn();
  std::set<std::string> done;
  for (const auto& [key, row] : journal->records())
    if (row.ok || !o.retry_failed) done.insert(key);
  ProgressPrinter printer("ddem study", o.quiet);
  res.report = run_points_on_cluster(study.points, done, *journal, o.runner,
                                     [&](const Progress& p) { printer(p); });
  for (const Point& p : study.points) {
    const auto it = journal->records().find(point_key(p));
    if (it == journal->records().end()) continue;
    ++res.recorded;
    res.failed += it->second.ok ? 0 : 1;
  }
  for (const auto& [revision, n] : point_revisions(study, journal->records()))
    if (revision != git_revision()) res.other_revisions[revision] = n;
  if (res.recorded == study.points.size()) {
    write_table(study, journal->records(), dir, prov, res.report.seconds, res.report.jobs);
    res.table_written = true;
  }
  return res;
}

StudyRunResult merge_study_folders(const std::vector<std::string>& dirs, const std::string& out,
                                   const std::string& command) {
  if (dirs.empty()) throw InputError(Problem{"", "", "ddem study merge: no study folders given"});
  std::optional<StudyInput> study;
  std::string digest;
  // The input files as the first folder's run fingerprinted them; a folder whose run read other
  // bytes (the same points: an edited description, say) is listed with its own in other_files.
  json inputs;
  std::map<std::string, PointRow> all;
  const json::json_pointer recorded("/provenance/inputs/files");
  for (const auto& d : dirs) {
    const json marker = read_json_file(d + "/study.json");
    if (!marker.contains("digest") || !marker.contains("study"))
      throw InputError(file_problem(d + "/study.json", "not a study folder of ddem"));
    if (!study) {
      study = study_from_json(marker["study"], marker.value("study_file", d + "/study.json"),
                              marker.value("base_dir", "."));
      digest = study_digest(study->points);
      inputs = {{"study", study->path},
                {"files", marker.contains(recorded) ? marker.at(recorded) : study->files},
                {"merged", dirs}};
    } else if (marker.contains(recorded) && marker.at(recorded) != inputs["files"]) {
      inputs["other_files"][d] = marker.at(recorded);
    }
    if (marker["digest"] != digest)
      throw InputError(file_problem(d, std::string("holds another study than ") + dirs.front() + " (digests differ)"));
    for (auto& [key, row] : read_journal(d + "/journal.jsonl")) {
      const auto it = all.find(key);
      if (it == all.end()) {
        all.emplace(key, row);
      } else if (it->second.ok != row.ok || it->second.values.size() != row.values.size()) {
        throw InputError(file_problem(d, std::string("point ") + key + " differs from its result in another folder"));
      }
    }
  }
  // The inputs as the shards' runs read them: the study file may have moved (folders copied
  // back from a cluster) or changed since; its points are in the folders' study.json.
  const json prov = provenance(command, inputs);
  claim_study(*study, out, prov, "merged");
  const Lock lock(out + "/.lock");
  {
    Journal journal(out + "/journal.jsonl");
    for (const Point& p : study->points) {
      const std::string key = point_key(p);
      if (journal.records().count(key)) continue;
      const auto it = all.find(key);
      if (it == all.end()) continue;
      PointOutcome o;
      o.ok = it->second.ok;
      o.reason = it->second.reason;
      o.values = it->second.values;
      o.seconds = it->second.seconds;
      o.revision = it->second.revision;
      journal.record(p, key, o);
    }
  }
  StudyRunResult res;
  res.points = study->points.size();
  const auto merged = read_journal(out + "/journal.jsonl");
  for (const Point& p : study->points) {
    const auto it = merged.find(point_key(p));
    if (it == merged.end()) continue;
    ++res.recorded;
    res.failed += it->second.ok ? 0 : 1;
  }
  for (const auto& [revision, n] : point_revisions(*study, merged))
    if (revision != git_revision()) res.other_revisions[revision] = n;
  if (res.recorded == res.points) {
    write_table(*study, merged, out, prov, 0, 0);
    res.table_written = true;
  }
  return res;
}

}  // namespace ddem
