// The `evaluate` document of a spatial problem (docs/format.md, Spatial problems
// (version 2)); the planar one is report.cpp's.

#include "sawopt/spatial_report.hpp"

#include <cstdio>
#include <string>

#include "physics/check.hpp"
#include "sawopt/error.hpp"
#include "sawopt/feasibility.hpp"

namespace sawopt {

using nlohmann::json;

namespace {

json xyz(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json rows(const Eigen::Matrix<double, Eigen::Dynamic, 3>& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(xyz(m.row(r).transpose()));
  return out;
}

}  // namespace

std::vector<std::string> spatial_violations(const SpatialModel& model,
                                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  detail::check_size("sawopt::spatial_violations", "q", q.size(), model.num_joints(),
                     "the model", "SpatialModel::num_joints()");
  std::vector<std::string> out;
  for (int a = 0; a < model.num_arms(); ++a) {
    const SpatialArm& arm = model.problem().arms[a];
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      const Interval& limits = arm.joints[k].limits;
      if (q[i] < limits.lo - kBoundTolerance || q[i] > limits.hi + kBoundTolerance) {
        out.push_back("joint_limit:" + model.joint_label(i));
      }
    }
  }
  return out;
}

std::vector<Diagnostic> spatial_closure_diagnostics(const SpatialEvaluation& evaluation,
                                                    std::string_view source) {
  char residual[32];
  std::snprintf(residual, sizeof residual, "%.1e", evaluation.closure_residual);
  return {{std::string(source), "/joints",
           std::string("posture does not close: the arms miss the tool pose arm 0 sets by ") +
               residual + " (tolerance 1e-06)"}};
}

json to_json(const SpatialModel& model, const SpatialEvaluation& ev,
             const Eigen::Ref<const Eigen::VectorXd>& q, double s) {
  constexpr const char* kFunction = "sawopt::to_json";
  if (ev.status != EvalStatus::ok) {
    detail::throw_argument(kFunction, std::string("the evaluation's status is ") +
                                          to_string(ev.status) + "; a report needs ok");
  }
  detail::check_size(kFunction, "q", q.size(), model.num_joints(), "the model",
                     "SpatialModel::num_joints()");
  detail::check_all_finite(kFunction, "q", q);
  detail::check_finite(kFunction, "s (blade fraction)", s);
  detail::check_size(kFunction, "evaluation.joint_forces_W", ev.joint_forces_W.cols(),
                     model.num_joints(), "the model", "SpatialModel::num_joints()", "columns");
  detail::check_size(kFunction, "evaluation.grasp_forces_W", ev.grasp_forces_W.cols(),
                     model.num_arms(), "the model", "SpatialModel::num_arms()", "columns");
  const SpatialProblem& pb = model.problem();

  json joints = json::array();
  json posture_joints = json::object();
  for (int a = 0; a < model.num_arms(); ++a) {
    const SpatialArm& arm = pb.arms[a];
    json angles = json::array();
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      angles.push_back(q[i]);
      const Eigen::Vector3d force = ev.joint_forces_W.col(i);
      joints.push_back({{"arm", arm.name},
                        {"joint", arm.joints[k].name},
                        {"angle", q[i]},
                        {"force", xyz(force)},
                        {"moment", xyz(ev.joint_moments_W.col(i))},
                        {"magnitude", force.norm()}});
    }
    posture_joints[arm.name] = std::move(angles);
  }
  json grasps = json::array();
  for (int a = 0; a < model.num_arms(); ++a) {
    const Eigen::Vector3d force = ev.grasp_forces_W.col(a);
    grasps.push_back({{"arm", pb.arms[a].name},
                      {"force", xyz(force)},
                      {"moment", xyz(ev.grasp_moments_W.col(a))},
                      {"magnitude", force.norm()}});
  }
  json rotation = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation.push_back(ev.R_WT(r, c));

  const std::vector<std::string> broken = spatial_violations(model, q);
  return {
      {"format", "sawopt.evaluation"},
      {"version", 2},
      {"problem", pb.name},
      {"posture", {{"joints", std::move(posture_joints)}, {"blade", s}}},
      {"F_imp", ev.F_imp},
      {"w_ii", ev.w_ii},
      {"effective_mass", ev.effective_mass},
      {"contact_point", xyz(ev.p_WC)},
      {"tool_position", xyz(ev.p_WT)},
      {"tool_rotation", std::move(rotation)},
      {"external_impulse", xyz(ev.F_ext_W)},
      {"joint_impulses", std::move(joints)},
      {"grasp_impulses", std::move(grasps)},
      {"redundant_constraints", ev.redundant_constraints},
      {"S_F", rows(ev.S_F)},
      {"S_M", rows(ev.S_M)},
      {"closure_residual", ev.closure_residual},
      {"feasible", broken.empty()},
      {"violations", broken},
  };
}

}  // namespace sawopt
