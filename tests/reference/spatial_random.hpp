#pragma once
// Test-only: seeded random spatial problems with a posture that closes exactly (to
// round-off), and the planar problems written as spatial ones.

#include <random>

#include <Eigen/Core>

#include "sawopt/problem.hpp"
#include "sawopt/spatial.hpp"

namespace sawopt::reference {

struct SpatialRandomOptions {
  int min_arms = 1, max_arms = 3;
  int min_joints = 2, max_joints = 7;
  double massless_probability = 0.2;  ///< per link, never the last link of an arm
  double chip_probability = 0.5;
  double armature_probability = 0.0;  ///< per joint
};

struct SpatialRandomCase {
  SpatialProblem problem;
  Eigen::VectorXd q;
  double s = 0;
};

/// Random axes, origins, masses, centres of mass and inertias; arm 0's posture is drawn and
/// fixes the tool's pose; every other arm gets a random posture and the grasp that puts
/// its last link on the tool. The total mobility (joints + 6 - 6 arms) is at least 1.
SpatialRandomCase random_spatial_case(std::mt19937_64& rng, const SpatialRandomOptions& options = {});

/// A planar problem written in space: every axis z, every origin in the plane z = 0; each
/// planar wrist becomes a joint followed by a massless hand link whose frame sits at the
/// grasp point and is welded to the tool. Out-of-plane inertias are chosen as the planar
/// z inertia (the in-plane motion does not see them). The joint angles are the planar ones.
SpatialProblem embed_planar(const Problem& planar);

}  // namespace sawopt::reference
