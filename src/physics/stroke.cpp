// The stroke's joint rates (stroke.hpp): the arms' velocity equations, their affine solution
// set by a pivoted QR, and the least peak rate ratio over it by an exact minimax program.

#include "sawopt/stroke.hpp"

#include <algorithm>
#include <cmath>

#include "physics/check.hpp"
#include "physics/data_scratch.hpp"

namespace sawopt {

namespace {

// Pivots of the QR below this fraction of the largest count as zero: the equations' rank.
constexpr double kRankFraction = 1e-12;

int num_unknowns(const Model& m) { return m.num_joints() + (m.problem().task.tool_rate ? 0 : 1); }

}  // namespace

StrokeScratch::StrokeScratch(const Model& m)
    : E(3 * m.num_arms(), num_unknowns(m)),
      b(3 * m.num_arms()),
      Et(num_unknowns(m), 3 * m.num_arms()),
      qr(num_unknowns(m), 3 * m.num_arms()),
      Q(num_unknowns(m), num_unknowns(m)),
      householder_work(num_unknowns(m)),
      Ptb(3 * m.num_arms()),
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

  // The minimum-norm solution u0 and the null space, from the pivoted QR E^T P = Q R, so
  // that E = P R^T Q^T: with y = Q^T u, E u = b reads R^T y = P^T b. R^T is lower
  // trapezoidal of rank r: R11^T y1 = (P^T b)_1..r fixes y1, y2 is free, u0 = Q1 y1 has
  // the least norm (Q is orthogonal) and Q's last U - r columns span the null space.
  sc.Et = sc.E.transpose();
  sc.qr.setThreshold(kRankFraction);
  sc.qr.compute(sc.Et);
  sc.qr.householderQ().evalTo(sc.Q, sc.householder_work);
  const auto& R = sc.qr.matrixQR();
  const int rank = static_cast<int>(sc.qr.rank());
  sc.Ptb.noalias() = sc.qr.colsPermutation().transpose() * sc.b;
  // Forward substitution, R11^T y1 = (P^T b)_1..r, y1 into Ptb's head.
  for (int i = 0; i < rank; ++i) {
    double sum = sc.Ptb[i];
    for (int k = 0; k < i; ++k) sum -= R(k, i) * sc.Ptb[k];
    sc.Ptb[i] = sum / R(i, i);
  }
  sc.u0.noalias() = sc.Q.leftCols(rank) * sc.Ptb.head(rank);
  const auto& V = sc.Q;  // the null space: columns rank .. U - 1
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
