// core/error.hpp: a Problem is where, value and rule; an InputError keeps each problem to one
// line whatever the input holds, and is placed and named by the layers above.
#include <catch2/catch.hpp>
#include <string>

#include "core/error.hpp"

namespace ddem {

TEST_CASE("InputError: control characters from the input are shown escaped, one line each",
          "[core]") {
  // e.g. a JSON key "kt_over_k\n" (found by the fuzzer) echoed in a problem's pointer
  const InputError e({Problem{"/material/kt_over_k\n", "0.5", "unknown key", "f.json"},
                      Problem{"", "", std::string("a\tb\rc") + '\x01' + '\x7f' + "d"},
                      Problem{"plain", "", "kept as is"}});
  REQUIRE(e.lines().size() == 3);
  CHECK(e.lines()[0] == "f.json: /material/kt_over_k\\n = 0.5: unknown key");
  CHECK(e.lines()[1] == "a\\tb\\rc\\u0001\\u007fd");
  CHECK(e.lines()[2] == "plain: kept as is");
  // what() is the lines joined by newlines: exactly one newline between problems.
  const std::string what = e.what();
  CHECK(what == e.lines()[0] + "\n" + e.lines()[1] + "\n" + e.lines()[2]);
  // UTF-8 text is not control characters and stays readable.
  CHECK(InputError(Problem{"/π", "1", "unknown key", "f.json"}).lines()[0] == "f.json: /π = 1: unknown key");
  // Bytes outside a UTF-8 character (Linux file names may hold any) as \xNN: the line stays
  // valid UTF-8. A lone lead or continuation byte, an overlong form, a surrogate, a code point
  // above U+10FFFF, a sequence cut by the end; the 2-, 3- and 4-byte characters beside them kept.
  CHECK(InputError(file_problem("n\xff\x80.json", "cannot open")).lines()[0] == "n\\xff\\x80.json: cannot open");
  CHECK(InputError(file_problem("\xc0\xaf \xed\xa0\x80 \xf4\x90\x80\x80 é€😀 \xe2\x82", "r")).lines()[0] ==
        "\\xc0\\xaf \\xed\\xa0\\x80 \\xf4\\x90\\x80\\x80 é€😀 \\xe2\\x82: r");
}

TEST_CASE("Problem::line: the parts that are there, joined as FILE: WHERE = VALUE: RULE", "[core]") {
  CHECK(Problem{"/time/dt", "-1", "must be > 0", "s.json"}.line() == "s.json: /time/dt = -1: must be > 0");
  CHECK(Problem{"/time", "", "give time.dt", "s.json"}.line() == "s.json: /time: give time.dt");
  CHECK(file_problem("s.json", "cannot open: No such file").line() == "s.json: cannot open: No such file");
  CHECK(Problem{"", "3 bytes", "too large", "s.json"}.line() == "s.json: 3 bytes: too large");
  // A text position joins the file name without a space, as compilers write it.
  CHECK(Problem{"12:5", "", "syntax error", "s.json"}.line() == "s.json:12:5: syntax error");
  CHECK(Problem{"rmin", "-1", "must be > 0"}.line() == "rmin = -1: must be > 0");
}

TEST_CASE("InputError::within and in_file place a lower layer's problems in the file", "[core]") {
  const InputError low({Problem{"rmin", "-1", "must be > 0"}, Problem{"", "", "no particles"},
                        Problem{"/time/dt", "0", "must be > 0"}, Problem{"3:4", "", "syntax error", "other.json"}});
  const InputError placed = low.within("random").within("/sample").in_file("scene.json");
  REQUIRE(placed.lines().size() == 4);
  CHECK(placed.lines()[0] == "scene.json: /sample/random/rmin = -1: must be > 0");
  CHECK(placed.lines()[1] == "scene.json: /sample/random: no particles");
  // Absolute pointers and text positions are already placed; a named file stays named.
  CHECK(placed.lines()[2] == "scene.json: /time/dt = 0: must be > 0");
  CHECK(placed.lines()[3] == "other.json:3:4: syntax error");
  // The root pointer "" places relative paths at the top of the document.
  CHECK(InputError(Problem{"particles/3", "r = 0", "must be > 0"}).within("").lines()[0] ==
        "/particles/3 = r = 0: must be > 0");
  CHECK_THROWS_AS(throw_if_any({Problem{"a", "", "b"}}), InputError);
  CHECK_NOTHROW(throw_if_any({}));
  CHECK(joined_lines(low) == "rmin = -1: must be > 0; no particles; /time/dt = 0: must be > 0; other.json:3:4: syntax error");
}

}  // namespace ddem
