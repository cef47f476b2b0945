#pragma once
// A study's output folder: what `ddem study` and `ddem study merge` write and resume.
//
//   DIR/.ddem-output   marks DIR as ddem's (kind: study; io/output_dir.hpp's claim_folder)
//   DIR/study.json     the resolved study, its digest (the keys of all its points), the shard,
//                      provenance: it makes DIR a study folder of this study (and no other)
//   DIR/journal.jsonl  one line per finished point (io/study_json.hpp), fsync'ed
//   DIR/table.json     the table (when every point has a result), with provenance and timing
//   DIR/table.csv      the same for people and spreadsheets (one row per grid point)
//   DIR/points.csv     one row per point (every realisation), for plots of the scatter
//
// Rules: DIR is claimed by claim_folder (created with its marker, or an existing study folder of
// ddem); an existing DIR is resumed only if its study.json holds the same study (same digest), otherwise it is an input error naming it
// (a folder ddem did not make for this study is never written to) unless --extend (keep the
// results of the points the two studies share) or --fresh (start over) is given. One process at a time: the
// journal is locked (flock) for the run. Tables are written to a temporary file and renamed, so
// a kill never leaves half a table.
#include <map>
#include <string>
#include <vector>

#include "io/study_json.hpp"

namespace ddem {

struct StudyRunOptions {
  RunnerOptions runner;
  bool retry_failed = false;  ///< redo points whose journal line records a failure
  /// Start over: an existing study folder of this study loses its journal and tables first
  /// (only ddem's own files are removed; any other file in it is left alone).
  bool fresh = false;
  /// The folder holds an earlier version of this study (e.g. fewer axis values): keep the
  /// results of the points both have (journal lines are results by point key) and run the rest.
  bool extend = false;
  bool quiet = false;         ///< no progress lines
  std::string command;        ///< for provenance
};

struct StudyRunResult {
  RunnerReport report;
  std::size_t points = 0;      ///< points of the study
  std::size_t recorded = 0;    ///< with a journal line now
  std::size_t failed = 0;      ///< recorded as failed
  bool table_written = false;  ///< every point has a result: table.json and table.csv written
  bool torn_line = false;      ///< the journal's torn last line was cut off (its point redone)
  bool follower = false;       ///< an MPI rank other than 0: it computed, rank 0 reports
  /// Recorded points computed by other builds than this one (git revision -> count): a journal
  /// resumed or merged across builds. The table's provenance lists every build (point_revisions).
  std::map<std::string, std::size_t> other_revisions;
};

/// Runs (or resumes) `study` into folder `dir`.
StudyRunResult run_study_folder(const StudyInput& study, const std::string& dir,
                                const StudyRunOptions& options);

/// Joins the journals of study folders of one study (shards, or runs on several machines) into
/// a new folder `out` (same rules as above) and writes its table.
StudyRunResult merge_study_folders(const std::vector<std::string>& dirs, const std::string& out,
                                   const std::string& command);

}  // namespace ddem
