// problems/schema.json, the JSON Schema of the problem file, against the loader
// (sawopt::validate_problem), which is the authority. A small validator for exactly the
// keywords the schema uses lives here; it refuses any other keyword up front, so the schema
// cannot quietly outgrow it. Where the two must differ (rules JSON Schema cannot state),
// the difference is listed explicitly below.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <compare>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sawopt/problem_io.hpp"
#include "sawopt/spatial_io.hpp"

#include "reference/spatial_random.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---- a JSON Schema (draft 2020-12) validator for the keywords schema.json uses ----------

class SchemaValidator {
 public:
  explicit SchemaValidator(json schema) : root_(std::move(schema)) { audit(root_); }

  /// One "pointer: message" per violation; empty when `instance` conforms.
  std::vector<std::string> errors(const json& instance) const {
    std::vector<std::string> out;
    check(root_, instance, "", out);
    return out;
  }
  bool accepts(const json& instance) const { return errors(instance).empty(); }

 private:
  json root_;

  static bool is_annotation(const std::string& k) {
    return k == "$schema" || k == "$id" || k == "title" || k == "description" || k == "$defs";
  }

  // Every keyword, type name and $ref of the schema, checked once, in every branch.
  void audit(const json& s) const {
    static const std::set<std::string> keywords = {
        "type",        "const",    "enum",     "required",         "properties",
        "prefixItems", "items",    "minItems", "maxItems",         "minimum",
        "maximum",     "oneOf",    "anyOf",    "additionalProperties", "exclusiveMinimum",
        "minLength",   "$ref"};
    if (s.is_boolean()) return;
    if (!s.is_object()) throw std::invalid_argument("a schema is an object or a boolean");
    for (const auto& [k, a] : s.items()) {
      if (is_annotation(k)) {
        if (k == "$defs") for (const auto& [name, sub] : a.items()) audit(sub);
        continue;
      }
      if (keywords.count(k) == 0) throw std::invalid_argument("unsupported keyword " + k);
      if (k == "$ref") resolve(a);
      if (k == "type") {
        for (const json& t : a.is_array() ? a : json::array({a})) has_type(json(), t);
      }
      if (k == "properties") for (const auto& [name, sub] : a.items()) audit(sub);
      if (k == "prefixItems" || k == "oneOf" || k == "anyOf") for (const json& sub : a) audit(sub);
      if (k == "items" || k == "additionalProperties") audit(a);
    }
  }

  const json& resolve(const json& ref) const {
    const std::string r = ref.get<std::string>();
    if (r.rfind("#/$defs/", 0) != 0) throw std::invalid_argument("unsupported $ref " + r);
    const json::json_pointer p(r.substr(1));
    if (!root_.contains(p)) throw std::invalid_argument("unresolved $ref " + r);
    return root_.at(p);
  }

  static bool has_type(const json& v, const json& type) {
    const std::string t = type.get<std::string>();
    if (t == "null") return v.is_null();
    if (t == "boolean") return v.is_boolean();
    if (t == "object") return v.is_object();
    if (t == "array") return v.is_array();
    if (t == "string") return v.is_string();
    if (t == "number") return v.is_number();
    // JSON Schema counts any number with a zero fractional part as an integer (1.0 too).
    if (t == "integer") {
      return v.is_number_integer() ||
             (v.is_number_float() && std::isfinite(v.get<double>()) &&
              std::floor(v.get<double>()) == v.get<double>());
    }
    throw std::invalid_argument("unknown type " + t);
  }

  // Exact for two JSON integers (signed or unsigned 64-bit), in double otherwise; unordered
  // when either is NaN, so no bound holds for it.
  static std::partial_ordering compare(const json& a, const json& b) {
    const auto as_int = [](const json& j, auto f) {
      return j.is_number_unsigned() ? f(j.get<std::uint64_t>()) : f(j.get<std::int64_t>());
    };
    if (a.is_number_integer() && b.is_number_integer()) {
      return as_int(a, [&](auto x) {
        return as_int(b, [&](auto y) {
          return std::cmp_less(x, y)    ? std::partial_ordering::less
                 : std::cmp_equal(x, y) ? std::partial_ordering::equivalent
                                        : std::partial_ordering::greater;
        });
      });
    }
    return a.get<double>() <=> b.get<double>();
  }

  static std::size_t code_points(const std::string& s) {
    return static_cast<std::size_t>(std::count_if(
        s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
  }

  void check(const json& s, const json& v, const std::string& ptr,
             std::vector<std::string>& out) const {
    const auto fail = [&](const std::string& what) { out.push_back(ptr + ": " + what); };
    if (s.is_boolean()) {
      if (!s.get<bool>()) fail("not allowed");
      return;
    }
    for (const auto& [k, a] : s.items()) {
      if (k == "$ref") {
        check(resolve(a), v, ptr, out);
      } else if (k == "type") {
        const json types = a.is_array() ? a : json::array({a});
        if (std::none_of(types.begin(), types.end(), [&](const json& t) { return has_type(v, t); }))
          fail("not of type " + a.dump());
      } else if (k == "const") {
        if (v != a) fail("not " + a.dump());
      } else if (k == "enum") {
        if (std::find(a.begin(), a.end(), v) == a.end()) fail("not one of " + a.dump());
      } else if (k == "minLength") {
        if (v.is_string() && code_points(v.get<std::string>()) < a.get<std::size_t>())
          fail("shorter than " + a.dump());
      } else if (k == "minimum" || k == "maximum" || k == "exclusiveMinimum") {
        if (!v.is_number()) continue;
        const auto c = compare(v, a);
        const bool ok = k == "minimum" ? c >= 0 : k == "maximum" ? c <= 0 : c > 0;
        if (!ok) fail("violates " + k + " " + a.dump());
      } else if (k == "required") {
        if (!v.is_object()) continue;
        for (const json& key : a)
          if (!v.contains(key.get<std::string>())) fail("missing " + key.dump());
      } else if (k == "properties") {
        if (!v.is_object()) continue;
        for (const auto& [key, sub] : a.items())
          if (v.contains(key)) check(sub, v.at(key), ptr + "/" + key, out);
      } else if (k == "additionalProperties") {
        if (!v.is_object()) continue;
        const json known = s.value("properties", json::object());
        for (const auto& [key, member] : v.items())
          if (!known.contains(key)) check(a, member, ptr + "/" + key, out);
      } else if (k == "prefixItems" || k == "items") {
        if (!v.is_array()) continue;
        const std::size_t first = k == "items" ? s.value("prefixItems", json::array()).size() : 0;
        for (std::size_t i = first; i < v.size(); ++i) {
          if (k == "prefixItems" && i >= a.size()) break;
          check(k == "items" ? a : a[i], v[i], ptr + "/" + std::to_string(i), out);
        }
      } else if (k == "minItems" || k == "maxItems") {
        if (!v.is_array()) continue;
        if (k == "minItems" ? v.size() < a.get<std::size_t>() : v.size() > a.get<std::size_t>())
          fail("violates " + k + " " + a.dump());
      } else if (k == "oneOf" || k == "anyOf") {
        std::size_t matches = 0;
        for (const json& sub : a) {
          std::vector<std::string> sub_errors;
          check(sub, v, ptr, sub_errors);
          matches += sub_errors.empty();
        }
        if (k == "oneOf" ? matches != 1 : matches == 0)
          fail("matches " + std::to_string(matches) + " of the " + k + " schemas");
      }
    }
  }
};

// ---- shared fixtures ----------------------------------------------------------------

const fs::path kSource = SAWOPT_SOURCE_DIR;

const json& schema_document() {
  static const json doc = sawopt::read_json_file(kSource / "problems" / "schema.json");
  return doc;
}
const SchemaValidator& schema() {
  static const SchemaValidator validator(schema_document());
  return validator;
}

bool loader_accepts(const json& doc) { return sawopt::validate_problem(doc, "x.json").empty(); }

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}
std::string loader_messages(const json& doc) {
  std::string out;
  for (const auto& d : sawopt::validate_problem(doc, "x.json")) out += d.line() + "\n";
  return out;
}

// The example of docs/format.md (Problem file) with a chip and every solver setting, so that each
// optional object has something to break.
json base() {
  return json::parse(R"({
  "format": "sawopt.problem", "version": 1,
  "name": "paper-dual-arm",
  "description": "free text",
  "arms": [
    {"name": "right",
     "base": {"position": [0.0, 0.0], "angle": 0.0},
     "links": [
       {"name": "upper_arm", "length": 0.33, "mass": 2.10, "com": 0.165, "inertia": 0.0208},
       {"name": "forearm",   "length": 0.26, "mass": 1.274, "com": 0.13, "inertia": 0.00786}],
     "joints": [
       {"name": "shoulder", "limits": [-1.0, 2.5]},
       {"name": "elbow",    "limits": [0.05, 2.6]},
       {"name": "wrist",    "limits": [-1.2, 1.2]}],
     "grasp": {"point": [0.0, 0.0], "angle": 0.0}}
  ],
  "tool": {"name": "saw", "mass": 1.70, "com": [0.25, 0.0], "inertia": 0.0355,
           "blade": {"from": [0.0, 0.0], "to": [0.5, 0.0]}},
  "task": {"direction": [1.0, 0.0], "speed": 0.6, "restitution": 0.0,
           "chip": {"inertia": 1.4e-6, "lever": [0.01, 0.01]},
           "workspace": {"x": [0.35, 0.65], "y": [-0.4, 0.4]},
           "tool_angle": [-0.5, 0.5]},
  "solver": {"seed": 1, "points": 25, "time_limit": 10, "grid": [5, 5],
             "max_effective_mass": 50}
})");
}

/// One change to the base document.
struct Variant {
  std::string what;
  std::function<void(json&)> change;
};

std::function<void(json&)> set(const char* pointer, json value) {
  return [p = json::json_pointer(pointer), value](json& d) { d[p] = value; };
}
std::function<void(json&)> erase(std::initializer_list<const char*> pointers) {
  std::vector<json::json_pointer> ps(pointers.begin(), pointers.end());
  return [ps](json& d) {
    for (const auto& p : ps) d[p.parent_pointer()].erase(p.back());
  };
}

json changed(const Variant& v) {
  json d = base();
  v.change(d);
  return d;
}

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST_CASE("schema: the test's validator, keyword by keyword") {
  const auto accepts = [](const char* schema_text, const json& v) {
    return SchemaValidator(json::parse(schema_text)).accepts(v);
  };
  // type, with "integer" and type arrays
  CHECK(accepts(R"({"type": "number"})", 2.5));
  CHECK(accepts(R"({"type": "number"})", -3));
  CHECK_FALSE(accepts(R"({"type": "number"})", true));
  CHECK_FALSE(accepts(R"({"type": "number"})", "2"));
  CHECK(accepts(R"({"type": "integer"})", 2));
  CHECK(accepts(R"({"type": "integer"})", 2.0));  // JSON Schema: a zero fraction is an integer
  CHECK_FALSE(accepts(R"({"type": "integer"})", 2.5));
  CHECK_FALSE(accepts(R"({"type": "integer"})", kInf));
  CHECK(accepts(R"({"type": ["object", "null"]})", nullptr));
  CHECK(accepts(R"({"type": ["object", "null"]})", json::object()));
  CHECK_FALSE(accepts(R"({"type": ["object", "null"]})", json::array()));
  CHECK(accepts(R"({"type": "string"})", "x"));
  CHECK(accepts(R"({"type": "boolean"})", false));
  // const and enum compare numbers by value
  CHECK(accepts(R"({"const": 1})", 1));
  CHECK(accepts(R"({"const": 1})", 1.0));
  CHECK_FALSE(accepts(R"({"const": 1})", 2));
  CHECK_FALSE(accepts(R"({"const": "a"})", "b"));
  CHECK(accepts(R"({"enum": ["a", 2]})", 2));
  CHECK_FALSE(accepts(R"({"enum": ["a", 2]})", "b"));
  // minLength counts characters, not bytes
  CHECK(accepts(R"({"minLength": 1})", "\xC3\xA9"));
  CHECK_FALSE(accepts(R"({"minLength": 2})", "\xC3\xA9"));
  CHECK_FALSE(accepts(R"({"minLength": 1})", ""));
  CHECK(accepts(R"({"minLength": 1})", 5));  // applies to strings only
  // bounds: inclusive, exclusive, exact for 64-bit integers, never for NaN
  CHECK(accepts(R"({"minimum": 0, "maximum": 1})", 0));
  CHECK(accepts(R"({"minimum": 0, "maximum": 1})", 1.0));
  CHECK_FALSE(accepts(R"({"minimum": 0, "maximum": 1})", 1.5));
  CHECK_FALSE(accepts(R"({"minimum": 0})", -1e-300));
  CHECK_FALSE(accepts(R"({"exclusiveMinimum": 0})", 0));
  CHECK_FALSE(accepts(R"({"exclusiveMinimum": 0})", 0.0));
  CHECK(accepts(R"({"exclusiveMinimum": 0})", 5e-324));
  CHECK(accepts(R"({"maximum": 18446744073709551615})", std::numeric_limits<std::uint64_t>::max()));
  CHECK_FALSE(accepts(R"({"maximum": 18446744073709551614})",
                      std::numeric_limits<std::uint64_t>::max()));
  CHECK_FALSE(accepts(R"({"minimum": 0})", std::numeric_limits<std::int64_t>::min()));
  CHECK_FALSE(accepts(R"({"minimum": -1, "maximum": 1})", kNaN));
  CHECK(accepts(R"({"minimum": 0})", "not a number"));  // applies to numbers only
  // objects
  const char* object = R"({"type": "object", "required": ["a"], "additionalProperties": false,
                           "properties": {"a": {"type": "integer"}, "b": {"type": "string"}}})";
  CHECK(accepts(object, json{{"a", 1}}));
  CHECK(accepts(object, json{{"a", 1}, {"b", "x"}}));
  CHECK_FALSE(accepts(object, json{{"b", "x"}}));
  CHECK_FALSE(accepts(object, json{{"a", 1}, {"c", 0}}));
  CHECK_FALSE(accepts(object, json{{"a", "1"}}));
  CHECK_FALSE(accepts(object, json{{"a", 1}, {"b", 2}}));
  // arrays
  const char* pair = R"({"prefixItems": [{"type": "number"}, {"type": "string"}],
                         "minItems": 2, "maxItems": 2})";
  CHECK(accepts(pair, json::array({1, "x"})));
  CHECK_FALSE(accepts(pair, json::array({"x", 1})));
  CHECK_FALSE(accepts(pair, json::array({1})));
  CHECK_FALSE(accepts(pair, json::array({1, "x", 2})));
  CHECK(accepts(R"({"items": {"type": "integer"}})", json::array({1, 2, 3})));
  CHECK_FALSE(accepts(R"({"items": {"type": "integer"}})", json::array({1, 2.5})));
  CHECK(accepts(R"({"prefixItems": [{"type": "string"}], "items": {"type": "integer"}})",
                json::array({"x", 1, 2})));
  CHECK_FALSE(accepts(R"({"prefixItems": [{"type": "string"}], "items": {"type": "integer"}})",
                      json::array({"x", "y"})));
  CHECK_FALSE(accepts(R"({"items": false})", json::array({1})));
  CHECK(accepts(R"({"items": false})", json::array()));
  // oneOf: exactly one; anyOf: at least one
  const char* one = R"({"oneOf": [{"type": "number"}, {"type": "integer"}]})";
  CHECK(accepts(one, 2.5));
  CHECK_FALSE(accepts(one, 2));    // matches both
  CHECK_FALSE(accepts(one, "2"));  // matches neither
  const char* any = R"({"anyOf": [{"type": "number"}, {"type": "integer"}]})";
  CHECK(accepts(any, 2));
  CHECK_FALSE(accepts(any, "2"));
  // $ref into $defs, alongside sibling keywords
  const char* ref = R"({"$defs": {"small": {"maximum": 10}},
                        "$ref": "#/$defs/small", "minimum": 0})";
  CHECK(accepts(ref, 5));
  CHECK_FALSE(accepts(ref, 11));
  CHECK_FALSE(accepts(ref, -1));
  // errors name the place
  auto errors = SchemaValidator(json::parse(object)).errors(json{{"a", "1"}, {"c", 0}});
  std::sort(errors.begin(), errors.end());
  CHECK(errors == std::vector<std::string>{"/a: not of type \"integer\"", "/c: not allowed"});
  // anything else is refused up front, in every branch, rather than ignored
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"pattern": "a"})")), std::invalid_argument);
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"$defs": {"x": {"uniqueItems": true}}})")),
                  std::invalid_argument);
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"anyOf": [{"format": "uri"}]})")),
                  std::invalid_argument);
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"$ref": "#/$defs/missing"})")),
                  std::invalid_argument);
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"$ref": "other.json"})")),
                  std::invalid_argument);
  CHECK_THROWS_AS(SchemaValidator(json::parse(R"({"type": "int"})")), std::invalid_argument);
}

TEST_CASE("schema: draft 2020-12, with an $id, a title and a description on every property") {
  const json& s = schema_document();
  CHECK(s.at("$schema") == "https://json-schema.org/draft/2020-12/schema");
  CHECK_FALSE(s.at("$id").get<std::string>().empty());
  CHECK_FALSE(s.at("title").get<std::string>().empty());
  CHECK_FALSE(s.at("description").get<std::string>().empty());
  REQUIRE_NOTHROW(schema());  // only keywords the validator knows, every $ref resolves

  // Every member of every "properties", and every $defs entry, says what it is; every
  // object schema refuses unknown keys.
  std::size_t properties = 0;
  const std::function<void(const json&, const std::string&)> walk = [&](const json& node,
                                                                        const std::string& where) {
    if (node.is_array()) {
      for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], where + "/" + std::to_string(i));
      return;
    }
    if (!node.is_object()) return;
    if (node.contains("properties")) {
      CHECK_MESSAGE(node.value("additionalProperties", true) == false, where);
      for (const auto& [key, sub] : node.at("properties").items()) {
        ++properties;
        const std::string at = where + "/properties/" + key;
        CHECK_MESSAGE(sub.contains("description"), at);
        CHECK_MESSAGE(!sub.value("description", std::string()).empty(), at);
      }
    }
    if (node.contains("$defs")) {
      for (const auto& item : node.at("$defs").items())
        CHECK_MESSAGE(item.value().contains("description"), (where + "/$defs/" + item.key()));
    }
    for (const auto& [key, sub] : node.items()) walk(sub, where + "/" + key);
  };
  walk(s, "");
  CHECK(properties >= 40);
}

TEST_CASE("schema: every bundled problem conforms, and the loader accepts it") {
  std::size_t count = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "problems")) {
    const fs::path& file = entry.path();
    if (file.extension() != ".json" || file.filename() == "schema.json" ||
        file.filename() == "schema-v2.json")
      continue;
    const json doc = sawopt::read_json_file(file);
    if (doc.value("version", 1) == 2) continue;  // spatial: checked against schema-v2.json below
    ++count;
    CAPTURE(file);
    CHECK_MESSAGE(schema().accepts(doc), joined(schema().errors(doc)));
    CHECK_MESSAGE(loader_accepts(doc), loader_messages(doc));
  }
  CHECK(count >= 5);
}

TEST_CASE("schema: the shared reference problems conform") {
  const json cases =
      sawopt::read_json_file(kSource / "tests" / "data" / "reference-cases.json").at("cases");
  REQUIRE_FALSE(cases.empty());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const json& problem = cases[i].at("problem");
    CAPTURE(i);
    CHECK_MESSAGE(schema().accepts(problem), joined(schema().errors(problem)));
    CHECK(loader_accepts(problem));
  }
}

TEST_CASE("schema: documents that both the loader and the schema accept") {
  const std::vector<Variant> variants = {
      {"the base document", [](json&) {}},
      {"link com as a 2-vector", set("/arms/0/links/0/com", {0.165, 0.01})},
      {"chip null", set("/task/chip", nullptr)},
      {"workspace null", set("/task/workspace", nullptr)},
      {"tool_angle null", set("/task/tool_angle", nullptr)},
      {"every optional key left out",
       erase({"/description", "/arms/0/base/angle", "/arms/0/links/0/name", "/arms/0/links/1/name",
              "/arms/0/joints/0/name", "/arms/0/joints/1/name", "/arms/0/joints/2/name",
              "/arms/0/grasp/angle", "/tool/name", "/task/restitution", "/task/chip",
              "/task/workspace", "/task/tool_angle", "/solver"})},
      {"an empty solver block", set("/solver", json::object())},
      {"numbers of magnitude exactly 1e6",
       [](json& d) {
         d["arms"][0]["base"]["position"] = {1000000, -1e6};
         d["tool"]["mass"] = 1e6;
       }},
      {"integers where numbers go", set("/arms/0/links/0/length", 1)},
      {"restitution 1 (an integer)", set("/task/restitution", 1)},
      {"limits with lower == upper", set("/arms/0/joints/1/limits", {0.5, 0.5})},
      {"seed 0", set("/solver/seed", 0)},
      {"seed 2^64 - 1", set("/solver/seed", std::numeric_limits<std::uint64_t>::max())},
      {"points 2 and grid [1, 1]",
       [](json& d) {
         d["solver"]["points"] = 2;
         d["solver"]["grid"] = {1, 1};
       }},
      {"non-ASCII names", set("/arms/0/name", "\xE5\x8F\xB3\xE8\x85\x95")},
      {"two arms with different names",
       [](json& d) {
         json second = d["arms"][0];
         second["name"] = "left";
         second["base"]["position"] = {1.0, 0.0};
         d["arms"].push_back(second);
       }},
  };
  for (const Variant& v : variants) {
    const json doc = changed(v);
    CAPTURE(v.what);
    CHECK_MESSAGE(loader_accepts(doc), loader_messages(doc));
    CHECK_MESSAGE(schema().accepts(doc), joined(schema().errors(doc)));
  }
}

TEST_CASE("schema: documents that both the loader and the schema reject") {
  const std::vector<Variant> variants = {
      {"a document that is an array", [](json& d) { d = json::array({d}); }},
      {"format wrong", set("/format", "sawopt.posture")},
      {"format a number", set("/format", 1)},
      {"version 2", set("/version", 2)},
      {"version a string", set("/version", "1")},
      {"name missing", erase({"/name"})},
      {"name empty", set("/name", "")},
      {"name a number", set("/name", 5)},
      {"description null", set("/description", nullptr)},
      {"an unknown top-level key", set("/solvr", json::object())},
      {"arms empty", set("/arms", json::array())},
      {"arms an object", set("/arms", json::object())},
      {"an arm without a name", erase({"/arms/0/name"})},
      {"an arm without a grasp", erase({"/arms/0/grasp"})},
      {"an unknown key in a base", set("/arms/0/base/orientation", 0)},
      {"base.position a 3-vector", set("/arms/0/base/position", {0, 0, 0})},
      {"base.position with a null", set("/arms/0/base/position/1", nullptr)},
      {"base.position 1e308", set("/arms/0/base/position/0", 1e308)},
      {"base.angle a boolean", set("/arms/0/base/angle", true)},
      {"base.angle null", set("/arms/0/base/angle", nullptr)},
      {"links empty", set("/arms/0/links", json::array())},
      {"a link key misspelt", [](json& d) {
         auto& link = d["arms"][0]["links"][0];
         link["lenght"] = link["length"];
         link.erase("length");
       }},
      {"negative mass", set("/arms/0/links/0/mass", -2.1)},
      {"zero length", set("/arms/0/links/1/length", 0)},
      {"zero link inertia", set("/arms/0/links/1/inertia", 0.0)},
      {"mass NaN", set("/arms/0/links/0/mass", kNaN)},
      {"a link name of 3", set("/arms/0/links/0/name", 3)},
      {"link com a 3-vector", set("/arms/0/links/0/com", {0.1, 0.0, 0.0})},
      {"link com a string", set("/arms/0/links/0/com", "0.165")},
      {"link com null", set("/arms/0/links/0/com", nullptr)},
      {"link com 2e6", set("/arms/0/links/0/com", 2e6)},
      {"joints an object", set("/arms/0/joints", json::object())},
      {"a single joint",
       [](json& d) { d["arms"][0]["joints"] = json::array({d["arms"][0]["joints"][0]}); }},
      {"joint limits missing", erase({"/arms/0/joints/0/limits"})},
      {"joint limits a number", set("/arms/0/joints/0/limits", 1.0)},
      {"an unknown key in a joint", set("/arms/0/joints/0/offset", 0.0)},
      {"grasp.point a 1-vector", set("/arms/0/grasp/point", json::array({0.0}))},
      {"tool mass a string", set("/tool/mass", "1.7")},
      {"tool inertia zero", set("/tool/inertia", 0)},
      {"tool com a number", set("/tool/com", 0.25)},
      {"tool name empty", set("/tool/name", "")},
      {"blade without to", erase({"/tool/blade/to"})},
      {"an unknown key in the blade", set("/tool/blade/width", 0.001)},
      {"task missing", erase({"/task"})},
      {"direction a 3-vector", set("/task/direction", {1.0, 0.0, 0.0})},
      {"speed zero", set("/task/speed", 0)},
      {"speed a string", set("/task/speed", "0.6")},
      {"speed infinite", set("/task/speed", kInf)},
      {"restitution 1.5", set("/task/restitution", 1.5)},
      {"restitution -0.1", set("/task/restitution", -0.1)},
      {"restitution null", set("/task/restitution", nullptr)},
      {"chip a number", set("/task/chip", 5)},
      {"chip inertia zero", set("/task/chip/inertia", 0.0)},
      {"chip without a lever", erase({"/task/chip/lever"})},
      {"an unknown key in the chip", set("/task/chip/mass", 0.003)},
      {"workspace an array", set("/task/workspace", {0.0, 1.0})},
      {"workspace without y", erase({"/task/workspace/y"})},
      {"tool_angle an object", set("/task/tool_angle", json::object())},
      {"tool_angle a 3-vector", set("/task/tool_angle", {-0.5, 0.0, 0.5})},
      {"an unknown key in the task", set("/task/friction", 0.3)},
      {"solver null", set("/solver", nullptr)},
      {"seed -1", set("/solver/seed", -1)},
      {"seed a string", set("/solver/seed", "1")},
      {"seed 1.5", set("/solver/seed", 1.5)},
      {"points 1", set("/solver/points", 1)},
      {"points 2.5", set("/solver/points", 2.5)},
      {"points 1000001", set("/solver/points", 1000001)},
      {"time_limit zero", set("/solver/time_limit", 0)},
      {"grid [0, 5]", set("/solver/grid", {0, 5})},
      {"grid [5]", set("/solver/grid", json::array({5}))},
      {"grid [5, 5, 5]", set("/solver/grid", {5, 5, 5})},
      {"max_effective_mass negative", set("/solver/max_effective_mass", -1.0)},
      {"an unknown solver key", set("/solver/threads", 4)},
  };
  REQUIRE(loader_accepts(base()));
  REQUIRE(schema().accepts(base()));
  CHECK(variants.size() >= 20);
  for (const Variant& v : variants) {
    const json doc = changed(v);
    CAPTURE(v.what);
    CHECK_FALSE(loader_accepts(doc));
    CHECK_FALSE(schema().accepts(doc));
  }
}

// What JSON Schema cannot say (the schema's descriptions name each): the loader alone
// refuses these, each for the reason given.
TEST_CASE("schema: documents that only the loader rejects") {
  struct LoaderOnly {
    Variant variant;
    const char* message;  ///< part of the loader's diagnostic
  };
  const std::vector<LoaderOnly> variants = {
      {{"joint limits lower > upper", set("/arms/0/joints/0/limits", {2.5, -1.0})},
       "lower limit must be <= upper limit"},
      {{"workspace x lower > upper", set("/task/workspace/x", {0.65, 0.35})},
       "lower bound must be <= upper bound"},
      {{"tool_angle lower > upper", set("/task/tool_angle", {0.5, -0.5})},
       "lower bound must be <= upper bound"},
      {{"duplicate arm names", [](json& d) { d["arms"].push_back(d["arms"][0]); }},
       "duplicate arm name \"right\""},
      {{"one joint too many",
        [](json& d) { d["arms"][0]["joints"].push_back({{"name", "extra"}, {"limits", {0, 1}}}); }},
       "must have 3 entries (one per link plus the wrist), got 4"},
      {{"one joint too few", [](json& d) { d["arms"][0]["joints"].erase(std::size_t{2}); }},
       "must have 3 entries (one per link plus the wrist), got 2"},
      {{"duplicate joint names", set("/arms/0/joints/1/name", "shoulder")},
       "duplicate joint name \"shoulder\" in arm \"right\""},
      {{"a joint named as an unnamed joint's index",
        [](json& d) {
          d["arms"][0]["joints"][0]["name"] = "1";
          d["arms"][0]["joints"][1].erase("name");
        }},
       "duplicate joint name \"1\" in arm \"right\""},
      {{"zero direction", set("/task/direction", {0.0, 0.0})}, "must not be the zero vector"},
      {{"degenerate blade", set("/tool/blade/to", {0.0, 0.0})},
       "degenerate blade: from and to are the same point"},
      {{"a blade shorter than 1e-9 m", set("/tool/blade/to", {1e-10, 0.0})},
       "degenerate blade: from and to are the same point"},
      {{"version 1.0", set("/version", 1.0)}, "must be the integer 1, got 1.0"},
      {{"points 25.0", set("/solver/points", 25.0)}, "must be an integer, got 25.0"},
      {{"grid [5.0, 5.0]", set("/solver/grid", {5.0, 5.0})}, "must be an integer, got 5.0"},
      {{"seed 1.0", set("/solver/seed", 1.0)}, "must be an integer, got 1.0"},
      {{"seed 1e19 (an exponent)", set("/solver/seed", 1e19)}, "must be an integer, got 1e19"},
  };
  for (const LoaderOnly& c : variants) {
    const json doc = changed(c.variant);
    CAPTURE(c.variant.what);
    CHECK_MESSAGE(schema().accepts(doc), joined(schema().errors(doc)));
    const std::string messages = loader_messages(doc);
    CHECK_FALSE(messages.empty());
    CHECK_MESSAGE(messages.find(c.message) != std::string::npos, messages);
  }
}

// problems/schema-v2.json, the JSON Schema of version-2 (spatial) problem files, against
// their loader (sawopt::validate_spatial_problem): the documents sawopt writes, and a few that
// both refuse.
TEST_CASE("schema: schema-v2.json accepts the version-2 documents that the loader accepts") {
  const json document = sawopt::read_json_file(kSource / "problems" / "schema-v2.json");
  CHECK(document.at("$schema") == "https://json-schema.org/draft/2020-12/schema");
  const SchemaValidator v2(document);
  const auto loader_v2 = [](const json& doc) {
    return sawopt::validate_spatial_problem(doc, (kSource / "problems" / "x.json").string());
  };
  std::vector<json> accepted;
  std::mt19937_64 rng(0x5c4e3a2);
  for (int i = 0; i < 10; ++i) {
    accepted.push_back(sawopt::to_json(sawopt::reference::random_spatial_case(rng).problem));
  }
  for (const char* name : {"paper-single-arm", "paper-dual-arm", "triple-arm"}) {
    accepted.push_back(sawopt::to_json(sawopt::reference::embed_planar(
        sawopt::load_problem(kSource / "problems" / (std::string(name) + ".json")))));
  }
  json urdf_arm = accepted.front();
  urdf_arm["arms"] = json::array({json::parse(R"({
      "name": "ur", "base": {"xyz": [0, 0, 0]}, "grasp": {"xyz": [0, 0, 0]},
      "urdf": {"file": "urdf/ur5e.urdf", "base_link": "base_link", "tip_link": "tool0",
               "joints": {"elbow_joint": {"limits": [-1, 1], "max_rate": 2}}}})")});
  accepted.push_back(urdf_arm);
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    CAPTURE(i);
    CHECK_MESSAGE(loader_v2(accepted[i]).empty(), accepted[i].dump());
    CHECK_MESSAGE(v2.accepts(accepted[i]), joined(v2.errors(accepted[i])));
  }
  // The bundled version-2 problems (their URDF paths are relative to problems/).
  int bundled_v2 = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "problems")) {
    if (entry.path().extension() != ".json") continue;
    const json doc = sawopt::read_json_file(entry.path());
    if (doc.value("format", "") != "sawopt.problem" || doc.value("version", 1) != 2) continue;
    CAPTURE(entry.path());
    CHECK(sawopt::validate_spatial_problem(doc, entry.path().string()).empty());
    CHECK_MESSAGE(v2.accepts(doc), joined(v2.errors(doc)));
    ++bundled_v2;
  }
  CHECK(bundled_v2 >= 3);

  const json base_doc = accepted[accepted.size() - 2];  // the triple arm in space
  const std::vector<std::pair<const char*, std::function<void(json&)>>> rejected = {
      {"version 1", set("/version", 1)},
      {"an unknown key in a joint", set("/arms/0/joints/0/axs", json::array({0, 0, 1}))},
      {"an axis of 2 numbers", set("/arms/0/joints/0/axis", json::array({0, 1}))},
      {"an inertia of 5 numbers", set("/tool/inertia", json::array({1, 0, 0, 1, 0}))},
      {"a joint without an origin", erase({"/arms/0/joints/0/origin"})},
      {"a pose without xyz", erase({"/arms/0/grasp/xyz"})},
      {"restitution 2", set("/task/restitution", 2)},
      {"both urdf and inline joints",
       set("/arms/0/urdf", json{{"file", "a.urdf"}, {"base_link", "a"}, {"tip_link", "b"}})},
  };
  for (const auto& [what_ref, change] : rejected) {
    const auto& what = what_ref;  // clang 14 cannot capture a structured binding
    CAPTURE(what);
    json doc = base_doc;
    change(doc);
    CHECK_FALSE(loader_v2(doc).empty());
    CHECK_FALSE(v2.accepts(doc));
  }
}
