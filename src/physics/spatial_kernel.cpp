// The spatial impulse kernel (docs/model.md, Spatial arms): forward kinematics, the tool's
// pose from arm 0 and every other arm's closure residual, the impulsive equations in the
// arms' joint coordinates plus the tool's six, and the joint impulses by Newton-Euler.
//
// Coordinates v = (qdot of every arm, v_Tcom, omega_T): all joint rates, then the tool's
// centre-of-mass velocity and angular velocity in W. M = blkdiag(M_a, m_T I, I_T_W), where
// M_a = sum over arm a's links of J_com^T diag(m, I_W) J_com, plus each joint's armature on
// the diagonal. The weld of arm a (6 rows, linear then angular): arm a's last link and the
// tool have the same twist at P_a, the last link frame's origin:
//     G_a v = J_last_a qdot_a - K_a (v_Tcom, omega_T) = 0,
//     K_a = [I, -[P_a - p_Tcom]x; 0, I]      (the tool's velocity at P_a, and omega_T).
// An impulse F on the tool at C enters as B^T F, B = [0 .. 0, I, -[p_WC - p_Tcom]x].
// The impact:  M dv = B^T F + G^T lambda,  G dv = 0.  G^T lambda puts the wrench
// lambda_a = (force, moment about P_a) on arm a's last link and -lambda_a on the tool, so
// lambda_a is the impulse the tool exerts on the link and -lambda_a the grasp impulse.
// Some links may be massless, so M_a may be singular; the motion is therefore solved on
// the null space of G (Z, from an SVD of G): dv = Z (Z^T M Z)^-1 Z^T B^T F, which is
// unique when Z^T M Z is positive definite (the whole constrained mechanism has mass in
// every direction it can move). The weld impulses solve G^T lambda = M dv - B^T F; where
// the welds are redundant (rank G < 6N) the least-norm solution is taken,
// lambda = pinv(G^T) (M dv - B^T F).
//
// Joint impulses, by Newton-Euler on the bodies beyond joint k of arm a (links k..last):
// the only impulses on them from outside are Lambda_k, which the proximal body exerts
// through joint k, and lambda_a from the tool on the last link, so
//     Lambda_k = (dP_{>=k}, dL_{>=k} about o_k) - (lambda_f, lambda_m + (P_a - o_k) x lambda_f)
// with dP the bodies' linear momentum jump and dL their angular momentum jump about o_k.
// The axis component of Lambda_k's moment is -armature_k dqdot_k (0 without armature): the
// joint's row of M dv = G^T lambda + B^T F says exactly that.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "physics/check.hpp"
#include "physics/spatial_kernel.hpp"
#include "sawopt/spatial.hpp"

namespace sawopt {
namespace {

/// Relative threshold on the eigenvalues of the reduced inertia Z^T M Z.
constexpr double kReducedInertiaTolerance = 1e-12;
/// n^T A n below this times the free tool's makes the effective mass unbounded.
constexpr double kMobilityTolerance = 1e-12;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// The rotation by `angle` about the unit `axis` (Rodrigues).
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Matrix3d K = skew(axis);
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1 - std::cos(angle)) * K * K;
}

}  // namespace

struct SpatialData::Scratch {
  using MatrixX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  // The mechanism's motions at a generic posture, n - rank(G) (declared first: the buffers
  // below are sized from it).
  int free_dim;
  // Per joint (index in q): link frame, joint origin and axis, link com, link inertia in W.
  std::vector<Eigen::Matrix3d> R_W_link, I_W_link;
  Eigen::Matrix3Xd p_W_joint, axis_W, p_W_com;
  // Per arm: the last link frame in W.
  std::vector<Eigen::Matrix3d> R_W_last;
  Eigen::Matrix3Xd p_W_last;
  Eigen::Matrix3d R_WT;
  Eigen::Vector3d p_WT, p_W_Tcom;
  Eigen::Matrix3d I_W_tool;

  // The impulsive equations, sized for the model's generic rank of G (so that evaluate()
  // allocates nothing): n = J + 6 coordinates, 6N weld rows, `free` = n - rank motions.
  Eigen::MatrixXd G, M, B, ZtM, MZ;
  MatrixX3 ZtBt, X, X2, U3, R3, VtR, Lambda3;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  Eigen::HouseholderQR<MatrixX3> qr;
  // Per-link response per unit impulse (3 x 3 each): com velocity and angular velocity.
  std::vector<Eigen::Matrix3d> v_com, omega;

  Scratch(int joints, int arms, int rank)
      : free_dim(std::max(0, joints + 6 - rank)), R_W_link(joints), I_W_link(joints), p_W_joint(3, joints), axis_W(3, joints),
        p_W_com(3, joints), R_W_last(arms), p_W_last(3, arms),
        G(6 * arms, joints + 6), M(joints + 6, joints + 6), B(3, joints + 6),
        ZtM(free_dim, joints + 6), MZ(free_dim, free_dim), ZtBt(free_dim, 3), X(free_dim, 3),
        X2(free_dim, 3), U3(joints + 6, 3), R3(joints + 6, 3), VtR(joints + 6 - free_dim, 3),
        Lambda3(6 * arms, 3),
        svd(6 * arms, joints + 6, Eigen::ComputeFullU | Eigen::ComputeFullV),
        eig(free_dim), qr(3 * joints, 3), v_com(joints), omega(joints) {}
};

SpatialData::SpatialData(const SpatialModel& model)
    : scratch_(new Scratch(model.num_joints(), model.num_arms(),
                           6 * model.num_arms() - model.redundant_constraints())) {
  const int jn = model.num_joints(), arms = model.num_arms();
  for (int a = 0; a < arms; ++a) joints_per_arm_.push_back(model.num_joints(a));
  result.S_F.setZero(3 * jn, 3);
  result.S_M.setZero(3 * jn, 3);
  result.joint_forces_W.setZero(3, jn);
  result.joint_moments_W.setZero(3, jn);
  result.p_W_joints.setZero(3, jn);
  result.axes_W.setZero(3, jn);
  result.grasp_forces_W.setZero(3, arms);
  result.grasp_moments_W.setZero(3, arms);
  result.p_W_grasps.setZero(3, arms);
  result.joint_rate_jump.setZero(jn);
}
SpatialData::~SpatialData() { delete scratch_; }
SpatialData::SpatialData(SpatialData&& other) noexcept
    : result(std::move(other.result)),
      scratch_(std::exchange(other.scratch_, nullptr)),
      joints_per_arm_(std::move(other.joints_per_arm_)) {
  other.joints_per_arm_.clear();
}
SpatialData& SpatialData::operator=(SpatialData&& other) noexcept {
  if (this != &other) {
    delete scratch_;
    result = std::move(other.result);
    scratch_ = std::exchange(other.scratch_, nullptr);
    joints_per_arm_ = std::move(other.joints_per_arm_);
    other.joints_per_arm_.clear();
  }
  return *this;
}

namespace {

using Scratch = SpatialData::Scratch;

// Every arm's frames, and the tool's pose from arm 0: T_W_T = T_W_last0 grasp0^-1.
void forward_kinematics(const SpatialModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                        Scratch& w) {
  const SpatialProblem& p = model.problem();
  for (int a = 0; a < model.num_arms(); ++a) {
    const SpatialArm& arm = p.arms[a];
    Eigen::Matrix3d R = model.base(a).R;
    Eigen::Vector3d o = model.base(a).p;
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      const SpatialModel::Frame& origin = model.joint_origin(i);
      o = o + R * origin.p;            // joint k's origin: its pose in the previous link
      R = R * origin.R;                // joint k's frame
      w.axis_W.col(i) = R * arm.joints[k].axis;
      w.p_W_joint.col(i) = o;
      R = R * axis_rotation(arm.joints[k].axis, q[i]);  // link k's frame
      w.R_W_link[i] = R;
      w.p_W_com.col(i) = o + R * arm.links[k].p_Lcom;
      w.I_W_link[i] = R * model.link_inertia(i) * R.transpose();
    }
    w.R_W_last[a] = R;
    w.p_W_last.col(a) = o;
  }
  const SpatialModel::Frame& g0 = model.grasp(0);
  w.R_WT = w.R_W_last[0] * g0.R.transpose();
  w.p_WT = w.p_W_last.col(0) - w.R_WT * g0.p;
  w.p_W_Tcom = w.p_WT + w.R_WT * p.tool.p_Tcom;
  w.I_W_tool = w.R_WT * model.tool_inertia() * w.R_WT.transpose();
}

// The weld constraints G (module comment), 6 rows per arm: linear at P_a, then angular.
void assemble_welds(const SpatialModel& model, Scratch& w) {
  const int tool = model.num_joints();
  w.G.setZero();
  for (int a = 0; a < model.num_arms(); ++a) {
    const Eigen::Vector3d P = w.p_W_last.col(a);
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      const Eigen::Vector3d axis = w.axis_W.col(i);
      w.G.block<3, 1>(6 * a, i) = axis.cross(P - w.p_W_joint.col(i));
      w.G.block<3, 1>(6 * a + 3, i) = axis;
    }
    w.G.block<3, 3>(6 * a, tool) = -Eigen::Matrix3d::Identity();
    w.G.block<3, 3>(6 * a, tool + 3) = skew(P - w.p_W_Tcom);
    w.G.block<3, 3>(6 * a + 3, tool + 3) = -Eigen::Matrix3d::Identity();
  }
}

// M = blkdiag(M_a, m_T I, I_T_W); M_a = sum_k J_com_k^T diag(m_k, I_k) J_com_k + armature.
void assemble_inertia(const SpatialModel& model, Scratch& w) {
  const SpatialProblem& p = model.problem();
  const int tool = model.num_joints();
  w.M.setZero();
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a);
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = first + k;
      const double m = p.arms[a].links[k].mass;
      const Eigen::Vector3d c = w.p_W_com.col(i);
      for (int r = first; r <= i; ++r) {
        const Eigen::Vector3d vr = w.axis_W.col(r).cross(c - w.p_W_joint.col(r));
        const Eigen::Vector3d Ir = w.I_W_link[i] * w.axis_W.col(r);
        for (int s = first; s <= r; ++s) {
          const Eigen::Vector3d vs = w.axis_W.col(s).cross(c - w.p_W_joint.col(s));
          const double entry = m * vr.dot(vs) + Ir.dot(w.axis_W.col(s));
          w.M(r, s) += entry;
          if (r != s) w.M(s, r) += entry;
        }
      }
      w.M(i, i) += p.arms[a].joints[k].armature;
    }
  }
  w.M.block<3, 3>(tool, tool) = p.tool.mass * Eigen::Matrix3d::Identity();
  w.M.block<3, 3>(tool + 3, tool + 3) = w.I_W_tool;
}

int weld_rank(const Scratch& w) {
  const Eigen::VectorXd& sigma = w.svd.singularValues();
  if (sigma.size() == 0 || sigma[0] <= 0) return 0;
  int rank = 0;
  while (rank < sigma.size() && sigma[rank] > detail::kWeldRankTolerance * sigma[0]) ++rank;
  return rank;
}

}  // namespace

int detail::spatial_weld_rank(const SpatialModel& model, const Eigen::VectorXd& q) {
  SpatialData data(model);
  Scratch& w = data.scratch();
  forward_kinematics(model, q, w);
  assemble_welds(model, w);
  w.svd.compute(w.G, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return weld_rank(w);
}

const SpatialEvaluation& evaluate(const SpatialModel& model, SpatialData& data,
                                  const Eigen::Ref<const Eigen::VectorXd>& q, double s) {
  constexpr const char* kFunction = "sawopt::evaluate";
  detail::check_size(kFunction, "q", q.size(), model.num_joints(), "the spatial model",
                     "SpatialModel::num_joints()");
  detail::check_all_finite(kFunction, "q", q);
  detail::check_finite(kFunction, "s (blade fraction)", s);
  if (s < 0 || s > 1) {
    detail::throw_argument(kFunction,
                           "s (blade fraction) must be in [0, 1], got " + detail::format_number(s));
  }
  if (!data.fits(model)) [[unlikely]] {
    auto list = [](const std::vector<int>& counts) {
      std::string text = "[";
      for (std::size_t a = 0; a < counts.size(); ++a) {
        text += (a ? ", " : "") + std::to_string(counts[a]);
      }
      return text + "]";
    };
    std::vector<int> model_counts;
    for (int a = 0; a < model.num_arms(); ++a) model_counts.push_back(model.num_joints(a));
    detail::throw_argument(kFunction, "data was built for a spatial model with joints per arm " +
                                          list(data.joints_per_arm()) + ", this model has " +
                                          list(model_counts));
  }

  const SpatialProblem& p = model.problem();
  SpatialEvaluation& out = data.result;
  Scratch& w = data.scratch();
  const int jn = model.num_joints(), arms = model.num_arms(), tool = jn, n = jn + 6;

  // Kinematics and closure.
  forward_kinematics(model, q, w);
  out.R_WT = w.R_WT;
  out.p_WT = w.p_WT;
  out.p_WC = w.p_WT + w.R_WT * ((1 - s) * p.tool.p_T_blade_from + s * p.tool.p_T_blade_to);
  out.p_W_joints = w.p_W_joint;
  out.axes_W = w.axis_W;
  out.p_W_grasps = w.p_W_last;
  out.closure_residual = 0;
  for (int a = 1; a < arms; ++a) {
    const SpatialModel::Frame& g = model.grasp(a);
    const Eigen::Vector3d p_expected = w.p_WT + w.R_WT * g.p;
    const Eigen::Matrix3d R_mismatch = (w.R_WT * g.R).transpose() * w.R_W_last[a];
    const double angle = Eigen::AngleAxisd(R_mismatch).angle();
    out.closure_residual = std::max(
        {out.closure_residual, (w.p_W_last.col(a) - p_expected).norm(), std::abs(angle)});
  }
  out.F_imp = out.effective_mass = out.w_ii = 0;
  out.F_ext_W.setZero();
  out.A_W.setZero();
  out.S_F.setZero();
  out.S_M.setZero();
  out.joint_forces_W.setZero();
  out.joint_moments_W.setZero();
  out.grasp_forces_W.setZero();
  out.grasp_moments_W.setZero();
  out.joint_rate_jump.setZero();
  out.tool_velocity_jump_W.setZero();
  out.tool_angular_velocity_jump_W.setZero();
  out.redundant_constraints = 0;
  if (out.closure_residual > kClosureTolerance) {
    out.status = EvalStatus::not_closed;
    return out;
  }
  out.status = EvalStatus::singular;

  // The welds' rank and null space.
  assemble_welds(model, w);
  w.svd.compute(w.G, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const int rank = weld_rank(w);
  out.redundant_constraints = 6 * arms - rank;
  if (out.redundant_constraints > model.redundant_constraints()) return out;
  const int free = n - rank;
  if (free == 0) return out;
  const auto Z = w.svd.matrixV().rightCols(free);

  // Motion per unit impulse at C: dv = Z (Z^T M Z)^-1 Z^T B^T F. (The buffers have the
  // generic sizes; at a posture with more rank than the model found they are resized.)
  assemble_inertia(model, w);
  const Eigen::Vector3d r_C = out.p_WC - w.p_W_Tcom;
  w.B.setZero();
  w.B.block<3, 3>(0, tool) = Eigen::Matrix3d::Identity();
  w.B.block<3, 3>(0, tool + 3) = -skew(r_C);
  w.ZtM.noalias() = Z.transpose() * w.M;
  w.MZ.noalias() = w.ZtM * Z;
  w.eig.compute(w.MZ);
  const Eigen::VectorXd& mu = w.eig.eigenvalues();  // ascending
  if (!(mu[free - 1] > 0) || mu[0] <= kReducedInertiaTolerance * mu[free - 1]) return out;
  const Eigen::MatrixXd& Q = w.eig.eigenvectors();
  w.ZtBt.noalias() = Z.transpose() * w.B.transpose();
  w.X.noalias() = Q.transpose() * w.ZtBt;
  w.X = mu.cwiseInverse().asDiagonal() * w.X;
  w.X2.noalias() = Q * w.X;
  w.U3.noalias() = Z * w.X2;
  Eigen::Matrix3d A;
  A.noalias() = w.B * w.U3;
  A = 0.5 * (A + A.transpose()).eval();
  out.A_W = A;

  // The free tool's mobility along n: 1/m + (r x n)^T I_W^-1 (r x n).
  const Eigen::Vector3d& nW = model.n_W();
  const Eigen::Vector3d rxn = r_C.cross(nW);
  const double free_mobility = 1 / p.tool.mass + rxn.dot(w.I_W_tool.ldlt().solve(rxn));
  const double nAn = nW.dot(A * nW);
  if (!(nAn > kMobilityTolerance * free_mobility)) return out;
  out.effective_mass = 1 / nAn;
  out.F_imp = model.impulse_numerator() / (nAn + model.chip_term());
  out.F_ext_W = -out.F_imp * nW;

  // Weld impulses per unit impulse, least norm: lambda = pinv(G^T) (M dv - B^T F).
  w.R3.noalias() = w.M * w.U3;
  w.R3 -= w.B.transpose();
  const Eigen::VectorXd& sigma = w.svd.singularValues();
  w.VtR.noalias() = w.svd.matrixV().leftCols(rank).transpose() * w.R3;
  w.VtR = sigma.head(rank).cwiseInverse().asDiagonal() * w.VtR;
  w.Lambda3.noalias() = w.svd.matrixU().leftCols(rank) * w.VtR;

  // Joint impulses by Newton-Euler (module comment), per unit impulse.
  for (int a = 0; a < arms; ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    Eigen::Matrix3d omega = Eigen::Matrix3d::Zero();
    for (int k = 0; k < count; ++k) {
      const int i = first + k;
      omega.noalias() += w.axis_W.col(i) * w.U3.row(i);
      w.omega[i] = omega;
      Eigen::Matrix3d v = Eigen::Matrix3d::Zero();
      for (int j = first; j <= i; ++j) {
        v.noalias() +=
            w.axis_W.col(j).cross(w.p_W_com.col(i) - w.p_W_joint.col(j)) * w.U3.row(j);
      }
      w.v_com[i] = v;
    }
    const Eigen::Vector3d P = w.p_W_last.col(a);
    const Eigen::Matrix3d lambda_f = w.Lambda3.middleRows<3>(6 * a);
    const Eigen::Matrix3d lambda_m = w.Lambda3.middleRows<3>(6 * a + 3);  // about P
    Eigen::Matrix3d dP = Eigen::Matrix3d::Zero(), dL = Eigen::Matrix3d::Zero();
    for (int k = count - 1; k >= 0; --k) {
      const int i = first + k;
      const Eigen::Vector3d o = w.p_W_joint.col(i);
      if (k + 1 < count) dL += skew(w.p_W_joint.col(i + 1) - o) * dP;  // now about o_k
      const double m = p.arms[a].links[k].mass;
      dP += m * w.v_com[i];
      dL += w.I_W_link[i] * w.omega[i] + m * skew(w.p_W_com.col(i) - o) * w.v_com[i];
      out.S_F.middleRows<3>(3 * i) = dP - lambda_f;
      out.S_M.middleRows<3>(3 * i) = dL - lambda_m - skew(P - o) * lambda_f;
    }
    out.grasp_forces_W.col(a) = -lambda_f * out.F_ext_W;
    out.grasp_moments_W.col(a) = -lambda_m * out.F_ext_W;
  }
  for (int i = 0; i < jn; ++i) {
    out.joint_forces_W.col(i) = out.S_F.middleRows<3>(3 * i) * out.F_ext_W;
    out.joint_moments_W.col(i) = out.S_M.middleRows<3>(3 * i) * out.F_ext_W;
  }
  out.joint_rate_jump.noalias() = w.U3.topRows(jn) * out.F_ext_W;
  out.tool_velocity_jump_W = w.U3.middleRows<3>(tool) * out.F_ext_W;
  out.tool_angular_velocity_jump_W = w.U3.middleRows<3>(tool + 3) * out.F_ext_W;
  // sqrt(det(S_F^T S_F)) = |det R| of S_F = Q R, which keeps its accuracy where S_F is
  // nearly rank-deficient (det(S_F^T S_F) would round at eps |S_F|^6).
  w.qr.compute(out.S_F);
  out.w_ii = std::abs(w.qr.matrixQR().diagonal().prod());
  out.status = EvalStatus::ok;
  return out;
}

}  // namespace sawopt
