#include "io/json_schema.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <utility>

#include "core/error.hpp"
#include "io/json_file.hpp"

namespace ddem {
namespace {

using nlohmann::json;

// $ref hops allowed at one instance location before the schema is taken to loop forever
// ({"$ref": "#"} at the root, or two $defs referring to each other without descending).
constexpr int kMaxRefHops = 64;

bool is_annotation(const std::string& keyword) {
  static const std::set<std::string> kAnnotations = {
      "$schema", "$id",      "$comment",   "title",    "description",
      "default", "examples", "deprecated", "readOnly", "writeOnly"};
  return kAnnotations.count(keyword) > 0 || keyword.rfind("x-", 0) == 0;
}


std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

// "a number", "a number or a string", "a number, a string or null".
std::string join_alternatives(const std::vector<std::string>& items) {
  if (items.size() <= 1) return join(items, "");
  std::vector<std::string> head(items.begin(), items.end() - 1);
  return join(head, ", ") + " or " + items.back();
}

std::string count_of(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

// Length in Unicode code points, as JSON Schema counts it.
std::size_t utf8_length(const std::string& s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// -1, 0, 1 as a <, ==, > b; exact for integers of either sign, as doubles otherwise.
int compare_numbers(const json& a, const json& b) {
  auto sign = [](auto x, auto y) { return x < y ? -1 : (y < x ? 1 : 0); };
  if (a.is_number_integer() && b.is_number_integer()) {
    const bool a_neg = !a.is_number_unsigned() && a.get<std::int64_t>() < 0;
    const bool b_neg = !b.is_number_unsigned() && b.get<std::int64_t>() < 0;
    if (a_neg != b_neg) return a_neg ? -1 : 1;
    if (a_neg) return sign(a.get<std::int64_t>(), b.get<std::int64_t>());
    return sign(a.get<std::uint64_t>(), b.get<std::uint64_t>());
  }
  return sign(a.get<double>(), b.get<double>());
}

bool has_type(const json& v, const std::string& type) {
  if (type == "null") return v.is_null();
  if (type == "boolean") return v.is_boolean();
  if (type == "object") return v.is_object();
  if (type == "array") return v.is_array();
  if (type == "string") return v.is_string();
  if (type == "number") return v.is_number();
  if (type == "integer") {
    if (v.is_number_integer()) return true;
    if (!v.is_number_float()) return false;
    const double x = v.get<double>();
    return std::isfinite(x) && std::trunc(x) == x;
  }
  return false;
}

std::string type_noun(const std::string& type) {
  if (type == "null") return "null";
  if (type == "integer" || type == "object" || type == "array") return "an " + type;
  return "a " + type;
}

const std::set<std::string>& type_names() {
  static const std::set<std::string> kTypes = {"null",   "boolean", "object", "array",
                                               "number", "string",  "integer"};
  return kTypes;
}

// Where a location in the schema is, for developer messages: "#/properties/a".
std::string schema_where(const std::string& at) { return "#" + at; }

[[noreturn]] void schema_error(const std::string& at, const std::string& what) {
  throw std::logic_error("JSON schema " + schema_where(at) + ": " + what);
}

// Percent-decodes a URI fragment ("#/$defs/a%20b" -> "/$defs/a b").
std::string decode_fragment(const std::string& fragment) {
  std::string out;
  for (std::size_t i = 0; i < fragment.size(); ++i) {
    if (fragment[i] == '%' && i + 2 < fragment.size()) {
      const std::string hex = fragment.substr(i + 1, 2);
      if (std::isxdigit(static_cast<unsigned char>(hex[0])) &&
          std::isxdigit(static_cast<unsigned char>(hex[1]))) {
        out += static_cast<char>(std::stoi(hex, nullptr, 16));
        i += 2;
        continue;
      }
    }
    out += fragment[i];
  }
  return out;
}

// The schema a local $ref names, or nullptr when it does not resolve.
const json* resolve_ref(const json& root, const std::string& ref) {
  if (ref.empty() || ref[0] != '#') return nullptr;
  const std::string pointer = decode_fragment(ref.substr(1));
  try {
    const json::json_pointer ptr(pointer);
    if (!root.contains(ptr)) return nullptr;
    return &root.at(ptr);
  } catch (const json::exception&) {
    return nullptr;
  }
}

// A schema that holds "required" and nothing else but annotations: the oneOf/anyOf branches of
// "give exactly one of these keys", which get a single, clearer problem.
bool is_required_only(const json& schema) {
  if (!schema.is_object() || !schema.contains("required")) return false;
  for (const auto& item : schema.items()) {
    if (item.key() != "required" && !is_annotation(item.key())) return false;
  }
  return true;
}

bool all_required_only(const json& branches) {
  return std::all_of(branches.begin(), branches.end(), is_required_only);
}

// "file, hex + seed, random": one entry per branch, a branch's keys joined by " + ".
std::string required_alternatives(const json& branches) {
  std::vector<std::string> entries;
  for (const auto& branch : branches) {
    std::vector<std::string> keys;
    for (const auto& key : branch.at("required")) keys.push_back(key.get<std::string>());
    entries.push_back(join(keys, " + "));
  }
  return join(entries, ", ");
}

// --- the schema itself ----------------------------------------------------------------------

// Walks the whole schema once (not just the parts an instance reaches), so an unsupported
// keyword is found by validating anything, even {}.
class SchemaChecker {
 public:
  explicit SchemaChecker(const json& root) : root_(root) {}

  void check(const json& schema, const std::string& at) {
    if (schema.is_boolean()) return;
    if (!schema.is_object()) schema_error(at, "a schema must be an object or a boolean");
    for (const auto& item : schema.items()) {
      const std::string& key = item.key();
      const json& value = item.value();
      if (is_annotation(key)) continue;
      const std::string here = at + "/" + escape_token(key);
      if (key == "type") {
        check_type(value, here);
      } else if (key == "enum") {
        if (!value.is_array() || value.empty()) schema_error(here, "must be a non-empty array");
      } else if (key == "const") {
        // any value
      } else if (key == "minimum" || key == "maximum" || key == "exclusiveMinimum" ||
                 key == "exclusiveMaximum") {
        if (!value.is_number()) schema_error(here, "must be a number");
      } else if (key == "minLength" || key == "maxLength" || key == "minItems" ||
                 key == "maxItems" || key == "minProperties" || key == "maxProperties") {
        if (!has_type(value, "integer") || value.get<double>() < 0) {
          schema_error(here, "must be a non-negative integer");
        }
      } else if (key == "uniqueItems") {
        if (!value.is_boolean()) schema_error(here, "must be a boolean");
      } else if (key == "items") {
        if (value.is_array()) {
          schema_error(here, "must be a schema (a tuple is written with \"prefixItems\")");
        }
        check(value, here);
      } else if (key == "additionalProperties" || key == "not" || key == "if" || key == "then" ||
                 key == "else") {
        check(value, here);
      } else if (key == "prefixItems" || key == "allOf" || key == "anyOf" || key == "oneOf") {
        if (!value.is_array() || value.empty()) {
          schema_error(here, "must be a non-empty array of schemas");
        }
        for (std::size_t i = 0; i < value.size(); ++i) {
          check(value[i], here + "/" + std::to_string(i));
        }
      } else if (key == "properties" || key == "$defs") {
        if (!value.is_object()) schema_error(here, "must be an object of schemas");
        for (const auto& sub : value.items())
          check(sub.value(), here + "/" + escape_token(sub.key()));
      } else if (key == "required") {
        if (!value.is_array() ||
            !std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_string(); })) {
          schema_error(here, "must be an array of strings");
        }
      } else if (key == "$ref") {
        check_ref(value, here);
      } else {
        schema_error(at, "unsupported keyword \"" + key +
                             "\" (io/json_schema.hpp lists the supported keywords)");
      }
    }
  }

 private:
  void check_type(const json& value, const std::string& here) {
    auto known = [](const json& v) {
      return v.is_string() && type_names().count(v.get<std::string>());
    };
    if (value.is_array()) {
      if (value.empty() || !std::all_of(value.begin(), value.end(), known)) {
        schema_error(here, "must be a non-empty array of type names");
      }
    } else if (!known(value)) {
      schema_error(here, "unknown type " + value.dump() +
                             "; expected one of: null, boolean, object, array, number, string, "
                             "integer");
    }
  }

  void check_ref(const json& value, const std::string& here) {
    if (!value.is_string() || value.get<std::string>().rfind('#', 0) != 0) {
      schema_error(here, "only local references (\"#/$defs/name\") are supported");
    }
    const std::string ref = value.get<std::string>();
    const json* target = resolve_ref(root_, ref);
    if (target == nullptr) schema_error(here, "\"" + ref + "\" does not resolve");
    // The target is usually under $defs and checked there anyway; check it once in case not.
    if (checked_refs_.insert(ref).second) check(*target, ref.substr(1));
  }

  const json& root_;
  std::set<std::string> checked_refs_;
};

// --- validation -----------------------------------------------------------------------------

struct Token {
  bool is_index = false;
  std::size_t index = 0;
  std::string key;
};

bool operator<(const Token& a, const Token& b) {
  if (a.is_index != b.is_index) return a.is_index;
  return a.is_index ? a.index < b.index : a.key < b.key;
}

using Path = std::vector<Token>;

std::string to_pointer(const Path& path) {
  std::string out;
  for (const auto& t : path)
    out += "/" + (t.is_index ? std::to_string(t.index) : escape_token(t.key));
  return out;
}

struct Found {
  Path path;
  std::optional<std::string> value;
  std::string rule;
};
using Problems = std::vector<Found>;

// Keeps the first of equal problems (same place, value and rule), e.g. a rule stated both in a
// $ref'd definition and next to the $ref.
void remove_duplicates(Problems& problems) {
  std::set<std::tuple<std::string, std::optional<std::string>, std::string>> seen;
  Problems kept;
  for (auto& p : problems) {
    if (seen.emplace(to_pointer(p.path), p.value, p.rule).second) kept.push_back(std::move(p));
  }
  problems = std::move(kept);
}

// Pushes a path token for the lifetime of the guard.
class Descend {
 public:
  Descend(Path& path, const std::string& key) : path_(path) { path_.push_back({false, 0, key}); }
  Descend(Path& path, std::size_t index) : path_(path) { path_.push_back({true, index, {}}); }
  ~Descend() { path_.pop_back(); }
  Descend(const Descend&) = delete;
  Descend& operator=(const Descend&) = delete;

 private:
  Path& path_;
};

class Validator {
 public:
  explicit Validator(const json& root) : root_(root) {}

  bool matches(const json& instance, const json& schema, Path& path, int hops) {
    Problems scratch;
    check(instance, schema, path, scratch, hops);
    return scratch.empty();
  }

  // `hops` counts the $refs followed since the last step into the instance.
  void check(const json& instance, const json& schema, Path& path, Problems& out, int hops) {
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) add(out, path, display_value(instance), "is not allowed here");
      return;
    }
    if (const auto type = schema.find("type"); type != schema.end()) {
      if (!type_matches(instance, *type)) {
        add(out, path, display_value(instance), type_rule(*type));
        return;
      }
    }
    if (const auto c = schema.find("const"); c != schema.end() && instance != *c) {
      add(out, path, display_value(instance), "must be " + display_value(*c));
    }
    if (const auto e = schema.find("enum");
        e != schema.end() && std::find(e->begin(), e->end(), instance) == e->end()) {
      add(out, path, display_value(instance), enum_rule(*e));
    }
    if (instance.is_number()) check_number(instance, schema, path, out);
    if (instance.is_string()) check_string(instance, schema, path, out);
    if (instance.is_array()) check_array(instance, schema, path, out);
    if (instance.is_object()) check_object(instance, schema, path, out);

    if (const auto ref = schema.find("$ref"); ref != schema.end()) {
      if (hops >= kMaxRefHops) {
        throw std::logic_error("JSON schema: \"$ref\": \"" + ref->get<std::string>() +
                               "\" loops without descending into the instance");
      }
      check(instance, *resolve_ref(root_, ref->get<std::string>()), path, out, hops + 1);
    }
    if (const auto all = schema.find("allOf"); all != schema.end()) {
      for (const auto& branch : *all) check(instance, branch, path, out, hops);
    }
    if (const auto any = schema.find("anyOf"); any != schema.end()) {
      check_any_of(instance, *any, path, out, hops);
    }
    if (const auto one = schema.find("oneOf"); one != schema.end()) {
      check_one_of(instance, *one, path, out, hops);
    }
    if (const auto n = schema.find("not"); n != schema.end() && matches(instance, *n, path, hops)) {
      add_not_problem(instance, *n, path, out);
    }
    if (const auto cond = schema.find("if"); cond != schema.end()) {
      const char* branch = matches(instance, *cond, path, hops) ? "then" : "else";
      if (const auto b = schema.find(branch); b != schema.end())
        check(instance, *b, path, out, hops);
    }
  }

  // Index of the oneOf/anyOf branch `instance` matches (the first one), if any.
  std::optional<std::size_t> matching_branch(const json& instance, const json& branches, int hops) {
    Path path;
    for (std::size_t i = 0; i < branches.size(); ++i) {
      if (matches(instance, branches[i], path, hops)) return i;
    }
    return std::nullopt;
  }

  const json& resolve(const json& ref) const { return *resolve_ref(root_, ref.get<std::string>()); }

 private:
  static void add(Problems& out, const Path& path, std::optional<std::string> value,
                  std::string rule) {
    out.push_back({path, std::move(value), std::move(rule)});
  }

  static bool type_matches(const json& instance, const json& type) {
    if (type.is_string()) return has_type(instance, type.get<std::string>());
    return std::any_of(type.begin(), type.end(),
                       [&](const json& t) { return has_type(instance, t.get<std::string>()); });
  }

  static std::string type_rule(const json& type) {
    std::vector<std::string> nouns;
    if (type.is_string()) {
      nouns.push_back(type_noun(type.get<std::string>()));
    } else {
      for (const auto& t : type) nouns.push_back(type_noun(t.get<std::string>()));
    }
    return "must be " + join_alternatives(nouns);
  }

  static std::string enum_rule(const json& values) {
    const bool all_strings =
        std::all_of(values.begin(), values.end(), [](const json& v) { return v.is_string(); });
    std::vector<std::string> names;
    for (const auto& v : values)
      names.push_back(all_strings ? v.get<std::string>() : display_value(v));
    return all_strings ? "unknown; expected one of: " + join(names, ", ")
                       : "must be one of: " + join(names, ", ");
  }

  static void check_number(const json& instance, const json& schema, const Path& path,
                           Problems& out) {
    struct Bound {
      const char* keyword;
      const char* relation;
      bool (*violated)(int);
    };
    static const Bound kBounds[] = {
        {"minimum", ">=", [](int c) { return c < 0; }},
        {"exclusiveMinimum", ">", [](int c) { return c <= 0; }},
        {"maximum", "<=", [](int c) { return c > 0; }},
        {"exclusiveMaximum", "<", [](int c) { return c >= 0; }},
    };
    for (const auto& bound : kBounds) {
      const auto limit = schema.find(bound.keyword);
      if (limit != schema.end() && bound.violated(compare_numbers(instance, *limit))) {
        add(out, path, display_value(instance),
            std::string("must be ") + bound.relation + " " + display_value(*limit));
      }
    }
  }

  static void check_string(const json& instance, const json& schema, const Path& path,
                           Problems& out) {
    const std::size_t length = utf8_length(instance.get_ref<const std::string&>());
    if (const auto min = schema.find("minLength"); min != schema.end()) {
      const auto n = min->get<std::size_t>();
      if (length < n) {
        add(out, path, display_value(instance),
            n == 1 ? "must not be empty" : "must have at least " + count_of(n, "character"));
      }
    }
    if (const auto max = schema.find("maxLength"); max != schema.end()) {
      const auto n = max->get<std::size_t>();
      if (length > n) {
        add(out, path, display_value(instance), "must have at most " + count_of(n, "character"));
      }
    }
  }

  void check_array(const json& instance, const json& schema, Path& path, Problems& out) {
    const std::size_t size = instance.size();
    if (const auto min = schema.find("minItems"); min != schema.end()) {
      const auto n = min->get<std::size_t>();
      if (size < n)
        add(out, path, display_value(instance), "must have at least " + count_of(n, "item"));
    }
    if (const auto max = schema.find("maxItems"); max != schema.end()) {
      const auto n = max->get<std::size_t>();
      if (size > n)
        add(out, path, display_value(instance), "must have at most " + count_of(n, "item"));
    }
    if (const auto unique = schema.find("uniqueItems");
        unique != schema.end() && unique->get<bool>()) {
      for (std::size_t j = 1; j < size; ++j) {
        for (std::size_t i = 0; i < j; ++i) {
          if (instance[i] == instance[j]) {
            Descend d(path, j);
            add(out, path, display_value(instance[j]), "repeats item " + std::to_string(i));
            break;
          }
        }
      }
    }
    std::size_t first_rest = 0;
    if (const auto prefix = schema.find("prefixItems"); prefix != schema.end()) {
      first_rest = prefix->size();
      for (std::size_t i = 0; i < std::min(size, prefix->size()); ++i) {
        Descend d(path, i);
        check(instance[i], (*prefix)[i], path, out, 0);
      }
    }
    if (const auto items = schema.find("items"); items != schema.end()) {
      if (items->is_boolean() && !items->get<bool>()) {
        if (size > first_rest) {
          add(out, path, display_value(instance),
              first_rest == 0 ? "must be empty"
                              : "must have at most " + count_of(first_rest, "item"));
        }
      } else {
        for (std::size_t i = first_rest; i < size; ++i) {
          Descend d(path, i);
          check(instance[i], *items, path, out, 0);
        }
      }
    }
  }

  void check_object(const json& instance, const json& schema, Path& path, Problems& out) {
    if (const auto required = schema.find("required"); required != schema.end()) {
      for (const auto& name : *required) {
        if (!instance.contains(name.get<std::string>())) {
          Descend d(path, name.get<std::string>());
          add(out, path, std::nullopt, "missing required key");
        }
      }
    }
    if (const auto min = schema.find("minProperties"); min != schema.end()) {
      const auto n = min->get<std::size_t>();
      if (instance.size() < n)
        add(out, path, display_value(instance), "must have at least " + count_of(n, "key"));
    }
    if (const auto max = schema.find("maxProperties"); max != schema.end()) {
      const auto n = max->get<std::size_t>();
      if (instance.size() > n)
        add(out, path, display_value(instance), "must have at most " + count_of(n, "key"));
    }
    const auto properties = schema.find("properties");
    const auto additional = schema.find("additionalProperties");
    for (const auto& member : instance.items()) {
      Descend d(path, member.key());
      if (properties != schema.end() && properties->contains(member.key())) {
        check(member.value(), properties->at(member.key()), path, out, 0);
      } else if (additional != schema.end()) {
        if (additional->is_boolean() && !additional->get<bool>()) {
          add(out, path, display_value(member.value()), unknown_key_rule(schema));
        } else {
          check(member.value(), *additional, path, out, 0);
        }
      }
    }
  }

  static std::string unknown_key_rule(const json& schema) {
    std::vector<std::string> names;
    if (const auto properties = schema.find("properties"); properties != schema.end()) {
      for (const auto& p : properties->items()) names.push_back(p.key());
    }
    if (names.empty()) return "unknown key; this object takes no keys";
    return "unknown key; expected one of: " + join(names, ", ");
  }

  // Problems of each branch, each without duplicates; empty for a branch that matches.
  std::vector<Problems> branch_problems(const json& instance, const json& branches, Path& path,
                                        int hops) {
    std::vector<Problems> result;
    for (const auto& branch : branches) {
      Problems p;
      check(instance, branch, path, p, hops);
      remove_duplicates(p);
      result.push_back(std::move(p));
    }
    return result;
  }

  static void add_best(std::vector<Problems>& per_branch, Problems& out) {
    auto best =
        std::min_element(per_branch.begin(), per_branch.end(),
                         [](const Problems& a, const Problems& b) { return a.size() < b.size(); });
    for (auto& p : *best) out.push_back(std::move(p));
  }

  void check_any_of(const json& instance, const json& branches, Path& path, Problems& out,
                    int hops) {
    auto per_branch = branch_problems(instance, branches, path, hops);
    const bool any = std::any_of(per_branch.begin(), per_branch.end(),
                                 [](const Problems& p) { return p.empty(); });
    if (any) return;
    if (all_required_only(branches)) {
      add(out, path, std::nullopt, "must have at least one of: " + required_alternatives(branches));
    } else {
      add_best(per_branch, out);
    }
  }

  void check_one_of(const json& instance, const json& branches, Path& path, Problems& out,
                    int hops) {
    auto per_branch = branch_problems(instance, branches, path, hops);
    std::vector<std::size_t> matching;
    for (std::size_t i = 0; i < per_branch.size(); ++i) {
      if (per_branch[i].empty()) matching.push_back(i);
    }
    if (matching.size() == 1) return;
    if (all_required_only(branches)) {
      add(out, path, std::nullopt, "must have exactly one of: " + required_alternatives(branches));
    } else if (matching.empty()) {
      add_best(per_branch, out);
    } else {
      // Name the alternatives if the schema gave them titles; their indices mean nothing to users.
      std::vector<std::string> titles;
      for (std::size_t i : matching) {
        const auto title = branches[i].is_object() ? branches[i].find("title") : branches[i].end();
        if (!branches[i].is_object() || title == branches[i].end() || !title->is_string()) {
          titles.clear();
          break;
        }
        titles.push_back(title->get<std::string>());
      }
      add(out, path, display_value(instance),
          titles.empty() ? "matches more than one alternative"
                         : "matches more than one alternative: " + join(titles, ", "));
    }
  }

  static void add_not_problem(const json& instance, const json& excluded, Path& path,
                              Problems& out) {
    if (is_required_only(excluded) && instance.is_object()) {
      const json& keys = excluded.at("required");
      if (keys.size() == 1) {
        const std::string key = keys[0].get<std::string>();
        Descend d(path, key);
        add(out, path, display_value(instance.at(key)), "key not allowed here");
        return;
      }
      std::vector<std::string> names;
      for (const auto& k : keys) names.push_back(k.get<std::string>());
      add(out, path, std::nullopt, "must not have all of: " + join(names, ", "));
      return;
    }
    if (excluded.is_object() && excluded.size() == 1 && excluded.contains("const")) {
      add(out, path, display_value(instance), "must not be " + display_value(excluded.at("const")));
      return;
    }
    if (excluded.is_object() && excluded.size() == 1 && excluded.contains("enum")) {
      std::vector<std::string> names;
      for (const auto& v : excluded.at("enum")) names.push_back(display_value(v));
      add(out, path, display_value(instance), "must not be one of: " + join(names, ", "));
      return;
    }
    add(out, path, display_value(instance), "must not match the schema under \"not\"");
  }

  const json& root_;
};

// --- defaults -------------------------------------------------------------------------------

class DefaultFiller {
 public:
  explicit DefaultFiller(const json& root) : validator_(root) {}

  json fill(const json& instance, const json& schema, int hops) {
    if (!schema.is_object()) return instance;
    json result = instance;
    if (instance.is_object()) fill_object(result, schema);
    if (instance.is_array()) fill_array(result, schema);
    if (const auto ref = schema.find("$ref"); ref != schema.end()) {
      if (hops >= kMaxRefHops) return result;  // validate() reports the loop
      result = fill(result, validator_.resolve(*ref), hops + 1);
    }
    if (const auto all = schema.find("allOf"); all != schema.end()) {
      for (const auto& branch : *all) result = fill(result, branch, hops);
    }
    // Branches are chosen by what the user wrote, not by what the defaults added.
    for (const char* keyword : {"anyOf", "oneOf"}) {
      if (const auto branches = schema.find(keyword); branches != schema.end()) {
        if (const auto i = validator_.matching_branch(instance, *branches, hops)) {
          result = fill(result, (*branches)[*i], hops);
        }
      }
    }
    if (const auto cond = schema.find("if"); cond != schema.end()) {
      Path path;
      const char* branch = validator_.matches(instance, *cond, path, hops) ? "then" : "else";
      if (const auto b = schema.find(branch); b != schema.end()) result = fill(result, *b, hops);
    }
    return result;
  }

 private:
  // The "default" of a property's schema, looked up through $refs.
  const json* find_default(const json& schema, int hops) {
    if (!schema.is_object() || hops >= kMaxRefHops) return nullptr;
    if (const auto d = schema.find("default"); d != schema.end()) return &*d;
    if (const auto ref = schema.find("$ref"); ref != schema.end()) {
      return find_default(validator_.resolve(*ref), hops + 1);
    }
    return nullptr;
  }

  void fill_object(json& object, const json& schema) {
    const auto properties = schema.find("properties");
    if (properties != schema.end()) {
      for (const auto& p : properties->items()) {
        if (object.contains(p.key())) {
          object[p.key()] = fill(object[p.key()], p.value(), 0);
        } else if (const json* d = find_default(p.value(), 0)) {
          object[p.key()] = fill(*d, p.value(), 0);
        }
      }
    }
    const auto additional = schema.find("additionalProperties");
    if (additional != schema.end() && additional->is_object()) {
      for (auto& member : object.items()) {
        if (properties == schema.end() || !properties->contains(member.key())) {
          member.value() = fill(member.value(), *additional, 0);
        }
      }
    }
  }

  void fill_array(json& array, const json& schema) {
    std::size_t first_rest = 0;
    if (const auto prefix = schema.find("prefixItems"); prefix != schema.end()) {
      first_rest = prefix->size();
      for (std::size_t i = 0; i < std::min(array.size(), prefix->size()); ++i) {
        array[i] = fill(array[i], (*prefix)[i], 0);
      }
    }
    if (const auto items = schema.find("items"); items != schema.end() && items->is_object()) {
      for (std::size_t i = first_rest; i < array.size(); ++i) array[i] = fill(array[i], *items, 0);
    }
  }

  Validator validator_;
};

}  // namespace

std::vector<Problem> validate(const nlohmann::json& instance, const nlohmann::json& schema) {
  SchemaChecker(schema).check(schema, "");
  Validator validator(schema);
  Path path;
  Problems problems;
  validator.check(instance, schema, path, problems, 0);
  // Keywords are visited schema-first; users read their file top to bottom.
  std::stable_sort(problems.begin(), problems.end(),
                   [](const Found& a, const Found& b) { return a.path < b.path; });
  remove_duplicates(problems);
  std::vector<Problem> result;
  result.reserve(problems.size());
  for (auto& p : problems) {
    const std::string pointer = to_pointer(p.path);
    result.push_back({pointer.empty() ? "/" : pointer, p.value.value_or(""), std::move(p.rule), ""});
  }
  return result;
}

nlohmann::json with_defaults(const nlohmann::json& instance, const nlohmann::json& schema) {
  SchemaChecker(schema).check(schema, "");
  return DefaultFiller(schema).fill(instance, schema, 0);
}

std::string_view embedded_schema(std::string_view name);  // generated from schemas/

json schema(const std::string& name) {
  const std::string_view text = embedded_schema(name);
  if (text.empty()) throw std::logic_error("no embedded schema named " + name);
  return json::parse(text);
}

InputError capped(std::vector<Problem> problems, const std::string& file) {
  const std::size_t more = problems.size() > kMaxProblemLines ? problems.size() - kMaxProblemLines : 0;
  if (more > 0) {
    problems.resize(kMaxProblemLines);
    problems.push_back({"", "", "... and " + std::to_string(more) + " more problems", ""});
  }
  return InputError(std::move(problems)).in_file(file);
}

void check_schema(const json& raw, const std::string& schema_name, const std::string& file) {
  const auto found = validate(raw, schema(schema_name));
  if (found.empty()) return;
  throw capped(found, file);
}

json validated(const json& raw, const std::string& schema_name, const std::string& file) {
  check_schema(raw, schema_name, file);
  return with_defaults(raw, schema(schema_name));
}

}  // namespace ddem
