#include "io/output_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <system_error>

#include "core/error.hpp"
#include "io/json_file.hpp"

namespace fs = std::filesystem;

namespace ddem {
namespace {

std::string os_reason(int err) { return std::strerror(err); }

[[noreturn]] void fail(const std::string& path, const std::string& rule) {
  throw InputError(file_problem(path, rule));
}

std::string strip_slashes(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

/// The folder a path lives in ("." for a bare name).
fs::path parent_of(const fs::path& p) {
  const fs::path parent = p.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void require_folder(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (ec || !fs::exists(st)) fail(what, "its folder " + dir.string() + " does not exist");
  if (!fs::is_directory(st)) fail(what, dir.string() + " is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    fail(what, "cannot write into " + dir.string() + ": " + os_reason(errno));
}

/// Whether `path` is, or (for a folder) contains, one of `inputs`.
bool holds_input(const fs::path& path, const std::vector<std::string>& inputs) {
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(path, ec);
  if (ec) return false;
  for (const std::string& in : inputs) {
    const fs::path p = fs::weakly_canonical(in, ec);
    if (ec) continue;
    auto t = target.begin();
    auto q = p.begin();
    for (; t != target.end() && q != p.end() && *t == *q; ++t, ++q) {
    }
    if (t == target.end()) return true;  // target is p or one of its ancestors
  }
  return false;
}

/// ddem's temporary names beside an output: ".ddem-<pid>.<n><suffix>", short whatever the
/// output's own name (a legal name of 255 bytes leaves no room for a suffix): a file's
/// ".tmp" (write_text_file), a folder's ".partial" (OutputDir).
constexpr const char* kTemporaryPrefix = ".ddem-";
constexpr const char* kPartialSuffix = ".partial";
std::string temporary_beside(const fs::path& output, const std::string& suffix) {
  static std::atomic<unsigned long> counter{0};
  return (parent_of(output) / (kTemporaryPrefix + std::to_string(::getpid()) + "." +
                               std::to_string(counter++) + suffix))
      .string();
}

// The value of the marker's line "<key>: <value>" (nullopt without a marker, "" without the line).
std::optional<std::string> marker_line(const std::string& dir, const std::string& key) {
  std::error_code ec;
  const fs::path m = fs::path(dir) / kOutputMarker;
  if (!fs::is_directory(dir, ec) || !fs::is_regular_file(m, ec)) return std::nullopt;
  std::ifstream f(m, std::ios::binary);
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key + ": ", 0) == 0) return line.substr(key.size() + 2);
  return std::string();
}

// The kind its marker names ("output" for markers written before kinds existed); "" without one.
std::string folder_kind(const std::string& dir) {
  const std::optional<std::string> kind = marker_line(dir, "kind");
  if (!kind) return "";
  return kind->empty() ? "output" : *kind;
}

/// Removes the partial folders of `dir` (temporary_beside's ".partial" names whose marker's
/// "for:" line names it) left by processes no longer running, if they are ddem's (the marker
/// says kind: output).
void remove_stale_partials(const fs::path& dir) {
  const std::string prefix = kTemporaryPrefix, suffix = kPartialSuffix;
  std::error_code ec;
  for (fs::directory_iterator it(parent_of(dir), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos) continue;
    long pid = 0;
    try {
      pid = std::stol(rest.substr(0, dot));
    } catch (const std::exception&) {
      continue;
    }
    if (pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;
    const std::string p = it->path().string();
    if (folder_kind(p) != "output" || marker_line(p, "for") != dir.filename().string()) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

// `output_name`: a partial folder's final name (its marker's "for:" line), else empty.
void write_marker(const std::string& dir, const std::string& kind, const std::string& output_name = "") {
  const std::string m = dir + "/" + kOutputMarker;
  std::ofstream f(m, std::ios::binary);
  f << (kind == "output" ? "This folder was written by ddem; ddem may replace it.\n"
                         : "This folder is written by ddem, run after run; ddem keeps it.\n")
    << "kind: " << kind << "\n";
  if (!output_name.empty()) f << "for: " << output_name << "\n";
  f.close();
  if (!f) fail(m, "cannot write: " + os_reason(errno));
}

// A study or calibration folder made before markers existed: its study.json or target.json
// carries the key that ddem wrote there.
bool legacy_folder_of(const std::string& dir, const std::string& kind) {
  const char* file = kind == "study" ? "study.json" : kind == "calibration" ? "target.json" : nullptr;
  if (!file) return false;
  const std::string path = dir + "/" + file;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    return read_json_file(path).contains("ddem_" + kind + "_folder");
  } catch (const InputError&) {
    return false;
  }
}

/// Whether the text of an existing file carries ddem's provenance (JSON, or a CSV whose first
/// line is "# " + the provenance JSON).
bool written_by_ddem(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string head(1 << 16, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(f.gcount()));
  // The provenance block, where JSON files put it, is at the end: read the tail too.
  std::ifstream g(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = g.tellg();
  std::string tail;
  if (size > static_cast<std::streamoff>(head.size())) {
    const std::streamoff n = std::min<std::streamoff>(size, 1 << 16);
    g.seekg(size - n);
    tail.resize(static_cast<std::size_t>(n));
    g.read(tail.data(), n);
  }
  return head.find("\"ddem_version\"") != std::string::npos ||
         tail.find("\"ddem_version\"") != std::string::npos;
}

}  // namespace

bool is_ddem_folder(const std::string& dir) { return !folder_kind(dir).empty(); }

void claim_folder(const std::string& dir, const std::string& kind, bool create) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) fail(dir, "exists and is not a folder; give -o a new folder");
    const std::string found = folder_kind(dir);
    if (found.empty() && legacy_folder_of(dir, kind)) {
      write_marker(dir, kind);
      return;
    }
    if (found.empty())
      fail(dir, std::string("exists and was not written by ddem (no ") + kOutputMarker +
                    " inside); give -o a new folder (ddem never writes into a folder it did not make)");
    if (found != kind)
      fail(dir, "is a ddem " + found + " folder, not a " + kind + " folder; give -o a new folder");
    return;
  }
  require_folder(parent_of(fs::path(dir)), dir);
  if (!create) return;
  if (!fs::create_directory(dir, ec)) fail(dir, "cannot create the folder: " + ec.message());
  write_marker(dir, kind);
}

OutputDir::OutputDir(std::string dir, const std::vector<std::string>& inputs)
    : dir_(strip_slashes(std::move(dir))) {
  if (dir_.empty()) fail("-o", "an output folder name is required");
  const fs::path path(dir_);
  const std::string name = path.filename().string();
  if (name == "." || name == ".." || name.empty())
    fail(dir_, "name a new folder (or one ddem wrote), not . or ..");
  require_folder(parent_of(path), dir_);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      fail(dir_, "exists and is not a folder; ddem replaces only folders it wrote");
    const std::string kind = folder_kind(dir_);
    if (kind.empty())
      fail(dir_, std::string("exists and was not written by ddem (no ") + kOutputMarker +
                     " inside); choose another output folder");
    if (kind != "output")
      fail(dir_, "is a ddem " + kind + " folder, which ddem keeps; choose another output folder");
  }
  if (holds_input(path, inputs))
    fail(dir_, "holds an input of this command; choose another output folder");
  if (!fs::exists(st)) {
    // The name itself is tried first (too long for the file system, say): the partial folder's
    // short name would not show it before the move into place, at the end of the computation.
    if (::mkdir(dir_.c_str(), 0777) == 0)
      ::rmdir(dir_.c_str());
    else if (errno != EEXIST)  // EEXIST: made meanwhile by another run; commit() decides
      fail(dir_, "cannot create the output folder: " + os_reason(errno));
  }
  remove_stale_partials(path);
  partial_ = temporary_beside(path, kPartialSuffix);
  if (::mkdir(partial_.c_str(), 0777) != 0)
    fail(dir_, "cannot create the output folder (first as " + partial_ + "): " + os_reason(errno));
  write_marker(partial_, "output", name);
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(partial_, ec);
  }
}

std::string OutputDir::file(const std::string& name) const { return partial_ + "/" + name; }

void OutputDir::commit() {
  if (::renameat2(AT_FDCWD, partial_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_NOREPLACE) == 0) {
    committed_ = true;
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY)
    fail(dir_, "cannot move the finished output into place: " + os_reason(errno));
  // An older output exists: replace it only if it is still ddem's (it may have changed since the
  // check), by exchanging the two folders; the old one, now at the partial path, is removed.
  if (folder_kind(dir_) != "output")
    fail(dir_, std::string("appeared during the run and is not a ddem output folder (no ") +
                   kOutputMarker + " inside); the output is left in " + partial_);
  if (::renameat2(AT_FDCWD, partial_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0)
    fail(dir_, "cannot replace the older output: " + os_reason(errno));
  committed_ = true;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void check_output_file(const std::string& path, const std::vector<std::string>& inputs) {
  if (path.empty()) fail("-o", "an output file name is required");
  const fs::path p(path);
  if (p.filename().empty() || p.filename() == "." || p.filename() == "..")
    fail(path, "name a file, not a folder");
  require_folder(parent_of(p), path);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (!fs::exists(st)) {
    // Whether this name can be written there (its length, the folder's permissions, a
    // read-only file system), before any computation: the file is created and removed at once.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) fail(path, "cannot write: " + os_reason(errno));
    ::close(fd);
    ::unlink(path.c_str());
    return;
  }
  if (!fs::is_regular_file(st))
    fail(path, "exists and is not a regular file; ddem replaces only files it wrote");
  if (holds_input(p, inputs)) fail(path, "is an input of this command; choose another output");
  if (!written_by_ddem(path))
    fail(path, "exists and was not written by ddem (no ddem provenance in it); choose another "
               "output file");
}

void require_space(const std::string& dir, double bytes, const std::string& what) {
  struct statvfs fs_info {};
  if (::statvfs(dir.c_str(), &fs_info) != 0 && ::statvfs(parent_of(fs::path(dir)).c_str(), &fs_info) != 0)
    return;  // unknown: the writes will tell
  const double free = static_cast<double>(fs_info.f_bavail) * static_cast<double>(fs_info.f_frsize);
  if (bytes <= free) return;
  const auto text = [](double b) {  // 3 digits in the unit that fits
    static const char* const unit[] = {"bytes", "kB", "MB", "GB", "TB", "PB"};
    std::size_t k = 0;
    for (; b >= 1000 && k + 1 < std::size(unit); ++k) b /= 1000;
    char buf[48];
    std::snprintf(buf, sizeof buf, k ? "%.3g %s" : "%.0f %s", b, unit[k]);
    return std::string(buf);
  };
  fail(dir, what + " need about " + text(bytes) + "; its file system has " + text(free) + " free");
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = temporary_beside(path, ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, "cannot write: " + os_reason(errno));
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(path, "write failed: " + os_reason(err));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "write failed: " + os_reason(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "cannot write: " + os_reason(err));
  }
}

}  // namespace ddem
