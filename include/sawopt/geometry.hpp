#pragma once
// The impulse geometries of one evaluated posture, as sampled closed curves (paper VI,
// drawn in Fig. 8 and 9). Sample k uses the unit direction u_k = (cos t_k, sin t_k),
// t_k = 2 pi k / samples, in W. Every curve is centrally symmetric.

#include <vector>

#include <Eigen/Core>

#include "sawopt/evaluation.hpp"

namespace sawopt {

struct ImpulseGeometry {
  /// Walker's dynamic impulse ellipse (eq. 31): the boundary F^T A F = 1, F = u / sqrt(u^T A u).
  /// Units N s / sqrt(kg m^2/s^2)... i.e. sqrt(kg) (an impulse per unit joint-rate change).
  Eigen::Matrix2Xd dynamic_ellipse;
  /// The normalized impact geometry (eq. 32-34): for each u, the impulse on the work for a
  /// unit approach speed along u, F(u) u with F(u) = (1 + e) / (u^T A u + c(u)), c the
  /// chip term along u (0 for a rigid object). N s per m/s (= kg). The point along n times
  /// task.speed is F_imp n.
  Eigen::Matrix2Xd external;
  /// For every joint (arm then joint order), the image of `external` through that joint's
  /// rows of S: S_j (-F(u) u), the joint's impulse per unit approach speed (kg).
  std::vector<Eigen::Matrix2Xd> internal;
};

/// Samples the geometries of `evaluation` at `samples` directions. Allocates. Throws
/// sawopt::ArgumentError when samples < 1, when evaluation.status is not ok, or when the
/// evaluation's S, joint_impulses_W or p_W_joints do not have the sizes `model` gives them
/// (as for an Evaluation filled through a Data of another model).
ImpulseGeometry impulse_geometry(const Model& model, const Evaluation& evaluation, int samples);

/// The area enclosed by the closed polygon whose vertices are the columns of `curve` (in
/// order, the last joined back to the first), by the shoelace formula
/// A = |sum_k (x_k y_{k+1} - x_{k+1} y_k)| / 2: the absolute value, so either orientation
/// gives the same area. For a curve of ImpulseGeometry (N s per m/s, i.e. kg) the area is in
/// kg^2; the polygon through K samples of a smooth convex curve falls short of the curve's
/// area by O(1/K^2). A curve that crosses itself gets the net of its signed lobes. Throws
/// sawopt::ArgumentError when curve has fewer than 3 columns or a non-finite entry.
double enclosed_area(const Eigen::Matrix2Xd& curve);

}  // namespace sawopt
