// io/study_json.hpp read_table: a table.json whose rows do not match its columns is an input
// error naming the file, never a row read past its values.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/study_json.hpp"

using nlohmann::json;

TEST_CASE("read_table: every row has one mean, sd and se per column", "[io][study_json]") {
  std::ifstream in(std::string(DDEM_SOURCE_DIR) + "/results/tables/phi-dem.json");
  std::stringstream text;
  text << in.rdbuf();
  const json table = json::parse(text.str());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ddem-test-table-" + std::to_string(::getpid()) + ".json")).string();
  for (const char* key : {"mean", "sd", "se"}) {
    INFO(key);
    json t = table;
    auto& values = t["rows"][3][key];
    values.erase(values.begin() + 2, values.end());
    std::ofstream(path) << t.dump();
    try {
      ddem::read_table(path);
      FAIL("a row with 2 values for 25 columns was read");
    } catch (const ddem::InputError& e) {
      REQUIRE(e.lines().size() == 1);
      CHECK(e.lines()[0] == path + ": a row's " + key + " has 2 values for 25 columns");
    }
  }
  std::ofstream(path) << table.dump();
  CHECK(ddem::read_table(path).rows.size() == table["rows"].size());
  std::filesystem::remove(path);
}
