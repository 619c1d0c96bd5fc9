// The spatial kernel (spatial.hpp) against Orocos KDL, a rigid-body library that shares no
// code with it: KDL's chains, forward kinematics, Jacobians and joint-space inertia
// (composite rigid bodies), the impact assembled here from them. Two routes:
//   - one arm, the tool welded into its chain as a last fixed segment: the contact
//     mobility A = J_C M^-1 J_C^T (linear rows of KDL's Jacobian moved to C), the joint-rate
//     jump M^-1 J_C^T F_ext, the tool's twist from its own Jacobian and the grasp impulse
//     from the tool's momentum balance (KDL's spatial inertia times that twist);
//   - any number of arms on one tool: the KKT system
//         [ M   G^T ] [ du ]   [ B^T F ]
//         [ G   0   ] [ mu ] = [   0   ]
//     in the coordinates (every joint rate, the tool's centre-of-mass velocity and angular
//     velocity in W), M = blkdiag(KDL's M_a, m_T I, R_WT I_T R_WT^T), each weld 6 rows
//     "arm a's last-link twist (KDL's Jacobian at that frame's origin P_a) equals the
//     tool's twist there", solved by a complete orthogonal decomposition: where welds are
//     redundant it returns the least-norm multipliers; mu_a is the impulse of arm a's last
//     link on the tool (force, then moment about P_a).
// Armature is KDL's own rotor inertia of a joint (Joint's `inertia`, added by JntToMass to
// the diagonal). A URDF arm's chain is also built straight from urdfdom's parse, one KDL
// segment per URDF joint (fixed joints as fixed segments, each inertia where the URDF puts
// it), so that load_urdf_arm's merging of fixed bodies is checked too. Compiled only where
// CMake finds KDL (tests/CMakeLists.txt).

#ifndef SAWOPT_HAVE_KDL
#error "test_spatial_kdl.cpp needs Orocos KDL: tests/CMakeLists.txt compiles it only where it finds it"
#endif

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "reference/random_problems.hpp"
#include "reference/spatial_random.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "test_saw.hpp"
#include "tolerance.hpp"
#include "sawopt/urdf.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using sawopt::EvalStatus;
using sawopt::SpatialData;
using sawopt::SpatialEvaluation;
using sawopt::SpatialModel;
using sawopt::SpatialProblem;
namespace ref = sawopt::reference;

using sawopt::testing::close;  // relative, entry by entry (tolerance.hpp)

// ---- sawopt's data as KDL's ------------------------------------------------------------

KDL::Vector kdl(const Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
Vector3d eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }
Matrix3d eigen(const KDL::Rotation& R) {
  Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
  return m;
}
Matrix3d skew(const Vector3d& v) {
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// KDL::Rotation::RPY is URDF's: about fixed X (roll), then Y (pitch), then Z (yaw).
KDL::Frame frame(const sawopt::Pose& pose) {
  return KDL::Frame(KDL::Rotation::RPY(pose.rpy.x(), pose.rpy.y(), pose.rpy.z()), kdl(pose.xyz));
}

// KDL's RotationalInertia takes (Ixx, Iyy, Izz, Ixy, Ixz, Iyz), about the centre of mass;
// RigidBodyInertia(m, c, I_c) takes the centre of mass c from the segment's tip frame and
// that inertia about c, in the tip frame's axes.
KDL::RigidBodyInertia inertia(double mass, const Vector3d& p_com, const sawopt::RotationalInertia& I) {
  return KDL::RigidBodyInertia(mass, kdl(p_com),
                               KDL::RotationalInertia(I.ixx, I.iyy, I.izz, I.ixy, I.ixz, I.iyz));
}

// Arm a as a KDL chain rooted in W: a fixed segment to its base frame, then one segment per
// joint. A segment's pose is joint.pose(q) * f_tip with the joint about an axis through
// `origin`, both in the segment's root frame (the previous tip). With origin = the joint
// frame's position in L_{k-1}, axis = that frame's rotation times the joint's axis, and
// f_tip = the joint frame, the tip frame is J_k turned by q_k about its axis: L_k. Each
// link's inertia is given in its tip frame L_k. With `with_tool`, the tool follows as a
// fixed segment whose tip is T (L_last -> T is the grasp's inverse).
KDL::Chain chain_of(const SpatialProblem& p, int a, bool with_tool) {
  const sawopt::SpatialArm& arm = p.arms[a];
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(arm.name + "/base", KDL::Joint(KDL::Joint::Fixed), frame(arm.base)));
  for (std::size_t k = 0; k < arm.joints.size(); ++k) {
    const sawopt::SpatialJoint& joint = arm.joints[k];
    const sawopt::SpatialLink& link = arm.links[k];
    const KDL::Frame origin = frame(joint.origin);
    const KDL::Joint kdl_joint(joint.name, origin.p, origin.M * kdl(joint.axis), KDL::Joint::RotAxis,
                               1.0, 0.0, joint.armature);
    chain.addSegment(KDL::Segment(link.name, kdl_joint, origin, inertia(link.mass, link.p_Lcom, link.inertia)));
  }
  if (with_tool) {
    chain.addSegment(KDL::Segment(p.tool.name, KDL::Joint(KDL::Joint::Fixed), frame(arm.grasp).Inverse(),
                                  inertia(p.tool.mass, p.tool.p_Tcom, p.tool.inertia)));
  }
  return chain;
}

// The chain from `base_link` to `tip_link` of a URDF file, one segment per URDF joint, as
// ROS's kdl_parser builds it: the joint's axis through its origin in the parent link's
// frame, f_tip its origin, the child link's <inertial> turned from its origin's axes into
// the link's; then, with `tool`, T as a fixed segment after tip_link (tip_link in T is
// `tip_in_T`). Rooted in W by a first fixed segment to base_link's pose `base`.
KDL::Chain chain_from_urdf(const fs::path& file, const std::string& base_link,
                           const std::string& tip_link, const sawopt::Pose& base,
                           const std::map<std::string, double>& armature,
                           const sawopt::SpatialTool* tool, const sawopt::Pose& tip_in_T) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(file.string());
  REQUIRE(model != nullptr);
  std::vector<urdf::LinkConstSharedPtr> path;  // tip_link up to (not including) base_link
  for (urdf::LinkConstSharedPtr link = model->getLink(tip_link); link->name != base_link;
       link = link->getParent()) {
    REQUIRE(link->parent_joint != nullptr);
    path.insert(path.begin(), link);
  }
  auto to_kdl = [](const urdf::Pose& pose) {
    const urdf::Rotation& r = pose.rotation;
    return KDL::Frame(KDL::Rotation::Quaternion(r.x, r.y, r.z, r.w),
                      KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
  };
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(base_link, KDL::Joint(KDL::Joint::Fixed), frame(base)));
  for (const urdf::LinkConstSharedPtr& link : path) {
    const urdf::Joint& joint = *link->parent_joint;
    const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
    KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
      const auto it = armature.find(joint.name);
      kdl_joint = KDL::Joint(joint.name, origin.p, origin.M * axis, KDL::Joint::RotAxis, 1.0, 0.0,
                             it == armature.end() ? 0.0 : it->second);
    } else {
      REQUIRE(joint.type == urdf::Joint::FIXED);
    }
    KDL::RigidBodyInertia I = KDL::RigidBodyInertia::Zero();
    if (const urdf::InertialSharedPtr& in = link->inertial) {
      const KDL::Frame X_L_inertial = to_kdl(in->origin);
      // The tensor in the <inertial> origin's axes, turned into the link's (about the com).
      const KDL::RigidBodyInertia turned =
          X_L_inertial.M * KDL::RigidBodyInertia(0, KDL::Vector::Zero(),
                                                 KDL::RotationalInertia(in->ixx, in->iyy, in->izz,
                                                                        in->ixy, in->ixz, in->iyz));
      I = KDL::RigidBodyInertia(in->mass, X_L_inertial.p, turned.getRotationalInertia());
    }
    chain.addSegment(KDL::Segment(link->name, kdl_joint, origin, I));
  }
  if (tool != nullptr) {
    chain.addSegment(KDL::Segment(tool->name, KDL::Joint(KDL::Joint::Fixed), frame(tip_in_T).Inverse(),
                                  inertia(tool->mass, tool->p_Tcom, tool->inertia)));
  }
  return chain;
}

KDL::JntArray joints_of(const VectorXd& q, int offset, int count) {
  KDL::JntArray j(count);
  j.data = q.segment(offset, count);
  return j;
}

// KDL's solvers take "the first `segments` segments"; this many end at the last moving
// joint's link (the last link frame, whose origin P the grasp impulses are about).
int segments_to_last_link(const KDL::Chain& chain) {
  int count = 0;
  for (unsigned int i = 0; i < chain.getNrOfSegments(); ++i) {
    if (chain.getSegment(i).getJoint().getType() != KDL::Joint::Fixed) count = static_cast<int>(i) + 1;
  }
  return count;
}

// One problem as KDL chains: each arm's without the tool, and arm 0's with it.
struct Chains {
  std::vector<KDL::Chain> arms;
  KDL::Chain arm0_with_tool;
};
Chains chains_of(const SpatialProblem& p) {
  Chains c;
  for (std::size_t a = 0; a < p.arms.size(); ++a) c.arms.push_back(chain_of(p, static_cast<int>(a), false));
  c.arm0_with_tool = chain_of(p, 0, true);
  return c;
}

// What either route gives, in sawopt's names.
struct KdlImpact {
  bool singular = false;
  double F_imp = 0, effective_mass = 0;
  Matrix3d A_W = Matrix3d::Zero();
  VectorXd joint_rate_jump;
  Vector3d tool_velocity_jump_W = Vector3d::Zero(), tool_angular_velocity_jump_W = Vector3d::Zero();
  Eigen::Matrix3Xd grasp_forces_W, grasp_moments_W;
};

struct Contact {
  KDL::Frame X_WT;     // the tool frame, from arm 0's chain
  Vector3d p_WC;       // contact point
  Vector3d p_Wcom;     // the tool's centre of mass
  Vector3d n_W;        // unit cutting direction
  double numerator;    // (1 + e) speed
  double chip;         // (a . (r x n))^2 / I_c, 0 for a rigid object
};

Contact contact_of(const SpatialProblem& p, const KDL::Chain& arm0_with_tool, const VectorXd& q, double s) {
  Contact c;
  KDL::ChainFkSolverPos_recursive fk(arm0_with_tool);
  REQUIRE(fk.JntToCart(joints_of(q, 0, static_cast<int>(arm0_with_tool.getNrOfJoints())), c.X_WT) >= 0);
  const Vector3d p_TC = p.tool.p_T_blade_from + s * (p.tool.p_T_blade_to - p.tool.p_T_blade_from);
  c.p_WC = eigen(c.X_WT * kdl(p_TC));
  c.p_Wcom = eigen(c.X_WT * kdl(p.tool.p_Tcom));
  c.n_W = p.task.n_W.normalized();
  c.numerator = (1 + p.task.restitution) * p.task.speed;
  c.chip = 0;
  if (p.task.chip) {
    const double lever = p.task.chip->axis_W.normalized().dot(p.task.chip->r_W.cross(c.n_W));
    c.chip = lever * lever / p.task.chip->inertia;
  }
  return c;
}

// One arm, the tool in its chain: A = J_C M^-1 J_C^T with J_C the linear rows of KDL's
// Jacobian moved from T's origin to C. `singular` when M is not safely invertible.
KdlImpact single_arm(const SpatialProblem& p, const KDL::Chain& chain, const VectorXd& q, double s) {
  REQUIRE(p.arms.size() == 1);
  const Contact c = contact_of(p, chain, q, s);
  const int n = static_cast<int>(chain.getNrOfJoints());
  REQUIRE(n == q.size());
  const KDL::JntArray jq = joints_of(q, 0, n);
  KDL::ChainDynParam dynamics(chain, KDL::Vector(0, 0, -9.81));
  KDL::JntSpaceInertiaMatrix H(n);
  REQUIRE(dynamics.JntToMass(jq, H) >= 0);
  KDL::ChainJntToJacSolver jacobian(chain);
  KDL::Jacobian J_T(n);
  REQUIRE(jacobian.JntToJac(jq, J_T) >= 0);  // at T's origin, in W
  KDL::Jacobian J_C = J_T;
  J_C.changeRefPoint(kdl(c.p_WC) - c.X_WT.p);

  KdlImpact r;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(H.data);
  if (eig.eigenvalues().minCoeff() < 1e-9 * eig.eigenvalues().maxCoeff()) {
    r.singular = true;
    return r;
  }
  const Eigen::LDLT<MatrixXd> M(H.data);
  const MatrixXd Jv = J_C.data.topRows<3>();
  const MatrixXd Minv_JvT = M.solve(Jv.transpose());
  r.A_W = Jv * Minv_JvT;
  const double nAn = c.n_W.dot(r.A_W * c.n_W);
  r.effective_mass = 1 / nAn;
  r.F_imp = c.numerator / (nAn + c.chip);
  const Vector3d F_ext = -r.F_imp * c.n_W;
  r.joint_rate_jump = Minv_JvT * F_ext;

  // The tool's twist at T's origin, then at W's origin, where KDL's spatial inertia of the
  // tool (moved into W) turns it into the tool's momentum about W's origin.
  const Eigen::Matrix<double, 6, 1> t = J_T.data * r.joint_rate_jump;
  const KDL::Twist twist_T(KDL::Vector(t[0], t[1], t[2]), KDL::Vector(t[3], t[4], t[5]));
  r.tool_angular_velocity_jump_W = eigen(twist_T.rot);
  r.tool_velocity_jump_W = eigen(twist_T.RefPoint(kdl(c.p_Wcom) - c.X_WT.p).vel);
  const KDL::RigidBodyInertia I_W = c.X_WT * inertia(p.tool.mass, p.tool.p_Tcom, p.tool.inertia);
  const KDL::Wrench momentum_O = I_W * twist_T.RefPoint(-c.X_WT.p);
  // The grasp's impulse on the tool and F_ext at C make that momentum: about W's origin
  // first, then moved to the last link frame's origin P.
  const KDL::Wrench ext_O(kdl(F_ext), kdl(c.p_WC) * kdl(F_ext));
  const KDL::Wrench grasp_O = momentum_O - ext_O;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame X_W_last;
  REQUIRE(fk.JntToCart(jq, X_W_last, segments_to_last_link(chain)) >= 0);
  const KDL::Wrench grasp_P = grasp_O.RefPoint(X_W_last.p);
  r.grasp_forces_W = eigen(grasp_P.force);
  r.grasp_moments_W = eigen(grasp_P.torque);
  return r;
}

// Any number of arms: the KKT system of the header comment.
KdlImpact kkt(const SpatialProblem& p, const Chains& chains, const VectorXd& q, double s) {
  const Contact c = contact_of(p, chains.arm0_with_tool, q, s);
  const int arms = static_cast<int>(p.arms.size());
  REQUIRE(static_cast<int>(chains.arms.size()) == arms);
  const int J = static_cast<int>(q.size());
  const int dim = J + 6, rows = 6 * arms;
  const Matrix3d R_WT = eigen(c.X_WT.M);

  MatrixXd K = MatrixXd::Zero(dim + rows, dim + rows);
  int offset = 0;
  for (int a = 0; a < arms; ++a) {
    const KDL::Chain& chain = chains.arms[a];
    const int n = static_cast<int>(chain.getNrOfJoints());
    const KDL::JntArray jq = joints_of(q, offset, n);
    KDL::ChainDynParam dynamics(chain, KDL::Vector(0, 0, -9.81));
    KDL::JntSpaceInertiaMatrix H(n);
    REQUIRE(dynamics.JntToMass(jq, H) >= 0);
    K.block(offset, offset, n, n) = H.data;
    const int segments = segments_to_last_link(chain);
    KDL::ChainJntToJacSolver jacobian(chain);
    KDL::Jacobian J_last(n);  // at the last link frame's origin P_a, in W
    REQUIRE(jacobian.JntToJac(jq, J_last, segments) >= 0);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::Frame X_W_last;
    REQUIRE(fk.JntToCart(jq, X_W_last, segments) >= 0);
    // G_a = [J_last_a, -K_a], K_a the tool's twist at P_a: (v_com + w x r, w), r = P_a - com.
    const Vector3d r = eigen(X_W_last.p) - c.p_Wcom;
    MatrixXd G = MatrixXd::Zero(6, dim);
    G.block(0, offset, 6, n) = J_last.data;
    G.block<3, 3>(0, J) = -Matrix3d::Identity();
    G.block<3, 3>(0, J + 3) = skew(r);
    G.block<3, 3>(3, J + 3) = -Matrix3d::Identity();
    K.block(dim + 6 * a, 0, 6, dim) = G;
    K.block(0, dim + 6 * a, dim, 6) = G.transpose();
    offset += n;
  }
  REQUIRE(offset == J);
  K.block<3, 3>(J, J) = p.tool.mass * Matrix3d::Identity();
  K.block<3, 3>(J + 3, J + 3) = R_WT * p.tool.inertia.matrix() * R_WT.transpose();
  // An impulse F at C: generalized force B^T F = (F, r_C x F) on the tool's coordinates.
  const Vector3d r_C = c.p_WC - c.p_Wcom;
  Eigen::Matrix<double, Eigen::Dynamic, 3> rhs = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(dim + rows, 3);
  rhs.middleRows<3>(J) = Matrix3d::Identity();
  rhs.middleRows<3>(J + 3) = skew(r_C);
  const Eigen::CompleteOrthogonalDecomposition<MatrixXd> solver(K);
  const Eigen::Matrix<double, Eigen::Dynamic, 3> unit = solver.solve(rhs);  // per unit F

  KdlImpact result;
  // dv_C = v_com - r_C x w = B du.
  result.A_W = unit.middleRows<3>(J) - skew(r_C) * unit.middleRows<3>(J + 3);
  const double nAn = c.n_W.dot(result.A_W * c.n_W);
  if (!(nAn > 0)) {
    result.singular = true;
    return result;
  }
  result.effective_mass = 1 / nAn;
  result.F_imp = c.numerator / (nAn + c.chip);
  const VectorXd x = unit * (-result.F_imp * c.n_W);
  result.joint_rate_jump = x.head(J);
  result.tool_velocity_jump_W = x.segment<3>(J);
  result.tool_angular_velocity_jump_W = x.segment<3>(J + 3);
  result.grasp_forces_W.resize(3, arms);
  result.grasp_moments_W.resize(3, arms);
  for (int a = 0; a < arms; ++a) {
    result.grasp_forces_W.col(a) = x.segment<3>(dim + 6 * a);
    result.grasp_moments_W.col(a) = x.segment<3>(dim + 6 * a + 3);
  }
  return result;
}

// Every compared quantity to a relative `tol`, each on its own scale.
void check_impact(const SpatialEvaluation& e, const KdlImpact& k, double tol) {
  CHECK(close(e.F_imp, k.F_imp, tol));
  CHECK(close(e.effective_mass, k.effective_mass, tol));
  CHECK(close(e.A_W, k.A_W, tol, k.A_W.cwiseAbs().maxCoeff()));
  CHECK(close(e.joint_rate_jump, k.joint_rate_jump, tol, k.joint_rate_jump.cwiseAbs().maxCoeff()));
  const double v_scale = std::max(k.tool_velocity_jump_W.norm(), k.tool_angular_velocity_jump_W.norm());
  CHECK(close(e.tool_velocity_jump_W, k.tool_velocity_jump_W, tol, v_scale));
  CHECK(close(e.tool_angular_velocity_jump_W, k.tool_angular_velocity_jump_W, tol, v_scale));
  // Moments on their own scale, or the forces' times 0.1 m where they are smaller (a planar
  // chain's moment impulses are round-off).
  const double f_scale = k.grasp_forces_W.cwiseAbs().maxCoeff();
  CHECK(close(e.grasp_forces_W, k.grasp_forces_W, tol, f_scale));
  CHECK(close(e.grasp_moments_W, k.grasp_moments_W, tol,
              std::max(0.1 * f_scale, k.grasp_moments_W.cwiseAbs().maxCoeff())));
}

// KDL's forward kinematics puts every arm's last link where evaluate() does, and the tool.
void check_kinematics(const Chains& chains, const SpatialEvaluation& e, const VectorXd& q) {
  int offset = 0;
  for (std::size_t a = 0; a < chains.arms.size(); ++a) {
    const KDL::Chain& chain = chains.arms[a];
    const int n = static_cast<int>(chain.getNrOfJoints());
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::Frame X_W_last;
    REQUIRE(fk.JntToCart(joints_of(q, offset, n), X_W_last, segments_to_last_link(chain)) >= 0);
    CHECK(close(e.p_W_grasps.col(static_cast<Eigen::Index>(a)), eigen(X_W_last.p), 1e-12, 1.0));
    offset += n;
  }
  KDL::ChainFkSolverPos_recursive fk(chains.arm0_with_tool);
  KDL::Frame X_WT;
  REQUIRE(fk.JntToCart(joints_of(q, 0, static_cast<int>(chains.arm0_with_tool.getNrOfJoints())), X_WT) >= 0);
  CHECK(close(e.p_WT, eigen(X_WT.p), 1e-12, 1.0));
  CHECK(close(e.R_WT, eigen(X_WT.M), 1e-12, 1.0));
}

double total_mass(const SpatialProblem& p) {
  double m = p.tool.mass;
  for (const auto& arm : p.arms)
    for (const auto& link : arm.links) m += link.mass;
  return m;
}

}  // namespace

TEST_CASE("spatial kdl: evaluate agrees with KDL's dynamics on random mechanisms") {
  std::mt19937_64 rng(4711);
  ref::SpatialRandomOptions options;
  options.armature_probability = 0.3;
  int compared = 0, closed_chains = 0, single = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    CAPTURE(trial);
    const SpatialModel model(c.problem);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const Chains chains = chains_of(c.problem);
    check_kinematics(chains, e, c.q);
    const KdlImpact k = kkt(c.problem, chains, c.q, c.s);
    // Near a singular posture the routes round differently: such draws are not compared.
    if (e.status != EvalStatus::ok || k.singular || k.effective_mass > 1e3 * total_mass(c.problem)) continue;
    ++compared;
    check_impact(e, k, 1e-9);
    if (model.num_arms() == 1) {
      const KdlImpact m = single_arm(c.problem, chains.arm0_with_tool, c.q, c.s);
      if (!m.singular) {
        ++single;
        check_impact(e, m, 1e-9);
      }
    } else {
      ++closed_chains;
    }
  }
  CHECK(compared >= 30);
  CHECK(closed_chains >= 10);
  CHECK(single >= 5);
  MESSAGE("KDL: " << compared << " random mechanisms compared, " << closed_chains
                  << " closed chains, " << single << " single arms by M^-1 too");
}

TEST_CASE("spatial kdl: KDL's rotor inertia is the armature on the joint-space diagonal") {
  // The KKT route takes armature as KDL's Joint inertia: JntToMass must add exactly it.
  std::mt19937_64 rng(8);
  ref::SpatialRandomOptions options;
  options.max_arms = 1;
  options.armature_probability = 1.0;
  const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
  SpatialProblem bare = c.problem;
  VectorXd armature(c.q.size());
  for (std::size_t k = 0; k < bare.arms[0].joints.size(); ++k) {
    armature[static_cast<Eigen::Index>(k)] = bare.arms[0].joints[k].armature;
    bare.arms[0].joints[k].armature = 0;
  }
  REQUIRE(armature.minCoeff() > 0);
  const int n = static_cast<int>(c.q.size());
  const KDL::Chain chain = chain_of(c.problem, 0, true), chain_bare = chain_of(bare, 0, true);
  KDL::ChainDynParam dynamics(chain, KDL::Vector::Zero()), dynamics_bare(chain_bare, KDL::Vector::Zero());
  KDL::JntSpaceInertiaMatrix H(n), H_bare(n);
  REQUIRE(dynamics.JntToMass(joints_of(c.q, 0, n), H) >= 0);
  REQUIRE(dynamics_bare.JntToMass(joints_of(c.q, 0, n), H_bare) >= 0);
  CHECK(close(H.data, H_bare.data + MatrixXd(armature.asDiagonal()), 1e-14, H.data.cwiseAbs().maxCoeff()));
}

TEST_CASE("spatial kdl: a UR5e from its URDF, holding a saw, agrees with KDL") {
  const fs::path file = fs::path(SAWOPT_SOURCE_DIR) / "problems" / "urdf" / "ur5e.urdf";
  // Rotor inertias on two joints, and tool0 off the tool frame's origin.
  std::map<std::string, sawopt::UrdfJointOverride> overrides;
  overrides["elbow_joint"].armature = 0.15;
  overrides["wrist_2_joint"].armature = 0.04;
  const sawopt::Pose tool0_in_T{{-0.04, 0.01, 0.02}, {0.2, -0.1, 0.5}};
  SpatialProblem p = sawopt::test::holding_test_saw(
      sawopt::load_urdf_arm(file, "base_link", "tool0", overrides, tool0_in_T), "ur5e-saw");
  p.task.chip = sawopt::SpatialChip{0.01, Vector3d(0, 0.6, 0.8), {0.02, 0.03, -0.01}};
  const SpatialModel model(p);
  SpatialData data(model);
  // The arm as load_urdf_arm merged it, and straight from urdfdom's parse (fixed joints and
  // the massless frames below wrist_3_link as KDL fixed segments).
  const Chains merged = chains_of(p);
  const std::map<std::string, double> armature{{"elbow_joint", 0.15}, {"wrist_2_joint", 0.04}};
  Chains from_urdf;
  from_urdf.arms.push_back(chain_from_urdf(file, "base_link", "tool0", p.arms[0].base, armature, nullptr, {}));
  from_urdf.arm0_with_tool =
      chain_from_urdf(file, "base_link", "tool0", p.arms[0].base, armature, &p.tool, tool0_in_T);
  REQUIRE(from_urdf.arms[0].getNrOfJoints() == 6);
  CHECK(from_urdf.arms[0].getNrOfSegments() > merged.arms[0].getNrOfSegments());  // fixed ones kept
  std::mt19937_64 rng(55);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), blade(0, 1);
  int compared = 0;
  for (int trial = 0; trial < 10; ++trial) {
    CAPTURE(trial);
    VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = angle(rng);
    const double s = blade(rng);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, q, s);
    REQUIRE(e.status == EvalStatus::ok);
    const Chains* const routes[] = {&merged, &from_urdf};
    for (const Chains* chains : routes) {
      CAPTURE(chains == &from_urdf);
      check_kinematics(*chains, e, q);
      const KdlImpact m = single_arm(p, chains->arm0_with_tool, q, s);
      REQUIRE_FALSE(m.singular);
      check_impact(e, m, 1e-9);
      check_impact(e, kkt(p, *chains, q, s), 1e-9);
    }
    ++compared;
  }
  CHECK(compared == 10);
}

TEST_CASE("spatial kdl: redundant welds of planar closed chains carry their least-norm impulses") {
  // Planar closed chains written in space repeat three out-of-plane weld rows per extra
  // arm; struck out of their plane, the redundant welds carry load, shared as the
  // least-norm multipliers of the KKT system.
  auto compare = [](const SpatialProblem& p, const VectorXd& q, double s) {
    const SpatialModel model(p);
    SpatialData data(model);
    const SpatialEvaluation& e = sawopt::evaluate(model, data, q, s);
    REQUIRE(e.status == EvalStatus::ok);
    REQUIRE(model.redundant_constraints() == 3 * (model.num_arms() - 1));
    const Chains chains = chains_of(p);
    check_kinematics(chains, e, q);
    const KdlImpact k = kkt(p, chains, q, s);
    REQUIRE_FALSE(k.singular);
    check_impact(e, k, 1e-9);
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
      const sawopt::Posture posture = sawopt::load_posture(dir / "postures" / (name + ".json"), planar);
      compare(ref::embed_planar(planar), posture.q, posture.blade);
      ++seen;
    }
    CHECK(seen >= 5);
  }
  SUBCASE("random planar closed chains struck out of their plane") {
    std::mt19937_64 rng(272);
    ref::RandomOptions options;
    options.min_arms = 2;
    for (int trial = 0; trial < 15; ++trial) {
      CAPTURE(trial);
      const ref::RandomCase c = ref::random_case(rng, options);
      SpatialProblem p = ref::embed_planar(c.problem);
      p.task.n_W = Vector3d(p.task.n_W.x(), p.task.n_W.y(), 0.7).normalized();
      compare(p, c.q, c.s);
    }
  }
}
