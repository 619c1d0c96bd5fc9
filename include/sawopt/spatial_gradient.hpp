#pragma once
// Exact gradients of a spatial evaluation with respect to the joint angles and the blade
// fraction (docs/model.md, "Gradients in space").
//
// For a closed chain (two or more arms) the joint angles are not independent: a posture
// must close. The gradient returned is that of the formulas evaluate() applies at any q
// (the tool placed by arm 0, every weld at its own arm's last link), which are smooth near
// the closure; its component along any direction that keeps the chain closed (the null
// space of the closure's Jacobian) is the derivative along the closed postures, which is
// what an optimizer with closure constraints uses. For one arm every direction is such.

#include <Eigen/Core>

#include "sawopt/spatial_evaluation.hpp"
#include "sawopt/spatial_model.hpp"

namespace sawopt {

/// The gradients at one posture; sized once from a model (SpatialGradient(model)), then
/// reused without allocating.
struct SpatialGradient {
  SpatialGradient() = default;
  explicit SpatialGradient(const SpatialModel& model);

  Eigen::VectorXd dF_imp_dq;            ///< N s / rad, one entry per joint of q
  double dF_imp_ds = 0;                 ///< N s per unit blade fraction
  Eigen::VectorXd d_effective_mass_dq;  ///< kg / rad
  double d_effective_mass_ds = 0;       ///< kg per unit blade fraction
  /// Whether dw_ii_dq and dw_ii_ds were computed: true when the status is ok, the model's
  /// welds are independent (SpatialModel::redundant_constraints() == 0) and S_F has full
  /// rank 3. Where the welds are redundant (a planar mechanism written in space) the weld
  /// impulses, and with them S_F, are the least-norm choice among many, and their
  /// derivative is not computed; where S_F loses rank, w_ii = 0 is not differentiable.
  bool has_w_ii_gradient = false;
  Eigen::VectorXd dw_ii_dq;             ///< per rad (w_ii is dimensionless)
  double dw_ii_ds = 0;                  ///< per unit blade fraction
};

/// evaluate(model, data, q, s, solver), then the gradients of F_imp, of the effective mass
/// and of w_ii into `gradient` (zeros unless the status is ok). Checks its arguments as
/// evaluate() does, and `gradient` must be sized for the model (ArgumentError otherwise).
/// Allocates nothing; its cost is evaluate()'s plus a fixed number of passes over the joints
/// and one more solve with the factorization evaluate() made (w_ii's adjoint), whatever the
/// number of joints.
const SpatialEvaluation& evaluate_with_gradient(const SpatialModel& model, SpatialData& data,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                double s, SpatialGradient& gradient,
                                                SpatialSolver solver = SpatialSolver::automatic);

/// The gradient of any scalar function phi of S_F (3J x 3, per unit impulse at C), given
/// dphi_dS_F (its derivative, S_F's layout), with respect to q (into dphi_dq, J entries) and
/// s (into dphi_ds), at the posture data holds: call it after evaluate() (or
/// evaluate_with_gradient()) returned status ok for (model, data). One adjoint solve and a
/// fixed number of passes over the joints; allocates nothing. w_ii's gradient is the case
/// dphi_dS_F = w_ii S_F (S_F^T S_F)^-1. Throws ArgumentError if data does not hold an ok
/// evaluation of this model, if the model's welds are redundant (S_F is then a least-norm
/// choice, see SpatialGradient::has_w_ii_gradient), or on a wrong size or a non-finite entry.
void differentiate_S_F(const SpatialModel& model, SpatialData& data,
                       const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_F,
                       Eigen::Ref<Eigen::VectorXd> dphi_dq, double& dphi_ds);

/// The same for a scalar function phi of S_F and S_M (3J x 3, the joints' moments per unit
/// impulse at C, about each joint's origin), given both derivatives: one adjoint solve and a
/// fixed number of passes over the joints, whatever phi; allocates nothing. Same calling
/// conditions and errors as differentiate_S_F().
void differentiate_S(const SpatialModel& model, SpatialData& data,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_F,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& dphi_dS_M,
                     Eigen::Ref<Eigen::VectorXd> dphi_dq, double& dphi_ds);

/// The Jacobian of every joint's force impulse (SpatialEvaluation::joint_forces_W read
/// column by column: row 3 j + c is joint j's component c, in N s) with respect to (q, s):
/// 3J x (J + 1), the last column d/ds. As differentiate_S_F(): after an ok evaluation, for
/// models with independent welds, same errors; one adjoint solve per row (O(J^2) in all),
/// no allocation.
void joint_forces_jacobian(const SpatialModel& model, SpatialData& data,
                           Eigen::Ref<Eigen::MatrixXd> jacobian);

/// The Jacobian of every joint's moment impulse (SpatialEvaluation::joint_moments_W column by
/// column, about each joint's origin, N m s) with respect to (q, s): 3J x (J + 1), as
/// joint_forces_jacobian() (same conditions, errors and cost).
void joint_moments_jacobian(const SpatialModel& model, SpatialData& data,
                            Eigen::Ref<Eigen::MatrixXd> jacobian);

/// The Jacobian of every grasp impulse with respect to (q, s): 6N x (J + 1), rows 6 a .. 6 a + 2
/// arm a's grasp force (SpatialEvaluation::grasp_forces_W, N s), 6 a + 3 .. 6 a + 5 its moment
/// (grasp_moments_W, N m s), the last column d/ds. As joint_forces_jacobian(): after an ok
/// evaluation, for models with independent welds, one adjoint solve per row, no allocation.
void grasp_impulses_jacobian(const SpatialModel& model, SpatialData& data,
                             Eigen::Ref<Eigen::MatrixXd> jacobian);

}  // namespace sawopt
