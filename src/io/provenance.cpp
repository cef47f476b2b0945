#include "io/provenance.hpp"

#include <unistd.h>

#include <ctime>
#include <fstream>
#include <sstream>

#include "core/digest.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

namespace ddem {
namespace {
std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      if (p != std::string::npos) return line.substr(p + 2);
    }
  return "unknown";
}
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}
std::string host() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}
}  // namespace

nlohmann::json provenance(const std::string& command, const nlohmann::json& inputs) {
  return {{"ddem_version", version()},
          {"git_revision", git_revision()},
          {"date_utc", utc_now()},
          {"host", host()},
          {"cpu", cpu_model()},
          {"cores", sysconf(_SC_NPROCESSORS_ONLN)},
          {"command", command},
          {"inputs", inputs}};
}

nlohmann::json file_fingerprint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << f.rdbuf();
  if (!f && !f.eof()) throw InputError(file_problem(path, "cannot read it for its fingerprint"));
  return fingerprint_of(path, bytes.str());
}

nlohmann::json fingerprint_of(const std::string& path, std::string_view bytes) {
  return {{"path", path}, {"bytes", bytes.size()}, {"sha256", sha256_hex(bytes)}};
}

std::vector<std::string> fingerprint_paths(const nlohmann::json& prints) {
  std::vector<std::string> out;
  for (const auto& p : prints) out.push_back(p.at("path").get<std::string>());
  return out;
}

}  // namespace ddem
