#pragma once
// Test-only reference: the spatial impact problem (docs/model.md, Spatial arms) in maximal
// coordinates, sharing no code with sawopt's spatial kernel, its kinematics included.
//
// Every body (each link of each arm, and the tool) has six velocity coordinates
// u_b = (v_com, omega) in W and the inertia diag(m I, I_W) at its own centre of mass.
// Every revolute joint is 5 rows (the two bodies' material points at the joint's origin
// have the same velocity; their angular velocities agree along two unit vectors normal to
// the axis), joint 0's proximal body being the fixed ground; every weld (last link ->
// tool) is 6 rows about the last link frame's origin. One KKT system
//
//     [ M   G^T ] [ du ]   [ B^T F ]
//     [ G   0   ] [ mu ] = [   0   ],      lambda = -mu,
//
// solved by a complete orthogonal decomposition (the least-norm solution where rows are
// redundant), then the multipliers moved along the null space of G^T to the least-norm
// weld impulses. lambda of a joint's rows is the impulse its proximal body exerts on its
// distal body: force lambda_t, moment u1 lambda_r1 + u2 lambda_r2 about the joint's origin.

#include <vector>

#include <Eigen/Dense>

#include "sawopt/spatial.hpp"

namespace sawopt::reference {

/// The rotation of `rpy` composed from three angle-axis rotations (URDF's convention).
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy);
/// The roll, pitch, yaw of R (pitch in (-pi/2, pi/2)).
Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R);

/// Homogeneous 4 x 4 placements of every link frame (arm then joint order) and of every
/// joint frame, and the tool frame from arm 0.
struct SpatialFrames {
  std::vector<Eigen::Matrix4d> link, joint;
  std::vector<Eigen::Matrix4d> last;  ///< per arm: the last link frame
  Eigen::Matrix4d tool;
};
SpatialFrames spatial_frames(const SpatialProblem& problem, const Eigen::VectorXd& q);

struct SpatialMaximalResult {
  bool singular = false;
  double F_imp = 0, effective_mass = 0, w_ii = 0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, Eigen::Dynamic, 3> S_F, S_M;    ///< 3J x 3
  Eigen::Matrix3Xd joint_forces, joint_moments;        ///< 3 x J, for F_ext = -F_imp n
  Eigen::Matrix3Xd grasp_forces, grasp_moments;        ///< 3 x N, link on tool
};

SpatialMaximalResult spatial_maximal(const SpatialProblem& problem, const Eigen::VectorXd& q,
                                     double s);

/// Total linear momentum and angular momentum about `about` (W) of every link and the
/// tool, for joint rates qdot and the tool's com velocity and angular velocity (W).
struct Momentum {
  Eigen::Vector3d linear{0, 0, 0}, angular{0, 0, 0};
};
Momentum spatial_momentum(const SpatialProblem& problem, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qdot, const Eigen::Vector3d& v_tool_com,
                          const Eigen::Vector3d& omega_tool, const Eigen::Vector3d& about);

}  // namespace sawopt::reference
