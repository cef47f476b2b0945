#include "core/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "core/error.hpp"

#ifndef DDEM_SOURCE_TABLES_DIR
#error "DDEM_SOURCE_TABLES_DIR must name the source tree's results/tables folder (src/CMakeLists.txt)"
#endif
#ifndef DDEM_SOURCE_DATA_DIR
#error "DDEM_SOURCE_DATA_DIR must name the source tree's data/ folder (set by src/CMakeLists.txt)"
#endif

namespace fs = std::filesystem;

namespace ddem {
namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// The source tree's folder relative to the working folder when it lies inside it (what
// provenance and messages then show: "results/tables/phi-dem.json", not the path of the machine
// that ran it), else as it is.
std::string shown(const std::string& source) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (ec) return source;
  const fs::path rel = fs::path(source).lexically_relative(cwd);
  if (rel.empty() || *rel.begin() == "..") return source;
  return rel.string();
}

// The first of: $env (which must then exist), <prefix>/share/ddem/<share> of an installed ddem,
// the source tree's `source` folder. `hint` ends the message when none exists.
std::string find_dir(const char* env_name, const char* share, const char* source,
                     const std::string& hint) {
  std::vector<std::string> tried;
  if (const char* env = std::getenv(env_name); env && *env) {
    if (is_dir(env)) return env;
    throw InputError(Problem{env_name, env, "not a folder"});
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "ddem" / share;
    if (is_dir(installed)) return installed.string();
    tried.push_back(installed.string());
  }
  if (is_dir(source)) return shown(source);
  tried.push_back(source);
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
  throw InputError(Problem{"", "", std::string("ddem's ") + share + " folder was not found (tried " + where + "); " + hint});
}

}  // namespace

std::string data_dir() {
  return find_dir("DDEM_DATA_DIR", "data", DDEM_SOURCE_DATA_DIR,
                  "set DDEM_DATA_DIR to the data/ folder of the ddem sources");
}

std::string data_file(const std::string& name) { return data_dir() + "/" + name; }

std::string tables_dir() {
  return find_dir("DDEM_TABLES_DIR", "tables", DDEM_SOURCE_TABLES_DIR,
                  "give --tables DIR or set DDEM_TABLES_DIR (bash studies/tables/run.sh makes the "
                  "tables)");
}

}  // namespace ddem
