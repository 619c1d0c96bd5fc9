// Exact gradients of F_imp, of the effective mass, of w_ii and of the joint and grasp impulses
// (spatial_gradient.hpp).
//
// With K = [M G^T; G 0] (maximal coordinates v = (qdot, v_Tcom, omega_T), the welds G) the
// impact solves K [U; -Lambda] = [B^T; 0] for the 3 columns of a unit impulse at C (U = U3,
// Lambda = Lambda3). Three derivative pieces, for each coordinate x of (q, s) and any fixed
// vectors, are passes over the joints in spatial-vector form about a fixed point O (each
// arm's base point): joint i's twist S_i = (a_i, o_i x a_i); turning joint i by dq turns
// everything beyond it, so dS_j = S_i x S_j dq for j > i, and with V_k = sum_{j<=k} S_j x_j
// the twist of link k for coordinate velocities x:
//  - x^T dM/dq_i x = 2 dT/dq_i = 2 [-(a_i x w_i) . P_i + (omega_i x a_i) . H_i], where w_i is
//    the velocity of joint i's origin, P_i and H_i the linear momentum of the links beyond
//    joint i and their angular momentum about o_i; for arm 0 also the tool's inertia turning,
//    2 omega_T . (a_i x I_T omega_T) (the tool's coordinates do not move with q). A bilinear
//    z^T dM u comes from it by polarization, 1/4 [(z+u)^T dM (z+u) - (z-u)^T dM (z-u)].
//  - l^T dB/dq_i x = l . (omega_T x (a_i x r_C)) for arm 0 (r_C = p_WC - p_Tcom turns with it);
//    l^T dB/ds x = l . (omega_T x R_WT (blade_to - blade_from)).
//  - lambda_a . G_a x = f . dv_O + m_O . d_omega for the weld wrench (f, m about P_a; m_O =
//    m + (P_a - O) x f) and the mismatch (d_omega, dv_O) of the last link's and the tool's
//    twists at O. With the wrench held: for joint i of arm a, f . (a_i x dv_O + (o_i x a_i) x
//    d_omega) + m_O . (a_i x d_omega), (d_omega, dv_O) = V_last - V_i, plus d_omega_weld .
//    ((a_i x (P_a - o_i)) x f) as P_a moves (zero where x satisfies the welds' angular rows,
//    as u does; not for the adjoint's Z_u once Lambda_bar has moment rows, as the grasp
//    moments' and the joint moments' sensitivities give it); for joint i of
//    arm 0 also f_b . (omega_T x (a_i x (p_Tcom - o_i))) for every arm b (the tool's velocity
//    at O moves with p_Tcom).
//
// F_imp and the effective mass. With u = U n and lambda = Lambda n, n^T A n = b^T K^-1 b for
// b = (B^T n, 0), so
//     d(n^T A n)/dx = 2 n^T (dB/dx) u - u^T (dM/dx) u + 2 lambda^T (dG/dx) u.        (G1)
// (Where the welds are redundant lambda is not unique, but any solution gives the same
// value: differentiating G u = 0 along the generic rank shows eta^T (dG/dx) u = 0 for every
// eta with G^T eta = 0.) Then F_imp = (1 + e) speed / (n^T A n + c), m_eff = 1 / n^T A n.
//
// w_ii, by the adjoint method. w = |det R| for S_F = Q R, so dw = tr(W_bar^T dS_F) with
// W_bar = w S_F (S_F^T S_F)^-1 = Q cof(R) (cof(R) = det(R) R^-T, exact however close to
// rank-deficient S_F is). The rows of joint i (link k of arm a) are S_F,i = sum_{b>=k}
// m_b J_com,b U_a - lambda_f,a, so
//     dw = sum_b m_b tr(Q_b^T dJ_com,b U_a) + tr(U_bar^T dU) - tr(Lambda_bar^T dLambda),
// Q_b = sum_{i<=b} W_bar_i (over the arm), U_bar_a = sum_b m_b J_com,b^T Q_b, Lambda_bar_f,a =
// sum_{i in arm a} W_bar_i (zero moment rows). The first term is explicit:
// dv_b/dq_i = a_i x (v_b - w_i(c_b)) + omega_i x (a_i x (c_b - o_i)), with w_i(c) the velocity
// of the point c moving with link i, which sums over b >= i into
//     a . S1 - (a x v_O,i) . S0 + (a x omega_i) . S4 - S0 . (omega_i x (a x o_i)),        (G2)
//     S0 = sum m_b Q_b, S1 = sum v_b x m_b Q_b, S4 = sum m_b Q_b x c_b (positions from O).
// The other two are one linear solve, whatever the number of coordinates: with Z solving
// K Z = [U_bar; Lambda_bar] (the adjoint, the same factorization as the impact),
//     tr(U_bar^T dU) - tr(Lambda_bar^T dLambda) = tr(Z_u^T dB^T) - tr(Z_u^T dM U)
//                                                + tr(Lambda^T dG Z_u) - tr(Z_mu^T dG U).    (G3)
//
// The joints' moments. Joint i's (link k of arm a) is, about o_k and per unit impulse,
// S_M,i = G_k - r_k x S_F,i with G_k = sum_{b>=k} h_b - lambda_m,O, h_b = I_b omega_b + m_b c_b x
// v_b the angular momentum of link b about O, lambda_m,O = lambda_m + (P_a - O) x lambda_f the
// weld's moment about O and r_k = o_k - O (positions from O). For phi with V_bar = dphi/dS_M:
//  (M1) the lever is a function of S_F: W_bar_i -= V_i x r_k, column by column;
//  (M2) with X_b = sum_{i<=b} V_i over the arm, sum_k V_k . G_k = sum_b X_b . h_b - X_last .
//       lambda_m,O, so U_bar_j += a_j . sum_{b>=j} [I_b X_b + c_b x y_b - o_j x y_b], y_b = m_b
//       X_b x c_b (X_b . h_b for a unit rate of joint j), and Lambda_bar_a gets X_last in its
//       moment rows and X_last x (P_a - O) in its force rows;
//  (M3) the explicit part, U and Lambda held: turning joint i (i <= b) gives d omega_b =
//       a_i x (omega_b - omega_i), dv_b as in (G2), dc_b = a_i x (c_b - o_i), dI_b = [a_i]x I_b -
//       I_b [a_i]x, and moves P_a and the lever r_k (k > i) by a_i x (. - o_i). Contracted with
//       X_b (and V_k) these are a_i . (suffix sums over b >= i, o_i, omega_i, v_O,i):
//       (I_b omega_b) x X_b - omega_i x I_b X_b + m_b (c_b - o_i) x (v_b x X_b) + (v_b - v_O,i) x
//       y_b - c_b (y_b . omega_i) + y_b (c_b . omega_i) - o_i x (y_b x omega_i), minus
//       sum_{k>i} (o_k - o_i) x (S_F,k x V_k) and (P_a - o_i) x (lambda_f x X_last).
// Then the one adjoint (G3) takes U_bar and Lambda_bar of both.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics/check.hpp"
#include "physics/spatial_scratch.hpp"
#include "physics/thin_qr.hpp"
#include "sawopt/spatial_gradient.hpp"

namespace sawopt {
namespace {

using Scratch = SpatialData::Scratch;
using ConstVector = Eigen::Ref<const Eigen::VectorXd>;

// Each link's twist (omega, v at O = the arm's base point) for coordinate velocities x, into
// w.twist_omega and w.twist_v_O.
void link_twists(const SpatialModel& model, Scratch& w, int arm, const ConstVector& x) {
  const Eigen::Vector3d ref = model.base(arm).p;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), v_O = Eigen::Vector3d::Zero();
  for (int k = 0; k < model.num_joints(arm); ++k) {
    const int i = model.joint_offset(arm) + k;
    const Eigen::Vector3d axis = w.axis_W.col(i), o = w.p_W_joint.col(i) - ref;
    omega += x[i] * axis;
    v_O += x[i] * o.cross(axis);
    w.twist_omega.col(i) = omega;
    w.twist_v_O.col(i) = v_O;
  }
}

// gradient[i] += coef x^T (dM/dq_i) x.
void add_inertia_quadratic(const SpatialModel& model, Scratch& w, const ConstVector& x,
                           double coef, Eigen::VectorXd& gradient) {
  const SpatialProblem& p = model.problem();
  const int tool = model.num_joints();
  const Eigen::Vector3d omega_T = x.segment<3>(tool + 3);
  const Eigen::Vector3d L_T = w.I_W_tool * omega_T;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    const Eigen::Vector3d ref = model.base(a).p;
    link_twists(model, w, a, x);
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), H_O = Eigen::Vector3d::Zero();
    for (int k = count - 1; k >= 0; --k) {
      const int i = first + k;
      const Eigen::Vector3d axis = w.axis_W.col(i), o = w.p_W_joint.col(i) - ref;
      const Eigen::Vector3d omega_k = w.twist_omega.col(i), v_O_k = w.twist_v_O.col(i);
      const Eigen::Vector3d c = w.p_W_com.col(i) - ref;
      const double m = p.arms[a].links[k].mass;
      const Eigen::Vector3d v_c = v_O_k + omega_k.cross(c);
      P += m * v_c;
      H_O += w.I_W_link[i] * omega_k + m * c.cross(v_c);
      const Eigen::Vector3d w_i = v_O_k + omega_k.cross(o);  // joint i's origin's velocity
      const Eigen::Vector3d H_i = H_O - o.cross(P);          // about o_i
      double term = 2 * (-(axis.cross(w_i)).dot(P) + (omega_k.cross(axis)).dot(H_i));
      if (a == 0) term += 2 * omega_T.dot(axis.cross(L_T));
      gradient[i] += coef * term;
    }
  }
}

// gradient[i] += coef z^T (dM/dq_i) u, by polarization (dM is symmetric).
void add_inertia_bilinear(const SpatialModel& model, Scratch& w, const ConstVector& z,
                          const ConstVector& u, double coef, Eigen::VectorXd& gradient) {
  w.u_plus = z + u;
  w.u_minus = z - u;
  add_inertia_quadratic(model, w, w.u_plus, 0.25 * coef, gradient);
  add_inertia_quadratic(model, w, w.u_minus, -0.25 * coef, gradient);
}

// gradient[i] += coef l^T (dB/dq_i) x; returns coef l^T (dB/ds) x.
double add_impulse_map_bilinear(const SpatialModel& model, const Scratch& w,
                                const Eigen::Vector3d& l, const ConstVector& x, double coef,
                                Eigen::VectorXd& gradient) {
  const SpatialProblem& p = model.problem();
  const int tool = model.num_joints();
  const Eigen::Vector3d omega_T = x.segment<3>(tool + 3);
  for (int i = 0; i < model.num_joints(0); ++i) {
    gradient[i] += coef * l.dot(omega_T.cross(w.axis_W.col(i).cross(w.r_C)));
  }
  const Eigen::Vector3d e_W = w.R_WT * (p.tool.p_T_blade_to - p.tool.p_T_blade_from);
  return coef * l.dot(omega_T.cross(e_W));
}

// gradient[i] += coef lambda^T (dG/dq_i) x, lambda 6 rows per arm (force, moment about P_a).
void add_weld_bilinear(const SpatialModel& model, Scratch& w, const ConstVector& lambda,
                       const ConstVector& x, double coef, Eigen::VectorXd& gradient) {
  const int arms = model.num_arms(), tool = model.num_joints();
  const Eigen::Vector3d omega_T = x.segment<3>(tool + 3);
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();  // every weld sees the tool's origin move
  for (int a = 0; a < arms; ++a) f_sum += lambda.segment<3>(6 * a);
  for (int a = 0; a < arms; ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    const Eigen::Vector3d ref = model.base(a).p, P_a = w.p_W_last.col(a);
    const Eigen::Vector3d f = lambda.segment<3>(6 * a);
    const Eigen::Vector3d m_O = lambda.segment<3>(6 * a + 3) + (P_a - ref).cross(f);
    link_twists(model, w, a, x);
    const Eigen::Vector3d omega_last = w.twist_omega.col(first + count - 1);
    const Eigen::Vector3d v_O_last = w.twist_v_O.col(first + count - 1);
    const Eigen::Vector3d d_omega_weld = omega_last - omega_T;
    for (int k = 0; k < count; ++k) {
      const int i = first + k;
      const Eigen::Vector3d axis = w.axis_W.col(i), o = w.p_W_joint.col(i) - ref;
      const Eigen::Vector3d d_omega = omega_last - w.twist_omega.col(i);
      const Eigen::Vector3d dv_O = v_O_last - w.twist_v_O.col(i);
      double term = f.dot(axis.cross(dv_O) + o.cross(axis).cross(d_omega)) +
                    m_O.dot(axis.cross(d_omega)) +
                    d_omega_weld.dot(axis.cross(P_a - w.p_W_joint.col(i)).cross(f));
      if (a == 0) {
        term += f_sum.dot(omega_T.cross(axis.cross(w.p_W_Tcom - w.p_W_joint.col(i))));
      }
      gradient[i] += coef * term;
    }
  }
}

// ---- The adjoint solve K [Z_u; Z_mu] = [U_bar; Lambda_bar] ----

// residual = rhs - M Z (M's blocks: each arm's, the tool's mass and inertia).
void subtract_inertia_times(const SpatialModel& model, const Scratch& w,
                            const Scratch::MatrixX3& Z, Scratch::MatrixX3& residual) {
  const int tool = model.num_joints();
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a);
    residual.middleRows(first, na).noalias() -=
        w.M.block(first, first, na, na) * Z.middleRows(first, na);
  }
  residual.middleRows<3>(tool) -= model.problem().tool.mass * Z.middleRows<3>(tool);
  residual.middleRows<3>(tool + 3).noalias() -= w.I_W_tool * Z.middleRows<3>(tool + 3);
}

// The arm-0 route's factors (spatial_kernel.cpp): a particular solution of G Z_u = Lambda_bar,
// the rest in the null space through the reduced inertia H, then G^T Z_mu = U_bar - M Z_u
// from each arm's Jacobian and the tool's wrench balance.
void solve_adjoint_arm0(const SpatialModel& model, Scratch& w) {
  const int arms = model.num_arms(), tool = model.num_joints(), n0 = model.num_joints(0);
  // Particular: arm 0 still; the tool then moves at v_T = -K_0^-1 Lambda_bar_0, K_a (v, w) =
  // (v + w x d_a, w) with d_a = P_a - p_Tcom, and arm a >= 1 solves J_a qdot_a = Lambda_bar_a +
  // K_a v_T.
  w.Z_u.setZero();
  const Eigen::Vector3d d0 = w.p_W_last.col(0) - w.p_W_Tcom;
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d f_bar = w.Lambda_bar.block<3, 1>(0, c);
    const Eigen::Vector3d m_bar = w.Lambda_bar.block<3, 1>(3, c);
    w.Z_u.block<3, 1>(tool, c) = -(f_bar - m_bar.cross(d0));
    w.Z_u.block<3, 1>(tool + 3, c) = -m_bar;
  }
  Eigen::Matrix<double, 6, 3> rhs;
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a);
    const Eigen::Vector3d d = w.p_W_last.col(a) - w.p_W_Tcom;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d v_T = w.Z_u.block<3, 1>(tool, c);
      const Eigen::Vector3d omega_T = w.Z_u.block<3, 1>(tool + 3, c);
      rhs.block<3, 1>(0, c) = w.Lambda_bar.block<3, 1>(6 * a, c) + v_T + omega_T.cross(d);
      rhs.block<3, 1>(3, c) = w.Lambda_bar.block<3, 1>(6 * a + 3, c) + omega_T;
    }
    if (na == 6) {
      w.Z_u.middleRows<6>(first) = w.lu_last[a].solve(rhs);
    } else {  // J_a = P R1^T Q1^T: qdot = Q1 R1^-T P^T b
      const auto& qr = w.qr_last[a];
      Eigen::Matrix<double, 6, 3> Pb = qr.colsPermutation().transpose() * rhs;
      qr.matrixQR().topLeftCorner<6, 6>().triangularView<Eigen::Upper>().transpose().solveInPlace(Pb);
      w.Z_u.middleRows(first, na).noalias() = w.Q_last[a].leftCols(6) * Pb;
    }
  }
  // The null-space part: H eta = T^T (U_bar - M Z_p), T the map from (qdot_0, xi) to v.
  w.residual = w.U_bar;
  subtract_inertia_times(model, w, w.Z_u, w.residual);
  auto eta = w.eta.topRows(w.reduced_dim);
  eta.topRows(n0) = w.residual.topRows(n0);
  eta.topRows(n0).noalias() += w.J_T0.transpose() * w.residual.middleRows<6>(tool);
  int col = n0;
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a), extra = na - 6;
    eta.topRows(n0).noalias() += w.Y[a].transpose() * w.residual.middleRows(first, na);
    if (extra > 0) {
      eta.middleRows(col, extra).noalias() =
          w.Q_last[a].rightCols(extra).transpose() * w.residual.middleRows(first, na);
      col += extra;
    }
  }
  w.llt.solveInPlace(eta);
  w.Z_u.topRows(n0) += eta.topRows(n0);
  w.Z_u.middleRows<6>(tool).noalias() += w.J_T0 * eta.topRows(n0);
  col = n0;
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a), extra = na - 6;
    w.Z_u.middleRows(first, na).noalias() += w.Y[a] * eta.topRows(n0);
    if (extra > 0) {
      w.Z_u.middleRows(first, na).noalias() +=
          w.Q_last[a].rightCols(extra) * eta.middleRows(col, extra);
      col += extra;
    }
  }
  // Multipliers: G^T Z_mu = rho = U_bar - M Z_u. Arm a >= 1: J_a^T mu_a = rho_a; the tool's
  // rows: sum_a K_a^T mu_a = -rho_T, K_a^T (f, m) = (f, m + (P_a - p_Tcom) x f).
  w.residual = w.U_bar;
  subtract_inertia_times(model, w, w.Z_u, w.residual);
  Eigen::Matrix<double, 6, 3> wrench = -w.residual.middleRows<6>(tool);
  for (int a = 1; a < arms; ++a) {
    const int first = model.joint_offset(a), na = model.num_joints(a);
    auto mu = w.Z_mu.middleRows<6>(6 * a);
    if (na == 6) {
      mu = w.lu_last[a].transpose().solve(w.residual.middleRows<6>(first));
    } else {  // mu = P R1^-1 Q1^T rho_a
      const auto& qr = w.qr_last[a];
      Eigen::Matrix<double, 6, 3> Qr = w.Q_last[a].leftCols(6).transpose() *
                                       w.residual.middleRows(first, na);
      qr.matrixQR().topLeftCorner<6, 6>().triangularView<Eigen::Upper>().solveInPlace(Qr);
      mu = qr.colsPermutation() * Qr;
    }
    const Eigen::Vector3d d = w.p_W_last.col(a) - w.p_W_Tcom;
    for (int c = 0; c < 3; ++c) {
      wrench.block<3, 1>(0, c) -= mu.block<3, 1>(0, c);
      wrench.block<3, 1>(3, c) -= mu.block<3, 1>(3, c) + d.cross(mu.block<3, 1>(0, c));
    }
  }
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d f = wrench.block<3, 1>(0, c);
    w.Z_mu.block<3, 1>(0, c) = f;
    w.Z_mu.block<3, 1>(3, c) = wrench.block<3, 1>(3, c) - d0.cross(f);
  }
}

// The general route's SVD G = U_G Sigma V^T (full row rank here): the least-norm particular
// solution V Sigma^-1 U_G^T Lambda_bar, the null-space part through Z^T M Z, then
// Z_mu = U_G Sigma^-1 V^T (U_bar - M Z_u).
void solve_adjoint_general(const SpatialModel& model, Scratch& w) {
  const int rank = 6 * model.num_arms();
  const int free = static_cast<int>(w.svd.matrixV().cols()) - rank;
  const auto V_range = w.svd.matrixV().leftCols(rank);
  const auto V_null = w.svd.matrixV().rightCols(free);
  const auto U_G = w.svd.matrixU().leftCols(rank);
  const auto sigma_inverse = w.svd.singularValues().head(rank).cwiseInverse().asDiagonal();
  w.weld_rows.noalias() = U_G.transpose() * w.Lambda_bar;
  w.weld_rows = sigma_inverse * w.weld_rows;
  w.Z_u.noalias() = V_range * w.weld_rows;
  w.residual = w.U_bar;
  subtract_inertia_times(model, w, w.Z_u, w.residual);
  auto eta = w.eta.topRows(free);
  eta.noalias() = V_null.transpose() * w.residual;
  w.llt_general.solveInPlace(eta);
  w.Z_u.noalias() += V_null * eta;
  w.residual = w.U_bar;
  subtract_inertia_times(model, w, w.Z_u, w.residual);
  w.weld_rows.noalias() = V_range.transpose() * w.residual;
  w.weld_rows = sigma_inverse * w.weld_rows;
  w.Z_mu.noalias() = U_G * w.weld_rows;
}

double add_adjoint_terms(const SpatialModel& model, Scratch& w, Eigen::VectorXd& dphi_dq);

// ---- Sensitivities of a scalar function phi of S_F (and S_M) ----

// For W_bar = dphi/dS_F in w.W_bar: sets w.U_bar and w.Lambda_bar to S_F's sensitivities
// and adds the explicit part (G2) into dphi_dq.
void set_S_F_sensitivities(const SpatialModel& model, Scratch& w, Eigen::VectorXd& dphi_dq) {
  const SpatialProblem& p = model.problem();
  // U_bar and Lambda_bar; Q_b as prefix sums of W_bar over each arm.
  w.U_bar.setZero();
  w.Lambda_bar.setZero();
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    const Eigen::Vector3d ref = model.base(a).p;
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (int k = 0; k < count; ++k) {
      sum += w.W_bar.middleRows<3>(3 * (first + k));
      w.Q_prefix.middleRows<3>(3 * (first + k)) = sum;
    }
    w.Lambda_bar.middleRows<3>(6 * a) = sum;
    // Backward: suffix sums over the links b >= k of m_b Q_b and of the (G2) terms.
    Eigen::Matrix3d S0 = Eigen::Matrix3d::Zero(), S1 = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d S4 = Eigen::Matrix3d::Zero(), S_cQ = Eigen::Matrix3d::Zero();
    for (int k = count - 1; k >= 0; --k) {
      const int i = first + k;
      const double m = p.arms[a].links[k].mass;
      const Eigen::Vector3d c = w.p_W_com.col(i) - ref, o = w.p_W_joint.col(i) - ref;
      const Eigen::Vector3d axis = w.axis_W.col(i);
      const Eigen::Matrix3d mQ = m * w.Q_prefix.middleRows<3>(3 * i);
      double term = 0;
      for (int col = 0; col < 3; ++col) {
        const Eigen::Vector3d mQ_c = mQ.col(col), v_b = w.v_com[i].col(col);
        S0.col(col) += mQ_c;
        S1.col(col) += v_b.cross(mQ_c);
        S4.col(col) += mQ_c.cross(c);
        S_cQ.col(col) += c.cross(mQ_c);
        // U_bar's row: sum_{b>=k} m_b (a x (c_b - o)) . Q_b
        w.U_bar(i, col) = axis.dot(S_cQ.col(col) - o.cross(S0.col(col)));
        const Eigen::Vector3d omega_i = w.omega[i].col(col);
        const Eigen::Vector3d v_O_i = w.v_com[i].col(col) - omega_i.cross(c);
        term += axis.dot(S1.col(col)) - axis.cross(v_O_i).dot(S0.col(col)) +
                axis.cross(omega_i).dot(S4.col(col)) -
                S0.col(col).dot(omega_i.cross(axis.cross(o)));
      }
      dphi_dq[i] += term;
    }
  }
}

// S_M's lever (M1): W_bar_k += dphi/dS_F through S_M,k = G_k - r_k x S_F,k, i.e. -V_k x r_k
// per column, r_k = o_k - O.
void fold_moment_lever(const SpatialModel& model, Scratch& w) {
  for (int a = 0; a < model.num_arms(); ++a) {
    const Eigen::Vector3d ref = model.base(a).p;
    for (int k = 0; k < model.num_joints(a); ++k) {
      const int i = model.joint_offset(a) + k;
      const Eigen::Vector3d r = w.p_W_joint.col(i) - ref;
      for (int c = 0; c < 3; ++c) {
        w.W_bar.block<3, 1>(3 * i, c) -= w.V_bar.block<3, 1>(3 * i, c).cross(r);
      }
    }
  }
}

// For V_bar = dphi/dS_M in w.V_bar (after fold_moment_lever and set_S_F_sensitivities): adds
// S_M's sensitivities into w.U_bar and w.Lambda_bar, and its explicit part (M2)-(M3) into dphi_dq.
void add_S_M_sensitivities(const SpatialModel& model, const SpatialEvaluation& result, Scratch& w,
                           Eigen::VectorXd& dphi_dq) {
  const SpatialProblem& p = model.problem();
  for (int a = 0; a < model.num_arms(); ++a) {
    const int first = model.joint_offset(a), count = model.num_joints(a);
    const Eigen::Vector3d ref = model.base(a).p, P = w.p_W_last.col(a);
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();  // X_b = sum of V_bar over the joints up to b
    for (int k = 0; k < count; ++k) {
      sum += w.V_bar.middleRows<3>(3 * (first + k));
      w.V_prefix.middleRows<3>(3 * (first + k)) = sum;
    }
    const Eigen::Matrix3d lambda_f = w.Lambda3.middleRows<3>(6 * a);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d total = sum.col(c);
      w.Lambda_bar.block<3, 1>(6 * a, c) += total.cross(P - ref);
      w.Lambda_bar.block<3, 1>(6 * a + 3, c) += total;
    }
    // Suffix sums over the links b >= k, per column (positions from O; x = X_b,c, y = m x x c):
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d total = sum.col(c);
      Eigen::Vector3d Ix = Eigen::Vector3d::Zero();     // sum I_b x
      Eigen::Vector3d y_sum = Eigen::Vector3d::Zero();  // sum y
      Eigen::Vector3d c_y = Eigen::Vector3d::Zero();    // sum c x y
      Eigen::Vector3d Iw_x = Eigen::Vector3d::Zero();   // sum (I_b omega_b) x x
      Eigen::Vector3d c_vx = Eigen::Vector3d::Zero();   // sum m c x (v x x)
      Eigen::Vector3d vx = Eigen::Vector3d::Zero();     // sum m v x x
      Eigen::Vector3d v_y = Eigen::Vector3d::Zero();    // sum v x y
      Eigen::Matrix3d c_yT = Eigen::Matrix3d::Zero();   // sum c y^T
      Eigen::Vector3d o_SV = Eigen::Vector3d::Zero();   // sum over k > i of o_k x (S_F,k x V_k)
      Eigen::Vector3d SV = Eigen::Vector3d::Zero();     // sum over k > i of S_F,k x V_k
      for (int k = count - 1; k >= 0; --k) {
        const int i = first + k;
        const double m = p.arms[a].links[k].mass;
        const Eigen::Vector3d cb = w.p_W_com.col(i) - ref, o = w.p_W_joint.col(i) - ref;
        const Eigen::Vector3d axis = w.axis_W.col(i);
        const Eigen::Vector3d x = w.V_prefix.block<3, 1>(3 * i, c);
        const Eigen::Vector3d omega_i = w.omega[i].col(c), v_b = w.v_com[i].col(c);
        const Eigen::Vector3d y = m * x.cross(cb);
        const Eigen::Vector3d I_x = w.I_W_link[i] * x;
        Ix += I_x;
        y_sum += y;
        c_y += cb.cross(y);
        Iw_x += (w.I_W_link[i] * omega_i).cross(x);
        c_vx += m * cb.cross(v_b.cross(x));
        vx += m * v_b.cross(x);
        v_y += v_b.cross(y);
        c_yT.noalias() += cb * y.transpose();
        // U_bar (M2): X_b . (angular momentum about O of link b for a unit rate of joint i).
        w.U_bar(i, c) += axis.dot(Ix + c_y - o.cross(y_sum));
        // Explicit (M3), U and Lambda held.
        const Eigen::Vector3d v_O_i = v_b - omega_i.cross(cb);
        const Eigen::Vector3d term = Iw_x - omega_i.cross(Ix) + c_vx - o.cross(vx) + v_y -
                                     v_O_i.cross(y_sum) - c_yT * omega_i +
                                     c_yT.transpose() * omega_i - o.cross(y_sum.cross(omega_i)) -
                                     (o_SV - o.cross(SV)) -
                                     (P - w.p_W_joint.col(i)).cross(lambda_f.col(c).cross(total));
        dphi_dq[i] += axis.dot(term);
        const Eigen::Vector3d S_V =
            result.S_F.block<3, 1>(3 * i, c).cross(w.V_bar.block<3, 1>(3 * i, c));
        SV += S_V;
        o_SV += o.cross(S_V);
      }
    }
  }
}

// The gradient of a scalar function phi of S_F, given W_bar = dphi/dS_F in w.W_bar:
// (G2) and (G3) added into dphi_dq (sized J); returns dphi/ds.
double add_gradient_through_S_F(const SpatialModel& model, Scratch& w, Eigen::VectorXd& dphi_dq) {
  set_S_F_sensitivities(model, w, dphi_dq);
  return add_adjoint_terms(model, w, dphi_dq);
}

// The same for a function of S_F and S_M, given dphi/dS_M in w.V_bar too (W_bar is changed).
double add_gradient_through_S(const SpatialModel& model, const SpatialEvaluation& result,
                              Scratch& w, Eigen::VectorXd& dphi_dq) {
  fold_moment_lever(model, w);
  set_S_F_sensitivities(model, w, dphi_dq);
  add_S_M_sensitivities(model, result, w, dphi_dq);
  return add_adjoint_terms(model, w, dphi_dq);
}

// (G3) for the sensitivities in w.U_bar and w.Lambda_bar: the adjoint solve, then the
// bilinear passes, added into dphi_dq; returns the part of dphi/ds.
double add_adjoint_terms(const SpatialModel& model, Scratch& w, Eigen::VectorXd& dphi_dq) {
  if (w.solved_by_arm0) {
    solve_adjoint_arm0(model, w);
  } else {
    solve_adjoint_general(model, w);
  }
  double dphi_ds = 0;
  for (int col = 0; col < 3; ++col) {
    dphi_ds +=
        add_impulse_map_bilinear(model, w, Eigen::Vector3d::Unit(col), w.Z_u.col(col), 1, dphi_dq);
    add_inertia_bilinear(model, w, w.Z_u.col(col), w.U3.col(col), -1, dphi_dq);
    add_weld_bilinear(model, w, w.Lambda3.col(col), w.Z_u.col(col), 1, dphi_dq);
    add_weld_bilinear(model, w, w.Z_mu.col(col), w.U3.col(col), -1, dphi_dq);
  }
  return dphi_ds;
}

// d(n^T A n)/dq into w.d_mobility by (G1); returns d(n^T A n)/ds.
double mobility_gradient(const SpatialModel& model, Scratch& w) {
  const Eigen::Vector3d& nW = model.n_W();
  w.u.noalias() = w.U3 * nW;
  w.lambda.noalias() = w.Lambda3 * nW;
  w.d_mobility.setZero();
  const double d_ds = add_impulse_map_bilinear(model, w, nW, w.u, 2, w.d_mobility);
  add_inertia_quadratic(model, w, w.u, -1, w.d_mobility);
  add_weld_bilinear(model, w, w.lambda, w.u, 2, w.d_mobility);
  return d_ds;
}

// The argument checks shared by the functions that differentiate a finished evaluation.
void check_evaluated(const char* function, const SpatialModel& model, SpatialData& data) {
  if (!data.fits(model)) detail::throw_argument(function, "data was not built for this model");
  if (data.result.status != EvalStatus::ok) {
    detail::throw_argument(function, "the last evaluation in data is not ok (status " +
                                         std::string(to_string(data.result.status)) + ")");
  }
  if (model.redundant_constraints() != 0) {
    detail::throw_argument(function,
                           "the model's welds are redundant: S_F is a least-norm choice whose "
                           "derivative is not computed");
  }
}

// What both Jacobians start with: the argument checks, then F_imp's gradient (dF_imp/dq left
// in w.d_mobility, which (G1) filled with d(n^T A n)/dq); returns dF_imp/ds.
double start_jacobian(const char* function, const SpatialModel& model, SpatialData& data,
                      const Eigen::Ref<Eigen::MatrixXd>& jacobian, Eigen::Index rows,
                      const char* rows_meaning) {
  check_evaluated(function, model, data);
  detail::check_size(function, "jacobian rows", jacobian.rows(), rows, "the spatial model",
                     rows_meaning);
  detail::check_size(function, "jacobian columns", jacobian.cols(), model.num_joints() + 1,
                     "the spatial model", "SpatialModel::num_joints() + 1");
  SpatialData::Scratch& w = data.scratch();
  const double dnAn_ds = mobility_gradient(model, w);
  const double dF_dnAn = -data.result.F_imp * data.result.F_imp / model.impulse_numerator();
  w.d_mobility *= dF_dnAn;
  return dF_dnAn * dnAn_ds;
}

// Every joint's force impulse F_j = S_F,j F_ext (moments false) or moment impulse M_j =
// S_M,j F_ext (moments true), F_ext = -F_imp n: dF_j = dS_F,j F_ext - (S_F,j n) dF_imp, one
// adjoint per row with F_ext held, plus F_imp's own change.
void joint_impulses_jacobian(const char* function, bool moments, const SpatialModel& model,
                             SpatialData& data, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int jn = model.num_joints();
  SpatialData::Scratch& w = data.scratch();
  const double dF_imp_ds =
      start_jacobian(function, model, data, jacobian, 3 * jn, "3 SpatialModel::num_joints()");
  const SpatialEvaluation& out = data.result;
  const Eigen::Vector3d& nW = model.n_W();
  Scratch::MatrixX3& dphi_dS = moments ? w.V_bar : w.W_bar;
  const Eigen::Matrix<double, Eigen::Dynamic, 3>& S = moments ? out.S_M : out.S_F;
  w.W_bar.setZero();
  w.V_bar.setZero();
  for (int row = 0; row < 3 * jn; ++row) {
    dphi_dS.row(row) = out.F_ext_W.transpose();  // phi = (S F_ext)_row
    w.phi_dq.setZero();
    double ds = 0;
    if (moments) {
      ds = add_gradient_through_S(model, out, w, w.phi_dq);
      w.W_bar.setZero();  // which S_M's lever was folded into
    } else {
      ds = add_gradient_through_S_F(model, w, w.phi_dq);
    }
    dphi_dS.row(row).setZero();
    const double along_n = S.row(row).dot(nW);
    jacobian.row(row).head(jn) = w.phi_dq.transpose() - along_n * w.d_mobility.transpose();
    jacobian(row, jn) = ds - along_n * dF_imp_ds;
  }
}

}  // namespace

SpatialGradient::SpatialGradient(const SpatialModel& model)
    : dF_imp_dq(Eigen::VectorXd::Zero(model.num_joints())),
      d_effective_mass_dq(Eigen::VectorXd::Zero(model.num_joints())),
      dw_ii_dq(Eigen::VectorXd::Zero(model.num_joints())) {}

const SpatialEvaluation& evaluate_with_gradient(const SpatialModel& model, SpatialData& data,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                double s, SpatialGradient& gradient,
                                                SpatialSolver solver) {
  constexpr const char* kFunction = "sawopt::evaluate_with_gradient";
  const auto check = [&](const char* name, Eigen::Index size) {
    detail::check_size(kFunction, name, size, model.num_joints(), "the spatial model",
                       "SpatialModel::num_joints()");
  };
  check("gradient.dF_imp_dq", gradient.dF_imp_dq.size());
  check("gradient.d_effective_mass_dq", gradient.d_effective_mass_dq.size());
  check("gradient.dw_ii_dq", gradient.dw_ii_dq.size());
  const SpatialEvaluation& out = evaluate(model, data, q, s, solver);
  gradient.dF_imp_dq.setZero();
  gradient.d_effective_mass_dq.setZero();
  gradient.dw_ii_dq.setZero();
  gradient.dF_imp_ds = gradient.d_effective_mass_ds = gradient.dw_ii_ds = 0;
  gradient.has_w_ii_gradient = false;
  if (out.status != EvalStatus::ok) return out;

  // (G1), then the chain rule: m_eff = 1 / nAn, F_imp = numerator / (nAn + c).
  SpatialData::Scratch& w = data.scratch();
  const double dnAn_ds = mobility_gradient(model, w);
  const double dF_dnAn = -out.F_imp * out.F_imp / model.impulse_numerator();
  const double dm_dnAn = -out.effective_mass * out.effective_mass;
  gradient.dF_imp_dq = dF_dnAn * w.d_mobility;
  gradient.dF_imp_ds = dF_dnAn * dnAn_ds;
  gradient.d_effective_mass_dq = dm_dnAn * w.d_mobility;
  gradient.d_effective_mass_ds = dm_dnAn * dnAn_ds;

  // w_ii = |det R| for S_F = Q R: W_bar = Q cof(R) (module comment).
  Eigen::Matrix3d R;
  if (model.redundant_constraints() == 0 && detail::thin_qr3(out.S_F, w.Q_prefix, R)) {
    Eigen::Matrix3d cofactor;  // det(R) R^-T, column by column
    cofactor.col(0) = R.col(1).cross(R.col(2));
    cofactor.col(1) = R.col(2).cross(R.col(0));
    cofactor.col(2) = R.col(0).cross(R.col(1));
    w.W_bar.noalias() = w.Q_prefix * cofactor;
    gradient.dw_ii_ds = add_gradient_through_S_F(model, w, gradient.dw_ii_dq);
    gradient.has_w_ii_gradient = true;
  }
  return out;
}

void differentiate_S_F(const SpatialModel& model, SpatialData& data,
                       const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_F,
                       Eigen::Ref<Eigen::VectorXd> dphi_dq, double& dphi_ds) {
  constexpr const char* kFunction = "sawopt::differentiate_S_F";
  check_evaluated(kFunction, model, data);
  detail::check_size(kFunction, "dphi_dS_F rows", dphi_dS_F.rows(), 3 * model.num_joints(),
                     "the spatial model", "3 SpatialModel::num_joints()");
  if (!dphi_dS_F.allFinite()) detail::throw_argument(kFunction, "dphi_dS_F must be finite");
  detail::check_size(kFunction, "dphi_dq", dphi_dq.size(), model.num_joints(),
                     "the spatial model", "SpatialModel::num_joints()");
  SpatialData::Scratch& w = data.scratch();
  w.W_bar = dphi_dS_F;
  w.phi_dq.setZero();
  dphi_ds = add_gradient_through_S_F(model, w, w.phi_dq);
  dphi_dq = w.phi_dq;
}

void differentiate_S(const SpatialModel& model, SpatialData& data,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_F,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_M,
                     Eigen::Ref<Eigen::VectorXd> dphi_dq, double& dphi_ds) {
  constexpr const char* kFunction = "sawopt::differentiate_S";
  check_evaluated(kFunction, model, data);
  const auto check_derivative = [&](const char* name, const auto& derivative) {
    detail::check_size(kFunction, name, derivative.rows(), 3 * model.num_joints(),
                       "the spatial model", "3 SpatialModel::num_joints()");
    if (!derivative.allFinite()) {
      detail::throw_argument(kFunction, std::string(name) + " must be finite");
    }
  };
  check_derivative("dphi_dS_F", dphi_dS_F);
  check_derivative("dphi_dS_M", dphi_dS_M);
  detail::check_size(kFunction, "dphi_dq", dphi_dq.size(), model.num_joints(),
                     "the spatial model", "SpatialModel::num_joints()");
  SpatialData::Scratch& w = data.scratch();
  w.W_bar = dphi_dS_F;
  w.V_bar = dphi_dS_M;
  w.phi_dq.setZero();
  dphi_ds = add_gradient_through_S(model, data.result, w, w.phi_dq);
  dphi_dq = w.phi_dq;
}

void joint_forces_jacobian(const SpatialModel& model, SpatialData& data,
                           Eigen::Ref<Eigen::MatrixXd> jacobian) {
  joint_impulses_jacobian("sawopt::joint_forces_jacobian", false, model, data, jacobian);
}

void joint_moments_jacobian(const SpatialModel& model, SpatialData& data,
                            Eigen::Ref<Eigen::MatrixXd> jacobian) {
  joint_impulses_jacobian("sawopt::joint_moments_jacobian", true, model, data, jacobian);
}

void grasp_impulses_jacobian(const SpatialModel& model, SpatialData& data,
                             Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const int jn = model.num_joints(), rows = 6 * model.num_arms();
  SpatialData::Scratch& w = data.scratch();
  // Grasp impulse r = -(Lambda F_ext)_r, F_ext = -F_imp n: d = -dLambda_r F_ext + (Lambda_r n) dF_imp;
  // the first term is -tr(Lambda_bar^T dLambda) with Lambda_bar's row r = F_ext^T (no U_bar).
  const double dF_imp_ds = start_jacobian("sawopt::grasp_impulses_jacobian", model, data, jacobian,
                                          rows, "6 SpatialModel::num_arms()");
  const SpatialEvaluation& out = data.result;
  const Eigen::Vector3d& nW = model.n_W();
  w.U_bar.setZero();
  w.Lambda_bar.setZero();
  for (int row = 0; row < rows; ++row) {
    w.Lambda_bar.row(row) = out.F_ext_W.transpose();
    w.phi_dq.setZero();
    const double ds = add_adjoint_terms(model, w, w.phi_dq);
    w.Lambda_bar.row(row).setZero();
    const double along_n = w.Lambda3.row(row).dot(nW);
    jacobian.row(row).head(jn) = w.phi_dq.transpose() + along_n * w.d_mobility.transpose();
    jacobian(row, jn) = ds + along_n * dF_imp_ds;
  }
}

}  // namespace sawopt
