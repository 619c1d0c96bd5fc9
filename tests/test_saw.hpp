#pragma once
// The saw that the URDF arms of the tests hold (test_urdf.cpp, test_spatial_kdl.cpp): a
// general tool and task, with no quantity along an axis or zero where the kernel could
// drop a term unnoticed.

#include <string>
#include <utility>

#include <Eigen/Dense>

#include "sawopt/spatial_problem.hpp"

namespace sawopt::test {

/// A one-arm problem named `name`: `arm` on a base pose away from the world origin, holding
/// a 0.8 kg saw (centre of mass off the tool frame's origin, an inertia with a product term,
/// a blade not along an axis of T) that strikes along a general n_W at 1.2 m/s with
/// restitution 0.1. No chip.
inline SpatialProblem holding_test_saw(SpatialArm arm, std::string name) {
  SpatialProblem p;
  p.name = std::move(name);
  arm.base = Pose{{0.2, -0.1, 0.3}, {0.1, -0.2, 0.4}};
  p.arms = {std::move(arm)};
  p.tool.name = "saw";
  p.tool.mass = 0.8;
  p.tool.p_Tcom = {0.1, 0.01, -0.02};
  p.tool.inertia = {0.004, 0.0002, 0, 0.006, 0, 0.007};
  p.tool.p_T_blade_from = {0.05, 0, 0};
  p.tool.p_T_blade_to = {0.35, 0, 0.01};
  p.task.n_W = Eigen::Vector3d(0.3, -1, 0.2).normalized();
  p.task.speed = 1.2;
  p.task.restitution = 0.1;
  return p;
}

}  // namespace sawopt::test
