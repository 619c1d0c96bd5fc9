// Stance coordinates -> posture (inverse kinematics) -> the kernel, in one templated pass,
// so that forward-mode differentiation gives exact gradients with respect to the stance.

#include "sawopt/stance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "physics/check.hpp"
#include "physics/kernel.hpp"
#include "physics/minimax.hpp"
#include "sawopt/error.hpp"
#include "sawopt/stroke.hpp"

namespace sawopt {

using detail::Buffers;
using detail::Dual8;
using detail::KernelOut;
using detail::kChunk;
using detail::run_kernel;
using detail::value;
using detail::V2;
using detail::perp;

namespace {

constexpr double kPi = std::numbers::pi;

// The representative of `angle` + 2 pi k nearest the middle of `range` (k from the value
// only, so derivatives pass through unchanged).
template <class T>
T nearest_to_range(const T& angle, const Interval& range) {
  const double mid = 0.5 * (range.lo + range.hi);
  const double k = std::round((mid - value(angle)) / (2 * kPi));
  return angle + 2 * kPi * k;
}

// Arm a's forward kinematics from its joints q (all joints of the mechanism): the tool
// angle phi and the tool origin p_WT that put its grasp frame on arm a's last link.
template <class T>
void tool_frame_from_arm(const Model& model, int a, const T* q, T& phi, T& tx, T& ty) {
  const ArmSpec& arm = model.problem().arms[a];
  const int n = model.num_links(a), jo = model.joint_offset(a);
  T theta = T(arm.base_angle);
  T wx = T(arm.p_WB.x()), wy = T(arm.p_WB.y());
  for (int k = 0; k < n; ++k) {
    theta = theta + q[jo + k];
    wx = wx + arm.links[k].length * cos(theta);
    wy = wy + arm.links[k].length * sin(theta);
  }
  // The wrist turns the grasp frame: phi + grasp_angle = theta + q_wrist.
  phi = theta + q[jo + n] - arm.grasp_angle;
  const T c_phi = cos(phi), s_phi = sin(phi);
  tx = wx - (c_phi * arm.p_TG.x() - s_phi * arm.p_TG.y());
  ty = wy - (s_phi * arm.p_TG.x() + c_phi * arm.p_TG.y());
}

// Fills q (all joints), s and g from stance x. `fixed` is the held contact point or null
// (never with a driven space: StanceEvaluator's constructor checks).
template <class T>
void stance_to_posture(const StanceSpace& space, const T* x, const Eigen::Vector2d* fixed,
                       unsigned branch, T* q, T& s, T* g) {
  const Model& model = space.model();
  const Problem& pb = model.problem();
  const int shift = fixed ? 2 : 0;  // fixed layout drops p_WC
  const int driver = space.driver_arm();
  s = x[3 - shift];
  const Eigen::Vector2d& from = pb.tool.blade.p_T_from;
  const Eigen::Vector2d d_blade = pb.tool.blade.p_T_to - from;
  const T bx = from.x() + s * d_blade.x(), by = from.y() + s * d_blade.y();
  T px, py, phi, tx, ty;
  if (driver == StanceSpace::kNoDriver) {
    if (fixed) {
      px = T(fixed->x());
      py = T(fixed->y());
    } else {
      px = x[0];
      py = x[1];
    }
    phi = x[2 - shift];
  } else {
    // The driver's joints are coordinates: its leading ones, then x[0..2].
    const int n = model.num_links(driver), jo = model.joint_offset(driver);
    const T* r = x + space.redundant_offset(driver);
    for (int k = 0; k < n - 2; ++k) q[jo + k] = r[k];
    for (int i = 0; i < 3; ++i) q[jo + n - 2 + i] = x[i];
    tool_frame_from_arm(model, driver, q, phi, tx, ty);
  }
  const T c_phi = cos(phi), s_phi = sin(phi);
  if (driver == StanceSpace::kNoDriver) {
    // Tool origin: p_WT = p_WC - R(phi) b_T.
    tx = px - (c_phi * bx - s_phi * by);
    ty = py - (s_phi * bx + c_phi * by);
  } else {
    px = tx + (c_phi * bx - s_phi * by);
    py = ty + (s_phi * bx + c_phi * by);
    // The driver's rows: the default layout's box of (p_WC, phi_tool), the angle's
    // representative nearest the range's middle.
    const Eigen::Vector3d& lo = space.frame_lower();
    const Eigen::Vector3d& hi = space.frame_upper();
    const T phi_in = nearest_to_range(phi, Interval{lo[2], hi[2]});
    T* ga = g + kConstraintsPerArm * driver;
    ga[0] = lo[0] - px;
    ga[1] = px - hi[0];
    ga[2] = lo[1] - py;
    ga[3] = py - hi[1];
    ga[4] = lo[2] - phi_in;
    ga[5] = phi_in - hi[2];
    ga[6] = ga[7] = T(-1.0);
  }

  for (int a = 0; a < model.num_arms(); ++a) {
    if (a == driver) continue;
    const ArmSpec& arm = pb.arms[a];
    const int n = model.num_links(a), jo = model.joint_offset(a);
    const T* r = x + space.redundant_offset(a) - shift;
    T theta = T(arm.base_angle);
    T rx = T(arm.p_WB.x()), ry = T(arm.p_WB.y());
    for (int k = 0; k < n - 2; ++k) {
      q[jo + k] = r[k];
      theta = theta + r[k];
      rx = rx + arm.links[k].length * cos(theta);
      ry = ry + arm.links[k].length * sin(theta);
    }
    // The grasp point the wrist must reach, and the 2-link problem from (rx, ry).
    const T wx = tx + c_phi * arm.p_TG.x() - s_phi * arm.p_TG.y();
    const T wy = ty + s_phi * arm.p_TG.x() + c_phi * arm.p_TG.y();
    const T dx = wx - rx, dy = wy - ry;
    const double l1 = arm.links[n - 2].length, l2 = arm.links[n - 1].length;
    const T cos_e = (dx * dx + dy * dy - (l1 * l1 + l2 * l2)) / (2 * l1 * l2);
    T* ga = g + kConstraintsPerArm * a;
    ga[0] = cos_e - (1 - kReachMargin);
    ga[1] = -(1 - kReachMargin) - cos_e;
    T ce = cos_e;
    if (value(ce) > 1 - kReachMargin) ce = T(1 - kReachMargin);
    if (value(ce) < -1 + kReachMargin) ce = T(-1 + kReachMargin);
    const double sigma = (branch >> a) & 1u ? -1.0 : 1.0;
    const T q_e = sigma * acos(ce);
    const T alpha = atan2(dy, dx) - atan2(l2 * sin(q_e), l1 + l2 * cos(q_e));
    const auto& lim = arm.joints;
    const T q_b = nearest_to_range(alpha - theta, lim[n - 2].limits);
    const T q_l = nearest_to_range(q_e, lim[n - 1].limits);
    const T q_w = nearest_to_range(phi + arm.grasp_angle - (alpha + q_e), lim[n].limits);
    q[jo + n - 2] = q_b;
    q[jo + n - 1] = q_l;
    q[jo + n] = q_w;
    const T* dep[3] = {&q_b, &q_l, &q_w};
    for (int i = 0; i < 3; ++i) {
      const Interval& li = lim[n - 2 + i].limits;
      ga[2 + 2 * i] = li.lo - *dep[i];
      ga[3 + 2 * i] = *dep[i] - li.hi;
    }
  }
}

// The inverse of J_dep = [(u_0, 1) (u_1, 1) (u_2, 1)], the columns of an arm's last three
// joints in its velocity equations (u_i = z x (p_WC - p_i)), by the adjugate: inv = adj / det.
// Returns det; inv is left untouched when det is 0.
template <class T>
T dependent_joints_inverse(const V2<T> (&u)[3], T (&inv)[3][3]) {
  const T J[3][3] = {{u[0].x, u[1].x, u[2].x}, {u[0].y, u[1].y, u[2].y}, {T(1.0), T(1.0), T(1.0)}};
  const T det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  if (value(det) == 0.0) return det;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (J[r1][c1] * J[r2][c2] - J[r1][c2] * J[r2][c1]) / det;
    }
  }
  return det;
}

// The stroke's rate rows of every arm (stance.hpp) into g_rate (kRateConstraintsPerArm per
// arm), from the joint positions and the contact point of the kernel's forward kinematics.
// Arm a's last three joints solve J_dep qdot_dep = (speed n, omega) - J_lead rdot at the
// contact point, where joint i's column is (z x (p_WC - p_i), 1).
template <class T>
void stroke_rows(const StanceSpace& space, const T* x, int shift, const Buffers<T>& b,
                 const V2<T>& p_WC, T* g_rate) {
  const Model& model = space.model();
  const Problem& pb = model.problem();
  const T* stroke = x + space.stroke_offset() - shift;
  const bool omega_free = space.stroke_omega_free();
  const T omega = omega_free ? stroke[0] : T(*pb.task.tool_rate);
  const T* lead_rates = stroke + (omega_free ? 1 : 0);
  const double speed = pb.task.speed;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int n = model.num_links(a), jo = model.joint_offset(a);
    const T* rdot = lead_rates + space.redundant_offset(a) - 4;
    // Right-hand side: the twist less what the leading joints give.
    T rhs[3] = {T(speed * pb.task.n_W.x()), T(speed * pb.task.n_W.y()), omega};
    for (int k = 0; k < n - 2; ++k) {
      const V2<T> col = perp(p_WC - b.p_joint[jo + k]);
      rhs[0] = rhs[0] - rdot[k] * col.x;
      rhs[1] = rhs[1] - rdot[k] * col.y;
      rhs[2] = rhs[2] - rdot[k];
    }
    // qdot_dep = J_dep^-1 rhs.
    V2<T> u[3];
    for (int i = 0; i < 3; ++i) u[i] = perp(p_WC - b.p_joint[jo + n - 2 + i]);
    T inv[3][3];
    dependent_joints_inverse(u, inv);
    T* ga = g_rate + kRateConstraintsPerArm * a;
    for (int i = 0; i < 3; ++i) {
      const T qdot = inv[i][0] * rhs[0] + inv[i][1] * rhs[1] + inv[i][2] * rhs[2];
      const auto& max_rate = pb.arms[a].joints[n - 2 + i].max_rate;
      if (max_rate) {
        ga[2 * i] = qdot / *max_rate - 1.0;
        ga[2 * i + 1] = -qdot / *max_rate - 1.0;
      } else {
        ga[2 * i] = ga[2 * i + 1] = T(-1.0);
      }
    }
  }
}

}  // namespace

// ---- StanceSpace -------------------------------------------------------------------------

bool StanceSpace::supports(const Model& model, std::string* why) {
  for (int a = 0; a < model.num_arms(); ++a) {
    if (model.num_links(a) < 2) {
      if (why) *why = "arm \"" + model.problem().arms[a].name + "\" has one link";
      return false;
    }
  }
  return true;
}

double default_max_effective_mass(const Model& model) {
  const Problem& pb = model.problem();
  double total = pb.tool.mass;
  for (const ArmSpec& arm : pb.arms)
    for (const LinkSpec& l : arm.links) total += l.mass;
  return kDefaultEffectiveMassFactor * total;
}

StanceSpace::StanceSpace(const Model& model, std::optional<double> max_effective_mass,
                         int driver_arm)
    : model_(&model), driver_arm_(driver_arm), rates_(model.num_rate_limited() > 0) {
  if (driver_arm != kNoDriver && (driver_arm < 0 || driver_arm >= model.num_arms())) {
    detail::throw_argument("sawopt::StanceSpace",
                           "driver_arm must be StanceSpace::kNoDriver or in [0, " +
                               std::to_string(model.num_arms()) + "), got " +
                               std::to_string(driver_arm));
  }
  if (max_effective_mass) {
    effective_mass_bound_ = *max_effective_mass;
  } else if (!model.every_rate_limited()) {
    effective_mass_bound_ = default_max_effective_mass(model);
  }
  if (max_effective_mass && !(std::isfinite(*max_effective_mass) && *max_effective_mass > 0)) {
    detail::throw_argument("sawopt::StanceSpace", "max_effective_mass must be > 0 and finite, got " +
                                                      detail::format_number(*max_effective_mass));
  }
  const Problem& pb = model.problem();
  for (int a = 0; a < model.num_arms(); ++a) {
    if (model.num_links(a) < 2) {
      throw InputError(pb.source, "/arms/" + std::to_string(a) + "/links",
                       "the optimizer needs at least 2 links per arm (evaluate handles 1); "
                       "arm \"" + pb.arms[a].name + "\" has 1");
    }
  }
  const int na = model.num_arms();
  int offset = 4;
  for (int a = 0; a < na; ++a) {
    redundant_offset_.push_back(offset);
    offset += model.num_links(a) - 2;
  }
  num_redundant_ = offset - 4;
  const bool omega_free = rates_ && !pb.task.tool_rate;
  num_stroke_ = rates_ ? (omega_free ? 1 : 0) + num_redundant_ : 0;
  lower_.resize(offset + num_stroke_);
  upper_.resize(offset + num_stroke_);

  // The contact point: the workspace, cut to the box every arm can reach.
  Eigen::Vector2d reach_lo(-1e300, -1e300), reach_hi(1e300, 1e300);
  for (const ArmSpec& arm : pb.arms) {
    double radius = 0;
    for (const LinkSpec& l : arm.links) radius += l.length;
    radius += std::max((pb.tool.blade.p_T_from - arm.p_TG).norm(),
                       (pb.tool.blade.p_T_to - arm.p_TG).norm());
    reach_lo = reach_lo.cwiseMax((arm.p_WB.array() - radius).matrix());
    reach_hi = reach_hi.cwiseMin((arm.p_WB.array() + radius).matrix());
  }
  const WorkspaceBox& box = pb.task.workspace;
  const Interval ax[2] = {box.x, box.y};
  for (int i = 0; i < 2; ++i) {
    double lo = std::max(ax[i].lo, reach_lo[i]), hi = std::min(ax[i].hi, reach_hi[i]);
    if (lo > hi) {  // nothing reachable: keep the workspace so that infeasibility shows
      lo = std::isfinite(ax[i].lo) ? ax[i].lo : reach_lo[i];
      hi = std::isfinite(ax[i].hi) ? ax[i].hi : std::max(lo, reach_hi[i]);
    }
    lower_[i] = lo;
    upper_[i] = hi;
  }
  const Interval& ta = pb.task.tool_angle;
  if (ta.bounded()) {
    lower_[2] = ta.lo;
    upper_[2] = std::min(ta.hi, ta.lo + 2 * kPi);
  } else if (std::isfinite(ta.lo)) {
    lower_[2] = ta.lo;
    upper_[2] = ta.lo + 2 * kPi;
  } else if (std::isfinite(ta.hi)) {
    lower_[2] = ta.hi - 2 * kPi;
    upper_[2] = ta.hi;
  } else {
    lower_[2] = -kPi;
    upper_[2] = kPi;
  }
  lower_[3] = 0;
  upper_[3] = 1;
  // A joint angle's box: its limits, cut to 2 pi around their middle (angles repeat).
  auto joint_box = [&](int a, int j, int i) {
    const Interval& li = pb.arms[a].joints[j].limits;
    const double mid = 0.5 * (li.lo + li.hi);
    lower_[i] = std::max(li.lo, mid - kPi);
    upper_[i] = std::min(li.hi, mid + kPi);
  };
  for (int a = 0; a < na; ++a)
    for (int k = 0; k < model.num_links(a) - 2; ++k) joint_box(a, k, redundant_offset_[a] + k);
  frame_lower_ = lower_.head<3>();
  frame_upper_ = upper_.head<3>();
  if (driver_arm_ != kNoDriver) {
    const int n = model.num_links(driver_arm_);
    for (int i = 0; i < 3; ++i) joint_box(driver_arm_, n - 2 + i, i);
  }
  if (!rates_) return;
  // The stroke's rates. omega: the tool turns at the sum of any arm's joint rates, so the
  // least sum of max_rate over the arms whose joints all have one bounds it.
  int i = offset;
  if (omega_free) {
    double omega_max = kUnboundedStrokeRate;
    bool bounded = false;
    for (const ArmSpec& arm : pb.arms) {
      double sum = 0;
      bool all = true;
      for (const JointSpec& j : arm.joints) {
        all = all && j.max_rate.has_value();
        if (j.max_rate) sum += *j.max_rate;
      }
      if (all) omega_max = bounded ? std::min(omega_max, sum) : sum;
      bounded = bounded || all;
    }
    lower_[i] = -omega_max;
    upper_[i] = omega_max;
    ++i;
  }
  for (int a = 0; a < na; ++a) {
    for (int k = 0; k < model.num_links(a) - 2; ++k, ++i) {
      const auto& rate = pb.arms[a].joints[k].max_rate;
      lower_[i] = rate ? -*rate : -kUnboundedStrokeRate;
      upper_[i] = rate ? *rate : kUnboundedStrokeRate;
    }
  }
}

std::string StanceSpace::constraint_name(int i) const {
  if (i == num_constraints() - 1) {
    return effective_mass_bound_
               ? "effective mass <= " + std::to_string(*effective_mass_bound_) + " kg"
               : std::string("effective mass (no bound: every joint has a max_rate)");
  }
  const int rate_rows = kConstraintsPerArm * model_->num_arms();
  if (i >= rate_rows) {
    const int a = (i - rate_rows) / kRateConstraintsPerArm, k = (i - rate_rows) % kRateConstraintsPerArm;
    const ArmSpec& arm = model_->problem().arms[a];
    const int n = static_cast<int>(arm.links.size());
    return arm.name + "/" + arm.joints[n - 2 + k / 2].name + ": stroke rate";
  }
  const int a = i / kConstraintsPerArm, k = i % kConstraintsPerArm;
  const ArmSpec& arm = model_->problem().arms[a];
  const int n = static_cast<int>(arm.links.size());
  if (a == driver_arm_) {
    static const char* kFrame[] = {"contact x", "contact y", "tool angle"};
    if (k >= 6) return arm.name + " (driver): unused row";
    return arm.name + " (driver): " + kFrame[k / 2] + (k % 2 ? " <= its upper bound" : " >= its lower bound");
  }
  if (k < 2) return arm.name + ": reach of its last two links";
  return arm.name + "/" + arm.joints[n - 2 + (k - 2) / 2].name + ": limits";
}

std::string StanceSpace::coordinate_name(int i) const {
  static const char* kFirst[] = {"contact x", "contact y", "tool angle", "blade"};
  if (i < 3 && driver_arm_ != kNoDriver) {
    const ArmSpec& arm = model_->problem().arms[driver_arm_];
    return arm.name + "/" + arm.joints[arm.links.size() - 2 + i].name;
  }
  if (i < 4) return kFirst[i];
  if (i >= stroke_offset()) {
    int k = i - stroke_offset();
    if (stroke_omega_free()) {
      if (k == 0) return "stroke: tool rate";
      --k;
    }
    return "stroke: " + coordinate_name(4 + k) + " rate";
  }
  for (int a = model_->num_arms() - 1; a >= 0; --a) {
    if (i >= redundant_offset_[a]) {
      const ArmSpec& arm = model_->problem().arms[a];
      return arm.name + "/" + arm.joints[i - redundant_offset_[a]].name;
    }
  }
  return "?";
}

// ---- StanceEvaluator ---------------------------------------------------------------------

struct StanceEvaluator::Impl {
  Buffers<double> real;
  Buffers<Dual8> dual;
  KernelOut<double> out_real;
  KernelOut<Dual8> out_dual;
  std::vector<double> x, g;
  std::vector<Dual8> x_dual, g_dual;
  // fit_stroke's minimax program over the stroke's rates: a row per rate-limited joint.
  Eigen::VectorXd c, w, z;
  Eigen::MatrixXd B;
  detail::MinimaxSolver minimax;
  Impl(const Model& m, int dim, int ng)
      : real(m), dual(m), x(dim), g(ng), x_dual(dim), g_dual(ng), c(m.num_joints()),
        w(m.num_joints()), z(dim), B(m.num_joints(), dim), minimax(m.num_joints(), dim) {}
};

namespace {

// branch < num_branches(), or ArgumentError naming `function`.
inline void check_branch(const char* function, const StanceSpace& space, unsigned branch) {
  if (branch >= static_cast<unsigned>(space.num_branches())) [[unlikely]] {
    detail::throw_argument(function, "branch must be < " + std::to_string(space.num_branches()) +
                                         " (StanceSpace::num_branches()), got " +
                                         std::to_string(branch));
  }
}

void check_contact(const char* function, const Eigen::Vector2d& p_WC) {
  detail::check_finite(function, "p_WC.x", p_WC.x());
  detail::check_finite(function, "p_WC.y", p_WC.y());
}

}  // namespace

StanceEvaluator::StanceEvaluator(const StanceSpace& space, std::optional<Eigen::Vector2d> fixed)
    : space_(&space), fixed_contact_(fixed) {
  if (fixed) check_contact("sawopt::StanceEvaluator", *fixed);
  if (fixed && space.driver_arm() != StanceSpace::kNoDriver) {
    detail::throw_argument("sawopt::StanceEvaluator",
                           "a space driven by an arm's joints has no fixed-contact layout");
  }
  const int dim = dimension(), ng = space.num_constraints();
  impl_ = std::make_unique<Impl>(space.model(), dim, ng);
  value_.g.setZero(ng);
  value_.d_F_imp.setZero(dim);
  value_.d_w_ii.setZero(dim);
  value_.d_g.setZero(ng, dim);
}
StanceEvaluator::~StanceEvaluator() = default;
StanceEvaluator::StanceEvaluator(StanceEvaluator&&) noexcept = default;

void StanceEvaluator::bounds(double* lower, double* upper) const {
  const int shift = fixed_contact_ ? 2 : 0;
  for (int i = 0; i < dimension(); ++i) {
    lower[i] = space_->lower()[i + shift];
    upper[i] = space_->upper()[i + shift];
  }
}

void StanceEvaluator::set_fixed_contact(const Eigen::Vector2d& p_WC) {
  check_contact("sawopt::StanceEvaluator::set_fixed_contact", p_WC);
  fixed_contact_ = p_WC;
}

const StanceValue& StanceEvaluator::evaluate(const Eigen::VectorXd& x, unsigned branch,
                                             bool gradients) {
  detail::check_size("sawopt::StanceEvaluator::evaluate", "x", x.size(), dimension(),
                     "the evaluator", "StanceEvaluator::dimension()");
  return evaluate(x.data(), branch, gradients);
}

void StanceEvaluator::posture(const Eigen::VectorXd& x, unsigned branch, Eigen::VectorXd& q,
                              double& s) {
  detail::check_size("sawopt::StanceEvaluator::posture", "x", x.size(), dimension(),
                     "the evaluator", "StanceEvaluator::dimension()");
  posture(x.data(), branch, q, s);
}

void StanceEvaluator::posture(const double* x, unsigned branch, Eigen::VectorXd& q, double& s) {
  check_branch("sawopt::StanceEvaluator::posture", *space_, branch);
  Impl& im = *impl_;
  const Eigen::Vector2d* fixed = fixed_contact_ ? &*fixed_contact_ : nullptr;
  q.resize(space_->model().num_joints());
  stance_to_posture(*space_, x, fixed, branch, im.real.q.data(), s, im.g.data());
  for (int i = 0; i < q.size(); ++i) q[i] = im.real.q[i];
}

// The stance's stroke, as stroke_rows states it, is linear in its rates z = (omega, rdot):
// each arm's last three joint rates are J_dep^-1 ((speed n, omega) - J_lead rdot), the
// leading joints' rates are rdot. fit_stroke minimises the peak ratio over z exactly: the
// same weighted minimax as evaluate()'s stroke (stroke.hpp), on this parametrisation.
bool StanceEvaluator::fit_stroke(double* x, unsigned branch) {
  check_branch("sawopt::StanceEvaluator::fit_stroke", *space_, branch);
  if (!space_->has_stroke()) return false;
  Impl& im = *impl_;
  const Model& model = space_->model();
  const Problem& pb = model.problem();
  const Eigen::Vector2d* fixed = fixed_contact_ ? &*fixed_contact_ : nullptr;
  double s = 0;
  stance_to_posture(*space_, x, fixed, branch, im.real.q.data(), s, im.g.data());
  im.out_real = KernelOut<double>{};
  run_kernel(model, im.real, s, true, im.out_real);  // kinematics only
  const V2<double> p_WC = im.out_real.p_WC;
  const bool omega_free = space_->stroke_omega_free();
  const int d = space_->dimension(true) - space_->stroke_offset();
  const double speed = pb.task.speed;
  int m = 0;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int n = model.num_links(a), jo = model.joint_offset(a);
    const int lead0 = (omega_free ? 1 : 0) + space_->redundant_offset(a) - 4;  // rdot's index in z
    V2<double> u[3];
    for (int i = 0; i < 3; ++i) u[i] = perp(p_WC - im.real.p_joint[jo + n - 2 + i]);
    double inv[3][3];
    if (!(std::abs(dependent_joints_inverse(u, inv)) > 1e-300)) return false;
    const double rhs0[3] = {speed * pb.task.n_W.x(), speed * pb.task.n_W.y(),
                            omega_free ? 0.0 : *pb.task.tool_rate};
    for (int i = 0; i < 3; ++i) {
      const auto& rate = pb.arms[a].joints[n - 2 + i].max_rate;
      if (!rate) continue;
      im.c[m] = inv[i][0] * rhs0[0] + inv[i][1] * rhs0[1] + inv[i][2] * rhs0[2];
      im.w[m] = 1.0 / *rate;
      for (int col = 0; col < d; ++col) im.B(m, col) = 0.0;
      if (omega_free) im.B(m, 0) = inv[i][2];
      for (int k = 0; k < n - 2; ++k) {
        const V2<double> u = perp(p_WC - im.real.p_joint[jo + k]);
        im.B(m, lead0 + k) = -(inv[i][0] * u.x + inv[i][1] * u.y + inv[i][2]);
      }
      ++m;
    }
    for (int k = 0; k < n - 2; ++k) {
      const auto& rate = pb.arms[a].joints[k].max_rate;
      if (!rate) continue;
      im.c[m] = 0.0;
      im.w[m] = 1.0 / *rate;
      for (int col = 0; col < d; ++col) im.B(m, col) = 0.0;
      im.B(m, lead0 + k) = 1.0;
      ++m;
    }
  }
  const detail::MinimaxResult r =
      im.minimax.solve(im.c.head(m), im.B.topLeftCorner(m, d), im.w.head(m), im.z.head(d));
  if (!r.ok) return false;
  const int first = space_->stroke_offset(), shift = fixed_contact_ ? 2 : 0;
  for (int k = 0; k < d; ++k) {
    x[first + k - shift] = std::clamp(im.z[k], space_->lower()[first + k], space_->upper()[first + k]);
  }
  return true;
}

const StanceValue& StanceEvaluator::evaluate(const double* x, unsigned branch, bool gradients) {
  check_branch("sawopt::StanceEvaluator::evaluate", *space_, branch);
  Impl& im = *impl_;
  const Model& model = space_->model();
  const Eigen::Vector2d* fixed = fixed_contact_ ? &*fixed_contact_ : nullptr;
  const int dim = dimension(), ng = space_->num_constraints();
  const int shift = fixed ? 2 : 0;
  const int rate_rows = kConstraintsPerArm * model.num_arms();
  const std::optional<double>& bound = space_->effective_mass_bound();
  StanceValue& v = value_;
  if (!gradients) {
    double s = 0;
    stance_to_posture(*space_, x, fixed, branch, im.real.q.data(), s, im.g.data());
    im.out_real = KernelOut<double>{};
    run_kernel(model, im.real, s, false, im.out_real);
    if (space_->has_stroke()) {
      stroke_rows(*space_, x, shift, im.real, im.out_real.p_WC, im.g.data() + rate_rows);
    }
    v.status = im.out_real.status;
    const bool ok = v.status == EvalStatus::ok;
    v.F_imp = ok ? im.out_real.F_imp : 0.0;
    v.w_ii = ok ? im.out_real.w_ii : 0.0;
    for (int i = 0; i < ng - 1; ++i) v.g[i] = im.g[i];
    // 1 - m_max n^T A n <= 0  <=>  effective mass <= m_max.
    v.g[ng - 1] = !ok ? 1.0 : bound ? 1 - *bound * im.out_real.nAn : -1.0;
    return v;
  }
  for (int first = 0; first < dim; first += kChunk) {
    for (int i = 0; i < dim; ++i) {
      im.x_dual[i] = Dual8(x[i]);
      if (i >= first && i < first + kChunk) im.x_dual[i].d[i - first] = 1.0;
    }
    Dual8 s;
    stance_to_posture(*space_, im.x_dual.data(), fixed, branch, im.dual.q.data(), s,
                      im.g_dual.data());
    im.out_dual = KernelOut<Dual8>{};
    run_kernel(model, im.dual, s, false, im.out_dual);
    if (space_->has_stroke()) {
      stroke_rows(*space_, im.x_dual.data(), shift, im.dual, im.out_dual.p_WC,
                  im.g_dual.data() + rate_rows);
    }
    const KernelOut<Dual8>& o = im.out_dual;
    v.status = o.status;
    const bool ok = o.status == EvalStatus::ok;
    v.F_imp = ok ? o.F_imp.v : 0.0;
    v.w_ii = ok ? o.w_ii.v : 0.0;
    const int last = std::min(dim, first + kChunk);
    for (int j = first; j < last; ++j) {
      v.d_F_imp[j] = ok ? o.F_imp.d[j - first] : 0.0;
      v.d_w_ii[j] = ok ? o.w_ii.d[j - first] : 0.0;
      for (int i = 0; i < ng - 1; ++i) v.d_g(i, j) = im.g_dual[i].d[j - first];
      v.d_g(ng - 1, j) = ok && bound ? -*bound * o.nAn.d[j - first] : 0.0;
    }
    for (int i = 0; i < ng - 1; ++i) v.g[i] = im.g_dual[i].v;
    v.g[ng - 1] = !ok ? 1.0 : bound ? 1 - *bound * o.nAn.v : -1.0;
  }
  return v;
}

unsigned stance_coordinates(const StanceSpace& space, const Eigen::VectorXd& q, double s,
                            Eigen::VectorXd& x) {
  const Model& model = space.model();
  detail::check_size("sawopt::stance_coordinates", "q", q.size(), model.num_joints(), "the model",
                     "Model::num_joints()");
  detail::check_finite("sawopt::stance_coordinates", "s", s);
  x.setZero(space.dimension(true));
  const Eigen::VectorXd& lo = space.lower();
  const Eigen::VectorXd& hi = space.upper();
  auto angle = [&](double value, int i) {
    return nearest_to_range(value, Interval{lo[i], hi[i]});
  };
  const int driver = space.driver_arm();
  if (driver == StanceSpace::kNoDriver) {
    // The tool pose by arm 0's forward kinematics (any arm's would do for a closed posture).
    double phi = 0, tx = 0, ty = 0;
    tool_frame_from_arm(model, 0, q.data(), phi, tx, ty);
    const BladeSpec& blade = model.problem().tool.blade;
    const Eigen::Vector2d b = blade.p_T_from + s * (blade.p_T_to - blade.p_T_from);
    const double c = std::cos(phi), sn = std::sin(phi);
    x[0] = tx + c * b.x() - sn * b.y();
    x[1] = ty + sn * b.x() + c * b.y();
    x[2] = angle(phi, 2);
  } else {
    const int n = model.num_links(driver), jo = model.joint_offset(driver);
    for (int i = 0; i < 3; ++i) x[i] = angle(q[jo + n - 2 + i], i);
  }
  x[3] = s;
  unsigned branch = 0;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int n = model.num_links(a), jo = model.joint_offset(a);
    for (int k = 0; k < n - 2; ++k) {
      const int i = space.redundant_offset(a) + k;
      x[i] = angle(q[jo + k], i);
    }
    if (a != driver && std::sin(q[jo + n - 1]) < 0) branch |= 1u << a;
  }
  return branch;
}

}  // namespace sawopt
