#pragma once
// An output folder that appears whole or not at all.
//
// Files are written into "<dir>.partial"; commit() renames it to <dir> (replacing an older run).
// If the process stops before commit (error, exception, kill), <dir> is untouched; a stale
// "<dir>.partial" from a killed run is removed by the next run.
#include <string>

namespace ddem {

class OutputDir {
 public:
  explicit OutputDir(std::string dir);
  ~OutputDir();  ///< removes the partial folder unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of a file inside the (partial) folder.
  std::string file(const std::string& name) const;
  void commit();
  const std::string& final_path() const { return dir_; }

 private:
  std::string dir_, partial_;
  bool committed_ = false;
};

/// Writes `text` to `path` atomically (temporary file + rename).
void write_text_file(const std::string& path, const std::string& text);

}  // namespace ddem
