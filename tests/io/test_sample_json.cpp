// Sample JSON files: the seed sample, exact write/read round trip, one line per bad input.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "approx.hpp"
#include "core/error.hpp"
#include "io/sample_json.hpp"
#include "sample/bonding.hpp"
#include "sample/edges.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"

namespace ddem {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSeed = std::string(DDEM_DATA_DIR) + "/seed682.json";

/// A fresh folder per test case, removed at the end.
struct TempDir {
  fs::path path;
  TempDir() {
    path =
        fs::temp_directory_path() / ("ddem_test_sample_json_" + std::to_string(::getpid()) + "_" +
                                     std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

json seed_json() {
  std::ifstream in(kSeed);
  return json::parse(in);
}

void require_identical(const Sample& a, const Sample& b) {
  REQUIRE(a.box.xlo == b.box.xlo);
  REQUIRE(a.box.xhi == b.box.xhi);
  REQUIRE(a.box.ylo == b.box.ylo);
  REQUIRE(a.box.yhi == b.box.yhi);
  REQUIRE(a.box.periodic_x == b.box.periodic_x);
  REQUIRE(a.box.periodic_y == b.box.periodic_y);
  REQUIRE(a.x == b.x);  // bitwise: std::vector<double>::operator== compares with ==
  REQUIRE(a.y == b.y);
  REQUIRE(a.r == b.r);
  REQUIRE(a.fixed == b.fixed);
  REQUIRE(a.origin == b.origin);
  REQUIRE(a.bonds.size() == b.bonds.size());
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    const Bond &p = a.bonds[k], &q = b.bonds[k];
    REQUIRE(std::tie(p.i, p.j, p.img_x, p.img_y, p.r0) ==
            std::tie(q.i, q.j, q.img_x, q.img_y, q.r0));
  }
}

/// A valid 3-disc sample document, periodic in y: 0-1 touching, 1-2 bonded across y
/// (0.125 + 1 - 0.75 = 0.375; every number is exact in binary).
json small_doc() {
  return json::parse(R"({
    "description": "test",
    "box": {"xlo": 0, "xhi": 1, "ylo": 0, "yhi": 1, "periodic_x": false, "periodic_y": true},
    "particles": [[0.25, 0.75, 0.125], [0.5, 0.75, 0.125], [0.5, 0.125, 0.125]],
    "bonds": [[0, 1], [1, 2]],
    "bond_r0": [0.25, 0.375],
    "bond_yimage": [0, 1],
    "fixed": [2]
  })");
}

/// Writes doc to FILE, reads it, returns the problem lines (empty if it was accepted).
std::vector<std::string> problems_of(const json& doc, const TempDir& dir) {
  const std::string path = dir.file("s.json");
  std::ofstream(path) << doc.dump(1);
  try {
    read_sample_json(path);
  } catch (const InputError& e) {
    return e.lines();
  }
  return {};
}

}  // namespace

TEST_CASE("seed682.json: counts, Z, fixed edge, stress free", "[sample_json]") {
  const Sample s = read_sample_json(kSeed);
  const json doc = seed_json();
  REQUIRE(s.size() == 682);
  REQUIRE(s.bonds.size() == 1679);
  REQUIRE(s.fixed.size() == 8);
  const SampleStats st = compute_stats(s);
  CHECK(st.mean_coordination == 2.0 * 1679 / 682);  // 4.92375...
  REQUIRE_CLOSE(st.mean_coordination, 4.92375366568915, ::ddem::test::kRoundOff);
  CHECK(st.under_two_bonds.empty());  // the seed's histogram starts at 2 bonds
  // The seed's own statistics, to round-off (its generator summed in another order).
  REQUIRE_CLOSE(st.solid_fraction, doc["stats"]["solid_fraction_nominal"].get<double>(),
                ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.bulk_density(doc["rho_particle"].get<double>()),
                doc["stats"]["bulk_density_nominal"].get<double>(), ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.mean_overlap_rel, doc["stats"]["overlap_mean_rel_smaller_radius"].get<double>(),
                ::ddem::test::kRoundOff);
  REQUIRE_CLOSE(st.max_overlap_rel, doc["stats"]["overlap_max_rel_smaller_radius"].get<double>(),
                ::ddem::test::kRoundOff);

  // Stress free: r0 equals the reference distance with its image. Both come from coordinates up
  // to X = 16.5 mm for bonds of r0 ~ 0.22 mm: x_j - x_i keeps the absolute error of its operands
  // (an ulp or two of X), so |d| carries ~ 4 eps X / r0 ~ 7e-14 relative error at worst; the
  // file's generator did the arithmetic in its own order, so we allow 1e-13 (measured: 1.7e-15).
  double worst = 0;
  for (const Bond& b : s.bonds) {
    double dx, dy;
    reference_branch(s, b, dx, dy);
    worst = std::max(worst, std::abs(std::sqrt(dx * dx + dy * dy) - b.r0) / b.r0);
  }
  INFO("worst relative r0 mismatch " << worst);
  CHECK(worst < 1e-13);

  // The seed's fixed_rule: right edge, x + r > xhi - bond_tolerance_gap_m.
  const double tol = doc["bond_tolerance_gap_m"].get<double>();
  CHECK(particles_at_edge(s, Edge::right, tol) == s.fixed);

  // The seed's bond_rule is make_bonds' rule: re-bonding gives the same bonds.
  Sample rebonded = s;
  make_bonds(rebonded, tol);
  REQUIRE(rebonded.bonds.size() == s.bonds.size());
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    const Bond &p = s.bonds[k], &q = rebonded.bonds[k];
    REQUIRE(std::tie(p.i, p.j, p.img_x, p.img_y) == std::tie(q.i, q.j, q.img_x, q.img_y));
    REQUIRE(std::abs(p.r0 - q.r0) <= 1e-13 * p.r0);  // the bound above
  }
}

TEST_CASE("sample JSON write -> read is bit-exact", "[sample_json]") {
  TempDir dir;
  SECTION("the seed") {
    const Sample s = read_sample_json(kSeed);
    const std::string path = dir.file("seed_copy.json");
    write_sample_json(s, path,
                      json{{"description", "copy of the seed"},
                           {"rho_particle", 2000.0},
                           {"provenance", {{"command", "test"}, {"inputs", {1, 2}}}}});
    require_identical(s, read_sample_json(path));
    // The written file has every key of the format, and nothing is left behind but it.
    const json w = json::parse(std::ifstream(path));
    for (const char* k : {"box", "particles", "bonds", "bond_r0", "bond_ximage", "bond_yimage",
                          "fixed", "origin", "stats", "description", "rho_particle", "units",
                          "provenance"})
      CHECK(w.contains(k));
    CHECK(w["stats"]["n_bonds"] == 1679);
    CHECK(w["description"] == "copy of the seed");
    CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}) == 1);
  }
  SECTION("a random packing periodic in x and y (awkward doubles, both images)") {
    RandomPackingParams p;
    p.rmin = 1.003e-4;
    p.rmax = 1.449e-4;
    p.lx = 3e-3;
    p.ly = 2.5e-3;
    p.porosity = 0.1013;
    p.periodic_x = p.periodic_y = true;
    p.seed = 77;
    Sample s = make_random_packing(p);
    s.fixed = {1, 4, 9};
    const std::string path = dir.file("packing.json");
    write_sample_json(s, path);
    require_identical(s, read_sample_json(path));
    write_sample_json(s, path);  // overwriting an existing file
    require_identical(s, read_sample_json(path));
  }
  SECTION("a hexagonal lattice (integer-valued and exactly representable doubles)") {
    const Sample s = make_hex_lattice({1.0, 4, 4, HexPeriodicity::y_only});
    const std::string path = dir.file("hex.json");
    write_sample_json(s, path);
    require_identical(s, read_sample_json(path));
  }
}

TEST_CASE("write_sample_json refuses what it could not read back", "[sample_json]") {
  TempDir dir;
  const Sample s = read_sample_json(kSeed);
  CHECK_THROWS_AS(write_sample_json(s, dir.file("x.json"), json{{"generator", "me"}}), InputError);
  CHECK_THROWS_AS(write_sample_json(s, dir.file("x.json"), json{{"box", 1}}), InputError);
  CHECK_THROWS_AS(write_sample_json(s, dir.file("no/such/folder/x.json")), InputError);
  Sample bad = s;
  bad.r[3] = -1e-4;
  CHECK_THROWS_AS(write_sample_json(bad, dir.file("x.json")), InputError);
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}) == 0);
}

TEST_CASE("bad sample files give one line per problem", "[sample_json]") {
  TempDir dir;
  const std::string f = dir.file("s.json");
  REQUIRE(problems_of(small_doc(), dir).empty());

  using Lines = std::vector<std::string>;
  // Two stages, as for every input file: the schema (schemas/sample.schema.json: structure,
  // types, per-value limits), then the rules it cannot state; each stage reports all its problems.
  SECTION("schema stage: negative radius, unknown key, reported together") {
    json d = small_doc();
    d["bonds"][1][1] = 990;  // a semantic problem: not reported while the schema stage fails
    d["particles"][2][2] = -1e-4;
    d["bnds"] = json::array();
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 2);
    CHECK_THAT(lines[0], Catch::StartsWith(f + ": /bnds = []: unknown key; expected one of: "));
    CHECK(lines[1] == f + ": /particles/2/2 = -0.0001: must be > 0");
    d.erase("bnds");
    d["particles"][2][2] = 1e-4;
    CHECK(problems_of(d, dir) == Lines{f + ": /bonds/1/1 = 990: particle index out of range [0, 3)"});
  }
  SECTION("box: missing key, wrong type, empty range, unknown key") {
    json d = small_doc();
    d["box"].erase("yhi");
    d["box"]["periodic_x"] = "no";
    d["box"]["xhi"] = 0;
    d["box"]["zhi"] = 1;
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 3);
    CHECK(lines[0] == f + ": /box/periodic_x = \"no\": must be a boolean");
    CHECK(lines[1] == f + ": /box/yhi: missing required key");
    CHECK(lines[2] == f + ": /box/zhi = 1: unknown key; expected one of: periodic_x, periodic_y, "
                          "xhi, xlo, yhi, ylo");
  }
  SECTION("empty x range") {
    json d = small_doc();
    d["box"]["xhi"] = 0;
    CHECK(problems_of(d, dir) == Lines{f + ": /box/xhi = 0: must be > /box/xlo = 0"});
  }
  SECTION("array lengths and shapes") {
    json d = small_doc();
    d["bond_r0"] = {0.25};
    d["particles"][0] = {0.25, 0.5};
    d["bonds"][0] = {0, 0};
    CHECK(problems_of(d, dir) ==
          Lines{f + ": /particles/0 = [0.25,0.5]: must have at least 3 items"});
    d["particles"][0] = {0.25, 0.5, 0.125};
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 2);
    CHECK(lines[0] == f + ": /bonds/0 = [0,0]: a bond must join two different particles");
    CHECK(lines[1] == f + ": /bond_r0: has 1 entries, /bonds has 2");
  }
  SECTION("images, walls, stress free, duplicates") {
    json d = small_doc();
    d["bonds"].push_back({1, 0});  // same pair as bond 0
    d["bond_r0"].push_back(0.25);
    d["bond_yimage"].push_back(0);
    d["bond_ximage"] = {0, 1, 0};  // x is walled
    d["bond_yimage"][1] = 2;       // not an image
    d["particles"][0][0] = 1.5;    // outside [0, 1]
    CHECK(problems_of(d, dir) == Lines{f + ": /bond_yimage/1 = 2: must be <= 1"});
    d["bond_yimage"][1] = 0;
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 3);
    CHECK(lines[0] == f + ": /particles/0/0 = 1.5: centre must lie in the box x range [0, 1]");
    CHECK(lines[1] == f + ": /bond_ximage/1 = 1: must be 0: the box is not periodic in x");
    CHECK(lines[2] == f + ": /bonds/2 = [1,0]: same pair as /bonds/0");
  }
  SECTION("not stress free") {
    json d = small_doc();
    d["bond_r0"][0] = 0.3;
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 1);
    CHECK_THAT(
        lines[0],
        Catch::StartsWith(f + ": /bond_r0/0 = 0.3: must equal the reference centre distance 0.25"));
  }
  SECTION("periodic coordinates must be wrapped") {
    json d = small_doc();
    d["particles"][2][1] = 1.0;  // y = yhi on a periodic axis
    const Lines lines = problems_of(d, dir);
    REQUIRE(lines.size() == 1);
    CHECK(lines[0] == f + ": /particles/2/1 = 1: centre must lie in the box y range [0, 1) "
                          "(periodic: wrapped)");
  }
  SECTION("fixed and origin") {
    json d = small_doc();
    d["fixed"] = {2, 7, 2, 1.5};
    d["origin"] = 3;
    CHECK(problems_of(d, dir) == Lines{f + ": /fixed/3 = 1.5: must be an integer",
                                       f + ": /origin = 3: must be a string"});
    d["fixed"] = {2, 7, 2};
    d["origin"] = "test";
    CHECK(problems_of(d, dir) == Lines{f + ": /fixed/1 = 7: particle index out of range [0, 3)",
                                       f + ": /fixed/2 = 2: duplicate of /fixed/0"});
  }
  SECTION("missing required arrays; not an object") {
    json d = small_doc();
    d.erase("bond_yimage");
    d.erase("fixed");
    CHECK(problems_of(d, dir) == Lines{f + ": /bond_yimage: missing required key",
                                       f + ": /fixed: missing required key"});
    CHECK(problems_of(json::array(), dir) == Lines{f + ": / = []: must be an object"});
  }
  SECTION("JSON syntax error: one line with line and column") {
    std::ofstream(f) << "{\n  \"box\": {\"xlo\": 0,,\n}\n";
    try {
      read_sample_json(f);
      FAIL("no exception");
    } catch (const InputError& e) {
      REQUIRE(e.lines().size() == 1);
      CHECK_THAT(e.lines()[0], Catch::StartsWith(f + ":2:20: syntax error:"));
    }
  }
  SECTION("a missing file") {
    try {
      read_sample_json(dir.file("absent.json"));
      FAIL("no exception");
    } catch (const InputError& e) {
      REQUIRE(e.lines().size() == 1);
      CHECK_THAT(e.lines()[0], Catch::StartsWith(dir.file("absent.json") + ": cannot open"));
    }
  }
  SECTION("a bond written [j, i] is accepted and normalised") {
    json d = small_doc();
    d["bonds"][1] = {2, 1};
    d["bond_yimage"][1] = -1;
    const Sample s = [&] {
      std::ofstream(f) << d.dump();
      return read_sample_json(f);
    }();
    REQUIRE(s.bonds.size() == 2);
    CHECK((s.bonds[1].i == 1 && s.bonds[1].j == 2 && s.bonds[1].img_y == 1));
    CHECK(s.origin == "file " + f);
  }
}

}  // namespace ddem
