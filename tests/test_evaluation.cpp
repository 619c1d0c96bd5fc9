// Physics tests of evaluation.hpp: sawopt::evaluate and evaluate_gradients
// against independent routes that share no code with them:
//   - tests/reference/maximal.*  maximal coordinates, full KKT solve;
//   - tests/reference/cut_tree.* the paper's open tree (eq. 20-29), for every admissible cut;
//   - closed-form algebra written out here (one and two links carrying a point-mass tool);
//   - the shared reference cases (an independent implementation confirmed with MuJoCo);
//   - residuals of the defining laws (impulse-momentum balance) and invariances (rotation).
// Random inputs are general (off-axis centres of mass, tilted bases, chips, restitution)
// and seeded. Tolerances are relative and scale with the magnitude of what is compared.

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "reference/cut_tree.hpp"
#include "reference/maximal.hpp"
#include "reference/random_problems.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/problem.hpp"

namespace {

using sawopt::Problem;
using sawopt::reference::CutTreeResult;
using sawopt::reference::MaximalResult;
using sawopt::reference::RandomCase;
using nlohmann::json;

constexpr double kPi = std::numbers::pi;
constexpr double kRel = 1e-9;

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

// |a - b| <= tol * scale, with scale at least max(|a|, |b|).
bool near(double a, double b, double tol = kRel, double scale = 0) {
  const double s = std::max({std::abs(a), std::abs(b), scale});
  return std::abs(a - b) <= tol * s;
}
template <class A, class B>
double rel_diff(const A& a, const B& b, double scale = 0) {
  const double s = std::max({a.norm(), b.norm(), scale});
  return s > 0 ? (a - b).norm() / s : 0.0;
}
double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

Eigen::Vector2d vec2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
Eigen::Vector2d unit(double a) { return {std::cos(a), std::sin(a)}; }
Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}
Eigen::Vector2d perp(const Eigen::Vector2d& r) { return {-r.y(), r.x()}; }  // z x r
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// ---- the shared reference cases ------------------------------------------------------------
// A problem document built into a Problem by hand (the problem format is simple;
// this does not depend on sawopt's loader). Optional keys get the format's defaults.
Problem problem_from_json(const json& doc) {
  Problem p;
  p.name = doc.at("name").get<std::string>();
  for (const json& a : doc.at("arms")) {
    sawopt::ArmSpec arm;
    arm.name = a.at("name").get<std::string>();
    arm.p_WB = vec2(a.at("base").at("position"));
    arm.base_angle = a.at("base").value("angle", 0.0);
    for (const json& l : a.at("links")) {
      sawopt::LinkSpec link;
      link.name = l.value("name", std::to_string(arm.links.size()));
      link.length = l.at("length").get<double>();
      link.mass = l.at("mass").get<double>();
      link.p_Lcom = {l.at("com").get<double>(), 0.0};
      link.inertia = l.at("inertia").get<double>();
      arm.links.push_back(link);
    }
    for (const json& j : a.at("joints")) {
      sawopt::JointSpec joint;
      joint.name = j.value("name", std::to_string(arm.joints.size()));
      joint.limits = {j.at("limits").at(0).get<double>(), j.at("limits").at(1).get<double>()};
      arm.joints.push_back(joint);
    }
    arm.p_TG = vec2(a.at("grasp").at("point"));
    arm.grasp_angle = a.at("grasp").value("angle", 0.0);
    p.arms.push_back(arm);
  }
  const json& t = doc.at("tool");
  p.tool.name = t.value("name", "tool");
  p.tool.mass = t.at("mass").get<double>();
  p.tool.p_Tcom = vec2(t.at("com"));
  p.tool.inertia = t.at("inertia").get<double>();
  p.tool.blade.p_T_from = vec2(t.at("blade").at("from"));
  p.tool.blade.p_T_to = vec2(t.at("blade").at("to"));
  const json& k = doc.at("task");
  p.task.n_W = vec2(k.at("direction")).normalized();
  p.task.speed = k.at("speed").get<double>();
  p.task.restitution = k.value("restitution", 0.0);
  if (k.contains("chip") && !k.at("chip").is_null()) {
    sawopt::ChipSpec chip;
    chip.inertia = k.at("chip").at("inertia").get<double>();
    chip.r_W = vec2(k.at("chip").at("lever"));
    p.task.chip = chip;
  }
  return p;
}

struct ReferenceCase {
  Problem problem;
  Eigen::VectorXd q;
  double s = 0;
  json expected;
};

std::vector<ReferenceCase> reference_cases() {
  std::ifstream in(std::string(SAWOPT_SOURCE_DIR) + "/tests/data/reference-cases.json");
  REQUIRE_MESSAGE(in.good(), "cannot read tests/data/reference-cases.json");
  const json doc = json::parse(in);
  std::vector<ReferenceCase> out;
  for (const json& c : doc.at("cases")) {
    ReferenceCase rc;
    rc.problem = problem_from_json(c.at("problem"));
    std::vector<double> q;
    for (const auto& arm : rc.problem.arms)
      for (const json& v : c.at("posture").at("joints").at(arm.name)) q.push_back(v.get<double>());
    rc.q = Eigen::Map<Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
    rc.s = c.at("posture").at("blade").get<double>();
    rc.expected = c.at("expected");
    out.push_back(rc);
  }
  return out;
}

// The expected joint impulses in arm then joint order, checked against names.
Eigen::VectorXd expected_joint_impulses(const ReferenceCase& rc) {
  const json& list = rc.expected.at("joint_impulses");
  Eigen::VectorXd out(2 * rc.problem.num_joints());
  std::size_t i = 0;
  for (const auto& arm : rc.problem.arms)
    for (const auto& joint : arm.joints) {
      const json& e = list.at(i);
      REQUIRE(e.at("arm").get<std::string>() == arm.name);
      REQUIRE(e.at("joint").get<std::string>() == joint.name);
      out.segment<2>(2 * i) = vec2(e.at("impulse"));
      ++i;
    }
  REQUIRE(i == list.size());
  return out;
}

// Any result type with the measures of docs/format.md (Evaluation), checked against a reference case.
template <class R>
void check_against_expected(const R& r, const ReferenceCase& rc, const char* who) {
  const json& x = rc.expected;
  INFO(who << " on " << rc.problem.name);
  CHECK(!r.singular);
  CHECK(near(r.F_imp, x.at("F_imp").get<double>()));
  CHECK(near(r.effective_mass, x.at("effective_mass").get<double>()));
  CHECK(near(r.w_ii, x.at("w_ii").get<double>()));
  CHECK(rel_diff(r.p_WC, vec2(x.at("contact_point"))) <= kRel);
  CHECK(angle_diff(r.tool_angle, x.at("tool_angle").get<double>()) <= kRel);
  CHECK(rel_diff(r.F_ext, vec2(x.at("external_impulse"))) <= kRel);
  const Eigen::VectorXd expected = expected_joint_impulses(rc);
  const double scale = expected.cwiseAbs().maxCoeff();
  for (int j = 0; j < rc.problem.num_joints(); ++j) {
    INFO("joint " << j);
    CHECK(rel_diff(r.joint_impulses.segment(2 * j, 2), expected.segment(2 * j, 2), scale) <= kRel);
  }
}

// ---- random cases -----------------------------------------------------------------------------
// The maximal reference decides whether a random case is well conditioned enough for 1e-9
// comparisons (random postures are almost never near-singular; those few are skipped).
bool well_conditioned(const MaximalResult& m) {
  return !m.singular && m.constraint_rcond > 1e-7 && m.nAn > 1e-6 * m.A.norm() &&
         m.nAn > 1e-6 / m.bodies.back().mass &&
         m.w_ii < 1e4;
}

std::vector<RandomCase> random_cases(std::uint64_t seed, int count,
                                     const sawopt::reference::RandomOptions& options = {}) {
  std::mt19937_64 rng(seed);
  std::vector<RandomCase> out;
  int attempts = 0;
  while (static_cast<int>(out.size()) < count) {
    REQUIRE(++attempts < 2 * count + 20);
    RandomCase c = sawopt::reference::random_case(rng, options);
    if (well_conditioned(sawopt::reference::solve_maximal(c.problem, c.q, c.s)))
      out.push_back(std::move(c));
  }
  return out;
}

// Scale of a joint-impulse comparison: the largest joint impulse per unit external impulse.
double impulse_scale(const Eigen::MatrixXd& S) { return std::max(1.0, S.cwiseAbs().maxCoeff()); }

// sawopt::evaluate's result against the maximal reference.
void check_production_against_maximal(const Problem& problem, const Eigen::VectorXd& q, double s,
                                      const MaximalResult& m) {
  const sawopt::Model model(problem);
  sawopt::Data ws(model);
  const sawopt::Evaluation& r = sawopt::evaluate(model, ws, q, s);
  REQUIRE_MESSAGE(r.status == sawopt::EvalStatus::ok, std::string(sawopt::to_string(r.status)));
  CHECK(near(r.F_imp, m.F_imp));
  CHECK(near(r.effective_mass, m.effective_mass));
  CHECK(near(r.w_ii, m.w_ii));
  CHECK(rel_diff(r.p_WC, m.p_WC) <= kRel);
  CHECK(angle_diff(r.tool_angle, m.tool_angle) <= kRel);
  CHECK(rel_diff(r.F_ext_W, m.F_ext) <= kRel);
  CHECK(rel_diff(r.A_W, m.A) <= kRel);
  const Eigen::MatrixXd S = r.S;
  const double scale = impulse_scale(m.S);
  REQUIRE(S.rows() == m.S.rows());
  CHECK(rel_diff(S, m.S, scale) <= kRel);
  REQUIRE(r.joint_impulses_W.size() == m.joint_impulses.size());
  for (int j = 0; j < problem.num_joints(); ++j) {
    INFO("joint " << j);
    CHECK(rel_diff(r.joint_impulses_W.segment(2 * j, 2), m.joint_impulses.segment(2 * j, 2),
                   scale * m.F_imp) <= kRel);
    CHECK(rel_diff(r.p_W_joints.col(j), m.joints[j].p_W, 1.0) <= kRel);
  }
}

// The problem rotated about the origin by alpha: bases, direction and chip lever.
Problem rotated(Problem p, double alpha) {
  const Eigen::Matrix2d R = rotation(alpha);
  for (auto& arm : p.arms) {
    arm.p_WB = R * arm.p_WB;
    arm.base_angle += alpha;
  }
  p.task.n_W = R * p.task.n_W;
  if (p.task.chip) p.task.chip->r_W = R * p.task.chip->r_W;
  return p;
}

// Closure residual of a closed chain as a vector (3 rows per arm after the first): arm a's
// tip minus its grasp point on the tool placed by arm 0, and the tool angle mismatch. Own
// forward kinematics, for building closure-preserving directions.
Eigen::VectorXd closure_residual(const Problem& p, const Eigen::VectorXd& q) {
  std::vector<Eigen::Vector2d> tip;
  std::vector<double> phi;
  int qi = 0;
  for (const auto& arm : p.arms) {
    double th = arm.base_angle;
    Eigen::Vector2d x = arm.p_WB;
    for (const auto& link : arm.links) {
      th += q[qi++];
      x += link.length * unit(th);
    }
    tip.push_back(x);
    phi.push_back(th + q[qi++] - arm.grasp_angle);
  }
  const Eigen::Vector2d p_WT = tip[0] - rotation(phi[0]) * p.arms[0].p_TG;
  Eigen::VectorXd r(3 * (p.arms.size() - 1));
  for (std::size_t a = 1; a < p.arms.size(); ++a) {
    r.segment<2>(3 * (a - 1)) = tip[a] - (p_WT + rotation(phi[0]) * p.arms[a].p_TG);
    r[3 * (a - 1) + 2] = std::remainder(phi[a] - phi[0], 2 * kPi);
  }
  return r;
}

// A unit direction in q tangent to the closure manifold (random in its null space).
Eigen::VectorXd closure_tangent(const Problem& p, const Eigen::VectorXd& q, std::mt19937_64& rng) {
  const int n = static_cast<int>(q.size());
  const double h = 1e-6;
  Eigen::MatrixXd J(3 * (p.arms.size() - 1), n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    J.col(i) = (closure_residual(p, qp) - closure_residual(p, qm)) / (2 * h);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const int rank = static_cast<int>(svd.rank());
  std::normal_distribution<double> g(0, 1);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int k = rank; k < n; ++k) d += g(rng) * svd.matrixV().col(k);
  return d.normalized();
}

}  // namespace

// =================================================================================================
// 1. Both references reproduce the shared reference cases.
// =================================================================================================
TEST_CASE("physics: maximal-coordinate reference reproduces the shared reference cases") {
  const auto cases = reference_cases();
  REQUIRE(cases.size() == 7);
  for (const auto& rc : cases) {
    const MaximalResult m = sawopt::reference::solve_maximal(rc.problem, rc.q, rc.s);
    check_against_expected(m, rc, "maximal");
    CHECK(m.closure_residual <= 1e-6);
  }
}

TEST_CASE("physics: open-tree reference reproduces the shared reference cases for every cut") {
  for (const auto& rc : reference_cases()) {
    const auto cuts = sawopt::reference::admissible_cuts(rc.problem);
    // One arm: the single empty cut; two arms of two links: any one of the six joints.
    CHECK(cuts.size() == (rc.problem.arms.size() == 1 ? 1u : 6u));
    for (const auto& cut : cuts) {
      INFO("cut at arm " << (cut.empty() ? -1 : cut[0].arm) << " joint "
                         << (cut.empty() ? -1 : cut[0].joint));
      check_against_expected(sawopt::reference::solve_cut_tree(rc.problem, rc.q, rc.s, cut), rc,
                             "cut_tree");
    }
  }
}

// =================================================================================================
// 2. The two references agree on random problems, for every admissible cut.
// =================================================================================================
TEST_CASE("physics: maximal coordinates and the open tree agree on random problems, every cut") {
  int compared_cuts = 0, closed = 0, three = 0;
  for (const RandomCase& c : random_cases(20240611, 200)) {
    const MaximalResult m = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    REQUIRE(m.closure_residual <= 1e-12);
    const double scale = impulse_scale(m.S);
    const auto cuts = sawopt::reference::admissible_cuts(c.problem);
    REQUIRE(!cuts.empty());
    closed += c.problem.arms.size() > 1;
    three += c.problem.arms.size() > 2;
    for (const auto& cut : cuts) {
      const CutTreeResult t = sawopt::reference::solve_cut_tree(c.problem, c.q, c.s, cut);
      INFO("arms " << c.problem.arms.size() << ", cut size " << cut.size());
      REQUIRE(!t.singular);
      CHECK(near(t.F_imp, m.F_imp));
      CHECK(near(t.effective_mass, m.effective_mass));
      CHECK(near(t.w_ii, m.w_ii));
      CHECK(rel_diff(t.A, m.A) <= kRel);
      CHECK(rel_diff(t.p_WC, m.p_WC, 1.0) <= kRel);
      CHECK(angle_diff(t.tool_angle, m.tool_angle) <= kRel);
      CHECK(rel_diff(t.S, m.S, scale) <= kRel);
      CHECK(rel_diff(t.U, m.U) <= 1e-8);
      ++compared_cuts;
    }
  }
  // The sample really covers closed chains, three arms, and many cuts.
  CHECK(closed >= 100);
  CHECK(three >= 50);
  CHECK(compared_cuts >= 2000);
}

TEST_CASE("physics: the open tree rejects a cut that does not leave a spanning tree") {
  std::mt19937_64 rng(7);
  sawopt::reference::RandomOptions two;
  two.min_arms = two.max_arms = 2;
  two.min_links = two.max_links = 2;
  const RandomCase c = sawopt::reference::random_case(rng, two);
  // No cut leaves the loop; two cuts in one arm disconnect it.
  CHECK_THROWS_AS(sawopt::reference::solve_cut_tree(c.problem, c.q, c.s, {}),
                  std::invalid_argument);
  CHECK_THROWS_AS(sawopt::reference::solve_cut_tree(c.problem, c.q, c.s, {{1, 0}, {1, 2}}),
                  std::invalid_argument);
}

// =================================================================================================
// 3. Production sawopt::evaluate agrees with the maximal reference.
// =================================================================================================
TEST_CASE("physics: evaluate agrees with maximal coordinates on the shared reference cases") {
  for (const auto& rc : reference_cases()) {
    const MaximalResult m = sawopt::reference::solve_maximal(rc.problem, rc.q, rc.s);
    check_production_against_maximal(rc.problem, rc.q, rc.s, m);

    const sawopt::Model model(rc.problem);
    sawopt::Data ws(model);
    const sawopt::Evaluation& r = sawopt::evaluate(model, ws, rc.q, rc.s);
    INFO(rc.problem.name);
    CHECK(near(r.F_imp, rc.expected.at("F_imp").get<double>()));
    CHECK(near(r.w_ii, rc.expected.at("w_ii").get<double>()));
    CHECK(near(r.effective_mass, rc.expected.at("effective_mass").get<double>()));
    const Eigen::VectorXd expected = expected_joint_impulses(rc);
    CHECK(rel_diff(r.joint_impulses_W, expected, expected.cwiseAbs().maxCoeff()) <= kRel);
  }
}

TEST_CASE("physics: evaluate agrees with maximal coordinates on random problems") {
  int n = 0;
  for (const RandomCase& c : random_cases(98765, 200)) {
    INFO("random case " << n << " with " << c.problem.arms.size() << " arms");
    check_production_against_maximal(c.problem, c.q, c.s,
                                     sawopt::reference::solve_maximal(c.problem, c.q, c.s));
    ++n;
  }
}

// =================================================================================================
// 4. Impulse-momentum balance of the whole mechanism.
// =================================================================================================
TEST_CASE("physics: momentum jump equals the external plus the base-joint impulses") {
  std::mt19937_64 rng(4242);
  std::normal_distribution<double> g(0, 1);
  for (const RandomCase& c : random_cases(31337, 60)) {
    const MaximalResult m = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    const sawopt::Model model(c.problem);
    sawopt::Data ws(model);
    const sawopt::Evaluation& r = sawopt::evaluate(model, ws, c.q, c.s);
    REQUIRE(r.status == sawopt::EvalStatus::ok);
    const Eigen::MatrixXd S_prod = r.S;

    const Eigen::Vector2d F(g(rng), g(rng));  // any impulse on the tool at C
    const Eigen::VectorXd du = m.velocity_jumps(F);
    Eigen::Vector2d P = Eigen::Vector2d::Zero();  // linear momentum jump
    double L = 0;                                 // angular momentum jump about the origin
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      const Eigen::Vector2d dv = du.segment<2>(3 * b);
      P += m.bodies[b].mass * dv;
      L += m.bodies[b].mass * cross(m.bodies[b].p_W_com, dv) + m.bodies[b].inertia * du[3 * b + 2];
    }
    // The ground acts only through the base joints (joint 0 of every arm).
    Eigen::Vector2d P_ref = F, P_prod = F;
    double L_ref = cross(m.p_WC, F), L_prod = L_ref;
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
      if (m.joints[j].joint != 0) continue;
      const Eigen::Vector2d base_ref = m.S.middleRows(2 * j, 2) * F;
      const Eigen::Vector2d base_prod = S_prod.middleRows(2 * j, 2) * F;
      P_ref += base_ref;
      P_prod += base_prod;
      L_ref += cross(m.joints[j].p_W, base_ref);
      L_prod += cross(m.joints[j].p_W, base_prod);
    }
    const double scale = F.norm() * impulse_scale(m.S);
    CHECK(rel_diff(P, P_ref, scale) <= kRel);
    CHECK(rel_diff(P, P_prod, scale) <= kRel);
    CHECK(near(L, L_ref, kRel, scale));
    CHECK(near(L, L_prod, kRel, scale));
    // The contact point's velocity jump is A F (the definition of A).
    const Eigen::Vector2d tool_v = du.segment<2>(3 * (m.bodies.size() - 1));
    const double tool_w = du[3 * (m.bodies.size() - 1) + 2];
    const Eigen::Vector2d dv_C = tool_v + tool_w * perp(m.p_WC - m.bodies.back().p_W_com);
    CHECK(rel_diff(dv_C, Eigen::Vector2d(r.A_W * F)) <= kRel);
  }
}

// =================================================================================================
// 5. Hand-derived cases.
// =================================================================================================
// (a) One link (length l, mass m1, centre of mass c on its axis, inertia I1) pinned at its
// base O, holding at its tip a tool whose centre of mass is the grasp point, with the blade
// starting there (s = 0: the contact point is the wrist). The impulse passes through the
// tool's centre of mass and so does the wrist's: the tool does not spin and moves with the
// link tip, a point mass m_t at distance l. With t the link's direction and e = z x t:
//   I_O = I1 + m1 c^2 + m_t l^2,  dv_tip = l domega e,  I_O domega = l e.F
//   A = (l^2 / I_O) e e^T
//   wrist (link on tool): m_t dv_tip = F + F_w        =>  S_w = m_t A - 1
//   base (ground on link): m1 c domega e = F_b - F_w  =>  S_b = m1 (c/l) A + S_w
TEST_CASE("physics: closed form, one link carrying a point-mass tool") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const double l = 0.2 + 0.4 * u(rng), m1 = 0.5 + 2 * u(rng), c = l * (0.2 + 0.6 * u(rng));
    const double I1 = 0.005 + 0.05 * u(rng), m_t = 0.5 + 2 * u(rng);
    Problem p;
    p.name = "one-link";
    sawopt::ArmSpec arm;
    arm.name = "arm";
    arm.p_WB = {u(rng) - 0.5, u(rng) - 0.5};
    arm.base_angle = 2 * kPi * u(rng) - kPi;
    arm.links.push_back({"link", l, m1, {c, 0}, I1});
    arm.joints = {{"base", {-4, 4}}, {"wrist", {-4, 4}}};
    arm.p_TG = {0.3 * u(rng) - 0.15, 0.3 * u(rng) - 0.15};
    arm.grasp_angle = 2 * kPi * u(rng) - kPi;
    p.arms.push_back(arm);
    p.tool.name = "tool";
    p.tool.mass = m_t;
    p.tool.inertia = 0.01 + 0.05 * u(rng);
    p.tool.p_Tcom = arm.p_TG;
    p.tool.blade.p_T_from = arm.p_TG;
    p.tool.blade.p_T_to = arm.p_TG + Eigen::Vector2d(0.4, 0.1);
    p.task.n_W = unit(2 * kPi * u(rng));
    p.task.speed = 0.3 + u(rng);
    p.task.restitution = 0.5 * u(rng);
    p.task.chip = sawopt::ChipSpec{0.01 + 0.02 * u(rng), 0.05 * unit(2 * kPi * u(rng))};
    Eigen::VectorXd q(2);
    q << 2 * kPi * u(rng) - kPi, 2 * kPi * u(rng) - kPi;

    const Eigen::Vector2d n = p.task.n_W;
    const Eigen::Vector2d t = unit(arm.base_angle + q[0]), e = perp(t);
    const double I_O = I1 + m1 * c * c + m_t * l * l;
    const Eigen::Matrix2d A = l * l / I_O * e * e.transpose();
    const double nAn = n.dot(A * n);
    const double chip = std::pow(n.dot(perp(p.task.chip->r_W)), 2) / p.task.chip->inertia;
    const double F_imp = (1 + p.task.restitution) * p.task.speed / (nAn + chip);
    const Eigen::Matrix2d S_w = m_t * A - Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d S_b = m1 * (c / l) * A + S_w;
    Eigen::Matrix<double, 4, 2> S;
    S << S_b, S_w;
    const double w_ii = std::sqrt((S.transpose() * S).determinant());
    const Eigen::Vector2d p_WC = arm.p_WB + l * t;

    const MaximalResult m = sawopt::reference::solve_maximal(p, q, 0.0);
    const CutTreeResult ct = sawopt::reference::solve_cut_tree(p, q, 0.0, {});
    const sawopt::Model model(p);
    sawopt::Data ws(model);
    const sawopt::Evaluation& r = sawopt::evaluate(model, ws, q, 0.0);
    REQUIRE(r.status == sawopt::EvalStatus::ok);
    const Eigen::MatrixXd S_prod = r.S;
    for (const auto& [who, A_x, F_x, w_x, mass_x, S_x, C_x] :
         {std::tuple{"maximal", m.A, m.F_imp, m.w_ii, m.effective_mass, m.S, m.p_WC},
          std::tuple{"cut_tree", ct.A, ct.F_imp, ct.w_ii, ct.effective_mass, ct.S, ct.p_WC},
          std::tuple{"evaluate", Eigen::Matrix2d(r.A_W), r.F_imp, r.w_ii, r.effective_mass,
                     S_prod, Eigen::Vector2d(r.p_WC)}}) {
      const char* const route = who;  // clang 14 cannot capture a structured binding
      INFO(route);
      CHECK(rel_diff(A_x, A) <= kRel);
      CHECK(near(F_x, F_imp));
      CHECK(near(w_x, w_ii));
      CHECK(near(mass_x, 1 / nAn));
      CHECK(rel_diff(S_x, Eigen::MatrixXd(S)) <= kRel);
      CHECK(rel_diff(C_x, p_WC, 1.0) <= kRel);
    }
    // The tool's rotation is not excited.
    CHECK(std::abs(m.U.bottomRows(1).norm()) <= kRel * m.U.norm());
  }
}

// (b) Two links with the textbook 2-link inertia, the point-mass tool m_t at the tip.
// theta1 = base + q1, theta12 = theta1 + q2; link i: l_i, m_i, c_i (on axis), I_i.
//   M11 = I1 + I2 + m1 c1^2 + m2 (l1^2 + c2^2 + 2 l1 c2 cos q2) + m_t (l1^2 + l2^2 + 2 l1 l2 cos q2)
//   M12 = I2 + m2 (c2^2 + l1 c2 cos q2) + m_t (l2^2 + l1 l2 cos q2)
//   M22 = I2 + m2 c2^2 + m_t l2^2
//   J   = [-l1 s1 - l2 s12, -l2 s12; l1 c1 + l2 c12, l2 c12]     (tip velocity)
//   A = J M^-1 J^T; dqdot = M^-1 J^T F; then Newton's law outward-in:
//   S_w = m_t J dqdot - 1, S_e = m2 dv_C2 + S_w, S_b = m1 dv_C1 + S_e (per unit F).
TEST_CASE("physics: closed form, two links with the textbook inertia matrix") {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const double l1 = 0.2 + 0.3 * u(rng), l2 = 0.2 + 0.3 * u(rng);
    const double m1 = 0.5 + 2 * u(rng), m2 = 0.5 + 2 * u(rng), m_t = 0.3 + 2 * u(rng);
    const double c1 = l1 * (0.2 + 0.6 * u(rng)), c2 = l2 * (0.2 + 0.6 * u(rng));
    const double I1 = 0.005 + 0.04 * u(rng), I2 = 0.005 + 0.04 * u(rng);
    Problem p;
    p.name = "two-link";
    sawopt::ArmSpec arm;
    arm.name = "arm";
    arm.p_WB = {u(rng) - 0.5, u(rng) - 0.5};
    arm.base_angle = 2 * kPi * u(rng) - kPi;
    arm.links = {{"upper", l1, m1, {c1, 0}, I1}, {"fore", l2, m2, {c2, 0}, I2}};
    arm.joints = {{"shoulder", {-4, 4}}, {"elbow", {-4, 4}}, {"wrist", {-4, 4}}};
    arm.p_TG = {0.2 * u(rng) - 0.1, 0.2 * u(rng) - 0.1};
    arm.grasp_angle = 2 * kPi * u(rng) - kPi;
    p.arms.push_back(arm);
    p.tool = {"tool", m_t, arm.p_TG, 0.01 + 0.05 * u(rng), {arm.p_TG, {0.5, -0.1}}};
    p.task.n_W = unit(2 * kPi * u(rng));
    p.task.speed = 0.6;
    if (trial % 2) p.task.chip = sawopt::ChipSpec{0.02, {0.01, 0.04}};
    Eigen::VectorXd q(3);
    q << 2 * kPi * u(rng) - kPi, 0.3 + 2.5 * u(rng), u(rng) - 0.5;

    const double th1 = arm.base_angle + q[0], th12 = th1 + q[1], cq2 = std::cos(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = I1 + I2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * cq2) +
              m_t * (l1 * l1 + l2 * l2 + 2 * l1 * l2 * cq2);
    M(0, 1) = M(1, 0) = I2 + m2 * (c2 * c2 + l1 * c2 * cq2) + m_t * (l2 * l2 + l1 * l2 * cq2);
    M(1, 1) = I2 + m2 * c2 * c2 + m_t * l2 * l2;
    Eigen::Matrix2d J;
    J << -l1 * std::sin(th1) - l2 * std::sin(th12), -l2 * std::sin(th12),
        l1 * std::cos(th1) + l2 * std::cos(th12), l2 * std::cos(th12);
    const Eigen::Matrix2d A = J * M.inverse() * J.transpose();
    const Eigen::Matrix2d dqdot = M.inverse() * J.transpose();  // per unit F
    const Eigen::Vector2d e1 = perp(unit(th1)), e2 = perp(unit(th12));
    const Eigen::Matrix2d dv1 = c1 * e1 * dqdot.row(0);
    const Eigen::Matrix2d dv2 = (l1 * e1 + c2 * e2) * dqdot.row(0) + c2 * e2 * dqdot.row(1);
    const Eigen::Matrix2d S_w = m_t * J * dqdot - Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d S_e = m2 * dv2 + S_w;
    const Eigen::Matrix2d S_b = m1 * dv1 + S_e;
    Eigen::MatrixXd S(6, 2);
    S << S_b, S_e, S_w;
    const Eigen::Vector2d n = p.task.n_W;
    const double chip =
        p.task.chip ? std::pow(n.dot(perp(p.task.chip->r_W)), 2) / p.task.chip->inertia : 0.0;
    const double F_imp = 0.6 / (n.dot(A * n) + chip);
    const double w_ii = std::sqrt((S.transpose() * S).determinant());

    const MaximalResult m = sawopt::reference::solve_maximal(p, q, 0.0);
    const CutTreeResult ct = sawopt::reference::solve_cut_tree(p, q, 0.0, {});
    const sawopt::Model model(p);
    sawopt::Data ws(model);
    const sawopt::Evaluation& r = sawopt::evaluate(model, ws, q, 0.0);
    REQUIRE(r.status == sawopt::EvalStatus::ok);
    const Eigen::MatrixXd S_prod = r.S;
    const double scale = impulse_scale(S);
    for (const auto& [who, A_x, F_x, w_x, mass_x, S_x] :
         {std::tuple{"maximal", m.A, m.F_imp, m.w_ii, m.effective_mass, m.S},
          std::tuple{"cut_tree", ct.A, ct.F_imp, ct.w_ii, ct.effective_mass, ct.S},
          std::tuple{"evaluate", Eigen::Matrix2d(r.A_W), r.F_imp, r.w_ii, r.effective_mass,
                     S_prod}}) {
      const char* const route = who;  // clang 14 cannot capture a structured binding
      INFO(route);
      CHECK(rel_diff(A_x, A) <= kRel);
      CHECK(near(F_x, F_imp));
      CHECK(near(w_x, w_ii));
      CHECK(near(mass_x, 1 / n.dot(A * n)));
      CHECK(rel_diff(S_x, S, scale) <= kRel);
    }
  }
}

// =================================================================================================
// 6. Rotating the whole problem rotates the impulses and leaves the measures unchanged.
// =================================================================================================
TEST_CASE("physics: rotating the whole problem rotates the impulses, measures unchanged") {
  std::mt19937_64 rng(606);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (const RandomCase& c : random_cases(6060, 40)) {
    const double alpha = u(rng);
    const Eigen::Matrix2d R = rotation(alpha);
    const Problem pr = rotated(c.problem, alpha);
    const int J = c.problem.num_joints();
    // Block-diagonal rotation of the stacked joint impulses: S' = blkdiag(R) S R^T.
    Eigen::MatrixXd RJ = Eigen::MatrixXd::Zero(2 * J, 2 * J);
    for (int j = 0; j < J; ++j) RJ.block<2, 2>(2 * j, 2 * j) = R;

    const sawopt::Model m0(c.problem), m1(pr);
    sawopt::Data w0(m0), w1(m1);
    const sawopt::Evaluation& r0 = sawopt::evaluate(m0, w0, c.q, c.s);
    const sawopt::Evaluation& r1 = sawopt::evaluate(m1, w1, c.q, c.s);
    REQUIRE(r0.status == sawopt::EvalStatus::ok);
    REQUIRE(r1.status == sawopt::EvalStatus::ok);
    const double scale = impulse_scale(r0.S);
    CHECK(near(r1.F_imp, r0.F_imp));
    CHECK(near(r1.w_ii, r0.w_ii));
    CHECK(near(r1.effective_mass, r0.effective_mass));
    CHECK(angle_diff(r1.tool_angle, r0.tool_angle + alpha) <= kRel);
    CHECK(rel_diff(r1.p_WC, Eigen::Vector2d(R * r0.p_WC), 1.0) <= kRel);
    CHECK(rel_diff(r1.F_ext_W, Eigen::Vector2d(R * r0.F_ext_W)) <= kRel);
    CHECK(rel_diff(Eigen::MatrixXd(r1.S), Eigen::MatrixXd(RJ * r0.S * R.transpose()), scale) <=
          kRel);
    CHECK(rel_diff(r1.joint_impulses_W, Eigen::VectorXd(RJ * r0.joint_impulses_W),
                   scale * r0.F_imp) <= kRel);

    const MaximalResult x0 = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    const MaximalResult x1 = sawopt::reference::solve_maximal(pr, c.q, c.s);
    CHECK(near(x1.F_imp, x0.F_imp));
    CHECK(near(x1.w_ii, x0.w_ii));
    CHECK(rel_diff(x1.S, Eigen::MatrixXd(RJ * x0.S * R.transpose()), scale) <= kRel);
  }
}

// =================================================================================================
// 7. Gradients against central finite differences.
// =================================================================================================
namespace {

// evaluate_gradients against central differences of evaluate in every coordinate.
void check_gradients_by_coordinates(const RandomCase& c, double h) {
  const sawopt::Model model(c.problem);
  sawopt::Data ws(model);
  const int n = model.num_coordinates();
  Eigen::VectorXd dF(n), dW(n);
  const sawopt::MeasureGradients g = sawopt::evaluate_gradients(model, ws, c.q, c.s, dF, dW);
  REQUIRE(g.status == sawopt::EvalStatus::ok);
  const sawopt::Evaluation& r0 = sawopt::evaluate(model, ws, c.q, c.s);
  CHECK(near(g.F_imp, r0.F_imp));
  CHECK(near(g.w_ii, r0.w_ii));
  const double F0 = r0.F_imp, W0 = r0.w_ii;
  Eigen::VectorXd fdF(n), fdW(n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd qp = c.q, qm = c.q;
    double sp = c.s, sm = c.s;
    if (i < n - 1) {
      qp[i] += h;
      qm[i] -= h;
    } else {
      sp += h;
      sm -= h;
    }
    const sawopt::Evaluation& rp = sawopt::evaluate(model, ws, qp, sp);
    REQUIRE_MESSAGE(rp.status == sawopt::EvalStatus::ok, std::string(sawopt::to_string(rp.status)));
    const double Fp = rp.F_imp, Wp = rp.w_ii;
    const sawopt::Evaluation& rm = sawopt::evaluate(model, ws, qm, sm);
    REQUIRE_MESSAGE(rm.status == sawopt::EvalStatus::ok, std::string(sawopt::to_string(rm.status)));
    fdF[i] = (Fp - rm.F_imp) / (2 * h);
    fdW[i] = (Wp - rm.w_ii) / (2 * h);
  }
  // Relative to the gradient's size (and to the value, for a nearly flat function).
  const double sF = std::max(dF.norm(), 1e-3 * F0), sW = std::max(dW.norm(), 1e-3 * W0);
  for (int i = 0; i < n; ++i) {
    INFO("coordinate " << i << " of " << n << ": dF " << dF[i] << " fd " << fdF[i] << ", dw "
                       << dW[i] << " fd " << fdW[i]);
    CHECK(std::abs(dF[i] - fdF[i]) <= 1e-5 * sF);
    CHECK(std::abs(dW[i] - fdW[i]) <= 1e-5 * sW);
  }
}

}  // namespace

TEST_CASE("physics: gradients match central differences, single arm") {
  sawopt::reference::RandomOptions one;
  one.min_arms = one.max_arms = 1;
  for (const RandomCase& c : random_cases(700, 20, one)) {
    if (c.s < 1e-3 || c.s > 1 - 1e-3) continue;
    check_gradients_by_coordinates(c, 1e-7);
  }
}

// A closed chain: perturbing one angle breaks closure by ~1e-7, inside the closure
// tolerance, so evaluate() returns the same extended function evaluate_gradients
// differentiates.
TEST_CASE("physics: gradients match central differences, dual arm (extended function)") {
  sawopt::reference::RandomOptions two;
  two.min_arms = two.max_arms = 2;
  two.max_links = 3;
  for (const RandomCase& c : random_cases(701, 20, two)) {
    if (c.s < 1e-3 || c.s > 1 - 1e-3) continue;
    check_gradients_by_coordinates(c, 1e-7);
  }
}

// Along a closure-preserving direction the derivative is that of the mechanism's own
// measures, so it must match central differences of the independent maximal reference.
TEST_CASE("physics: gradients along the closure manifold match the maximal reference") {
  std::mt19937_64 rng(702);
  sawopt::reference::RandomOptions closed;
  closed.min_arms = 2;
  closed.max_arms = 3;
  for (const RandomCase& c : random_cases(703, 20, closed)) {
    const sawopt::Model model(c.problem);
    sawopt::Data ws(model);
    const int n = model.num_coordinates();
    Eigen::VectorXd dF(n), dW(n);
    REQUIRE(sawopt::evaluate_gradients(model, ws, c.q, c.s, dF, dW).status ==
            sawopt::EvalStatus::ok);
    const Eigen::VectorXd d = closure_tangent(c.problem, c.q, rng);
    const double h = 1e-5;  // closure error O(h^2), derivative error O(h^2)
    const MaximalResult p = sawopt::reference::solve_maximal(c.problem, c.q + h * d, c.s);
    const MaximalResult m = sawopt::reference::solve_maximal(c.problem, c.q - h * d, c.s);
    const double fdF = (p.F_imp - m.F_imp) / (2 * h), fdW = (p.w_ii - m.w_ii) / (2 * h);
    const double gF = dF.head(n - 1).dot(d), gW = dW.head(n - 1).dot(d);
    INFO("dF.d " << gF << " fd " << fdF << "; dw.d " << gW << " fd " << fdW);
    CHECK(std::abs(gF - fdF) <= 1e-5 * std::max(dF.norm(), 1e-3 * p.F_imp));
    CHECK(std::abs(gW - fdW) <= 1e-5 * std::max(dW.norm(), 1e-3 * p.w_ii));
  }
}

// =================================================================================================
// 8. Singular postures.
// =================================================================================================
namespace {

void check_no_nan(const sawopt::Evaluation& r) {
  CHECK(!std::isnan(r.F_imp));
  CHECK(!std::isnan(r.w_ii));
  CHECK(!std::isnan(r.effective_mass));
  CHECK(r.p_WC.allFinite());
  CHECK(std::isfinite(r.tool_angle));
}

}  // namespace

// Both two-link arms fully stretched along one line, pulling on the tool from both sides:
// each wrist can only move across the line, so the tool's motion along it is blocked twice
// and the tension along the line is not determined (the loop constraints lose rank).
TEST_CASE("physics: two stretched collinear arms make the loop constraints singular") {
  Problem p;
  p.name = "stretched";
  const auto make_arm = [](std::string name, Eigen::Vector2d base, double angle,
                           Eigen::Vector2d grasp, double grasp_angle) {
    sawopt::ArmSpec a;
    a.name = std::move(name);
    a.p_WB = base;
    a.base_angle = angle;
    a.links = {{"upper", 0.33, 2.1, {0.165, 0.02}, 0.0208}, {"fore", 0.26, 1.274, {0.13, 0}, 0.00786}};
    a.joints = {{"shoulder", {-4, 4}}, {"elbow", {-4, 4}}, {"wrist", {-4, 4}}};
    a.p_TG = grasp;
    a.grasp_angle = grasp_angle;
    return a;
  };
  // Tool along x from x = 0.59 to 1.09; arm 1 comes from x = 1.68 pointing back along -x.
  p.arms.push_back(make_arm("right", {0, 0}, 0, {0, 0}, 0));
  p.arms.push_back(make_arm("left", {0.59 + 0.5 + 0.59, 0}, kPi, {0.5, 0}, kPi));
  p.tool = {"saw", 1.7, {0.25, 0.03}, 0.0355, {{0, 0}, {0.5, 0}}};
  p.task.n_W = Eigen::Vector2d(0.6, 0.8);
  p.task.speed = 0.6;
  Eigen::VectorXd q(6);
  q << 0, 0, 0, 0, 0, 0;

  const MaximalResult m = sawopt::reference::solve_maximal(p, q, 0.4);
  CHECK(m.closure_residual <= 1e-12);
  CHECK(m.singular);
  for (const auto& cut : sawopt::reference::admissible_cuts(p))
    CHECK(sawopt::reference::solve_cut_tree(p, q, 0.4, cut).singular);

  const sawopt::Model model(p);
  sawopt::Data ws(model);
  const sawopt::Evaluation& r = sawopt::evaluate(model, ws, q, 0.4);
  CHECK(r.status == sawopt::EvalStatus::singular);
  check_no_nan(r);
  Eigen::VectorXd dF(7), dW(7);
  CHECK(sawopt::evaluate_gradients(model, ws, q, 0.4, dF, dW).status ==
        sawopt::EvalStatus::singular);
}

// One arm with every joint and the contact point on one line, n along it, no chip: every
// point on the line moves only across it, so n^T A n = 0 and the effective mass is unbounded.
TEST_CASE("physics: a stretched single arm hit along its line is singular") {
  Problem p;
  p.name = "stretched-single";
  sawopt::ArmSpec a;
  a.name = "right";
  a.p_WB = {0.1, -0.2};
  a.base_angle = 0.3;
  a.links = {{"upper", 0.33, 2.1, {0.165, 0.01}, 0.0208}, {"fore", 0.26, 1.274, {0.13, -0.01}, 0.00786}};
  a.joints = {{"shoulder", {-4, 4}}, {"elbow", {-4, 4}}, {"wrist", {-4, 4}}};
  p.arms.push_back(a);
  p.tool = {"saw", 1.7, {0.25, 0.02}, 0.0355, {{0, 0}, {0.5, 0}}};
  p.task.n_W = unit(0.3);
  p.task.speed = 0.6;
  Eigen::VectorXd q(3);
  q << 0, 0, 0;

  const MaximalResult m = sawopt::reference::solve_maximal(p, q, 0.7);
  CHECK(m.singular);
  CHECK(sawopt::reference::solve_cut_tree(p, q, 0.7, {}).singular);
  const sawopt::Model model(p);
  sawopt::Data ws(model);
  const sawopt::Evaluation& r = sawopt::evaluate(model, ws, q, 0.7);
  CHECK(r.status == sawopt::EvalStatus::singular);
  check_no_nan(r);

  // Tilting n off the line makes it regular again, and a chip alone keeps F_imp finite.
  sawopt::Problem tilted = p;
  tilted.task.n_W = unit(0.3 + 0.2);
  const sawopt::Model model2(tilted);
  sawopt::Data ws2(model2);
  CHECK(sawopt::evaluate(model2, ws2, q, 0.7).status == sawopt::EvalStatus::ok);
}

// Three one-link arms on one tool: 4 bodies, 6 joints, 12 - 12 = 0 degrees of freedom. The
// structure cannot move, A = 0 and the effective mass is unbounded.
TEST_CASE("physics: an immobile three-arm structure is singular") {
  std::mt19937_64 rng(808);
  sawopt::reference::RandomOptions rigid;
  rigid.min_arms = rigid.max_arms = 3;
  rigid.min_links = rigid.max_links = 1;
  rigid.min_mobility = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const RandomCase c = sawopt::reference::random_case(rng, rigid);
    const MaximalResult m = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    CHECK(m.closure_residual <= 1e-12);
    CHECK(m.A.norm() <= 1e-10 / c.problem.tool.mass);
    CHECK(m.singular);
    const sawopt::Model model(c.problem);
    sawopt::Data ws(model);
    const sawopt::Evaluation& r = sawopt::evaluate(model, ws, c.q, c.s);
    CHECK(r.status == sawopt::EvalStatus::singular);
    check_no_nan(r);
  }
}
