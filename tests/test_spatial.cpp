// Physics tests of spatial.hpp: the spatial kernel against routes that share no code with it:
//   - tests/reference/spatial_maximal.* maximal coordinates, one KKT solve, its own
//     kinematics (4 x 4 placements, angle-axis rotations);
//   - the planar engine (sawopt::evaluate of evaluation.hpp) on planar problems written in
//     space, the bundled problems among them;
//   - the impulse-momentum balance of all bodies, and invariance under a rigid motion.
// Random inputs are general (random axes and origins, massless links, chips, restitution)
// and seeded. Tolerances are relative and scale with the magnitude of what is compared.

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "reference/random_problems.hpp"
#include "reference/spatial_maximal.hpp"
#include "reference/spatial_random.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "tolerance.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using sawopt::EvalStatus;
using sawopt::SpatialData;
using sawopt::SpatialEvaluation;
using sawopt::SpatialModel;
using sawopt::SpatialProblem;
namespace ref = sawopt::reference;

constexpr double kPi = std::numbers::pi;

using sawopt::testing::close;

// The same problem moved rigidly by (R0, t0): bases, direction, chip axis and lever.
SpatialProblem moved(SpatialProblem p, const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0) {
  for (sawopt::SpatialArm& arm : p.arms) {
    const Eigen::Matrix3d R = R0 * ref::rpy_rotation(arm.base.rpy);
    arm.base = {R0 * arm.base.xyz + t0, ref::rpy_of(R)};
  }
  p.task.n_W = R0 * p.task.n_W;
  if (p.task.chip) {
    p.task.chip->axis_W = R0 * p.task.chip->axis_W;
    p.task.chip->r_W = R0 * p.task.chip->r_W;
  }
  return p;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond quat(g(rng), g(rng), g(rng), g(rng));
  return quat.normalized().toRotationMatrix();
}

}  // namespace

TEST_CASE("spatial: rpy rotations follow URDF's convention") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d rpy{u(rng), u(rng) / 2.5, u(rng)};
    CHECK(close(sawopt::rotation_from_rpy(rpy), ref::rpy_rotation(rpy), 1e-14, 1.0));
    CHECK(close(ref::rpy_rotation(ref::rpy_of(ref::rpy_rotation(rpy))), ref::rpy_rotation(rpy),
                1e-13, 1.0));
  }
  // Yaw alone turns x towards y.
  CHECK(close(sawopt::rotation_from_rpy({0, 0, kPi / 2}) * Eigen::Vector3d::UnitX(),
              Eigen::Vector3d::UnitY(), 1e-15, 1.0));
}

TEST_CASE("spatial: evaluate agrees with maximal coordinates on random mechanisms") {
  std::mt19937_64 rng(2026);
  int ok = 0, singular = 0, closed_chains = 0, massless = 0, chips = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
    CAPTURE(trial);
    const SpatialModel model(c.problem);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const ref::SpatialMaximalResult r = ref::spatial_maximal(c.problem, c.q, c.s);
    CHECK(e.closure_residual < 1e-12);
    CHECK(model.redundant_constraints() == 0);
    // The kinematics against the reference's 4 x 4 placements.
    const ref::SpatialFrames f = ref::spatial_frames(c.problem, c.q);
    CHECK(close(e.R_WT, f.tool.topLeftCorner<3, 3>(), 1e-12, 1.0));
    CHECK(close(e.p_WT, f.tool.topRightCorner<3, 1>(), 1e-12, 1.0));
    for (int i = 0; i < model.num_joints(); ++i) {
      CHECK(close(e.p_W_joints.col(i), f.joint[i].topRightCorner<3, 1>(), 1e-12, 1.0));
    }
    // Near a singular posture (an effective mass of a thousand times the mechanism's)
    // the two routes round differently; such draws are counted, not compared.
    double total_mass = c.problem.tool.mass;
    for (const auto& arm : c.problem.arms)
      for (const auto& link : arm.links) total_mass += link.mass;
    if (r.singular || e.status != EvalStatus::ok || r.effective_mass > 1e3 * total_mass) {
      ++singular;
      continue;
    }
    ++ok;
    closed_chains += model.num_arms() > 1;
    chips += c.problem.task.chip.has_value();
    for (const auto& arm : c.problem.arms)
      for (const auto& link : arm.links) massless += link.mass == 0;
    constexpr double tol = 1e-9;
    CHECK(close(e.F_imp, r.F_imp, tol));
    CHECK(close(e.effective_mass, r.effective_mass, tol));
    const double s_scale = r.S_F.cwiseAbs().maxCoeff();
    // Where S_F is rank-deficient to round-off (a long arm with light links passes almost
    // nothing but along one direction), w_ii is round-off in both routes.
    CHECK(std::abs(e.w_ii - r.w_ii) <= tol * r.w_ii + 1e-12 * std::pow(r.S_F.norm(), 3));
    CHECK(close(e.A_W, r.A, tol, r.A.cwiseAbs().maxCoeff()));
    CHECK(close(e.S_F, r.S_F, tol, s_scale));
    CHECK(close(e.S_M, r.S_M, tol, r.S_M.cwiseAbs().maxCoeff()));
    CHECK(close(e.joint_forces_W, r.joint_forces, tol, e.F_imp * s_scale));
    CHECK(close(e.joint_moments_W, r.joint_moments, tol, r.joint_moments.cwiseAbs().maxCoeff()));
    CHECK(close(e.grasp_forces_W, r.grasp_forces, tol, r.grasp_forces.cwiseAbs().maxCoeff()));
    CHECK(close(e.grasp_moments_W, r.grasp_moments, tol, r.grasp_moments.cwiseAbs().maxCoeff()));
    // A free revolute joint passes no moment about its axis.
    for (int i = 0; i < model.num_joints(); ++i) {
      CHECK(std::abs(e.joint_moments_W.col(i).dot(e.axes_W.col(i))) <=
            1e-9 * e.joint_moments_W.cwiseAbs().maxCoeff());
    }
  }
  // The draws cover what they are meant to.
  CHECK(ok >= 50);
  CHECK(closed_chains >= 15);
  CHECK(massless >= 10);
  CHECK(chips >= 10);
  MESSAGE("random spatial mechanisms: " << ok << " compared, " << singular << " singular or nearly");
}

TEST_CASE("spatial: the momentum jump of all bodies equals the contact and base impulses") {
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 30; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
    CAPTURE(trial);
    const SpatialModel model(c.problem);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    if (e.status != EvalStatus::ok) continue;
    const Eigen::Vector3d about{0.3, -0.2, 0.1};
    const ref::Momentum h =
        ref::spatial_momentum(c.problem, c.q, e.joint_rate_jump, e.tool_velocity_jump_W,
                              e.tool_angular_velocity_jump_W, about);
    // Impulses from outside: F_ext at C, and the ground's on every arm's first link.
    Eigen::Vector3d force = e.F_ext_W, moment = (e.p_WC - about).cross(e.F_ext_W);
    for (int a = 0; a < model.num_arms(); ++a) {
      const int i = model.joint_offset(a);
      force += e.joint_forces_W.col(i);
      moment += e.joint_moments_W.col(i) + (e.p_W_joints.col(i) - about).cross(e.joint_forces_W.col(i));
    }
    CHECK(close(h.linear, force, 1e-9, e.F_imp));
    CHECK(close(h.angular, moment, 1e-9, e.F_imp));
    // The contact point's velocity jump along n is (1 + e) speed's share: A F_ext.
    const Eigen::Vector3d r_C = e.p_WC - (e.p_WT + e.R_WT * c.problem.tool.p_Tcom);
    const Eigen::Vector3d dv_C = e.tool_velocity_jump_W + e.tool_angular_velocity_jump_W.cross(r_C);
    CHECK(close(dv_C, e.A_W * e.F_ext_W, 1e-9, dv_C.norm()));
  }
}

TEST_CASE("spatial: a rigid motion of the whole problem moves every impulse with it") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
    CAPTURE(trial);
    const Eigen::Matrix3d R0 = random_rotation(rng);
    const Eigen::Vector3d t0{0.7, -1.1, 0.4};
    const SpatialModel model(c.problem), model_moved(moved(c.problem, R0, t0));
    SpatialData data(model), data_moved(model_moved);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const SpatialEvaluation& m = sawopt::evaluate(model_moved, data_moved, c.q, c.s);
    REQUIRE(e.status == m.status);
    if (e.status != EvalStatus::ok) continue;
    CHECK(close(m.F_imp, e.F_imp, 1e-9));
    CHECK(close(m.effective_mass, e.effective_mass, 1e-9));
    CHECK(close(m.w_ii, e.w_ii, 1e-9));
    CHECK(close(m.p_WC, R0 * e.p_WC + t0, 1e-12, 1.0));
    CHECK(close(m.joint_forces_W, R0 * e.joint_forces_W, 1e-9, e.joint_forces_W.cwiseAbs().maxCoeff()));
    CHECK(close(m.joint_moments_W, R0 * e.joint_moments_W, 1e-9,
                e.joint_moments_W.cwiseAbs().maxCoeff()));
    CHECK(close(m.grasp_forces_W, R0 * e.grasp_forces_W, 1e-9, e.grasp_forces_W.cwiseAbs().maxCoeff()));
    for (int i = 0; i < model.num_joints(); ++i) {
      const Eigen::Matrix3d block = R0 * e.S_F.middleRows<3>(3 * i) * R0.transpose();
      CHECK(close(m.S_F.middleRows<3>(3 * i), block, 1e-9, e.S_F.cwiseAbs().maxCoeff()));
    }
  }
}

TEST_CASE("spatial: planar problems written in space give the planar impulses") {
  auto compare = [](const sawopt::Problem& planar, const Eigen::VectorXd& q, double s,
                    bool expect_redundant) {
    const sawopt::Model planar_model(planar);
    sawopt::Data planar_data(planar_model);
    const sawopt::Evaluation& p = sawopt::evaluate(planar_model, planar_data, q, s);
    const SpatialModel model(ref::embed_planar(planar));
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, q, s);
    REQUIRE(p.status == EvalStatus::ok);
    REQUIRE(e.status == EvalStatus::ok);
    CHECK((model.redundant_constraints() > 0) == expect_redundant);
    CHECK(e.redundant_constraints == model.redundant_constraints());
    constexpr double tol = 1e-12;
    CHECK(close(e.F_imp, p.F_imp, tol));
    CHECK(close(e.effective_mass, p.effective_mass, tol));
    CHECK(close(e.p_WC.head<2>(), p.p_WC, tol, 1.0));
    CHECK(std::abs(e.p_WC.z()) <= 1e-15);
    const double scale = p.joint_impulses_W.cwiseAbs().maxCoeff();
    const double s_scale = p.S.cwiseAbs().maxCoeff();
    for (int i = 0; i < planar_model.num_joints(); ++i) {
      CAPTURE(i);
      CHECK(close(e.joint_forces_W.col(i).head<2>(), p.joint_impulses_W.segment<2>(2 * i), tol, scale));
      CHECK(std::abs(e.joint_forces_W(2, i)) <= tol * scale);
      CHECK(close(e.S_F.block<2, 2>(3 * i, 0), p.S.middleRows<2>(2 * i), tol, s_scale));
    }
    // Where the welds are redundant, the least-norm weld impulses of maximal coordinates.
    const ref::SpatialMaximalResult r = ref::spatial_maximal(model.problem(), q, s);
    REQUIRE_FALSE(r.singular);
    CHECK(close(e.joint_forces_W, r.joint_forces, 1e-9, scale));
    // Moments on the scale of the forces times a metre: a planar joint's moment impulses
    // vanish (free about z, nothing out of the plane), and only round-off remains.
    CHECK(close(e.joint_moments_W, r.joint_moments, 1e-9, scale));
    CHECK(close(e.grasp_forces_W, r.grasp_forces, 1e-9, scale));
    CHECK(close(e.grasp_moments_W, r.grasp_moments, 1e-9, scale));
    CHECK(close(e.S_M, r.S_M, 1e-9, s_scale));
    // An in-plane blow loads nothing out of the plane: no force along z, no moment in it.
    CHECK(e.joint_forces_W.row(2).cwiseAbs().maxCoeff() <= 1e-12 * scale);
    CHECK(e.joint_moments_W.cwiseAbs().maxCoeff() <= 1e-12 * scale);
    return model.redundant_constraints();
  };

  SUBCASE("the bundled problems at their bundled postures") {
    const fs::path dir = fs::path(SAWOPT_SOURCE_DIR) / "problems";
    int seen = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
      const fs::path file = entry.path();
      if (file.extension() != ".json" || file.filename() == "schema.json" ||
          file.filename() == "schema-v2.json")
        continue;
      // Only the planar (version 1) problems; the spatial ones: test_spatial_problems.cpp.
      if (sawopt::read_json_file(file).value("version", 1) != 1) continue;
      const std::string name = file.stem().string();
      CAPTURE(name);
      const sawopt::Problem planar = sawopt::load_problem(file);
      const sawopt::Posture posture =
          sawopt::load_posture(dir / "postures" / (name + ".json"), planar);
      const int redundant = compare(planar, posture.q, posture.blade, planar.arms.size() > 1);
      // In space each extra arm's weld repeats the plane's three out-of-plane rows.
      CHECK(redundant == 3 * (static_cast<int>(planar.arms.size()) - 1));
      ++seen;
    }
    CHECK(seen >= 5);
  }
  SUBCASE("random planar problems") {
    std::mt19937_64 rng(314);
    for (int trial = 0; trial < 30; ++trial) {
      CAPTURE(trial);
      const ref::RandomCase c = ref::random_case(rng);
      compare(c.problem, c.q, c.s, c.problem.arms.size() > 1);
    }
  }
}

TEST_CASE("spatial: redundant welds carry an out-of-plane blow by their least-norm impulses") {
  // A planar closed chain in space, struck along a direction out of its plane: the
  // out-of-plane share is carried by the joints and welds alone, and how the redundant
  // welds share it is the least-norm choice of maximal coordinates.
  std::mt19937_64 rng(271);
  ref::RandomOptions options;
  options.min_arms = 2;
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    const ref::RandomCase c = ref::random_case(rng, options);
    SpatialProblem p = ref::embed_planar(c.problem);
    p.task.n_W = Eigen::Vector3d(p.task.n_W.x(), p.task.n_W.y(), 0.7).normalized();
    const SpatialModel model(p);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const ref::SpatialMaximalResult r = ref::spatial_maximal(model.problem(), c.q, c.s);
    REQUIRE(e.status == EvalStatus::ok);
    REQUIRE_FALSE(r.singular);
    CHECK(model.redundant_constraints() == 3 * (model.num_arms() - 1));
    const double scale = r.joint_forces.cwiseAbs().maxCoeff();
    CHECK(e.grasp_forces_W.row(2).cwiseAbs().maxCoeff() > 1e-3 * scale);  // loaded out of plane
    CHECK(close(e.F_imp, r.F_imp, 1e-9));
    CHECK(close(e.joint_forces_W, r.joint_forces, 1e-9, scale));
    CHECK(close(e.joint_moments_W, r.joint_moments, 1e-9, scale));
    CHECK(close(e.grasp_forces_W, r.grasp_forces, 1e-9, scale));
    CHECK(close(e.grasp_moments_W, r.grasp_moments, 1e-9, scale));
    CHECK(close(e.w_ii, r.w_ii, 1e-9));
    ++compared;
  }
  CHECK(compared == 20);
}

TEST_CASE("spatial: armature is resisted by the joint's moment about its axis") {
  std::mt19937_64 rng(9);
  ref::SpatialRandomOptions options;
  options.armature_probability = 0.7;
  options.max_arms = 1;
  for (int trial = 0; trial < 10; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    CAPTURE(trial);
    SpatialProblem bare = c.problem;
    for (auto& joint : bare.arms[0].joints) joint.armature = 0;
    const SpatialModel model(c.problem), model_bare(bare);
    SpatialData data(model), data_bare(model_bare);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const double bare_mass = sawopt::evaluate(model_bare, data_bare, c.q, c.s).effective_mass;
    REQUIRE(e.status == EvalStatus::ok);
    // The rotors add inertia: the mechanism is no lighter at C.
    CHECK(e.effective_mass >= bare_mass * (1 - 1e-12));
    // The gear passes the rotor's impulse: the joint's moment about its axis is
    // -armature dqdot (the joint's row of the impulse equations).
    for (int i = 0; i < model.num_joints(); ++i) {
      const double armature = c.problem.arms[0].joints[i].armature;
      CHECK(std::abs(e.joint_moments_W.col(i).dot(e.axes_W.col(i)) +
                     armature * e.joint_rate_jump[i]) <= 1e-9 * e.F_imp);
    }
  }
}

TEST_CASE("spatial: a posture off the closure is reported, not evaluated") {
  std::mt19937_64 rng(3);
  ref::SpatialRandomOptions options;
  options.min_arms = 2;
  const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
  const SpatialModel model(c.problem);
  SpatialData data(model);
  Eigen::VectorXd q = c.q;
  q[model.joint_offset(1)] += 1e-3;
  const SpatialEvaluation& e = sawopt::evaluate(model, data, q, c.s);
  CHECK(e.status == EvalStatus::not_closed);
  CHECK(e.closure_residual > 1e-5);
  CHECK(e.F_imp == 0);
}

TEST_CASE("spatial: a stretched-out single joint cannot move C along n: singular") {
  // One joint about z at the origin, the tool welded to its link; C on the axis.
  SpatialProblem p;
  sawopt::SpatialArm arm;
  arm.name = "arm";
  arm.joints.push_back({"j", {}, Eigen::Vector3d::UnitZ(), {}, {}, 0});
  arm.links.push_back({"l", 1.0, {0.1, 0, 0}, {0.01, 0, 0, 0.01, 0, 0.01}});
  p.arms.push_back(arm);
  p.tool = {"tool", 1.0, {0.2, 0, 0}, {0.01, 0, 0, 0.01, 0, 0.01}, {0, 0, 0}, {0, 0, 1}};
  p.task.n_W = {1, 0, 0};
  p.task.speed = 1;
  const SpatialModel model(p);
  SpatialData data(model);
  CHECK(sawopt::evaluate(model, data, Eigen::VectorXd::Zero(1), 0.5).status == EvalStatus::singular);
  // Off the axis, C moves along y only: n = y is fine, with the textbook effective mass.
  p.tool.p_T_blade_from = {0.5, 0, 0};
  p.tool.p_T_blade_to = {0.5, 0, 1};
  p.task.n_W = {0, 1, 0};
  const SpatialModel model2(p);
  SpatialData data2(model2);
  const SpatialEvaluation& e = sawopt::evaluate(model2, data2, Eigen::VectorXd::Zero(1), 0.0);
  REQUIRE(e.status == EvalStatus::ok);
  // I_z about the axis: link 0.01 + 1 * 0.1^2, tool 0.01 + 1 * 0.2^2; lever 0.5 m.
  const double I_axis = 0.01 + 0.01 + 0.01 + 0.04;
  CHECK(close(e.effective_mass, I_axis / 0.25, 1e-12));
  CHECK(close(e.F_imp, I_axis / 0.25, 1e-12));
}

TEST_CASE("spatial: welds that lose rank beyond the generic redundancy make a posture singular") {
  // Two planar arms in space, each a link and a wrist, holding a tool: a parallelogram of
  // unit sides (bases 1 m apart, the grasps 1 m apart). At q = 0 both arms lie on the x
  // axis, so a force along that line loads no joint of either: one rank more than the
  // plane's three out-of-plane rows is lost.
  auto arm = [](const std::string& name, const sawopt::Pose& base, const sawopt::Pose& grasp) {
    sawopt::SpatialArm a;
    a.name = name;
    a.base = base;
    a.joints.push_back({"shoulder", {}, Eigen::Vector3d::UnitZ(), {}, {}, 0});
    a.joints.push_back({"wrist", {{1, 0, 0}, {0, 0, 0}}, Eigen::Vector3d::UnitZ(), {}, {}, 0});
    a.links.push_back({"link", 1.0, {0.5, 0, 0}, {0.1, 0, 0, 0.1, 0, 0.1}});
    a.links.push_back({"hand", 0.0, {0, 0, 0}, {}});
    a.grasp = grasp;
    return a;
  };
  SpatialProblem p;
  p.arms.push_back(arm("left", {}, {}));
  p.arms.push_back(arm("right", {{1, 0, 0}, {0, 0, 0}}, {{1, 0, 0}, {0, 0, 0}}));
  p.tool = {"tool", 1.0, {0.5, 0.1, 0}, {0.1, 0, 0, 0.1, 0, 0.1}, {0, 0.2, 0}, {1, 0.2, 0}};
  p.task.n_W = {0, 1, 0};
  p.task.speed = 1;
  const SpatialModel model(p);
  CHECK(model.redundant_constraints() == 3);
  SpatialData data(model);
  const SpatialEvaluation& e = sawopt::evaluate(model, data, Eigen::VectorXd::Zero(4), 0.5);
  CHECK(e.closure_residual < 1e-15);
  CHECK(e.redundant_constraints == 4);
  CHECK(e.status == EvalStatus::singular);
  // Off that line (the parallelogram turned: both links by 0.3, the wrists back by 0.3,
  // the tool translated), the same mechanism is regular again.
  Eigen::VectorXd q(4);
  q << 0.3, -0.3, 0.3, -0.3;
  const SpatialEvaluation& turned = sawopt::evaluate(model, data, q, 0.5);
  CHECK(turned.closure_residual < 1e-12);
  CHECK(turned.redundant_constraints == 3);
  CHECK(turned.status == EvalStatus::ok);
}

TEST_CASE("spatial: the model rejects bad problems, naming the field") {
  std::mt19937_64 rng(1);
  const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
  auto message = [](const SpatialProblem& p) {
    try {
      const SpatialModel model(p);
    } catch (const sawopt::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  SpatialProblem p = c.problem;
  p.arms[0].joints[1].axis = {0, 0, 2};
  CHECK(message(p) == "<memory>: /arms/0/joints/1/axis: must be a unit vector, got norm 2");
  p = c.problem;
  p.arms[0].links[0].mass = -1;
  CHECK(message(p) == "<memory>: /arms/0/links/0/mass: must be >= 0, got -1");
  p = c.problem;
  p.arms[0].links[0].inertia = {1, 0, 0, 1, 0, 3};
  CHECK(message(p) ==
        "<memory>: /arms/0/links/0/inertia: principal moments must obey the triangle "
        "inequality, got 1, 1, 3");
  p = c.problem;
  p.arms[0].links[0].inertia = {1, 2, 0, 1, 0, 1};
  CHECK(message(p).find("/arms/0/links/0/inertia: must be positive semi-definite") !=
        std::string::npos);
  p = c.problem;
  p.arms[0].links.pop_back();
  CHECK(message(p).find("/arms/0/links: must hold as many links as joints") != std::string::npos);
  p = c.problem;
  p.task.n_W.setZero();
  CHECK(message(p) == "<memory>: /task/direction: must be non-zero");
  p = c.problem;
  p.tool.inertia = {1, 0, 0, 1, 0, 0};
  CHECK(message(p).find("/tool/inertia: must be positive definite") != std::string::npos);
  p = c.problem;
  p.arms[0].joints[0].origin.xyz[1] = std::nan("");
  CHECK(message(p) == "<memory>: /arms/0/joints/0/origin/xyz/1: must be finite, got nan");
  CHECK(message(c.problem) == "accepted");
}

TEST_CASE("spatial: evaluate checks its arguments at the door") {
  std::mt19937_64 rng(4);
  const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
  const SpatialModel model(c.problem);
  SpatialData data(model);
  const int J = model.num_joints();
  CHECK_THROWS_WITH_AS(sawopt::evaluate(model, data, Eigen::VectorXd::Zero(J + 1), 0.5),
                       ("sawopt::evaluate: q has " + std::to_string(J + 1) +
                        " entries, the spatial model needs " + std::to_string(J) +
                        " (SpatialModel::num_joints())").c_str(),
                       sawopt::ArgumentError);
  Eigen::VectorXd q = c.q;
  q[1] = INFINITY;
  CHECK_THROWS_WITH_AS(sawopt::evaluate(model, data, q, 0.5),
                       "sawopt::evaluate: q[1] must be finite, got inf", sawopt::ArgumentError);
  CHECK_THROWS_WITH_AS(sawopt::evaluate(model, data, c.q, 1.5),
                       "sawopt::evaluate: s (blade fraction) must be in [0, 1], got 1.5",
                       sawopt::ArgumentError);
  SpatialProblem other = c.problem;
  other.arms[0].joints.push_back(other.arms[0].joints[0]);
  other.arms[0].joints.back().name = "extra";
  other.arms[0].links.push_back(other.arms[0].links[0]);
  const SpatialModel bigger(other);
  Eigen::VectorXd q2 = Eigen::VectorXd::Zero(bigger.num_joints());
  std::string counts = "[";
  for (int a = 0; a < model.num_arms(); ++a) {
    counts += (a ? ", " : "") + std::to_string(model.num_joints(a));
  }
  counts += "]";
  std::string bigger_counts = "[" + std::to_string(model.num_joints(0) + 1) + counts.substr(counts.find_first_of(",]"));
  CHECK_THROWS_WITH_AS(sawopt::evaluate(bigger, data, q2, 0.5),
                       ("sawopt::evaluate: data was built for a spatial model with joints per arm " +
                        counts + ", this model has " + bigger_counts).c_str(),
                       sawopt::ArgumentError);
}

TEST_CASE("spatial: w_ii is the product of S_F's singular values, by either of evaluate's routes to it") {
  // evaluate() takes w_ii from the Cholesky pivots of S_F^T S_F where S_F's columns are well
  // apart and from S_F = Q R where they are nearly dependent (a Hadamard ratio det G /
  // (G_00 G_11 G_22) below 0.1); both against an SVD of the S_F it reports.
  std::mt19937_64 rng(2718);
  int well_apart = 0, nearly_dependent = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng);
    const SpatialModel model(c.problem);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    if (e.status != EvalStatus::ok) continue;
    CAPTURE(trial);
    const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(e.S_F).singularValues();
    const double w = sigma.prod();
    CHECK(std::abs(e.w_ii - w) <= 1e-12 * w + 1e-13 * std::pow(sigma[0], 3));
    const Eigen::Matrix3d G = e.S_F.transpose() * e.S_F;
    const double hadamard = w * w / (G(0, 0) * G(1, 1) * G(2, 2));
    if (hadamard > 0.2) ++well_apart;
    if (hadamard < 0.05) ++nearly_dependent;
  }
  CHECK(well_apart >= 20);
  CHECK(nearly_dependent >= 20);
}
