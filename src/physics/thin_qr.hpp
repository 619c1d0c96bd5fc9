#pragma once
// Private to the physics layer: the thin QR factorization of a tall three-column matrix by
// modified Gram-Schmidt with one re-orthogonalisation pass (twice is enough: R stays
// accurate to round-off however close to rank-deficient the columns are). Used for w_ii
// where S_F's columns are nearly dependent (evaluate() otherwise takes it from the Gram
// matrix) and for w_ii's derivative, which needs R.

#include <Eigen/Core>

namespace sawopt::detail {

/// S = Q R with Q (S's size) orthonormal columns and R upper triangular with a positive
/// diagonal. Returns false, leaving Q and R partly written, if a column of S depends on the
/// ones before it exactly (a zero pivot).
template <typename MatrixS, typename MatrixQ>
bool thin_qr3(const MatrixS& S, MatrixQ& Q, Eigen::Matrix3d& R) {
  Q = S;
  R.setZero();
  for (int k = 0; k < 3; ++k) {
    for (int pass = 0; pass < 2; ++pass) {
      for (int j = 0; j < k; ++j) {
        const double r = Q.col(j).dot(Q.col(k));
        R(j, k) += r;
        Q.col(k) -= r * Q.col(j);
      }
    }
    const double norm = Q.col(k).norm();
    if (!(norm > 0)) return false;
    R(k, k) = norm;
    Q.col(k) /= norm;
  }
  return true;
}

}  // namespace sawopt::detail
