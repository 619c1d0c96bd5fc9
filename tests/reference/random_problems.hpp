#pragma once
// Test-only: seeded generators of general, non-zero random problems with a posture that
// closes exactly (to round-off). Problems are built as plain structs, as a validated
// problem would be (direction normalised, names unique), without the JSON loader.

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "sawopt/problem.hpp"

namespace sawopt::reference {

struct RandomOptions {
  int min_arms = 1, max_arms = 3;
  int min_links = 1, max_links = 4;
  /// Probability that the task has a chip (else rigid), and of a non-zero restitution.
  double chip_probability = 0.5;
  double restitution_probability = 0.5;
  /// Least mobility (degrees of freedom: links + 3 - 2 * arms) of the drawn mechanism;
  /// link counts are re-drawn until it is met (0 allows immobile structures).
  int min_mobility = 1;
};

struct RandomCase {
  Problem problem;
  Eigen::VectorXd q;  ///< every joint angle, arm then joint order, wrists included
  double s = 0;       ///< blade fraction
};

/// A random problem and a closed posture. Arm 0's base pose and every joint angle are
/// drawn; the tool pose follows from arm 0; every other arm's base pose is then chosen so
/// that its tip meets its grasp point with the same tool angle.
RandomCase random_case(std::mt19937_64& rng, const RandomOptions& options = {});

/// Re-places the bases of arms 1.. so that posture q closes exactly for `problem`
/// (the construction random_case uses; q itself is not changed).
void close_chain(Problem& problem, const Eigen::VectorXd& q);

}  // namespace sawopt::reference
