#include "sawopt/workspace_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "parallel.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/nlp.hpp"
#include "sawopt/stance.hpp"
#include "stance_nlp.hpp"

namespace sawopt {

using detail::Goal;
using detail::StanceSubproblem;

namespace {

constexpr double kGridSpacing = 0.01;  // m, the default
constexpr double kFeasible = 1e-10;

struct Answer {
  bool found = false;
  std::vector<double> x;
  unsigned branch = 0;
  double F = 0, w = 0;
};

bool feasible(const StanceValue& v) {
  return v.status == EvalStatus::ok && v.g.maxCoeff() <= kFeasible;
}

// Offers stance x on `branch`: keeps it in `best_F` / `least_w` when it beats them.
void offer(StanceEvaluator& ev, const std::vector<double>& x, unsigned branch, Answer& best_F,
           Answer& least_w, long& evaluations) {
  const StanceValue& v = ev.evaluate(x.data(), branch, false);
  ++evaluations;
  if (!feasible(v)) return;
  if (!best_F.found || v.F_imp > best_F.F) best_F = {true, x, branch, v.F_imp, v.w_ii};
  if (!least_w.found || v.w_ii < least_w.w) least_w = {true, x, branch, v.F_imp, v.w_ii};
}

void refine(StanceEvaluator& ev, Goal goal, Answer& a, long& evaluations) {
  if (!a.found) return;
  const double F_scale = std::max(a.F, 1e-12), w_scale = std::max(a.w, 1e-12);
  StanceSubproblem prob(ev, a.branch, goal, goal == Goal::max_F_imp ? INFINITY : -INFINITY,
                        F_scale, w_scale);
  GlobalOptions go;
  go.algorithm = "LD_SLSQP";
  go.x0 = a.x;
  go.max_evaluations = 100;
  go.feasibility_tolerance = kFeasible;
  const NlpResult r = nlopt_global(prob, go);
  evaluations += r.evaluations;
  if (!r.feasible) return;
  const StanceValue& v = ev.evaluate(r.x.data(), a.branch, false);
  ++evaluations;
  if (!feasible(v)) return;
  if (goal == Goal::max_F_imp ? v.F_imp > a.F : v.w_ii < a.w) {
    a = {true, r.x, a.branch, v.F_imp, v.w_ii};
  }
}

ParetoPoint to_point(StanceEvaluator& ev, const Model& model, Workspace& ws, const Answer& a) {
  ParetoPoint p;
  ev.posture(a.x.data(), a.branch, p.q, p.blade);
  const Evaluation& e = evaluate(model, ws, p.q, p.blade);
  p.F_imp = e.F_imp;
  p.w_ii = e.w_ii;
  p.p_WC = e.p_WC;
  p.tool_angle = e.tool_angle;
  p.branch = a.branch;
  return p;
}

bool verified(const Model& model, Workspace& ws, const ParetoPoint& p) {
  const Evaluation& e = evaluate(model, ws, p.q, p.blade);
  return e.status == EvalStatus::ok && violations(model, e, p.q).empty();
}

// One cell: a lattice of starts on every branch (plus the neighbour's answers, which are
// updated to this cell's), then SLSQP for each goal. `seed` fixes the redundant joints' draws.
void solve_cell(StanceEvaluator& ev, Workspace& ws, const Model& model, const MapOptions& opt,
                std::uint64_t seed, MapCell& cell, Answer& prev_F, Answer& prev_w,
                long& evals) {
  ev.set_fixed_contact(cell.p_WC);
  const int n = ev.dimension();
  std::vector<double> lo(n), hi(n), x(n);
  ev.bounds(lo.data(), hi.data());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Answer best_F, least_w;
  for (int b = 0; b < ev.space().num_branches(); ++b) {
    for (int i = 0; i < opt.phi_samples; ++i) {
      for (int j = 0; j < opt.blade_samples; ++j) {
        x[0] = lo[0] + (hi[0] - lo[0]) * (i + 0.5) / opt.phi_samples;
        x[1] = opt.blade_samples == 1 ? 0.5 : lo[1] + (hi[1] - lo[1]) * j / (opt.blade_samples - 1);
        for (int k = 2; k < n; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * unit(rng);
        offer(ev, x, static_cast<unsigned>(b), best_F, least_w, evals);
      }
    }
  }
  // The left neighbour's answers are refined separately from the lattice's best: a
  // neighbour's start can look better here and still lead SLSQP into a worse optimum.
  Answer near_F, near_w;
  if (prev_F.found) offer(ev, prev_F.x, prev_F.branch, near_F, near_w, evals);
  if (prev_w.found) offer(ev, prev_w.x, prev_w.branch, near_F, near_w, evals);
  refine(ev, Goal::max_F_imp, best_F, evals);
  refine(ev, Goal::min_w_ii, least_w, evals);
  refine(ev, Goal::max_F_imp, near_F, evals);
  refine(ev, Goal::min_w_ii, near_w, evals);
  if (near_F.found && (!best_F.found || near_F.F > best_F.F)) best_F = near_F;
  if (near_w.found && (!least_w.found || near_w.w < least_w.w)) least_w = near_w;
  cell.computed = true;
  prev_F = best_F;
  prev_w = least_w;
  if (!best_F.found) return;
  cell.best_F_imp = to_point(ev, model, ws, best_F);
  cell.least_w_ii = to_point(ev, model, ws, least_w);
  cell.reachable = verified(model, ws, cell.best_F_imp) && verified(model, ws, cell.least_w_ii);
}

}  // namespace

MapCell best_stances_at(const Model& model, const Eigen::Vector2d& p_WC, const MapOptions& opt) {
  const StanceSpace space(model, opt.max_effective_mass);
  StanceEvaluator ev(space, p_WC);
  Workspace ws(model);
  MapCell cell;
  cell.p_WC = p_WC;
  Answer prev_F, prev_w;
  long evals = 0;
  solve_cell(ev, ws, model, opt, 1, cell, prev_F, prev_w, evals);
  return cell;
}

WorkspaceMap map_workspace(const Model& model, const MapOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const StanceSpace space(model, opt.max_effective_mass);
  WorkspaceMap map;
  map.lower = {space.lower()[0], space.lower()[1]};
  map.upper = {space.upper()[0], space.upper()[1]};
  auto points = [](double lo, double hi) {
    return std::max(1, static_cast<int>(std::lround((hi - lo) / kGridSpacing)) + 1);
  };
  map.nx = opt.nx.value_or(points(map.lower.x(), map.upper.x()));
  map.ny = opt.ny.value_or(points(map.lower.y(), map.upper.y()));
  if (map.nx < 1 || map.ny < 1) {
    throw InputError("--grid", "", "the grid needs at least 1 x 1 points");
  }
  StopCondition stop;
  stop.cancel = opt.cancel;
  if (opt.time_limit) {
    stop.deadline = t0 + std::chrono::duration_cast<clock::duration>(
                             std::chrono::duration<double>(*opt.time_limit));
  }
  auto coordinate = [](double lo, double hi, int i, int n) {
    return n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1);
  };
  map.cells.resize(static_cast<size_t>(map.nx) * map.ny);
  const int threads = std::max(1, opt.threads);
  std::vector<StanceEvaluator> evaluators;
  std::vector<Workspace> workspaces;
  for (int i = 0; i < threads; ++i) {
    evaluators.emplace_back(space, Eigen::Vector2d::Zero());
    workspaces.emplace_back(model);
  }
  std::vector<long> evaluations(threads, 0);
  std::atomic<int> rows_done{0};

  // A row per task, cells left to right, each warm-started from its left neighbour: the
  // result depends only on the row, so it is the same for any thread count.
  detail::parallel_for(map.ny, threads, [&](int iy, int thread) {
    Answer prev_F, prev_w;
    for (int ix = 0; ix < map.nx; ++ix) {
      MapCell& cell = map.cells[static_cast<size_t>(iy) * map.nx + ix];
      cell.ix = ix;
      cell.iy = iy;
      cell.p_WC = {coordinate(map.lower.x(), map.upper.x(), ix, map.nx),
                   coordinate(map.lower.y(), map.upper.y(), iy, map.ny)};
      if (stop.reached()) continue;
      solve_cell(evaluators[thread], workspaces[thread], model, opt,
                 1000003u * static_cast<unsigned>(iy) + ix, cell, prev_F, prev_w,
                 evaluations[thread]);
    }
    ++rows_done;
    if (thread == 0 && opt.progress) opt.progress(double(rows_done) / map.ny);
  });
  for (long e : evaluations) map.evaluations += e;
  for (const MapCell& c : map.cells) map.cut_short |= !c.computed;

  // The optimal sawing region (rule in the header).
  double F_min = INFINITY, F_max = -INFINITY, w_min = INFINITY, w_max = -INFINITY;
  for (const MapCell& c : map.cells) {
    if (!c.reachable) continue;
    F_min = std::min(F_min, c.best_F_imp.F_imp);
    F_max = std::max(F_max, c.best_F_imp.F_imp);
    w_min = std::min(w_min, c.least_w_ii.w_ii);
    w_max = std::max(w_max, c.least_w_ii.w_ii);
  }
  map.best_score = 0;
  for (MapCell& c : map.cells) {
    if (!c.reachable) continue;
    const double f = F_max > F_min ? (c.best_F_imp.F_imp - F_min) / (F_max - F_min) : 1.0;
    const double u = w_max > w_min ? (w_max - c.least_w_ii.w_ii) / (w_max - w_min) : 1.0;
    c.score = 0.5 * (f + u);
    map.best_score = std::max(map.best_score, c.score);
  }
  for (MapCell& c : map.cells) c.optimal = c.reachable && c.score >= map.best_score - kRegionTolerance;
  if (opt.progress) opt.progress(1.0);
  map.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return map;
}

}  // namespace sawopt
