#pragma once
// Reading JSON input files, and showing JSON values in one-line error messages.
//
// Every input file of ddem (scene, study, calibration targets) is read with read_json_file, so a
// missing file or a syntax error always reads the same way, as ONE line that names the file:
//   scene.json: cannot open: No such file or directory
//   scene.json:12:5: syntax error: unexpected '}'; expected string literal
// (line and column are 1-based; the column counts characters, not bytes, of the UTF-8 text).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.hpp"

namespace ddem {

/// Largest input file ddem reads (256 MiB: a sample of about 4 million discs).
constexpr std::uint64_t kMaxInputBytes = std::uint64_t{256} << 20;

/// Throws InputError (one line naming the file) unless `path` is a regular file that exists: a
/// folder, device or pipe (whose open would block) is refused before it is opened.
void require_regular_file(const std::string& path, const std::string& expected);

/// `read` of an input file that another names: `path`, given as the value `given` at `pointer`
/// of `file`. A problem with the whole of it (it cannot be opened or read, is not a regular file,
/// is too large) is placed at that pointer, so its one line names both files:
///   scene.json: /sample/file = "s.json": /data/s.json: cannot open: No such file or directory
/// Problems inside it (its syntax, its content) name it alone, as `read` gave them.
InputError at_reference(const InputError& e, const std::string& file, const std::string& pointer,
                        const nlohmann::json& given, const std::string& path);
template <class Read>
auto read_referenced(const std::string& file, const std::string& pointer, const nlohmann::json& given,
                     const std::string& path, Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const InputError& e) {
    throw at_reference(e, file, pointer, given, path);
  }
}

/// The text of the input file at `path`, read by the rules below (one problem line naming the
/// file when it cannot be read, is not a regular file (the rule asks for `expected`, e.g. "a CSV
/// file") or is larger than kMaxInputBytes). Every input file is read through it.
std::string read_input_text(const std::string& path, const std::string& expected);

/// Parses the JSON file at `path` (strict JSON: no comments, no trailing commas).
/// Throws ddem::InputError with exactly one problem line, prefixed by `path` as given, when the
/// file cannot be opened or read, is not a regular file, is larger than kMaxInputBytes, or is
/// not valid JSON (including numbers that overflow a double).
/// Note: nlohmann::json keeps object keys sorted, and a repeated key keeps its last value.
/// fingerprint: when given, set to the fingerprint of the bytes parsed (io/provenance.hpp).
nlohmann::json read_json_file(const std::string& path, nlohmann::json* fingerprint = nullptr);

/// Longest text display_value returns, in bytes.
constexpr std::size_t kDisplayWidth = 60;

/// The value as it appears after "=" in a problem line: compact JSON (strings quoted and
/// escaped, no spaces), numbers in shortest round-trip form with a short exponent
/// (-3e9, 0.25, 1e-5; integers as written), cut to at most kDisplayWidth bytes ending in "..."
/// when longer (never inside a UTF-8 character).
std::string display_value(const nlohmann::json& value);

/// The text of a JSON document ddem writes (indent as nlohmann's dump: -1 one line). A string
/// that is not valid UTF-8 (a file name's bytes: Linux allows any) is written with U+FFFD in
/// place of each bad byte instead of failing. Every JSON file and line ddem writes goes through it.
std::string json_text(const nlohmann::json& value, int indent = -1);

/// Writes a JSON file ddem produces: json_text(value, indent) and a newline, through
/// write_text_file (io/output_dir.hpp: whole or not at all, one line naming the file on failure).
void write_json_file(const std::string& path, const nlohmann::json& value, int indent = 2);

/// JSON pointer escaping of one reference token (RFC 6901): "~" -> "~0", "/" -> "~1".
std::string escape_token(const std::string& key);

}  // namespace ddem
