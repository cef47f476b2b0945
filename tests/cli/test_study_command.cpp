// `ddem study` end to end: resumable after SIGKILL at random moments (bit-identical table),
// torn journal lines, shards merged, failed points, bad study files, folders it must not touch,
// and `ddem table query`.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "io/study_json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path scratch() { return ddem::test::scratch("study"); }
std::string read(const fs::path& p) { return ddem::test::read_text(p); }
using Outcome = ddem::test::Command;
Outcome run_ddem(const std::string& args) { return ddem::test::ddem(args, scratch()); }

// 36 points, a few seconds in all: long enough to be killed in the middle many times.
const char* kStudy = R"({
  "description": "resume test",
  "experiment": "elastic",
  "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4, "n_particles": 1200}},
  "axes": {"kt_over_kn": [0, 0.2, 0.4, 0.6, 0.8, 1], "porosity": [0.08, 0.12]},
  "realisations": 3
})";

fs::path write_study(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// The parts of a table that must not depend on how it was computed.
json values_of(const fs::path& table) {
  json j = json::parse(read(table));
  return {j["family"], j["axes"], j["columns"], j["rows"], j["points"], j["leave_one_out"]};
}

std::string csv_values(const fs::path& csv) {
  std::istringstream in(read(csv));
  std::string line, out;
  std::getline(in, line);  // provenance
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";  // no seconds
  return out;
}

}  // namespace

TEST_CASE("ddem study: killed with SIGKILL at random moments and resumed, the table is bit-identical") {
  const fs::path study = write_study("resume.json", kStudy);
  const fs::path ref = scratch() / "ref", res = scratch() / "res";
  fs::remove_all(ref);
  fs::remove_all(res);
  const Outcome full = run_ddem("study -q " + study.string() + " -o " + ref.string());
  INFO(full.out << full.err);
  REQUIRE(full.code == 0);

  // Six runs killed at random moments, then one left to finish. A moment is taken relative to the
  // run's own progress, whatever the machine's speed: once the journal has gained a line, after a
  // further random 0 to 40 ms (a point takes about 30 ms), so a kill lands while points remain.
  std::mt19937_64 rng(2026);
  std::uniform_int_distribution<int> wait_ms(0, 40);
  auto journal_lines = [&] {
    std::ifstream in(res / "journal.jsonl");
    return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
  };
  int kills = 0;
  for (int attempt = 0; attempt < 7; ++attempt) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      const std::string out = res.string();
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(DDEM_BINARY, DDEM_BINARY, "study", "-q", study.c_str(), "-o", out.c_str(), nullptr);
      ::_exit(127);
    }
    int status = 0;
    if (attempt < 6) {
      const auto lines_before = journal_lines();
      bool ended = false;
      while (!ended && journal_lines() <= lines_before) {
        ended = ::waitpid(pid, &status, WNOHANG) == pid;
        if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms(rng));
      while (!ended && std::chrono::steady_clock::now() < deadline) {
        ended = ::waitpid(pid, &status, WNOHANG) == pid;
        if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      if (!ended) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        ++kills;
        // The journal is never left unreadable (a torn last line is allowed and ignored).
        if (fs::exists(res / "journal.jsonl"))
          CHECK_NOTHROW(ddem::read_journal((res / "journal.jsonl").string()));
        continue;
      }
    } else {
      ::waitpid(pid, &status, 0);
    }
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) == 0);
    break;
  }
  INFO("kills " << kills);
  CHECK(kills >= 3);
  CHECK(values_of(ref / "table.json") == values_of(res / "table.json"));
  CHECK(csv_values(ref / "table.csv") == csv_values(res / "table.csv"));

  // A torn last line (a write cut by the kill) is cut off and its point redone.
  const fs::path torn = scratch() / "torn";
  fs::remove_all(torn);
  fs::copy(ref, torn);
  fs::remove(torn / "table.json");
  const std::string journal = read(torn / "journal.jsonl");
  const std::size_t last = journal.rfind('\n', journal.size() - 2);
  std::ofstream(torn / "journal.jsonl", std::ios::trunc) << journal.substr(0, last + 1 + 20);
  const Outcome again = run_ddem("study -q " + study.string() + " -o " + torn.string());
  INFO(again.out << again.err);
  REQUIRE(again.code == 0);
  CHECK_THAT(again.out, Catch::Contains("1 now") && Catch::Contains("torn last line redone"));
  CHECK(values_of(ref / "table.json") == values_of(torn / "table.json"));

  // A journal resumed across builds: the points another build computed are kept, said so, and
  // listed in the table's provenance.
  const fs::path mixed = scratch() / "mixed";
  fs::remove_all(mixed);
  fs::copy(ref, mixed);
  fs::remove(mixed / "table.json");
  std::string lines = read(mixed / "journal.jsonl");
  const std::size_t at = lines.find("\"revision\":\"");
  REQUIRE(at != std::string::npos);
  const std::size_t from = at + 12, to = lines.find('"', from);
  const std::string ours = lines.substr(from, to - from);
  lines.replace(from, to - from, "feedface");
  std::ofstream(mixed / "journal.jsonl", std::ios::trunc) << lines;
  const Outcome resumed = run_ddem("study -q " + study.string() + " -o " + mixed.string());
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.code == 0);
  CHECK_THAT(resumed.out, Catch::Contains("1 point was computed by another build (feedface"));
  const json prov = json::parse(read(mixed / "table.json"))["provenance"];
  CHECK(prov["point_revisions"]["feedface"] == 1);
  CHECK(prov["point_revisions"][ours] == json::parse(read(ref / "table.json"))["points"].size() - 1);

  // --jobs 1 and two shards merged give the same table.
  const fs::path one = scratch() / "one", s0 = scratch() / "s0", s1 = scratch() / "s1",
                 merged = scratch() / "merged";
  for (const auto& d : {one, s0, s1, merged}) fs::remove_all(d);
  REQUIRE(run_ddem("study -q --jobs 1 " + study.string() + " -o " + one.string()).code == 0);
  CHECK(values_of(ref / "table.json") == values_of(one / "table.json"));
  const Outcome shard0 = run_ddem("study -q --shard 0/2 " + study.string() + " -o " + s0.string());
  REQUIRE(shard0.code == 0);
  CHECK_THAT(shard0.out, Catch::Contains("no table yet"));
  // The second shard reads other bytes with the same points (its description edited).
  const std::string study_text = read(study);
  {
    json edited = json::parse(study_text);
    edited["description"] = "resume test, edited between the shards";
    std::ofstream(study, std::ios::trunc) << edited.dump(2);
  }
  REQUIRE(run_ddem("study -q --shard 1/2 " + study.string() + " -o " + s1.string()).code == 0);
  std::ofstream(study, std::ios::trunc) << study_text;
  // The study file need not be where the shards read it (folders copied back from a cluster):
  // the merged table's provenance carries the input files as the shards' runs fingerprinted them.
  const fs::path moved = study.string() + ".moved";
  fs::rename(study, moved);
  const Outcome m = run_ddem("study merge " + s0.string() + " " + s1.string() + " -o " + merged.string());
  fs::rename(moved, study);
  INFO(m.out << m.err);
  REQUIRE(m.code == 0);
  CHECK(values_of(ref / "table.json") == values_of(merged / "table.json"));
  const json merged_inputs = json::parse(read(merged / "table.json"))["provenance"]["inputs"];
  CHECK(merged_inputs["files"] == json::parse(read(s0 / "study.json"))["provenance"]["inputs"]["files"]);
  CHECK(merged_inputs["merged"] == json::array({s0.string(), s1.string()}));
  // The shard that read other bytes is listed with them, the one that read the first's is not.
  const json s1_files = json::parse(read(s1 / "study.json"))["provenance"]["inputs"]["files"];
  CHECK(s1_files != merged_inputs["files"]);
  CHECK(merged_inputs["other_files"] == json({{s1.string(), s1_files}}));

  // Queries interpolate inside the table and refuse outside it.
  const Outcome q = run_ddem("table query " + (ref / "table.json").string() +
                         " --kt-over-kn 0.3 --porosity 0.1 -c phi_E_plane_strain");
  INFO(q.out << q.err);
  CHECK(q.code == 0);
  CHECK_THAT(q.out, Catch::Contains("phi_E_plane_strain"));
  // A points file answers the same, every point in one call, as CSV.
  const fs::path points = scratch() / "points.csv";
  {
    std::ofstream f(points);
    f << "porosity,kt_over_kn\n0.1,0.3\n\n0.12,0.7\n";
  }
  const Outcome batch = run_ddem("table query " + (ref / "table.json").string() + " --points " +
                                 points.string() + " -c phi_E_plane_strain");
  INFO(batch.out << batch.err);
  REQUIRE(batch.code == 0);
  std::istringstream answer(batch.out);
  std::string header, first, second, extra;
  std::getline(answer, header);
  std::getline(answer, first);
  std::getline(answer, second);
  CHECK(!std::getline(answer, extra));
  CHECK(header == "porosity,kt_over_kn,column,value,interp_err,along,sd,se");  // the table's axis order
  CHECK_THAT(first, Catch::StartsWith("0.1,0.3,phi_E_plane_strain,"));
  CHECK_THAT(second, Catch::StartsWith("0.12,0.7,phi_E_plane_strain,"));
  const double batch_value = std::stod(first.substr(first.find("strain,") + 7));
  const double single_value = std::stod(q.out.substr(q.out.find("phi_E_plane_strain", q.out.find('\n')) + 18));
  CHECK(std::abs(batch_value / single_value - 1) < 1e-8);  // the single answer prints 8 digits
  const Outcome out_of = run_ddem("table query " + (ref / "table.json").string() + " --kt-over-kn 1.5 --porosity 0.1");
  CHECK(out_of.code == 2);
  CHECK_THAT(out_of.err, Catch::Contains("kt_over_kn = 1.5: outside the table, which covers [0, 1]"));
  // A NaN option is named as given, not as missing ("give --kt-over-kn"): one line.
  const Outcome nan = run_ddem("table query " + (ref / "table.json").string() + " --kt-over-kn nan --porosity 0.1");
  CHECK(nan.code == 2);
  CHECK(nan.err == (ref / "table.json").string() + ": --kt-over-kn = nan: must be a number\n");

  // The leave-one-out report: per axis with >= 3 nodes (kt_over_kn here; porosity has 2), and
  // the same errors as table.json's.
  const Outcome loo = run_ddem("table loo " + (ref / "table.json").string() + " -c phi_E_plane_strain");
  INFO(loo.out << loo.err);
  CHECK(loo.code == 0);
  CHECK_THAT(loo.out, Catch::Contains("phi_E_plane_strain               kt_over_kn"));
  CHECK_THAT(loo.out, !Catch::Contains("phi_E_plane_strain               porosity"));
  const json stored = json::parse(read(ref / "table.json"))["leave_one_out"]["columns"]["phi_E_plane_strain"];
  CHECK(stored["by_axis"]["kt_over_kn"]["max_rel"] == stored["max_rel"]);
  const Outcome bad_column = run_ddem("table loo " + (ref / "table.json").string() + " -c phi_e");
  CHECK(bad_column.code == 2);
  CHECK_THAT(bad_column.err, Catch::Contains("no column phi_e"));
  CHECK(bad_column.out.empty());
}

TEST_CASE("ddem study: failed points are recorded, the others complete, exit code 5") {
  const fs::path study = write_study("fail.json", R"({
    "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4}},
    "axes": {"n_particles": [2, 200], "kt_over_kn": [0.5]}
  })");
  const fs::path out = scratch() / "fail-out";
  fs::remove_all(out);
  const Outcome o = run_ddem("study -q " + study.string() + " -o " + out.string());
  INFO(o.out << o.err);
  CHECK(o.code == 5);
  const json t = json::parse(read(out / "table.json"));
  REQUIRE(t["points"].size() == 2);
  CHECK_FALSE(t["points"][0]["ok"].get<bool>());
  CHECK_THAT(t["points"][0]["reason"].get<std::string>(), Catch::StartsWith("rejected input: sample/"));
  CHECK(t["points"][1]["ok"].get<bool>());
}

TEST_CASE("ddem study: bad study files give one line per problem, exit 2, nothing written") {
  struct Case {
    std::string text;
    std::vector<std::string> lines;
  };
  const std::vector<Case> cases = {
      {R"({"experiment": "elastik", "sample": {"random_cell": {"rmin": 1e-4, "rmax": 2e-4}}})",
       {": /experiment = \"elastik\": unknown; expected one of: elastic, strip, quasi_static, "
        "shear_wave, longitudinal_wave, strain_stability, step_limit"}},
      {R"({"sample": {"random_cell": {"rmin": 2e-4, "rmax": 1e-4}}, "axes": {"nu_p": [0.2, 0.6]}})",
       {": /sample/random_cell/rmax = 0.0001: must be >= rmin = 0.0002"}},
      {R"({"sample": {"random_cell": {"rmin": 1e-4, "rmax": 2e-4}}, "axes": {"nu_p": [0.2, 0.6], "porosity": {"linear": [0.1, 1.2, 3]}}})",
       {": /axes/nu_p/1 = 0.6: must be in [0, 0.5]",
        ": /axes/porosity/linear: value 2 = 1.2: must be in (0, 1)"}},
      {R"({"sample": {"hex": {"nx": 8, "ny": 8, "radius": 1e-4}}, "axes": {"porosity": [0.1]}, "realisations": 2})",
       {": /axes/porosity: needs a generated (random) sample", ": /realisations = 2: a fixed sample has one realisation"}},
      {R"({"sample": {"random_cell": {"rmin": 1e-4, "rmax": 2e-4}}, "axes": {"kt": [0.1]}})",
       {": /axes/kt = [0.1]: unknown key; expected one of: kn_over_ep, kt_over_kn, n_particles, nu_p, plane, porosity, refinement, safety, strain_scheme, wavelength_over_diameter"}},
      // a Latin-hypercube range over a string axis: one line, not also "must be a string" per end
      {R"({"sample": {"random_cell": {"rmin": 1e-4, "rmax": 2e-4}}, "design": {"latin_hypercube": {"samples": 2, "ranges": {"plane": {"range": [0, 1]}}}}})",
       {": /design/latin_hypercube/ranges/plane: not a numeric axis"}},
  };
  int k = 0;
  for (const Case& c : cases) {
    const fs::path study = write_study("bad" + std::to_string(k++) + ".json", c.text);
    const fs::path out = scratch() / "bad-out";
    fs::remove_all(out);
    const Outcome o = run_ddem("study -q " + study.string() + " -o " + out.string());
    INFO(c.text << "\n" << o.err);
    CHECK(o.code == 2);
    std::vector<std::string> lines;
    std::istringstream in(o.err);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    REQUIRE(lines.size() == c.lines.size());
    for (std::size_t i = 0; i < lines.size(); ++i) CHECK(lines[i] == study.string() + c.lines[i]);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("ddem study: never writes into a folder it did not make for this study") {
  const fs::path study = write_study("guard.json", kStudy);
  const fs::path other = scratch() / "someone-elses";
  fs::remove_all(other);
  fs::create_directories(other);
  std::ofstream(other / "thesis.tex") << "precious";
  const Outcome o = run_ddem("study -q " + study.string() + " -o " + other.string());
  CHECK(o.code == 2);
  CHECK_THAT(o.err, Catch::Contains("exists and was not written by ddem (no .ddem-output inside)"));
  CHECK(read(other / "thesis.tex") == "precious");
  CHECK(std::distance(fs::directory_iterator(other), fs::directory_iterator()) == 1);

  // A study folder of another study is refused too.
  const fs::path small = write_study("small.json", R"({
    "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4, "n_particles": 100}},
    "axes": {"kt_over_kn": [0.5]}})");
  const fs::path a = scratch() / "small-out";
  fs::remove_all(a);
  REQUIRE(run_ddem("study -q " + small.string() + " -o " + a.string()).code == 0);
  const Outcome b = run_ddem("study -q " + study.string() + " -o " + a.string());
  CHECK(b.code == 2);
  CHECK_THAT(b.err, Catch::Contains("holds another study"));

  // Folders carry their kind: `ddem run -o` replaces only its own outputs, never a study folder,
  // and a study never writes into a run's output folder.
  const std::string scene = std::string(DDEM_SOURCE_DIR) + "/tests/data/scenes/good.json";
  const Outcome r = run_ddem("run -q " + scene + " -o " + a.string());
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains(a.string() + ": is a ddem study folder, which ddem keeps"));
  CHECK(fs::exists(a / "journal.jsonl"));
  const fs::path run_out = scratch() / "run-out";
  fs::remove_all(run_out);
  REQUIRE(run_ddem("run -q " + scene + " -o " + run_out.string()).code == 0);
  const Outcome into_run = run_ddem("study -q " + small.string() + " -o " + run_out.string());
  CHECK(into_run.code == 2);
  CHECK_THAT(into_run.err, Catch::Contains("is a ddem output folder, not a study folder"));
  // A study folder from before the markers (study.json only) is recognised and gets its marker.
  fs::remove(a / ".ddem-output");
  const Outcome legacy = run_ddem("study -q " + small.string() + " -o " + a.string());
  CHECK(legacy.code == 0);
  CHECK_THAT(read(a / ".ddem-output"), Catch::Contains("kind: study"));

  // --extend: a grown study keeps the results of the points both versions have.
  const fs::path grown = write_study("grown.json", R"({
    "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4, "n_particles": 100}},
    "axes": {"kt_over_kn": [0.5, 1]}})");
  const Outcome c = run_ddem("study -q --extend " + grown.string() + " -o " + a.string());
  INFO(c.out << c.err);
  CHECK(c.code == 0);
  CHECK_THAT(c.out, Catch::Contains("2 of 2 points done (1 now, 1 from the journal)"));
}
