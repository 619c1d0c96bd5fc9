#pragma once
// Spatial (3-D) arms holding one tool: the problem as plain data, the immutable
// SpatialModel, and evaluate() of one posture (docs/model.md, Spatial arms).
//
// Frames: W is the world (right-handed); B_a arm a's base frame; J_k joint k's frame; L_k
// link k's frame (J_k turned by q_k about the joint's axis); T the tool frame. A Pose is a
// frame's placement in its parent frame, URDF's convention: R = Rz(yaw) Ry(pitch) Rx(roll)
// about fixed axes, then the translation xyz. Lengths in m, masses in kg, inertias in
// kg m^2, angles in rad, impulses in N s, moment impulses in N m s.
//
// Arm a is a serial chain of revolute joints: joint 0 sits at `origin` in the base frame
// B_a (itself `base` in W), joint k at `origin` in link k-1's frame. Its last link is
// welded to the tool: `grasp` is the pose of the last link's frame in T. The tool's pose
// follows from arm 0; every other arm must reach the same pose (closure).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/problem.hpp"

namespace sawopt {

/// A frame's placement in its parent: rotation R = Rz(rpy[2]) Ry(rpy[1]) Rx(rpy[0]), then
/// the translation xyz (m, in the parent's axes).
struct Pose {
  Eigen::Vector3d xyz{0, 0, 0};
  Eigen::Vector3d rpy{0, 0, 0};  ///< roll, pitch, yaw (rad)
};

/// The rotation matrix of `rpy` (URDF: Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

/// An inertia tensor about a centre of mass, in a body's axes (kg m^2), as URDF writes it.
struct RotationalInertia {
  double ixx = 0, ixy = 0, ixz = 0, iyy = 0, iyz = 0, izz = 0;
  Eigen::Matrix3d matrix() const;
};

struct SpatialJoint {
  std::string name;
  Pose origin;                       ///< J_k in L_{k-1} (k = 0: in the base frame B_a)
  Eigen::Vector3d axis{0, 0, 1};     ///< unit, in J_k (= in L_k)
  Interval limits;                   ///< rad, lo <= hi
  std::optional<double> max_rate;    ///< rad/s, > 0; nullopt: unbounded
  double armature = 0;               ///< kg m^2 >= 0, added to the joint-space inertia's diagonal
};

struct SpatialLink {
  std::string name;
  double mass = 0;                   ///< kg >= 0 (0: a massless frame)
  Eigen::Vector3d p_Lcom{0, 0, 0};   ///< centre of mass in L_k (m)
  RotationalInertia inertia;         ///< about the centre of mass, in L_k's axes
};

struct SpatialArm {
  std::string name;                  ///< unique among the arms
  Pose base;                         ///< B_a in W
  std::vector<SpatialJoint> joints;  ///< at least one
  std::vector<SpatialLink> links;    ///< links[k] is moved by joints[k]; as many as joints
  Pose grasp;                        ///< the last link's frame in T
};

struct SpatialTool {
  std::string name;
  double mass = 0;                   ///< kg > 0
  Eigen::Vector3d p_Tcom{0, 0, 0};   ///< centre of mass in T (m)
  RotationalInertia inertia;         ///< about the centre of mass, in T's axes; positive definite
  Eigen::Vector3d p_T_blade_from{0, 0, 0};  ///< blade start in T (s = 0)
  Eigen::Vector3d p_T_blade_to{0, 0, 0};    ///< blade end in T (s = 1); differs from the start
};

/// The chip: a body on a revolute fracture hinge (docs/model.md, Spatial arms).
struct SpatialChip {
  double inertia = 0;                ///< kg m^2 about the hinge, > 0
  Eigen::Vector3d axis_W{0, 0, 1};   ///< hinge axis a, unit, in W
  Eigen::Vector3d r_W{0, 0, 0};      ///< lever r: from the hinge axis to C, in W (m)
};

struct SpatialTask {
  Eigen::Vector3d n_W{1, 0, 0};      ///< cutting direction in W, non-zero (normalised by the model)
  double speed = 0;                  ///< m/s along n just before impact, > 0
  double restitution = 0;            ///< e in [0, 1]
  std::optional<SpatialChip> chip;   ///< nullopt: a rigid object
};

struct SpatialProblem {
  std::string name;
  std::string description;
  std::vector<SpatialArm> arms;      ///< at least one; two or more make a closed chain
  SpatialTool tool;
  SpatialTask task;
  std::string source;                ///< the file it was read from, for messages

  int num_joints() const {
    int n = 0;
    for (const auto& a : arms) n += static_cast<int>(a.joints.size());
    return n;
  }
};

/// Every semantic rule of a spatial problem: at least one arm; len(links) == len(joints)
/// >= 1; non-empty names, arm names unique, joint names unique within their arm; every
/// number finite; joint axes and the chip axis unit (within 1e-6); limits ordered; max_rate
/// > 0; armature >= 0; link masses >= 0, the tool's > 0; inertia tensors positive
/// semi-definite (the tool's definite) with principal moments obeying the triangle
/// inequality; a blade of non-zero length; a non-zero direction; speed > 0; restitution in
/// [0, 1]; chip inertia > 0. One Diagnostic per broken rule, at the JSON pointer of the
/// field ("/arms/0/joints/1/axis: must be a unit vector, got norm 2").
std::vector<Diagnostic> validate_spatial_problem(const SpatialProblem& problem);

/// The immutable spatial model, built once and shared read-only by every thread.
class SpatialModel {
 public:
  /// Validates `problem` (validate_spatial_problem) and throws InputError with every
  /// diagnostic if it breaks a rule. Axes and the direction are stored normalised. Finds
  /// the welds' redundancy once, from the rank of the weld constraints at generic postures.
  explicit SpatialModel(SpatialProblem problem);

  const SpatialProblem& problem() const { return problem_; }
  int num_arms() const { return static_cast<int>(problem_.arms.size()); }
  /// All joints of all arms (the size of a posture's q).
  int num_joints() const { return num_joints_; }
  int num_joints(int arm) const { return static_cast<int>(problem_.arms[arm].joints.size()); }
  /// Index of arm a's first joint in q.
  int joint_offset(int arm) const { return joint_offset_[arm]; }
  int max_joints() const { return max_joints_; }
  /// "arm/joint" for joint i of q.
  const std::string& joint_label(int i) const { return joint_label_[i]; }

  /// Unit cutting direction n in W.
  const Eigen::Vector3d& n_W() const { return problem_.task.n_W; }
  /// The chip term c = (a . (r x n))^2 / I_c (0 for a rigid object).
  double chip_term() const { return chip_term_; }
  /// (1 + e) speed, the numerator of F_imp.
  double impulse_numerator() const { return impulse_numerator_; }
  /// Weld rows that are redundant at generic postures (6 x arms minus the welds' generic
  /// rank); 0 for one arm.
  int redundant_constraints() const { return redundant_constraints_; }

  /// Precomputed placements: R and p of each pose, and the grasp's inverse.
  struct Frame {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
  };
  const Frame& base(int arm) const { return base_[arm]; }
  const Frame& joint_origin(int i) const { return joint_origin_[i]; }  ///< i: index in q
  const Frame& grasp(int arm) const { return grasp_[arm]; }            ///< last link in T
  const Eigen::Matrix3d& link_inertia(int i) const { return link_inertia_[i]; }  ///< in L_i
  const Eigen::Matrix3d& tool_inertia() const { return tool_inertia_; }          ///< in T

 private:
  SpatialProblem problem_;
  int num_joints_ = 0;
  int max_joints_ = 0;
  std::vector<int> joint_offset_;
  std::vector<std::string> joint_label_;
  std::vector<Frame> base_, joint_origin_, grasp_;
  std::vector<Eigen::Matrix3d> link_inertia_;
  Eigen::Matrix3d tool_inertia_ = Eigen::Matrix3d::Zero();
  double chip_term_ = 0;
  double impulse_numerator_ = 0;
  int redundant_constraints_ = 0;
};

/// Everything evaluate() computes for one posture. Sized once by its SpatialData; valid
/// after evaluate() until the next call with the same SpatialData. J = num_joints(),
/// N = num_arms(). Joint and grasp impulses: what the proximal body exerts on the distal
/// body (at a grasp: the last link on the tool), force in N s and moment in N m s about
/// the joint's origin (the last link frame's origin for a grasp), both in W.
struct SpatialEvaluation {
  EvalStatus status = EvalStatus::ok;
  double F_imp = 0;            ///< N s, magnitude of the impulse on the work
  double effective_mass = 0;   ///< kg, 1 / (n^T A n), chip excluded
  double w_ii = 0;             ///< sqrt(det(S_F^T S_F))
  /// Weld rows found redundant at this posture (6N minus the welds' rank here); more than
  /// SpatialModel::redundant_constraints() makes the posture singular.
  int redundant_constraints = 0;
  double closure_residual = 0; ///< largest arm-to-tool mismatch (m or rad); 0 for one arm
  Eigen::Vector3d p_WC{0, 0, 0};      ///< contact point in W (m)
  Eigen::Vector3d p_WT{0, 0, 0};      ///< tool frame origin in W (m), from arm 0
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();  ///< tool orientation, from arm 0
  Eigen::Vector3d F_ext_W{0, 0, 0};   ///< impulse on the tool at C, -F_imp n (N s)
  Eigen::Matrix3d A_W = Eigen::Matrix3d::Zero();  ///< contact mobility: dv_C = A F (1/kg)
  Eigen::Matrix<double, Eigen::Dynamic, 3> S_F;   ///< 3J x 3: joint forces per unit F_ext
  Eigen::Matrix<double, Eigen::Dynamic, 3> S_M;   ///< 3J x 3: joint moments per unit F_ext (m)
  Eigen::Matrix3Xd joint_forces_W;    ///< 3 x J: S_F F_ext (N s)
  Eigen::Matrix3Xd joint_moments_W;   ///< 3 x J: S_M F_ext (N m s), about each joint's origin
  Eigen::Matrix3Xd p_W_joints;        ///< 3 x J: each joint's origin in W (m)
  Eigen::Matrix3Xd axes_W;            ///< 3 x J: each joint's unit axis in W
  Eigen::Matrix3Xd grasp_forces_W;    ///< 3 x N: last link on tool (N s)
  Eigen::Matrix3Xd grasp_moments_W;   ///< 3 x N: about the last link frame's origin (N m s)
  Eigen::Matrix3Xd p_W_grasps;        ///< 3 x N: each last link frame's origin in W (m)
  Eigen::VectorXd joint_rate_jump;    ///< J: the jump of every joint rate (rad/s)
  Eigen::Vector3d tool_velocity_jump_W{0, 0, 0};  ///< jump of the tool's com velocity (m/s)
  Eigen::Vector3d tool_angular_velocity_jump_W{0, 0, 0};  ///< (rad/s)
};

/// Per-evaluation scratch (one per thread), sized once from a model. Fits every model with
/// the same number of joints in every arm.
class SpatialData {
 public:
  explicit SpatialData(const SpatialModel& model);
  ~SpatialData();
  SpatialData(SpatialData&&) noexcept;
  SpatialData& operator=(SpatialData&&) noexcept;

  SpatialEvaluation result;
  struct Scratch;  // defined in the implementation
  Scratch& scratch() { return *scratch_; }

  bool fits(const SpatialModel& model) const noexcept {
    if (scratch_ == nullptr || static_cast<int>(joints_per_arm_.size()) != model.num_arms()) {
      return false;
    }
    for (int a = 0; a < model.num_arms(); ++a) {
      if (joints_per_arm_[a] != model.num_joints(a)) return false;
    }
    return true;
  }
  const std::vector<int>& joints_per_arm() const noexcept { return joints_per_arm_; }

 private:
  Scratch* scratch_ = nullptr;
  std::vector<int> joints_per_arm_;
};

/// Evaluates posture (q, s): q holds every joint angle (arm then joint order, rad), s the
/// blade fraction in [0, 1]. Returns data.result.
///
/// Checks its arguments first and throws ArgumentError on a wrong one: q must have
/// num_joints() entries, all finite; s finite and in [0, 1]; `data` must fit `model`.
/// Beyond those checks it never throws: a posture that does not close (status not_closed)
/// or a singular one (status singular: the welds lose rank beyond the model's redundancy,
/// the mechanism's reduced inertia is singular, or n^T A n is below 1e-12 of the free
/// tool's) is reported in result.status, and then only the kinematic fields are meaningful.
const SpatialEvaluation& evaluate(const SpatialModel& model, SpatialData& data,
                                  const Eigen::Ref<const Eigen::VectorXd>& q, double s);

}  // namespace sawopt
