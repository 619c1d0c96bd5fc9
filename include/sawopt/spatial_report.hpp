#pragma once
// The `evaluate` document of a spatial (version 2) problem (docs/format.md, Spatial
// problems (version 2)), so that a program linking sawopt gets what the `sawopt` command
// writes. Every number in it is finite.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sawopt/error.hpp"
#include "sawopt/spatial.hpp"

namespace sawopt {

/// The joints of posture q outside their limits (within kBoundTolerance), one
/// "joint_limit:ARM/JOINT" each, in arm then joint order. Throws sawopt::ArgumentError
/// unless q has model.num_joints() entries.
std::vector<std::string> spatial_violations(const SpatialModel& model,
                                            const Eigen::Ref<const Eigen::VectorXd>& q);

/// Why a posture evaluated into `evaluation` (status not_closed) does not close, at /joints
/// of the posture file `source`: `q.json: /joints: posture does not close: the arms miss the
/// tool pose arm 0 sets by 3.2e-03 (tolerance 1e-06)` (the largest residual, m or rad).
std::vector<Diagnostic> spatial_closure_diagnostics(const SpatialEvaluation& evaluation,
                                                    std::string_view source);

/// The `evaluate` document for posture (q, s), already evaluated into `evaluation`. Throws
/// sawopt::ArgumentError when evaluation.status is not ok, when q does not have
/// model.num_joints() entries or one is not finite, or s is not finite. The document holds:
///
///   format "sawopt.evaluation", version 2, problem (its name), posture (docs/format.md,
///   Posture file), F_imp (N s), w_ii, effective_mass (kg), contact_point [x, y, z] (p_WC,
///   m), tool_position [x, y, z] (p_WT, m), tool_rotation (R_WT, row-major 3 x 3),
///   external_impulse [x, y, z] (N s), joint_impulses [{arm, joint, angle (rad), force
///   [x, y, z] (N s), moment [x, y, z] (N m s, about the joint's origin), magnitude (of the
///   force)}] in arm then joint order, grasp_impulses [{arm, force, moment (about the last
///   link frame's origin), magnitude}], redundant_constraints, S_F and S_M (3J rows of 3),
///   closure_residual, feasible (no violations) and violations (spatial_violations()), all
///   vectors in W.
nlohmann::json to_json(const SpatialModel& model, const SpatialEvaluation& evaluation,
                       const Eigen::Ref<const Eigen::VectorXd>& q, double s);

}  // namespace sawopt
