// The stroke's joint rates (stroke.hpp): the arms' velocity equations, their affine solution
// set by SVD, and the least peak rate ratio over it by an exact minimax program.

#include "sawopt/stroke.hpp"

#include <algorithm>
#include <cmath>

#include "physics/check.hpp"
#include "physics/data_scratch.hpp"

namespace sawopt {

namespace {

// Singular values below this fraction of the largest count as zero: the equations' rank.
constexpr double kRankFraction = 1e-12;

int num_unknowns(const Model& m) { return m.num_joints() + (m.problem().task.tool_rate ? 0 : 1); }

}  // namespace

StrokeScratch::StrokeScratch(const Model& m)
    : E(3 * m.num_arms(), num_unknowns(m)),
      b(3 * m.num_arms()),
      svd(3 * m.num_arms(), num_unknowns(m), Eigen::ComputeFullU | Eigen::ComputeFullV),
      u0(num_unknowns(m)),
      u(num_unknowns(m)),
      c(m.num_joints()),
      w(m.num_joints()),
      z(num_unknowns(m)),
      B(m.num_joints(), num_unknowns(m)),
      minimax(m.num_joints(), num_unknowns(m)) {}

namespace detail {

// The stroke of data.result's posture, without the door checks (evaluate() calls it).
void compute_stroke(const Model& model, Data& data) {
  const Problem& pb = model.problem();
  Evaluation& r = data.result;
  Stroke& st = r.stroke;
  StrokeScratch& sc = data.scratch().stroke;
  const int jn = model.num_joints(), na = model.num_arms();
  const int nu = num_unknowns(model);
  const bool free_omega = nu > jn;
  const double speed = pb.task.speed;
  const Eigen::Vector2d v_WC = speed * pb.task.n_W;

  // J_a qdot_a - omega e_3 = (v_WC, 0), or J_a qdot_a = (v_WC, omega) for a fixed omega.
  sc.E.setZero();
  for (int a = 0; a < na; ++a) {
    const int jo = model.joint_offset(a), n_joints = model.num_links(a) + 1;
    for (int i = 0; i < n_joints; ++i) {
      const Eigen::Vector2d lever = r.p_WC - r.p_W_joints.col(jo + i);
      sc.E(3 * a, jo + i) = -lever.y();  // z x lever
      sc.E(3 * a + 1, jo + i) = lever.x();
      sc.E(3 * a + 2, jo + i) = 1.0;
    }
    if (free_omega) sc.E(3 * a + 2, jn) = -1.0;
    sc.b[3 * a] = v_WC.x();
    sc.b[3 * a + 1] = v_WC.y();
    sc.b[3 * a + 2] = free_omega ? 0.0 : *pb.task.tool_rate;
  }

  // The minimum-norm solution u0 and the null space, from E = U Sigma V^T.
  sc.svd.compute(sc.E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = sc.svd.singularValues();
  const auto& U = sc.svd.matrixU();
  const auto& V = sc.svd.matrixV();
  int rank = 0;
  const double cut = sigma.size() > 0 ? kRankFraction * sigma[0] : 0.0;
  while (rank < sigma.size() && sigma[rank] > cut) ++rank;
  sc.u0.setZero();
  for (int i = 0; i < rank; ++i) {
    const double coefficient = U.col(i).dot(sc.b) / sigma[i];
    sc.u0.noalias() += coefficient * V.col(i);
  }
  double miss = 0;
  for (int row = 0; row < 3 * na; ++row) miss = std::max(miss, std::abs(sc.E.row(row).dot(sc.u0) - sc.b[row]));
  const double scale = std::max(speed, std::abs(sc.b.tail<1>()[0]));
  st.computed = true;
  st.limited = model.num_rate_limited() > 0;
  st.possible = miss <= kStrokeTolerance * scale;
  if (st.joint_rates.size() != jn) st.joint_rates.resize(jn);  // sized once per Data
  if (!st.possible) {
    st.peak_rate_ratio = st.peak_rate = st.tool_rate = 0;
    st.joint_rates.setZero();
    return;
  }

  // The least peak (weighted) rate over u = u0 + N z: rows are the limited joints, or every
  // joint alike when none is limited.
  const int d = nu - rank;
  int m = 0;
  for (int a = 0; a < na; ++a) {
    const int jo = model.joint_offset(a);
    for (std::size_t k = 0; k < pb.arms[a].joints.size(); ++k) {
      const JointSpec& joint = pb.arms[a].joints[k];
      if (st.limited && !joint.max_rate) continue;
      const int j = jo + static_cast<int>(k);
      sc.c[m] = sc.u0[j];
      sc.w[m] = st.limited ? 1.0 / *joint.max_rate : 1.0;
      for (int col = 0; col < d; ++col) sc.B(m, col) = V(j, rank + col);
      ++m;
    }
  }
  sc.minimax.solve(sc.c.head(m), sc.B.topLeftCorner(m, d), sc.w.head(m), sc.z.head(d));
  sc.u = sc.u0;
  for (int col = 0; col < d; ++col) sc.u.noalias() += sc.z[col] * V.col(rank + col);

  st.joint_rates = sc.u.head(jn);
  st.tool_rate = free_omega ? sc.u[jn] : *pb.task.tool_rate;
  st.peak_rate = st.joint_rates.cwiseAbs().maxCoeff();
  st.peak_rate_ratio = 0;
  if (st.limited) {
    for (int a = 0; a < na; ++a) {
      const int jo = model.joint_offset(a);
      for (std::size_t k = 0; k < pb.arms[a].joints.size(); ++k) {
        if (const auto& rate = pb.arms[a].joints[k].max_rate) {
          st.peak_rate_ratio = std::max(st.peak_rate_ratio, std::abs(st.joint_rates[jo + k]) / *rate);
        }
      }
    }
  }
}

}  // namespace detail

const Stroke& evaluate_stroke(const Model& model, Data& data) {
  constexpr const char* kFunction = "sawopt::evaluate_stroke";
  detail::check_data(kFunction, model, data);
  if (data.result.status == EvalStatus::not_closed) {
    detail::throw_argument(kFunction, "data holds a posture that does not close; evaluate() a closed one first");
  }
  detail::compute_stroke(model, data);
  return data.result.stroke;
}

}  // namespace sawopt
