#pragma once
// Data's scratch (evaluation.hpp), shared by the physics sources that evaluate into it.

#include <Eigen/Core>
#include <Eigen/QR>

#include "physics/kernel.hpp"
#include "physics/minimax.hpp"
#include "sawopt/evaluation.hpp"

namespace sawopt {

/// The stroke's linear algebra (stroke.cpp), sized once: E u = b with u = (qdot, omega) (or
/// qdot alone when the task fixes omega), the pivoted QR of E^T, a particular solution and
/// the null space, and the minimax program over the null space.
struct StrokeScratch {
  Eigen::MatrixXd E;                 // 3N x U
  Eigen::VectorXd b;                 // 3N
  Eigen::MatrixXd Et;                // U x 3N, E^T
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  Eigen::MatrixXd Q;                 // U x U
  Eigen::VectorXd householder_work;  // U
  Eigen::VectorXd Ptb;               // 3N, P^T b
  Eigen::VectorXd u0, u;             // U
  Eigen::VectorXd c, w, z;           // rows of the minimax program, its variables
  Eigen::MatrixXd B;                 // J x U
  detail::MinimaxSolver minimax;
  explicit StrokeScratch(const Model& m);
};

struct Data::Scratch {
  detail::Buffers<double> real;
  detail::Buffers<detail::Dual8> dual;
  detail::KernelOut<double> out_real;
  detail::KernelOut<detail::Dual8> out_dual;
  StrokeScratch stroke;
  explicit Scratch(const Model& m) : real(m), dual(m), stroke(m) {}
};

namespace detail {
/// The stroke of data.result's posture into data.result.stroke (stroke.cpp), unchecked.
void compute_stroke(const Model& model, Data& data);
}  // namespace detail

}  // namespace sawopt
