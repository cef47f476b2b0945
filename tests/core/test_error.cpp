// core/error.hpp: an InputError keeps each problem to one line whatever the input holds.
#include <catch2/catch.hpp>
#include <string>

#include "core/error.hpp"

namespace ddem {

TEST_CASE("InputError: control characters from the input are shown escaped, one line each",
          "[core]") {
  // e.g. a JSON key "kt_over_k\n" (found by the fuzzer) echoed in a problem's pointer
  const InputError e({std::string("f.json: /material/kt_over_k\n = 0.5: unknown key"),
                      std::string("a\tb\rc") + '\x01' + '\x7f' + "d", "plain: kept as is"});
  REQUIRE(e.problems().size() == 3);
  CHECK(e.problems()[0] == "f.json: /material/kt_over_k\\n = 0.5: unknown key");
  CHECK(e.problems()[1] == "a\\tb\\rc\\u0001\\u007fd");
  CHECK(e.problems()[2] == "plain: kept as is");
  // what() is the lines joined by newlines: exactly one newline between problems.
  const std::string what = e.what();
  CHECK(what == e.problems()[0] + "\n" + e.problems()[1] + "\n" + e.problems()[2]);
  // UTF-8 text is not control characters and stays readable.
  CHECK(InputError("f.json: /π = 1: unknown key").problems()[0] == "f.json: /π = 1: unknown key");
}

}  // namespace ddem
