// The bundled version-2 (spatial) problems (problems/human-arm-saw.json,
// crosscut-two-people.json, dual-robot-saw-3d.json) with their postures: each validates,
// reads, closes and evaluates with status ok, through the library and through the `sawopt`
// command; the stance is the one asked for (the blade level along the stroke); the results
// obey laws that do not depend on the kernel (F_imp from the effective mass, the effective
// mass at least the free tool's, and raised by every added inertia); the closed chains
// close again from perturbed postures; and the sourced numbers (de Leva's masses, the
// PUMA 560's reflected rotor inertias) are what the files carry.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

#include "sawopt/evaluation.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_closure.hpp"
#include "sawopt/spatial_io.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sawopt::EvalStatus;
using sawopt::SpatialData;
using sawopt::SpatialEvaluation;
using sawopt::SpatialModel;
using sawopt::test::run_cli;

const fs::path kProblems = fs::path(SAWOPT_SOURCE_DIR) / "problems";

struct Bundled {
  std::string name;
  fs::path problem, posture;
};

// Every problem file of problems/ that says version 2.
std::vector<Bundled> bundled_spatial() {
  std::vector<Bundled> out;
  for (const fs::directory_entry& e : fs::directory_iterator(kProblems)) {
    if (e.path().extension() != ".json") continue;
    const json doc = sawopt::read_json_file(e.path());
    if (doc.value("format", "") != "sawopt.problem" || doc.value("version", 1) != 2) continue;
    out.push_back({e.path().stem().string(), e.path(), kProblems / "postures" / e.path().filename()});
  }
  std::sort(out.begin(), out.end(), [](const Bundled& a, const Bundled& b) { return a.name < b.name; });
  return out;
}

// The effective mass at C along n of the tool alone, free in space (docs/model.md):
// 1 / (1/m + (r x n)^T I_W^-1 (r x n)), r from the tool's centre of mass to C.
double free_tool_effective_mass(const SpatialModel& model, const SpatialEvaluation& e) {
  const sawopt::SpatialTool& tool = model.problem().tool;
  const Eigen::Vector3d p_W_com = e.p_WT + e.R_WT * tool.p_Tcom;
  const Eigen::Matrix3d I_W = e.R_WT * tool.inertia.matrix() * e.R_WT.transpose();
  const Eigen::Vector3d rxn = (e.p_WC - p_W_com).cross(model.n_W());
  return 1.0 / (1.0 / tool.mass + rxn.dot(I_W.ldlt().solve(rxn)));
}

bool within_limits(const SpatialModel& model, const Eigen::VectorXd& q) {
  for (int a = 0; a < model.num_arms(); ++a) {
    for (int k = 0; k < model.num_joints(a); ++k) {
      if (!model.problem().arms[a].joints[k].limits.contains(q[model.joint_offset(a) + k])) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

TEST_CASE("spatial problems: each bundled version-2 problem evaluates at its posture") {
  const std::vector<Bundled> all = bundled_spatial();
  CHECK(all.size() >= 3);
  for (const Bundled& b : all) {
    CAPTURE(b.name);
    REQUIRE(fs::exists(b.posture));
    const SpatialModel model(sawopt::load_spatial_problem(b.problem));
    const sawopt::Posture posture = sawopt::load_spatial_posture(b.posture, model.problem());
    CHECK(within_limits(model, posture.q));
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, posture.q, posture.blade);
    CHECK(e.status == EvalStatus::ok);
    CHECK(e.closure_residual < 1e-10);  // the format's tolerance is 1e-6; these are exact
    CHECK(e.F_imp > 0);
    CHECK(std::isfinite(e.w_ii));
    // F_imp = (1 + e) speed / (n^T A n + c), the effective mass 1 / (n^T A n).
    const sawopt::SpatialTask& task = model.problem().task;
    const double expected = (1 + task.restitution) * task.speed /
                            (1 / e.effective_mass + model.chip_term());
    CHECK(e.F_imp == doctest::Approx(expected).epsilon(1e-12));
    CHECK(e.effective_mass == doctest::Approx(1 / model.n_W().dot(e.A_W * model.n_W())).epsilon(1e-12));
    // Arms holding the tool add mass and constraints: the effective mass is at least the
    // free tool's at the same point (Gauss: constraints and inertia only raise it).
    CHECK(e.effective_mass >= free_tool_effective_mass(model, e) * (1 - 1e-12));
    // The stance asked for: the blade (the tool's x axis, along the tooth line) level and
    // along the stroke, the saw's back up; the tool in front of the body at waist to chest
    // height (people) or above the floor (robots).
    const Eigen::Vector3d blade_W = e.R_WT.col(0);
    CHECK(std::abs(blade_W.z()) < 1e-9);
    CHECK(blade_W.cross(model.n_W()).norm() < 1e-9);
    CHECK(e.R_WT.col(2).z() > 1 - 1e-9);
    const bool people = model.problem().arms[0].joints.size() == 7;
    if (people) {
      for (int a = 0; a < model.num_arms(); ++a) {
        const double hand_z = e.p_W_grasps(2, a);  // the wrist centre
        CHECK(hand_z > 0.9);
        CHECK(hand_z < 1.35);
        // in front of the person: along the way the thorax faces (its X axis)
        const sawopt::Pose& base = model.problem().arms[a].base;
        const Eigen::Vector3d forward = sawopt::rotation_from_rpy(base.rpy).col(0);
        CHECK((e.p_W_grasps.col(a) - base.xyz).dot(forward) > 0.15);
      }
    } else {
      CHECK(e.p_WC.z() > 0.2);
    }
    // The command says the same.
    const auto validated =
        run_cli({"validate", b.problem.string(), "--posture", b.posture.string()}, kProblems);
    CHECK(validated.code == 0);
    CHECK(validated.out.find("a feasible posture that closes") != std::string::npos);
    const auto evaluated =
        run_cli({"evaluate", b.problem.string(), "--posture", b.posture.string()}, kProblems);
    REQUIRE(evaluated.code == 0);
    const json doc = json::parse(evaluated.out);
    CHECK(doc.at("F_imp").get<double>() == doctest::Approx(e.F_imp).epsilon(1e-12));
    CHECK(doc.at("feasible") == true);
    CHECK(doc.at("violations").empty());
  }
}

TEST_CASE("spatial problems: the bundled closed chains close again from perturbed postures") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  int chains = 0;
  for (const Bundled& b : bundled_spatial()) {
    const SpatialModel model(sawopt::load_spatial_problem(b.problem));
    if (model.num_arms() < 2) continue;
    CAPTURE(b.name);
    ++chains;
    const sawopt::Posture posture = sawopt::load_spatial_posture(b.posture, model.problem());
    SpatialData data(model);
    const double F_bundled = sawopt::evaluate(model, data, posture.q, posture.blade).F_imp;
    Eigen::VectorXd q = posture.q;
    for (int i = model.num_joints(0); i < q.size(); ++i) q[i] += u(rng);
    REQUIRE(sawopt::evaluate(model, data, q, posture.blade).closure_residual > 1e-3);
    const sawopt::SpatialClosureResult r = sawopt::close_spatial_posture(model, data, q);
    CHECK(r.converged);
    CHECK(r.residual < 1e-10);
    CHECK(within_limits(model, q));
    const SpatialEvaluation& e = sawopt::evaluate(model, data, q, posture.blade);
    CHECK(e.status == EvalStatus::ok);
    CHECK(e.F_imp > 0);
    // An arm of 6 joints has isolated solutions: it is back on the bundled posture, and the
    // blow is the same. (A 7-joint arm lands elsewhere on its self-motion.)
    bool redundant = false;
    for (int a = 1; a < model.num_arms(); ++a) redundant = redundant || model.num_joints(a) > 6;
    if (!redundant) {
      CHECK((q - posture.q).cwiseAbs().maxCoeff() < 1e-8);
      CHECK(e.F_imp == doctest::Approx(F_bundled).epsilon(1e-8));
    }
  }
  CHECK(chains >= 2);
}

TEST_CASE("spatial problems: the robots' armature is the PUMA 560's reflected rotor inertia") {
  sawopt::SpatialProblem p = sawopt::load_spatial_problem(kProblems / "dual-robot-saw-3d.json");
  // Corke and Armstrong-Helouvry (1994), via Corke's Puma560 model: motor inertia Jm
  // (kg m^2) and gear ratio G per joint; reflected inertia Jm G^2 (docs/sources.md).
  const double Jm[6] = {200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6};
  const double G[6] = {-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686};
  REQUIRE(p.arms.size() == 2);
  for (const sawopt::SpatialArm& arm : p.arms) {
    REQUIRE(arm.joints.size() == 6);
    for (int k = 0; k < 6; ++k) {
      CAPTURE(arm.joints[k].name);
      CHECK(arm.joints[k].armature == doctest::Approx(Jm[k] * G[k] * G[k]).epsilon(1e-5));
    }
  }
  // More inertia at the joints can only raise the effective mass (a motion's kinetic
  // energy grows with every inertia added): without the armature it is lower, with twice
  // the armature higher, at the same posture.
  const sawopt::Posture posture =
      sawopt::load_spatial_posture(kProblems / "postures" / "dual-robot-saw-3d.json", p);
  auto effective_mass = [&](double scale) {
    sawopt::SpatialProblem scaled = p;
    for (sawopt::SpatialArm& arm : scaled.arms) {
      for (sawopt::SpatialJoint& j : arm.joints) j.armature *= scale;
    }
    const SpatialModel model(scaled);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, posture.q, posture.blade);
    REQUIRE(e.status == EvalStatus::ok);
    return e.effective_mass;
  };
  const double none = effective_mass(0), bundled = effective_mass(1), doubled = effective_mass(2);
  CHECK(none < bundled);
  CHECK(bundled < doubled);
}

TEST_CASE("spatial problems: the human arms carry de Leva's segments for a 73 kg man") {
  for (const char* name : {"human-arm-saw", "crosscut-two-people"}) {
    CAPTURE(name);
    const sawopt::SpatialProblem p =
        sawopt::load_spatial_problem(kProblems / (std::string(name) + ".json"));
    for (const sawopt::SpatialArm& arm : p.arms) {
      REQUIRE(arm.links.size() == 7);
      double mass = 0;
      for (const sawopt::SpatialLink& l : arm.links) mass += l.mass;
      // de Leva (1996), male: upper arm 0.0271, forearm 0.0162, hand 0.0061 of body mass.
      CHECK(mass == doctest::Approx((0.0271 + 0.0162 + 0.0061) * 73.0).epsilon(1e-6));
      CHECK(arm.links[2].mass == doctest::Approx(0.0271 * 73.0).epsilon(1e-6));
      // The upper arm's moment about the flexion axis (Z): m (0.285 x 0.2817)^2.
      CHECK(arm.links[2].inertia.izz ==
            doctest::Approx(0.0271 * 73.0 * std::pow(0.285 * 0.2817, 2)).epsilon(1e-6));
      // The elbow sits one upper-arm length (0.2817 m) below the shoulder, the wrist one
      // forearm length (0.2689 m) below the elbow, at the anatomical position.
      CHECK(arm.joints[3].origin.xyz.isApprox(Eigen::Vector3d(0, -0.2817, 0)));
      CHECK(arm.joints[5].origin.xyz.isApprox(Eigen::Vector3d(0, -0.2689, 0)));
    }
  }
}
