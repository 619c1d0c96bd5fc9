// Reading, validating and writing problem files (include/sawopt/problem_io.hpp). Every
// bad-input class is checked word for word: people read these messages.

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "sawopt/error.hpp"
#include "sawopt/model.hpp"
#include "sawopt/problem.hpp"
#include "sawopt/problem_io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace sawopt;

namespace {

// The example of docs/format.md (Problem file) with a second arm.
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
     "grasp": {"point": [0.0, 0.0], "angle": 0.0}},
    {"name": "left",
     "base": {"position": [0.9, 0.05], "angle": 3.1},
     "links": [
       {"name": "upper_arm", "length": 0.31, "mass": 2.0, "com": 0.15, "inertia": 0.02},
       {"name": "forearm",   "length": 0.25, "mass": 1.2, "com": [0.12, 0.01], "inertia": 0.0075}],
     "joints": [
       {"name": "shoulder", "limits": [-2.5, 1.0]},
       {"name": "elbow",    "limits": [-2.6, -0.05]},
       {"name": "wrist",    "limits": [-1.2, 1.2]}],
     "grasp": {"point": [0.1, 0.0], "angle": 0.2}}
  ],
  "tool": {"name": "saw", "mass": 1.70, "com": [0.25, 0.0], "inertia": 0.0355,
           "blade": {"from": [0.0, 0.0], "to": [0.5, 0.0]}},
  "task": {"direction": [1.0, 0.0], "speed": 0.6, "restitution": 0.0,
           "chip": null,
           "workspace": {"x": [0.35, 0.65], "y": [-0.4, 0.4]},
           "tool_angle": [-0.5, 0.5]},
  "solver": {"seed": 1, "points": 25}
})");
}

/// Every diagnostic line of `doc`, joined by '\n' ("" when it is valid).
std::string report(const json& doc) {
  std::string out;
  for (const auto& d : validate_problem(doc, "p.json")) {
    if (!out.empty()) out += '\n';
    out += d.line();
  }
  return out;
}

/// `doc` with the value at `pointer` replaced by `value`.
json with(json doc, const std::string& pointer, const json& value) {
  doc[json::json_pointer(pointer)] = value;
  return doc;
}

/// `doc` without the value at `pointer`.
json without(json doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  json& parent = doc[p.parent_pointer()];
  if (parent.is_array()) {
    parent.erase(std::stoul(p.back()));
  } else {
    parent.erase(p.back());
  }
  return doc;
}

/// A scratch directory, removed with everything in it.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("sawopt-problem-io-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = path / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }
};

/// The message read_json_file gives for a file holding `text`, without the file's name.
std::string read_error(const std::string& text) {
  TempDir dir;
  const fs::path file = dir.write("x.json", text);
  try {
    read_json_file(file);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string prefix = file.string() + ": ";
    REQUIRE(what.rfind(prefix, 0) == 0);
    return what.substr(prefix.size());
  }
  return "(no error)";
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("problem: the format's example with a second arm is valid and parses field by field") {
  CHECK(report(base()) == "");
  const Problem p = parse_problem(base(), "p.json");
  CHECK(p.source == "p.json");
  CHECK(p.name == "paper-dual-arm");
  CHECK(p.description == "free text");
  REQUIRE(p.arms.size() == 2);
  const ArmSpec& right = p.arms[0];
  CHECK(right.name == "right");
  CHECK(right.p_WB == Eigen::Vector2d(0, 0));
  CHECK(right.base_angle == 0.0);
  REQUIRE(right.links.size() == 2);
  CHECK(right.links[1].name == "forearm");
  CHECK(right.links[1].length == 0.26);
  CHECK(right.links[1].mass == 1.274);
  CHECK(right.links[1].p_Lcom == Eigen::Vector2d(0.13, 0));
  CHECK(right.links[1].inertia == 0.00786);
  REQUIRE(right.joints.size() == 3);
  CHECK(right.joints[1].name == "elbow");
  CHECK(right.joints[1].limits.lo == 0.05);
  CHECK(right.joints[1].limits.hi == 2.6);
  const ArmSpec& left = p.arms[1];
  CHECK(left.name == "left");
  CHECK(left.p_WB == Eigen::Vector2d(0.9, 0.05));
  CHECK(left.base_angle == 3.1);
  CHECK(left.links[1].p_Lcom == Eigen::Vector2d(0.12, 0.01));  // an off-axis centre of mass
  CHECK(left.joints[1].limits.lo == -2.6);
  CHECK(left.p_TG == Eigen::Vector2d(0.1, 0));
  CHECK(left.grasp_angle == 0.2);
  CHECK(p.num_joints() == 6);
  CHECK(p.tool.name == "saw");
  CHECK(p.tool.mass == 1.70);
  CHECK(p.tool.p_Tcom == Eigen::Vector2d(0.25, 0));
  CHECK(p.tool.inertia == 0.0355);
  CHECK(p.tool.blade.p_T_from == Eigen::Vector2d(0, 0));
  CHECK(p.tool.blade.p_T_to == Eigen::Vector2d(0.5, 0));
  CHECK(p.task.n_W == Eigen::Vector2d(1, 0));
  CHECK(p.task.speed == 0.6);
  CHECK(p.task.restitution == 0.0);
  CHECK_FALSE(p.task.chip.has_value());
  CHECK(p.task.workspace.x.lo == 0.35);
  CHECK(p.task.workspace.x.hi == 0.65);
  CHECK(p.task.workspace.y.lo == -0.4);
  CHECK(p.task.workspace.y.hi == 0.4);
  CHECK(p.task.tool_angle.lo == -0.5);
  CHECK(p.task.tool_angle.hi == 0.5);
  CHECK(p.solver.seed == std::uint64_t{1});
  CHECK(p.solver.points == 25);
  CHECK_FALSE(p.solver.time_limit.has_value());
  CHECK_FALSE(p.solver.grid.has_value());
}

TEST_CASE("problem: the direction is normalised, the chip and all solver settings are read") {
  json doc = with(base(), "/task/direction", {3.0, -4.0});
  doc["task"]["chip"] = {{"inertia", 0.5}, {"lever", {0.0, 0.2}}};
  doc["task"]["restitution"] = 0.3;
  doc["solver"] = {
      {"seed", 18446744073709551615u}, {"points", 40}, {"time_limit", 2.5}, {"grid", {30, 20}}};
  const Problem p = parse_problem(doc, "p.json");
  CHECK(p.task.n_W.x() == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(p.task.n_W.y() == doctest::Approx(-0.8).epsilon(1e-15));
  CHECK(p.task.n_W.norm() == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(p.task.restitution == 0.3);
  REQUIRE(p.task.chip.has_value());
  CHECK(p.task.chip->inertia == 0.5);
  CHECK(p.task.chip->r_W == Eigen::Vector2d(0, 0.2));
  CHECK(p.solver.seed == std::uint64_t{18446744073709551615u});
  CHECK(p.solver.points == 40);
  CHECK(p.solver.time_limit == 2.5);
  REQUIRE(p.solver.grid.has_value());
  CHECK(p.solver.grid->first == 30);
  CHECK(p.solver.grid->second == 20);
}

TEST_CASE("problem: optional keys take their defaults") {
  json doc = base();
  doc.erase("description");
  doc.erase("solver");
  for (auto& arm : doc["arms"]) {
    arm["base"].erase("angle");
    arm["grasp"].erase("angle");
    for (auto& l : arm["links"]) l.erase("name");
    for (auto& j : arm["joints"]) j.erase("name");
  }
  doc["tool"].erase("name");
  for (const char* k : {"restitution", "chip", "workspace", "tool_angle"}) doc["task"].erase(k);
  REQUIRE(report(doc) == "");
  const Problem p = parse_problem(doc, "p.json");
  CHECK(p.description == "");
  CHECK(p.arms[1].base_angle == 0.0);
  CHECK(p.arms[1].grasp_angle == 0.0);
  CHECK(p.arms[1].links[0].name == "0");
  CHECK(p.arms[1].links[1].name == "1");
  CHECK(p.arms[1].joints[0].name == "0");
  CHECK(p.arms[1].joints[2].name == "2");
  CHECK(p.tool.name == "tool");
  CHECK(p.task.restitution == 0.0);
  CHECK_FALSE(p.task.chip.has_value());
  CHECK_FALSE(p.task.workspace.x.bounded());
  CHECK_FALSE(p.task.workspace.y.bounded());
  CHECK_FALSE(p.task.tool_angle.bounded());
  CHECK_FALSE(p.solver.seed.has_value());
  CHECK_FALSE(p.solver.points.has_value());

  // null means the same as absent for chip, workspace and tool_angle
  json nulls = base();
  nulls["task"]["workspace"] = nullptr;
  nulls["task"]["tool_angle"] = nullptr;
  const Problem q = parse_problem(nulls, "p.json");
  CHECK_FALSE(q.task.workspace.x.bounded());
  CHECK_FALSE(q.task.tool_angle.bounded());
}

namespace {

void check_same(const Problem& a, const Problem& b) {
  CHECK(a.name == b.name);
  CHECK(a.description == b.description);
  REQUIRE(a.arms.size() == b.arms.size());
  for (std::size_t i = 0; i < a.arms.size(); ++i) {
    const ArmSpec& x = a.arms[i];
    const ArmSpec& y = b.arms[i];
    CHECK(x.name == y.name);
    CHECK(x.p_WB == y.p_WB);
    CHECK(x.base_angle == y.base_angle);
    CHECK(x.p_TG == y.p_TG);
    CHECK(x.grasp_angle == y.grasp_angle);
    REQUIRE(x.links.size() == y.links.size());
    for (std::size_t k = 0; k < x.links.size(); ++k) {
      CHECK(x.links[k].name == y.links[k].name);
      CHECK(x.links[k].length == y.links[k].length);
      CHECK(x.links[k].mass == y.links[k].mass);
      CHECK(x.links[k].p_Lcom == y.links[k].p_Lcom);
      CHECK(x.links[k].inertia == y.links[k].inertia);
    }
    REQUIRE(x.joints.size() == y.joints.size());
    for (std::size_t k = 0; k < x.joints.size(); ++k) {
      CHECK(x.joints[k].name == y.joints[k].name);
      CHECK(x.joints[k].limits.lo == y.joints[k].limits.lo);
      CHECK(x.joints[k].limits.hi == y.joints[k].limits.hi);
    }
  }
  CHECK(a.tool.name == b.tool.name);
  CHECK(a.tool.mass == b.tool.mass);
  CHECK(a.tool.p_Tcom == b.tool.p_Tcom);
  CHECK(a.tool.inertia == b.tool.inertia);
  CHECK(a.tool.blade.p_T_from == b.tool.blade.p_T_from);
  CHECK(a.tool.blade.p_T_to == b.tool.blade.p_T_to);
  // Normalising an already unit vector again may move its last bit.
  CHECK((a.task.n_W - b.task.n_W).norm() <= 1e-15);
  CHECK(a.task.speed == b.task.speed);
  CHECK(a.task.restitution == b.task.restitution);
  REQUIRE(a.task.chip.has_value() == b.task.chip.has_value());
  if (a.task.chip) {
    CHECK(a.task.chip->inertia == b.task.chip->inertia);
    CHECK(a.task.chip->r_W == b.task.chip->r_W);
  }
  for (auto [i, j] : {std::pair{a.task.workspace.x, b.task.workspace.x},
                      std::pair{a.task.workspace.y, b.task.workspace.y},
                      std::pair{a.task.tool_angle, b.task.tool_angle}}) {
    CHECK(i.lo == j.lo);
    CHECK(i.hi == j.hi);
  }
  CHECK(a.solver.seed == b.solver.seed);
  CHECK(a.solver.points == b.solver.points);
  CHECK(a.solver.time_limit == b.solver.time_limit);
  CHECK(a.solver.grid == b.solver.grid);
}

}  // namespace

TEST_CASE("problem: to_json round-trips through parse_problem, also as text") {
  json doc = with(base(), "/task/direction", {0.1, 0.3});  // n_W is not exactly representable
  doc["task"]["chip"] = {{"inertia", 0.07}, {"lever", {0.01, -0.2}}};
  doc["task"]["restitution"] = 1.0 / 3.0;
  doc["arms"][0]["links"][0]["length"] = 0.1 + 0.2;
  doc["solver"] = {{"seed", 7}, {"points", 12}, {"time_limit", 0.25}, {"grid", {3, 4}}};
  const Problem p = parse_problem(doc, "p.json");
  const json written = to_json(p);
  CHECK(report(written) == "");
  check_same(p, parse_problem(written, "p.json"));
  check_same(p, parse_problem(json::parse(written.dump(2)), "p.json"));
  CHECK(written["arms"][0]["links"][0]["com"] == json(0.165));         // on-axis: a number
  CHECK(written["arms"][1]["links"][1]["com"] == json({0.12, 0.01}));  // off-axis: [x, y]

  // unbounded intervals and absent settings
  json bare = base();
  bare["task"].erase("workspace");
  bare["task"].erase("tool_angle");
  bare.erase("solver");
  const Problem b = parse_problem(bare, "p.json");
  const json w = to_json(b);
  CHECK(w["task"]["workspace"].is_null());
  CHECK(w["task"]["tool_angle"].is_null());
  CHECK_FALSE(w.contains("solver"));
  check_same(b, parse_problem(w, "p.json"));
}

TEST_CASE("problem: load_problem reads a file and names it in messages") {
  TempDir dir;
  const fs::path good = dir.write("good.json", base().dump(1));
  const Problem p = load_problem(good);
  CHECK(p.source == good.string());
  CHECK(p.arms.size() == 2);

  const fs::path bad = dir.write("bad.json", with(base(), "/arms/0/links/1/mass", -1).dump());
  try {
    load_problem(bad);
    FAIL("no InputError");
  } catch (const InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].file == bad.string());
    CHECK(e.diagnostics()[0].pointer == "/arms/0/links/1/mass");
    CHECK(std::string(e.what()) == bad.string() + ": /arms/0/links/1/mass: must be > 0, got -1");
  }
}

TEST_CASE("problem: unreadable files") {
  SUBCASE("missing") {
    try {
      read_json_file("sawopt-no-such-file.json");
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()) ==
            "sawopt-no-such-file.json: cannot open: No such file or directory");
    }
    CHECK_THROWS_AS(load_problem("sawopt-no-such-file.json"), InputError);
  }
  SUBCASE("a directory") {
    TempDir dir;
    try {
      read_json_file(dir.path);
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()) == dir.path.string() + ": is a directory, not a file");
    }
  }
  SUBCASE("larger than the limit") {
    TempDir dir;
    const fs::path file = dir.write("big.json", "[" + std::string(5242880 - 2, ' ') + "]");
    REQUIRE(fs::file_size(file) == 5242880);
    try {
      read_json_file(file);
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()) ==
            file.string() +
                ": file is 5242880 bytes, larger than the 4194304-byte limit for an input file");
    }
    // exactly at the limit is read
    const fs::path edge = dir.write("edge.json", "{}" + std::string(kMaxInputFileBytes - 2, '\n'));
    CHECK(read_json_file(edge) == json::object());
  }
}

TEST_CASE("problem: malformed JSON gives the line and column") {
  CHECK(read_error("") == "invalid JSON at line 1, column 1: empty document");
  CHECK(read_error(" \n ") == "invalid JSON at line 2, column 2: empty document");
  CHECK(read_error("{\"a\": tru}") == "invalid JSON at line 1, column 10: invalid literal");
  CHECK(read_error("{\"a\":\n 1,}") ==
        "invalid JSON at line 2, column 4: unexpected '}'; expected string literal");
  CHECK(read_error("{\"a\" 1}") ==
        "invalid JSON at line 1, column 6: unexpected number literal; expected ':'");
  CHECK(read_error("[1, 2") ==
        "invalid JSON at line 1, column 6: unexpected end of input; expected ']'");
  CHECK(read_error("{}\n{}") ==
        "invalid JSON at line 2, column 1: unexpected '{'; expected end of input");
  CHECK(read_error("// c\n{}") == "invalid JSON at line 1, column 1: invalid literal");
  // nlohmann would stop at a NUL byte and accept what precedes it
  CHECK(read_error(std::string("{}\0garbage", 10)) == "invalid JSON at line 1, column 3: NUL byte");
  CHECK(read_error(std::string("[1,\n\0]", 6)) == "invalid JSON at line 2, column 1: NUL byte");
  // columns count characters, not bytes
  CHECK(read_error("[\"\xc3\xa9\xc3\xa9\", x]") ==
        "invalid JSON at line 1, column 8: invalid literal");
  CHECK(read_error("\"ab\ncd\"") ==
        "invalid JSON at line 1, column 4: invalid string: control character U+000A (LF) must be "
        "escaped to \\u000A or \\n");
  CHECK(read_error("[" + std::string(300, '[')) ==
        "invalid JSON at line 1, column 101: nested deeper than 100 levels");
  CHECK(read_error(std::string(2000000, '[')) ==
        "invalid JSON at line 1, column 101: nested deeper than 100 levels");
}

TEST_CASE("problem: a number beyond double range and duplicate keys are refused where they are") {
  std::string text = base().dump(2);
  const std::string speed = "\"speed\": 0.6";
  const auto at = text.find(speed);
  REQUIRE(at != std::string::npos);
  CHECK(read_error(text.substr(0, at) + "\"speed\": 1e400" + text.substr(at + speed.size())) ==
        "/task/speed: must be finite, got 1e400");
  CHECK(read_error(R"({"a": [0, -1e400]})") == "/a/1: must be finite, got -1e400");
  CHECK(read_error("1e400") == "must be finite, got 1e400");

  TempDir dir;
  const fs::path file =
      dir.write("dup.json", R"({"tool": {"mass": 1, "mass": 2, "a/b": 0, "a/b": 1}})");
  try {
    read_json_file(file);
    FAIL("no InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == file.string() + ": /tool/mass: duplicate key\n" + file.string() +
                                       ": /tool/a~1b: duplicate key");
  }
}

TEST_CASE("problem: wrong types") {
  CHECK(report(json::array({1, 2})) == "p.json: must be an object, got [1, 2]");
  CHECK(report(with(base(), "/arms/0/links/1/mass", "abc")) ==
        "p.json: /arms/0/links/1/mass: must be a number, got \"abc\"");
  CHECK(report(with(base(), "/arms/0/links/1/mass", true)) ==
        "p.json: /arms/0/links/1/mass: must be a number, got true");
  CHECK(report(with(base(), "/arms/0/links/1/mass", nullptr)) ==
        "p.json: /arms/0/links/1/mass: must be a number, got null");
  CHECK(report(with(base(), "/name", 5)) == "p.json: /name: must be a string, got 5");
  CHECK(report(with(base(), "/name", "")) == "p.json: /name: must not be empty");
  CHECK(report(with(base(), "/description", {{"a", 1}})) ==
        "p.json: /description: must be a string, got {\"a\": 1}");
  CHECK(report(with(base(), "/arms", json::object())) == "p.json: /arms: must be an array, got {}");
  CHECK(report(with(base(), "/arms", json::array())) == "p.json: /arms: must not be empty");
  CHECK(report(with(base(), "/arms/1", "left")) ==
        "p.json: /arms/1: must be an object, got \"left\"");
  CHECK(report(with(base(), "/arms/0/base", {0, 0})) ==
        "p.json: /arms/0/base: must be an object, got [0, 0]");
  CHECK(report(with(base(), "/arms/0/base/position", {1.5})) ==
        "p.json: /arms/0/base/position: must be an array of 2 numbers, got [1.5]");
  CHECK(report(with(base(), "/arms/0/base/position", {1, 2, 3})) ==
        "p.json: /arms/0/base/position: must be an array of 2 numbers, got [1, 2, 3]");
  CHECK(report(with(base(), "/arms/0/grasp/point", {1, "2"})) ==
        "p.json: /arms/0/grasp/point: must be an array of 2 numbers, got [1, \"2\"]");
  CHECK(report(with(base(), "/arms/0/grasp/angle", "0")) ==
        "p.json: /arms/0/grasp/angle: must be a number, got \"0\"");
  CHECK(report(with(base(), "/arms/0/links/0/com", "x")) ==
        "p.json: /arms/0/links/0/com: must be a number or an array of 2 numbers, got \"x\"");
  CHECK(report(with(base(), "/arms/0/links/0/com", {0.1})) ==
        "p.json: /arms/0/links/0/com: must be an array of 2 numbers, got [0.1]");
  CHECK(report(with(base(), "/arms/0/links/0/name", 3)) ==
        "p.json: /arms/0/links/0/name: must be a string, got 3");
  CHECK(report(with(base(), "/tool", 3)) == "p.json: /tool: must be an object, got 3");
  CHECK(report(with(base(), "/tool/com", 0.25)) ==
        "p.json: /tool/com: must be an array of 2 numbers, got 0.25");
  CHECK(report(with(base(), "/task/chip", 5)) ==
        "p.json: /task/chip: must be null or an object, got 5");
  CHECK(report(with(base(), "/task/workspace", {1, 2})) ==
        "p.json: /task/workspace: must be null or an object, got [1, 2]");
  CHECK(report(with(base(), "/task/tool_angle", 0.5)) ==
        "p.json: /task/tool_angle: must be null or an array of 2 numbers, got 0.5");
  CHECK(report(with(base(), "/solver", "fast")) ==
        "p.json: /solver: must be an object, got \"fast\"");
  // a long value is cut short
  CHECK(report(with(base(), "/arms/0/links/1/mass", std::string(100, 'a'))) ==
        "p.json: /arms/0/links/1/mass: must be a number, got \"" + std::string(39, 'a') + "...");
  CHECK(report(with(base(), "/tool/mass",
                    json::array({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14}))) ==
        "p.json: /tool/mass: must be a number, got [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, ...");
}

TEST_CASE("problem: no cascades from a value of the wrong kind") {
  CHECK(report(with(base(), "/arms/0/links", 5)) ==
        "p.json: /arms/0/links: must be an array, got 5");
  CHECK(report(with(base(), "/arms/0/joints", "x")) ==
        "p.json: /arms/0/joints: must be an array, got \"x\"");
  CHECK(report(with(base(), "/arms/0/links", json::array())) ==
        "p.json: /arms/0/links: must not be empty");
  CHECK(report(with(base(), "/arms/0/links/1", 7)) ==
        "p.json: /arms/0/links/1: must be an object, got 7");
  CHECK(report(with(base(), "/task", nullptr)) == "p.json: /task: must be an object, got null");
}

TEST_CASE("problem: missing required keys") {
  CHECK(report(without(base(), "/arms/0/links/1/mass")) ==
        "p.json: /arms/0/links/1: missing required key \"mass\"");
  CHECK(report(without(base(), "/format")) == "p.json: missing required key \"format\"");
  CHECK(report(without(base(), "/version")) == "p.json: missing required key \"version\"");
  CHECK(report(without(base(), "/name")) == "p.json: missing required key \"name\"");
  CHECK(report(without(base(), "/arms")) == "p.json: missing required key \"arms\"");
  CHECK(report(without(base(), "/tool")) == "p.json: missing required key \"tool\"");
  CHECK(report(without(base(), "/task")) == "p.json: missing required key \"task\"");
  CHECK(report(without(base(), "/arms/1/name")) ==
        "p.json: /arms/1: missing required key \"name\"");
  CHECK(report(without(base(), "/arms/0/base/position")) ==
        "p.json: /arms/0/base: missing required key \"position\"");
  CHECK(report(without(base(), "/arms/0/joints/2/limits")) ==
        "p.json: /arms/0/joints/2: missing required key \"limits\"");
  CHECK(report(without(base(), "/arms/0/grasp")) ==
        "p.json: /arms/0: missing required key \"grasp\"");
  CHECK(report(without(base(), "/arms/0/grasp/point")) ==
        "p.json: /arms/0/grasp: missing required key \"point\"");
  CHECK(report(without(base(), "/tool/blade/to")) ==
        "p.json: /tool/blade: missing required key \"to\"");
  CHECK(report(without(base(), "/tool/com")) == "p.json: /tool: missing required key \"com\"");
  CHECK(report(without(base(), "/task/direction")) ==
        "p.json: /task: missing required key \"direction\"");
  CHECK(report(without(base(), "/task/speed")) == "p.json: /task: missing required key \"speed\"");
  CHECK(report(with(base(), "/task/chip", {{"inertia", 1}})) ==
        "p.json: /task/chip: missing required key \"lever\"");
  CHECK(report(without(base(), "/task/workspace/y")) ==
        "p.json: /task/workspace: missing required key \"y\"");
}

TEST_CASE("problem: unknown keys, with their pointers escaped") {
  CHECK(report(with(without(base(), "/task/speed"), "/task/speeed", 0.6)) ==
        "p.json: /task: missing required key \"speed\"\np.json: /task/speeed: unknown key");
  CHECK(report(with(base(), "/comment", "x")) == "p.json: /comment: unknown key");
  CHECK(report(with(base(), "/arms/1/links/0/colour", "red")) ==
        "p.json: /arms/1/links/0/colour: unknown key");
  CHECK(report(with(base(), "/arms/0/base/angel", 0)) == "p.json: /arms/0/base/angel: unknown key");
  CHECK(report(with(base(), "/tool/blade/middle", {0, 0})) ==
        "p.json: /tool/blade/middle: unknown key");
  CHECK(report(with(base(), "/solver/seeds", 1)) == "p.json: /solver/seeds: unknown key");
  json doc = base();
  doc["task"]["a/b"] = 1;
  doc["task"]["t~x"] = 1;
  doc["task"]["line\nbreak"] = 1;
  CHECK(report(doc) ==
        "p.json: /task/a~1b: unknown key\n"
        "p.json: /task/line\\u000abreak: unknown key\n"
        "p.json: /task/t~0x: unknown key");
  const auto d = validate_problem(doc, "p.json");
  CHECK(d[1].pointer == "/task/line\nbreak");  // the pointer itself stays RFC 6901
}

TEST_CASE("problem: non-finite and huge numbers") {
  CHECK(report(with(base(), "/arms/0/links/0/mass", kInf)) ==
        "p.json: /arms/0/links/0/mass: must be finite, got inf");
  CHECK(report(with(base(), "/arms/1/base/position/0", -kInf)) ==
        "p.json: /arms/1/base/position/0: must be finite, got -inf");
  CHECK(report(with(base(), "/task/speed", std::nan(""))) ==
        "p.json: /task/speed: must be finite, got nan");
  CHECK(report(with(base(), "/task/speed", 1e308)) ==
        "p.json: /task/speed: must be at most 1e6 in magnitude, got 1e308");
  CHECK(report(with(base(), "/arms/0/joints/0/limits/0", -2e6)) ==
        "p.json: /arms/0/joints/0/limits/0: must be at most 1e6 in magnitude, got -2000000.0");
  CHECK(report(with(base(), "/tool/inertia", 1000001)) ==
        "p.json: /tool/inertia: must be at most 1e6 in magnitude, got 1000001");
  CHECK(report(with(base(), "/tool/blade/to/1", 1.5e-300)) == "");
  CHECK(report(with(base(), "/tool/inertia", 1e6)) == "");
  CHECK(report(with(base(), "/tool/inertia", 1.5e7)) ==
        "p.json: /tool/inertia: must be at most 1e6 in magnitude, got 15000000.0");
  CHECK(report(with(base(), "/tool/inertia", -2.5e-300)) ==
        "p.json: /tool/inertia: must be > 0, got -2.5e-300");
}

TEST_CASE("problem: quantities that must be positive") {
  CHECK(report(with(base(), "/arms/0/links/1/mass", -1)) ==
        "p.json: /arms/0/links/1/mass: must be > 0, got -1");
  CHECK(report(with(base(), "/arms/0/links/0/inertia", 0)) ==
        "p.json: /arms/0/links/0/inertia: must be > 0, got 0");
  CHECK(report(with(base(), "/arms/1/links/1/length", -0.5)) ==
        "p.json: /arms/1/links/1/length: must be > 0, got -0.5");
  CHECK(report(with(base(), "/tool/mass", 0.0)) == "p.json: /tool/mass: must be > 0, got 0.0");
  CHECK(report(with(base(), "/tool/inertia", -0.0)) ==
        "p.json: /tool/inertia: must be > 0, got -0.0");
  CHECK(report(with(base(), "/task/speed", 0)) == "p.json: /task/speed: must be > 0, got 0");
  CHECK(report(with(base(), "/task/speed", -0.6)) == "p.json: /task/speed: must be > 0, got -0.6");
  CHECK(report(with(base(), "/task/chip", {{"inertia", -1}, {"lever", {0, 0.1}}})) ==
        "p.json: /task/chip/inertia: must be > 0, got -1");
  CHECK(report(with(base(), "/task/chip", {{"inertia", 0}, {"lever", {0, 0.1}}})) ==
        "p.json: /task/chip/inertia: must be > 0, got 0");
  CHECK(report(with(base(), "/solver/time_limit", 0)) ==
        "p.json: /solver/time_limit: must be > 0, got 0");
}

TEST_CASE("problem: intervals, direction, blade and restitution") {
  CHECK(report(with(base(), "/arms/0/joints/1/limits", {2.6, 0.05})) ==
        "p.json: /arms/0/joints/1/limits: lower limit must be <= upper limit, got [2.6, 0.05]");
  CHECK(report(with(base(), "/arms/0/joints/1/limits", {0.5, 0.5})) == "");
  CHECK(report(with(base(), "/arms/0/joints/1/limits", 1)) ==
        "p.json: /arms/0/joints/1/limits: must be an array of 2 numbers, got 1");
  CHECK(report(with(base(), "/task/workspace/x", {0.65, 0.35})) ==
        "p.json: /task/workspace/x: lower bound must be <= upper bound, got [0.65, 0.35]");
  CHECK(report(with(base(), "/task/workspace/y", {1, -1})) ==
        "p.json: /task/workspace/y: lower bound must be <= upper bound, got [1, -1]");
  CHECK(report(with(base(), "/task/tool_angle", {0.5, -0.5})) ==
        "p.json: /task/tool_angle: lower bound must be <= upper bound, got [0.5, -0.5]");
  CHECK(report(with(base(), "/task/direction", {0, 0})) ==
        "p.json: /task/direction: must not be the zero vector");
  CHECK(report(with(base(), "/task/direction", {1e-13, 0.0})) ==
        "p.json: /task/direction: must not be the zero vector");
  CHECK(report(with(base(), "/task/direction", {1e-9, 0.0})) == "");
  CHECK(report(with(base(), "/tool/blade/to", {0.0, 0.0})) ==
        "p.json: /tool/blade: degenerate blade: from and to are the same point");
  CHECK(report(with(base(), "/tool/blade/to", {1e-10, 0.0})) ==
        "p.json: /tool/blade: degenerate blade: from and to are the same point");
  CHECK(report(with(base(), "/task/restitution", 1.5)) ==
        "p.json: /task/restitution: must be in [0, 1], got 1.5");
  CHECK(report(with(base(), "/task/restitution", -0.1)) ==
        "p.json: /task/restitution: must be in [0, 1], got -0.1");
  CHECK(report(with(base(), "/task/restitution", 1)) == "");
}

TEST_CASE("problem: arm structure and names") {
  CHECK(report(with(base(), "/arms/1/name", "right")) ==
        "p.json: /arms/1/name: duplicate arm name \"right\" (also /arms/0/name)");
  CHECK(report(without(base(), "/arms/0/joints/2")) ==
        "p.json: /arms/0/joints: must have 3 entries (one per link plus the wrist), got 2");
  CHECK(report(without(base(), "/arms/1/links/1")) ==
        "p.json: /arms/1/joints: must have 2 entries (one per link plus the wrist), got 3");
  CHECK(report(with(base(), "/arms/0/joints/2/name", "elbow")) ==
        "p.json: /arms/0/joints/2/name: duplicate joint name \"elbow\" in arm \"right\"");
  // an unnamed joint is called by its index; a named one may not take that name
  CHECK(report(with(without(base(), "/arms/1/joints/0/name"), "/arms/1/joints/2/name", "0")) ==
        "p.json: /arms/1/joints/2/name: duplicate joint name \"0\" in arm \"left\"");
  // the same joint names in different arms are fine
  CHECK(report(with(base(), "/arms/1/joints/0/name", "shoulder")) == "");
}

TEST_CASE("problem: format, version and solver settings") {
  CHECK(report(with(base(), "/format", "sawopt.posture")) ==
        "p.json: /format: must be \"sawopt.problem\", got \"sawopt.posture\"");
  // a planar document that says version 2 is told so; a spatial one is pointed to its reader
  CHECK(report(with(base(), "/version", 2)) ==
        "p.json: /version: must be the integer 1, got 2: the arms are written as a version 1 "
        "(planar) problem's (/arms/0/base/position)");
  CHECK(report(with(base(), "/version", 3)) == "p.json: /version: must be the integer 1, got 3");
  CHECK(report(with(base(), "/version", "1")) ==
        "p.json: /version: must be the integer 1, got \"1\"");
  CHECK(report(with(base(), "/version", 1.0)) ==
        "p.json: /version: must be the integer 1, got 1.0");
  // another kind of document is not checked further against the problem rules
  CHECK(report(with(with(base(), "/version", 2), "/task/speed", -1)) ==
        "p.json: /version: must be the integer 1, got 2: the arms are written as a version 1 "
        "(planar) problem's (/arms/0/base/position)");

  CHECK(report(with(base(), "/solver/seed", -1)) == "p.json: /solver/seed: must be >= 0, got -1");
  CHECK(report(with(base(), "/solver/seed", 1.5)) ==
        "p.json: /solver/seed: must be an integer, got 1.5");
  CHECK(report(with(base(), "/solver/points", 2.5)) ==
        "p.json: /solver/points: must be an integer, got 2.5");
  CHECK(report(with(base(), "/solver/points", 1)) == "p.json: /solver/points: must be >= 2, got 1");
  CHECK(report(with(base(), "/solver/points", true)) ==
        "p.json: /solver/points: must be an integer, got true");
  CHECK(report(with(base(), "/solver/points", 2000000)) ==
        "p.json: /solver/points: must be at most 1e6 in magnitude, got 2000000");
  CHECK(report(with(base(), "/solver/grid", {0, 3})) ==
        "p.json: /solver/grid/0: must be >= 1, got 0");
  CHECK(report(with(base(), "/solver/grid", {2})) ==
        "p.json: /solver/grid: must be an array of 2 integers, got [2]");
  CHECK(report(with(base(), "/solver/grid", {2, 3.5})) ==
        "p.json: /solver/grid/1: must be an integer, got 3.5");
  CHECK(report(with(base(), "/solver/time_limit", "1s")) ==
        "p.json: /solver/time_limit: must be a number, got \"1s\"");
}

TEST_CASE("problem: every problem of a document is reported at once, in document order") {
  json doc = base();
  doc["name"] = "";
  doc["arms"][0]["links"][1]["mass"] = -1;
  doc["arms"][0]["joints"][1]["limits"] = {2.6, 0.05};
  doc["arms"][1]["name"] = "right";
  doc["arms"][1]["joints"].erase(2);
  doc["tool"]["blade"]["to"] = {0, 0};
  doc["task"].erase("speed");
  doc["task"]["speeed"] = 0.6;
  doc["task"]["restitution"] = 2;
  doc["solver"]["points"] = 1;
  const std::string expected =
      "p.json: /name: must not be empty\n"
      "p.json: /arms/0/links/1/mass: must be > 0, got -1\n"
      "p.json: /arms/0/joints/1/limits: lower limit must be <= upper limit, got [2.6, 0.05]\n"
      "p.json: /arms/1/name: duplicate arm name \"right\" (also /arms/0/name)\n"
      "p.json: /arms/1/joints: must have 3 entries (one per link plus the wrist), got 2\n"
      "p.json: /tool/blade: degenerate blade: from and to are the same point\n"
      "p.json: /task: missing required key \"speed\"\n"
      "p.json: /task/restitution: must be in [0, 1], got 2\n"
      "p.json: /task/speeed: unknown key\n"
      "p.json: /solver/points: must be >= 2, got 1";
  CHECK(report(doc) == expected);
  try {
    parse_problem(doc, "p.json");
    FAIL("no InputError");
  } catch (const InputError& e) {
    CHECK(e.diagnostics().size() == 10);
    CHECK(std::string(e.what()) == expected);
  }
}

TEST_CASE("problem: Diagnostic::line and InputError") {
  CHECK(Diagnostic{"a.json", "/x/0", "bad"}.line() == "a.json: /x/0: bad");
  CHECK(Diagnostic{"a.json", "", "bad"}.line() == "a.json: bad");
  const InputError e("f.json", "/p", "m");
  CHECK(std::string(e.what()) == "f.json: /p: m");
  REQUIRE(e.diagnostics().size() == 1);
  CHECK(e.diagnostics()[0].pointer == "/p");
  const InputError two({{"f.json", "/a", "one"}, {"f.json", "", "two"}});
  CHECK(std::string(two.what()) == "f.json: /a: one\nf.json: two");
}

// ---- one validation for a problem built in code and a problem read from a file ----------

namespace {

/// `diagnostics` as lines without their file name ("/pointer: message").
std::vector<std::string> lines_without_file(const std::vector<Diagnostic>& diagnostics) {
  std::vector<std::string> out;
  for (const Diagnostic& d : diagnostics) {
    Diagnostic unnamed = d;
    unnamed.file.clear();
    out.push_back(unnamed.line());
  }
  return out;
}

/// The message of Model(problem), or "(no error)".
std::string model_error(Problem problem) {
  try {
    const Model model(std::move(problem));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("problem: Model refuses a problem built in code, with the loader's message") {
  Problem p = parse_problem(base(), "p.json");
  p.source.clear();
  CHECK(validate_problem(p).empty());
  CHECK(model_error(p) == "(no error)");

  p.arms[0].links[1].mass = -1;
  CHECK(model_error(p) == "<memory>: /arms/0/links/1/mass: must be > 0, got -1");
  p.source = "built.json";
  CHECK(model_error(p) == "built.json: /arms/0/links/1/mass: must be > 0, got -1");

  // Every diagnostic at once, in document order.
  p.source.clear();
  p.tool.blade.p_T_to = p.tool.blade.p_T_from;
  p.arms[1].joints[2].name = "elbow";
  p.task.restitution = 1.5;
  p.solver.points = 1;
  CHECK(model_error(p) ==
        "<memory>: /arms/0/links/1/mass: must be > 0, got -1\n"
        "<memory>: /arms/1/joints/2/name: duplicate joint name \"elbow\" in arm \"left\"\n"
        "<memory>: /tool/blade: degenerate blade: from and to are the same point\n"
        "<memory>: /task/restitution: must be in [0, 1], got 1.5\n"
        "<memory>: /solver/points: must be >= 2, got 1");

  // The cutting direction is normalised by Model, as by the loader.
  Problem q = parse_problem(base(), "p.json");
  q.task.n_W = {3, 4};
  const Model model(q);
  CHECK(model.problem().task.n_W.x() == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(model.problem().task.n_W.y() == doctest::Approx(0.8).epsilon(1e-15));
}

TEST_CASE("problem: a problem in code and the same problem written to JSON get the same lines") {
  using Mutation = std::pair<const char*, std::function<void(Problem&)>>;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Mutation> mutations = {
      {"negative link mass", [](Problem& p) { p.arms[0].links[1].mass = -1; }},
      {"fractional negative length", [](Problem& p) { p.arms[1].links[0].length = -0.37; }},
      {"zero inertia", [](Problem& p) { p.arms[0].links[0].inertia = 0; }},
      {"negative zero tool inertia", [](Problem& p) { p.tool.inertia = -0.0; }},
      {"nan tool mass", [nan](Problem& p) { p.tool.mass = nan; }},
      {"infinite base x", [](Problem& p) { p.arms[1].p_WB.x() = kInf; }},
      {"huge base angle", [](Problem& p) { p.arms[0].base_angle = 2e6; }},
      {"huge tiny-fraction length", [](Problem& p) { p.arms[0].links[0].length = 1.5e7; }},
      {"off-axis com with nan y", [nan](Problem& p) { p.arms[0].links[0].p_Lcom.y() = nan; }},
      {"on-axis com huge", [](Problem& p) { p.arms[0].links[1].p_Lcom.x() = -3e6; }},
      {"reversed joint limits", [](Problem& p) { p.arms[0].joints[1].limits = {2.6, 0.05}; }},
      {"infinite joint limit", [](Problem& p) { p.arms[1].joints[0].limits.hi = kInf; }},
      {"empty problem name", [](Problem& p) { p.name.clear(); }},
      {"no arms", [](Problem& p) { p.arms.clear(); }},
      {"arm without links", [](Problem& p) { p.arms[1].links.clear(); }},
      {"one joint too few", [](Problem& p) { p.arms[0].joints.pop_back(); }},
      {"one joint too many", [](Problem& p) { p.arms[1].joints.push_back({"extra", {-1, 1}}); }},
      {"duplicate arm name", [](Problem& p) { p.arms[1].name = "right"; }},
      {"empty arm name", [](Problem& p) { p.arms[0].name.clear(); }},
      {"duplicate joint name", [](Problem& p) { p.arms[0].joints[2].name = "shoulder"; }},
      {"duplicate joint name, quoted", [](Problem& p) {
         p.arms[1].name = "le\"ft";
         p.arms[1].joints[0].name = "elbow";
       }},
      {"empty joint name", [](Problem& p) { p.arms[1].joints[1].name.clear(); }},
      {"empty link name", [](Problem& p) { p.arms[1].links[1].name.clear(); }},
      {"empty tool name", [](Problem& p) { p.tool.name.clear(); }},
      {"degenerate blade", [](Problem& p) { p.tool.blade.p_T_to = p.tool.blade.p_T_from; }},
      {"zero direction", [](Problem& p) { p.task.n_W = {0, 0}; }},
      {"zero speed", [](Problem& p) { p.task.speed = 0; }},
      {"restitution above 1", [](Problem& p) { p.task.restitution = 1.25; }},
      {"negative restitution", [](Problem& p) { p.task.restitution = -1e-7; }},
      {"negative chip inertia", [](Problem& p) { p.task.chip = ChipSpec{-0.5, {0.1, 0}}; }},
      {"chip lever nan", [nan](Problem& p) { p.task.chip = ChipSpec{0.5, {nan, 0}}; }},
      {"reversed workspace x", [](Problem& p) { p.task.workspace.x = {0.65, 0.35}; }},
      {"half-bounded workspace", [](Problem& p) { p.task.workspace.y = Interval{}; }},
      {"reversed tool angle", [](Problem& p) { p.task.tool_angle = {0.5, -0.5}; }},
      {"half-bounded tool angle", [](Problem& p) { p.task.tool_angle.lo = -kInf; }},
      {"one point", [](Problem& p) { p.solver.points = 1; }},
      {"negative points", [](Problem& p) { p.solver.points = -4; }},
      {"huge points", [](Problem& p) { p.solver.points = 2000000; }},
      {"zero grid", [](Problem& p) { p.solver.grid = std::pair<int, int>(0, 5); }},
      {"zero time limit", [](Problem& p) { p.solver.time_limit = 0.0; }},
      {"negative effective-mass bound", [](Problem& p) { p.solver.max_effective_mass = -3.5; }},
      {"many at once", [](Problem& p) {
         p.solver.grid = std::pair<int, int>(4, -1);
         p.task.speed = -2;
         p.tool.blade.p_T_to = p.tool.blade.p_T_from;
         p.arms[1].links[1].inertia = -1e-3;
         p.arms[0].joints[0].limits = {1, 0};
         p.name.clear();
       }},
  };
  for (const auto& [what_ref, mutate] : mutations) {
    const auto& what = what_ref;  // clang 14 cannot capture a structured binding
    CAPTURE(what);
    Problem p = parse_problem(base(), "");
    p.source.clear();
    mutate(p);
    const std::vector<Diagnostic> in_memory = validate_problem(p);
    REQUIRE_FALSE(in_memory.empty());  // every mutation breaks a rule
    for (const Diagnostic& d : in_memory) CHECK(d.file == "<memory>");
    const std::vector<Diagnostic> from_file = validate_problem(to_json(p), "p.json");
    for (const Diagnostic& d : from_file) CHECK(d.file == "p.json");
    CHECK(lines_without_file(in_memory) == lines_without_file(from_file));
    CHECK(model_error(p) == InputError(in_memory).what());
  }
}

TEST_CASE("problem: the semantic rules are not checked under a value of the wrong shape") {
  // A link that is not an object gives no "must be > 0" for its missing fields, and the
  // joint count still holds (the link is counted).
  CHECK(report(with(base(), "/arms/0/links/1", 5)) ==
        "p.json: /arms/0/links/1: must be an object, got 5");
  // Missing fields are reported once, at their object.
  CHECK(report(without(base(), "/tool/blade/to")) ==
        "p.json: /tool/blade: missing required key \"to\"");
  CHECK(report(without(base(), "/arms/1/links")) ==
        "p.json: /arms/1: missing required key \"links\"");
  // A wrong element of a vector: no "zero vector" for the direction.
  CHECK(report(with(base(), "/task/direction/0", kInf)) ==
        "p.json: /task/direction/0: must be finite, got inf");
  // A bad arm name: joint messages name the arm by its index.
  json doc = with(base(), "/arms/1/name", 7);
  doc["arms"][1]["joints"][1]["name"] = "shoulder";
  CHECK(report(doc) ==
        "p.json: /arms/1/name: must be a string, got 7\n"
        "p.json: /arms/1/joints/1/name: duplicate joint name \"shoulder\" in arm 1");
  // A joint left unnamed takes its index, and a clash is reported at the joint.
  json unnamed = base();
  unnamed["arms"][0]["joints"][0]["name"] = "1";
  unnamed["arms"][0]["joints"][1].erase("name");
  CHECK(report(unnamed) ==
        "p.json: /arms/0/joints/1: duplicate joint name \"1\" in arm \"right\"");
  // A zero direction that is not exactly zero is judged before it is normalised.
  CHECK(report(with(base(), "/task/direction", {1e-13, 0})) ==
        "p.json: /task/direction: must not be the zero vector");
}

TEST_CASE("problem: a value in a message reads the same in code and through to_json") {
  // Seeded negative masses over the whole accepted range of magnitudes, and a few with a
  // short decimal form: validate_problem words the double, the reader shows the JSON text.
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> exponent(-12, 6);
  std::vector<double> values = {-1, -0.1, -0.25, -1e-5, -1.5e-7, -123456.75, -999999.9};
  for (int i = 0; i < 300; ++i) values.push_back(-std::pow(10.0, exponent(rng)));
  for (const double mass : values) {
    CAPTURE(mass);
    Problem p = parse_problem(base(), "");
    p.source.clear();
    p.arms[0].links[1].mass = mass;
    const std::vector<Diagnostic> in_memory = validate_problem(p);
    REQUIRE(in_memory.size() == 1);
    const std::vector<Diagnostic> from_file = validate_problem(to_json(p), "p.json");
    REQUIRE(from_file.size() == 1);
    CHECK(in_memory[0].message == from_file[0].message);
    // and the text reads back as the same double
    const std::string shown = in_memory[0].message.substr(in_memory[0].message.rfind(' ') + 1);
    CHECK(std::stod(shown) == mass);
  }
}
