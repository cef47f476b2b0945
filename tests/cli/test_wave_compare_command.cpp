// `ddem wave-compare DIR` reads back the export.json that `ddem export lammps` wrote: an edited
// or damaged manifest is an input error (one line naming the file and key, exit 2), never an
// internal error.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Outcome {
  int exit_code;
  std::vector<std::string> err_lines;
};

Outcome ddem(const std::string& args, const fs::path& scratch) {
  const fs::path err = scratch / "stderr.txt";
  const std::string cmd = std::string(DDEM_BINARY) + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Outcome o{WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}};
  std::istringstream lines(read(err));
  for (std::string l; std::getline(lines, l);) o.err_lines.push_back(l);
  return o;
}
}  // namespace

TEST_CASE("wave-compare: a damaged export.json is one input-error line naming it, exit 2") {
  const fs::path scratch = fs::temp_directory_path() / ("ddem-test-wave-compare-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  const fs::path scene = scratch / "scene.json", exported = scratch / "export";
  fs::copy_file(fs::path(DDEM_SOURCE_DIR) / "tests/data/bad/export/ok.json", scene);
  REQUIRE(ddem("export lammps " + scene.string() + " -o " + exported.string(), scratch).exit_code == 0);
  const json manifest = json::parse(read(exported / "export.json"));

  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"scene a number", [](json& m) { m["scene"] = 5; }, "/scene = 5: must be a string"},
      {"probes missing", [](json& m) { m.erase("probes"); }, "/probes: missing required key"},
      {"probes a string", [](json& m) { m["probes"] = "x"; }, "/probes = \"x\": must be an array"},
      {"steps missing", [](json& m) { m.erase("steps"); }, "/steps: missing required key"},
      {"dt a string", [](json& m) { m["dt"] = "fast"; }, "/dt = \"fast\": must be a number"},
      {"wave a string", [](json& m) { m["wave"] = "yes"; }, "/wave = \"yes\": must be a boolean"},
      {"scene_as_given a list", [](json& m) { m["scene_as_given"] = json::array(); }, "/scene_as_given = []: must be a string"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const fs::path dir = scratch / "edited";
    fs::remove_all(dir);
    fs::copy(exported, dir);
    json m = manifest;
    c.edit(m);
    std::ofstream(dir / "export.json") << m.dump(2);
    const Outcome o = ddem("wave-compare " + dir.string(), scratch);
    INFO([&] {
      std::string all;
      for (const auto& l : o.err_lines) all += l + "\n";
      return all;
    }());
    CHECK(o.exit_code == 2);
    REQUIRE(o.err_lines.size() == 1);
    CHECK(o.err_lines[0].find((dir / "export.json").string()) != std::string::npos);
    CHECK(o.err_lines[0].find(c.expected) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "wave-compare.json"));
  }
  fs::remove_all(scratch);
}
