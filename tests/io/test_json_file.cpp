// Tests for io/json_file.hpp: reading JSON files with one-line errors, and display_value.
#include <catch2/catch.hpp>
#include <sys/stat.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/error.hpp"
#include "io/json_file.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A fresh folder under the system's temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir()
      : path_(fs::temp_directory_path() /
              ("ddem_test_json_file_" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // Writes `text` byte for byte to NAME in the folder; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path file = path_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

// The problem lines of the InputError that read_json_file(path) throws; fails if none is thrown.
std::vector<std::string> read_problems(const std::string& path) {
  try {
    ddem::read_json_file(path);
  } catch (const ddem::InputError& e) {
    return e.lines();
  }
  FAIL("read_json_file(\"" << path << "\") did not throw");
  return {};
}

std::string the_problem(const std::string& path) {
  const auto problems = read_problems(path);
  REQUIRE(problems.size() == 1);
  return problems.front();
}

}  // namespace

using ddem::display_value;
using ddem::read_json_file;

TEST_CASE("read_json_file parses a valid file", "[io][json_file]") {
  TempDir dir;
  const auto path =
      dir.write("scene.json", "{\n  \"model\": \"ddem\",\n  \"E\": 7e10,\n  \"n\": [1, 2]\n}\n");
  const json j = read_json_file(path);
  CHECK(j == json{{"model", "ddem"}, {"E", 7e10}, {"n", {1, 2}}});
}

TEST_CASE("read_json_file reports a file it cannot open or read in one line", "[io][json_file]") {
  TempDir dir;
  const std::string missing = dir.path() + "/scene.json";
  CHECK(the_problem(missing) == missing + ": cannot open: No such file or directory");
  CHECK(the_problem(dir.path()) ==
        dir.path() + ": not a regular file (a folder, device or pipe); give a JSON file");
  // A device is never read (/dev/zero would be read without bound), nor a pipe.
  CHECK(the_problem("/dev/zero") ==
        "/dev/zero: not a regular file (a folder, device or pipe); give a JSON file");
  const std::string fifo = dir.path() + "/fifo.json";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(the_problem(fifo) == fifo + ": not a regular file (a folder, device or pipe); give a JSON file");
}

TEST_CASE("read_json_file refuses a file above the input size limit", "[io][json_file]") {
  TempDir dir;
  const std::string big = dir.path() + "/big.json";
  {
    std::ofstream f(big);
    f << "[";
  }
  std::filesystem::resize_file(big, ddem::kMaxInputBytes + 1);  // sparse: no disk used
  CHECK(the_problem(big) == big + ": " + std::to_string(ddem::kMaxInputBytes + 1) +
                                " bytes: larger than the limit of " +
                                std::to_string(ddem::kMaxInputBytes) + " bytes for an input file");
}

TEST_CASE("read_json_file refuses duplicate keys, one line each at the key's pointer", "[io][json_file]") {
  TempDir dir;
  // nlohmann keeps the last of two values silently: kn -5 then 1e10 would read as valid.
  const auto path = dir.write("scene.json",
                              "{\"material\": {\"kn\": -5, \"kn\": 1e10},\n"
                              " \"probes\": {\"near\": [[0, 0], {\"a/b\": 1, \"a/b\": 2}]},\n"
                              " \"time\": 1, \"time\": 2, \"time\": 3}\n");
  const auto lines = read_problems(path);
  REQUIRE(lines.size() == 4);
  const std::string rule = ": duplicate key: given more than once in its object";
  CHECK_THAT(lines[0], Catch::StartsWith(path + ": /material/kn" + rule));
  CHECK_THAT(lines[1], Catch::StartsWith(path + ": /probes/near/1/a~1b" + rule));
  CHECK_THAT(lines[2], Catch::StartsWith(path + ": /time" + rule));
  CHECK_THAT(lines[3], Catch::StartsWith(path + ": /time" + rule));
  // The same key in different objects, or an array of objects, is no duplicate.
  const auto fine = dir.write("fine.json", "[{\"a\": 1}, {\"a\": 2}, {\"b\": {\"a\": 3}, \"a\": [4]}]");
  CHECK(read_json_file(fine).size() == 3);
}

TEST_CASE("read_json_file reports a syntax error with line and column", "[io][json_file]") {
  TempDir dir;
  SECTION("a trailing comma on line 4") {
    const auto path = dir.write("scene.json",
                                "{\n"
                                "  \"model\": \"ddem\",\n"
                                "  \"sizes\": [1, 2,\n"
                                "    ]\n"
                                "}\n");
    CHECK(the_problem(path) ==
          path + ":4:5: syntax error: unexpected ']'; expected '[', '{', or a literal");
  }
  SECTION("a missing colon") {
    const auto path = dir.write("scene.json", "{\n  \"a\": 1,\n  \"b\" 2\n}");
    CHECK(the_problem(path) ==
          path + ":3:7: syntax error: unexpected number literal; expected ':'");
  }
  SECTION("a brace left open at the end of the file") {
    const auto path = dir.write("scene.json", "{\n  \"a\": 1\n");
    CHECK(the_problem(path) == path + ":3:1: syntax error: unexpected end of input; expected '}'");
  }
  SECTION("an empty file") {
    const auto path = dir.write("scene.json", "");
    CHECK(the_problem(path) ==
          path + ":1:1: syntax error: unexpected end of input; expected '[', '{', or a literal");
  }
  SECTION("text after the value") {
    const auto path = dir.write("scene.json", "{}\n}\n");
    CHECK(the_problem(path) == path + ":2:1: syntax error: unexpected '}'; expected end of input");
  }
  SECTION("the column counts characters, not bytes") {
    // "é" is two bytes in UTF-8; the unexpected '}' is the 10th character (12th byte) of line 2.
    const auto path = dir.write("scene.json", "{\n  \"\xC3\xA9t\xC3\xA9\": }");
    CHECK(the_problem(path) ==
          path + ":2:10: syntax error: unexpected '}'; expected '[', '{', or a literal");
  }
  SECTION("a number too large for a double points to the number") {
    const auto path = dir.write("scene.json", "{\n  \"E\": 1e999\n}\n");
    CHECK(the_problem(path) == path + ":2:8: syntax error: number overflow parsing '1e999'");
  }
  SECTION("a control character in a string; a long 'last read' is cut short") {
    const std::string long_text(100, 'x');
    const auto path = dir.write("scene.json", "[\"" + long_text + "\n\"]");
    const std::string line = the_problem(path);
    INFO(line);
    CHECK(line.rfind(path + ":1:103: syntax error: invalid string: control character U+000A", 0) ==
          0);
    CHECK(line.find("last read: '\"" + std::string(29, 'x') + "...'") != std::string::npos);
    CHECK(line.size() < path.size() + 160);
  }
}

TEST_CASE("read_json_file's line and column agree with nlohmann's own", "[io][json_file]") {
  // nlohmann counts columns in bytes and puts an error *at* a newline on the next line, column 0;
  // these texts avoid both, so the two must agree exactly.
  TempDir dir;
  const char* texts[] = {
      "{\"a\": [1, 2,, 3]}",
      "{\n\n   \"a\": tru,\n}",
      "[\n 1,\n 2 33]",
      "{\n  \"a\": {\n    \"b\": [true, false nul]\n  }\n}",
  };
  for (const char* text : texts) {
    std::string expected;
    try {
      const json parsed = json::parse(text);
      FAIL("no syntax error in " << parsed.dump());
    } catch (const json::parse_error& e) {
      // "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
      const std::string what = e.what();
      const auto at = what.find("line ") + 5;
      const auto comma = what.find(", column ", at);
      const auto colon = what.find(':', comma);
      expected =
          ":" + what.substr(at, comma - at) + ":" + what.substr(comma + 9, colon - comma - 9) + ":";
    }
    REQUIRE_FALSE(expected.empty());
    const auto path = dir.write("t.json", text);
    const std::string line = the_problem(path);
    INFO(text << "\n" << line);
    CHECK(line.rfind(path + expected + " syntax error: ", 0) == 0);
  }
}

TEST_CASE("display_value shows a value compactly in one line", "[io][json_file]") {
  CHECK(display_value(json("ddme")) == "\"ddme\"");
  CHECK(display_value(json("a\"b\n")) == "\"a\\\"b\\n\"");
  CHECK(display_value(json(nullptr)) == "null");
  CHECK(display_value(json(true)) == "true");
  CHECK(display_value(json(42)) == "42");
  CHECK(display_value(json(-7)) == "-7");
  CHECK(display_value(json(18446744073709551615ULL)) == "18446744073709551615");
  CHECK(display_value(json(-3e9)) == "-3e9");
  CHECK(display_value(json(7e10)) == "7e10");
  CHECK(display_value(json(0.25)) == "0.25");
  CHECK(display_value(json(1e-5)) == "1e-5");
  CHECK(display_value(json(2.0)) == "2");
  CHECK(display_value(json(0.1)) == "0.1");
  CHECK(display_value(json(1.0 / 3.0)) == "0.3333333333333333");
  CHECK(display_value(json(123456.5)) == "123456.5");
  CHECK(display_value(json::parse(R"({"b": [1, 2.5, "x"], "a": {}})")) ==
        R"({"a":{},"b":[1,2.5,"x"]})");
  CHECK(display_value(json::array()) == "[]");
}

TEST_CASE("display_value cuts long values to kDisplayWidth with '...'", "[io][json_file]") {
  const std::string long_string(200, 'a');
  const std::string shown = display_value(json(long_string));
  CHECK(shown.size() == ddem::kDisplayWidth);
  CHECK(shown == "\"" + std::string(ddem::kDisplayWidth - 4, 'a') + "...");

  json big = json::array();
  for (int i = 0; i < 10000; ++i) big.push_back(i);
  const std::string array_shown = display_value(big);
  CHECK(array_shown.size() == ddem::kDisplayWidth);
  CHECK(array_shown.rfind("[0,1,2,3,", 0) == 0);
  CHECK(array_shown.substr(array_shown.size() - 3) == "...");

  // Exactly kDisplayWidth characters is shown whole.
  const std::string fits(ddem::kDisplayWidth - 2, 'b');
  CHECK(display_value(json(fits)) == "\"" + fits + "\"");

  // Never cut inside a UTF-8 character: a string of two-byte "é"s.
  std::string accents;
  for (int i = 0; i < 100; ++i) accents += "\xC3\xA9";
  const std::string cut = display_value(json(accents));
  CHECK(cut.size() <= ddem::kDisplayWidth);
  CHECK(cut.substr(cut.size() - 3) == "...");
  CHECK((static_cast<unsigned char>(cut[cut.size() - 4]) & 0xC0) != 0xC0);      // not a lead byte
  CHECK(json::parse("\"" + cut.substr(1, cut.size() - 4) + "\"").is_string());  // valid UTF-8
}
