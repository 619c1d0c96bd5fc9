#pragma once
// Private to the physics layer: the per-thread scratch of the spatial kernel
// (SpatialData::Scratch), shared by evaluate() (spatial_kernel.cpp) and its gradients
// (spatial_gradient.cpp). Every buffer is sized once, from the model, so that an
// evaluation allocates nothing.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "sawopt/spatial_evaluation.hpp"

namespace sawopt {
namespace detail {

/// L L^T X = B in place, L the lower triangle of `L` (the upper one is not read). For the
/// sizes of the reduced inertias (6 to 20 unknowns, 3 to 8 right-hand sides) these loops cost
/// a fraction of Eigen's blocked triangular solvers, and with fixed sizes they unroll. The
/// right-hand sides advance together, row by row, so that their substitutions' chains
/// overlap, and each row multiplies by its pivot's inverse, which depends on L alone (a
/// division's latency is several multiplications').
template <typename Factor, typename Rhs>
void cholesky_solve_in_place(const Factor& L, Rhs& B) {
  const Eigen::Index n = L.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double inverse = 1 / L(i, i);  // (off the chains: it depends on L alone)
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      double v = B(i, c);
      for (Eigen::Index k = 0; k < i; ++k) v -= L(i, k) * B(k, c);
      B(i, c) = v * inverse;
    }
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const double inverse = 1 / L(i, i);
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      double v = B(i, c);
      for (Eigen::Index k = i + 1; k < n; ++k) v -= L(k, i) * B(k, c);
      B(i, c) = v * inverse;
    }
  }
}

/// The Cholesky factorization H = L L^T of a small symmetric positive definite matrix (a
/// reduced inertia), by plain loops: for these sizes they cost a fraction of Eigen::LLT,
/// which also computes H's l1 norm for a condition estimate. Sized once; compute() and
/// solveInPlace() allocate nothing. matrixLLT() holds L in its lower triangle (the upper
/// one keeps H's).
class SmallLLT {
 public:
  SmallLLT() = default;
  explicit SmallLLT(Eigen::Index n) : factor_(n, n) {}

  /// Factors H (n x n, fixed or dynamic size; only its lower triangle is read). False where
  /// a pivot is not positive (H is not positive definite); L is then partly written.
  template <typename MatrixH>
  bool compute(const Eigen::MatrixBase<MatrixH>& H) {
    constexpr int N = MatrixH::RowsAtCompileTime;
    if constexpr (N != Eigen::Dynamic) {
      Eigen::Map<Eigen::Matrix<double, N, N>> L(factor_.data());  // same storage, fixed size
      L = H;
      return factor_in_place(L);
    } else {
      factor_ = H;  // same size: no allocation
      return factor_in_place(factor_);
    }
  }
  const Eigen::MatrixXd& matrixLLT() const { return factor_; }
  Eigen::Index rows() const { return factor_.rows(); }
  Eigen::Index cols() const { return factor_.cols(); }
  /// B := H^-1 B, column by column.
  template <typename Derived>
  void solveInPlace(const Eigen::MatrixBase<Derived>& B) const {
    auto& X = const_cast<Eigen::MatrixBase<Derived>&>(B).derived();  // as Eigen::LLT does
    cholesky_solve_in_place(factor_, X);
  }

 private:
  // Column by column: L(j, j) = sqrt(H(j, j) - sum_k L(j, k)^2), then the column below it.
  template <typename MatrixL>
  static bool factor_in_place(MatrixL& L) {
    const Eigen::Index n = L.rows();
    for (Eigen::Index j = 0; j < n; ++j) {
      double pivot = L(j, j);
      for (Eigen::Index k = 0; k < j; ++k) pivot -= L(j, k) * L(j, k);
      if (!(pivot > 0)) return false;
      pivot = std::sqrt(pivot);
      L(j, j) = pivot;
      const double inverse = 1 / pivot;
      for (Eigen::Index i = j + 1; i < n; ++i) {
        double v = L(i, j);
        for (Eigen::Index k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
        L(i, j) = v * inverse;
      }
    }
    return true;
  }

  Eigen::MatrixXd factor_;
};

/// Eigen::PartialPivLU of a 6 x 6 matrix whose factorization is written out: the same
/// pivots and operations as Eigen's unblocked LU, but for multiplying by each pivot's inverse
/// where Eigen divides by the pivot (L's entries may differ by an ulp), with Eigen's solve()
/// and transpose().solve() inherited; for this size the loops cost a fraction of Eigen's
/// generic pivot search and block updates.
class SmallLU6 : public Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> {
 public:
  template <typename MatrixJ>
  void factor(const Eigen::MatrixBase<MatrixJ>& J) {
    m_lu = J;
    m_l1_norm = m_lu.cwiseAbs().colwise().sum().maxCoeff();
    int swaps = 0;
    for (int k = 0; k < 5; ++k) {
      int pivot_row = k;  // the first largest |entry| on or below the diagonal
      double biggest = std::abs(m_lu(k, k));
      for (int i = k + 1; i < 6; ++i) {
        const double score = std::abs(m_lu(i, k));
        if (score > biggest) biggest = score, pivot_row = i;
      }
      m_rowsTranspositions.indices()[k] = pivot_row;
      if (biggest != 0) {
        if (pivot_row != k) {
          m_lu.row(k).swap(m_lu.row(pivot_row));
          ++swaps;
        }
        const double inverse = 1 / m_lu(k, k);
        for (int i = k + 1; i < 6; ++i) m_lu(i, k) *= inverse;
      }
      for (int j = k + 1; j < 6; ++j) {
        const double u = m_lu(k, j);
        for (int i = k + 1; i < 6; ++i) m_lu(i, j) -= m_lu(i, k) * u;
      }
    }
    m_rowsTranspositions.indices()[5] = 5;
    m_det_p = (swaps % 2) ? -1 : 1;
    m_p = m_rowsTranspositions;
    m_isInitialized = true;
  }
};

}  // namespace detail

struct SpatialData::Scratch {
  using MatrixX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

  // ---- Kinematics (per joint: index in q) ----
  std::vector<Eigen::Matrix3d> R_W_link, I_W_link;  ///< link frame; link inertia in W
  Eigen::Matrix3Xd p_W_joint, axis_W, p_W_com;      ///< joint origin, unit axis, link com
  std::vector<Eigen::Matrix3d> R_W_last;            ///< per arm: last link frame in W
  Eigen::Matrix3Xd p_W_last;                        ///< per arm: its origin P_a in W
  Eigen::Matrix3d R_WT;
  Eigen::Vector3d p_WT, p_W_Tcom, r_C;              ///< r_C = p_WC - p_W_Tcom
  Eigen::Matrix3d I_W_tool;
  Eigen::Matrix3d I_tool_inverse_T;                 ///< the tool's inverse inertia, in T (constant)
  Eigen::MatrixXd M;                                ///< (J+6)^2: blkdiag(M_a, m_T I, I_T_W)
  Eigen::Matrix3Xd screw_v;                         ///< per joint: (o - arm's base point) x axis

  // ---- The response per unit impulse at C, from either route ----
  MatrixX3 U3;       ///< (J+6) x 3: jump of (every qdot, v_Tcom, omega_T) per unit F
  MatrixX3 Lambda3;  ///< 6N x 3: per arm, the tool's impulse on the last link (force, moment about P_a)

  // ---- The general route: the null space of the welds G (an SVD) ----
  int free_dim;  ///< n - rank(G) at a generic posture (declared before the buffers below)
  Eigen::MatrixXd G, B, ZtM, MZ;
  MatrixX3 X, R3, VtR;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  Eigen::LLT<Eigen::MatrixXd> llt_general;  ///< of Z^T M Z

  // ---- The arm-0 route: arm 0's joint rates (and the others' self-motions) as coordinates ----
  // For every arm a >= 1: J_a qdot_a = J_{0 at P_a} qdot_0, solved through a pivoted QR of J_a^T
  // (J_a^T P = Q R): qdot_a = Y_a qdot_0 + N_a xi_a, N_a = Q's last n_a - 6 columns.
  bool arm0_route_possible;  ///< every arm a >= 1 has at least 6 joints, no generic redundancy
  int reduced_dim;               ///< n_0 + sum_{a >= 1} (n_a - 6)
  Matrix6X J_T0;                     ///< 6 x n_0: (v_Tcom, omega_T) per arm-0 joint rate
  Matrix6X MJ_T0;                    ///< 6 x n_0: the tool's inertia times J_T0
  std::vector<Matrix6X> J_last;      ///< per arm a >= 1: the last link's (v at P_a, omega) per joint rate
  std::vector<Matrix6X> J_0_at;      ///< per arm a >= 1: arm 0's joints moving the tool at P_a
  std::vector<Eigen::ColPivHouseholderQR<Eigen::MatrixXd>> qr_last;  ///< of J_a^T (n_a > 6)
  std::vector<detail::SmallLU6> lu_last;  ///< of J_a (n_a = 6)
  std::vector<Eigen::MatrixXd> Q_last;                               ///< n_a x n_a
  std::vector<Eigen::MatrixXd> Y, MY, MN;                            ///< n_a x n_0, n_a x n_0, n_a x (n_a-6)
  std::vector<Eigen::VectorXd> householder_workspace;               ///< n_a each
  Matrix6X Pb;                       ///< 6 x n_0
  bool six_joint_arms;               ///< the arm-0 route with every arm of six joints (fixed sizes)
  Eigen::MatrixXd H;                 ///< reduced inertia, reduced_dim^2
  detail::SmallLLT llt;              ///< of H
  MatrixX3 Xr;                       ///< reduced_dim x 3
  Eigen::Matrix<double, 6, 3> rhs6;
  MatrixX3 rhs_arm;                  ///< max joints x 3

  // ---- Newton-Euler and w_ii ----
  std::vector<Eigen::Matrix3d> v_com, omega;        ///< per link, per unit impulse
  MatrixX3 S_work;                                  ///< 3J x 3, for w_ii's Gram-Schmidt (Q of S_F = Q R)

  // ---- Gradients ----
  bool solved_by_arm0 = false;       ///< the last evaluate() took the arm-0 route
  Eigen::Matrix3Xd twist_omega, twist_v_O;  ///< each link's twist (omega, v at the arm's base point)
  Eigen::VectorXd u, u_plus, u_minus;       ///< (J+6): coordinate velocities (one column)
  Eigen::VectorXd lambda;                   ///< 6N: weld impulses (one column)
  Eigen::VectorXd d_mobility;  ///< J: d(n^T A n)/dq ((G1)); the Jacobians scale it to dF_imp/dq
  Eigen::VectorXd phi_dq;      ///< J: the gradient of one function being built
  MatrixX3 W_bar;     ///< 3J x 3: dphi/dS_F of the function differentiated (w_ii's, or given)
  MatrixX3 Q_prefix;  ///< 3J x 3: per link b, the sum of W_bar over the joints up to b
  MatrixX3 V_bar;     ///< 3J x 3: dphi/dS_M of the function differentiated (given)
  MatrixX3 V_prefix;  ///< 3J x 3: per link b, the sum of V_bar over the joints up to b
  MatrixX3 U_bar;     ///< (J+6) x 3: the function's sensitivity to U3
  MatrixX3 Lambda_bar;  ///< 6N x 3: the function's sensitivity to -Lambda3
  MatrixX3 Z_u;       ///< (J+6) x 3: the adjoint's coordinate part
  MatrixX3 Z_mu;      ///< 6N x 3: the adjoint's multiplier part
  MatrixX3 residual;  ///< (J+6) x 3
  MatrixX3 eta;       ///< max(reduced_dim, free_dim) x 3: the adjoint in the null space
  MatrixX3 weld_rows; ///< 6N x 3

  Scratch(const SpatialModel& model);
};

namespace detail {

/// Fills the kinematic part of the scratch: every arm's frames, the tool's pose from arm 0.
void spatial_forward_kinematics(const SpatialModel& model,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                SpatialData::Scratch& w);

/// [v]x, the matrix of v x (.).
Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v);

}  // namespace detail
}  // namespace sawopt
