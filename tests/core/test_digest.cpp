#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/data_dir.hpp"
#include "core/digest.hpp"
#include "core/error.hpp"

using namespace ddem;

TEST_CASE("sha256_hex matches the FIPS 180-4 test vectors", "[core]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST_CASE("data_dir finds the reference sample, and DDEM_DATA_DIR overrides it", "[core]") {
  // A build that is not installed falls back to the source tree's data/.
  const std::string found = data_file("seed682.json");
  CHECK(std::filesystem::exists(found));
  CHECK(std::filesystem::equivalent(found, std::string(DDEM_DATA_DIR) + "/seed682.json"));

  const auto dir = std::filesystem::temp_directory_path() / "ddem-test-data-dir";
  std::filesystem::create_directories(dir);
  ::setenv("DDEM_DATA_DIR", dir.c_str(), 1);
  CHECK(data_dir() == dir.string());
  ::setenv("DDEM_DATA_DIR", (dir / "missing").c_str(), 1);
  CHECK_THROWS_AS(data_dir(), InputError);
  ::unsetenv("DDEM_DATA_DIR");
  std::filesystem::remove_all(dir);
}
