#include "reference/spatial_maximal.hpp"

#include <cmath>

namespace sawopt::reference {
namespace {

Eigen::Matrix4d placement(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}
Eigen::Matrix4d placement(const Pose& pose) { return placement(rpy_rotation(pose.rpy), pose.xyz); }
Eigen::Matrix3d rot(const Eigen::Matrix4d& T) { return T.topLeftCorner<3, 3>(); }
Eigen::Vector3d pos(const Eigen::Matrix4d& T) { return T.topRightCorner<3, 1>(); }
Eigen::Vector3d apply(const Eigen::Matrix4d& T, const Eigen::Vector3d& x) {
  return rot(T) * x + pos(T);
}

// [r]x with [r]x w = r x w.
Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  S(0, 1) = -r[2];
  S(0, 2) = r[1];
  S(1, 0) = r[2];
  S(1, 2) = -r[0];
  S(2, 0) = -r[1];
  S(2, 1) = r[0];
  return S;
}

// Two unit vectors normal to `axis` and to each other.
void normals(const Eigen::Vector3d& axis, Eigen::Vector3d& u1, Eigen::Vector3d& u2) {
  const Eigen::Vector3d trial =
      std::abs(axis.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u1 = (trial - trial.dot(axis) * axis).normalized();
  u2 = axis.cross(u1);
}

}  // namespace

Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0))),
          std::atan2(R(1, 0), R(0, 0))};
}

SpatialFrames spatial_frames(const SpatialProblem& problem, const Eigen::VectorXd& q) {
  SpatialFrames f;
  int i = 0;
  for (const SpatialArm& arm : problem.arms) {
    Eigen::Matrix4d T = placement(arm.base);
    for (std::size_t k = 0; k < arm.joints.size(); ++k, ++i) {
      T = T * placement(arm.joints[k].origin);
      f.joint.push_back(T);
      const Eigen::Vector3d axis = arm.joints[k].axis.normalized();
      T = T * placement(Eigen::AngleAxisd(q[i], axis).toRotationMatrix(), Eigen::Vector3d::Zero());
      f.link.push_back(T);
    }
    f.last.push_back(T);
  }
  f.tool = f.last[0] * placement(problem.arms[0].grasp).inverse();
  return f;
}

SpatialMaximalResult spatial_maximal(const SpatialProblem& problem, const Eigen::VectorXd& q,
                                     double s) {
  const SpatialFrames f = spatial_frames(problem, q);
  const int J = problem.num_joints();
  const int N = static_cast<int>(problem.arms.size());
  const int bodies = J + 1, tool = J;
  const int n = 6 * bodies, m = 5 * J + 6 * N;

  // Bodies: com and inertia in W.
  std::vector<Eigen::Vector3d> com(bodies);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  {
    int i = 0;
    for (const SpatialArm& arm : problem.arms) {
      for (const SpatialLink& link : arm.links) {
        com[i] = apply(f.link[i], link.p_Lcom);
        const Eigen::Matrix3d R = rot(f.link[i]);
        M.block<3, 3>(6 * i, 6 * i) = link.mass * Eigen::Matrix3d::Identity();
        M.block<3, 3>(6 * i + 3, 6 * i + 3) = R * link.inertia.matrix() * R.transpose();
        ++i;
      }
    }
    const SpatialTool& t = problem.tool;
    com[tool] = apply(f.tool, t.p_Tcom);
    const Eigen::Matrix3d R = rot(f.tool);
    M.block<3, 3>(6 * tool, 6 * tool) = t.mass * Eigen::Matrix3d::Identity();
    M.block<3, 3>(6 * tool + 3, 6 * tool + 3) = R * t.inertia.matrix() * R.transpose();
  }

  // Constraint rows: distal minus proximal, so lambda = -mu acts on the distal body.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, n);
  std::vector<Eigen::Vector3d> origin(J), u1(J), u2(J), weld_point(N);
  auto point_rows = [&](int row, int body, const Eigen::Vector3d& x, double sign) {
    G.block<3, 3>(row, 6 * body) += sign * Eigen::Matrix3d::Identity();
    G.block<3, 3>(row, 6 * body + 3) += -sign * cross_matrix(x - com[body]);
  };
  int row = 0, i = 0;
  for (int a = 0; a < N; ++a) {
    const SpatialArm& arm = problem.arms[a];
    for (std::size_t k = 0; k < arm.joints.size(); ++k, ++i) {
      origin[i] = pos(f.joint[i]);
      const Eigen::Vector3d axis = rot(f.joint[i]) * arm.joints[k].axis.normalized();
      normals(axis, u1[i], u2[i]);
      point_rows(row, i, origin[i], 1.0);
      if (k > 0) point_rows(row, i - 1, origin[i], -1.0);
      G.block<1, 3>(row + 3, 6 * i + 3) = u1[i].transpose();
      G.block<1, 3>(row + 4, 6 * i + 3) = u2[i].transpose();
      if (k > 0) {
        G.block<1, 3>(row + 3, 6 * (i - 1) + 3) = -u1[i].transpose();
        G.block<1, 3>(row + 4, 6 * (i - 1) + 3) = -u2[i].transpose();
      }
      row += 5;
    }
  }
  const int weld_row0 = row;
  i = 0;
  for (int a = 0; a < N; ++a) {
    i += static_cast<int>(problem.arms[a].joints.size());
    const int last = i - 1;
    weld_point[a] = pos(f.last[a]);
    point_rows(row, tool, weld_point[a], 1.0);
    point_rows(row, last, weld_point[a], -1.0);
    G.block<3, 3>(row + 3, 6 * tool + 3) = Eigen::Matrix3d::Identity();
    G.block<3, 3>(row + 3, 6 * last + 3) = -Eigen::Matrix3d::Identity();
    row += 6;
  }

  // The contact point's velocity rows on the tool, and three unit impulses.
  const SpatialTool& t = problem.tool;
  const Eigen::Vector3d p_C = apply(f.tool, (1 - s) * t.p_T_blade_from + s * t.p_T_blade_to);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, n);
  B.block<3, 3>(0, 6 * tool) = Eigen::Matrix3d::Identity();
  B.block<3, 3>(0, 6 * tool + 3) = -cross_matrix(p_C - com[tool]);

  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = M;
  K.topRightCorner(n, m) = G.transpose();
  K.bottomLeftCorner(m, n) = G;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + m, 3);
  rhs.topRows(n) = B.transpose();
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(1e-11);
  cod.compute(K);
  const Eigen::MatrixXd x = cod.solve(rhs);
  SpatialMaximalResult r;
  if ((K * x - rhs).norm() > 1e-8 * (1 + rhs.norm())) {
    r.singular = true;
    return r;
  }
  const Eigen::MatrixXd du = x.topRows(n);
  Eigen::MatrixXd lambda = -x.bottomRows(m);

  // The least-norm weld impulses: lambda + N y over the null space N of G^T.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeFullU);
  const Eigen::VectorXd& sigma = svd.singularValues();
  int rank = 0;
  while (rank < sigma.size() && sigma[rank] > 1e-9 * sigma[0]) ++rank;
  if (rank < m) {
    const Eigen::MatrixXd Nul = svd.matrixU().rightCols(m - rank);
    const Eigen::MatrixXd weld_part = Nul.bottomRows(6 * N);
    const Eigen::MatrixXd y =
        weld_part.completeOrthogonalDecomposition().solve(-lambda.bottomRows(6 * N));
    lambda += Nul * y;
  }

  r.A = B * du;
  Eigen::Vector3d n_W = problem.task.n_W.normalized();
  const double nAn = n_W.dot(r.A * n_W);
  r.effective_mass = 1 / nAn;
  double chip = 0;
  if (problem.task.chip) {
    const SpatialChip& c = *problem.task.chip;
    chip = std::pow(c.axis_W.normalized().dot(c.r_W.cross(n_W)), 2) / c.inertia;
  }
  r.F_imp = (1 + problem.task.restitution) * problem.task.speed / (nAn + chip);
  const Eigen::Vector3d F = -r.F_imp * n_W;

  r.S_F.resize(3 * J, 3);
  r.S_M.resize(3 * J, 3);
  r.joint_forces.resize(3, J);
  r.joint_moments.resize(3, J);
  for (int j = 0; j < J; ++j) {
    r.S_F.middleRows<3>(3 * j) = lambda.middleRows<3>(5 * j);
    r.S_M.middleRows<3>(3 * j) =
        u1[j] * lambda.row(5 * j + 3) + u2[j] * lambda.row(5 * j + 4);
    r.joint_forces.col(j) = r.S_F.middleRows<3>(3 * j) * F;
    r.joint_moments.col(j) = r.S_M.middleRows<3>(3 * j) * F;
  }
  r.grasp_forces.resize(3, N);
  r.grasp_moments.resize(3, N);
  for (int a = 0; a < N; ++a) {
    r.grasp_forces.col(a) = lambda.middleRows<3>(weld_row0 + 6 * a) * F;
    r.grasp_moments.col(a) = lambda.middleRows<3>(weld_row0 + 6 * a + 3) * F;
  }
  // sqrt(det(S_F^T S_F)), the product of S_F's singular values.
  r.w_ii = Eigen::JacobiSVD<Eigen::MatrixXd>(r.S_F).singularValues().prod();
  return r;
}

Momentum spatial_momentum(const SpatialProblem& problem, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qdot, const Eigen::Vector3d& v_tool_com,
                          const Eigen::Vector3d& omega_tool, const Eigen::Vector3d& about) {
  const SpatialFrames f = spatial_frames(problem, q);
  Momentum h;
  auto add = [&](double mass, const Eigen::Matrix3d& I_W, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
    h.linear += mass * v;
    h.angular += I_W * w + (c - about).cross(mass * v);
  };
  int i = 0;
  for (const SpatialArm& arm : problem.arms) {
    // Velocities propagated outwards: the joint origin moves with the previous link.
    Eigen::Vector3d omega{0, 0, 0}, v_origin{0, 0, 0}, prev_origin{0, 0, 0};
    for (std::size_t k = 0; k < arm.joints.size(); ++k, ++i) {
      const Eigen::Vector3d o = pos(f.joint[i]);
      if (k > 0) v_origin = v_origin + omega.cross(o - prev_origin);
      omega = omega + rot(f.joint[i]) * arm.joints[k].axis.normalized() * qdot[i];
      const Eigen::Vector3d c = apply(f.link[i], arm.links[k].p_Lcom);
      const Eigen::Matrix3d R = rot(f.link[i]);
      add(arm.links[k].mass, R * arm.links[k].inertia.matrix() * R.transpose(), c,
          v_origin + omega.cross(c - o), omega);
      prev_origin = o;
    }
  }
  const Eigen::Matrix3d R = rot(f.tool);
  add(problem.tool.mass, R * problem.tool.inertia.matrix() * R.transpose(),
      apply(f.tool, problem.tool.p_Tcom), v_tool_com, omega_tool);
  return h;
}

}  // namespace sawopt::reference
