#include "sawopt/pareto.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <random>
#include <thread>

#include "parallel.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/nlp.hpp"
#include "sawopt/stance.hpp"
#include "stance_nlp.hpp"

namespace sawopt {

using detail::Goal;
using detail::StanceSubproblem;

double hypervolume(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& ref) {
  std::vector<Eigen::Vector2d> useful;
  for (const auto& p : points)
    if (p.x() > ref.x() && p.y() < ref.y()) useful.push_back(p);
  std::vector<int> front = non_dominated(useful);
  double hv = 0, F_prev = ref.x();
  for (int i : front) {  // F ascending, and so w ascending along a front
    hv += (useful[i].x() - F_prev) * (ref.y() - useful[i].y());
    F_prev = useful[i].x();
  }
  return hv;
}

std::vector<int> non_dominated(const std::vector<Eigen::Vector2d>& pts) {
  // p goes if some q dominates it strictly, or by more than rounding in one objective
  // while not worse by more than rounding in the other (near-duplicates from different
  // subproblems that meet on the same constraint). Of exact duplicates the first stays.
  const int n = static_cast<int>(pts.size());
  auto tol = [](double a, double b) { return 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); };
  std::vector<int> kept;
  for (int p = 0; p < n; ++p) {
    bool dominated = false;
    for (int q = 0; q < n && !dominated; ++q) {
      if (q == p) continue;
      const double Fp = pts[p].x(), wp = pts[p].y(), Fq = pts[q].x(), wq = pts[q].y();
      const double tF = tol(Fp, Fq), tw = tol(wp, wq);
      const bool strict = Fq >= Fp && wq <= wp && (Fq > Fp || wq < wp);
      const bool nearly = Fq >= Fp - tF && wq <= wp + tw && (Fq > Fp + tF || wq < wp - tw);
      const bool duplicate_earlier = Fq == Fp && wq == wp && q < p;
      dominated = strict || nearly || duplicate_earlier;
    }
    if (!dominated) kept.push_back(p);
  }
  std::stable_sort(kept.begin(), kept.end(), [&](int a, int b) { return pts[a].x() < pts[b].x(); });
  return kept;
}

namespace {

struct Sample {
  std::vector<double> x;
  double F = 0, w = 0;
};

// Feasible random stances of one branch, and the least-violating one seen.
struct Archive {
  std::vector<Sample> feasible;
  std::vector<double> least_violating;
  double least_violation = std::numeric_limits<double>::infinity();
  int least_constraint = -1;
  long evaluations = 0;
};

double max_violation(const Eigen::VectorXd& g, int* which) {
  int idx = 0;
  const double v = g.maxCoeff(&idx);
  if (which) *which = idx;
  return v;
}

Archive build_archive(StanceEvaluator& ev, unsigned branch, int samples, std::uint64_t seed,
                      const StopCondition& stop) {
  Archive ar;
  const int n = ev.dimension();
  std::vector<double> lo(n), hi(n), x(n);
  ev.bounds(lo.data(), hi.data());
  std::mt19937_64 rng(seed * 1000003u + branch);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < samples; ++k) {
    if ((k & 255) == 0 && stop.reached()) break;
    for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * unit(rng);
    const StanceValue& v = ev.evaluate(x.data(), branch, false);
    ++ar.evaluations;
    int which = 0;
    const double viol = v.status == EvalStatus::ok ? max_violation(v.g, &which) : 1.0;
    if (viol <= 0) {
      ar.feasible.push_back({x, v.F_imp, v.w_ii});
    } else if (viol < ar.least_violation) {
      ar.least_violation = viol;
      ar.least_violating = x;
      ar.least_constraint = which;
    }
  }
  if (!ar.feasible.empty()) ar.least_violation = 0;
  return ar;
}

// The archive's best start for "goal s.t. bound", or null.
const Sample* best_start(const Archive& ar, Goal goal, double bound) {
  const Sample* best = nullptr;
  for (const Sample& s : ar.feasible) {
    if (goal == Goal::max_F_imp) {
      if (s.w > bound) continue;
      if (!best || s.F > best->F) best = &s;
    } else {
      if (s.F < bound) continue;
      if (!best || s.w < best->w) best = &s;
    }
  }
  if (!best && goal == Goal::max_F_imp) {  // nothing below the level: the least w_ii
    for (const Sample& s : ar.feasible)
      if (!best || s.w < best->w) best = &s;
  }
  return best;
}

// Weight of the constraint excess in DIRECT's penalised objective; the objectives are
// scaled to about 1, and so are the constraints (radians, cosines, relative mass).
constexpr double kPenaltyWeight = 10.0;
// A stance counts as feasible when every constraint is at most this (radians, cosines).
constexpr double kFeasibility = 1e-10;

struct Task {
  Goal goal;
  unsigned branch;
  double bound;
  int level;  // -1: F anchor, -2: w anchor, k >= 1: epsilon level k
};

struct TaskResult {
  bool found = false;
  std::vector<double> x;
  double F = 0, w = 0;
  long evaluations = 0;
  std::string nlopt_status, ipopt_status;
  std::vector<std::string> nlopt_statuses;  // every branch's, after run_subproblems
  bool cut_short = false;
};

// The global stage of one subproblem on one branch: NLopt's DIRECT-L on the exact penalty,
// and the archive's best start; the better feasible of the two (or, if neither is
// feasible, DIRECT's least-penalised point as a start for the refinement).
TaskResult global_stage(StanceEvaluator& ev, const Task& t, const Archive& ar, double F_scale,
                        double w_scale, const SolveOptions& opt, const StopCondition& stop) {
  TaskResult r;
  if (stop.reached()) {
    r.cut_short = true;
    return r;
  }
  StanceSubproblem prob(ev, t.branch, t.goal, t.bound, F_scale, w_scale);
  const int n = prob.dimension();
  std::vector<double> g(prob.num_constraints());
  double best_f = INFINITY;
  auto consider = [&](const std::vector<double>& x) {
    const double f = prob.evaluate(x.data(), g.data(), nullptr, nullptr);
    ++r.evaluations;
    if (*std::max_element(g.begin(), g.end()) <= kFeasibility && f < best_f) {
      best_f = f;
      r.x = x;
      r.found = true;
    }
  };
  GlobalOptions go;
  go.algorithm = "GN_DIRECT_L";
  go.max_evaluations = opt.global_evaluations * n;
  go.stop = stop;
  detail::PenaltyProblem penalized(prob, kPenaltyWeight, kFeasibility);
  const NlpResult global = nlopt_global(penalized, go);
  r.evaluations += global.evaluations;
  r.nlopt_status = global.status;
  r.cut_short |= global.cut_short;
  if (!penalized.best_feasible().empty()) consider(penalized.best_feasible());
  if (const Sample* s = best_start(ar, t.goal, t.bound)) consider(s->x);
  if (!r.found) {
    r.x = global.x;
    return r;
  }
  const StanceValue& v = ev.evaluate(r.x.data(), t.branch, false);
  r.F = v.F_imp;
  r.w = v.w_ii;
  return r;
}

// Ipopt from the global stage's point; keeps the better feasible of start and result, so
// refinement never makes a subproblem's answer worse.
void refine_stage(StanceEvaluator& ev, const Task& t, double F_scale, double w_scale,
                  const SolveOptions& opt, const StopCondition& stop, TaskResult& r) {
  if (stop.reached()) {
    r.cut_short = true;
    return;
  }
  StanceSubproblem prob(ev, t.branch, t.goal, t.bound, F_scale, w_scale);
  const int n = prob.dimension();
  std::vector<double> g(prob.num_constraints());
  RefineOptions ro;
  ro.stop = stop;
  ro.max_iterations = opt.refine_iterations;
  ro.feasibility_tolerance = kFeasibility;
  const NlpResult refined = ipopt_refine(prob, r.x, ro);
  r.evaluations += refined.evaluations;
  r.ipopt_status = refined.status;
  r.cut_short |= refined.cut_short;
  // Ipopt may end a hair outside a bound: clip to the box, then re-check.
  std::vector<double> lo(n), hi(n), x = refined.x;
  prob.bounds(lo.data(), hi.data());
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
  const double f_new = prob.evaluate(x.data(), g.data(), nullptr, nullptr);
  const bool new_ok = *std::max_element(g.begin(), g.end()) <= kFeasibility;
  double f_old = INFINITY;
  if (r.found) {
    f_old = prob.evaluate(r.x.data(), g.data(), nullptr, nullptr);
    if (*std::max_element(g.begin(), g.end()) > kFeasibility) f_old = INFINITY;
  }
  r.evaluations += 2;
  if (new_ok && f_new <= f_old) {
    r.x = x;
    r.found = true;
  }
  if (!r.found) return;
  const StanceValue& v = ev.evaluate(r.x.data(), t.branch, false);
  r.F = v.F_imp;
  r.w = v.w_ii;
}

// All branches of a set of subproblems: the global stage on every (subproblem, branch),
// then the refinement of each subproblem's best branch. Returns one result per subproblem.
std::vector<TaskResult> run_subproblems(std::vector<Task> subproblems, int branches,
                                        std::vector<StanceEvaluator>& evaluators,
                                        const std::vector<Archive>& archives, double F_scale,
                                        double w_scale, const SolveOptions& opt,
                                        const StopCondition& stop, std::vector<Task>& chosen,
                                        const std::function<void(int)>& report) {
  const int ns = static_cast<int>(subproblems.size());
  std::vector<TaskResult> global(static_cast<size_t>(ns) * branches);
  detail::parallel_for(ns * branches, static_cast<int>(evaluators.size()), [&](int i, int thread) {
    Task t = subproblems[i / branches];
    t.branch = static_cast<unsigned>(i % branches);
    global[i] = global_stage(evaluators[thread], t, archives[t.branch], F_scale, w_scale, opt, stop);
  });
  std::vector<TaskResult> out(ns);
  chosen = subproblems;
  for (int k = 0; k < ns; ++k) {
    int best = -1;
    long evaluations = 0;
    for (int b = 0; b < branches; ++b) {
      const TaskResult& r = global[k * branches + b];
      evaluations += r.evaluations;
      if (!r.found) continue;
      if (best < 0) { best = b; continue; }
      const TaskResult& c = global[k * branches + best];
      if (subproblems[k].goal == Goal::max_F_imp ? r.F > c.F : r.w < c.w) best = b;
    }
    if (best < 0) best = 0;  // nothing feasible: refine branch 0 from DIRECT's point
    out[k] = global[k * branches + best];
    out[k].evaluations = evaluations;
    chosen[k].branch = static_cast<unsigned>(best);
    for (int b = 0; b < branches; ++b) {
      const TaskResult& r = global[k * branches + b];
      if (!r.nlopt_status.empty()) out[k].nlopt_statuses.push_back(r.nlopt_status);
      out[k].cut_short |= r.cut_short;
    }
  }
  detail::parallel_for(ns, static_cast<int>(evaluators.size()), [&](int k, int thread) {
    refine_stage(evaluators[thread], chosen[k], F_scale, w_scale, opt, stop, out[k]);
    report(thread);
  });
  return out;
}

}  // namespace

ParetoSet solve(const Model& model, const SolveOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  ParetoSet out;
  out.seed = opt.seed;
  StopCondition stop;
  stop.cancel = opt.cancel;
  if (opt.time_limit) {
    stop.deadline = t0 + std::chrono::duration_cast<clock::duration>(
                             std::chrono::duration<double>(*opt.time_limit));
  }

  const StanceSpace space(model, opt.max_effective_mass);
  const int dim = space.dimension(true);
  const int branches = space.num_branches();
  const int threads = std::max(1, opt.threads);
  out.threads = threads;
  out.branches = branches;
  std::vector<StanceEvaluator> evaluators;
  for (int i = 0; i < threads; ++i) evaluators.emplace_back(space, std::nullopt);

  const int tasks_total = branches + 4 + std::max(0, opt.points - 2);
  std::atomic<int> tasks_done{0};
  auto report = [&](int thread) {
    ++tasks_done;
    if (thread == 0 && opt.progress) opt.progress(double(tasks_done) / tasks_total);
  };

  // ---- 1. archives of random stances, per branch ------------------------------------------
  std::vector<Archive> archives(branches);
  detail::parallel_for(branches, threads, [&](int b, int thread) {
    archives[b] = build_archive(evaluators[thread], static_cast<unsigned>(b),
                                opt.archive_samples * dim, opt.seed, stop);
    report(thread);
  });
  double F_scale = 0, w_scale = 0;
  for (const Archive& ar : archives) {
    out.evaluations += ar.evaluations;
    for (const Sample& s : ar.feasible) {
      F_scale = std::max(F_scale, s.F);
      w_scale = std::max(w_scale, s.w);
    }
  }
  if (F_scale <= 0) F_scale = model.impulse_numerator() * model.problem().tool.mass;
  if (w_scale <= 0) w_scale = 1;

  auto collect = [&](const TaskResult& r) {
    out.evaluations += r.evaluations;
    for (const std::string& st : r.nlopt_statuses) ++out.nlopt_outcomes[st];
    if (!r.ipopt_status.empty()) ++out.ipopt_outcomes[r.ipopt_status];
    if (r.cut_short) out.status = SolveStatus::cut_short;
  };

  // ---- 2. anchors: best F_imp alone, least w_ii alone, on every branch ------------------
  const std::function<void(int)> report_fn = report;
  std::vector<Task> anchor_tasks = {{Goal::max_F_imp, 0u, INFINITY, -1},
                                    {Goal::min_w_ii, 0u, -INFINITY, -2}};
  std::vector<Task> anchor_chosen;
  std::vector<TaskResult> anchor_results =
      run_subproblems(anchor_tasks, branches, evaluators, archives, F_scale, w_scale, opt, stop,
                      anchor_chosen, report_fn);
  anchor_tasks = anchor_chosen;

  struct Found {
    TaskResult r;
    Task t;
  };
  std::vector<Found> found;
  const Found* F_anchor = nullptr;
  const Found* w_anchor = nullptr;
  found.reserve(anchor_tasks.size() * (1 + opt.points));
  for (size_t i = 0; i < anchor_tasks.size(); ++i) {
    collect(anchor_results[i]);
    if (anchor_results[i].found) found.push_back({anchor_results[i], anchor_tasks[i]});
  }
  for (const Found& f : found) {
    if (f.t.level == -1 && (!F_anchor || f.r.F > F_anchor->r.F)) F_anchor = &f;
    if (f.t.level == -2 && (!w_anchor || f.r.w < w_anchor->r.w)) w_anchor = &f;
  }

  if (!F_anchor || !w_anchor) {
    out.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    if (out.status == SolveStatus::cut_short) {
      out.message = "stopped before any feasible posture was found";
      return out;
    }
    // Name the constraint group that cannot be met, from the least-violating stance seen.
    const Archive* least = nullptr;
    for (const Archive& ar : archives)
      if (!least || ar.least_violation < least->least_violation) least = &ar;
    out.status = SolveStatus::infeasible;
    out.message = "no feasible posture: with the contact point in the workspace and the tool "
                  "angle in its range, ";
    if (least && least->least_constraint >= 0) {
      out.message += space.constraint_name(least->least_constraint) +
                     " cannot be met (least violation " +
                     std::to_string(least->least_violation) + ")";
    } else {
      out.message += "no posture could be evaluated";
    }
    return out;
  }

  // ---- 3. epsilon levels of w_ii between the anchors --------------------------------------
  const double w_lo = w_anchor->r.w, w_hi = F_anchor->r.w;
  std::vector<Task> eps_tasks;
  const int levels = std::max(0, opt.points - 2);
  if (w_hi > w_lo) {
    for (int k = 1; k <= levels; ++k) {
      const double eps = w_lo + (w_hi - w_lo) * k / (levels + 1);
      eps_tasks.push_back({Goal::max_F_imp, 0u, eps, k});
    }
  }
  // Lexicographic anchors: the best F_imp at the least w_ii, and the least w_ii at the best
  // F_imp (many stances may share one anchor value: e.g. w_ii = 0 for one arm hit at the
  // saw's centre of percussion about the wrist). The filter then drops the weaker anchor.
  eps_tasks.push_back({Goal::max_F_imp, 0u, w_lo + std::max(1e-9 * std::abs(w_lo), 1e-12), -3});
  eps_tasks.push_back({Goal::min_w_ii, 0u, F_anchor->r.F * (1 - 1e-9), -4});
  std::vector<Task> eps_chosen;
  std::vector<TaskResult> eps_results =
      run_subproblems(eps_tasks, branches, evaluators, archives, F_scale, w_scale, opt, stop,
                      eps_chosen, report_fn);
  eps_tasks = eps_chosen;
  for (size_t i = 0; i < eps_tasks.size(); ++i) {
    collect(eps_results[i]);
    if (eps_results[i].found) found.push_back({eps_results[i], eps_tasks[i]});
  }
  // One point per subproblem: the best over the elbow branches.
  std::vector<const Found*> chosen;
  for (const Found& f : found) {
    auto same = std::find_if(chosen.begin(), chosen.end(),
                             [&](const Found* c) { return c->t.level == f.t.level; });
    const bool better_w = f.t.goal == Goal::min_w_ii;
    if (same == chosen.end()) {
      chosen.push_back(&f);
    } else if (better_w ? f.r.w < (*same)->r.w : f.r.F > (*same)->r.F) {
      *same = &f;
    }
  }

  // ---- 4. verify every point through evaluate(), then the non-dominance filter ----------
  Workspace ws(model);
  StanceEvaluator& ev = evaluators[0];
  std::vector<ParetoPoint> candidates;
  std::vector<Eigen::Vector2d> objectives;
  for (const Found* fp : chosen) {
    const Found& f = *fp;
    ParetoPoint p;
    ev.posture(f.r.x.data(), f.t.branch, p.q, p.blade);
    const Evaluation& e = evaluate(model, ws, p.q, p.blade);
    if (e.status != EvalStatus::ok || !violations(model, e, p.q).empty()) continue;
    p.F_imp = e.F_imp;
    p.w_ii = e.w_ii;
    p.p_WC = e.p_WC;
    p.tool_angle = e.tool_angle;
    p.branch = f.t.branch;
    p.origin = f.t.level == -1   ? "anchor F_imp"
               : f.t.level == -2 ? "anchor w_ii"
               : f.t.level == -3 ? "anchor w_ii, then best F_imp"
               : f.t.level == -4 ? "anchor F_imp, then least w_ii"
                                 : "eps " + std::to_string(f.t.level);
    objectives.emplace_back(p.F_imp, p.w_ii);
    candidates.push_back(std::move(p));
  }
  for (int i : non_dominated(objectives)) out.points.push_back(candidates[i]);

  if (!out.points.empty()) {
    const ParetoPoint& lo = out.points.front();  // least F_imp, least w_ii
    const ParetoPoint& hi = out.points.back();   // most F_imp, most w_ii
    out.ideal = {hi.F_imp, lo.w_ii};
    out.nadir = {lo.F_imp, hi.w_ii};
    // Reference: no impulse at all, and 10 % beyond the worst w_ii of the front.
    out.reference = {0.0, hi.w_ii + 0.1 * std::max(hi.w_ii - lo.w_ii, 1e-3 * hi.w_ii)};
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : out.points) pts.emplace_back(p.F_imp, p.w_ii);
    out.hypervolume = hypervolume(pts, out.reference);
    // Knee: least sum of the normalised distances to the ideal (the point farthest from
    // the line through the two anchors).
    const double dF = std::max(out.ideal.x() - out.nadir.x(), 1e-300);
    const double dw = std::max(out.nadir.y() - out.ideal.y(), 1e-300);
    double best = INFINITY;
    for (size_t i = 0; i < out.points.size(); ++i) {
      const double score = (out.ideal.x() - out.points[i].F_imp) / dF +
                           (out.points[i].w_ii - out.ideal.y()) / dw;
      if (score < best) {
        best = score;
        out.knee = static_cast<int>(i);
      }
    }
  }
  if (opt.progress) opt.progress(1.0);
  out.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return out;
}

}  // namespace sawopt
