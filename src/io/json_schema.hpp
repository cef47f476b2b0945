#pragma once
// Validation of JSON input against the project's JSON Schema (draft 2020-12) files.
//
// The schemas in schemas/ are the one place that states the structure, limits and defaults of
// every input file; they are embedded into the binary and checked here, so C++ only adds the
// semantic checks a schema cannot express. Debian has no C++ validator, so this is a small one
// for the subset of keywords the project uses:
//
//   type (a name or an array of names; "integer" is any number with an integral value, e.g. 2.0;
//        "number" accepts integers), enum, const,
//   minimum, maximum, exclusiveMinimum, exclusiveMaximum,        (numbers only)
//   minLength, maxLength                                           (strings; counted in characters)
//   minItems, maxItems, uniqueItems, items (a schema), prefixItems (arrays)
//   properties, required, additionalProperties (a schema or false), minProperties, maxProperties
//   allOf, anyOf, oneOf, not, if/then/else,
//   $ref (local only: "#" or "#/json/pointer" into the root schema, usually "#/$defs/name"), $defs.
// Annotations, ignored: $schema, $id, $comment, title, description, default, examples,
// deprecated, readOnly, writeOnly and any key starting with "x-".
// Any other keyword (pattern, format, patternProperties, ...) or a malformed keyword value makes
// validate and with_defaults throw std::logic_error naming it: the schema is the developers' file,
// so that is a bug, caught by the tests that load every schema.
//
// Problems are worded as one line each and formatted by Problem::line as
// "scene.json: /solver/dt = -1: must be > 0". The rules (N, X are the schema's values; numbers in
// shortest form, 1e9 not 1e+09; tests/io/test_json_schema.cpp checks every one):
//   type          must be a number | an integer | a string | a boolean | an object | an array |
//                 null; for a list: "must be a number or a string", "must be a, b or c"
//   enum          unknown; expected one of: dem, ddem       (all strings, in schema order)
//                 must be one of: 1, 2, "a"                 (otherwise, as JSON)
//   const         must be X
//   minimum ...   must be >= N | must be > N | must be <= N | must be < N
//   minLength     must not be empty (N = 1) | must have at least N characters
//   maxLength     must have at most N characters
//   minItems      must have at least N items          maxItems  must have at most N items
//   uniqueItems   repeats item I                      (at the later item)
//   items: false  must be empty | must have at most N items   (N = the prefixItems)
//   required      missing required key                (at the missing key, no value)
//   additionalProperties: false
//                 unknown key; expected one of: a, b, c   (at the key, with its value)
//                 unknown key; this object takes no keys
//   min/maxProperties  must have at least N keys | must have at most N keys
//   false schema  is not allowed here
//   oneOf         must have exactly one of: file, hex, random   (branches of "required" only;
//                 a branch of several keys reads "a + b"); matches more than one alternative
//                 (": title, title" when the matching branches have titles)
//   anyOf         must have at least one of: a, b     (branches of "required" only)
//   not           key not allowed here (not {"required": [k]}, at k) | must not have all of: a, b
//                 | must not be X (const) | must not be one of: X, Y (enum)
//                 | must not match the schema under "not"
// oneOf/anyOf with other branches, when none matches, report the best branch's own problems;
// allOf, $ref and if/then/else report the problems of the subschemas they apply.
//
// Note: nlohmann::json keeps object keys sorted, so "schema order" for property names and
// "document order" for an instance's keys are alphabetical; array elements (enum values,
// required names, list items) keep their order.
#include "core/error.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ddem {

/// All problems of `instance` against `schema` (never stops at the first), without duplicates,
/// in document order: parents before children, object keys in nlohmann's (sorted) order, array
/// items by index, and several problems of one value in the order of the keywords above.
/// Once a value has the wrong type, no other keyword of that (sub)schema is checked for it.
/// oneOf/anyOf: when every branch consists of "required" only, a failure is one problem at the
/// object, "must have exactly one of: file, hex, random" ("at least one of" for anyOf);
/// otherwise, when no branch matches, the problems of the branch with the fewest problems
/// (ties: the first); when several oneOf branches match, "matches more than one alternative".
/// Throws std::logic_error if `schema` uses an unsupported keyword or is malformed.
/// Each problem's `where` is the RFC 6901 pointer to the offending value ("/" for the root; for a
/// missing required key, where the key should be), its `value` the display_value
/// (io/json_file.hpp) of that value (for an unknown key, the key's value; empty for a missing key
/// or "must have exactly one of: a, b") and its `rule` worded for a user ("must be >= 0",
/// "unknown; expected one of: dem, ddem", ...); its file is left to the caller.
std::vector<Problem> validate(const nlohmann::json& instance, const nlohmann::json& schema);

/// Copy of `instance` in which every missing object property whose schema has a "default" (in
/// "properties", directly or through its "$ref") is filled in, recursively: inside present and
/// defaulted values, array "items"/"prefixItems", "additionalProperties" schemas, "$ref"s,
/// "allOf", the oneOf/anyOf branch the instance matches (anyOf: the first) and the then/else
/// branch that applies. A defaulted value is itself completed (a default of {} gets the defaults
/// of its own properties). Properties without a default stay absent.
/// Precondition: validate(instance, schema) returned no problem (otherwise the result is
/// unspecified, but no exception is thrown for it). Throws std::logic_error as validate does.
nlohmann::json with_defaults(const nlohmann::json& instance, const nlohmann::json& schema);

/// Most problem lines of one file that an InputError lists; the rest are counted in one last
/// line "FILE: ... and N more problems" (a sample of 10^6 bad discs gives 101 lines, not 10^6).
constexpr std::size_t kMaxProblemLines = 100;

/// InputError of `problems` in `file`, at most kMaxProblemLines of them and then the count of the
/// rest: every reader of an input file raises its problems through this.
InputError capped(std::vector<Problem> problems, const std::string& file);

/// The embedded schema schemas/NAME.schema.json ("scene", "sample", "study", "target"); throws
/// std::logic_error when there is none.
nlohmann::json schema(const std::string& name);

/// The one validation path of every input file: `raw` checked against the embedded schema
/// `schema_name`; InputError with one "FILE: /pointer = value: rule" line per problem (at most
/// kMaxProblemLines). C++ then adds only the semantic checks a schema cannot state.
void check_schema(const nlohmann::json& raw, const std::string& schema_name,
                  const std::string& file);

/// check_schema, then `raw` returned with every default filled in (with_defaults).
nlohmann::json validated(const nlohmann::json& raw, const std::string& schema_name,
                         const std::string& file);

}  // namespace ddem
