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
// every direction it can move; a Cholesky factorization). The weld impulses solve G^T lambda = M dv - B^T F; where
// the welds are redundant (rank G < 6N) the least-norm solution is taken,
// lambda = pinv(G^T) (M dv - B^T F).
//
// The arm-0 route (SpatialSolver::automatic), for mechanisms whose arms a >= 1 have at least
// six joints: the tool moves with arm 0, (v_Tcom, omega_T) = J_T0 qdot_0, and arm a follows
// it, J_a qdot_a = J_{0 at P_a} qdot_0 (arm 0's joints moving the tool at P_a), solved through
// a pivoted QR of J_a^T (an LU of J_a when it is square): qdot_a = Y_a qdot_0 + N_a xi_a,
// where N_a spans J_a's null space (the arm's self-motion). Then Z = [qdot_0 | xi] is a basis of G's null space built from the
// arms' own Jacobians, the reduced inertia is H = M_0 + J_T0^T M_T J_T0 + sum_a [Y_a N_a]^T
// M_a [Y_a N_a] (a Cholesky factorization), the generalised impulse is (J_C0^T F, 0) with
// J_C0 arm 0's Jacobian at C, and the weld impulses follow from each arm's own equations,
// J_a^T lambda_a = M_a dqdot_a (a >= 1), and the tool's, for lambda_0. Where some J_a loses
// rank the general route decides. Either route's reduced inertia is singular where its
// Cholesky factorization fails or its smallest squared pivot is below 1e-12 of the largest.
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

#include "physics/check.hpp"
#include "physics/spatial_kernel.hpp"
#include "physics/spatial_scratch.hpp"
#include "physics/thin_qr.hpp"
#include "sawopt/spatial.hpp"

namespace sawopt {
namespace {

/// Relative threshold on the squared Cholesky pivots of a reduced inertia.
constexpr double kReducedInertiaTolerance = 1e-12;
/// n^T A n below this times the free tool's makes the effective mass unbounded.
constexpr double kMobilityTolerance = 1e-12;

using detail::cross_matrix;

// out.col(j) += x x M.col(j) for each of the 3 columns (x x m = (x1 m2 - x2 m1,
// x2 m0 - x0 m2, x0 m1 - x1 m0)). Scalar loops: Eigen's row blocks of a 3 x 3 matrix are
// strided and their assignment loops are not inlined.
[[gnu::always_inline]] inline void add_cross(const Eigen::Vector3d& x, const Eigen::Matrix3d& M, Eigen::Matrix3d& out) {
  for (int j = 0; j < 3; ++j) {
    out(0, j) += x[1] * M(2, j) - x[2] * M(1, j);
    out(1, j) += x[2] * M(0, j) - x[0] * M(2, j);
    out(2, j) += x[0] * M(1, j) - x[1] * M(0, j);
  }
}
// out.col(j) += M.col(j) x x for each of the 3 columns.
[[gnu::always_inline]] inline void add_cross(const Eigen::Matrix3d& M, const Eigen::Vector3d& x, Eigen::Matrix3d& out) {
  for (int j = 0; j < 3; ++j) {
    out(0, j) -= x[1] * M(2, j) - x[2] * M(1, j);
    out(1, j) -= x[2] * M(0, j) - x[0] * M(2, j);
    out(2, j) -= x[0] * M(1, j) - x[1] * M(0, j);
  }
}

// Small dense solves written out: for the sizes here (6 to 20 unknowns, 3 to 8 right-hand
// sides) the loops cost a fraction of Eigen's blocked triangular solvers.
using detail::cholesky_solve_in_place;

// J X = B (X = P^-1-permuted B, then unit-lower and upper substitution) from a 6 x 6
// PartialPivLU of J; `X` may not alias `B`. As in cholesky_solve_in_place, the right-hand
// sides advance together, row by row (in blocks of six), and multiply by pivots' inverses.
template <typename Rhs, typename Out>
void lu_solve(const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>>& lu, const Rhs& B, Out& X) {
  const auto& LU = lu.matrixLU();
  const auto& perm = lu.permutationP().indices();
  for (Eigen::Index c0 = 0; c0 < B.cols(); c0 += 6) {
    const int nc = static_cast<int>(std::min<Eigen::Index>(6, B.cols() - c0));
    double x[6][6];  // x[row][column of the block]
    for (int i = 0; i < 6; ++i) {
      for (int c = 0; c < nc; ++c) x[perm[i]][c] = B(i, c0 + c);
    }
    for (int i = 0; i < 6; ++i) {
      for (int c = 0; c < nc; ++c) {
        for (int k = 0; k < i; ++k) x[i][c] -= LU(i, k) * x[k][c];
      }
    }
    for (int i = 5; i >= 0; --i) {
      const double inverse = 1 / LU(i, i);
      for (int c = 0; c < nc; ++c) {
        for (int k = i + 1; k < 6; ++k) x[i][c] -= LU(i, k) * x[k][c];
        x[i][c] *= inverse;
      }
    }
    for (int i = 0; i < 6; ++i) {
      for (int c = 0; c < nc; ++c) X(i, c0 + c) = x[i][c];
    }
  }
}

// J^T X = B from the same LU (J = P^-1 L U: J^T = U^T L^T P); B has at most six columns.
template <typename Rhs, typename Out>
void lu_solve_transposed(const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>>& lu, const Rhs& B,
                         Out& X) {
  const auto& LU = lu.matrixLU();
  const auto& perm = lu.permutationP().indices();
  const int nc = static_cast<int>(B.cols());
  double y[6][6];  // y[row][column]
  for (int i = 0; i < 6; ++i) {  // U^T y = b
    const double inverse = 1 / LU(i, i);
    for (int c = 0; c < nc; ++c) {
      double v = B(i, c);
      for (int k = 0; k < i; ++k) v -= LU(k, i) * y[k][c];
      y[i][c] = v * inverse;
    }
  }
  for (int i = 5; i >= 0; --i) {  // L^T z = y (unit diagonal)
    for (int c = 0; c < nc; ++c) {
      for (int k = i + 1; k < 6; ++k) y[i][c] -= LU(k, i) * y[k][c];
    }
  }
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < nc; ++c) X(i, c) = y[perm[i]][c];  // x = P^T z
  }
}

// The Cholesky factor of a reduced inertia; false where it is singular: not positive
// definite, or its smallest squared pivot below kReducedInertiaTolerance of its largest.
bool factor_reduced_inertia(Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::MatrixXd& H) {
  llt.compute(H);
  if (llt.info() != Eigen::Success) return false;
  const auto pivots = llt.matrixLLT().diagonal().cwiseAbs2();
  const double largest = pivots.maxCoeff();
  return largest > 0 && pivots.minCoeff() > kReducedInertiaTolerance * largest;
}
template <typename MatrixH>
bool factor_reduced_inertia(detail::SmallLLT& llt, const Eigen::MatrixBase<MatrixH>& H) {
  if (!llt.compute(H)) return false;
  const auto pivots = llt.matrixLLT().diagonal().cwiseAbs2();
  const double largest = pivots.maxCoeff();
  return largest > 0 && pivots.minCoeff() > kReducedInertiaTolerance * largest;
}

// The angle of a rotation R, in [0, pi]: 2 atan2(|vee(R - R^T)|, 1 + tr R), since
// |vee(R - R^T)| = 2 sin(angle) and 1 + tr R = 2 (1 + cos(angle)) (tan(angle / 2) = sin /
// (1 + cos)), which is the quaternion's 2 atan2(|v|, |w|) without forming it, and accurate to
// round-off near 0. Both arguments lose digits as the angle nears pi, so past 2 pi / 3
// (1 + tr R <= 1) Eigen::AngleAxisd decides.
double rotation_angle(const Eigen::Matrix3d& R) {
  const double one_plus_trace = 1 + R.trace();
  if (one_plus_trace > 1) {
    const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    return 2 * std::atan2(vee.norm(), one_plus_trace);
  }
  return Eigen::AngleAxisd(R).angle();
}

bool arm0_route_possible(const SpatialModel& model) {
  if (model.redundant_constraints() != 0) return false;
  for (int a = 1; a < model.num_arms(); ++a) {
    if (model.num_joints(a) < 6) return false;
  }
  return true;
}

}  // namespace

Eigen::Matrix3d detail::cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

namespace {
int generic_free_dim(const SpatialModel& model) {
  const int rank = 6 * model.num_arms() - model.redundant_constraints();
  return std::max(0, model.num_joints() + 6 - rank);
}
int arm0_reduced_dim(const SpatialModel& model) {
  int dim = model.num_joints(0);
  if (arm0_route_possible(model)) {
    for (int a = 1; a < model.num_arms(); ++a) dim += model.num_joints(a) - 6;
  }
  return dim;
}
}  // namespace

// The decompositions are built at their sizes here, in the initializer list, so that none
// allocates later.
SpatialData::Scratch::Scratch(const SpatialModel& model)
    : free_dim(generic_free_dim(model)),
      svd(6 * model.num_arms(), model.num_joints() + 6, Eigen::ComputeFullU | Eigen::ComputeFullV),
      llt_general(free_dim),
      arm0_route_possible(sawopt::arm0_route_possible(model)),
      reduced_dim(arm0_reduced_dim(model)),
      llt(reduced_dim) {
  const int joints = model.num_joints(), arms = model.num_arms(), n = joints + 6;
  six_joint_arms = arm0_route_possible && model.num_joints(0) == 6 && reduced_dim == 6;
  for (int a = 1; six_joint_arms && a < arms; ++a) six_joint_arms = model.num_joints(a) == 6;
  I_tool_inverse_T = model.tool_inertia().inverse();  // positive definite by validation
  R_W_link.resize(joints);
  I_W_link.resize(joints);
  p_W_joint.resize(3, joints);
  axis_W.resize(3, joints);
  p_W_com.resize(3, joints);
  R_W_last.resize(arms);
  p_W_last.resize(3, arms);
  M.setZero(n, n);
  U3.resize(n, 3);
  Lambda3.resize(6 * arms, 3);

  G.resize(6 * arms, n);
  B.resize(3, n);
  ZtM.resize(free_dim, n);
  MZ.resize(free_dim, free_dim);
  X.resize(free_dim, 3);
  R3.resize(n, 3);
  VtR.resize(n - free_dim, 3);
  const int n0 = model.num_joints(0);
  J_T0.resize(6, n0);
  MJ_T0.resize(6, n0);
  J_last.resize(arms);
  J_0_at.resize(arms);
  qr_last.reserve(arms);
  lu_last.resize(arms);
  Q_last.resize(arms);
  householder_workspace.resize(arms);
  Y.resize(arms);
  MY.resize(arms);
  MN.resize(arms);
  for (int a = 0; a < arms; ++a) {
    const int na = model.num_joints(a);
    if (a == 0 || !arm0_route_possible) {  // (arm 0's slots stay empty: the route never uses them)
      qr_last.emplace_back();
      continue;
    }
    J_last[a].resize(6, na);
    J_0_at[a].resize(6, n0);
    qr_last.emplace_back(na, 6);
    qr_last[a].setThreshold(detail::kWeldRankTolerance);
    Q_last[a].resize(na, na);
    Y[a].resize(na, n0);
    MY[a].resize(na, n0);
    MN[a].resize(na, na - 6);
    householder_workspace[a].resize(na);
  }
  Pb.resize(6, n0);
  H.resize(reduced_dim, reduced_dim);
  Xr.resize(reduced_dim, 3);
  rhs_arm.resize(model.max_joints(), 3);

  v_com.resize(joints);
  omega.resize(joints);
  S_work.resize(3 * joints, 3);
  screw_v.resize(3, joints);
  twist_omega.resize(3, joints);
  twist_v_O.resize(3, joints);
  u.resize(n);
  u_plus.resize(n);
  u_minus.resize(n);
  lambda.resize(6 * arms);
  d_mobility.resize(joints);
  phi_dq.resize(joints);
  W_bar.resize(3 * joints, 3);
  Q_prefix.resize(3 * joints, 3);
  V_bar.resize(3 * joints, 3);
  V_prefix.resize(3 * joints, 3);
  U_bar.resize(n, 3);
  Lambda_bar.resize(6 * arms, 3);
  Z_u.resize(n, 3);
  Z_mu.resize(6 * arms, 3);
  residual.resize(n, 3);
  eta.resize(std::max(reduced_dim, free_dim), 3);
  weld_rows.resize(6 * arms, 3);
}

SpatialData::SpatialData(const SpatialModel& model)
    : scratch_(new Scratch(model)) {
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

// Every arm's frames, and the tool's pose from arm 0: T_W_T = T_W_last0 grasp0^-1.
void detail::spatial_forward_kinematics(const SpatialModel& model,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        SpatialData::Scratch& w) {
  const SpatialProblem& p = model.problem();
  for (int a = 0; a < model.num_arms(); ++a) {
    const SpatialArm& arm = p.arms[a];
    const Eigen::Matrix3d* R = &model.base(a).R;  // the previous link's frame in W
    Eigen::Vector3d o = model.base(a).p;
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      const SpatialModel::JointTurn& turn = model.joint_turn(i);
      o.noalias() += *R * model.joint_origin(i).p;  // joint k's origin: its pose in the previous link
      w.axis_W.col(i).noalias() = *R * turn.axis_in_parent;
      w.p_W_joint.col(i) = o;
      // link k's frame: R (origin R) (I + sin q K + (1 - cos q) K^2), Rodrigues
      const double sin_q = std::sin(q[i]), versine = 1 - std::cos(q[i]);
      const Eigen::Matrix3d local = turn.R + sin_q * turn.RK + versine * turn.RK2;
      Eigen::Matrix3d& R_link = w.R_W_link[i];
      R_link.noalias() = *R * local;
      R = &R_link;
      w.p_W_com.col(i).noalias() = o + R_link * arm.links[k].p_Lcom;
      w.I_W_link[i].noalias() = R_link * model.link_inertia(i) * R_link.transpose();
    }
    w.R_W_last[a] = *R;
    w.p_W_last.col(a) = o;
  }
  const SpatialModel::Frame& g0 = model.grasp(0);
  w.R_WT.noalias() = w.R_W_last[0] * g0.R.transpose();
  w.p_WT = w.p_W_last.col(0) - w.R_WT * g0.p;
  w.p_W_Tcom = w.p_WT + w.R_WT * p.tool.p_Tcom;
  w.I_W_tool.noalias() = w.R_WT * model.tool_inertia() * w.R_WT.transpose();
}

namespace {

using Scratch = SpatialData::Scratch;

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
    w.G.block<3, 3>(6 * a, tool + 3) = cross_matrix(P - w.p_W_Tcom);
    w.G.block<3, 3>(6 * a + 3, tool + 3) = -Eigen::Matrix3d::Identity();
  }
}

// M = blkdiag(M_a, m_T I, I_T_W); M_a = sum_k J_com_k^T diag(m_k, I_k) J_com_k + armature,
// by the composite-rigid-body recursion: M_a(r, s) for s <= r is joint s's axis acting on
// the composite body beyond r (its mass, centre of mass and inertia about it, all in W).
void assemble_inertia(const SpatialModel& model, Scratch& w) {
  const SpatialProblem& p = model.problem();
  const int tool = model.num_joints();
  // (The blocks between arms, and between an arm and the tool, are zero from the scratch's
  // construction and never written.)
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    // Composite body beyond joint r, accumulated from the tip: mass, first moment, inertia
    // about the reference point O (I_O = sum I_c + m ([c]x^T [c]x), c from O).
    // (The reference point is the arm's base, near the arm, rather than W's origin: fewer
    // digits lost to the parallel-axis terms.)
    const Eigen::Vector3d ref = model.base(a).p;
    for (int r = 0; r < count; ++r) {
      const int i = first + r;
      // (o - ref) x axis, written out (the CRBA pass reads it back scalar by scalar)
      const double d0 = w.p_W_joint(0, i) - ref[0], d1 = w.p_W_joint(1, i) - ref[1],
                   d2 = w.p_W_joint(2, i) - ref[2];
      const double a0 = w.axis_W(0, i), a1 = w.axis_W(1, i), a2 = w.axis_W(2, i);
      w.screw_v(0, i) = d1 * a2 - d2 * a1;
      w.screw_v(1, i) = d2 * a0 - d0 * a2;
      w.screw_v(2, i) = d0 * a1 - d1 * a0;
    }
    // (Scalars, not Eigen's fixed-size temporaries: the composite's inertia is carried from
    // joint to joint, and Eigen's mix of two-wide and scalar stores and loads of it stalls
    // store-to-load forwarding on that chain. The inertia is symmetric: its lower triangle.)
    double mass = 0, f0 = 0, f1 = 0, f2 = 0;                        // first moment f
    double Ixx = 0, Iyx = 0, Izx = 0, Iyy = 0, Izy = 0, Izz = 0;  // inertia about O
    for (int r = count - 1; r >= 0; --r) {
      const int i = first + r;
      const double m = p.arms[a].links[r].mass;
      const double c0 = w.p_W_com(0, i) - ref[0], c1 = w.p_W_com(1, i) - ref[1],
                   c2 = w.p_W_com(2, i) - ref[2];
      mass += m;
      const double mc0 = m * c0, mc1 = m * c1, mc2 = m * c2;
      f0 += mc0, f1 += mc1, f2 += mc2;
      // -m [c]x [c]x = m (|c|^2 I - c c^T)
      const Eigen::Matrix3d& I_W = w.I_W_link[i];
      const double m_c2 = m * (c0 * c0 + c1 * c1 + c2 * c2);
      Ixx = Ixx + I_W(0, 0) - mc0 * c0 + m_c2;
      Iyx = Iyx + I_W(1, 0) - mc1 * c0;
      Izx = Izx + I_W(2, 0) - mc2 * c0;
      Iyy = Iyy + I_W(1, 1) - mc1 * c1 + m_c2;
      Izy = Izy + I_W(2, 1) - mc2 * c1;
      Izz = Izz + I_W(2, 2) - mc2 * c2 + m_c2;
      // The composite's momentum for a unit rate of joint r: rotation about (axis_r, o_r).
      const double a0 = w.axis_W(0, i), a1 = w.axis_W(1, i), a2 = w.axis_W(2, i);
      // velocity of the point at O moving with joint r: axis x (O - o) = (o - O) x axis
      const double v0 = w.screw_v(0, i), v1 = w.screw_v(1, i), v2 = w.screw_v(2, i);
      // sum m v_c = mass v_O + axis x f; about O: I_O axis + f x v_O
      const double l0 = mass * v0 + (a1 * f2 - a2 * f1), l1 = mass * v1 + (a2 * f0 - a0 * f2),
                   l2 = mass * v2 + (a0 * f1 - a1 * f0);
      const double h0 = Ixx * a0 + Iyx * a1 + Izx * a2 + (f1 * v2 - f2 * v1),
                   h1 = Iyx * a0 + Iyy * a1 + Izy * a2 + (f2 * v0 - f0 * v2),
                   h2 = Izx * a0 + Izy * a1 + Izz * a2 + (f0 * v1 - f1 * v0);
      // M(r, s) = S_s . h_r for s <= r: S_s = (axis_s, o_s x axis_s) in origin form.
      for (int t = 0; t <= r; ++t) {
        const int j = first + t;
        const double entry = w.axis_W(0, j) * h0 + w.axis_W(1, j) * h1 + w.axis_W(2, j) * h2 +
                             (w.screw_v(0, j) * l0 + w.screw_v(1, j) * l1 + w.screw_v(2, j) * l2);
        w.M(i, j) = entry;
        w.M(j, i) = entry;
      }
      w.M(i, i) += p.arms[a].joints[r].armature;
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

// The general route: dv = Z (Z^T M Z)^-1 Z^T B^T F with Z from an SVD of G; the least-norm
// weld impulses. Fills U3 and Lambda3; false if the posture is singular.
bool solve_general(const SpatialModel& model, Scratch& w, SpatialEvaluation& out) {
  const int arms = model.num_arms(), tool = model.num_joints(), n = tool + 6;
  assemble_welds(model, w);
  w.svd.compute(w.G, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const int rank = weld_rank(w);
  out.redundant_constraints = 6 * arms - rank;
  if (out.redundant_constraints > model.redundant_constraints()) return false;
  const int free = n - rank;
  if (free == 0) return false;
  const auto Z = w.svd.matrixV().rightCols(free);

  // (The buffers have the generic sizes; at a posture with more rank than the model found
  // they are resized.)
  w.B.setZero();
  w.B.block<3, 3>(0, tool) = Eigen::Matrix3d::Identity();
  w.B.block<3, 3>(0, tool + 3) = -cross_matrix(w.r_C);
  w.ZtM.noalias() = Z.transpose() * w.M;
  w.MZ.noalias() = w.ZtM * Z;
  if (!factor_reduced_inertia(w.llt_general, w.MZ)) return false;
  w.X.noalias() = Z.transpose() * w.B.transpose();
  cholesky_solve_in_place(w.llt_general.matrixLLT(), w.X);
  w.U3.noalias() = Z * w.X;

  // Weld impulses per unit impulse, least norm: lambda = pinv(G^T) (M dv - B^T F).
  w.R3.noalias() = w.M * w.U3;
  w.R3 -= w.B.transpose();
  const Eigen::VectorXd& sigma = w.svd.singularValues();
  w.VtR.noalias() = w.svd.matrixV().leftCols(rank).transpose() * w.R3;
  w.VtR = sigma.head(rank).cwiseInverse().asDiagonal() * w.VtR;
  w.Lambda3.noalias() = w.svd.matrixU().leftCols(rank) * w.VtR;
  return true;
}

// The point Jacobian of arm a's joints at X, (velocity at X, angular velocity) rows.
template <typename Out>
void point_jacobian(const SpatialModel& model, const Scratch& w, int arm,
                    const Eigen::Vector3d& X, Out&& J) {
  for (int k = 0; k < model.num_joints(arm); ++k) {
    const int i = model.joint_offset(arm) + k;
    // axis x (X - o), written out like the screws in assemble_inertia
    const double d0 = X[0] - w.p_W_joint(0, i), d1 = X[1] - w.p_W_joint(1, i),
                 d2 = X[2] - w.p_W_joint(2, i);
    const double a0 = w.axis_W(0, i), a1 = w.axis_W(1, i), a2 = w.axis_W(2, i);
    J(0, k) = a1 * d2 - a2 * d1;
    J(1, k) = a2 * d0 - a0 * d2;
    J(2, k) = a0 * d1 - a1 * d0;
    J(3, k) = a0;
    J(4, k) = a1;
    J(5, k) = a2;
  }
}

enum class Arm0Result { solved, singular, not_applicable };

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

// C = A B for small fixed-size operands, each column of C a sum of A's columns (Eigen's
// product evaluators for these map and block types do not reduce to this). C must not alias
// A or B.
template <typename MatrixA, typename MatrixB, typename MatrixC>
void multiply(const MatrixA& A, const MatrixB& B, MatrixC&& C) {
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    C.col(j) = A.col(0) * B(0, j);
    for (Eigen::Index k = 1; k < A.cols(); ++k) C.col(j) += A.col(k) * B(k, j);
  }
}

// The lower triangle of H += A^T B, for A^T B symmetric (A, B 6 x 6).
template <typename MatrixA, typename MatrixB, typename MatrixH>
void add_lower_At_B(const MatrixA& A, const MatrixB& B, MatrixH& H) {
  for (int j = 0; j < 6; ++j) {
    for (int i = j; i < 6; ++i) H(i, j) += A.col(i).dot(B.col(j));
  }
}

// The arm-0 route where every arm has six joints (the usual robot cell): the same equations
// as solve_arm0 below, every size fixed at six, so that Eigen unrolls the products. The
// scratch's dynamic buffers are written through fixed-size maps of their storage (J_T0,
// J_last, J_0_at, Y, H, llt), so that they hold what solve_arm0 would leave in them.
Arm0Result solve_arm0_six(const SpatialModel& model, Scratch& w, SpatialEvaluation& out) {
  const int arms = model.num_arms(), tool = model.num_joints();
  const double m_T = model.problem().tool.mass;

  for (int a = 1; a < arms; ++a) {
    const Eigen::Vector3d P = w.p_W_last.col(a);
    Eigen::Map<Matrix6d> J_a(w.J_last[a].data()), J_0_at_P(w.J_0_at[a].data()), Y(w.Y[a].data());
    point_jacobian(model, w, a, P, J_a);
    point_jacobian(model, w, 0, P, J_0_at_P);
    auto& lu = w.lu_last[a];
    lu.factor(J_a);
    // (The pivots' spread as the rank test, as in solve_arm0.)
    const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
    if (!(pivots.minCoeff() > detail::kWeldRankTolerance * pivots.maxCoeff())) {
      return Arm0Result::not_applicable;
    }
    lu_solve(lu, J_0_at_P, Y);
  }

  // H = M_0 + J_T0^T M_T J_T0 + sum_a Y_a^T M_a Y_a, M_T = blkdiag(m_T I, I_T_W). Only its
  // lower triangle is formed: the Cholesky factorization reads no other (the upper one keeps
  // M_0's).
  Eigen::Map<Matrix6d> J_T0(w.J_T0.data()), H(w.H.data());
  point_jacobian(model, w, 0, w.p_W_Tcom, J_T0);
  Matrix6d MJ;  // M_T J_T0, then M_a Y_a
  MJ.topRows<3>() = m_T * J_T0.topRows<3>();
  MJ.bottomRows<3>().noalias() = w.I_W_tool * J_T0.bottomRows<3>();
  H = w.M.topLeftCorner<6, 6>();
  add_lower_At_B(J_T0, MJ, H);
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a);
    const Eigen::Map<const Matrix6d> Y(w.Y[a].data());
    multiply(w.M.block<6, 6>(first, first), Y, MJ);
    add_lower_At_B(Y, MJ, H);
  }
  if (!factor_reduced_inertia(w.llt, H)) return Arm0Result::singular;

  // Motion per unit impulse at C: H X = J_C0^T, then every arm's rates and the tool's twist.
  const Eigen::Vector3d p_WC = w.p_W_Tcom + w.r_C;
  Matrix63 X;
  for (int k = 0; k < 6; ++k) {
    X.row(k) = w.axis_W.col(k).cross(p_WC - w.p_W_joint.col(k)).transpose();
  }
  cholesky_solve_in_place(Eigen::Map<const Matrix6d>(w.llt.matrixLLT().data()), X);
  w.U3.topRows<6>() = X;
  multiply(J_T0, X, w.U3.middleRows<6>(tool));
  for (int a = 1; a < arms; ++a) {
    multiply(Eigen::Map<const Matrix6d>(w.Y[a].data()), X, w.U3.middleRows<6>(model.joint_offset(a)));
  }

  // Weld impulses (as in solve_arm0): J_a^T lambda_a = M_a dqdot_a for a >= 1, and lambda_0
  // from the tool's wrench balance about its centre of mass.
  Matrix63 wrench;  // at the tool's centre of mass, per unit impulse
  wrench.topRows<3>() = Eigen::Matrix3d::Identity() - m_T * w.U3.middleRows<3>(tool);
  wrench.bottomRows<3>() = cross_matrix(w.r_C);
  wrench.bottomRows<3>().noalias() -= w.I_W_tool * w.U3.middleRows<3>(tool + 3);
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a);
    Matrix63 rhs;
    multiply(w.M.block<6, 6>(first, first), w.U3.middleRows<6>(first), rhs);
    auto lambda = w.Lambda3.middleRows<6>(6 * a);
    lu_solve_transposed(w.lu_last[a], rhs, lambda);
    const Eigen::Vector3d d = w.p_W_last.col(a) - w.p_W_Tcom;
    wrench.topRows<3>() -= lambda.topRows<3>();
    wrench.bottomRows<3>() -= lambda.bottomRows<3>();
    wrench.bottomRows<3>().noalias() -= cross_matrix(d) * lambda.topRows<3>();
  }
  const Eigen::Vector3d d0 = w.p_W_last.col(0) - w.p_W_Tcom;
  w.Lambda3.middleRows<3>(0) = wrench.topRows<3>();
  w.Lambda3.middleRows<3>(3) = wrench.bottomRows<3>();
  w.Lambda3.middleRows<3>(3).noalias() -= cross_matrix(d0) * wrench.topRows<3>();
  out.redundant_constraints = 0;
  return Arm0Result::solved;
}

// The arm-0 route (module comment). Fills U3 and Lambda3.
Arm0Result solve_arm0(const SpatialModel& model, Scratch& w, SpatialEvaluation& out) {
  const SpatialProblem& p = model.problem();
  const int arms = model.num_arms(), tool = model.num_joints();
  const int n0 = model.num_joints(0);
  if (w.six_joint_arms) return solve_arm0_six(model, w, out);

  // Every other arm's rates from arm 0's: Y_a = J_a^+ J_{0 at P_a}, N_a its null space.
  for (int a = 1; a < arms; ++a) {
    const int na = model.num_joints(a);
    const Eigen::Vector3d P = w.p_W_last.col(a);
    point_jacobian(model, w, a, P, w.J_last[a]);
    point_jacobian(model, w, 0, P, w.J_0_at[a]);
    if (na == 6) {
      // A square Jacobian: an LU, Y_a = J_a^-1 J_{0 at P_a}; no self-motion.
      auto& lu = w.lu_last[a];
      lu.factor(w.J_last[a]);
      // (The pivots' spread as the rank test: LU's condition estimate costs more than the
      // rest of the route, and a nearly singular J_a still fails the reduced inertia's test
      // or leaves the posture to the general route here.)
      const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
      if (!(pivots.minCoeff() > detail::kWeldRankTolerance * pivots.maxCoeff())) {
        return Arm0Result::not_applicable;
      }
      lu_solve(lu, w.J_0_at[a], w.Y[a]);
      continue;
    }
    auto& qr = w.qr_last[a];
    qr.compute(w.J_last[a].transpose());
    if (qr.rank() < 6) return Arm0Result::not_applicable;
    qr.householderQ().evalTo(w.Q_last[a], w.householder_workspace[a]);
    // J_a = P R1^T Q1^T: qdot = Q1 R1^-T P^T b.
    const auto R1 = qr.matrixQR().topLeftCorner<6, 6>().triangularView<Eigen::Upper>();
    w.Pb.noalias() = qr.colsPermutation().transpose() * w.J_0_at[a];
    R1.transpose().solveInPlace(w.Pb);
    w.Y[a].noalias() = w.Q_last[a].leftCols(6).lazyProduct(w.Pb);
  }

  // The reduced inertia H over (qdot_0, xi_1, ..., xi_{N-1}).
  point_jacobian(model, w, 0, w.p_W_Tcom, w.J_T0);
  const auto M0 = w.M.topLeftCorner(n0, n0);
  w.H.setZero();
  auto H00 = w.H.topLeftCorner(n0, n0);
  H00 = M0;
  Eigen::Matrix<double, 6, 6> M_T = Eigen::Matrix<double, 6, 6>::Zero();
  M_T.topLeftCorner<3, 3>() = p.tool.mass * Eigen::Matrix3d::Identity();
  M_T.bottomRightCorner<3, 3>() = w.I_W_tool;
  w.MJ_T0.noalias() = M_T.lazyProduct(w.J_T0);
  H00.noalias() += w.J_T0.transpose().lazyProduct(w.MJ_T0);
  int col = n0;
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a), extra = na - 6;
    const auto Ma = w.M.block(first, first, na, na);
    w.MY[a].noalias() = Ma.lazyProduct(w.Y[a]);
    H00.noalias() += w.Y[a].transpose().lazyProduct(w.MY[a]);
    if (extra > 0) {
      const auto N = w.Q_last[a].rightCols(extra);
      w.MN[a].noalias() = Ma * N;
      w.H.block(0, col, n0, extra).noalias() = w.Y[a].transpose() * w.MN[a];
      w.H.block(col, 0, extra, n0) = w.H.block(0, col, n0, extra).transpose();
      w.H.block(col, col, extra, extra).noalias() = N.transpose() * w.MN[a];
      col += extra;
    }
  }
  if (!factor_reduced_inertia(w.llt, w.H)) return Arm0Result::singular;

  // Motion per unit impulse at C: H X = (J_C0^T, 0).
  w.Xr.setZero();
  for (int k = 0; k < n0; ++k) {
    const Eigen::Vector3d axis = w.axis_W.col(k);
    const Eigen::Vector3d v = axis.cross(w.r_C + w.p_W_Tcom - w.p_W_joint.col(k));
    w.Xr.row(k) = v.transpose();
  }
  cholesky_solve_in_place(w.llt.matrixLLT(), w.Xr);
  w.U3.setZero();
  w.U3.topRows(n0) = w.Xr.topRows(n0);
  w.U3.middleRows<6>(tool).noalias() = w.J_T0.lazyProduct(w.Xr.topRows(n0));
  col = n0;
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a), extra = na - 6;
    w.U3.middleRows(first, na).noalias() = w.Y[a].lazyProduct(w.Xr.topRows(n0));
    if (extra > 0) {
      w.U3.middleRows(first, na).noalias() +=
          w.Q_last[a].rightCols(extra).lazyProduct(w.Xr.middleRows(col, extra));
      col += extra;
    }
  }

  // Weld impulses: J_a^T lambda_a = M_a dqdot_a (a >= 1), lambda_a = P R1^-1 Q1^T M_a dqdot_a.
  // The tool's wrench balance about its centre of mass, W = B^T F - M_T dv_T - sum_{a>=1}
  // K_a^T lambda_a, gives lambda_0 = (W_f, W_m - (P_0 - p_Tcom) x W_f).
  Eigen::Matrix<double, 6, 3> wrench;  // at the tool's centre of mass, per unit impulse
  wrench.topRows<3>().setIdentity();
  wrench.bottomRows<3>() = cross_matrix(w.r_C);
  wrench.noalias() -= M_T * w.U3.middleRows<6>(tool);
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a);
    auto r = w.rhs_arm.topRows(na);
    r.noalias() = w.M.block(first, first, na, na).lazyProduct(w.U3.middleRows(first, na));
    auto lambda = w.Lambda3.middleRows<6>(6 * a);
    if (na == 6) {
      w.rhs6 = r;
      lu_solve_transposed(w.lu_last[a], w.rhs6, lambda);
    } else {
      w.rhs6.noalias() = w.Q_last[a].leftCols(6).transpose().lazyProduct(r);
      const auto& qr = w.qr_last[a];
      qr.matrixQR().topLeftCorner<6, 6>().triangularView<Eigen::Upper>().solveInPlace(w.rhs6);
      lambda.noalias() = qr.colsPermutation() * w.rhs6;
    }
    const Eigen::Vector3d d = w.p_W_last.col(a) - w.p_W_Tcom;
    wrench.topRows<3>() -= lambda.topRows<3>();
    wrench.bottomRows<3>() -= lambda.bottomRows<3>() + cross_matrix(d) * lambda.topRows<3>();
  }
  const Eigen::Vector3d d0 = w.p_W_last.col(0) - w.p_W_Tcom;
  w.Lambda3.middleRows<3>(0) = wrench.topRows<3>();
  w.Lambda3.middleRows<3>(3) = wrench.bottomRows<3>() - cross_matrix(d0) * wrench.topRows<3>();
  out.redundant_constraints = 0;
  return Arm0Result::solved;
}

// gram += F^T F, its lower triangle only.
[[gnu::always_inline]] inline void add_lower_gram(const Eigen::Matrix3d& F, Eigen::Matrix3d& gram) {
  for (int j = 0; j < 3; ++j) {
    for (int i = j; i < 3; ++i) gram(i, j) += F.col(i).dot(F.col(j));
  }
}

// The Hadamard ratio det(G) / (G_00 G_11 G_22) of S_F's Gram matrix G above which w_ii is
// taken from G's Cholesky factor. The ratio bounds the condition number of G scaled to a
// unit diagonal (below 7 / ratio), so that above it the factor's pivots lose at most about
// a digit to cancellation.
constexpr double kGramRatio = 0.1;

// w_ii = sqrt(det(S_F^T S_F)), from the Gram matrix G = S_F^T S_F (lower triangle) summed by
// Newton-Euler: det G = G_00 d_1 d_2, d_1 and d_2 the Cholesky factor's later squared pivots.
// Where S_F's columns are nearly dependent (the Hadamard ratio below kGramRatio), det G would
// round at eps |S_F|^6, so |det R| of S_F = Q R decides (detail::thin_qr3, Gram-Schmidt
// twice), which keeps its accuracy however close to rank-deficient S_F is.
double w_ii_of(const Eigen::Matrix3d& gram, const Scratch::MatrixX3& S_F, Scratch::MatrixX3& work) {
  const double g00 = gram(0, 0), g11 = gram(1, 1), g22 = gram(2, 2);
  if (g00 > 0 && g11 > 0 && g22 > 0) {
    const double l10 = gram(1, 0) / g00, l20 = gram(2, 0) / g00;  // L's column 0 over sqrt(g00)
    const double d1 = g11 - l10 * gram(1, 0);
    if (d1 > 0) {
      const double g21 = gram(2, 1) - l20 * gram(1, 0);  // l21 sqrt(d1)
      const double d2 = g22 - l20 * gram(2, 0) - g21 * g21 / d1;
      if (d2 > 0 && d1 * d2 >= kGramRatio * g11 * g22) return std::sqrt(g00 * d1 * d2);
    }
  }
  Eigen::Matrix3d R;
  return detail::thin_qr3(S_F, work, R) ? R(0, 0) * R(1, 1) * R(2, 2) : 0;
}

}  // namespace

int detail::spatial_weld_rank(const SpatialModel& model, const Eigen::VectorXd& q) {
  SpatialData data(model);
  Scratch& w = data.scratch();
  spatial_forward_kinematics(model, q, w);
  assemble_welds(model, w);
  w.svd.compute(w.G, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return weld_rank(w);
}

const SpatialEvaluation& evaluate(const SpatialModel& model, SpatialData& data,
                                  const Eigen::Ref<const Eigen::VectorXd>& q, double s,
                                  SpatialSolver solver) {
  constexpr const char* kFunction = "sawopt::evaluate";
  detail::check_size(kFunction, "q", q.size(), model.num_joints(), "the spatial model",
                     "SpatialModel::num_joints()");
  detail::check_all_finite(kFunction, "q", q);
  detail::check_finite(kFunction, "s (blade fraction)", s);
  if (s < 0 || s > 1) {
    detail::throw_argument(kFunction,
                           "s (blade fraction) must be in [0, 1], got " + detail::format_number(s));
  }
  if (solver != SpatialSolver::automatic && solver != SpatialSolver::general) {
    detail::throw_argument(kFunction, "solver is not a SpatialSolver value");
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
  const int jn = model.num_joints(), arms = model.num_arms(), tool = jn;

  // Kinematics and closure.
  detail::spatial_forward_kinematics(model, q, w);
  out.R_WT = w.R_WT;
  out.p_WT = w.p_WT;
  out.p_WC = w.p_WT + w.R_WT * ((1 - s) * p.tool.p_T_blade_from + s * p.tool.p_T_blade_to);
  w.r_C = out.p_WC - w.p_W_Tcom;
  out.p_W_joints = w.p_W_joint;
  out.axes_W = w.axis_W;
  out.p_W_grasps = w.p_W_last;
  out.closure_residual = 0;
  for (int a = 1; a < arms; ++a) {
    const SpatialModel::Frame& g = model.grasp(a);
    const Eigen::Vector3d p_expected = w.p_WT + w.R_WT * g.p;
    const Eigen::Matrix3d R_mismatch = (w.R_WT * g.R).transpose() * w.R_W_last[a];
    const double angle = rotation_angle(R_mismatch);
    out.closure_residual = std::max(
        {out.closure_residual, (w.p_W_last.col(a) - p_expected).norm(), std::abs(angle)});
  }
  // Every dynamic result is zero unless the posture evaluates (status ok).
  auto fail = [&out](EvalStatus status) -> const SpatialEvaluation& {
    out.status = status;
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
    return out;
  };
  out.redundant_constraints = 0;
  if (out.closure_residual > kClosureTolerance) return fail(EvalStatus::not_closed);

  // The response per unit impulse at C (U3) and the weld impulses (Lambda3).
  assemble_inertia(model, w);
  Arm0Result arm0 = Arm0Result::not_applicable;
  if (solver == SpatialSolver::automatic && w.arm0_route_possible) arm0 = solve_arm0(model, w, out);
  w.solved_by_arm0 = arm0 == Arm0Result::solved;
  if (arm0 == Arm0Result::singular) return fail(EvalStatus::singular);
  if (arm0 == Arm0Result::not_applicable && !solve_general(model, w, out)) {
    return fail(EvalStatus::singular);
  }

  // The contact mobility A = B U3, B = [0 .. 0, I, -[r_C]x].
  Eigen::Matrix3d A = w.U3.middleRows<3>(tool) - cross_matrix(w.r_C) * w.U3.middleRows<3>(tool + 3);
  A = 0.5 * (A + A.transpose()).eval();
  out.A_W = A;

  // The free tool's mobility along n: 1/m + (r x n)^T I_W^-1 (r x n).
  const Eigen::Vector3d& nW = model.n_W();
  const Eigen::Vector3d rxn = w.r_C.cross(nW);
  // (I_W^-1 = R_WT I_T^-1 R_WT^T: the inverse is the tool frame's, computed once.)
  const Eigen::Vector3d rxn_T = w.R_WT.transpose() * rxn;
  const double free_mobility = 1 / p.tool.mass + rxn_T.dot(w.I_tool_inverse_T * rxn_T);
  const double nAn = nW.dot(A * nW);
  if (!(nAn > kMobilityTolerance * free_mobility)) return fail(EvalStatus::singular);
  out.effective_mass = 1 / nAn;
  out.F_imp = model.impulse_numerator() / (nAn + model.chip_term());
  out.F_ext_W = -out.F_imp * nW;

  // Joint impulses by Newton-Euler (module comment), per unit impulse.
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();  // S_F^T S_F, joint by joint (lower triangle)
  for (int a = 0; a < arms; ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    // Each link's twist per unit impulse, (omega, v at the arm's base point), recursively.
    const Eigen::Vector3d ref = model.base(a).p;
    // (Scalars on local arrays, column-major like Eigen's: the twists are carried from link to
    // link, and Eigen's fixed-size temporaries would stall store forwarding on that chain.)
    double omega[9] = {}, v_ref[9] = {};
    for (int k = 0; k < count; ++k) {
      const int i = first + k;
      const double u[3] = {w.U3(i, 0), w.U3(i, 1), w.U3(i, 2)};
      // (o_k - ref) x axis_k, from M's assembly
      const double* axis = &w.axis_W(0, i);
      const double* screw = &w.screw_v(0, i);
      const double c[3] = {w.p_W_com(0, i) - ref[0], w.p_W_com(1, i) - ref[1],
                           w.p_W_com(2, i) - ref[2]};
      double v_com[9];
      for (int j = 0; j < 3; ++j) {
        double* om = omega + 3 * j;
        double* vr = v_ref + 3 * j;
        for (int r = 0; r < 3; ++r) {
          om[r] += axis[r] * u[j];
          vr[r] += screw[r] * u[j];
        }
        // + omega x (c - ref)
        v_com[3 * j] = vr[0] - (c[1] * om[2] - c[2] * om[1]);
        v_com[3 * j + 1] = vr[1] - (c[2] * om[0] - c[0] * om[2]);
        v_com[3 * j + 2] = vr[2] - (c[0] * om[1] - c[1] * om[0]);
      }
      std::copy_n(omega, 9, w.omega[i].data());
      std::copy_n(v_com, 9, w.v_com[i].data());
    }
    // Momenta and the tool's impulse about the base point, moved to o_k once per joint:
    // (dL, lambda_m) about o_k = (dL, lambda_m) about ref - (o_k - ref) x (dP, lambda_f).
    const Eigen::Vector3d P = w.p_W_last.col(a);
    const Eigen::Matrix3d lambda_f = w.Lambda3.middleRows<3>(6 * a);
    const Eigen::Matrix3d lambda_m = w.Lambda3.middleRows<3>(6 * a + 3);  // about P
    Eigen::Matrix3d lambda_m_ref = lambda_m;
    add_cross(P - ref, lambda_f, lambda_m_ref);
    Eigen::Matrix3d dP = Eigen::Matrix3d::Zero(), dL_ref = Eigen::Matrix3d::Zero();
    for (int k = count - 1; k >= 0; --k) {
      const int i = first + k;
      const double m = p.arms[a].links[k].mass;
      dP += m * w.v_com[i];
      dL_ref.noalias() += w.I_W_link[i] * w.omega[i];
      add_cross(m * (w.p_W_com.col(i) - ref), w.v_com[i], dL_ref);
      const Eigen::Matrix3d force = dP - lambda_f;
      Eigen::Matrix3d moment = dL_ref - lambda_m_ref;
      add_cross(force, w.p_W_joint.col(i) - ref, moment);  // - (o_k - ref) x force
      out.S_F.middleRows<3>(3 * i) = force;
      add_lower_gram(force, gram);
      out.S_M.middleRows<3>(3 * i) = moment;
      out.joint_forces_W.col(i).noalias() = force * out.F_ext_W;
      out.joint_moments_W.col(i).noalias() = moment * out.F_ext_W;
    }
    out.grasp_forces_W.col(a) = -lambda_f * out.F_ext_W;
    out.grasp_moments_W.col(a) = -lambda_m * out.F_ext_W;
  }
  out.joint_rate_jump.noalias() = w.U3.topRows(jn) * out.F_ext_W;
  out.tool_velocity_jump_W = w.U3.middleRows<3>(tool) * out.F_ext_W;
  out.tool_angular_velocity_jump_W = w.U3.middleRows<3>(tool + 3) * out.F_ext_W;
  out.w_ii = w_ii_of(gram, out.S_F, w.S_work);
  out.status = EvalStatus::ok;
  return out;
}

}  // namespace sawopt
