// Exact gradients of the spatial evaluation (spatial_gradient.hpp: F_imp, the effective mass,
// w_ii, every joint's force and moment impulse, every grasp impulse) against central finite
// differences of evaluate(): for one arm along every joint angle, for closed chains along
// random directions that keep the chain closed (the null space of the closure's Jacobian,
// built here from the evaluation's joint axes and origins), and along the blade fraction;
// with both solver routes, massless links, armature and chips.

#include <algorithm>
#include <cmath>
#include <random>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "reference/spatial_random.hpp"
#include "sawopt/spatial.hpp"

namespace {

using sawopt::EvalStatus;
using sawopt::SpatialData;
using sawopt::SpatialEvaluation;
using sawopt::SpatialGradient;
using sawopt::SpatialModel;
using sawopt::SpatialSolver;
namespace ref = sawopt::reference;

// The closure's Jacobian at a closed posture: for every arm a >= 1, the twist of its last
// link at P_a minus the twist arm 0 gives the tool at P_a (6 rows per arm).
Eigen::MatrixXd closure_jacobian(const SpatialModel& model, const SpatialEvaluation& e) {
  const int arms = model.num_arms();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(6 * std::max(0, arms - 1), model.num_joints());
  auto fill = [&](int row, int arm, const Eigen::Vector3d& P, double sign) {
    for (int k = 0; k < model.num_joints(arm); ++k) {
      const int i = model.joint_offset(arm) + k;
      const Eigen::Vector3d axis = e.axes_W.col(i);
      C.block<3, 1>(row, i) += sign * axis.cross(P - e.p_W_joints.col(i));
      C.block<3, 1>(row + 3, i) += sign * axis;
    }
  };
  for (int a = 1; a < arms; ++a) {
    const Eigen::Vector3d P = e.p_W_grasps.col(a);
    fill(6 * (a - 1), a, P, 1.0);
    fill(6 * (a - 1), 0, P, -1.0);
  }
  return C;
}

struct Values {
  double F_imp, effective_mass, w_ii;
  Eigen::VectorXd joint_forces;  // joint_forces_W column by column
  Eigen::VectorXd joint_moments; // joint_moments_W column by column
  Eigen::VectorXd grasps;        // per arm: grasp force, then grasp moment
};
Values values_at(const SpatialModel& model, SpatialData& data, const Eigen::VectorXd& q, double s,
                 SpatialSolver solver) {
  const SpatialEvaluation& e = sawopt::evaluate(model, data, q, s, solver);
  REQUIRE(e.status == EvalStatus::ok);
  Eigen::VectorXd grasps(6 * model.num_arms());
  for (int a = 0; a < model.num_arms(); ++a) {
    grasps.segment<3>(6 * a) = e.grasp_forces_W.col(a);
    grasps.segment<3>(6 * a + 3) = e.grasp_moments_W.col(a);
  }
  return {e.F_imp, e.effective_mass, e.w_ii, e.joint_forces_W.reshaped(),
          e.joint_moments_W.reshaped(), grasps};
}

// Central differences along direction t (in q) or along s; compares with the gradient.
// Returns the number of comparisons made.
int check_directions(const ref::SpatialRandomCase& c, SpatialSolver solver, std::mt19937_64& rng) {
  const SpatialModel model(c.problem);
  SpatialData data(model), probe(model);
  SpatialGradient g(model);
  const SpatialEvaluation& e = sawopt::evaluate_with_gradient(model, data, c.q, c.s, g, solver);
  if (e.status != EvalStatus::ok) return 0;
  double mass = c.problem.tool.mass;
  for (const auto& arm : c.problem.arms)
    for (const auto& link : arm.links) mass += link.mass;
  if (e.effective_mass > 1e2 * mass) return 0;  // near a singularity FD is not a fair judge
  const double F0 = e.F_imp, m0 = e.effective_mass, w0 = e.w_ii;
  // w_ii's gradient exists wherever the welds are independent (S_F of full rank is generic).
  CHECK(g.has_w_ii_gradient == (model.redundant_constraints() == 0));
  Eigen::MatrixXd force_jacobian(3 * model.num_joints(), model.num_joints() + 1);
  Eigen::MatrixXd moment_jacobian(3 * model.num_joints(), model.num_joints() + 1);
  Eigen::MatrixXd grasp_jacobian(6 * model.num_arms(), model.num_joints() + 1);
  if (g.has_w_ii_gradient) {
    sawopt::joint_forces_jacobian(model, data, force_jacobian);
    sawopt::joint_moments_jacobian(model, data, moment_jacobian);
    sawopt::grasp_impulses_jacobian(model, data, grasp_jacobian);
  }
  const double force_scale = e.joint_forces_W.colwise().norm().maxCoeff();
  const double moment_scale = e.joint_moments_W.colwise().norm().maxCoeff();
  const double grasp_scale =
      std::max(e.grasp_forces_W.colwise().norm().maxCoeff(), e.grasp_moments_W.colwise().norm().maxCoeff());

  // Directions: every joint (one arm), or random closure-keeping ones.
  std::vector<Eigen::VectorXd> directions;
  if (model.num_arms() == 1) {
    for (int i = 0; i < model.num_joints(); ++i) {
      directions.push_back(Eigen::VectorXd::Unit(model.num_joints(), i));
    }
  } else {
    const Eigen::MatrixXd C = closure_jacobian(model, e);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(C, Eigen::ComputeFullV);
    int rank = 0;
    while (rank < svd.singularValues().size() &&
           svd.singularValues()[rank] > 1e-9 * svd.singularValues()[0])
      ++rank;
    const Eigen::MatrixXd N = svd.matrixV().rightCols(model.num_joints() - rank);
    if (N.cols() == 0) return 0;
    std::normal_distribution<double> normal;
    for (int d = 0; d < 4; ++d) {
      Eigen::VectorXd w(N.cols());
      for (int k = 0; k < w.size(); ++k) w[k] = normal(rng);
      directions.push_back((N * w).normalized());
      CHECK((C * directions.back()).norm() < 1e-9);
    }
  }
  const double h = 1e-6;
  int compared = 0;
  for (const Eigen::VectorXd& t : directions) {
    const Values plus = values_at(model, probe, c.q + h * t, c.s, solver);
    const Values minus = values_at(model, probe, c.q - h * t, c.s, solver);
    const double dF = (plus.F_imp - minus.F_imp) / (2 * h);
    const double dm = (plus.effective_mass - minus.effective_mass) / (2 * h);
    CHECK(std::abs(g.dF_imp_dq.dot(t) - dF) <= 2e-6 * F0 + 1e-6 * std::abs(dF));
    CHECK(std::abs(g.d_effective_mass_dq.dot(t) - dm) <= 2e-6 * m0 + 1e-6 * std::abs(dm));
    if (g.has_w_ii_gradient) {
      const double dw = (plus.w_ii - minus.w_ii) / (2 * h);
      CHECK(std::abs(g.dw_ii_dq.dot(t) - dw) <= 2e-6 * w0 + 1e-6 * std::abs(dw));
      const Eigen::VectorXd d_forces = (plus.joint_forces - minus.joint_forces) / (2 * h);
      const Eigen::VectorXd exact = force_jacobian.leftCols(model.num_joints()) * t;
      CHECK((exact - d_forces).cwiseAbs().maxCoeff() <=
            2e-6 * force_scale + 1e-6 * d_forces.cwiseAbs().maxCoeff());
      const Eigen::VectorXd d_moments = (plus.joint_moments - minus.joint_moments) / (2 * h);
      const Eigen::VectorXd exact_moments = moment_jacobian.leftCols(model.num_joints()) * t;
      CHECK((exact_moments - d_moments).cwiseAbs().maxCoeff() <=
            2e-6 * moment_scale + 1e-6 * d_moments.cwiseAbs().maxCoeff());
      const Eigen::VectorXd d_grasps = (plus.grasps - minus.grasps) / (2 * h);
      const Eigen::VectorXd exact_grasps = grasp_jacobian.leftCols(model.num_joints()) * t;
      CHECK((exact_grasps - d_grasps).cwiseAbs().maxCoeff() <=
            2e-6 * grasp_scale + 1e-6 * d_grasps.cwiseAbs().maxCoeff());
    }
    ++compared;
  }
  // The blade fraction, away from its ends.
  const double s = std::clamp(c.s, 2 * h, 1 - 2 * h);
  sawopt::evaluate_with_gradient(model, data, c.q, s, g, solver);
  if (g.has_w_ii_gradient) {
    sawopt::joint_forces_jacobian(model, data, force_jacobian);
    sawopt::joint_moments_jacobian(model, data, moment_jacobian);
    sawopt::grasp_impulses_jacobian(model, data, grasp_jacobian);
  }
  const Values plus = values_at(model, probe, c.q, s + h, solver);
  const Values minus = values_at(model, probe, c.q, s - h, solver);
  const double dF = (plus.F_imp - minus.F_imp) / (2 * h);
  const double dm = (plus.effective_mass - minus.effective_mass) / (2 * h);
  CHECK(std::abs(g.dF_imp_ds - dF) <= 2e-6 * F0 + 1e-6 * std::abs(dF));
  CHECK(std::abs(g.d_effective_mass_ds - dm) <= 2e-6 * m0 + 1e-6 * std::abs(dm));
  if (g.has_w_ii_gradient) {
    const double dw = (plus.w_ii - minus.w_ii) / (2 * h);
    CHECK(std::abs(g.dw_ii_ds - dw) <= 2e-6 * w0 + 1e-6 * std::abs(dw));
    const Eigen::VectorXd d_forces = (plus.joint_forces - minus.joint_forces) / (2 * h);
    CHECK((force_jacobian.col(model.num_joints()) - d_forces).cwiseAbs().maxCoeff() <=
          2e-6 * force_scale + 1e-6 * d_forces.cwiseAbs().maxCoeff());
    const Eigen::VectorXd d_moments = (plus.joint_moments - minus.joint_moments) / (2 * h);
    CHECK((moment_jacobian.col(model.num_joints()) - d_moments).cwiseAbs().maxCoeff() <=
          2e-6 * moment_scale + 1e-6 * d_moments.cwiseAbs().maxCoeff());
    const Eigen::VectorXd d_grasps = (plus.grasps - minus.grasps) / (2 * h);
    CHECK((grasp_jacobian.col(model.num_joints()) - d_grasps).cwiseAbs().maxCoeff() <=
          2e-6 * grasp_scale + 1e-6 * d_grasps.cwiseAbs().maxCoeff());
  }
  return compared + 1;
}

TEST_CASE("spatial gradient: F_imp, the effective mass and w_ii against finite differences") {
  std::mt19937_64 rng(9090);
  ref::SpatialRandomOptions options;
  options.armature_probability = 0.3;
  int single = 0, closed = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    CAPTURE(trial);
    const int n = check_directions(c, SpatialSolver::automatic, rng);
    (c.problem.arms.size() == 1 ? single : closed) += n > 0;
  }
  CHECK(single >= 8);
  CHECK(closed >= 15);
}

TEST_CASE("spatial gradient: the arm-0 route's gradient, and the general route's, agree with differences") {
  std::mt19937_64 rng(31337);
  ref::SpatialRandomOptions options;
  options.min_arms = 2;
  options.min_joints = 6;
  options.max_joints = 7;
  int compared = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    CAPTURE(trial);
    compared += check_directions(c, SpatialSolver::automatic, rng) > 0;
    compared += check_directions(c, SpatialSolver::general, rng) > 0;
  }
  CHECK(compared >= 12);
}

TEST_CASE("spatial gradient: zeros where the evaluation is not ok, and its arguments checked") {
  std::mt19937_64 rng(5);
  ref::SpatialRandomOptions options;
  options.min_arms = 2;
  const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
  const SpatialModel model(c.problem);
  SpatialData data(model);
  SpatialGradient wrong;  // not sized
  CHECK_THROWS_AS(sawopt::evaluate_with_gradient(model, data, c.q, c.s, wrong), sawopt::ArgumentError);
  SpatialGradient g(model);
  g.dF_imp_dq.setConstant(7);
  Eigen::VectorXd q = c.q;
  q[model.joint_offset(1)] += 0.3;  // opens the chain
  const SpatialEvaluation& e = sawopt::evaluate_with_gradient(model, data, q, c.s, g);
  CHECK(e.status == EvalStatus::not_closed);
  CHECK(g.dF_imp_dq.cwiseAbs().maxCoeff() == 0);
  CHECK_THROWS_AS(sawopt::evaluate_with_gradient(model, data, Eigen::VectorXd::Zero(1), c.s, g),
                  sawopt::ArgumentError);
  // Differentiating S_F needs an ok evaluation in data, and sizes that fit.
  const int jn = model.num_joints();
  Eigen::Matrix<double, Eigen::Dynamic, 3> dphi = Eigen::Matrix<double, Eigen::Dynamic, 3>::Ones(3 * jn, 3);
  Eigen::VectorXd dphi_dq(jn);
  double dphi_ds = 0;
  Eigen::MatrixXd jacobian(3 * jn, jn + 1);
  CHECK_THROWS_AS(sawopt::differentiate_S_F(model, data, dphi, dphi_dq, dphi_ds), sawopt::ArgumentError);
  CHECK_THROWS_AS(sawopt::joint_forces_jacobian(model, data, jacobian), sawopt::ArgumentError);
  CHECK_THROWS_AS(sawopt::joint_moments_jacobian(model, data, jacobian), sawopt::ArgumentError);
  CHECK_THROWS_AS(sawopt::differentiate_S(model, data, dphi, dphi, dphi_dq, dphi_ds),
                  sawopt::ArgumentError);
  Eigen::MatrixXd grasp_jacobian(6 * model.num_arms(), jn + 1);
  CHECK_THROWS_AS(sawopt::grasp_impulses_jacobian(model, data, grasp_jacobian), sawopt::ArgumentError);
  REQUIRE(sawopt::evaluate(model, data, c.q, c.s).status == EvalStatus::ok);
  Eigen::MatrixXd wrong_jacobian(3 * jn, jn);
  CHECK_THROWS_AS(sawopt::joint_forces_jacobian(model, data, wrong_jacobian), sawopt::ArgumentError);
  CHECK_THROWS_AS(sawopt::grasp_impulses_jacobian(model, data, wrong_jacobian), sawopt::ArgumentError);
  Eigen::VectorXd short_dq(jn - 1);
  CHECK_THROWS_AS(sawopt::differentiate_S_F(model, data, dphi, short_dq, dphi_ds), sawopt::ArgumentError);
  dphi(0, 0) = std::nan("");
  CHECK_THROWS_AS(sawopt::differentiate_S_F(model, data, dphi, dphi_dq, dphi_ds), sawopt::ArgumentError);
}

TEST_CASE("spatial gradient: linear functions of S_F and S_M, differentiated, against finite differences") {
  // phi = tr(C_F^T S_F) through differentiate_S_F (an adjoint with a right-hand side unlike
  // w_ii's), tr(C_F^T S_F) + tr(C_M^T S_M) and tr(C_M^T S_M) alone through differentiate_S
  // (the moments' own sensitivities: their lever on S_F, the momenta about the base point,
  // the weld's moment rows in the adjoint), for random C_F, C_M, by both routes.
  std::mt19937_64 rng(777);
  ref::SpatialRandomOptions options;
  options.armature_probability = 0.3;
  options.min_joints = 6;  // closed chains keep closure-keeping directions
  std::normal_distribution<double> normal;
  enum class Function { forces, both, moments };
  int compared = 0, closed = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const ref::SpatialRandomCase c = ref::random_spatial_case(rng, options);
    const SpatialModel model(c.problem);
    if (model.redundant_constraints() != 0) continue;
    for (const SpatialSolver solver : {SpatialSolver::automatic, SpatialSolver::general}) {
      SpatialData data(model), probe(model);
      if (sawopt::evaluate(model, data, c.q, c.s, solver).status != EvalStatus::ok) continue;
      const int jn = model.num_joints();
      Eigen::Matrix<double, Eigen::Dynamic, 3> C_F(3 * jn, 3), C_M(3 * jn, 3);
      for (Eigen::Index k = 0; k < C_F.size(); ++k) C_F.data()[k] = normal(rng);
      for (Eigen::Index k = 0; k < C_M.size(); ++k) C_M.data()[k] = normal(rng);
      const double scale = (C_F.cwiseAbs().maxCoeff() * data.result.S_F.cwiseAbs().maxCoeff() +
                            C_M.cwiseAbs().maxCoeff() * data.result.S_M.cwiseAbs().maxCoeff()) *
                           3 * jn;
      for (const Function function : {Function::forces, Function::both, Function::moments}) {
        CAPTURE(trial);
        CAPTURE(static_cast<int>(function));
        const double uses_F = function == Function::moments ? 0 : 1;
        const double uses_M = function == Function::forces ? 0 : 1;
        auto phi = [&](const Eigen::VectorXd& q, double s_at) {
          const SpatialEvaluation& e = sawopt::evaluate(model, probe, q, s_at, solver);
          REQUIRE(e.status == EvalStatus::ok);
          return uses_F * (C_F.transpose() * e.S_F).trace() +
                 uses_M * (C_M.transpose() * e.S_M).trace();
        };
        const double h = 1e-6, s = std::clamp(c.s, 2 * h, 1 - 2 * h);
        sawopt::evaluate(model, data, c.q, s, solver);
        Eigen::VectorXd dphi_dq(jn);
        double dphi_ds = 0;
        if (function == Function::forces) {
          sawopt::differentiate_S_F(model, data, C_F, dphi_dq, dphi_ds);
        } else {
          sawopt::differentiate_S(model, data, uses_F * C_F, C_M, dphi_dq, dphi_ds);
        }
        std::vector<Eigen::VectorXd> directions;
        if (model.num_arms() == 1) {
          for (int i = 0; i < jn; ++i) directions.push_back(Eigen::VectorXd::Unit(jn, i));
        } else {
          const Eigen::MatrixXd Cj = closure_jacobian(model, data.result);
          if (jn <= Cj.rows()) continue;
          Eigen::JacobiSVD<Eigen::MatrixXd> svd(Cj, Eigen::ComputeFullV);
          directions.push_back(svd.matrixV().col(jn - 1));  // closure-keeping
          REQUIRE((Cj * directions.back()).norm() < 1e-9);
          ++closed;
        }
        for (const Eigen::VectorXd& t : directions) {
          const double fd = (phi(c.q + h * t, s) - phi(c.q - h * t, s)) / (2 * h);
          CHECK(std::abs(dphi_dq.dot(t) - fd) <= 1e-6 * scale);
        }
        const double fd_s = (phi(c.q, s + h) - phi(c.q, s - h)) / (2 * h);
        CHECK(std::abs(dphi_ds - fd_s) <= 1e-6 * scale);
        ++compared;
      }
    }
  }
  CHECK(compared >= 30);
  CHECK(closed >= 12);
}

}  // namespace
