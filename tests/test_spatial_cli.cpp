// The `sawopt` command on version-2 (spatial) problem files: evaluate prints what the
// library computes (and, for a planar problem written in space, the planar engine's F_imp);
// validate accepts a good file and posture and refuses bad input with exit 2, word for word;
// a singular posture ends with exit 3. The binary is SAWOPT_CLI, run through std::system.

#include <doctest/doctest.h>


#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reference/spatial_random.hpp"
#include "cli_run.hpp"
#include "test_files.hpp"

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
using sawopt::test::read_text;
using sawopt::test::write_text;
namespace ref = sawopt::reference;

const fs::path kSource = SAWOPT_SOURCE_DIR;

using sawopt::test::temp_dir;

using Run = sawopt::test::CliRun;

Run run(const std::vector<std::string>& args, const fs::path& cwd) {
  return sawopt::test::run_cli(args, cwd);
}

// The paper's dual-arm problem written in space, with its bundled posture, in a fresh
// directory as p.json and q.json.
struct Files {
  fs::path dir;
  sawopt::Problem planar;
  sawopt::Posture posture;
};
Files dual_arm_in_space() {
  Files f;
  f.dir = temp_dir();
  f.planar = sawopt::load_problem(kSource / "problems" / "paper-dual-arm.json");
  f.posture =
      sawopt::load_posture(kSource / "problems" / "postures" / "paper-dual-arm.json", f.planar);
  write_text(f.dir / "p.json", sawopt::to_json(ref::embed_planar(f.planar)).dump(2));
  write_text(f.dir / "q.json", sawopt::to_json(f.posture, f.planar).dump(2));
  return f;
}

}  // namespace

TEST_CASE("spatial cli: evaluate prints the library's measures") {
  const Files f = dual_arm_in_space();
  const Run r = run({"evaluate", "p.json", "--posture", "q.json"}, f.dir);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.err == "");
  const json out = json::parse(r.out);
  CHECK(out.at("format") == "sawopt.evaluation");
  CHECK(out.at("version") == 2);

  const sawopt::SpatialModel model(sawopt::load_spatial_problem(f.dir / "p.json"));
  sawopt::SpatialData data(model);
  const auto& e = sawopt::evaluate(model, data, f.posture.q, f.posture.blade);
  REQUIRE(e.status == sawopt::EvalStatus::ok);
  // Shortest round-trip numbers: the printed values are the library's, bit for bit.
  CHECK(out.at("F_imp").get<double>() == e.F_imp);
  CHECK(out.at("w_ii").get<double>() == e.w_ii);
  CHECK(out.at("redundant_constraints").get<int>() == model.redundant_constraints());
  CHECK(model.redundant_constraints() > 0);  // a planar closed chain in space
  // ... and the planar engine's F_imp on the same mechanism (an independent route).
  const sawopt::Model planar_model(f.planar);
  sawopt::Data planar_data(planar_model);
  const auto& p = sawopt::evaluate(planar_model, planar_data, f.posture.q, f.posture.blade);
  CHECK(std::abs(out.at("F_imp").get<double>() - p.F_imp) <= 1e-12 * p.F_imp);

  const int J = model.num_joints();
  REQUIRE(out.at("joint_impulses").size() == static_cast<std::size_t>(J));
  REQUIRE(out.at("S_F").size() == static_cast<std::size_t>(3 * J));
  REQUIRE(out.at("tool_rotation").size() == 9u);
  for (int i = 0; i < J; ++i) {
    CAPTURE(i);
    const json& j = out.at("joint_impulses")[i];
    const Eigen::Vector3d force(j.at("force")[0], j.at("force")[1], j.at("force")[2]);
    const Eigen::Vector3d moment(j.at("moment")[0], j.at("moment")[1], j.at("moment")[2]);
    CHECK(j.at("magnitude").get<double>() == force.norm());
    // a free revolute joint carries no moment about its axis (every axis is z here)
    CHECK(std::abs(moment.z()) <= 1e-10 * std::max(1.0, moment.norm()));
    // force = S_F F_ext, recomputed from the printed S_F and external impulse
    Eigen::Vector3d f_ext(out.at("external_impulse")[0], out.at("external_impulse")[1],
                          out.at("external_impulse")[2]);
    Eigen::Vector3d recomputed = Eigen::Vector3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        recomputed[r] += out.at("S_F")[3 * i + r][c].get<double>() * f_ext[c];
    CHECK((recomputed - force).norm() <= 1e-12 * std::max(1.0, force.norm()));
  }
  CHECK(out.at("grasp_impulses").size() == 2u);
  CHECK(out.at("feasible") == true);
}

TEST_CASE("spatial cli: validate accepts a good file and refuses bad input with exit 2") {
  const Files f = dual_arm_in_space();
  Run r = run({"validate", "p.json", "--posture", "q.json"}, f.dir);
  CHECK_MESSAGE(r.code == 0, r.err);
  CHECK(r.out == "p.json: valid (2 arms, " + std::to_string(f.planar.num_joints()) +
                     " joints, spatial)\nq.json: a feasible posture that closes\n");

  json doc = json::parse(read_text(f.dir / "p.json"));
  doc["arms"][1]["joints"][0]["axis"] = json::array({0, 0, 2});
  doc["tool"]["colour"] = "red";
  write_text(f.dir / "bad.json", doc.dump(2));
  r = run({"validate", "bad.json"}, f.dir);
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK(r.err ==
        "bad.json: /arms/1/joints/0/axis: must be a unit vector, got norm 2\n"
        "bad.json: /tool/colour: unknown key\n");
  r = run({"evaluate", "bad.json", "--posture", "q.json"}, f.dir);
  CHECK(r.code == 2);
  CHECK(r.out == "");

  // a posture that does not close: bad input, exit 2
  json q = json::parse(read_text(f.dir / "q.json"));
  q["joints"]["left"][0] = q["joints"]["left"][0].get<double>() + 0.1;
  write_text(f.dir / "open.json", q.dump());
  r = run({"evaluate", "p.json", "--posture", "open.json"}, f.dir);
  CHECK(r.code == 2);
  CHECK(r.err.rfind("open.json: /joints: posture does not close: the arms miss the tool pose "
                    "arm 0 sets by ", 0) == 0);
  r = run({"validate", "p.json", "--posture", "open.json"}, f.dir);
  CHECK(r.code == 2);

  // a joint outside its limits: evaluate lists it, validate refuses it
  const sawopt::SpatialProblem sp = sawopt::load_spatial_problem(f.dir / "p.json");
  json limits_doc = json::parse(read_text(f.dir / "p.json"));
  const double q0 = f.posture.q[0];
  limits_doc["arms"][0]["joints"][0]["limits"] = json::array({q0 + 0.5, q0 + 1.0});
  write_text(f.dir / "limits.json", limits_doc.dump(2));
  r = run({"evaluate", "limits.json", "--posture", "q.json"}, f.dir);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json out = json::parse(r.out);
  CHECK(out.at("feasible") == false);
  CHECK(out.at("violations") ==
        json::array({"joint_limit:" + sp.arms[0].name + "/" + sp.arms[0].joints[0].name}));
  r = run({"validate", "limits.json", "--posture", "q.json"}, f.dir);
  CHECK(r.code == 2);
}

TEST_CASE("spatial cli: a singular posture ends with exit 3 and prints no JSON") {
  // One arm of one joint about z, its link along x to the tool: the contact point cannot
  // move along x, so the effective mass along n = x is unbounded.
  const fs::path dir = temp_dir();
  write_text(dir / "p.json", R"({
    "format": "sawopt.problem", "version": 2, "name": "stretched",
    "arms": [{"name": "a", "base": {"xyz": [0, 0, 0]},
              "joints": [{"origin": {"xyz": [0, 0, 0]}, "axis": [0, 0, 1], "limits": [-3, 3]}],
              "links": [{"mass": 1, "com": [0.5, 0, 0], "inertia": [0.01, 0, 0, 0.1, 0, 0.1]}],
              "grasp": {"xyz": [-1, 0, 0]}}],
    "tool": {"mass": 1, "com": [0.2, 0, 0], "inertia": [0.01, 0, 0, 0.02, 0, 0.02],
             "blade": {"from": [0, 0, 0], "to": [0.4, 0, 0]}},
    "task": {"direction": [1, 0, 0], "speed": 1}})");
  write_text(dir / "q.json", R"({"joints": {"a": [0]}, "blade": 0.5})");
  const Run r = run({"evaluate", "p.json", "--posture", "q.json"}, dir);
  CHECK(r.code == 3);
  CHECK(r.out == "");
  CHECK(r.err ==
        "sawopt: singular posture: q.json: the welds lose rank or the effective mass along the "
        "cutting direction is unbounded, so the measures are not finite\n");
}

TEST_CASE("spatial cli: evaluate on a URDF arm, the URDF file found beside the problem file") {
  const fs::path dir = temp_dir();
  fs::create_directories(dir / "robots");
  fs::copy_file(kSource / "problems" / "urdf" / "ur5e.urdf", dir / "robots" / "ur5e.urdf");
  write_text(dir / "p.json", R"({
    "format": "sawopt.problem", "version": 2, "name": "ur5e-saw",
    "arms": [{"name": "ur", "base": {"xyz": [0, 0, 0]}, "grasp": {"xyz": [0, 0, -0.05]},
              "urdf": {"file": "robots/ur5e.urdf", "base_link": "base_link", "tip_link": "tool0"}}],
    "tool": {"mass": 1.2, "com": [0.2, 0, 0], "inertia": [0.001, 0, 0, 0.02, 0, 0.02],
             "blade": {"from": [0.05, 0, 0], "to": [0.4, 0, 0]}},
    "task": {"direction": [0, 0, -1], "speed": 0.5}})");
  write_text(dir / "q.json",
             R"({"joints": {"ur": [0.3, -1.2, 1.5, -1.4, -1.5708, 0.2]}, "blade": 0.6})");
  // run from another directory: the URDF path is relative to the problem file
  const Run r = run({"evaluate", (dir / "p.json").string(), "--posture", (dir / "q.json").string()},
                    kSource);
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const json out = json::parse(r.out);
  const sawopt::SpatialModel model(sawopt::load_spatial_problem(dir / "p.json"));
  sawopt::SpatialData data(model);
  Eigen::VectorXd q(6);
  q << 0.3, -1.2, 1.5, -1.4, -1.5708, 0.2;
  const auto& e = sawopt::evaluate(model, data, q, 0.6);
  REQUIRE(e.status == sawopt::EvalStatus::ok);
  CHECK(out.at("F_imp").get<double>() == e.F_imp);
  CHECK(out.at("joint_impulses").size() == 6u);
  CHECK(out.at("joint_impulses")[2].at("joint") == "elbow_joint");
  CHECK(out.at("redundant_constraints") == 0);
}
