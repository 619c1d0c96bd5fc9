// Tests of stroke.hpp: the stroke's joint rates and its least peak rate ratio, against
//   - hand-derived cases (one link and a wrist: closed forms written out below);
//   - the kinematics by finite differences: moving every joint at the reported rates moves
//     the contact point at speed n, turns the tool at omega and keeps every arm on the tool;
//   - an independent statement of the admissible set (each arm's velocity equations
//     written here from the joint positions, their null space by Eigen's FullPivLU) and
//     random search over it: no admissible stroke has a smaller peak ratio;
//   - the optimizer's own stroke rows (stance.hpp), which must agree with it;
// and the stroke's part in violations() and in solve().

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "reference/random_problems.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/problem.hpp"
#include "sawopt/stance.hpp"
#include "sawopt/stroke.hpp"

namespace {

using sawopt::Evaluation;
using sawopt::Model;
using sawopt::Problem;
using sawopt::Stroke;

constexpr double kPi = std::numbers::pi;

// One link of length L from the origin along x and a wrist; the tool's blade along its x
// axis from the wrist, so the contact point at blade fraction s is c = s * blade metres
// beyond the wrist; posture q = 0 puts everything on the x axis.
Problem one_link(double L, double blade, Eigen::Vector2d n, double r0, double r1) {
  Problem p;
  p.name = "one-link";
  sawopt::ArmSpec arm;
  arm.name = "arm";
  sawopt::LinkSpec link;
  link.name = "link";
  link.length = L;
  link.mass = 1.0;
  link.p_Lcom = {L / 2, 0};
  link.inertia = 0.01;
  arm.links = {link};
  sawopt::JointSpec j0, j1;
  j0.name = "shoulder";
  j1.name = "wrist";
  j0.limits = {-3.0, 3.0};
  j1.limits = {-3.0, 3.0};
  j0.max_rate = r0;
  j1.max_rate = r1;
  arm.joints = {j0, j1};
  p.arms = {arm};
  p.tool.name = "saw";
  p.tool.mass = 0.5;
  p.tool.p_Tcom = {blade / 2, 0};
  p.tool.inertia = 0.005;
  p.tool.blade.p_T_from = {0, 0};
  p.tool.blade.p_T_to = {blade, 0};
  p.task.n_W = n;
  p.task.speed = 0.6;
  return p;
}

const Stroke& stroke_of(const Model& model, sawopt::Data& data, const Eigen::VectorXd& q, double s) {
  const Evaluation& e = sawopt::evaluate(model, data, q, s);
  REQUIRE(e.status != sawopt::EvalStatus::not_closed);
  REQUIRE(e.stroke.computed);  // the model has rate limits: evaluate() computes it
  return e.stroke;
}

}  // namespace

TEST_CASE("stroke: one link and a wrist, closed forms") {
  // Velocity of the contact point C = (L + c, 0) with both joints on the x axis, along
  // n = (0, 1): qdot0 (L + c) + qdot1 c = v (the shoulder turns C about the origin, the
  // wrist about (L, 0)); the x row reads 0 = 0 and the tool turns at omega = qdot0 + qdot1.
  const double L = 0.4, blade = 0.2, s = 0.5, c = s * blade, v = 0.6;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  SUBCASE("equal limits, free tool rate: qdot0 = qdot1 = v / (L + 2c)") {
    const Model model(one_link(L, blade, {0, 1}, 2.0, 2.0));
    sawopt::Data data(model);
    const Stroke& st = stroke_of(model, data, q, s);
    const double rate = v / (L + 2 * c);
    CHECK(st.possible);
    CHECK(st.limited);
    CHECK(st.joint_rates[0] == doctest::Approx(rate).epsilon(1e-12));
    CHECK(st.joint_rates[1] == doctest::Approx(rate).epsilon(1e-12));
    CHECK(st.tool_rate == doctest::Approx(2 * rate).epsilon(1e-12));
    CHECK(st.peak_rate_ratio == doctest::Approx(rate / 2.0).epsilon(1e-12));
  }
  SUBCASE("unequal limits: |qdot0| / 1 = |qdot1| / 4, so qdot0 = v / (L + 5c)") {
    const Model model(one_link(L, blade, {0, 1}, 1.0, 4.0));
    sawopt::Data data(model);
    const Stroke& st = stroke_of(model, data, q, s);
    const double t = v / (L + 5 * c);
    CHECK(st.joint_rates[0] == doctest::Approx(t).epsilon(1e-12));
    CHECK(st.joint_rates[1] == doctest::Approx(4 * t).epsilon(1e-12));
    CHECK(st.peak_rate_ratio == doctest::Approx(t).epsilon(1e-12));
  }
  SUBCASE("the task fixes the tool rate at 0: qdot0 = -qdot1 = v / L") {
    Problem p = one_link(L, blade, {0, 1}, 2.0, 2.0);
    p.task.tool_rate = 0.0;
    const Model model(p);
    sawopt::Data data(model);
    const Stroke& st = stroke_of(model, data, q, s);
    CHECK(st.possible);
    CHECK(st.tool_rate == 0.0);
    CHECK(st.joint_rates[0] == doctest::Approx(v / L).epsilon(1e-12));
    CHECK(st.joint_rates[1] == doctest::Approx(-v / L).epsilon(1e-12));
    CHECK(st.peak_rate_ratio == doctest::Approx(v / L / 2.0).epsilon(1e-12));
  }
  SUBCASE("along the link (n = x) nothing moves C: the stroke is impossible, a violation") {
    const Model model(one_link(L, blade, {1, 0}, 2.0, 2.0));
    sawopt::Data data(model);
    const Stroke& st = stroke_of(model, data, q, s);
    CHECK_FALSE(st.possible);
    const std::vector<std::string> v_list = sawopt::violations(model, data.result, q);
    CHECK(std::find(v_list.begin(), v_list.end(), "stroke") != v_list.end());
  }
  SUBCASE("rates beyond the limits name the joints") {
    const Model model(one_link(L, blade, {0, 1}, 0.5, 0.5));  // needs 0.6 / 0.6 = 1 rad/s each
    sawopt::Data data(model);
    const Evaluation& e = sawopt::evaluate(model, data, q, s);
    CHECK(e.stroke.peak_rate_ratio == doctest::Approx(2.0).epsilon(1e-12));
    const std::vector<std::string> v_list = sawopt::violations(model, e, q);
    CHECK(v_list == std::vector<std::string>{"joint_rate:arm/shoulder", "joint_rate:arm/wrist"});
  }
}

namespace {

// Contact point and tool angle as arm `a` alone places the tool, from the problem's data
// (a forward kinematics written here, not the kernel's).
struct ToolPose {
  Eigen::Vector2d p_WC;
  double phi = 0;
};
ToolPose pose_from_arm(const Problem& p, int a, const Eigen::VectorXd& q_arm, double s) {
  const sawopt::ArmSpec& arm = p.arms[a];
  double theta = arm.base_angle;
  Eigen::Vector2d x = arm.p_WB;
  const int n = static_cast<int>(arm.links.size());
  for (int k = 0; k < n; ++k) {
    theta += q_arm[k];
    x += arm.links[k].length * Eigen::Vector2d(std::cos(theta), std::sin(theta));
  }
  const double phi = theta + q_arm[n] - arm.grasp_angle;
  const Eigen::Rotation2Dd R(phi);
  const sawopt::BladeSpec& b = p.tool.blade;
  const Eigen::Vector2d p_TC = b.p_T_from + s * (b.p_T_to - b.p_T_from);
  return {x + R * (p_TC - arm.p_TG), phi};
}

// Each arm's velocity equations by central differences of pose_from_arm: rows (v_C, omega)
// per arm, columns every joint then omega (E u = b in the notation of stroke.hpp).
void equations(const Problem& p, const Model& m, const Eigen::VectorXd& q, double s,
               Eigen::MatrixXd& E, Eigen::VectorXd& b) {
  const int jn = m.num_joints(), na = m.num_arms();
  E.setZero(3 * na, jn + 1);
  b.setZero(3 * na);
  const double h = 1e-6;
  for (int a = 0; a < na; ++a) {
    const int jo = m.joint_offset(a), nj = m.num_links(a) + 1;
    for (int i = 0; i < nj; ++i) {
      Eigen::VectorXd qp = q.segment(jo, nj), qm = qp;
      qp[i] += h;
      qm[i] -= h;
      const ToolPose tp = pose_from_arm(p, a, qp, s), tm = pose_from_arm(p, a, qm, s);
      E.block<2, 1>(3 * a, jo + i) = (tp.p_WC - tm.p_WC) / (2 * h);
      E(3 * a + 2, jo + i) = (tp.phi - tm.phi) / (2 * h);
    }
    E(3 * a + 2, jn) = -1;
    b.segment<2>(3 * a) = p.task.speed * p.task.n_W;
  }
}

double peak_ratio(const Problem& p, const Model& m, const Eigen::VectorXd& qdot) {
  double rho = 0;
  for (int a = 0; a < m.num_arms(); ++a)
    for (std::size_t k = 0; k < p.arms[a].joints.size(); ++k)
      if (const auto& r = p.arms[a].joints[k].max_rate)
        rho = std::max(rho, std::abs(qdot[m.joint_offset(a) + static_cast<int>(k)]) / *r);
  return rho;
}

}  // namespace

TEST_CASE("stroke: random mechanisms, the kinematics and the least peak ratio by independent routes") {
  std::mt19937_64 rng(9101);
  std::uniform_real_distribution<double> rate(0.5, 6.0), unit(-1.0, 1.0);
  int checked = 0, with_free_directions = 0;
  for (int trial = 0; trial < 60; ++trial) {
    sawopt::reference::RandomOptions ro;
    ro.min_links = 2;
    ro.max_links = 4;
    sawopt::reference::RandomCase rc = sawopt::reference::random_case(rng, ro);
    Problem& p = rc.problem;
    for (sawopt::ArmSpec& arm : p.arms)
      for (sawopt::JointSpec& j : arm.joints)
        if (unit(rng) > -0.6) j.max_rate = rate(rng);  // most joints limited, some not
    bool any = false;
    for (const auto& arm : p.arms)
      for (const auto& j : arm.joints) any = any || j.max_rate.has_value();
    if (!any) p.arms[0].joints[0].max_rate = 1.0;
    const Model model(p);
    sawopt::Data data(model);
    const Evaluation& e = sawopt::evaluate(model, data, rc.q, rc.s);
    if (e.status != sawopt::EvalStatus::ok) continue;
    const Stroke& st = e.stroke;
    REQUIRE(st.computed);
    if (!st.possible) continue;
    INFO("trial " << trial << ", rho " << st.peak_rate_ratio);
    ++checked;
    const int jn = model.num_joints();

    // 1. The kinematics: joints moved at the rates for +-h move the contact point at speed n
    // and the tool at omega as every arm sees it (so every arm stays on the tool).
    const double h = 1e-6;
    for (int a = 0; a < model.num_arms(); ++a) {
      const int jo = model.joint_offset(a), nj = model.num_links(a) + 1;
      const Eigen::VectorXd qa = rc.q.segment(jo, nj), rates = st.joint_rates.segment(jo, nj);
      const ToolPose tp = pose_from_arm(p, a, qa + h * rates, rc.s);
      const ToolPose tm = pose_from_arm(p, a, qa - h * rates, rc.s);
      const Eigen::Vector2d v_C = (tp.p_WC - tm.p_WC) / (2 * h);
      const double omega = (tp.phi - tm.phi) / (2 * h);
      const double scale = p.task.speed + st.peak_rate;
      CHECK((v_C - p.task.speed * p.task.n_W).norm() <= 1e-6 * scale);
      CHECK(std::abs(omega - st.tool_rate) <= 1e-6 * scale);
    }

    // 2. The least peak ratio over the admissible set, stated independently: u = (qdot,
    // omega) with E u = b, E from differences; every admissible u is u* + N z.
    Eigen::MatrixXd E;
    Eigen::VectorXd b;
    equations(p, model, rc.q, rc.s, E, b);
    Eigen::VectorXd u_star(jn + 1);
    u_star << st.joint_rates, st.tool_rate;
    CHECK((E * u_star - b).norm() <= 1e-6 * (b.norm() + E.norm() * u_star.norm()));
    Eigen::FullPivLU<Eigen::MatrixXd> lu(E);
    lu.setThreshold(1e-8);
    const Eigen::MatrixXd N = lu.kernel();
    const double rho = st.peak_rate_ratio;
    CHECK(std::abs(peak_ratio(p, model, st.joint_rates) - rho) <= 1e-12 * (1 + rho));
    if (lu.rank() == E.cols()) continue;
    ++with_free_directions;
    double best = INFINITY;
    for (int k = 0; k < 3000; ++k) {
      Eigen::VectorXd z(N.cols());
      const double radius = std::pow(10.0, -6 + 6 * (unit(rng) + 1) / 2);  // 1e-6 .. 1
      for (int i = 0; i < z.size(); ++i) z[i] = radius * unit(rng);
      const Eigen::VectorXd u = u_star + N * z;
      best = std::min(best, peak_ratio(p, model, u.head(jn)));
    }
    CHECK(best >= rho * (1 - 1e-7) - 1e-12);
  }
  MESSAGE(checked << " random mechanisms checked, " << with_free_directions
                  << " with free stroke directions");
  CHECK(checked >= 30);
  // Every arm has at least 3 joints and omega is free: 3 equations per arm leave at least
  // one free direction in every case, so every case went through the search above.
  CHECK(with_free_directions == checked);
}

TEST_CASE("stroke: the optimizer's stroke rows agree with evaluate()'s least peak ratio") {
  // A stance whose stroke rates are those evaluate() found gives rate rows whose largest
  // ratio is evaluate()'s rho (the same stroke, stated twice); any other stroke rates in the
  // stance's box give no smaller ratio (evaluate() minimises over all strokes).
  std::mt19937_64 rng(9102);
  std::uniform_real_distribution<double> rate(1.0, 5.0), unit(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    sawopt::reference::RandomOptions ro;
    ro.min_links = 2;
    ro.max_links = 3;
    sawopt::reference::RandomCase rc = sawopt::reference::random_case(rng, ro);
    for (sawopt::ArmSpec& arm : rc.problem.arms)
      for (sawopt::JointSpec& j : arm.joints) j.max_rate = rate(rng);
    const Model model(rc.problem);
    if (!sawopt::StanceSpace::supports(model)) continue;
    sawopt::Data data(model);
    const Evaluation& e = sawopt::evaluate(model, data, rc.q, rc.s);
    if (e.status != sawopt::EvalStatus::ok || !e.stroke.possible) continue;
    const sawopt::StanceSpace space(model);
    REQUIRE(space.has_stroke());
    REQUIRE_FALSE(space.effective_mass_bound().has_value());  // every joint rate-limited
    sawopt::StanceEvaluator ev(space, std::nullopt);
    // The stance of the posture: contact point, tool angle, blade, leading joints.
    const int n = ev.dimension();
    std::vector<double> x(n);
    x[0] = e.p_WC.x();
    x[1] = e.p_WC.y();
    x[2] = e.tool_angle;
    x[3] = rc.s;
    int k = space.stroke_offset();
    x[k++] = e.stroke.tool_rate;
    for (int a = 0; a < model.num_arms(); ++a) {
      for (int i = 0; i < model.num_links(a) - 2; ++i) {
        x[space.redundant_offset(a) + i] = rc.q[model.joint_offset(a) + i];
        x[k++] = e.stroke.joint_rates[model.joint_offset(a) + i];
      }
    }
    REQUIRE(k == n);
    // The branch that reproduces the posture's elbows.
    unsigned branch = 0;
    for (int a = 0; a < model.num_arms(); ++a)
      if (rc.q[model.joint_offset(a) + model.num_links(a) - 1] < 0) branch |= 1u << a;
    Eigen::VectorXd q_back;
    double s_back = 0;
    ev.posture(x.data(), branch, q_back, s_back);
    bool same = true;
    for (int i = 0; i < q_back.size(); ++i)
      same = same && std::abs(std::remainder(q_back[i] - rc.q[i], 2 * kPi)) < 1e-7;
    if (!same) continue;  // a stance's angle window picked another representative
    const sawopt::StanceValue& v = ev.evaluate(x.data(), branch, false);
    const int rows = sawopt::kConstraintsPerArm * model.num_arms();
    auto largest_ratio = [&](const sawopt::StanceValue& sv) {
      double r = 0;
      for (int i = 0; i < sawopt::kRateConstraintsPerArm * model.num_arms(); ++i)
        r = std::max(r, sv.g[rows + i] + 1);
      return r;
    };
    // The leading joints' ratios are in the box, not in g: include them.
    double lead = 0;
    for (int a = 0; a < model.num_arms(); ++a)
      for (int i = 0; i < model.num_links(a) - 2; ++i) {
        const int j = model.joint_offset(a) + i;
        lead = std::max(lead, std::abs(e.stroke.joint_rates[j]) / *rc.problem.arms[a].joints[i].max_rate);
      }
    INFO("trial " << trial);
    CHECK(std::max(largest_ratio(v), lead) == doctest::Approx(e.stroke.peak_rate_ratio).epsilon(1e-7));
    std::vector<double> lo(n), hi(n);
    ev.bounds(lo.data(), hi.data());
    for (int r = 0; r < 200; ++r) {
      std::vector<double> y = x;
      double lead_y = 0;
      for (int i = space.stroke_offset(); i < n; ++i) y[i] = lo[i] + (hi[i] - lo[i]) * unit(rng);
      int kk = space.stroke_offset() + 1;
      for (int a = 0; a < model.num_arms(); ++a)
        for (int i = 0; i < model.num_links(a) - 2; ++i, ++kk)
          lead_y = std::max(lead_y, std::abs(y[kk]) / *rc.problem.arms[a].joints[i].max_rate);
      const double ratio = std::max(largest_ratio(ev.evaluate(y.data(), branch, false)), lead_y);
      CHECK(ratio >= e.stroke.peak_rate_ratio * (1 - 1e-9));
      // fit_stroke from these random rates finds evaluate()'s least peak ratio again (by
      // its own parametrisation of the rates), unless its box clamps a rate.
      if (r % 20 == 0 && e.stroke.peak_rate_ratio <= 1) {
        REQUIRE(ev.fit_stroke(y.data(), branch));
        double lead_fit = 0;
        int kf = space.stroke_offset() + 1;
        for (int a = 0; a < model.num_arms(); ++a)
          for (int i = 0; i < model.num_links(a) - 2; ++i, ++kf)
            lead_fit = std::max(lead_fit, std::abs(y[kf]) / *rc.problem.arms[a].joints[i].max_rate);
        const double fitted = std::max(largest_ratio(ev.evaluate(y.data(), branch, false)), lead_fit);
        CHECK(fitted == doctest::Approx(e.stroke.peak_rate_ratio).epsilon(1e-7));
      }
    }
    ++checked;
  }
  MESSAGE(checked << " random stances checked");
  CHECK(checked >= 10);
}

TEST_CASE("stroke: with every joint rate-limited, solve() uses no effective-mass bound and every point makes its stroke") {
  Problem p = one_link(0.3, 0.3, {1, 0}, 3.0, 3.0);
  // A two-link arm (the optimizer needs two), reaching forward; the stroke pushes along x.
  sawopt::ArmSpec& arm = p.arms[0];
  sawopt::LinkSpec second = arm.links[0];
  second.name = "forearm";
  arm.links.push_back(second);
  arm.joints.insert(arm.joints.begin() + 1, arm.joints[0]);
  arm.joints[1].name = "elbow";
  arm.joints[0].limits = {-1.5, 1.5};
  arm.joints[1].limits = {0.05, 2.6};
  arm.joints[2].limits = {-1.2, 1.2};
  p.task.workspace.x = {0.2, 0.7};
  p.task.workspace.y = {-0.4, 0.4};
  p.task.tool_angle = {-0.6, 0.6};
  const Model model(p);
  sawopt::SolveOptions o;
  o.points = 6;
  o.archive_samples = 300;
  o.global_evaluations = 150;
  const sawopt::ParetoSet set = sawopt::solve(model, o);
  REQUIRE(set.status == sawopt::SolveStatus::ok);
  REQUIRE(set.points.size() >= 2);
  CHECK_FALSE(set.effective_mass_bound.has_value());
  CHECK(set.rate_limited_joints == 3);
  sawopt::Data data(model);
  double best_ratio = 0;
  for (const sawopt::ParetoPoint& pt : set.points) {
    const Evaluation& e = sawopt::evaluate(model, data, pt.q, pt.blade);
    REQUIRE(e.stroke.computed);
    CHECK(e.stroke.possible);
    CHECK(e.stroke.peak_rate_ratio <= 1 + 1e-9);
    CHECK(sawopt::violations(model, e, pt.q).empty());
    CHECK(pt.peak_rate_ratio == e.stroke.peak_rate_ratio);
    best_ratio = std::max(best_ratio, e.stroke.peak_rate_ratio);
  }
  // The best-F_imp end presses against some real limit: here the joints' rates, since the
  // effective mass is unbounded near the stretched arm within the workspace.
  const sawopt::ParetoPoint& top = set.points.back();
  CHECK(top.peak_rate_ratio >= 1 - 1e-6);
}
