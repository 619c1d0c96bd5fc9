#pragma once
// Private to the physics layer: what SpatialModel's constructor needs from the spatial kernel.

#include <Eigen/Core>

#include "sawopt/spatial.hpp"

namespace sawopt::detail {

/// Relative threshold on the singular values of the weld constraints G (below it times the
/// largest, a direction counts as redundant).
inline constexpr double kWeldRankTolerance = 1e-9;

/// The rank of the weld constraints G (6 rows per arm) at joint angles q, closed or not.
int spatial_weld_rank(const SpatialModel& model, const Eigen::VectorXd& q);

}  // namespace sawopt::detail
