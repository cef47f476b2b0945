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

}  // namespace

std::string data_dir() {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("DDEM_DATA_DIR"); env && *env) {
    if (is_dir(env)) return env;
    throw InputError(std::string("DDEM_DATA_DIR = ") + env + ": not a folder");
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "ddem" / "data";
    if (is_dir(installed)) return installed.string();
    tried.push_back(installed.string());
  }
  if (is_dir(DDEM_SOURCE_DATA_DIR)) return DDEM_SOURCE_DATA_DIR;
  tried.push_back(DDEM_SOURCE_DATA_DIR);
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
  throw InputError("ddem's data folder was not found (tried " + where +
                   "); set DDEM_DATA_DIR to the data/ folder of the ddem sources");
}

std::string data_file(const std::string& name) { return data_dir() + "/" + name; }

std::string tables_dir() {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("DDEM_TABLES_DIR"); env && *env) {
    if (is_dir(env)) return env;
    throw InputError(std::string("DDEM_TABLES_DIR = ") + env + ": not a folder");
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "ddem" / "tables";
    if (is_dir(installed)) return installed.string();
    tried.push_back(installed.string());
  }
  if (is_dir(DDEM_SOURCE_TABLES_DIR)) return DDEM_SOURCE_TABLES_DIR;
  tried.push_back(DDEM_SOURCE_TABLES_DIR);
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
  throw InputError("ddem's tables folder was not found (tried " + where +
                   "); give --tables DIR or set DDEM_TABLES_DIR (bash studies/tables/run.sh makes "
                   "the tables)");
}

}  // namespace ddem
