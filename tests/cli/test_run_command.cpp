// `ddem run` end to end: a good scene writes its outputs; each bad scene gives one line per
// problem (file, JSON path, value, rule), exit code 2, and leaves no output folder behind. And
// `ddem wave-compare DIR`, which reads back the export.json that `ddem export lammps` wrote: an
// edited or damaged manifest is an input error (one line naming the file and key, exit 2).
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "io/provenance.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// `ddem ARGS`, its exit code, stderr lines and stdout.
struct Outcome {
  int exit_code;
  std::vector<std::string> err_lines;
  std::string out;
};
fs::path scratch() { return ddem::test::scratch("run"); }
std::string read(const fs::path& p) { return ddem::test::read_text(p); }
Outcome run_ddem(const std::string& args) {
  const ddem::test::Command c = ddem::test::ddem(args, scratch());
  return {c.code, ddem::test::lines(c.err), c.out};
}

Outcome run(const std::string& scene, const fs::path& out_dir) {
  return run_ddem("run -q " + scene + " -o " + out_dir.string());
}

std::string scene(const std::string& name) {
  return std::string(DDEM_SOURCE_DIR) + "/tests/data/scenes/" + name;
}

// An empty folder of the scratch area, made anew.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The partial folders (io/output_dir.hpp: ".ddem-<pid>.<n>.partial") in `dir`.
std::vector<std::string> partials_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".partial") != std::string::npos) found.push_back(n);
  }
  return found;
}

// A partial folder ".ddem-<pid>.<n>.partial" as a killed run leaves it: its marker, one file.
void leave_partial(const fs::path& dir, long pid, int n, const std::string& marker) {
  const fs::path p = dir / (".ddem-" + std::to_string(pid) + "." + std::to_string(n) + ".partial");
  fs::create_directories(p);
  if (!marker.empty()) std::ofstream(p / ".ddem-output") << marker;
  std::ofstream(p / "summary.json") << "{}";
}
}  // namespace

TEST_CASE("ddem run writes the resolved scene, summary, probes, energies and snapshots") {
  const fs::path out = scratch() / "good-out";
  fs::remove_all(out);
  const Outcome o = run(scene("good.json"), out);
  INFO(o.out);
  REQUIRE(o.exit_code == 0);
  for (const char* f : {"scene.resolved.json", "summary.json", "probes.csv", "energy.csv",
                        "snapshot_0000.vtp", "snapshot_0001.vtp", "snapshots.pvd"})
    REQUIRE(fs::exists(out / f));
  CHECK(partials_in(out.parent_path()).empty());
  const std::string summary = read(out / "summary.json");
  REQUIRE(summary.find("\"particle_steps_per_second\"") != std::string::npos);
  REQUIRE(summary.find("\"git_revision\"") != std::string::npos);
  // an undamped, undriven DEM run: its leapfrog invariant is the conserved energy
  REQUIRE(summary.find("\"conserved\": true") != std::string::npos);
  // defaults are echoed: the schema's default safety factor 0.8
  REQUIRE(read(out / "scene.resolved.json").find("\"safety\": 0.8") != std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("file names that are not UTF-8: valid JSON outputs, problem lines with the bytes escaped") {
  // Linux file names may hold any byte; JSON text must be UTF-8 (the provenance echoes the names).
  const fs::path dir = fresh_dir("names");
  const fs::path in = dir / "g\xffod.json", out = dir / "o\xfeut";
  fs::copy_file(scene("good.json"), in);
  const Outcome o = run(in.string(), out);
  INFO(o.out);
  REQUIRE(o.exit_code == 0);
  for (const char* f : {"summary.json", "scene.resolved.json"}) {
    const json doc = json::parse(read(out / f));  // throws on a byte outside a UTF-8 character
    CHECK(doc.dump().find("g\xef\xbf\xbdod.json") != std::string::npos);  // U+FFFD in its place
  }
  const Outcome missing = run((dir / "m\xff.json").string(), dir / "none");
  REQUIRE(missing.exit_code == 2);
  REQUIRE(missing.err_lines.size() == 1);
  CHECK(missing.err_lines[0].find("m\\xff.json: cannot open") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("an output file name of 255 bytes is written, a longer one is refused before computing") {
  const fs::path dir = fresh_dir("long-names");
  const fs::path longest = dir / (std::string(250, 'c') + ".json");  // NAME_MAX on Linux file systems
  const Outcome ok = run_ddem("elastic " + scene("good.json") + " -o " + longest.string());
  CHECK(ok.exit_code == 0);  // its temporary name beside it is short (it was longest + a suffix)
  CHECK(fs::is_regular_file(longest));
  const Outcome refused = run_ddem("elastic " + scene("good.json") + " -o " + (dir / (std::string(256, 'c') + ".json")).string());
  REQUIRE(refused.exit_code == 2);
  REQUIRE(refused.err_lines.size() == 1);
  CHECK(refused.err_lines[0].find("cannot write: File name too long") != std::string::npos);
  CHECK(refused.out.empty());  // nothing computed
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);  // nothing left behind
  fs::remove_all(dir);
}

TEST_CASE("an output folder name of 255 bytes is written, a killed run's partial folder goes with the next run into its folder") {
  const fs::path dir = fresh_dir("long-folder");
  const fs::path longest = dir / std::string(255, 'd');  // NAME_MAX: no room for a suffix
  const Outcome ok = run(scene("good.json"), longest);
  INFO(ok.out);
  REQUIRE(ok.exit_code == 0);
  CHECK(fs::is_regular_file(longest / "summary.json"));
  CHECK(partials_in(dir).empty());
  const Outcome refused = run(scene("good.json"), dir / std::string(256, 'd'));
  REQUIRE(refused.exit_code == 2);  // before computing: the name is tried, not only the partial's
  REQUIRE(refused.err_lines.size() == 1);
  CHECK(refused.err_lines[0].find("cannot create the output folder: File name too long") != std::string::npos);
  CHECK(refused.out.empty());
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);  // nothing left

  // Partial folders of a process no longer running (a child that has exited and been reaped)
  // and of this one (running), for "out" and for another output, and one without a marker.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  ::waitpid(child, nullptr, 0);
  leave_partial(dir, child, 0, "kind: output\nfor: out\n");       // removed
  leave_partial(dir, child, 1, "kind: output\nfor: other\n");     // kept: another output's
  leave_partial(dir, child, 2, "");                                // kept: not ddem's (no marker)
  leave_partial(dir, ::getpid(), 0, "kind: output\nfor: out\n");  // kept: its process runs
  const Outcome again = run(scene("good.json"), dir / "out");
  REQUIRE(again.exit_code == 0);
  const std::string dead = ".ddem-" + std::to_string(child);
  CHECK_FALSE(fs::exists(dir / (dead + ".0.partial")));
  CHECK(fs::exists(dir / (dead + ".1.partial")));
  CHECK(fs::exists(dir / (dead + ".2.partial")));
  CHECK(fs::exists(dir / (".ddem-" + std::to_string(::getpid()) + ".0.partial")));
  CHECK(partials_in(dir).size() == 3);
  fs::remove_all(dir);
}

TEST_CASE("a scene removed while it runs: the run completes, its provenance is the file as read") {
  const fs::path dir = fresh_dir("removed");
  const fs::path sc = dir / "long.json", out = dir / "out";
  // 1600 discs, 4e4 steps (about 2 s), a snapshot at t = 0: it appears once stepping has begun.
  const std::string text = R"({"sample": {"hex": {"nx": 40, "ny": 40, "radius": 1e-4}},
    "material": {"kn": 1e10, "kt_over_kn": 0.5, "rho_p": 2000},
    "initial": {"displacement": [{"pulse": {"component": "y", "amplitude": 1e-7, "wavelength": 1.2e-3}}]},
    "time": {"steps": 40000}, "outputs": {"snapshots": [0], "energy_every": 0}})";
  std::ofstream(sc) << text;
  const std::string sha = ddem::file_fingerprint(sc.string())["sha256"];
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(DDEM_BINARY, DDEM_BINARY, "run", "-q", sc.c_str(), "-o", out.c_str(), nullptr);
    ::_exit(127);
  }
  const fs::path first = dir / (".ddem-" + std::to_string(pid) + ".0.partial") / "snapshot_0000.vtp";
  int status = 0;
  bool ended = false;
  while (!ended && !fs::exists(first)) {
    ended = ::waitpid(pid, &status, WNOHANG) == pid;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  fs::remove(sc);
  if (!ended) ended = ::waitpid(pid, &status, WNOHANG) == pid;
  INFO("the run ended before the scene was removed: make it longer");
  REQUIRE_FALSE(ended);
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);  // was exit 2: "cannot read it for its fingerprint", the run lost
  const json files = json::parse(read(out / "summary.json"))["provenance"]["inputs"]["files"];
  REQUIRE(files.size() == 1);
  CHECK(files[0]["sha256"] == sha);
  CHECK(files[0]["bytes"] == text.size());
  fs::remove_all(dir);
}

TEST_CASE("bad scenes: one line per problem, exit code 2, no output folder") {
  struct Case {
    const char* file;
    std::vector<std::string> expected;  // one substring per expected line, in order
  };
  const std::vector<Case> cases = {
      {"bad-syntax.json", {"bad-syntax.json:3:52: syntax error"}},
      {"bad-type.json", {"/material/kn = \"ten GPa\": must be a number"}},
      {"bad-negative-stiffness.json", {"/material/kn = -1e10: must be > 0"}},
      {"bad-unknown-key.json", {"/material/knn = 3: unknown key; expected one of: "}},
      {"bad-missing-field.json", {"/material/kn: missing required key"}},
      {"bad-dt-above-critical.json", {"/time/dt = 1e-06: above the critical time step dt_cr ="}},
      {"bad-stiffness-overflow.json", {"/material/kn = 1e+30: the critical time step dt_cr = 0 s"}},
      {"bad-scales.json",
       {"/material/kn = 1e31: must be <= 1e30", "/material/kt_over_kn = 1e7: must be <= 1e6",
        "/sample/hex/radius = 1e4: must be <= 1000"}},
      {"bad-ddem-ep-tiny.json", {"/material/ep = 1e-300: kn / ep = inf: must be <= 1e+09"}},
      {"bad-cell-motion-inverts.json",
       {"/boundary/cell_motion/gradients/1 = [-2, 0, 0, 0]: inverts the cell (det(I + G) = -1 <= 0)",
        "/boundary/cell_motion/gradients/2 = [0, 0, 0, 0.6]: strains the bonds by up to 0.6"}},
      {"bad-all-fixed.json", {"/time: no free particle is held by a bond (every particle fixed, or no bonds)"}},
      {"bad-mass-underflow.json", {"/material/rho_p = 1e-320: the discs' masses rho_p pi r^2 thickness span [0, 0] kg"}},
      {"bad-several.json",
       {"/material/kn = -1: must be > 0",
        "/material/model = \"ddme\": unknown; expected one of: dem, ddem",
        "/probes/every = 0: must be >= 1", "/time/safety = 1.5: must be <= 1"}},
  };
  for (const Case& c : cases) {
    const fs::path out = scratch() / "bad-out";
    fs::remove_all(out);
    const Outcome o = run(scene(c.file), out);
    INFO(c.file << ":\n" << [&] {
      std::string all;
      for (const auto& l : o.err_lines) all += l + "\n";
      return all;
    }());
    REQUIRE(o.exit_code == 2);
    REQUIRE(o.err_lines.size() == c.expected.size());
    for (std::size_t k = 0; k < c.expected.size(); ++k) {
      REQUIRE(o.err_lines[k].find(c.file) != std::string::npos);
      REQUIRE(o.err_lines[k].find(c.expected[k]) != std::string::npos);
    }
    REQUIRE_FALSE(fs::exists(out));
    REQUIRE(partials_in(out.parent_path()).empty());
    if (std::string(c.file) == "bad-unknown-key.json")  // the list names the valid keys
      for (const char* key : {" kn,", " kt_over_kn,", " rho_p,", " thickness"})
        REQUIRE(o.err_lines[0].find(key) != std::string::npos);
  }
}

TEST_CASE("wave-compare: a damaged export.json is one input-error line naming it, exit 2") {
  const fs::path work = scratch() / "wave-compare";
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path scene = work / "scene.json", exported = work / "export";
  fs::copy_file(fs::path(DDEM_SOURCE_DIR) / "tests/data/bad/export/ok.json", scene);
  REQUIRE(run_ddem("export lammps " + scene.string() + " -o " + exported.string()).exit_code == 0);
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
    const fs::path dir = work / "edited";
    fs::remove_all(dir);
    fs::copy(exported, dir);
    json m = manifest;
    c.edit(m);
    std::ofstream(dir / "export.json") << m.dump(2);
    const Outcome o = run_ddem("wave-compare " + dir.string());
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
  fs::remove_all(work);
}

TEST_CASE("export of a calibrated.json whose scene.json is missing or a folder: one line, exit 2") {
  const fs::path work = scratch() / "calibrated";
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path calibrated = work / "calibrated.json";
  std::ofstream(calibrated) << R"({"ddem_calibration": {}})";
  for (const bool folder : {false, true}) {
    if (folder) fs::create_directories(work / "scene.json");
    const Outcome o = run_ddem("export lammps " + calibrated.string() + " -o " + (work / "out").string());
    INFO((o.err_lines.empty() ? std::string() : o.err_lines.front()));
    CHECK(o.exit_code == 2);
    REQUIRE(o.err_lines.size() == 1);
    CHECK(o.err_lines[0].find(folder ? "is not a regular file" : "is missing") != std::string::npos);
    CHECK_FALSE(fs::exists(work / "out"));
  }
}
