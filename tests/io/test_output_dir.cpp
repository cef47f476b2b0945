// io/output_dir.hpp: require_space, the check that a run's outputs fit on the disk before it
// writes them (the rest of the output rules are tested end to end, tests/cli).
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "io/output_dir.hpp"

namespace ddem {
namespace {

TEST_CASE("require_space: a need the file system holds passes, one beyond it is one line naming it") {
  const std::string tmp = std::filesystem::temp_directory_path().string();
  CHECK_NOTHROW(require_space(tmp, 1, "one byte"));
  try {
    require_space(tmp, 1e30, "the 3 snapshots");
    FAIL("1e30 bytes fit");
  } catch (const InputError& e) {
    REQUIRE(e.lines().size() == 1);
    CHECK_THAT(e.lines()[0], Catch::StartsWith(tmp + ": the 3 snapshots need about 1e+15 PB; its file system has ") &&
                                 Catch::EndsWith(" free"));
  }
  // A folder not made yet: its parent's file system.
  CHECK_THROWS_AS(require_space(tmp + "/ddem-not-made-yet", 1e30, "x"), InputError);
  CHECK_NOTHROW(require_space(tmp + "/ddem-not-made-yet", 1, "x"));
}

}  // namespace
}  // namespace ddem
