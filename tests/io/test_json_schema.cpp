// Tests for io/json_schema.hpp: every supported keyword, every rule's wording, defaults, and the
// developer error for an unsupported keyword. Schemas are small and inline; the last cases load
// the project's own schemas/*.schema.json and json_schema_cases.json (shared with the
// cross-check against Python's jsonschema, tests/io/check_json_schema_cases.py).
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/json_file.hpp"
#include "io/json_schema.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Lines = std::vector<std::string>;

// The problems of `instance` as the user sees them, for file "f.json".
Lines lines(const json& instance, const json& schema) {
  Lines out;
  for (auto p : ddem::validate(instance, schema)) {
    p.file = "f.json";
    out.push_back(p.line());
  }
  return out;
}

Lines lines(const char* instance, const char* schema) {
  return lines(json::parse(instance), json::parse(schema));
}

bool valid(const json& instance, const json& schema) {
  return ddem::validate(instance, schema).empty();
}

// The std::logic_error message validate throws for `schema`, or "" if it does not throw.
std::string schema_error(const char* schema) {
  try {
    ddem::validate(json::object(), json::parse(schema));
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// --- type ----------------------------------------------------------------------------------

TEST_CASE("type: every type name and its wording", "[io][json_schema]") {
  CHECK(lines(R"("x")", R"({"type": "number"})") == Lines{"f.json: / = \"x\": must be a number"});
  CHECK(lines("1.5", R"({"type": "integer"})") == Lines{"f.json: / = 1.5: must be an integer"});
  CHECK(lines("1", R"({"type": "string"})") == Lines{"f.json: / = 1: must be a string"});
  CHECK(lines("0", R"({"type": "boolean"})") == Lines{"f.json: / = 0: must be a boolean"});
  CHECK(lines("[]", R"({"type": "object"})") == Lines{"f.json: / = []: must be an object"});
  CHECK(lines("{}", R"({"type": "array"})") == Lines{"f.json: / = {}: must be an array"});
  CHECK(lines("false", R"({"type": "null"})") == Lines{"f.json: / = false: must be null"});
}

TEST_CASE("type: integer is any integral number, number accepts integers", "[io][json_schema]") {
  const json integer = {{"type", "integer"}};
  const json number = {{"type", "number"}};
  CHECK(valid(3, integer));
  CHECK(valid(-3, integer));
  CHECK(valid(3.0, integer));
  CHECK(valid(18446744073709551615ULL, integer));
  CHECK_FALSE(valid(3.5, integer));
  CHECK_FALSE(valid(true, integer));
  CHECK_FALSE(valid("3", integer));
  CHECK(valid(3, number));
  CHECK(valid(-2.5e-9, number));
  CHECK_FALSE(valid(true, number));
  CHECK_FALSE(valid(nullptr, number));
}

TEST_CASE("type: an array of names lists the alternatives", "[io][json_schema]") {
  CHECK(valid(1, json::parse(R"({"type": ["number", "string"]})")));
  CHECK(valid("a", json::parse(R"({"type": ["number", "string"]})")));
  CHECK(lines("true", R"({"type": ["number", "string"]})") ==
        Lines{"f.json: / = true: must be a number or a string"});
  CHECK(lines("[]", R"({"type": ["number", "string", "null"]})") ==
        Lines{"f.json: / = []: must be a number, a string or null"});
}

TEST_CASE("type: a value of the wrong type gets that one problem only", "[io][json_schema]") {
  // minimum/enum would not apply to a string anyway; a type error says it all.
  CHECK(
      lines(
          R"({"E": "big"})",
          R"({"properties": {"E": {"type": "number", "exclusiveMinimum": 0, "enum": [1, 2]}}})") ==
      Lines{"f.json: /E = \"big\": must be a number"});
}

// --- values --------------------------------------------------------------------------------

TEST_CASE("enum: strings are listed bare in schema order, other values as JSON",
          "[io][json_schema]") {
  const char* models = R"({"properties": {"model": {"enum": ["dem", "ddem"]}}})";
  CHECK(lines(R"({"model": "ddme"})", models) ==
        Lines{"f.json: /model = \"ddme\": unknown; expected one of: dem, ddem"});
  CHECK(lines(R"({"model": "ddem"})", models).empty());
  CHECK(lines("3", R"({"enum": [1, 2]})") == Lines{"f.json: / = 3: must be one of: 1, 2"});
  CHECK(lines("\"1\"", R"({"enum": [1, "a", null]})") ==
        Lines{"f.json: / = \"1\": must be one of: 1, \"a\", null"});
  CHECK(valid(2.0, json::parse(R"({"enum": [1, 2]})")));  // 2.0 == 2 in JSON Schema
  CHECK(valid(json::parse(R"({"a": [1]})"), json::parse(R"({"enum": [{"a": [1]}]})")));
}

TEST_CASE("const", "[io][json_schema]") {
  CHECK(lines(R"("dem")", R"({"const": "ddem"})") ==
        Lines{"f.json: / = \"dem\": must be \"ddem\""});
  CHECK(lines("2", R"({"const": 1})") == Lines{"f.json: / = 2: must be 1"});
  CHECK(lines(R"("ddem")", R"({"const": "ddem"})").empty());
  CHECK(valid(1.0, json::parse(R"({"const": 1})")));
}

TEST_CASE("minimum, maximum, exclusiveMinimum, exclusiveMaximum", "[io][json_schema]") {
  // The example of conventions.md, "Bad input gets one clear line per problem".
  CHECK(lines(R"({"E": -3e9})",
              R"({"properties": {"E": {"type": "number", "exclusiveMinimum": 0}}})") ==
        Lines{"f.json: /E = -3e9: must be > 0"});
  CHECK(lines("0", R"({"exclusiveMinimum": 0})") == Lines{"f.json: / = 0: must be > 0"});
  CHECK(lines("-1", R"({"minimum": 0})") == Lines{"f.json: / = -1: must be >= 0"});
  CHECK(lines("1", R"({"exclusiveMaximum": 1})") == Lines{"f.json: / = 1: must be < 1"});
  CHECK(lines("1.5", R"({"maximum": 1})") == Lines{"f.json: / = 1.5: must be <= 1"});
  // Bounds print in shortest form, exponents short.
  CHECK(lines("2e9", R"({"maximum": 1e9})") == Lines{"f.json: / = 2e9: must be <= 1e9"});
  CHECK(lines("0.1", R"({"minimum": 0.25})") == Lines{"f.json: / = 0.1: must be >= 0.25"});
  CHECK(lines("-0.5", R"({"minimum": -1e-3})") == Lines{"f.json: / = -0.5: must be >= -0.001"});
  // The bounds themselves.
  CHECK(valid(0, json::parse(R"({"minimum": 0, "maximum": 0})")));
  CHECK(valid(0.5, json::parse(R"({"exclusiveMinimum": 0, "exclusiveMaximum": 1})")));
  // Exact for large integers (a double would round 2^63 + 1 down to the bound).
  CHECK_FALSE(valid(json::parse("9223372036854775809"),
                    json::parse(R"({"maximum": 9223372036854775808})")));
  CHECK(valid(-5, json::parse(R"({"maximum": 9223372036854775808})")));
  // Both bounds broken at once: two problems, in keyword order.
  CHECK(lines("-1", R"({"minimum": 0, "exclusiveMinimum": 0})") ==
        Lines{"f.json: / = -1: must be >= 0", "f.json: / = -1: must be > 0"});
  // Numeric keywords ignore non-numbers (type says what is expected).
  CHECK(valid("x", json::parse(R"({"minimum": 0})")));
}

TEST_CASE("minLength and maxLength count characters", "[io][json_schema]") {
  CHECK(
      lines(R"({"name": ""})", R"({"properties": {"name": {"type": "string", "minLength": 1}}})") ==
      Lines{"f.json: /name = \"\": must not be empty"});
  CHECK(lines(R"("ab")", R"({"minLength": 3})") ==
        Lines{"f.json: / = \"ab\": must have at least 3 characters"});
  CHECK(lines(R"("abcd")", R"({"maxLength": 3})") ==
        Lines{"f.json: / = \"abcd\": must have at most 3 characters"});
  CHECK(lines(R"("ab")", R"({"maxLength": 1})") ==
        Lines{"f.json: / = \"ab\": must have at most 1 character"});
  CHECK(
      valid(json("\xC3\xA9\xC3\xA9\xC3\xA9"), json::parse(R"({"maxLength": 3, "minLength": 3})")));
  CHECK(valid(3, json::parse(R"({"minLength": 1})")));
}

// --- arrays --------------------------------------------------------------------------------

TEST_CASE("minItems, maxItems, uniqueItems", "[io][json_schema]") {
  CHECK(lines("[1]", R"({"minItems": 2})") == Lines{"f.json: / = [1]: must have at least 2 items"});
  CHECK(lines("[]", R"({"minItems": 1})") == Lines{"f.json: / = []: must have at least 1 item"});
  CHECK(lines("[1,2,3,4,5]", R"({"maxItems": 4})") ==
        Lines{"f.json: / = [1,2,3,4,5]: must have at most 4 items"});
  CHECK(lines("[1,2,1,3,2]", R"({"uniqueItems": true})") ==
        Lines{"f.json: /2 = 1: repeats item 0", "f.json: /4 = 2: repeats item 1"});
  CHECK(valid(json::parse("[1,1]"), json::parse(R"({"uniqueItems": false})")));
  CHECK(valid(json::parse("{}"), json::parse(R"({"minItems": 1})")));
}

TEST_CASE("items checks every element, prefixItems the first ones", "[io][json_schema]") {
  CHECK(
      lines("[1, -2, 3, -4]", R"({"type": "array", "items": {"type": "number", "minimum": 0}})") ==
      Lines{"f.json: /1 = -2: must be >= 0", "f.json: /3 = -4: must be >= 0"});
  const char* pair = R"({"prefixItems": [{"type": "string"}, {"type": "number"}], "items": false})";
  CHECK(lines(R"(["a", 1])", pair).empty());
  CHECK(lines(R"(["a"])", pair).empty());  // prefixItems alone does not require the items
  CHECK(lines(R"([1, "a"])", pair) ==
        Lines{"f.json: /0 = 1: must be a string", "f.json: /1 = \"a\": must be a number"});
  CHECK(lines(R"(["a", 1, 2])", pair) ==
        Lines{"f.json: / = [\"a\",1,2]: must have at most 2 items"});
  CHECK(lines("[1]", R"({"items": false})") == Lines{"f.json: / = [1]: must be empty"});
  CHECK(lines(R"(["a", 1, "b"])",
              R"({"prefixItems": [{"type": "string"}], "items": {"type": "number"}})") ==
        Lines{"f.json: /2 = \"b\": must be a number"});
}

// --- objects -------------------------------------------------------------------------------

TEST_CASE("required, properties, additionalProperties", "[io][json_schema]") {
  const char* schema = R"({
    "type": "object",
    "required": ["model", "E"],
    "properties": {"model": {"enum": ["dem", "ddem"]}, "E": {"type": "number"}, "nu": {"type": "number"}},
    "additionalProperties": false
  })";
  CHECK(lines(R"({"model": "dem", "E": 1})", schema).empty());
  CHECK(lines(R"({"model": "dem"})", schema) == Lines{"f.json: /E: missing required key"});
  // Property names are listed in nlohmann's (sorted) order: E, model, nu.
  CHECK(lines(R"({"model": "dem", "E": 1, "mu": 0.3})", schema) ==
        Lines{"f.json: /mu = 0.3: unknown key; expected one of: E, model, nu"});
  CHECK(lines(R"({"E": 1, "model": "dem", "x": {}})", R"({"additionalProperties": false})") ==
        Lines{"f.json: /E = 1: unknown key; this object takes no keys",
              "f.json: /model = \"dem\": unknown key; this object takes no keys",
              "f.json: /x = {}: unknown key; this object takes no keys"});
  // Without additionalProperties, other keys are allowed; with a schema, they are checked.
  CHECK(lines(R"({"anything": 1})", R"({"properties": {"a": {}}})").empty());
  CHECK(lines(R"({"a": 1, "b": "x"})",
              R"({"properties": {"a": {}}, "additionalProperties": {"type": "number"}})") ==
        Lines{"f.json: /b = \"x\": must be a number"});
  // required does not apply to non-objects.
  CHECK(valid(3, json::parse(R"({"required": ["a"]})")));
}

TEST_CASE("minProperties and maxProperties", "[io][json_schema]") {
  CHECK(lines("{}", R"({"minProperties": 1})") ==
        Lines{"f.json: / = {}: must have at least 1 key"});
  CHECK(lines(R"({"a":1,"b":2,"c":3})", R"({"maxProperties": 2})") ==
        Lines{"f.json: / = {\"a\":1,\"b\":2,\"c\":3}: must have at most 2 keys"});
}

TEST_CASE("keys that need escaping in a JSON pointer", "[io][json_schema]") {
  CHECK(lines(R"({"a/b": {"c~d": 1}})",
              R"({"additionalProperties": {"additionalProperties": {"type": "string"}}})") ==
        Lines{"f.json: /a~1b/c~0d = 1: must be a string"});
}

TEST_CASE("boolean schemas", "[io][json_schema]") {
  CHECK(valid(json::parse(R"({"a": 1})"), json(true)));
  CHECK(lines("1", "false") == Lines{"f.json: / = 1: is not allowed here"});
  CHECK(lines(R"({"old": 1})", R"({"properties": {"old": false}})") ==
        Lines{"f.json: /old = 1: is not allowed here"});
}

// --- combinators ---------------------------------------------------------------------------

TEST_CASE("oneOf of required keys: one problem at the object", "[io][json_schema]") {
  const char* schema = R"({
    "properties": {"sample": {
      "type": "object",
      "properties": {"file": {"type": "string"}, "hex": {"type": "object"}, "random": {"type": "object"}},
      "oneOf": [{"required": ["file"]}, {"required": ["hex"], "description": "a lattice"},
                {"required": ["random"]}]
    }}
  })";
  CHECK(lines(R"({"sample": {"hex": {}}})", schema).empty());
  CHECK(lines(R"({"sample": {}})", schema) ==
        Lines{"f.json: /sample: must have exactly one of: file, hex, random"});
  CHECK(lines(R"({"sample": {"hex": {}, "file": "a.csv"}})", schema) ==
        Lines{"f.json: /sample: must have exactly one of: file, hex, random"});
  CHECK(lines("{}", R"({"oneOf": [{"required": ["a", "b"]}, {"required": ["c"]}]})") ==
        Lines{"f.json: /: must have exactly one of: a + b, c"});
}

TEST_CASE("oneOf: no branch matches, the closest branch's problems are reported",
          "[io][json_schema]") {
  const char* schema = R"({
    "oneOf": [
      {"type": "object", "required": ["kind", "radius"], "additionalProperties": false,
       "properties": {"kind": {"const": "disc"}, "radius": {"exclusiveMinimum": 0}}},
      {"type": "object", "required": ["kind", "width", "height"], "additionalProperties": false,
       "properties": {"kind": {"const": "box"}, "width": {"exclusiveMinimum": 0},
                      "height": {"exclusiveMinimum": 0}}}
    ]
  })";
  CHECK(lines(R"({"kind": "disc", "radius": 1})", schema).empty());
  // 1 problem against "box", 4 against "disc".
  CHECK(lines(R"({"kind": "box", "width": 1, "height": -1})", schema) ==
        Lines{"f.json: /height = -1: must be > 0"});
  // A tie (one problem each) reports the first branch.
  CHECK(lines(R"({"kind": "disc"})",
              R"({"oneOf": [{"required": ["radius"], "properties": {"kind": {"const": "disc"}}},
                                                   {"required": ["width"]}]})") ==
        Lines{"f.json: /radius: missing required key"});
  CHECK(lines("true", R"({"oneOf": [{"type": "number"}, {"type": "string"}]})") ==
        Lines{"f.json: / = true: must be a number"});
}

TEST_CASE("oneOf: several branches match", "[io][json_schema]") {
  CHECK(lines("5", R"({"oneOf": [{"type": "integer"}, {"type": "number"}]})") ==
        Lines{"f.json: / = 5: matches more than one alternative"});
  CHECK(
      lines("5",
            R"({"oneOf": [{"title": "count", "type": "integer"}, {"title": "length", "minimum": 0},
                                  {"title": "name", "type": "string"}]})") ==
      Lines{"f.json: / = 5: matches more than one alternative: count, length"});
  CHECK(lines("5.5", R"({"oneOf": [{"type": "integer"}, {"type": "number"}]})").empty());
}

TEST_CASE("anyOf", "[io][json_schema]") {
  CHECK(lines("{}", R"({"anyOf": [{"required": ["E"]}, {"required": ["stiffness"]}]})") ==
        Lines{"f.json: /: must have at least one of: E, stiffness"});
  CHECK(lines(R"({"E": 1, "stiffness": 2})",
              R"({"anyOf": [{"required": ["E"]}, {"required": ["stiffness"]}]})")
            .empty());
  CHECK(lines("5", R"({"anyOf": [{"type": "integer"}, {"type": "number"}]})").empty());
  CHECK(lines("-1", R"({"anyOf": [{"type": "string"}, {"type": "number", "minimum": 0}]})") ==
        Lines{"f.json: / = -1: must be a string"});  // a tie: the first branch
  CHECK(
      lines("[-1]", R"({"anyOf": [{"minItems": 2, "maxItems": 0}, {"items": {"minimum": 0}}]})") ==
      Lines{"f.json: /0 = -1: must be >= 0"});
}

TEST_CASE("allOf reports the problems of every branch", "[io][json_schema]") {
  CHECK(lines(R"({"a": -1})",
              R"({"allOf": [{"required": ["b"]}, {"properties": {"a": {"minimum": 0}}}]})") ==
        Lines{"f.json: /a = -1: must be >= 0", "f.json: /b: missing required key"});
}

TEST_CASE("not", "[io][json_schema]") {
  CHECK(lines(R"({"seed": 1})", R"({"not": {"required": ["seed"]}})") ==
        Lines{"f.json: /seed = 1: key not allowed here"});
  CHECK(lines(R"({"a": 1, "b": 2})", R"({"not": {"required": ["a", "b"]}})") ==
        Lines{"f.json: /: must not have all of: a, b"});
  CHECK(lines(R"({"a": 1})", R"({"not": {"required": ["a", "b"]}})").empty());
  CHECK(lines("0", R"({"not": {"const": 0}})") == Lines{"f.json: / = 0: must not be 0"});
  CHECK(lines(R"("x")", R"({"not": {"enum": ["x", "y"]}})") ==
        Lines{"f.json: / = \"x\": must not be one of: \"x\", \"y\""});
  CHECK(lines("3", R"({"not": {"type": "integer"}})") ==
        Lines{"f.json: / = 3: must not match the schema under \"not\""});
  CHECK(lines("3.5", R"({"not": {"type": "integer"}})").empty());
}

TEST_CASE("if / then / else", "[io][json_schema]") {
  const char* schema = R"({
    "properties": {"model": {"enum": ["dem", "ddem"]}},
    "if": {"properties": {"model": {"const": "ddem"}}, "required": ["model"]},
    "then": {"required": ["strain_limit"]},
    "else": {"not": {"required": ["strain_limit"]}}
  })";
  CHECK(lines(R"({"model": "ddem", "strain_limit": 0.1})", schema).empty());
  CHECK(lines(R"({"model": "ddem"})", schema) ==
        Lines{"f.json: /strain_limit: missing required key"});
  CHECK(lines(R"({"model": "dem"})", schema).empty());
  CHECK(lines(R"({"model": "dem", "strain_limit": 0.1})", schema) ==
        Lines{"f.json: /strain_limit = 0.1: key not allowed here"});
  CHECK(lines("{}", R"({"if": {"required": ["a"]}, "then": {"required": ["b"]}})").empty());
}

// --- $ref ----------------------------------------------------------------------------------

TEST_CASE("$ref to $defs, nested and recursive", "[io][json_schema]") {
  const char* schema = R"({
    "$defs": {
      "positive": {"type": "number", "exclusiveMinimum": 0},
      "material": {"type": "object", "required": ["E"], "additionalProperties": false,
                   "properties": {"E": {"$ref": "#/$defs/positive"}, "nu": {"type": "number"}}},
      "tree": {"type": "object", "properties": {"value": {"$ref": "#/$defs/positive"},
                                                "children": {"type": "array", "items": {"$ref": "#/$defs/tree"}}}}
    },
    "type": "object",
    "properties": {"materials": {"type": "array", "items": {"$ref": "#/$defs/material"}},
                   "tree": {"$ref": "#/$defs/tree"}}
  })";
  CHECK(lines(R"({"materials": [{"E": 1}, {"E": 0}, {"nu": 0.3}, {"E": 1, "mu": 2}]})", schema) ==
        Lines{"f.json: /materials/1/E = 0: must be > 0",
              "f.json: /materials/2/E: missing required key",
              "f.json: /materials/3/mu = 2: unknown key; expected one of: E, nu"});
  CHECK(
      lines(R"({"tree": {"value": 1, "children": [{"value": 2}, {"children": [{"value": -1}]}]}})",
            schema) == Lines{"f.json: /tree/children/1/children/0/value = -1: must be > 0"});
  // "#" is the root; "~1" and "%25" decode.
  CHECK(lines(R"({"next": {"next": 3}})",
              R"({"type": "object", "properties": {"next": {"$ref": "#"}}})") ==
        Lines{"f.json: /next/next = 3: must be an object"});
  CHECK(lines("1", R"({"$defs": {"a/b%": {"type": "string"}}, "$ref": "#/$defs/a~1b%25"})") ==
        Lines{"f.json: / = 1: must be a string"});
}

TEST_CASE("$ref with sibling keywords, and a rule stated twice is reported once", "[io][json_schema]") {
  const char* schema = R"({
    "$defs": {"fraction": {"type": "number", "minimum": 0, "maximum": 1}},
    "properties": {"nu": {"$ref": "#/$defs/fraction", "maximum": 0.5},
                   "phi": {"$ref": "#/$defs/fraction", "minimum": 0}}
  })";
  CHECK(lines(R"({"nu": 0.7, "phi": -1})", schema) ==
        Lines{"f.json: /nu = 0.7: must be <= 0.5", "f.json: /phi = -1: must be >= 0"});
}

// --- many problems -------------------------------------------------------------------------

TEST_CASE("all problems of a document, once each, in document order", "[io][json_schema]") {
  const char* schema = R"({
    "type": "object",
    "required": ["model", "material", "steps"],
    "additionalProperties": false,
    "properties": {
      "model": {"enum": ["dem", "ddem"]},
      "material": {"type": "object", "required": ["E", "nu"], "additionalProperties": false,
                   "properties": {"E": {"type": "number", "exclusiveMinimum": 0},
                                  "nu": {"type": "number", "minimum": 0, "exclusiveMaximum": 0.5}}},
      "probes": {"type": "array", "items": {"type": "object", "required": ["x"],
                                            "properties": {"x": {"type": "number"}}}},
      "name": {"type": "string", "minLength": 1}
    }
  })";
  const char* instance = R"({
    "name": "",
    "model": "ddme",
    "material": {"E": -3e9, "nu": 0.5, "rho": 2500},
    "probes": [{"x": 1}, {}, {"x": "a"}, {}, {}, {}, {}, {}, {}, {}, {"x": true}],
    "stepz": 100
  })";
  CHECK(lines(instance, schema) ==
        Lines{
            "f.json: /material/E = -3e9: must be > 0",
            "f.json: /material/nu = 0.5: must be < 0.5",
            "f.json: /material/rho = 2500: unknown key; expected one of: E, nu",
            "f.json: /model = \"ddme\": unknown; expected one of: dem, ddem",
            "f.json: /name = \"\": must not be empty",
            "f.json: /probes/1/x: missing required key",
            "f.json: /probes/2/x = \"a\": must be a number",
            "f.json: /probes/3/x: missing required key",
            "f.json: /probes/4/x: missing required key",
            "f.json: /probes/5/x: missing required key",
            "f.json: /probes/6/x: missing required key",
            "f.json: /probes/7/x: missing required key",
            "f.json: /probes/8/x: missing required key",
            "f.json: /probes/9/x: missing required key",
            "f.json: /probes/10/x = true: must be a number",
            "f.json: /steps: missing required key",
            "f.json: /stepz = 100: unknown key; expected one of: material, "
            "model, name, probes",
        });
  // The structured form: pointer, value and rule separately; the root pointer is written "/".
  const auto problems = ddem::validate(json::parse(instance), json::parse(schema));
  auto same = [](const ddem::Problem& p, const char* where, const char* value, const char* rule) {
    return p.where == where && p.value == value && p.rule == rule && p.file.empty();
  };
  CHECK(same(problems.front(), "/material/E", "-3e9", "must be > 0"));
  CHECK(same(problems[5], "/probes/1/x", "", "missing required key"));
  CHECK(ddem::validate(json(1), json::parse(schema)).front().where == "/");
}

TEST_CASE("capped: at most kMaxProblemLines problems of a file, then their count", "[io][json_schema]") {
  std::vector<ddem::Problem> many;
  for (std::size_t k = 0; k < ddem::kMaxProblemLines + 7; ++k)
    many.push_back({"/bonds/" + std::to_string(k), "0", "must be > 0"});
  const auto lines = ddem::capped(many, "s.json").lines();
  REQUIRE(lines.size() == ddem::kMaxProblemLines + 1);
  CHECK(lines.front() == "s.json: /bonds/0 = 0: must be > 0");
  CHECK(lines.back() == "s.json: ... and 7 more problems");
  CHECK(ddem::capped({{"/", "3", "must be an object"}}, "s.json").lines() ==
        Lines{"s.json: / = 3: must be an object"});
}

// --- the schema itself ---------------------------------------------------------------------

TEST_CASE("annotations are accepted and ignored", "[io][json_schema]") {
  const char* schema = R"({
    "$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "https://example.org/s",
    "$comment": "c", "title": "t", "description": "d", "default": {}, "examples": [{}],
    "deprecated": false, "readOnly": false, "writeOnly": false, "x-unit": "Pa", "x-anything": {"pattern": 1},
    "properties": {"E": {"type": "number", "default": 1, "x-unit": "Pa", "examples": [{"format": 1}]}}
  })";
  CHECK(schema_error(schema).empty());
  CHECK(lines(R"({"E": "x"})", schema) == Lines{"f.json: /E = \"x\": must be a number"});
}

TEST_CASE("an unsupported keyword anywhere in the schema is a logic_error naming it",
          "[io][json_schema]") {
  using Catch::Matchers::Contains;
  CHECK_THAT(schema_error(R"({"pattern": "^a"})"), Contains("unsupported keyword \"pattern\""));
  // Also where the instance never goes: validate({}) checks the whole schema.
  CHECK_THAT(schema_error(R"({"properties": {"name": {"type": "string", "format": "email"}}})"),
             Contains("#/properties/name: unsupported keyword \"format\""));
  CHECK_THAT(schema_error(R"({"$defs": {"unused": {"patternProperties": {}}}})"),
             Contains("#/$defs/unused: unsupported keyword \"patternProperties\""));
  CHECK_THAT(schema_error(R"({"oneOf": [{"type": "number"}, {"items": {"multipleOf": 2}}]})"),
             Contains("#/oneOf/1/items: unsupported keyword \"multipleOf\""));
  CHECK_THAT(schema_error(R"({"definitions": {}})"),
             Contains("unsupported keyword \"definitions\""));
  CHECK_THAT(schema_error(R"({"unevaluatedProperties": false})"),
             Contains("\"unevaluatedProperties\""));
  // with_defaults checks the schema the same way.
  CHECK_THROWS_AS(ddem::with_defaults(json::object(), json::parse(R"({"pattern": "a"})")),
                  std::logic_error);
}

TEST_CASE("a malformed schema is a logic_error", "[io][json_schema]") {
  using Catch::Matchers::Contains;
  CHECK_THAT(schema_error(R"({"type": "float"})"), Contains("#/type: unknown type \"float\""));
  CHECK_THAT(schema_error(R"({"type": []})"), Contains("#/type"));
  CHECK_THAT(schema_error(R"({"required": "a"})"),
             Contains("#/required: must be an array of strings"));
  CHECK_THAT(schema_error(R"({"minimum": "0"})"), Contains("#/minimum: must be a number"));
  CHECK_THAT(schema_error(R"({"minItems": -1})"),
             Contains("#/minItems: must be a non-negative integer"));
  CHECK_THAT(schema_error(R"({"items": [{}]})"), Contains("prefixItems"));
  CHECK_THAT(schema_error(R"({"oneOf": []})"),
             Contains("#/oneOf: must be a non-empty array of schemas"));
  CHECK_THAT(schema_error(R"({"properties": {"a": 3}})"),
             Contains("#/properties/a: a schema must be an object or a boolean"));
  CHECK_THAT(schema_error(R"({"$ref": "other.json#/a"})"), Contains("only local references"));
  CHECK_THAT(schema_error(R"({"$ref": "#/$defs/missing"})"),
             Contains("\"#/$defs/missing\" does not resolve"));
  CHECK_THAT(
      schema_error(
          R"({"$defs": {"a": {"$ref": "#/$defs/b"}, "b": {"$ref": "#/$defs/a"}}, "$ref": "#/$defs/a"})"),
      Contains("loops"));
}

// --- defaults ------------------------------------------------------------------------------

TEST_CASE("with_defaults fills missing optional properties, recursively", "[io][json_schema]") {
  const json schema = json::parse(R"({
    "$defs": {
      "damping": {"type": "number", "minimum": 0, "default": 0.05},
      "probe": {"type": "object", "required": ["x"],
                "properties": {"x": {"type": "number"}, "every": {"type": "integer", "default": 10}}}
    },
    "type": "object",
    "required": ["model"],
    "properties": {
      "model": {"enum": ["dem", "ddem"]},
      "steps": {"type": "integer", "default": 1000},
      "solver": {"type": "object", "default": {},
                 "properties": {"dt_factor": {"type": "number", "default": 0.5},
                                "damping": {"$ref": "#/$defs/damping"},
                                "output": {"type": "object", "properties": {"vtk": {"default": false}}}}},
      "probes": {"type": "array", "items": {"$ref": "#/$defs/probe"}},
      "pair": {"type": "array", "prefixItems": [{"type": "object", "properties": {"a": {"default": 1}}}]},
      "named": {"type": "object", "additionalProperties": {"type": "object", "properties": {"on": {"default": true}}}}
    }
  })");
  const json instance = json::parse(R"({
    "model": "ddem",
    "probes": [{"x": 1}, {"x": 2, "every": 3}],
    "pair": [{}, {}],
    "named": {"left": {}, "right": {"on": false}}
  })");
  REQUIRE(ddem::validate(instance, schema).empty());
  const json filled = ddem::with_defaults(instance, schema);
  CHECK(filled == json::parse(R"({
    "model": "ddem",
    "steps": 1000,
    "solver": {"dt_factor": 0.5, "damping": 0.05},
    "probes": [{"x": 1, "every": 10}, {"x": 2, "every": 3}],
    "pair": [{"a": 1}, {}],
    "named": {"left": {"on": true}, "right": {"on": false}}
  })"));
  CHECK(ddem::validate(filled, schema).empty());
  // Given values are kept; "output" has no default, so nothing is added inside it.
  const json given = json::parse(R"({"model": "dem", "steps": 5, "solver": {"dt_factor": 0.1}})");
  CHECK(ddem::with_defaults(given, schema) == json::parse(R"({
    "model": "dem", "steps": 5, "solver": {"dt_factor": 0.1, "damping": 0.05}})"));
  // The input is not modified.
  CHECK(instance.count("steps") == 0);
}

TEST_CASE("with_defaults fills the branch of oneOf / anyOf / if that the input matches",
          "[io][json_schema]") {
  const json schema = json::parse(R"({
    "type": "object",
    "properties": {"sample": {
      "type": "object",
      "oneOf": [
        {"required": ["hex"], "properties": {"hex": {"type": "object", "properties": {"rows": {"default": 10}}},
                                             "jitter": {"default": 0}}},
        {"required": ["random"], "properties": {"random": {"type": "object"}, "seed": {"default": 42}}}
      ]
    }},
    "allOf": [{"properties": {"a": {"default": "from allOf"}}}],
    "anyOf": [{"required": ["x"], "properties": {"y": {"default": "x"}}},
              {"required": ["z"], "properties": {"y": {"default": "z"}}}],
    "if": {"required": ["z"]}, "then": {"properties": {"w": {"default": "then"}}},
    "else": {"properties": {"w": {"default": "else"}}}
  })");
  const json hex = json::parse(R"({"sample": {"hex": {}}, "x": 1})");
  REQUIRE(ddem::validate(hex, schema).empty());
  CHECK(ddem::with_defaults(hex, schema) == json::parse(R"({
    "sample": {"hex": {"rows": 10}, "jitter": 0}, "x": 1, "a": "from allOf", "y": "x", "w": "else"})"));
  const json random = json::parse(R"({"sample": {"random": {}}, "z": 1})");
  REQUIRE(ddem::validate(random, schema).empty());
  CHECK(ddem::with_defaults(random, schema) == json::parse(R"({
    "sample": {"random": {}, "seed": 42}, "z": 1, "a": "from allOf", "y": "z", "w": "then"})"));
}

// --- the project's schemas and the shared cases --------------------------------------------

namespace {

std::vector<fs::path> project_schemas() {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(DDEM_SOURCE_DIR) / "schemas";
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".schema.json";
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Every "default" in `schema` paired with the subschema that states it, following the places
// where subschemas sit (a property named "default" is not mistaken for one).
void collect_defaults(const json& schema, const std::string& at,
                      std::vector<std::pair<std::string, const json*>>& out) {
  if (!schema.is_object()) return;
  if (schema.contains("default")) out.emplace_back(at, &schema);
  for (const auto& item : schema.items()) {
    const std::string& key = item.key();
    const std::string here = at + "/" + key;
    if (key == "properties" || key == "$defs") {
      for (const auto& sub : item.value().items())
        collect_defaults(sub.value(), here + "/" + sub.key(), out);
    } else if (key == "prefixItems" || key == "allOf" || key == "anyOf" || key == "oneOf") {
      for (std::size_t i = 0; i < item.value().size(); ++i) {
        collect_defaults(item.value()[i], here + "/" + std::to_string(i), out);
      }
    } else if (key == "items" || key == "additionalProperties" || key == "not" || key == "if" ||
               key == "then" || key == "else") {
      collect_defaults(item.value(), here, out);
    }
  }
}

}  // namespace

TEST_CASE("the project's schemas use only supported keywords, and their defaults are valid",
          "[io][json_schema]") {
  for (const auto& file : project_schemas()) {
    INFO(file.string());
    const json schema = ddem::read_json_file(file.string());
    CHECK_NOTHROW(ddem::validate(json::object(), schema));
    // A default must satisfy the subschema that states it: validate it against a schema that
    // shares $defs with the root, so $refs inside resolve.
    std::vector<std::pair<std::string, const json*>> defaults;
    collect_defaults(schema, "", defaults);
    for (const auto& [at, sub] : defaults) {
      INFO("default at #" << at);
      json local = *sub;
      if (schema.contains("$defs")) local["$defs"] = schema["$defs"];
      CHECK(lines(sub->at("default"), local).empty());
    }
  }
}

namespace {

// tests/io/json_schema_cases.json: [{"description", "schema", "valid": [...], "invalid": [...]}].
json shared_cases() {
  return ddem::read_json_file(std::string(DDEM_SOURCE_DIR) + "/tests/io/json_schema_cases.json");
}

}  // namespace

TEST_CASE("validate gives the expected verdicts on the shared cases", "[io][json_schema]") {
  const json cases = shared_cases();
  REQUIRE(cases.size() >= 20);
  for (const auto& c : cases) {
    INFO(c.at("description").get<std::string>());
    for (const auto& instance : c.at("valid")) {
      INFO("valid: " << instance.dump());
      CHECK(lines(instance, c.at("schema")).empty());
    }
    for (const auto& instance : c.at("invalid")) {
      INFO("invalid: " << instance.dump());
      CHECK_FALSE(lines(instance, c.at("schema")).empty());
    }
  }
}

TEST_CASE("validate agrees with Python's jsonschema (skipped when it is not installed)",
          "[io][json_schema]") {
  // Writes each (schema, instance, our verdict) to a file and lets the script compare; the
  // project's schemas are included with {} and their own "examples" as instances.
  json verdicts = json::array();
  for (const auto& c : shared_cases()) {
    for (const char* kind : {"valid", "invalid"}) {
      for (const auto& instance : c.at(kind)) {
        verdicts.push_back({{"description", c.at("description")},
                            {"schema", c.at("schema")},
                            {"instance", instance},
                            {"valid", valid(instance, c.at("schema"))}});
      }
    }
  }
  for (const auto& file : project_schemas()) {
    const json schema = ddem::read_json_file(file.string());
    json instances = schema.value("examples", json::array());
    instances.push_back(json::object());
    for (const auto& instance : instances) {
      verdicts.push_back({{"description", file.filename().string()},
                          {"schema", schema},
                          {"instance", instance},
                          {"valid", valid(instance, schema)}});
    }
  }
  const fs::path dir = fs::temp_directory_path() /
                       ("ddem_test_json_schema_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  const fs::path input = dir / "verdicts.json", output = dir / "output.txt";
  std::ofstream(input) << verdicts.dump();
  const std::string script = std::string(DDEM_SOURCE_DIR) + "/tests/io/check_json_schema_cases.py";
  const std::string command = "python3 '" + script + "' --verdicts '" + input.string() + "' > '" +
                              output.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(output);
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  const int code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  INFO(text.str());
  if (code == 77 || code == 127) {
    WARN("cross-check skipped: " << (code == 127 ? "python3 not found" : text.str()));
    return;
  }
  CHECK(code == 0);
}
