#pragma once
// Study files (schemas/study.schema.json) -> typed StudySpec (study/study.hpp); the journal of a
// running study; tables (study/table.hpp) as JSON and CSV, written and read back.
//
// Reading a study: syntax -> schema (structure, types, defaults) -> semantic checks -> axes
// expanded (lists, {"linear": [a, b, n]}, {"log": [a, b, n]}) -> expand() (every axis value
// checked by study/study.cpp's check_axis_value: the one statement of each axis' range). Every
// problem is one line "FILE: /json/pointer = value: rule".
//
// The journal (DIR/journal.jsonl) is JSON Lines, append-only, one line per finished point:
//   {"key": "...", "index": N, "ok": true, "values": [...], "reason": "", "seconds": s,
//    "revision": "git revision of the build that computed it"}
// (a NaN value is null). Each line is written with one write(2) and fsync'ed before the next
// point is reported, so a killed study loses at most the point being written; a torn last line
// (no newline, or not JSON) is cut off when the journal is reopened and its point is redone.
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/interpolate.hpp"
#include "study/runner.hpp"
#include "study/table.hpp"

namespace ddem {

struct StudyInput {
  StudySpec spec;
  std::vector<Point> points;
  nlohmann::json resolved;  ///< the study with every default filled in and the axes expanded
  std::string path;
  /// The files read, the study file (read_study) then its sample file if any, as fingerprints of
  /// the bytes parsed (io/provenance.hpp).
  nlohmann::json files = nlohmann::json::array();
};

/// Reads, validates and expands a study file (InputError, one line per problem).
StudyInput read_study(const std::string& path);

/// The same from a parsed document whose relative paths resolve against base_dir; `file` names
/// it in messages.
StudyInput study_from_json(const nlohmann::json& doc, const std::string& file,
                           const std::string& base_dir);

/// The journal of a study folder.
class Journal : public PointSink {
 public:
  /// Opens (creating if needed) `path` for appending. Existing complete lines are read
  /// (records()); a torn last line is cut off (torn() says so). Lines of keys that are not
  /// among `known_keys` (if not empty) are an InputError: the journal belongs to another study.
  explicit Journal(const std::string& path);
  ~Journal() override;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::map<std::string, PointRow>& records() const { return records_; }
  bool torn() const { return torn_; }
  void record(const Point& point, const std::string& key, const PointOutcome& outcome) override;

 private:
  std::string path_;
  int fd_ = -1;
  bool torn_ = false;
  std::map<std::string, PointRow> records_;
};

/// The records of a journal file without opening it for writing (merge, inspection). A torn
/// last line is ignored.
std::map<std::string, PointRow> read_journal(const std::string& path);

/// The table of a study from journal records: every point must have a record (else InputError
/// listing how many are missing).
Table table_from_records(const StudyInput& study, const std::map<std::string, PointRow>& records);

/// Table as JSON: family, axes, columns, rows (aggregated), points, leave-one-out statistics of
/// a grid table, timing (kept apart from the values), the resolved study and provenance.
nlohmann::json table_json(const Table& table, const nlohmann::json& study,
                          const nlohmann::json& provenance, double wall_seconds, unsigned jobs);
/// Table as CSV: a "# {provenance}" first line, a header, one line per aggregated row: the axes,
/// then per column mean, _sd, _se, then n, failed, seconds.
std::string table_csv(const Table& table, const nlohmann::json& provenance);

/// The points as CSV: a "# {provenance}" first line, a header, one line per point: the axes
/// (realisation included), ok, then the values, then seconds and the failure reason (quoted).
std::string points_csv(const Table& table, const nlohmann::json& provenance);

/// Reads a table written by table_json (for queries and calibration). InputError for a file that
/// is not one.
/// fingerprint: when given, set to that of the bytes parsed (io/provenance.hpp).
Table read_table(const std::string& path, nlohmann::json* fingerprint = nullptr);

}  // namespace ddem
