// io/provenance.hpp: the fingerprints a reader records are of the bytes it parsed, in the order
// the files were read (scene or study, then its sample file), and a file-given sample's identity
// (GivenSample::sha256, part of every study point key) is that same digest.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <variant>

#include <nlohmann/json.hpp>

#include "core/digest.hpp"
#include "io/json_file.hpp"
#include "io/provenance.hpp"
#include "io/sample_json.hpp"
#include "io/scene_json.hpp"
#include "io/study_json.hpp"
#include "sample/hex_lattice.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void check_print(const json& print, const fs::path& p) {
  const std::string bytes = text_of(p);
  CHECK(print.at("path") == p.string());
  CHECK(print.at("bytes") == bytes.size());
  CHECK(print.at("sha256") == ddem::sha256_hex(bytes));
}

}  // namespace

TEST_CASE("readers record the fingerprints of the bytes they parsed, in the order read", "[io][provenance]") {
  const fs::path dir = fs::temp_directory_path() / ("ddem-test-provenance-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  ddem::HexLatticeParams hp;
  hp.nx = 4;
  hp.ny = 4;
  hp.radius = 1e-4;
  ddem::write_sample_json(ddem::make_hex_lattice(hp), (dir / "s.json").string());
  const fs::path sample = dir / "s.json", scene = dir / "scene.json", study = dir / "study.json";
  std::ofstream(scene) << R"({"sample": {"file": "s.json"},
    "material": {"kn": 1e10, "kt_over_kn": 0, "rho_p": 2000}, "time": {"steps": 1}})";
  std::ofstream(study) << R"({"description": "fingerprints", "experiment": "elastic",
    "sample": {"file": "s.json"}, "material": {"kn": 1e10, "rho_p": 2000},
    "axes": {"kt_over_kn": [0, 0.5]}})";

  SECTION("read_json_file") {
    json print;
    const json doc = ddem::read_json_file(scene.string(), &print);
    CHECK(doc.contains("material"));
    check_print(print, scene);
  }
  SECTION("read_scene: the scene, then its sample file; the sample's identity is its digest") {
    const ddem::SceneInput in = ddem::read_scene(scene.string());
    REQUIRE(in.files.size() == 2);
    check_print(in.files[0], scene);
    check_print(in.files[1], sample);
    const auto& given = std::get<ddem::GivenSample>(in.sample_spec.source);
    CHECK(given.sha256 == in.files[1]["sha256"]);
    CHECK(ddem::fingerprint_paths(in.files) == std::vector<std::string>{scene.string(), sample.string()});
  }
  SECTION("read_study: the study file, then its sample file") {
    const ddem::StudyInput in = ddem::read_study(study.string());
    REQUIRE(in.files.size() == 2);
    check_print(in.files[0], study);
    check_print(in.files[1], sample);
  }
  fs::remove_all(dir);
}
