// Tests of pareto.hpp: sawopt::solve and the front utilities.
//   - hypervolume() and non_dominated() against independent brute-force routes;
//   - every returned point re-evaluated through evaluate(): feasible, closed, its objectives
//     as reported; the set mutually non-dominated, sorted, with a valid knee, and its
//     hypervolume, ideal and nadir recomputed from the points;
//   - the anchors against dense random sampling of the stance space (every elbow branch);
//   - refinement never worsens an anchor (Ipopt budget 0, a few, the default);
//   - determinism (same seed; one thread vs two), the time limit and the cancel flag (each
//     must cut the solve short, fast, with progress never reaching 1);
//   - every SolveOptions out of range refused by name, the messages word for word;
//   - an infeasible problem: status, message naming the constraint group, and the CLI's
//     exit code 3 with that message on stderr.
// Budgets are small (SolveOptions) so that the file runs in seconds.

#include <algorithm>
#include <iomanip>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "test_files.hpp"

#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/results_io.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/stance.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sawopt::Model;
using sawopt::ParetoPoint;
using sawopt::ParetoSet;
using sawopt::SolveOptions;
using sawopt::SolveStatus;

const Model& paper_model(bool dual) {
  static const Model single(
      sawopt::test::as_published(
      sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json")));
  static const Model two(sawopt::test::as_published(
      sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-dual-arm.json")));
  return dual ? two : single;
}

// Small budgets: 5 points, a short archive and global stage, a short refinement.
SolveOptions quick(int points = 5) {
  SolveOptions o;
  o.points = points;
  o.archive_samples = 250;
  o.global_evaluations = 80;
  o.refine_iterations = 40;
  o.threads = 2;
  return o;
}

const ParetoSet& quick_front(bool dual) {
  static const ParetoSet single = sawopt::solve(paper_model(false), quick());
  static const ParetoSet two = sawopt::solve(paper_model(true), quick());
  return dual ? two : single;
}

bool near(double a, double b, double tol) {
  return std::abs(a - b) <= tol * std::max({1.0, std::abs(a), std::abs(b)});
}

// The area of the union of the boxes [F_ref, F] x [w, w_ref] by coordinate compression: an
// independent route to the 2-D hypervolume (maximise F, minimise w).
double hypervolume_by_cells(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& ref) {
  std::vector<double> xs{ref.x()}, ys{ref.y()};
  for (const auto& p : pts) {
    if (p.x() > ref.x() && p.y() < ref.y()) {
      xs.push_back(p.x());
      ys.push_back(p.y());
    }
  }
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  double area = 0;
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    for (size_t j = 0; j + 1 < ys.size(); ++j) {
      const double cx = 0.5 * (xs[i] + xs[i + 1]), cy = 0.5 * (ys[j] + ys[j + 1]);
      bool covered = false;
      for (const auto& p : pts)
        covered = covered || (p.x() >= cx && cx > ref.x() && p.y() <= cy && cy < ref.y());
      if (covered) area += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j]);
    }
  }
  return area;
}

bool dominates(double Fa, double wa, double Fb, double wb) {
  return Fa >= Fb && wa <= wb && (Fa > Fb || wa < wb);
}

// Every check of docs/format.md, Pareto set, on a returned set, each point re-evaluated
// through evaluate().
void check_front(const Model& model, const ParetoSet& set) {
  REQUIRE(!set.points.empty());
  sawopt::Data ws(model);
  const int n = static_cast<int>(set.points.size());
  for (int i = 0; i < n; ++i) {
    const ParetoPoint& p = set.points[i];
    INFO("point " << i << " (" << p.origin << "): F_imp " << p.F_imp << ", w_ii " << p.w_ii);
    REQUIRE(p.q.size() == model.num_joints());
    CHECK(p.blade >= 0);
    CHECK(p.blade <= 1);
    const sawopt::Evaluation& e = sawopt::evaluate(model, ws, p.q, p.blade);
    REQUIRE(e.status == sawopt::EvalStatus::ok);
    const std::vector<std::string> viol = sawopt::violations(model, e, p.q);
    CHECK_MESSAGE(viol.empty(), (viol.empty() ? std::string() : viol.front()));
    CHECK(e.closure_residual <= 1e-8);
    CHECK(near(e.F_imp, p.F_imp, 1e-12));
    CHECK(near(e.w_ii, p.w_ii, 1e-12));
    CHECK((e.p_WC - p.p_WC).norm() <= 1e-12);
    CHECK(near(e.tool_angle, p.tool_angle, 1e-12));
    CHECK(e.effective_mass <= sawopt::default_max_effective_mass(model) * (1 + 1e-9));
    // The elbow branch recorded matches the posture: bit a set <=> the joint between the
    // arm's last two links is <= 0 (read through sin: its representative may be + 2 pi).
    for (int a = 0; a < model.num_arms(); ++a) {
      const double elbow = p.q[model.joint_offset(a) + model.num_links(a) - 1];
      const bool bit = (p.branch >> a) & 1u;
      if (std::abs(std::sin(elbow)) > 1e-9) CHECK(bit == (std::sin(elbow) < 0));
    }
    CHECK(!p.origin.empty());
  }
  // Mutually non-dominated, sorted by F_imp ascending (and so w_ii ascending).
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const ParetoPoint &a = set.points[i], &b = set.points[j];
      INFO("point " << j << " (" << b.F_imp << ", " << b.w_ii << ") vs point " << i << " ("
                    << a.F_imp << ", " << a.w_ii << ")");
      CHECK_FALSE(dominates(b.F_imp, b.w_ii, a.F_imp, a.w_ii));
      CHECK_FALSE((a.F_imp == b.F_imp && a.w_ii == b.w_ii));
    }
    if (i + 1 < n) {
      CHECK(set.points[i].F_imp <= set.points[i + 1].F_imp);
      CHECK(set.points[i].w_ii <= set.points[i + 1].w_ii);
    }
  }
  CHECK(set.knee >= 0);
  CHECK(set.knee < n);
  // Ideal and nadir from the points.
  double F_min = INFINITY, F_max = -INFINITY, w_min = INFINITY, w_max = -INFINITY;
  std::vector<Eigen::Vector2d> pts;
  for (const ParetoPoint& p : set.points) {
    F_min = std::min(F_min, p.F_imp);
    F_max = std::max(F_max, p.F_imp);
    w_min = std::min(w_min, p.w_ii);
    w_max = std::max(w_max, p.w_ii);
    pts.emplace_back(p.F_imp, p.w_ii);
  }
  CHECK(set.ideal.x() == F_max);
  CHECK(set.ideal.y() == w_min);
  CHECK(set.nadir.x() == F_min);
  CHECK(set.nadir.y() == w_max);
  // Every point dominates the reference; the hypervolume is that of the points.
  CHECK(set.reference.x() <= F_min);
  CHECK(set.reference.y() > w_max);
  CHECK(set.hypervolume == sawopt::hypervolume(pts, set.reference));
  CHECK(near(set.hypervolume, hypervolume_by_cells(pts, set.reference), 1e-12));
  CHECK(set.hypervolume > 0);
  CHECK(set.evaluations > 0);
  CHECK(set.wall_seconds > 0);
  CHECK(set.branches == (1 << model.num_arms()));

  // The document: contract fields, and each point's posture passes straight back to
  // evaluate() with the reported measures.
  const json doc = sawopt::to_json(model, set);
  CHECK(doc.at("format") == "sawopt.pareto");
  CHECK(doc.at("version") == 1);
  CHECK(doc.at("problem") == model.problem().name);
  REQUIRE(doc.at("points").size() == set.points.size());
  CHECK(doc.at("hypervolume").at("value").get<double>() == set.hypervolume);
  CHECK(doc.at("hypervolume").at("reference").at("F_imp").get<double>() == set.reference.x());
  CHECK(doc.at("hypervolume").at("reference").at("w_ii").get<double>() == set.reference.y());
  CHECK(doc.at("ideal").at("F_imp").get<double>() == set.ideal.x());
  CHECK(doc.at("nadir").at("w_ii").get<double>() == set.nadir.y());
  CHECK(doc.at("knee") == set.knee);
  for (const char* key : {"algorithms", "seed", "evaluations", "wall_time"})
    CHECK_MESSAGE(doc.at("solver").contains(key), key);
  CHECK(doc.at("solver").at("seed") == set.seed);
  CHECK(doc.at("solver").at("evaluations") == set.evaluations);
  for (size_t i = 0; i < set.points.size(); ++i) {
    const json& jp = doc.at("points").at(i);
    for (const char* key : {"F_imp", "w_ii", "posture", "contact_point", "tool_angle", "joint_impulses"})
      CHECK_MESSAGE(jp.contains(key), key);
    const json text = json::parse(jp.at("posture").dump());  // through text, as a file would be
    const sawopt::Posture posture = sawopt::parse_posture(text, model.problem(), "point");
    const sawopt::Evaluation& e = sawopt::evaluate(model, ws, posture.q, posture.blade);
    REQUIRE(e.status == sawopt::EvalStatus::ok);
    CHECK(sawopt::violations(model, e, posture.q).empty());
    CHECK(near(e.F_imp, jp.at("F_imp").get<double>(), 1e-12));
    CHECK(near(e.w_ii, jp.at("w_ii").get<double>(), 1e-12));
    CHECK(near(e.F_imp, set.points[i].F_imp, 1e-12));
  }
}

bool identical(const ParetoSet& a, const ParetoSet& b) {
  if (a.points.size() != b.points.size()) return false;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const ParetoPoint &p = a.points[i], &q = b.points[i];
    if (p.q.size() != q.q.size() || !(p.q.array() == q.q.array()).all()) return false;
    if (p.blade != q.blade || p.F_imp != q.F_imp || p.w_ii != q.w_ii || p.branch != q.branch ||
        p.origin != q.origin)
      return false;
  }
  return a.hypervolume == b.hypervolume && a.knee == b.knee && a.status == b.status;
}

}  // namespace

// ---- front utilities ----------------------------------------------------------------------

TEST_CASE("optimizer: hypervolume of hand-made fronts") {
  using V = Eigen::Vector2d;
  const V ref(0, 3);
  CHECK(sawopt::hypervolume({}, ref) == 0);
  CHECK(sawopt::hypervolume({V(2, 1)}, ref) == 4);
  CHECK(sawopt::hypervolume({V(1, 1), V(2, 2)}, ref) == 3);
  CHECK(sawopt::hypervolume({V(2, 2), V(1, 1)}, ref) == 3);              // any order
  CHECK(sawopt::hypervolume({V(1, 1), V(2, 2), V(0.5, 1.5)}, ref) == 3);  // dominated adds 0
  CHECK(sawopt::hypervolume({V(1, 1), V(-1, 0), V(5, 3), V(5, 4)}, ref) == 2);  // outside
  CHECK(sawopt::hypervolume({V(1, 1), V(1, 1)}, ref) == 2);              // duplicates once
}

TEST_CASE("optimizer: hypervolume and non_dominated agree with brute force on random sets") {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 17;
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < n; ++i) pts.emplace_back(10 * u(rng), 2 * u(rng));
    if (trial % 5 == 0) pts.push_back(pts.front());  // an exact duplicate
    const Eigen::Vector2d ref(1.0 * u(rng), 1.5 + u(rng));
    CHECK(near(sawopt::hypervolume(pts, ref), hypervolume_by_cells(pts, ref), 1e-12));

    const std::vector<int> nd = sawopt::non_dominated(pts);
    std::vector<int> expected;
    for (int p = 0; p < static_cast<int>(pts.size()); ++p) {
      bool dominated = false;
      for (int q = 0; q < static_cast<int>(pts.size()); ++q) {
        dominated = dominated || dominates(pts[q].x(), pts[q].y(), pts[p].x(), pts[p].y()) ||
                    (q < p && pts[q] == pts[p]);
      }
      if (!dominated) expected.push_back(p);
    }
    std::sort(expected.begin(), expected.end(),
              [&](int a, int b) { return pts[a].x() < pts[b].x(); });
    CHECK(nd == expected);
  }
}

// ---- the front ----------------------------------------------------------------------------

TEST_CASE("optimizer: every point of the single-arm front is feasible, as reported, non-dominated") {
  const ParetoSet& set = quick_front(false);
  CHECK(set.status == SolveStatus::ok);
  CHECK(set.points.size() >= 3);
  check_front(paper_model(false), set);
}

TEST_CASE("optimizer: every point of the dual-arm front is feasible, as reported, non-dominated") {
  const ParetoSet& set = quick_front(true);
  CHECK(set.status == SolveStatus::ok);
  CHECK(set.points.size() >= 3);
  check_front(paper_model(true), set);
}

TEST_CASE("optimizer: the front holds the points asked for") {
  // Levels that bring nothing do not count (docs/model.md, "The optimizer"): on the paper's problems,
  // whose fronts are continuous enough, the front has exactly `points` points, all
  // feasible and mutually non-dominated. (Evenly spaced levels gave 10 of 25 on the single
  // arm.)
  for (bool dual : {false, true}) {
    for (int points : {8, 25}) {
      CAPTURE(dual);
      CAPTURE(points);
      SolveOptions o;
      o.points = points;
      const ParetoSet set = sawopt::solve(paper_model(dual), o);
      check_front(paper_model(dual), set);
      CHECK(set.points.size() == static_cast<size_t>(points));
    }
  }
}

namespace {

struct Dense {
  double F_max = -INFINITY, w_min = INFINITY;
  std::vector<Eigen::Vector2d> feasible;  // (F, w) of every feasible sample
  long count = 0;
};

// `per_branch` uniform random stances in the box of every elbow branch, feasible (g <= 0,
// the solver's own bound on the effective mass) ones kept.
Dense dense_sampling(const Model& model, int per_branch, std::uint64_t seed) {
  const sawopt::StanceSpace space(model);
  sawopt::StanceEvaluator ev(space, std::nullopt);
  const int n = ev.dimension();
  std::vector<double> lo(n), hi(n), x(n);
  ev.bounds(lo.data(), hi.data());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Dense d;
  for (unsigned b = 0; b < static_cast<unsigned>(space.num_branches()); ++b) {
    for (int k = 0; k < per_branch; ++k) {
      for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
      const sawopt::StanceValue& v = ev.evaluate(x.data(), b, false);
      if (v.status != sawopt::EvalStatus::ok || v.g.maxCoeff() > 0) continue;
      ++d.count;
      d.F_max = std::max(d.F_max, v.F_imp);
      d.w_min = std::min(d.w_min, v.w_ii);
      d.feasible.emplace_back(v.F_imp, v.w_ii);
    }
  }
  return d;
}

void check_against_dense(bool dual) {
  const Model& model = paper_model(dual);
  const Dense d = dense_sampling(model, 50000, 99);
  REQUIRE(d.count > 1000);
  const ParetoSet& set = quick_front(dual);
  REQUIRE(!set.points.empty());
  const double F_best = set.points.back().F_imp, w_least = set.points.front().w_ii;
  INFO("solver: F_imp " << F_best << ", w_ii " << w_least << "; dense (" << d.count
                        << " feasible): F_imp " << d.F_max << ", w_ii " << d.w_min);
  CHECK(F_best >= d.F_max * (1 - 1e-3));
  CHECK(w_least <= d.w_min * (1 + 1e-3) + 1e-9);
  // No feasible sample dominates a front point by more than 0.1 % in both objectives
  // (a point caught in a local optimum of its subproblem would show here).
  for (const ParetoPoint& p : set.points) {
    int beaten = 0;
    Eigen::Vector2d by(0, 0);
    for (const Eigen::Vector2d& s : d.feasible) {
      if (s.x() > p.F_imp * (1 + 1e-3) && s.y() < p.w_ii * (1 - 1e-3)) {
        if (!beaten++) by = s;
      }
    }
    INFO("front point (" << p.F_imp << ", " << p.w_ii << ") " << p.origin << " is dominated by "
                         << beaten << " samples, e.g. (" << by.x() << ", " << by.y() << ")");
    CHECK(beaten == 0);
  }
}

}  // namespace

TEST_CASE("optimizer: single-arm anchors agree with dense sampling of the stance space") {
  check_against_dense(false);
}

TEST_CASE("optimizer: dual-arm anchors agree with dense sampling of the stance space") {
  check_against_dense(true);
}

// The least-w_ii anchor must be lexicographic: on the single arm w_ii = 0 is reached by every
// posture with the contact point at the tool's centre of percussion about the wrist, so
// "min w_ii" alone ends anywhere on that set (it returned (F_imp 1.954, w_ii 0) while
// (3.2696, 0) is feasible), and the end of the front it returns is dominated.
TEST_CASE("optimizer: no feasible posture with w_ii = 0 has more F_imp than the w_ii anchor") {
  // The hand holds the saw at the tool origin, its centre of mass on the blade line at d:
  // an impulse perpendicular to the blade at distance d + I / (m d) from the wrist (the
  // centre of percussion) turns the tool about the wrist with no wrist impulse, so no joint
  // feels it, S has a null vector and w_ii = sqrt(det(S^T S)) = 0, whatever the posture.
  const Model& model = paper_model(false);
  const sawopt::ToolSpec& tool = model.problem().tool;
  REQUIRE(tool.blade.p_T_from.norm() == 0);
  REQUIRE(model.problem().arms[0].p_TG.norm() == 0);
  REQUIRE(tool.p_Tcom.y() == 0);
  const double d = tool.p_Tcom.x();
  const double s_star = (d + tool.inertia / (tool.mass * d)) / tool.blade.p_T_to.x();
  const sawopt::StanceSpace space(model);
  sawopt::StanceEvaluator ev(space, std::nullopt);
  std::vector<double> lo(4), hi(4), x(4);
  ev.bounds(lo.data(), hi.data());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  double F_best = 0;
  int feasible = 0;
  for (int k = 0; k < 20000; ++k) {
    for (int i = 0; i < 3; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
    x[3] = s_star;
    const sawopt::StanceValue& v = ev.evaluate(x.data(), 0, false);
    if (v.status != sawopt::EvalStatus::ok || v.g.maxCoeff() > 0) continue;
    ++feasible;
    CHECK(v.w_ii <= 1e-7);  // sqrt of a determinant that is 0 to rounding
    F_best = std::max(F_best, v.F_imp);
  }
  REQUIRE(feasible > 100);
  SolveOptions o;
  const ParetoSet set = sawopt::solve(model, o);
  REQUIRE(!set.points.empty());
  const ParetoPoint& least = set.points.front();
  INFO("w_ii anchor (" << least.F_imp << ", " << least.w_ii << "); at the centre of percussion s = "
                       << s_star << " a feasible posture has F_imp " << F_best << " with w_ii 0");
  CHECK(least.F_imp >= F_best * (1 - 1e-3));
}

TEST_CASE("optimizer: refinement never worsens the anchors") {
  // run_task keeps the best feasible of {global point, archive start, Ipopt's point}, and
  // ipopt_refine returns the best feasible iterate seen from its start. So with everything
  // else equal (seed, archive, global budget), more Ipopt iterations can only raise the F_imp
  // anchor and lower the w_ii anchor. refine_iterations = 0 still calls Ipopt but lets it
  // take no step (its start comes back), so it is the "no refinement" baseline. The epsilon
  // levels depend on the anchors, so only the anchors are compared point-wise.
  const Model& model = paper_model(false);
  std::vector<ParetoSet> sets;
  for (int iterations : {0, 3, 40}) {
    SolveOptions o = quick();
    o.refine_iterations = iterations;
    sets.push_back(sawopt::solve(model, o));
    check_front(model, sets.back());
  }
  // With no iterations Ipopt only reports that it stopped at once.
  for (const auto& outcome : sets[0].ipopt_outcomes) {
    const std::string& status = outcome.first;
    INFO(status << " x " << outcome.second);
    CHECK(status == "Maximum_Iterations_Exceeded");
  }
  auto anchor = [](const ParetoSet& s, const std::string& origin) -> const ParetoPoint* {
    for (const ParetoPoint& p : s.points)
      if (p.origin == origin) return &p;
    return nullptr;
  };
  for (size_t k = 1; k < sets.size(); ++k) {
    const ParetoSet &before = sets[k - 1], &after = sets[k];
    INFO("refinement step " << k << ": best F_imp " << std::setprecision(17)
                             << after.points.back().F_imp << " after, "
                             << before.points.back().F_imp << " before");
    // To the solvers' feasibility tolerance: this arm's best F_imp is the effective-mass
    // bound's, F_imp = speed x bound on a plateau of stances, and the hops from the top
    // (docs/model.md, "The front") end on the bound's row within that tolerance (measured:
    // 2e-10 relative either way), with or without refinement.
    CHECK(after.points.back().F_imp >= before.points.back().F_imp * (1 - 1e-9));
    // To the filter's rounding: the lexicographic anchor (best F_imp at the least w_ii, to
    // 1e-10) replaces a w_ii anchor it beats in F_imp by more than rounding.
    CHECK(after.points.front().w_ii <= before.points.front().w_ii + 1e-9);
    if (const ParetoPoint *a = anchor(after, "anchor F_imp"), *b = anchor(before, "anchor F_imp"); a && b)
      CHECK(a->F_imp >= b->F_imp);
    if (const ParetoPoint *a = anchor(after, "anchor w_ii"), *b = anchor(before, "anchor w_ii"); a && b)
      CHECK(a->w_ii <= b->w_ii);
  }
}

TEST_CASE("optimizer: at the default budgets, refinement costs at most 0.5 % of hypervolume") {
  // Point-wise (above) refinement can only help; the front as a whole is not point-wise
  // comparable, because the levels after the anchors are placed by the front found so far.
  // Measured against one common reference (as-published problems): dual arm equal (SLSQP's
  // polish in the global stage leaves Ipopt little to do); single arm 4.33397 refined
  // against 4.34844 unrefined (-0.33 %), where the unrefined run's levels happened to land
  // next to the effective-mass plateau's end, (30.4434, 0.4345), and the refined run's did
  // not; earlier code measured +0.01 %. A refinement that spoiled its subproblems would
  // cost far more than 0.5 %.
  for (bool dual : {false, true}) {
    CAPTURE(dual);
    const Model& model = paper_model(dual);
    SolveOptions o;
    o.refine_iterations = 0;
    const ParetoSet unrefined = sawopt::solve(model, o);
    const ParetoSet refined = sawopt::solve(model, SolveOptions{});
    check_front(model, unrefined);
    check_front(model, refined);
    const double w_ref = 1.1 * std::max(unrefined.points.back().w_ii, refined.points.back().w_ii);
    auto hv = [&](const ParetoSet& s) {
      std::vector<Eigen::Vector2d> pts;
      for (const ParetoPoint& p : s.points) pts.emplace_back(p.F_imp, p.w_ii);
      return sawopt::hypervolume(pts, Eigen::Vector2d(0, w_ref));
    };
    INFO("hypervolume: unrefined " << hv(unrefined) << ", refined " << hv(refined));
    CHECK(hv(refined) >= hv(unrefined) * (1 - 5e-3));
  }
}

// ---- determinism, time, cancel -------------------------------------------------------------

TEST_CASE("optimizer: the same seed gives bitwise the same front, whatever the thread count") {
  for (bool dual : {false, true}) {
    INFO((dual ? "dual arm" : "single arm"));
    const Model& model = paper_model(dual);
    SolveOptions o = quick(4);
    o.seed = 5;
    o.threads = 2;
    const ParetoSet a = sawopt::solve(model, o);
    const ParetoSet b = sawopt::solve(model, o);
    o.threads = 1;
    const ParetoSet c = sawopt::solve(model, o);
    REQUIRE(!a.points.empty());
    CHECK(identical(a, b));
    CHECK(identical(a, c));
    CHECK(a.evaluations == b.evaluations);
    CHECK(a.evaluations == c.evaluations);
    CHECK(c.threads == 1);
    CHECK(a.seed == 5);
  }
}

TEST_CASE("optimizer: a time limit is honoured and the points found are still feasible") {
  const Model& model = paper_model(true);
  // The default budgets take about 2 s on the dual arm (bench_pareto, 2 threads), and the
  // archive alone, 4000 x 4 stances on each of 4 branches, is 64000 evaluations: a solve that
  // ignored the limit could neither be cut short nor return within it.
  SolveOptions o;
  o.time_limit = 0.2;
  std::vector<double> reports;
  o.progress = [&](double f) { reports.push_back(f); };
  const auto t0 = std::chrono::steady_clock::now();
  const ParetoSet set = sawopt::solve(model, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The limit, plus at most one subproblem's stage to notice it (well under 0.5 s).
  CHECK(wall < 0.2 + 0.5);
  CHECK(set.wall_seconds <= wall);
  CHECK(set.status == SolveStatus::cut_short);
  // Cut short: progress never claims to be done.
  for (double f : reports) CHECK(f < 1.0);
  if (!set.points.empty()) {
    check_front(model, set);
  } else {
    CHECK(set.message == "stopped before any feasible posture was found");
  }
}

TEST_CASE("optimizer: the cancel flag stops a solve, before it starts or while it runs") {
  const Model& model = paper_model(true);
  {
    std::atomic<bool> cancel{true};
    SolveOptions o;
    o.cancel = &cancel;
    const auto t0 = std::chrono::steady_clock::now();
    const ParetoSet set = sawopt::solve(model, o);
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 1.0);
    CHECK(set.status == SolveStatus::cut_short);
    CHECK(set.points.empty());
    CHECK(set.message == "stopped before any feasible posture was found");
    // Stopped before the archives' first stance, and before every subproblem's first.
    CHECK(set.evaluations == 0);
  }
  {
    std::atomic<bool> cancel{false};
    SolveOptions o;
    o.cancel = &cancel;
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      cancel = true;
    });
    const auto t0 = std::chrono::steady_clock::now();
    const ParetoSet set = sawopt::solve(model, o);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stopper.join();
    CHECK(wall < 1.1);
    CHECK(set.status == SolveStatus::cut_short);
    if (!set.points.empty()) check_front(model, set);
  }
  {
    // From the progress callback (the calling thread), after the first report.
    std::atomic<bool> cancel{false};
    SolveOptions o = quick();
    o.cancel = &cancel;
    std::vector<double> reports;
    o.progress = [&](double f) {
      reports.push_back(f);
      if (reports.size() == 3) cancel = true;
    };
    const ParetoSet set = sawopt::solve(model, o);
    CHECK(set.status == SolveStatus::cut_short);
    if (!set.points.empty()) check_front(model, set);
    // No report after the cancel beyond the one in flight; none of them is 1.
    CHECK(reports.size() <= 4);
    for (double f : reports) CHECK(f < 1.0);
    // Against the same solve run to its end: the cut-short one did less work.
    const ParetoSet full = sawopt::solve(model, quick());
    CHECK(full.status == SolveStatus::ok);
    CHECK(set.evaluations < full.evaluations);
  }
}

TEST_CASE("optimizer: progress runs from 0 to 1, non-decreasing, on the calling thread") {
  const auto caller = std::this_thread::get_id();
  std::vector<double> reports;
  bool other_thread = false;
  SolveOptions o = quick(3);
  o.progress = [&](double f) {
    other_thread = other_thread || std::this_thread::get_id() != caller;
    reports.push_back(f);
  };
  const ParetoSet set = sawopt::solve(paper_model(false), o);
  CHECK(set.status == SolveStatus::ok);
  CHECK_FALSE(other_thread);
  REQUIRE(!reports.empty());
  CHECK(reports.back() == 1.0);
  for (size_t i = 0; i < reports.size(); ++i) {
    CHECK(reports[i] >= 0);
    CHECK(reports[i] <= 1);
    if (i > 0) CHECK(reports[i] >= reports[i - 1]);
  }
}

TEST_CASE("optimizer: an exception from the progress callback leaves solve() as it was thrown") {
  struct Stop : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  SolveOptions o = quick(3);
  int calls = 0;
  o.progress = [&](double) {
    if (++calls == 2) throw Stop("progress failed");
  };
  CHECK_THROWS_WITH_AS(sawopt::solve(paper_model(true), o), "progress failed", Stop);
}

// ---- infeasible problems -------------------------------------------------------------------

namespace {

// The paper's single arm with the workspace 5 m away: nothing reaches it.
sawopt::Problem out_of_reach() {
  sawopt::Problem p = sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json");
  p.task.workspace.x = {5.0, 6.0};
  return p;
}

const std::string kNoPosture =
    "no feasible posture: with the contact point in the workspace and the tool angle in its "
    "range, ";

}  // namespace

TEST_CASE("optimizer: a workspace out of reach is infeasible, and the message names the reach") {
  const Model model(out_of_reach());
  const ParetoSet set = sawopt::solve(model, quick());
  CHECK(set.status == SolveStatus::infeasible);
  CHECK(set.points.empty());
  INFO(set.message);
  const std::string reach = kNoPosture + "right: reach of its last two links cannot be met (least violation ";
  CHECK(set.message.rfind(reach, 0) == 0);
  CHECK(set.message.back() == ')');
  const json doc = sawopt::to_json(model, set);
  CHECK(doc.at("status") == "infeasible");
  CHECK(doc.at("message") == set.message);
  CHECK(doc.at("points").empty());
}

TEST_CASE("optimizer: joint limits that cannot be met are infeasible, and named") {
  // The wrist held at ulnar deviation [-0.63, -0.6] rad and the tool angle at [0.5, 0.52]:
  // phi_tool = (forearm angle) + q_wrist needs a forearm pointing about 1.1 rad up, which the
  // elbow cannot give with the contact point in the workspace. Everything is reachable;
  // only the limits conflict.
  sawopt::Problem p = sawopt::load_problem(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json");
  p.arms[0].joints[2].limits = {-0.63, -0.6};
  p.task.tool_angle = {0.5, 0.52};
  p.task.workspace.y = {-0.4, -0.3};
  const Model model(p);
  const ParetoSet set = sawopt::solve(model, quick());
  INFO(set.message);
  REQUIRE(set.status == SolveStatus::infeasible);
  CHECK(set.message.rfind(kNoPosture + "right/", 0) == 0);
  CHECK(set.message.find(": limits cannot be met (least violation ") != std::string::npos);
}

using sawopt::test::read_text;

TEST_CASE("optimizer: the CLI exits 3 on an infeasible problem, with the message on stderr") {
  const fs::path dir = fs::temp_directory_path() /
                       ("sawopt-test-pareto-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  json doc = json::parse(read_text(SAWOPT_SOURCE_DIR "/problems/paper-single-arm.json"));
  doc["task"]["workspace"]["x"] = {5.0, 6.0};
  const fs::path problem = dir / "far.json";
  std::ofstream(problem) << doc.dump(2);
  const fs::path out = dir / "front.json";
  const std::string cmd = std::string("'") + SAWOPT_CLI + "' solve '" + problem.string() +
                          "' --points 3 -q -o '" + out.string() + "' >'" +
                          (dir / "stdout").string() + "' 2>'" + (dir / "stderr").string() +
                          "' </dev/null";
  const int status = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 3);
  const std::string err = read_text(dir / "stderr");
  INFO(err);
  const std::string expected = "sawopt: " + problem.string() + ": " + kNoPosture +
                               "right: reach of its last two links cannot be met (least violation ";
  CHECK(err.rfind(expected, 0) == 0);
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(read_text(dir / "stdout").empty());
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// ---- option checks ----------------------------------------------------------------------

TEST_CASE("optimizer: every SolveOptions out of range is refused by name, word for word") {
  const Model& model = paper_model(false);
  auto message = [&](const std::function<void(SolveOptions&)>& change) {
    SolveOptions o = quick();
    change(o);
    try {
      sawopt::solve(model, o);
    } catch (const sawopt::ArgumentError& e) {
      return std::string(e.what());
    }
    return std::string("no ArgumentError");
  };
  CHECK(message([](SolveOptions& o) { o.points = 1; }) == "SolveOptions::points must be >= 2, got 1");
  CHECK(message([](SolveOptions& o) { o.points = -3; }) == "SolveOptions::points must be >= 2, got -3");
  CHECK(message([](SolveOptions& o) { o.threads = 0; }) == "SolveOptions::threads must be >= 1, got 0");
  CHECK(message([](SolveOptions& o) { o.time_limit = 0.0; }) ==
        "SolveOptions::time_limit must be > 0 and finite, got 0");
  CHECK(message([](SolveOptions& o) { o.time_limit = -1.5; }) ==
        "SolveOptions::time_limit must be > 0 and finite, got -1.5");
  CHECK(message([](SolveOptions& o) { o.time_limit = INFINITY; }) ==
        "SolveOptions::time_limit must be > 0 and finite, got inf");
  CHECK(message([](SolveOptions& o) { o.time_limit = NAN; }) ==
        "SolveOptions::time_limit must be > 0 and finite, got nan");
  CHECK(message([](SolveOptions& o) { o.archive_samples = -1; }) ==
        "SolveOptions::archive_samples must be >= 0, got -1");
  CHECK(message([](SolveOptions& o) { o.global_evaluations = 0; }) ==
        "SolveOptions::global_evaluations must be >= 1, got 0");
  CHECK(message([](SolveOptions& o) { o.polish_evaluations = -1; }) ==
        "SolveOptions::polish_evaluations must be >= 0, got -1");
  CHECK(message([](SolveOptions& o) { o.refine_iterations = -2; }) ==
        "SolveOptions::refine_iterations must be >= 0, got -2");
  CHECK(message([](SolveOptions& o) { o.max_effective_mass = 0.0; }) ==
        "SolveOptions::max_effective_mass must be > 0 and finite, got 0");
  CHECK(message([](SolveOptions& o) { o.max_effective_mass = NAN; }) ==
        "SolveOptions::max_effective_mass must be > 0 and finite, got nan");
  // The edges of each range are accepted (validate() alone: no solve needed).
  SolveOptions edge;
  edge.points = 2;
  edge.threads = 1;
  edge.archive_samples = 0;
  edge.global_evaluations = 1;
  edge.polish_evaluations = 0;
  edge.refine_iterations = 0;
  edge.time_limit = 1e-9;
  edge.max_effective_mass = 1e-9;
  CHECK_NOTHROW(edge.validate());
  CHECK_NOTHROW(SolveOptions{}.validate());
  // The check comes first: nothing else about the run can hide it.
  std::atomic<bool> cancel{true};
  SolveOptions o = quick();
  o.cancel = &cancel;
  o.points = 0;
  CHECK_THROWS_WITH_AS(sawopt::solve(model, o), "SolveOptions::points must be >= 2, got 0",
                       sawopt::ArgumentError);
}

TEST_CASE("optimizer: two points asked for, the least accepted, give a feasible front of two") {
  const ParetoSet set = sawopt::solve(paper_model(false), quick(2));
  REQUIRE(set.status == SolveStatus::ok);
  CHECK(set.points.size() == 2);
  check_front(paper_model(false), set);
}

// The optimizer's starts across a fold (docs/model.md, "The front") rest on this: where an
// arm's last two links fold, its two elbow branches meet, so one stance on either branch is
// nearly the same posture with nearly the same F_imp; away from the fold the two branches
// are distinct postures. Each stance is pushed onto the fold by Newton steps along the
// gradient of the arm's fold row (-1 + margin <= cos(elbow)) to that row = 0.
TEST_CASE("optimizer: at an arm's fold both elbow branches give nearly the same posture") {
  const Model& model = paper_model(false);
  const sawopt::StanceSpace space(model);
  REQUIRE(space.num_branches() == 2);
  sawopt::StanceEvaluator ev(space, std::nullopt);
  const int n = space.dimension(true);
  const int fold_row = 1;  // arm 0: -1 + margin <= cos(elbow)
  auto distance = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd q0, q1;
    double s0 = 0, s1 = 0;
    ev.posture(x, 0u, q0, s0);
    ev.posture(x, 1u, q1, s1);
    double d = std::abs(s0 - s1);
    for (int i = 0; i < q0.size(); ++i)
      d = std::max(d, std::abs(std::remainder(q0[i] - q1[i], 2 * std::numbers::pi)));
    return d;
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int attempt = 0; attempt < 200 && checked < 5; ++attempt) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i)
      x[i] = space.lower()[i] + (space.upper()[i] - space.lower()[i]) * unit(rng);
    const sawopt::StanceValue& start = ev.evaluate(x, 0u, false);
    // Stances well inside the reach annulus only: there the branches must differ.
    if (start.status != sawopt::EvalStatus::ok || start.g[fold_row] > -0.5 || start.g[0] > -0.5)
      continue;
    const double apart = distance(x);
    bool reached = false;
    for (int it = 0; it < 60 && !reached; ++it) {
      const sawopt::StanceValue& v = ev.evaluate(x, 0u, true);
      if (v.status != sawopt::EvalStatus::ok) break;
      const double row = v.g[fold_row];
      if (std::abs(row) < 1e-12) {
        reached = true;
        break;
      }
      const Eigen::VectorXd grad = v.d_g.row(fold_row).transpose();
      if (!(grad.squaredNorm() > 0)) break;
      // Undamped Newton overshoots into the unreachable core, where evaluate() fails: half steps there.
      Eigen::VectorXd next = x - row / grad.squaredNorm() * grad;
      for (int i = 0; i < n; ++i) next[i] = std::clamp(next[i], space.lower()[i], space.upper()[i]);
      for (int h = 0; h < 30; ++h) {
        const sawopt::StanceValue& t = ev.evaluate(next, 0u, false);
        if (t.status == sawopt::EvalStatus::ok && std::abs(t.g[fold_row]) < std::abs(row)) break;
        next = 0.5 * (x + next);
      }
      if ((next - x).norm() == 0) break;
      x = next;
    }
    if (!reached) continue;
    ++checked;
    CAPTURE(attempt);
    CHECK(apart > 0.05);
    // At the fold margin (cos(elbow) = -1 + kReachMargin) the elbows differ by about
    // 2 sqrt(2 kReachMargin) = 2.8e-3 rad, the joints that follow by as much.
    CHECK(distance(x) < 2e-2);
    const sawopt::StanceValue& on0 = ev.evaluate(x, 0u, false);
    const double F0 = on0.F_imp;
    const bool ok0 = on0.status == sawopt::EvalStatus::ok;
    const sawopt::StanceValue& on1 = ev.evaluate(x, 1u, false);
    REQUIRE(ok0);
    REQUIRE(on1.status == sawopt::EvalStatus::ok);
    CHECK(on1.F_imp == doctest::Approx(F0).epsilon(2e-2));
  }
  CHECK(checked >= 3);
}
