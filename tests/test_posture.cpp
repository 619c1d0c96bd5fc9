// Reading and writing postures (include/sawopt/posture.hpp), messages word for word.

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "sawopt/error.hpp"
#include "sawopt/posture.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace sawopt;

namespace {

// Two arms, "right" with 3 joints and "left" with 2; only names and joint counts matter.
Problem two_arms() {
  Problem p;
  p.name = "posture-test";
  ArmSpec right;
  right.name = "right";
  right.links.resize(2);
  right.joints.resize(3);
  ArmSpec left;
  left.name = "left";
  left.links.resize(1);
  left.joints.resize(2);
  p.arms = {right, left};
  return p;
}

json base() {
  return json::parse(
      R"({"joints": {"right": [0.3, 1.2, -0.4], "left": [2.9, -1.1]}, "blade": 0.4})");
}

/// Every diagnostic line parse_posture gives for `doc`, joined by '\n' ("" when valid).
std::string report(const json& doc) {
  try {
    parse_posture(doc, two_arms(), "q.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json with(json doc, const std::string& pointer, const json& value) {
  doc[json::json_pointer(pointer)] = value;
  return doc;
}

}  // namespace

TEST_CASE("posture: q is flat, in problem arm order then joint order") {
  const Posture p = parse_posture(base(), two_arms(), "q.json");
  REQUIRE(p.q.size() == 5);
  // "left" sorts first in the document; the problem's order decides
  CHECK(p.q[0] == 0.3);
  CHECK(p.q[1] == 1.2);
  CHECK(p.q[2] == -0.4);
  CHECK(p.q[3] == 2.9);
  CHECK(p.q[4] == -1.1);
  CHECK(p.blade == 0.4);

  json tagged = base();
  tagged["format"] = "sawopt.posture";
  tagged["version"] = 1;
  CHECK(report(tagged) == "");
  CHECK(report(with(base(), "/blade", 0)) == "");
  CHECK(report(with(base(), "/blade", 1)) == "");
  CHECK(report(with(base(), "/joints/left/0", -1e6)) == "");
}

TEST_CASE("posture: to_json round-trips exactly, also as text") {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> angle(-3.2, 3.2), fraction(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Posture p;
    p.q.resize(5);
    for (int i = 0; i < 5; ++i) p.q[i] = angle(rng);
    p.blade = fraction(rng);
    const json written = to_json(p, two_arms());
    CHECK(written["joints"]["left"].size() == 2);
    for (const json& doc : {written, json::parse(written.dump())}) {
      const Posture back = parse_posture(doc, two_arms(), "q.json");
      CHECK(back.q == p.q);  // bit for bit
      CHECK(back.blade == p.blade);
    }
  }
  const json w = to_json(parse_posture(base(), two_arms(), "q.json"), two_arms());
  CHECK(w == base());
}

TEST_CASE("posture: bad postures, word for word") {
  CHECK(report(json::array()) == "q.json: must be an object, got []");
  CHECK(report(with(base(), "/joints", json::object({{"right", {0.3, 1.2, -0.4}}}))) ==
        "q.json: /joints: missing arm \"left\"");
  CHECK(report(with(base(), "/joints/leftt", {1, 2})) ==
        "q.json: /joints/leftt: no arm of that name in the problem");
  CHECK(report(with(base(), "/joints/a~0b", {1, 2})) ==
        "q.json: /joints/a~0b: no arm of that name in the problem");
  CHECK(report(with(base(), "/joints/right", {0.3, 1.2})) ==
        "q.json: /joints/right: must have 3 angles, got 2");
  CHECK(report(with(base(), "/joints/right", 0.3)) ==
        "q.json: /joints/right: must be an array of 3 numbers, got 0.3");
  CHECK(report(with(base(), "/joints/right/1", "1.2")) ==
        "q.json: /joints/right/1: must be a number, got \"1.2\"");
  CHECK(report(with(base(), "/joints/right/1", false)) ==
        "q.json: /joints/right/1: must be a number, got false");
  CHECK(report(with(base(), "/joints/left/0", std::numeric_limits<double>::infinity())) ==
        "q.json: /joints/left/0: must be finite, got inf");
  CHECK(report(with(base(), "/joints/left/0", std::nan(""))) ==
        "q.json: /joints/left/0: must be finite, got nan");
  CHECK(report(with(base(), "/joints/left/1", 1e7)) ==
        "q.json: /joints/left/1: must be at most 1e6 in magnitude, got 10000000.0");
  CHECK(report(with(base(), "/joints", {1, 2})) ==
        "q.json: /joints: must be an object, got [1, 2]");
  CHECK(report(with(base(), "/blade", 1.2)) == "q.json: /blade: must be in [0, 1], got 1.2");
  CHECK(report(with(base(), "/blade", -0.1)) == "q.json: /blade: must be in [0, 1], got -0.1");
  CHECK(report(with(base(), "/blade", "0.4")) == "q.json: /blade: must be a number, got \"0.4\"");
  CHECK(report(with(base(), "/blade", -std::numeric_limits<double>::infinity())) ==
        "q.json: /blade: must be finite, got -inf");
  json no_blade = base();
  no_blade.erase("blade");
  CHECK(report(no_blade) == "q.json: missing required key \"blade\"");
  json no_joints = base();
  no_joints.erase("joints");
  CHECK(report(no_joints) == "q.json: missing required key \"joints\"");
  CHECK(report(with(base(), "/blades", 0.4)) == "q.json: /blades: unknown key");
  CHECK(report(with(base(), "/format", "sawopt.problem")) ==
        "q.json: /format: must be \"sawopt.posture\", got \"sawopt.problem\"");
  CHECK(report(with(base(), "/version", 2)) == "q.json: /version: must be the integer 1, got 2");
}

TEST_CASE("posture: every problem at once") {
  json doc = with(base(), "/joints/right", {0.3, 1.2});
  doc["joints"].erase("left");
  doc["joints"]["lefft"] = {1, 2};
  doc["blade"] = 1.5;
  doc["extra"] = true;
  CHECK(report(doc) ==
        "q.json: /joints/right: must have 3 angles, got 2\n"
        "q.json: /joints: missing arm \"left\"\n"
        "q.json: /joints/lefft: no arm of that name in the problem\n"
        "q.json: /blade: must be in [0, 1], got 1.5\n"
        "q.json: /extra: unknown key");
}

TEST_CASE("posture: load_posture reads a file and names it") {
  const fs::path dir = fs::temp_directory_path() / ("sawopt-posture-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path good = dir / "good.json";
  std::ofstream(good) << base().dump();
  const Posture p = load_posture(good, two_arms());
  CHECK(p.q.size() == 5);
  CHECK(p.blade == 0.4);

  const fs::path bad = dir / "bad.json";
  std::ofstream(bad) << with(base(), "/blade", 2).dump();
  try {
    load_posture(bad, two_arms());
    FAIL("no InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == bad.string() + ": /blade: must be in [0, 1], got 2");
  }
  const fs::path broken = dir / "broken.json";
  std::ofstream(broken) << "{\"blade\": 0.4,";
  try {
    load_posture(broken, two_arms());
    FAIL("no InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == broken.string() +
                                       ": invalid JSON at line 1, column 15: unexpected end of "
                                       "input; expected string literal");
  }
  CHECK_THROWS_AS(load_posture(dir / "missing.json", two_arms()), InputError);
  fs::remove_all(dir);
}
