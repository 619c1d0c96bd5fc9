// Tests of stance.hpp: the optimizer's coordinates of a posture.
//   - round trip: a posture -> its stance (contact point, tool angle, s, leading joints,
//     elbow branch) -> StanceEvaluator::posture gives the same joint angles (mod 2 pi), on the
//     shared reference cases, the bundled postures and seeded random problems of 2-4 links;
//   - StanceEvaluator's F_imp, w_ii and g against evaluate(), violations() and the effective
//     mass (independent routes to the same numbers);
//   - its gradients (F_imp, w_ii, every constraint) against central differences, free and
//     fixed contact, one and several arms;
//   - an exception thrown in a stance objective leaves NLopt and Ipopt (end to end).

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "reference/random_problems.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/model.hpp"
#include "sawopt/nlp.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/stance.hpp"
#include "test_files.hpp"

namespace {

using nlohmann::json;
using sawopt::EvalStatus;
using sawopt::Model;
using sawopt::StanceEvaluator;
using sawopt::StanceSpace;
using sawopt::StanceValue;

constexpr double kPi = std::numbers::pi;

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

bool near(double a, double b, double tol) {
  return std::abs(a - b) <= tol * std::max({1.0, std::abs(a), std::abs(b)});
}

// A posture with the stance coordinates that describe it.
struct Case {
  std::string name;
  sawopt::Problem problem;
  Eigen::VectorXd q;
  double s = 0;
};

// The stance of posture (q, s): x in the free-contact layout, and the elbow branch.
struct Stance {
  std::vector<double> x;
  unsigned branch = 0;
};

Stance stance_of(const Model& model, const StanceSpace& space, const Eigen::VectorXd& q, double s) {
  sawopt::Data ws(model);
  const sawopt::Evaluation& e = sawopt::evaluate(model, ws, q, s);
  REQUIRE(e.status == EvalStatus::ok);
  Stance st;
  st.x.assign(space.dimension(true), 0.0);
  st.x[0] = e.p_WC.x();
  st.x[1] = e.p_WC.y();
  st.x[2] = e.tool_angle;
  st.x[3] = s;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int n = model.num_links(a), jo = model.joint_offset(a);
    for (int k = 0; k < n - 2; ++k) st.x[space.redundant_offset(a) + k] = q[jo + k];
    // stance.hpp: bit a is 1 when the joint between the last two links is <= 0 (as an
    // angle: its representative in (-pi, pi]).
    if (std::remainder(q[jo + n - 1], 2 * kPi) <= 0) st.branch |= 1u << a;
  }
  return st;
}

std::vector<Case> reference_cases() {
  std::ifstream in(std::string(SAWOPT_SOURCE_DIR) + "/tests/data/reference-cases.json");
  REQUIRE_MESSAGE(in.good(), "cannot read tests/data/reference-cases.json");
  const json doc = json::parse(in);
  std::vector<Case> out;
  int i = 0;
  for (const json& c : doc.at("cases")) {
    Case rc;
    rc.name = "reference case " + std::to_string(i++);
    rc.problem = sawopt::parse_problem(c.at("problem"), rc.name);
    const sawopt::Posture p = sawopt::parse_posture(c.at("posture"), rc.problem, rc.name);
    rc.q = p.q;
    rc.s = p.blade;
    out.push_back(std::move(rc));
  }
  return out;
}

std::vector<Case> bundled_cases() {
  std::vector<Case> out;
  for (const char* name : {"paper-single-arm", "paper-dual-arm", "single-arm-chip",
                           "dual-robot-saw", "triple-arm"}) {
    const std::string dir = SAWOPT_SOURCE_DIR "/problems/";
    Case c;
    c.name = name;
    c.problem = sawopt::load_problem(dir + name + ".json");
    const sawopt::Posture p = sawopt::load_posture(dir + "postures/" + name + ".json", c.problem);
    c.q = p.q;
    c.s = p.blade;
    out.push_back(std::move(c));
  }
  return out;
}

// General random problems (off-axis centres, tilted bases, chips) with 2 to 4 links per arm.
std::vector<Case> random_cases(std::uint64_t seed, int count, int min_arms, int max_arms) {
  std::mt19937_64 rng(seed);
  sawopt::reference::RandomOptions opt;
  opt.min_arms = min_arms;
  opt.max_arms = max_arms;
  opt.min_links = 2;
  opt.max_links = 4;
  std::vector<Case> out;
  while (static_cast<int>(out.size()) < count) {
    sawopt::reference::RandomCase rc = sawopt::reference::random_case(rng, opt);
    // Keep every elbow off full stretch and off zero, so the branch is unambiguous and the
    // inverse kinematics well conditioned.
    const Model model(rc.problem);
    bool ok = true;
    for (int a = 0; a < model.num_arms(); ++a) {
      const double e = rc.q[model.joint_offset(a) + model.num_links(a) - 1];
      ok = ok && std::abs(std::sin(e)) > 0.1;
    }
    sawopt::Data ws(model);
    ok = ok && sawopt::evaluate(model, ws, rc.q, rc.s).status == EvalStatus::ok;
    if (!ok) continue;
    Case c;
    c.name = "random case " + std::to_string(out.size()) + " (seed " + std::to_string(seed) + ")";
    c.problem = rc.problem;
    c.q = rc.q;
    c.s = rc.s;
    out.push_back(std::move(c));
  }
  return out;
}

// posture(stance(q)) == q (mod 2 pi), and the stance evaluates to what evaluate() gives.
void check_round_trip(const Case& c) {
  INFO(c.name);
  const Model model(c.problem);
  const StanceSpace space(model);
  const Stance st = stance_of(model, space, c.q, c.s);
  sawopt::Data ws(model);
  const sawopt::Evaluation e0 = sawopt::evaluate(model, ws, c.q, c.s);

  for (bool fixed : {false, true}) {
    INFO((fixed ? "fixed contact" : "free contact"));
    std::optional<Eigen::Vector2d> contact;
    std::vector<double> x = st.x;
    if (fixed) {
      contact = Eigen::Vector2d(st.x[0], st.x[1]);
      x.erase(x.begin(), x.begin() + 2);
    }
    StanceEvaluator ev(space, contact);
    REQUIRE(ev.dimension() == static_cast<int>(x.size()));
    Eigen::VectorXd q;
    double s = -1;
    ev.posture(x.data(), st.branch, q, s);
    REQUIRE(q.size() == c.q.size());
    CHECK(s == c.s);
    for (int i = 0; i < q.size(); ++i) {
      INFO("joint " << model.joint_label(i) << ": " << q[i] << " vs " << c.q[i]);
      CHECK(angle_diff(q[i], c.q[i]) <= 1e-9);
    }
    const sawopt::Evaluation& e = sawopt::evaluate(model, ws, q, s);
    REQUIRE(e.status == EvalStatus::ok);
    CHECK((e.p_WC - e0.p_WC).norm() <= 1e-10);
    CHECK(angle_diff(e.tool_angle, e0.tool_angle) <= 1e-10);
    CHECK(e.closure_residual <= 1e-9);
    const StanceValue& v = ev.evaluate(x.data(), st.branch, false);
    REQUIRE(v.status == EvalStatus::ok);
    CHECK(near(v.F_imp, e0.F_imp, 1e-8));
    CHECK(near(v.w_ii, e0.w_ii, 1e-8));
  }
}

}  // namespace

TEST_CASE("optimizer: stance round trip on the shared reference cases") {
  for (const Case& c : reference_cases()) check_round_trip(c);
}

TEST_CASE("optimizer: stance round trip on the bundled postures (redundant arms included)") {
  for (const Case& c : bundled_cases()) check_round_trip(c);
}

TEST_CASE("optimizer: stance round trip on random problems of 1-3 arms with 2-4 links") {
  for (const Case& c : random_cases(801, 12, 1, 1)) check_round_trip(c);
  for (const Case& c : random_cases(802, 12, 2, 3)) check_round_trip(c);
}

TEST_CASE("optimizer: the other elbow branch reaches the same contact with the mirrored elbow") {
  for (const Case& c : bundled_cases()) {
    INFO(c.name);
    const Model model(c.problem);
    const StanceSpace space(model);
    const Stance st = stance_of(model, space, c.q, c.s);
    StanceEvaluator ev(space, std::nullopt);
    for (unsigned b = 0; b < static_cast<unsigned>(space.num_branches()); ++b) {
      Eigen::VectorXd q;
      double s = 0;
      ev.posture(st.x.data(), b, q, s);
      const StanceValue& v = ev.evaluate(st.x.data(), b, false);
      for (int a = 0; a < model.num_arms(); ++a) {
        const int jo = model.joint_offset(a), n = model.num_links(a);
        const double elbow = q[jo + n - 1], original = c.q[jo + n - 1];
        const double mirrored = ((b ^ st.branch) >> a) & 1u ? -original : original;
        // The limits' representative may differ by 2 pi; the elbow's sign follows the bit.
        INFO("arm " << a << " branch " << b << ": elbow " << elbow << " expected " << mirrored);
        CHECK(angle_diff(elbow, mirrored) <= 1e-9);
      }
      if (v.status != EvalStatus::ok) continue;
      sawopt::Data ws(model);
      const sawopt::Evaluation& e = sawopt::evaluate(model, ws, q, s);
      REQUIRE(e.status == EvalStatus::ok);
      CHECK((e.p_WC - Eigen::Vector2d(st.x[0], st.x[1])).norm() <= 1e-10);
      CHECK(angle_diff(e.tool_angle, st.x[2]) <= 1e-10);
      CHECK(e.closure_residual <= 1e-9);
    }
  }
}

TEST_CASE("optimizer: stance constraints agree with violations() and the effective mass") {
  // Random stances in the box of the paper problems: g <= 0 (with a margin) must mean no
  // violations, and a violated joint limit must show in both; the last entry is
  // 1 - m_max / effective_mass.
  for (const char* name : {"paper-single-arm", "paper-dual-arm", "dual-robot-saw"}) {
    INFO(name);
    const Model model(sawopt::test::without_rates(
        sawopt::load_problem(std::string(SAWOPT_SOURCE_DIR "/problems/") + name + ".json")));
    const StanceSpace space(model);
    StanceEvaluator ev(space, std::nullopt);
    sawopt::Data ws(model);
    const int n = ev.dimension(), m = space.num_constraints();
    std::vector<double> lo(n), hi(n), x(n);
    ev.bounds(lo.data(), hi.data());
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    int feasible = 0, infeasible = 0;
    for (int k = 0; k < 4000; ++k) {
      for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
      const unsigned b = static_cast<unsigned>(k % space.num_branches());
      const StanceValue v = ev.evaluate(x.data(), b, false);
      if (v.status != EvalStatus::ok) continue;
      // Reachable stances only: beyond reach the posture does not close.
      bool reachable = true;
      for (int a = 0; a < model.num_arms(); ++a)
        reachable = reachable && v.g[sawopt::kConstraintsPerArm * a] <= 0 &&
                    v.g[sawopt::kConstraintsPerArm * a + 1] <= 0;
      if (!reachable) continue;
      Eigen::VectorXd q;
      double s = 0;
      ev.posture(x.data(), b, q, s);
      const sawopt::Evaluation& e = sawopt::evaluate(model, ws, q, s);
      REQUIRE(e.status == EvalStatus::ok);
      CHECK(near(v.F_imp, e.F_imp, 1e-9));
      CHECK(near(v.w_ii, e.w_ii, 1e-9));
      CHECK(e.closure_residual <= 1e-9);
      CHECK(near(v.g[m - 1], 1 - space.max_effective_mass() / e.effective_mass, 1e-9));
      const std::vector<std::string> viol = sawopt::violations(model, e, q);
      bool limits_ok = true;
      for (int i = 0; i < m - 1; ++i) limits_ok = limits_ok && v.g[i] <= -1e-7;
      if (limits_ok) {
        ++feasible;
        INFO("stance " << k << ": " << (viol.empty() ? "" : viol.front()));
        CHECK(viol.empty());
      } else {
        // Some limit set by inverse kinematics is broken by more than rounding: violations()
        // must name that joint.
        for (int a = 0; a < model.num_arms(); ++a) {
          const int nl = model.num_links(a);
          for (int j = 0; j < 3; ++j) {
            const double lo_g = v.g[sawopt::kConstraintsPerArm * a + 2 + 2 * j];
            const double hi_g = v.g[sawopt::kConstraintsPerArm * a + 3 + 2 * j];
            if (std::max(lo_g, hi_g) <= 1e-7) continue;
            ++infeasible;
            const std::string label =
                "joint_limit:" + model.joint_label(model.joint_offset(a) + nl - 2 + j);
            INFO("stance " << k << " expects " << label);
            CHECK(std::find(viol.begin(), viol.end(), label) != viol.end());
          }
        }
      }
    }
    CHECK(feasible > 20);
    CHECK(infeasible > 20);
  }
}

namespace {

// Central differences of F_imp, w_ii and g at x against StanceEvaluator's gradients. Skips
// (returns false) stances where a joint's 2 pi representative changes within the step.
bool check_gradients(StanceEvaluator& ev, const std::vector<double>& x, unsigned branch) {
  const int n = ev.dimension(), m = ev.space().num_constraints();
  const StanceValue v = ev.evaluate(x.data(), branch, true);
  if (v.status != EvalStatus::ok) return false;
  const StanceValue v0 = ev.evaluate(x.data(), branch, false);
  CHECK(v0.F_imp == doctest::Approx(v.F_imp).epsilon(1e-12));
  CHECK(v0.w_ii == doctest::Approx(v.w_ii).epsilon(1e-12));
  for (int i = 0; i < m; ++i) CHECK(v0.g[i] == doctest::Approx(v.g[i]).epsilon(1e-12));

  const double h = 1e-6;
  Eigen::VectorXd fdF(n), fdW(n);
  Eigen::MatrixXd fdG(m, n);
  std::vector<double> xp = x, xm = x;
  Eigen::VectorXd qp, qm;
  double s = 0;
  for (int j = 0; j < n; ++j) {
    xp = x;
    xm = x;
    xp[j] += h;
    xm[j] -= h;
    ev.posture(xp.data(), branch, qp, s);
    ev.posture(xm.data(), branch, qm, s);
    if ((qp - qm).cwiseAbs().maxCoeff() > 1.0) return false;  // a 2 pi jump
    const StanceValue vp = ev.evaluate(xp.data(), branch, false);
    const StanceValue vm = ev.evaluate(xm.data(), branch, false);
    if (vp.status != EvalStatus::ok || vm.status != EvalStatus::ok) return false;
    fdF[j] = (vp.F_imp - vm.F_imp) / (2 * h);
    fdW[j] = (vp.w_ii - vm.w_ii) / (2 * h);
    fdG.col(j) = (vp.g - vm.g) / (2 * h);
  }
  const double sF = std::max(v.d_F_imp.norm(), 1e-3 * std::abs(v.F_imp));
  const double sW = std::max(v.d_w_ii.norm(), 1e-3 * std::abs(v.w_ii));
  for (int j = 0; j < n; ++j) {
    INFO("coordinate " << ev.space().coordinate_name(j + (ev.fixed_contact() ? 2 : 0)) << ": dF "
                       << v.d_F_imp[j] << " fd " << fdF[j] << ", dw " << v.d_w_ii[j] << " fd "
                       << fdW[j]);
    CHECK(std::abs(v.d_F_imp[j] - fdF[j]) <= 1e-5 * sF);
    CHECK(std::abs(v.d_w_ii[j] - fdW[j]) <= 1e-5 * sW);
  }
  for (int i = 0; i < m; ++i) {
    const double sG = std::max({v.d_g.row(i).norm(), fdG.row(i).norm(), 1e-3});
    INFO("constraint " << ev.space().constraint_name(i) << " (row " << i << "): "
                       << v.d_g.row(i) << " vs fd " << fdG.row(i));
    CHECK((v.d_g.row(i) - fdG.row(i)).norm() <= 1e-5 * sG);
  }
  return true;
}

// Stances of case c away from the elbow's stretch and fold (where acos and the clamp to
// the reach margin are not differentiable): the case's own stance, then random ones in the
// box whose reach constraints hold with a margin.
// With `driver` an arm, in the space that arm drives (free contact only): the case's stance
// there is stance_coordinates' and that arm has no reach rows to keep off.
void check_gradients_of(const Case& c, int random_stances, std::uint64_t seed,
                        int driver = StanceSpace::kNoDriver) {
  INFO(c.name << ", driver arm " << driver);
  const Model model(c.problem);
  const StanceSpace space(model, std::nullopt, driver);
  Stance st = stance_of(model, space, c.q, c.s);
  if (driver != StanceSpace::kNoDriver) {
    Eigen::VectorXd x;
    st.branch = sawopt::stance_coordinates(space, c.q, c.s, x);
    st.x.assign(x.data(), x.data() + x.size());
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (bool fixed : {false, true}) {
    if (fixed && driver != StanceSpace::kNoDriver) continue;
    INFO((fixed ? "fixed contact" : "free contact"));
    std::optional<Eigen::Vector2d> contact;
    std::vector<double> x0 = st.x;
    if (fixed) {
      contact = Eigen::Vector2d(st.x[0], st.x[1]);
      x0.erase(x0.begin(), x0.begin() + 2);
    }
    StanceEvaluator ev(space, contact);
    const int n = ev.dimension();
    CHECK(check_gradients(ev, x0, st.branch));
    std::vector<double> lo(n), hi(n), x(n);
    ev.bounds(lo.data(), hi.data());
    int checked = 0;
    std::normal_distribution<double> nudge(0, 0.03);
    for (int attempt = 0; checked < random_stances && attempt < 2000; ++attempt) {
      // Uniform in the box, or (every other attempt, for problems whose box is mostly out
      // of reach) near the case's own stance.
      for (int i = 0; i < n; ++i) {
        x[i] = attempt % 2 == 0 ? lo[i] + (hi[i] - lo[i]) * u(rng)
                                : std::clamp(x0[i] + nudge(rng), lo[i], hi[i]);
      }
      const unsigned b = static_cast<unsigned>(attempt % space.num_branches());
      const StanceValue& v = ev.evaluate(x.data(), b, false);
      if (v.status != EvalStatus::ok) continue;
      bool inside = true;
      for (int a = 0; a < model.num_arms(); ++a)
        inside = inside && (a == driver || (v.g[sawopt::kConstraintsPerArm * a] < -0.02 &&
                                             v.g[sawopt::kConstraintsPerArm * a + 1] < -0.02));
      if (!inside) continue;
      INFO("random stance " << attempt << " on branch " << b);
      if (check_gradients(ev, x, b)) ++checked;
    }
    CHECK(checked == random_stances);
  }
}

}  // namespace

TEST_CASE("optimizer: stance gradients match central differences, one arm") {
  for (const Case& c : bundled_cases())
    if (c.problem.arms.size() == 1) check_gradients_of(c, 6, 11);
  for (const Case& c : random_cases(811, 4, 1, 1)) check_gradients_of(c, 2, 12);
}

TEST_CASE("optimizer: stance gradients match central differences, two and three arms") {
  for (const Case& c : bundled_cases())
    if (c.problem.arms.size() > 1) check_gradients_of(c, 6, 13);
  for (const Case& c : random_cases(812, 4, 2, 3)) check_gradients_of(c, 2, 14);
}

TEST_CASE("optimizer: stance gradients match central differences in spaces driven by an arm") {
  for (const Case& c : bundled_cases())
    for (int a = 0; a < static_cast<int>(c.problem.arms.size()); ++a) check_gradients_of(c, 4, 15 + a, a);
  for (const Case& c : random_cases(813, 4, 1, 3))
    for (int a = 0; a < static_cast<int>(c.problem.arms.size()); ++a) check_gradients_of(c, 2, 21 + a, a);
}

namespace {

// A space driven by each arm against the default layout at posture (q, s): stance_coordinates
// gives back the default stance the test builds itself (stance_of), both give back the
// posture, the same F_imp, w_ii and stroke rows, the other arms' rows unchanged, and the
// driver's rows are the workspace box and tool-angle range at the posture's contact point.
void check_driven(const Case& c) {
  INFO(c.name);
  const Model model(c.problem);
  const StanceSpace plain(model);
  sawopt::Data ws(model);
  const sawopt::Evaluation e0 = sawopt::evaluate(model, ws, c.q, c.s);
  REQUIRE(e0.status == EvalStatus::ok);
  const Stance st = stance_of(model, plain, c.q, c.s);
  Eigen::VectorXd x_plain;
  CHECK(sawopt::stance_coordinates(plain, c.q, c.s, x_plain) == st.branch);
  REQUIRE(x_plain.size() == static_cast<int>(st.x.size()));
  for (int i = 0; i < x_plain.size(); ++i) {
    INFO("coordinate " << plain.coordinate_name(i));
    CHECK(angle_diff(x_plain[i], st.x[i]) <= 1e-10);
  }
  StanceEvaluator ev_plain(plain, std::nullopt);
  ev_plain.fit_stroke(x_plain.data(), st.branch);
  const StanceValue v_plain = ev_plain.evaluate(x_plain.data(), st.branch, false);
  REQUIRE(v_plain.status == EvalStatus::ok);
  for (int driver = 0; driver < model.num_arms(); ++driver) {
    INFO("driver arm " << driver);
    const StanceSpace space(model, std::nullopt, driver);
    CHECK(space.dimension(true) == plain.dimension(true));
    CHECK(space.num_constraints() == plain.num_constraints());
    Eigen::VectorXd x;
    const unsigned branch = sawopt::stance_coordinates(space, c.q, c.s, x);
    CHECK(branch == (st.branch & ~(1u << driver)));
    // The same stroke rates: the two layouts share them.
    for (int i = space.stroke_offset(); i < x.size(); ++i) x[i] = x_plain[i];
    StanceEvaluator ev(space, std::nullopt);
    Eigen::VectorXd q;
    double s = -1;
    ev.posture(x, branch, q, s);
    CHECK(s == c.s);
    for (int i = 0; i < q.size(); ++i) {
      INFO("joint " << model.joint_label(i) << ": " << q[i] << " vs " << c.q[i]);
      CHECK(angle_diff(q[i], c.q[i]) <= 1e-9);
    }
    const StanceValue& v = ev.evaluate(x, branch, false);
    REQUIRE(v.status == EvalStatus::ok);
    CHECK(near(v.F_imp, e0.F_imp, 1e-8));
    CHECK(near(v.w_ii, e0.w_ii, 1e-8));
    const int rows = sawopt::kConstraintsPerArm;
    for (int i = 0; i < v.g.size(); ++i) {
      if (i / rows == driver && i < rows * model.num_arms()) continue;
      INFO("row " << plain.constraint_name(i));
      CHECK(std::abs(v.g[i] - v_plain.g[i]) <= 1e-8);
    }
    const double* g = v.g.data() + rows * driver;
    const Eigen::Vector3d& lo = space.frame_lower();
    const Eigen::Vector3d& hi = space.frame_upper();
    CHECK(std::abs(g[0] - (lo[0] - e0.p_WC.x())) <= 1e-10);
    CHECK(std::abs(g[1] - (e0.p_WC.x() - hi[0])) <= 1e-10);
    CHECK(std::abs(g[2] - (lo[1] - e0.p_WC.y())) <= 1e-10);
    CHECK(std::abs(g[3] - (e0.p_WC.y() - hi[1])) <= 1e-10);
    // The tool angle's rows: the range's width less the two add up to it, and the angle
    // itself is lo - g[4] modulo 2 pi.
    CHECK(std::abs(-(g[4] + g[5]) - (hi[2] - lo[2])) <= 1e-10);
    CHECK(angle_diff(lo[2] - g[4], e0.tool_angle) <= 1e-10);
    CHECK(g[6] == -1.0);
    CHECK(g[7] == -1.0);
  }
}

}  // namespace

TEST_CASE("optimizer: a space driven by an arm's joints holds the same postures as the default") {
  for (const Case& c : bundled_cases()) check_driven(c);
  for (const Case& c : random_cases(814, 12, 1, 3)) check_driven(c);
}

TEST_CASE("optimizer: StanceSpace layout, bounds and names") {
  const Model single(sawopt::test::without_rates(sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json")));
  const StanceSpace s1(single);
  CHECK(s1.dimension(true) == 4);
  CHECK(s1.dimension(false) == 2);
  CHECK(s1.num_branches() == 2);
  CHECK(s1.num_constraints() == sawopt::kConstraintsPerArm + 1);
  // Workspace x [0.35, 0.65], y [-0.4, 0.4]; tool angle +-30 deg; blade [0, 1].
  CHECK(s1.lower()[0] == 0.35);
  CHECK(s1.upper()[0] == 0.65);
  CHECK(s1.lower()[1] == -0.4);
  CHECK(s1.upper()[1] == 0.4);
  CHECK(s1.lower()[2] == doctest::Approx(-kPi / 6).epsilon(1e-12));
  CHECK(s1.upper()[2] == doctest::Approx(kPi / 6).epsilon(1e-12));
  CHECK(s1.lower()[3] == 0);
  CHECK(s1.upper()[3] == 1);
  CHECK(s1.coordinate_name(0) == "contact x");
  CHECK(s1.coordinate_name(3) == "blade");
  CHECK(s1.constraint_name(0) == "right: reach of its last two links");
  CHECK(s1.constraint_name(1) == "right: reach of its last two links");
  CHECK(s1.constraint_name(2) == "right/shoulder: limits");
  CHECK(s1.constraint_name(3) == "right/shoulder: limits");
  CHECK(s1.constraint_name(4) == "right/elbow: limits");
  CHECK(s1.constraint_name(6) == "right/wrist: limits");
  CHECK(s1.constraint_name(8) == "effective mass <= 50.740000 kg");
  // Default effective-mass bound: 10 x (2.1 + 1.274 + 1.7) kg.
  CHECK(s1.max_effective_mass() == doctest::Approx(50.74).epsilon(1e-12));
  CHECK(sawopt::default_max_effective_mass(single) == doctest::Approx(50.74).epsilon(1e-12));
  CHECK(StanceSpace(single, 12.5).max_effective_mass() == 12.5);

  const Model robots(sawopt::test::without_rates(sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/dual-robot-saw.json")));
  const StanceSpace s2(robots);
  CHECK(s2.dimension(true) == 6);  // one leading joint per 3-link arm
  CHECK(s2.num_branches() == 4);
  CHECK(s2.redundant_offset(0) == 4);
  CHECK(s2.redundant_offset(1) == 5);
  for (int i = 0; i < s2.dimension(true); ++i) CHECK(s2.lower()[i] <= s2.upper()[i]);
  CHECK(s2.coordinate_name(4) == "robot_a/" + robots.problem().arms[0].joints[0].name);
  CHECK(s2.coordinate_name(5) == "robot_b/" + robots.problem().arms[1].joints[0].name);
}

TEST_CASE("optimizer: a one-link arm is refused by name") {
  sawopt::Problem p = sawopt::test::without_rates(sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json"));
  p.arms[0].links.pop_back();
  p.arms[0].joints.pop_back();
  const Model model(p);
  std::string why;
  CHECK_FALSE(StanceSpace::supports(model, &why));
  CHECK(why == "arm \"right\" has one link");
  try {
    const StanceSpace space(model);
    FAIL("no exception");
  } catch (const sawopt::InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].pointer == "/arms/0/links");
    CHECK(e.diagnostics()[0].message ==
          "the optimizer needs at least 2 links per arm (evaluate handles 1); arm \"right\" has 1");
  }
}

TEST_CASE("optimizer: stance functions refuse wrong arguments by name, word for word") {
  const Model model(sawopt::test::without_rates(sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-dual-arm.json")));
  const StanceSpace space(model);
  REQUIRE(space.num_branches() == 4);
  StanceEvaluator ev(space, std::nullopt);
  const int n = ev.dimension();
  // The workspace centre, mid tool angle and blade, mid joints: a valid stance to start from.
  Eigen::VectorXd x = 0.5 * (space.lower() + space.upper());
  REQUIRE(x.size() == n);
  CHECK_NOTHROW(ev.evaluate(x, 3, false));
  CHECK_THROWS_WITH_AS(ev.evaluate(x.data(), 4, false),
                       "sawopt::StanceEvaluator::evaluate: branch must be < 4 "
                       "(StanceSpace::num_branches()), got 4",
                       sawopt::ArgumentError);
  Eigen::VectorXd q;
  double s = 0;
  CHECK_THROWS_WITH_AS(ev.posture(x.data(), 7, q, s),
                       "sawopt::StanceEvaluator::posture: branch must be < 4 "
                       "(StanceSpace::num_branches()), got 7",
                       sawopt::ArgumentError);
  const Eigen::VectorXd short_x = x.head(n - 1);
  REQUIRE(n == 4);
  CHECK_THROWS_WITH_AS(ev.evaluate(short_x, 0, true),
                       "sawopt::StanceEvaluator::evaluate: x has 3 entries, the evaluator needs 4 "
                       "(StanceEvaluator::dimension())",
                       sawopt::ArgumentError);
  CHECK_THROWS_WITH_AS(ev.posture(short_x, 0, q, s),
                       "sawopt::StanceEvaluator::posture: x has 3 entries, the evaluator needs 4 "
                       "(StanceEvaluator::dimension())",
                       sawopt::ArgumentError);
  // The checked overloads give what the raw ones give.
  const StanceValue checked = ev.evaluate(x, 1, true);
  const StanceValue& raw = ev.evaluate(x.data(), 1, true);
  CHECK(checked.F_imp == raw.F_imp);
  CHECK(checked.w_ii == raw.w_ii);
  CHECK((checked.g.array() == raw.g.array()).all());
  Eigen::VectorXd q_raw;
  double s_raw = 0;
  ev.posture(x, 1, q, s);
  ev.posture(x.data(), 1, q_raw, s_raw);
  CHECK((q.array() == q_raw.array()).all());
  CHECK(s == s_raw);
  // A fixed contact point must be finite.
  CHECK_THROWS_WITH_AS(StanceEvaluator(space, Eigen::Vector2d(NAN, 0.0)),
                       "sawopt::StanceEvaluator: p_WC.x must be finite, got nan",
                       sawopt::ArgumentError);
  StanceEvaluator fixed(space, Eigen::Vector2d(0.5, 0.0));
  CHECK_THROWS_WITH_AS(fixed.set_fixed_contact(Eigen::Vector2d(0.5, INFINITY)),
                       "sawopt::StanceEvaluator::set_fixed_contact: p_WC.y must be finite, got inf",
                       sawopt::ArgumentError);
  REQUIRE(fixed.fixed_contact().has_value());
  CHECK(fixed.fixed_contact()->y() == 0.0);  // unchanged by the refused call
  // The effective-mass bound must be positive and finite.
  CHECK_THROWS_WITH_AS(StanceSpace(model, 0.0),
                       "sawopt::StanceSpace: max_effective_mass must be > 0 and finite, got 0",
                       sawopt::ArgumentError);
  CHECK_THROWS_WITH_AS(StanceSpace(model, -2.5),
                       "sawopt::StanceSpace: max_effective_mass must be > 0 and finite, got -2.5",
                       sawopt::ArgumentError);
}

namespace {

// Maximise F_imp over stances of one branch, as the optimizer does, throwing on call N.
class ThrowingStance final : public sawopt::NlpProblem {
 public:
  ThrowingStance(StanceEvaluator& ev, unsigned branch, int throw_on)
      : ev_(ev), branch_(branch), throw_on_(throw_on) {}
  int calls = 0;
  struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  int dimension() const override { return ev_.dimension(); }
  int num_constraints() const override { return ev_.space().num_constraints(); }
  void bounds(double* lo, double* hi) const override { ev_.bounds(lo, hi); }
  double evaluate(const double* x, double* g, double* grad_f, double* jac_g) override {
    if (++calls == throw_on_) throw Failure("stance objective failed on call " + std::to_string(calls));
    const StanceValue& v = ev_.evaluate(x, branch_, grad_f || jac_g);
    const int n = dimension(), m = num_constraints();
    const bool ok = v.status == EvalStatus::ok;
    if (g)
      for (int i = 0; i < m; ++i) g[i] = ok ? v.g[i] : 1.0;
    if (grad_f)
      for (int j = 0; j < n; ++j) grad_f[j] = ok ? -v.d_F_imp[j] / 30 : 0.0;
    if (jac_g)
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) jac_g[i * n + j] = ok ? v.d_g(i, j) : 0.0;
    return ok ? -v.F_imp / 30 : 1e3;
  }

 private:
  StanceEvaluator& ev_;
  unsigned branch_;
  int throw_on_;
};

}  // namespace

TEST_CASE("optimizer: an exception in a stance objective leaves NLopt and Ipopt, then both run") {
  const Model model(sawopt::test::without_rates(sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json")));
  const StanceSpace space(model);
  StanceEvaluator ev(space, std::nullopt);
  // A feasible start: the bundled posture's stance.
  const sawopt::Posture p =
      sawopt::load_posture(SAWOPT_SOURCE_DIR "/problems/postures/paper-single-arm.json", model.problem());
  const Stance st = stance_of(model, space, p.q, p.blade);
  {
    const StanceValue& v = ev.evaluate(st.x.data(), st.branch, false);
    REQUIRE(v.status == EvalStatus::ok);
    REQUIRE(v.g.maxCoeff() <= 0);
  }
  for (int n : {1, 3, 12}) {
    INFO("throw on call " << n);
    ThrowingStance prob(ev, st.branch, n);
    sawopt::GlobalOptions go;
    go.algorithm = "GN_DIRECT_L";  // box-only: runs inside AUGLAG
    go.max_evaluations = 200;
    CHECK_THROWS_WITH_AS(sawopt::nlopt_global(prob, go),
                         ("stance objective failed on call " + std::to_string(n)).c_str(),
                         ThrowingStance::Failure);
    ThrowingStance prob2(ev, st.branch, n);
    sawopt::RefineOptions ro;
    ro.max_iterations = 50;
    CHECK_THROWS_WITH_AS(sawopt::ipopt_refine(prob2, st.x, ro),
                         ("stance objective failed on call " + std::to_string(n)).c_str(),
                         ThrowingStance::Failure);
  }
  // Afterwards both solvers work normally, and refinement does not lose the feasible start.
  ThrowingStance ok(ev, st.branch, 0);
  sawopt::RefineOptions ro;
  ro.max_iterations = 50;
  const sawopt::NlpResult r = sawopt::ipopt_refine(ok, st.x, ro);
  CHECK(r.feasible);
  std::vector<double> g(space.num_constraints());
  const double f0 = ok.evaluate(st.x.data(), g.data(), nullptr, nullptr);
  CHECK(r.f <= f0);
  sawopt::GlobalOptions go;
  go.algorithm = "GN_DIRECT_L";
  go.max_evaluations = 200;
  const sawopt::NlpResult gr = sawopt::nlopt_global(ok, go);
  CHECK(gr.evaluations > 0);
}
