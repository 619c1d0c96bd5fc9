// Tests of spatial_io.hpp: version-2 problem documents written by to_json read back to the
// same SpatialProblem (every field, bit for bit) and evaluate the same; a planar bundled
// problem written in space and read back gives the planar engine's F_imp; every kind of bad
// input is refused with its message word for word (file, JSON path).

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "reference/spatial_random.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_io.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sawopt::SpatialProblem;
namespace ref = sawopt::reference;

const fs::path kSource = SAWOPT_SOURCE_DIR;

void check_same_pose(const sawopt::Pose& a, const sawopt::Pose& b) {
  CHECK(a.xyz == b.xyz);
  CHECK(a.rpy == b.rpy);
}
void check_same_inertia(const sawopt::RotationalInertia& a, const sawopt::RotationalInertia& b) {
  CHECK(a.matrix() == b.matrix());
}

void check_same_problem(const SpatialProblem& a, const SpatialProblem& b) {
  CHECK(a.name == b.name);
  CHECK(a.description == b.description);
  REQUIRE(a.arms.size() == b.arms.size());
  for (std::size_t i = 0; i < a.arms.size(); ++i) {
    CAPTURE(i);
    const auto& x = a.arms[i];
    const auto& y = b.arms[i];
    CHECK(x.name == y.name);
    check_same_pose(x.base, y.base);
    check_same_pose(x.grasp, y.grasp);
    REQUIRE(x.joints.size() == y.joints.size());
    REQUIRE(x.links.size() == y.links.size());
    for (std::size_t k = 0; k < x.joints.size(); ++k) {
      CAPTURE(k);
      CHECK(x.joints[k].name == y.joints[k].name);
      check_same_pose(x.joints[k].origin, y.joints[k].origin);
      CHECK(x.joints[k].axis == y.joints[k].axis);
      CHECK(x.joints[k].limits.lo == y.joints[k].limits.lo);
      CHECK(x.joints[k].limits.hi == y.joints[k].limits.hi);
      CHECK(x.joints[k].max_rate == y.joints[k].max_rate);
      CHECK(x.joints[k].armature == y.joints[k].armature);
      CHECK(x.links[k].name == y.links[k].name);
      CHECK(x.links[k].mass == y.links[k].mass);
      CHECK(x.links[k].p_Lcom == y.links[k].p_Lcom);
      check_same_inertia(x.links[k].inertia, y.links[k].inertia);
    }
  }
  CHECK(a.tool.name == b.tool.name);
  CHECK(a.tool.mass == b.tool.mass);
  CHECK(a.tool.p_Tcom == b.tool.p_Tcom);
  check_same_inertia(a.tool.inertia, b.tool.inertia);
  CHECK(a.tool.p_T_blade_from == b.tool.p_T_blade_from);
  CHECK(a.tool.p_T_blade_to == b.tool.p_T_blade_to);
  CHECK(a.task.n_W == b.task.n_W);
  CHECK(a.task.speed == b.task.speed);
  CHECK(a.task.restitution == b.task.restitution);
  REQUIRE(a.task.chip.has_value() == b.task.chip.has_value());
  if (a.task.chip) {
    CHECK(a.task.chip->inertia == b.task.chip->inertia);
    CHECK(a.task.chip->axis_W == b.task.chip->axis_W);
    CHECK(a.task.chip->r_W == b.task.chip->r_W);
  }
}

// The message of the InputError that parse_spatial_problem throws on `doc` ("" if none).
std::string report(const json& doc, const std::string& source = "p.json") {
  try {
    (void)sawopt::parse_spatial_problem(doc, source);
  } catch (const sawopt::InputError& e) {
    return e.what();
  }
  return "";
}

// A small valid version-2 document, written by hand (not by to_json): one arm of two
// joints holding the tool.
json base_document() {
  return json::parse(R"({
    "format": "sawopt.problem", "version": 2, "name": "two-joint",
    "arms": [{
      "name": "right",
      "base": {"xyz": [0, 0, 0]},
      "joints": [
        {"name": "shoulder", "origin": {"xyz": [0, 0, 0.1], "rpy": [0, 0, 0]},
         "axis": [0, 0, 1], "limits": [-2, 2], "max_rate": 3},
        {"name": "elbow", "origin": {"xyz": [0.3, 0, 0]}, "axis": [0, 1, 0],
         "limits": [-2, 2], "armature": 0.01}],
      "links": [
        {"name": "upper", "mass": 2, "com": [0.15, 0, 0], "inertia": [0.01, 0, 0, 0.02, 0, 0.02]},
        {"name": "fore", "mass": 1, "com": [0.12, 0, 0], "inertia": [0.005, 0, 0, 0.01, 0, 0.01]}],
      "grasp": {"xyz": [-0.25, 0, 0], "rpy": [0, 0, 0]}}],
    "tool": {"name": "saw", "mass": 1.7, "com": [0.25, 0, 0],
             "inertia": [0.001, 0, 0, 0.035, 0, 0.035],
             "blade": {"from": [0, 0, 0], "to": [0.5, 0, 0]}},
    "task": {"direction": [1, 0, 0], "speed": 0.6, "restitution": 0.2,
             "chip": {"inertia": 0.01, "axis": [0, 0, 1], "lever": [0, 0.05, 0]}}
  })");
}

json with(json doc, const std::string& pointer, const json& value) {
  doc[json::json_pointer(pointer)] = value;
  return doc;
}
json without(json doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  doc[p.parent_pointer()].erase(p.back());
  return doc;
}

}  // namespace

TEST_CASE("spatial_io: a hand-written document reads as written") {
  const SpatialProblem p = sawopt::parse_spatial_problem(base_document(), "p.json");
  CHECK(p.source == "p.json");
  REQUIRE(p.arms.size() == 1);
  REQUIRE(p.arms[0].joints.size() == 2);
  CHECK(p.arms[0].joints[0].origin.xyz == Eigen::Vector3d(0, 0, 0.1));
  CHECK(p.arms[0].joints[1].axis == Eigen::Vector3d(0, 1, 0));
  CHECK(p.arms[0].joints[0].max_rate == 3.0);
  CHECK(!p.arms[0].joints[1].max_rate.has_value());
  CHECK(p.arms[0].joints[1].armature == 0.01);
  CHECK(p.arms[0].links[1].inertia.iyy == 0.01);
  CHECK(p.arms[0].grasp.xyz == Eigen::Vector3d(-0.25, 0, 0));
  CHECK(p.tool.inertia.iyy == 0.035);
  REQUIRE(p.task.chip.has_value());
  CHECK(p.task.chip->r_W == Eigen::Vector3d(0, 0.05, 0));
  // defaults: names by index, rpy zero, no chip
  json doc = without(without(base_document(), "/arms/0/joints/1/name"), "/task/chip");
  doc = without(doc, "/arms/0/links/0/name");
  const SpatialProblem d = sawopt::parse_spatial_problem(doc, "p.json");
  CHECK(d.arms[0].joints[1].name == "1");
  CHECK(d.arms[0].links[0].name == "0");
  CHECK(d.arms[0].base.rpy == Eigen::Vector3d::Zero());
  CHECK(!d.task.chip.has_value());
  // no limits: a continuous joint, written back without them
  const SpatialProblem c =
      sawopt::parse_spatial_problem(without(base_document(), "/arms/0/joints/0/limits"), "p.json");
  CHECK(!c.arms[0].joints[0].limits.bounded());
  CHECK(c.arms[0].joints[1].limits.bounded());
  const json written = sawopt::to_json(c);
  CHECK(!written.at("arms")[0].at("joints")[0].contains("limits"));
  CHECK(written.at("arms")[0].at("joints")[1].at("limits") == json::array({-2.0, 2.0}));
}

TEST_CASE("spatial_io: random mechanisms written and read back are the same problem") {
  std::mt19937_64 rng(0x5a7201);
  ref::SpatialRandomOptions options;
  options.armature_probability = 0.5;
  std::uniform_real_distribution<double> rate(0.5, 5.0);
  for (int trial = 0; trial < 25; ++trial) {
    CAPTURE(trial);
    ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    c.problem.name = "random-" + std::to_string(trial);
    c.problem.description = "seeded random mechanism";
    for (auto& arm : c.problem.arms)
      for (auto& joint : arm.joints)
        if (rate(rng) > 2.5) joint.max_rate = rate(rng);
    if (trial % 3 == 0) c.problem.arms[0].joints[0].limits = sawopt::Interval{};  // continuous
    const std::string text = sawopt::to_json(c.problem).dump();
    const SpatialProblem back = sawopt::parse_spatial_problem(json::parse(text), "r.json");
    CHECK(back.source == "r.json");
    check_same_problem(c.problem, back);

    const sawopt::SpatialModel written(c.problem);
    const sawopt::SpatialModel read(back);
    sawopt::SpatialData data_written(written), data_read(read);
    const auto& e = sawopt::evaluate(written, data_written, c.q, c.s);
    const auto& f = sawopt::evaluate(read, data_read, c.q, c.s);
    REQUIRE(e.status == f.status);
    CHECK(e.F_imp == f.F_imp);
    CHECK(e.w_ii == f.w_ii);
    CHECK(e.effective_mass == f.effective_mass);
    CHECK(e.joint_forces_W == f.joint_forces_W);
    CHECK(e.joint_moments_W == f.joint_moments_W);
    CHECK(e.grasp_forces_W == f.grasp_forces_W);
  }
}

TEST_CASE("spatial_io: a bundled planar problem written in space reads back to the planar F_imp") {
  for (const char* name : {"paper-single-arm", "paper-dual-arm"}) {
    CAPTURE(name);
    const sawopt::Problem planar = sawopt::load_problem(kSource / "problems" / (std::string(name) + ".json"));
    const sawopt::Posture posture = sawopt::load_posture(
        kSource / "problems" / "postures" / (std::string(name) + ".json"), planar);
    const SpatialProblem back =
        sawopt::parse_spatial_problem(sawopt::to_json(ref::embed_planar(planar)), name);
    const sawopt::Model planar_model(planar);
    sawopt::Data planar_data(planar_model);
    const auto& p = sawopt::evaluate(planar_model, planar_data, posture.q, posture.blade);
    const sawopt::SpatialModel model(back);
    sawopt::SpatialData data(model);
    const auto& e = sawopt::evaluate(model, data, posture.q, posture.blade);
    REQUIRE(p.status == sawopt::EvalStatus::ok);
    REQUIRE(e.status == sawopt::EvalStatus::ok);
    CHECK(std::abs(e.F_imp - p.F_imp) <= 1e-12 * p.F_imp);
    CHECK(std::abs(e.effective_mass - p.effective_mass) <= 1e-12 * p.effective_mass);
  }
}

TEST_CASE("spatial_io: bad input is refused with the file and the JSON path") {
  const json doc = base_document();
  CHECK(report(doc) == "");
  // unknown key
  CHECK(report(with(doc, "/arms/0/joints/0/axs", json::array({0, 0, 1}))) ==
        "p.json: /arms/0/joints/0/axs: unknown key");
  CHECK(report(with(doc, "/task/workspace", nullptr)) == "p.json: /task/workspace: unknown key");
  // wrong type
  CHECK(report(with(doc, "/arms/0/joints/1/axis", json::array({0, 1}))) ==
        "p.json: /arms/0/joints/1/axis: must be an array of 3 numbers, got [0, 1]");
  CHECK(report(with(doc, "/tool/inertia", 0.035)) ==
        "p.json: /tool/inertia: must be an array of 6 numbers, got 0.035");
  CHECK(report(with(doc, "/arms/0/base", json::array({0, 0, 0}))) ==
        "p.json: /arms/0/base: must be an object, got [0, 0, 0]");
  CHECK(report(with(doc, "/name", 5)) == "p.json: /name: must be a string, got 5");
  // missing field
  CHECK(report(without(doc, "/arms/0/joints/0/origin")) ==
        "p.json: /arms/0/joints/0: missing required key \"origin\"");
  CHECK(report(without(doc, "/arms/0/grasp/xyz")) ==
        "p.json: /arms/0/grasp: missing required key \"xyz\"");
  CHECK(report(without(doc, "/task/chip/axis")) ==
        "p.json: /task/chip: missing required key \"axis\"");
  // numbers out of range (JSON holds no NaN; a huge number is refused)
  CHECK(report(with(doc, "/arms/0/links/0/com/2", 1e300)) ==
        "p.json: /arms/0/links/0/com/2: must be at most 1e6 in magnitude, got 1e300");
  CHECK(report(with(doc, "/task/speed", "fast")) ==
        "p.json: /task/speed: must be a number, got \"fast\"");
  // semantic rules, at the field
  CHECK(report(with(doc, "/arms/0/joints/1/axis", json::array({0, 2, 0}))) ==
        "p.json: /arms/0/joints/1/axis: must be a unit vector, got norm 2");
  CHECK(report(with(doc, "/arms/0/joints/0/max_rate", -1)) ==
        "p.json: /arms/0/joints/0/max_rate: must be > 0, got -1");
  CHECK(report(with(doc, "/arms/0/links", json::array())) ==
        "p.json: /arms/0/links: must hold as many links as joints (2), got 0");
  // a wrong shape is reported once, without cascades below it
  CHECK(report(with(with(doc, "/tool/blade/to", "x"), "/tool/blade/from", json::array({0, 0, 0}))) ==
        "p.json: /tool/blade/to: must be an array of 3 numbers, got \"x\"");
  // another version
  CHECK(report(with(doc, "/version", 1)) ==
        "p.json: /version: version 1 (planar) problems are read by load_problem");
  CHECK(report(with(doc, "/version", 3)) == "p.json: /version: must be the integer 2, got 3");
  // load_problem keeps refusing version 2, naming the reader
  CHECK_THROWS_WITH_AS(sawopt::parse_problem(doc, "p.json"),
                       "p.json: /version: version 2 (spatial) problems are read by "
                       "load_spatial_problem",
                       sawopt::InputError);
  // a planar document that says version 2: one line, from either reader
  const json planar_v2 = with(sawopt::to_json(sawopt::load_problem(
                                  kSource / "problems" / "paper-single-arm.json")),
                              "/version", 2);
  const std::string planar_message =
      "p.json: /version: must be the integer 1, got 2: the arms are written as a version 1 "
      "(planar) problem's (/arms/0/base/position)";
  CHECK(report(planar_v2) == planar_message);
  CHECK_THROWS_WITH_AS(sawopt::parse_problem(planar_v2, "p.json"), planar_message.c_str(),
                       sawopt::InputError);
  CHECK(sawopt::problem_document_version(doc) == 2);
  CHECK(!sawopt::problem_document_version(json::array()).has_value());
}

TEST_CASE("spatial_io: postures are read against the spatial problem's arms") {
  const SpatialProblem p = sawopt::parse_spatial_problem(base_document(), "p.json");
  const sawopt::Posture q = sawopt::parse_spatial_posture(
      json::parse(R"({"joints": {"right": [0.1, -0.2]}, "blade": 0.25})"), p, "q.json");
  REQUIRE(q.q.size() == 2);
  CHECK(q.q[0] == 0.1);
  CHECK(q.q[1] == -0.2);
  CHECK(q.blade == 0.25);
  CHECK_THROWS_WITH_AS(
      sawopt::parse_spatial_posture(json::parse(R"({"joints": {"right": [0.1]}, "blade": 0.25})"),
                                    p, "q.json"),
      "q.json: /joints/right: must have 2 angles, got 1", sawopt::InputError);
}

TEST_CASE("spatial_io: an arm given as a URDF chain is load_urdf_arm's, with the file's overrides") {
  const fs::path problem_file = kSource / "problems" / "ur.json";  // only its folder is used
  json doc = base_document();
  doc["arms"][0] = json::parse(R"({
    "name": "ur", "base": {"xyz": [0.1, 0, 0.2], "rpy": [0, 0, 0.3]},
    "urdf": {"file": "urdf/ur5e.urdf", "base_link": "base_link", "tip_link": "tool0",
             "joints": {"elbow_joint": {"limits": [-1, 1.5], "max_rate": 2, "armature": 0.05}}},
    "grasp": {"xyz": [-0.05, 0, 0], "rpy": [0, 1.5707963267948966, 0]}})");
  const SpatialProblem p = sawopt::parse_spatial_problem(doc, problem_file.string());
  sawopt::UrdfJointOverride elbow;
  elbow.limits = sawopt::Interval{-1, 1.5};
  elbow.max_rate = 2;
  elbow.armature = 0.05;
  sawopt::Pose grasp;
  grasp.xyz = {-0.05, 0, 0};
  grasp.rpy = {0, 1.5707963267948966, 0};
  const sawopt::SpatialArm direct =
      sawopt::load_urdf_arm(kSource / "problems" / "urdf" / "ur5e.urdf", "base_link", "tool0",
                            {{"elbow_joint", elbow}}, grasp);
  REQUIRE(p.arms.size() == 1);
  const sawopt::SpatialArm& a = p.arms[0];
  CHECK(a.name == "ur");
  CHECK(a.base.xyz == Eigen::Vector3d(0.1, 0, 0.2));
  CHECK(a.base.rpy == Eigen::Vector3d(0, 0, 0.3));
  check_same_pose(a.grasp, direct.grasp);
  REQUIRE(a.joints.size() == direct.joints.size());
  REQUIRE(a.joints.size() == 6u);
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    CAPTURE(k);
    CHECK(a.joints[k].name == direct.joints[k].name);
    check_same_pose(a.joints[k].origin, direct.joints[k].origin);
    CHECK(a.joints[k].axis == direct.joints[k].axis);
    CHECK(a.joints[k].max_rate == direct.joints[k].max_rate);
    CHECK(a.links[k].mass == direct.links[k].mass);
    check_same_inertia(a.links[k].inertia, direct.links[k].inertia);
  }
  CHECK(a.joints[2].name == "elbow_joint");
  CHECK(a.joints[2].limits.lo == -1);
  CHECK(a.joints[2].armature == 0.05);
  // written back inline, it reads back to the same problem
  check_same_problem(p, sawopt::parse_spatial_problem(sawopt::to_json(p), "inline.json"));

  // the rules hold for the URDF's joints too, reported at the "urdf" object
  const std::string src = problem_file.string();
  CHECK(report(with(doc, "/arms/0/urdf/joints/elbow_joint/limits", json::array({1, -1})), src) ==
        src + ": /arms/0/urdf: joint \"elbow_joint\" limits: must be ordered (lo <= hi), got [1, -1]");
  CHECK(report(with(doc, "/arms/0/urdf/joints/elbow_joint/max_rate", "fast"), src) ==
        src + ": /arms/0/urdf/joints/elbow_joint/max_rate: must be a number, got \"fast\"");
  CHECK(report(with(doc, "/arms/0/urdf/tip", "tool0"), src) ==
        src + ": /arms/0/urdf/tip: unknown key");
  CHECK(report(with(doc, "/arms/0/links", json::array()), src) ==
        src + ": /arms/0/links: must not be given with \"urdf\"");
  // the URDF reader's own errors name the URDF file
  const std::string missing = report(with(doc, "/arms/0/urdf/tip_link", "no_such_link"), src);
  CAPTURE(missing);
  CHECK(missing.rfind((kSource / "problems" / "urdf" / "ur5e.urdf").string(), 0) == 0);
  CHECK(missing.find("no_such_link") != std::string::npos);
}
