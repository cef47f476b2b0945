// Every enum value of every schema in schemas/ is understood by the C++ type it is read into, and
// prints back to the same name (issue: reliability, one input model): the readers dereference
// the parse result, so a value the schema allows but the parser lacks would be undefined
// behaviour, and a renamed enumerator would silently change the files ddem writes.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "calibrate/target.hpp"
#include "experiment/initial_fields.hpp"
#include "io/json_file.hpp"
#include "physics/material.hpp"
#include "sample/edges.hpp"
#include "sample/hex_lattice.hpp"
#include "sample/random_packing.hpp"
#include "study/study.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using RoundTrip = std::function<std::string(const std::string&)>;

/// parse, then print: "" when the parser does not know the name.
template <class Parse, class Print>
RoundTrip round_trip(Parse parse, Print print) {
  return [=](const std::string& s) {
    const auto v = parse(s);
    return v ? std::string(print(*v)) : std::string();
  };
}

/// The C++ reading of each enum-valued property, by the property's name (for arrays of enums,
/// the array's name). A schema enum under a name missing here fails the test: add its parser.
const std::map<std::string, RoundTrip>& readers() {
  using namespace ddem;
  static const std::map<std::string, RoundTrip> table = {
      {"fixed_edges", round_trip(parse_edge, edge_name)},
      {"edge", round_trip(parse_edge, edge_name)},
      {"component", round_trip(parse_axis, [](Axis a) { return to_string(a); })},
      {"axis", round_trip(parse_axis, [](Axis a) { return to_string(a); })},
      {"periodic", round_trip(parse_hex_periodicity, hex_periodicity_name)},
      {"fit", round_trip(parse_porosity_fit, porosity_fit_name)},
      {"plane", round_trip(parse_plane, [](Plane p) { return to_string(p); })},
      {"strain_scheme",
       round_trip(parse_strain_scheme, [](StrainScheme s) { return to_string(s); })},
      {"particle_area",
       round_trip(parse_particle_area, [](ParticleArea a) { return to_string(a); })},
      {"kinematics", round_trip(parse_kinematics, [](Kinematics k) { return to_string(k); })},
      {"experiment", round_trip(parse_experiment, [](ExperimentKind k) { return to_string(k); })},
  };
  return table;
}

/// "model" means Model in scenes and ModelChoice (with "auto") in targets.
RoundTrip model_reader(const std::string& schema_file) {
  using namespace ddem;
  if (schema_file == "target.schema.json")
    return round_trip(parse_model_choice, [](ModelChoice m) { return to_string(m); });
  return round_trip(parse_model, [](Model m) { return to_string(m); });
}

/// Enums that C++ reads as a flag, not an enum type: (schema file, property) -> why.
bool read_as_flag(const std::string& property) {
  return property == "scale";  // study LHS ranges: "log" or "linear", a bool in StudySpec
}

struct Found {
  std::string pointer, property;
  json values;
};

void collect(const json& node, const std::string& at, const std::string& property,
             std::vector<Found>& out) {
  if (node.is_object()) {
    if (node.contains("enum")) out.push_back({at, property, node["enum"]});
    for (const auto& [k, v] : node.items()) {
      // The property a subschema belongs to: the key under "properties", or the enclosing one
      // (items, $defs entries keep the array's / definition's name).
      const bool under_properties = at.size() >= 11 && at.rfind("/properties") == at.size() - 11;
      collect(v, at + "/" + k, under_properties ? k : property, out);
    }
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      collect(node[i], at + "/" + std::to_string(i), property, out);
  }
}

}  // namespace

TEST_CASE("every enum value of every schema parses in C++ and prints back to itself",
          "[io][json_schema]") {
  std::size_t checked = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(DDEM_SOURCE_DIR) / "schemas")) {
    const std::string file = entry.path().filename().string();
    std::vector<Found> found;
    collect(ddem::read_json_file(entry.path().string()), "", "", found);
    for (const auto& f : found) {
      INFO(file << " #" << f.pointer << " (property " << f.property << ")");
      if (read_as_flag(f.property)) continue;
      const auto it = readers().find(f.property);
      const RoundTrip read = f.property == "model" ? model_reader(file)
                             : it != readers().end() ? it->second
                                                     : RoundTrip{};
      REQUIRE(read);  // a schema enum without a C++ reader in the table above
      for (const auto& v : f.values) {
        INFO("value " << v.dump());
        REQUIRE(v.is_string());
        CHECK(read(v.get<std::string>()) == v.get<std::string>());
        ++checked;
      }
    }
  }
  CHECK(checked >= 30);  // 23 enums with 2 to 7 values each today
}

TEST_CASE("the study axes' limits of kt/kn and kn/Ep are the scene schema's", "[io][schema]") {
  // One statement per input model: a study point is a scene material, so its axis range must
  // be the material's (physics/material.hpp kMaxKtOverKn, kMaxKnOverEp; study/study.cpp).
  const json scene =
      ddem::read_json_file((fs::path(DDEM_SOURCE_DIR) / "schemas" / "scene.schema.json").string());
  const json& m = scene["$defs"]["material"]["properties"];
  CHECK(m["kt_over_kn"]["maximum"].get<double>() == ddem::kMaxKtOverKn);
  CHECK(m["kn_over_ep"]["maximum"].get<double>() == ddem::kMaxKnOverEp);
  using ddem::check_axis_value;
  CHECK(check_axis_value("kt_over_kn", ddem::kMaxKtOverKn).empty());
  CHECK_FALSE(check_axis_value("kt_over_kn", std::nextafter(ddem::kMaxKtOverKn, 2e6)).empty());
  CHECK(check_axis_value("kn_over_ep", ddem::kMaxKnOverEp).empty());
  CHECK(check_axis_value("kn_over_ep", 0.0).empty());  // rigid particles: DEM
  CHECK_FALSE(check_axis_value("kn_over_ep", std::nextafter(ddem::kMaxKnOverEp, 2e9)).empty());
}
