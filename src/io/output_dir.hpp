#pragma once
// Outputs that appear whole or not at all, and never at the expense of someone else's data.
//
// Rules (the one place that decides them; every subcommand that writes goes through here):
//  * An output folder is created new, or replaces an existing folder only if ddem wrote it: ddem
//    puts a marker file (kOutputMarker) into every folder it creates. Anything else at that path
//    (a file, a folder without the marker, a folder holding one of the command's inputs) is an
//    input error naming the path, raised when the OutputDir is constructed: before computing.
//  * Files are written into a partial folder beside it with a unique short name,
//    ".ddem-<pid>.<n>.partial" (so an output name of any legal length works), whose marker names
//    the output it is for; commit() moves it into place atomically (rename without
//    replacing when <dir> is new, an exchange of the two folders when it replaces ddem's older
//    output). Two runs writing to one path concurrently each commit a whole folder; the last one
//    wins, the results are never mixed. An uncommitted partial folder is removed by its
//    destructor; the partial folders of killed processes (their pid no longer running) are removed
//    by the next run into the same path (the one their marker names). Nothing but ddem's own
//    marked folders is ever deleted.
//  * A single output file (`-o FILE`) may replace an existing file only if ddem wrote it (its
//    text carries ddem's provenance, see io/provenance.hpp) and it is none of the inputs.
//  * Folders that ddem keeps writing into across runs (a study's journal, a calibration's cached
//    tables) are claimed with claim_folder: created with the marker, or reused only if their
//    marker names the same kind. OutputDir never replaces them (their marker's kind is not
//    "output"), so a typo in -o cannot delete a study's journal.
//  * Failures of the environment (missing or unwritable folder, disk full, a name too long) are
//    input errors carrying the path and the operating system's reason (exit 2).
#include <string>
#include <vector>

namespace ddem {

/// The marker file in every folder ddem creates. Its second line names the folder's kind:
/// "kind: output" (OutputDir), "kind: study", "kind: calibration".
inline constexpr const char* kOutputMarker = ".ddem-output";

class OutputDir {
 public:
  /// Checks `dir` against the rules above (`inputs`: the command's input files, which the folder
  /// must not hold) and creates the partial folder. Throws InputError.
  explicit OutputDir(std::string dir, const std::vector<std::string>& inputs = {});
  ~OutputDir();  ///< removes the partial folder unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of a file inside the (partial) folder.
  std::string file(const std::string& name) const;
  /// Moves the partial folder into place (see above).
  void commit();
  const std::string& final_path() const { return dir_; }

 private:
  std::string dir_, partial_;
  bool committed_ = false;
};

/// Whether `dir` is a folder ddem created (it holds the marker), of any kind.
bool is_ddem_folder(const std::string& dir);

/// Claims `dir` as a folder of `kind` that ddem writes into in place: an existing folder must
/// hold the marker of that kind (folders made before markers existed are recognised by their
/// study.json or target.json and get the marker); a new one is created, with the marker, when
/// `create` (otherwise only its parent is checked: a check before computing). Throws InputError.
void claim_folder(const std::string& dir, const std::string& kind, bool create);

/// Checks that `path` may be written as a single output file: its folder exists, and if the
/// file exists it is a regular file that ddem wrote and none of `inputs`. Throws InputError.
void check_output_file(const std::string& path, const std::vector<std::string>& inputs = {});

/// Checks that the file system holding `dir` (or its parent folder, for a folder not made yet)
/// has `bytes` free for `what` (e.g. "the 10000 snapshots"), so that a run whose outputs cannot
/// fit stops at its start instead of when the disk fills. Throws InputError naming dir, the need
/// and what is free.
void require_space(const std::string& dir, double bytes, const std::string& what);

/// Writes `text` to `path` atomically (a uniquely named temporary file beside it, flushed, then
/// renamed). Throws InputError with the path and the OS reason when the environment fails.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace ddem
