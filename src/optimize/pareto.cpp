#include "sawopt/pareto.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <random>

#include "optimize/front_levels.hpp"
#include "optimize/parallel.hpp"
#include "optimize/pipeline.hpp"
#include "optimize/stance_nlp.hpp"
#include "physics/check.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/nlp.hpp"
#include "sawopt/stance.hpp"

namespace sawopt {

using detail::Goal;
using detail::kFeasibility;
using detail::StanceSubproblem;

namespace {

[[noreturn]] void bad_option(const std::string& message) { throw ArgumentError(message); }

std::string number(double value) { return detail::format_number(value); }

}  // namespace

void SolveOptions::validate() const {
  if (points < 2) bad_option("SolveOptions::points must be >= 2, got " + std::to_string(points));
  if (threads < 1) bad_option("SolveOptions::threads must be >= 1, got " + std::to_string(threads));
  if (time_limit && !(std::isfinite(*time_limit) && *time_limit > 0))
    bad_option("SolveOptions::time_limit must be > 0 and finite, got " + number(*time_limit));
  if (archive_samples < 0)
    bad_option("SolveOptions::archive_samples must be >= 0, got " + std::to_string(archive_samples));
  if (global_evaluations < 1)
    bad_option("SolveOptions::global_evaluations must be >= 1, got " +
               std::to_string(global_evaluations));
  if (polish_evaluations < 0)
    bad_option("SolveOptions::polish_evaluations must be >= 0, got " +
               std::to_string(polish_evaluations));
  if (refine_iterations < 0)
    bad_option("SolveOptions::refine_iterations must be >= 0, got " +
               std::to_string(refine_iterations));
  if (max_effective_mass && !(std::isfinite(*max_effective_mass) && *max_effective_mass > 0))
    bad_option("SolveOptions::max_effective_mass must be > 0 and finite, got " +
               number(*max_effective_mass));
}

ParetoPoint point_at(const Model& model, Data& data, const Eigen::VectorXd& q, double s,
                     unsigned branch) {
  const Evaluation& e = evaluate(model, data, q, s);
  ParetoPoint p;
  p.q = q;
  p.blade = s;
  p.branch = branch;
  p.p_WC = e.p_WC;
  p.tool_angle = e.tool_angle;
  if (e.status != EvalStatus::ok) return p;
  p.F_imp = e.F_imp;
  p.w_ii = e.w_ii;
  p.worst_joint_share = e.worst_joint_share;
  p.peak_rate_ratio = e.stroke.computed ? e.stroke.peak_rate_ratio : 0.0;
  return p;
}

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
  // feasible's indices by F_imp descending and by w_ii ascending (diverse_starts).
  std::vector<int> by_F, by_w;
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
  const int rate_rows = kConstraintsPerArm * ev.space().model().num_arms();
  std::mt19937_64 rng(seed * 1000003u + branch);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < samples; ++k) {
    if ((k & 255) == 0 && stop.reached()) break;
    for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * unit(rng);
    const StanceValue* v = &ev.evaluate(x.data(), branch, false);
    ++ar.evaluations;
    // A posture within its bounds whose random stroke rates break a rate row: its least-peak
    // stroke instead (fit_stroke), which makes the stroke if any rates can.
    if (v->status == EvalStatus::ok && v->g.maxCoeff() > 0 &&
        v->g.head(rate_rows).maxCoeff() <= 0 && v->g[v->g.size() - 1] <= 0 &&
        ev.fit_stroke(x.data(), branch)) {
      v = &ev.evaluate(x.data(), branch, false);
      ++ar.evaluations;
    }
    int which = 0;
    const double viol = v->status == EvalStatus::ok ? max_violation(v->g, &which) : 1.0;
    if (viol <= 0) {
      ar.feasible.push_back({x, v->F_imp, v->w_ii});
    } else if (viol < ar.least_violation) {
      ar.least_violation = viol;
      ar.least_violating = x;
      ar.least_constraint = which;
    }
  }
  if (!ar.feasible.empty()) ar.least_violation = 0;
  ar.by_F.resize(ar.feasible.size());
  for (std::size_t i = 0; i < ar.by_F.size(); ++i) ar.by_F[i] = static_cast<int>(i);
  ar.by_w = ar.by_F;
  // Stable sorts on the archive's order: the same starts whatever the thread count.
  std::stable_sort(ar.by_F.begin(), ar.by_F.end(),
                   [&](int a, int b) { return ar.feasible[a].F > ar.feasible[b].F; });
  std::stable_sort(ar.by_w.begin(), ar.by_w.end(),
                   [&](int a, int b) { return ar.feasible[a].w < ar.feasible[b].w; });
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

// The weight of the tie-breaker (w_ii / w_scale)^2 against F_imp / F_scale in the
// lexicographic anchor at the best F_imp (Solver::lexicographic_F_anchor).
constexpr double kTieBreak = 1e-3;

// Subproblem levels: the anchors and lexicographic anchors are negative, eps levels >= 1.
constexpr int kAnchorF = -1, kAnchorW = -2, kLexW = -3, kLexF = -4, kLexFBack = -5, kClimbF = -6,
              kDescendW = -7, kMarchF = -8, kHopF = -9;
// The local stages' budgets of the steps that refine an anchor (Solver::climb_ends).
constexpr int kClimbBudget = 5;

struct Task {
  Goal goal;
  unsigned branch;
  double bound;
  int level;  // kAnchorF ... kLexFBack, or k >= 1: level k
  // Starts from the front found so far (its points next to this task's level), each on
  // its own branch; feasible or not (SLSQP restores feasibility).
  struct Start {
    std::vector<double> x;
    unsigned branch;
  };
  std::vector<Start> starts = {};
  // For goal max_F_imp: the weight of (w_ii / w_scale)^2 subtracted from F_imp / F_scale, a
  // tie-breaker among stances of (nearly) the same F_imp. 0 for the plain subproblem.
  double w_weight = 0;
  // Only the local stages from `starts` (SLSQP, then Ipopt): no DIRECT, no archive start.
  bool local_only = false;
  // The local stages' budgets (polish_evaluations, refine_iterations) times this.
  int local_budget = 1;
  // Local-only tasks: both local stages (SLSQP, then Ipopt) from every start, then the
  // best (else Ipopt from the best SLSQP answer alone): for starts across a fold
  // (Solver::add_starts_across_folds), where SLSQP ends a hair infeasible or below another
  // start and Ipopt from it goes on to the best F_imp.
  bool refine_every_start = false;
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

// Starts from other basins than the archive's best: the best archive stances that meet the
// task's level (w_ii <= bound for max_F_imp, F_imp >= bound for min_w_ii), taken in order of
// the task's objective, each kept only if it lies at least kDiverseSpacing of the box (in
// every coordinate's range, the largest difference) from those kept before, the best one
// included; up to kDiverseStarts of them join `starts` (the best itself is best_start's).
// The archive's best alone leaves whole elbow-branch basins unsearched where the feasible
// set is split: on a random 3-arm cell, a least w_ii 5 % above the best known and a front
// 0.9 % short of its hypervolume; these starts closed both gaps.
constexpr int kDiverseStarts = 8;
constexpr double kDiverseSpacing = 0.4;

void diverse_starts(const Archive& ar, const Task& t, const StanceSubproblem& prob,
                    std::vector<std::vector<double>>& starts) {
  const int n = prob.dimension();
  std::vector<double> lo(n), hi(n);
  prob.bounds(lo.data(), hi.data());
  const bool max_F = t.goal == Goal::max_F_imp;
  std::vector<const Sample*> kept;
  for (const int i : max_F ? ar.by_F : ar.by_w) {
    if (static_cast<int>(kept.size()) > kDiverseStarts) break;
    const Sample& s = ar.feasible[i];
    if (max_F ? s.w > t.bound : s.F < t.bound) continue;
    bool far = true;
    for (const Sample* k : kept) {
      double d = 0;
      for (int c = 0; c < n && d < kDiverseSpacing; ++c)
        d = std::max(d, std::abs(s.x[c] - k->x[c]) / std::max(hi[c] - lo[c], 1e-300));
      if (d < kDiverseSpacing) {
        far = false;
        break;
      }
    }
    if (far) kept.push_back(&s);
  }
  for (std::size_t k = 1; k < kept.size(); ++k) starts.push_back(kept[k]->x);
}

// The global stage of one subproblem on one branch: NLopt's DIRECT-L on the exact penalty,
// the archive's best start and its diverse starts, the task's own starts, each polished by
// SLSQP; the best feasible (or, if none is feasible, DIRECT's least-penalised point as a
// start for the refinement). A local-only task has its own starts alone.
TaskResult global_stage(StanceEvaluator& ev, const Task& t, const Archive& ar, double F_scale,
                        double w_scale, const SolveOptions& opt, const StopCondition& stop) {
  TaskResult r;
  if (stop.reached()) {
    r.cut_short = true;
    return r;
  }
  StanceSubproblem prob(ev, t.branch, t.goal, t.bound, F_scale, w_scale);
  prob.set_w_weight(t.w_weight);
  const int n = prob.dimension();
  std::vector<double> g(prob.num_constraints());
  double best_f = INFINITY;
  // A local-only task's least-violating point, for the refinement when none is feasible.
  double least_violation = INFINITY;
  std::vector<double> least_violating;
  auto consider = [&](const std::vector<double>& x) {
    const double f = prob.evaluate(x.data(), g.data(), nullptr, nullptr);
    ++r.evaluations;
    const double violation = *std::max_element(g.begin(), g.end());
    if (violation < least_violation) {
      least_violation = violation;
      least_violating = x;
    }
    if (violation <= kFeasibility && f < best_f) {
      best_f = f;
      r.x = x;
      r.found = true;
    }
  };
  // The starts: DIRECT's best feasible point (else its least-penalised one), the archive's
  // best, the task's own; each polished by NLopt's SLSQP, and the best feasible kept.
  std::vector<std::vector<double>> starts;
  detail::DirectSearch global;
  if (!t.local_only) {
    global = detail::direct_search(prob, opt.global_evaluations * n, stop);
    r.evaluations += global.result.evaluations;
    r.nlopt_status = global.result.status;
    r.cut_short |= global.result.cut_short;
    starts.push_back(global.start);
    if (const Sample* s = best_start(ar, t.goal, t.bound)) starts.push_back(s->x);
    diverse_starts(ar, t, prob, starts);
  }
  for (const Task::Start& st : t.starts)
    if (st.branch == t.branch) starts.push_back(st.x);
  for (const std::vector<double>& x : starts) {
    consider(x);
    if (opt.polish_evaluations <= 0 || stop.reached()) continue;
    const NlpResult polished =
        detail::slsqp_polish(prob, x, opt.polish_evaluations * t.local_budget, stop);
    r.evaluations += polished.evaluations;
    if (polished.feasible) consider(polished.x);
  }
  if (!r.found) {
    // Ipopt may restore feasibility where SLSQP did not: from a stance across a fold
    // (Solver::add_starts_across_folds), Ipopt reached F_imp 102.8 where SLSQP ended infeasible.
    r.x = t.local_only ? least_violating : global.result.x;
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
  if (r.x.empty()) return;  // a local-only task with no start on any branch
  StanceSubproblem prob(ev, t.branch, t.goal, t.bound, F_scale, w_scale);
  prob.set_w_weight(t.w_weight);
  const int n = prob.dimension();
  std::vector<double> g(prob.num_constraints());
  RefineOptions ro;
  ro.stop = stop;
  ro.max_iterations = opt.refine_iterations * t.local_budget;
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

// All branches of a set of subproblems: the global stage on every (subproblem, branch)
// but those with a bit of skip_bits set (a driven space's driver arm has no elbow branch),
// then the refinement of each subproblem's best branch. Returns one result per
// subproblem; `chosen` is each subproblem with its best branch.
std::vector<TaskResult> run_subproblems(const std::vector<Task>& subproblems, int branches,
                                        unsigned skip_bits,
                                        std::vector<StanceEvaluator>& evaluators,
                                        const std::vector<Archive>& archives, double F_scale,
                                        double w_scale, const SolveOptions& opt,
                                        const StopCondition& stop, std::vector<Task>& chosen,
                                        detail::ProgressReporter& progress) {
  const int ns = static_cast<int>(subproblems.size());
  const int threads = static_cast<int>(evaluators.size());
  std::vector<TaskResult> global(static_cast<size_t>(ns) * branches);
  std::vector<TaskResult> out(ns);
  chosen = subproblems;
  // Subproblem k's best branch: the best feasible answer, else branch 0 (refined from
  // DIRECT's least-penalised point); its evaluations and statuses are all branches'.
  auto choose = [&](int k) {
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
    if (best < 0) best = 0;
    out[k] = global[k * branches + best];
    out[k].evaluations = evaluations;
    chosen[k].branch = static_cast<unsigned>(best);
    for (int b = 0; b < branches; ++b) {
      const TaskResult& r = global[k * branches + b];
      if (!r.nlopt_status.empty()) out[k].nlopt_statuses.push_back(r.nlopt_status);
      out[k].cut_short |= r.cut_short;
    }
  };
  auto global_of = [&](int i, int thread) {
    Task t = subproblems[i / branches];
    t.branch = static_cast<unsigned>(i % branches);
    if (t.branch & skip_bits) return;  // a driven space's driver has no branch
    if (!(t.refine_every_start && t.local_only)) {
      global[i] = global_stage(evaluators[thread], t, archives[t.branch], F_scale, w_scale, opt, stop);
      return;
    }
    // Both local stages from each start on this branch; the best answer, every start's
    // evaluations and the last Ipopt outcome.
    TaskResult best;
    long evaluations = 0;
    for (const Task::Start& st : subproblems[i / branches].starts) {
      if (st.branch != t.branch) continue;
      Task one = t;
      one.starts = {st};
      TaskResult r = global_stage(evaluators[thread], one, archives[t.branch], F_scale, w_scale, opt, stop);
      refine_stage(evaluators[thread], one, F_scale, w_scale, opt, stop, r);
      evaluations += r.evaluations;
      const bool better = r.found && (!best.found || (t.goal == Goal::max_F_imp ? r.F > best.F : r.w < best.w));
      if (better || best.x.empty()) {
        const bool cut = best.cut_short;
        best = std::move(r);
        best.cut_short |= cut;
      } else {
        best.cut_short |= r.cut_short;
      }
    }
    best.evaluations = evaluations;
    global[i] = std::move(best);
  };
  // Subproblem k's refinement, unless its global stages refined every start.
  auto refine_of = [&](int k, int thread) {
    if (!(subproblems[k].refine_every_start && subproblems[k].local_only))
      refine_stage(evaluators[thread], chosen[k], F_scale, w_scale, opt, stop, out[k]);
  };
  if (ns >= threads) {
    // A subproblem per item, its branches' global stages then its refinement: while one
    // thread waits for Ipopt (serialised process-wide), the others run NLopt.
    detail::parallel_for(ns, threads, [&](int k, int thread) {
      for (int b = 0; b < branches; ++b) global_of(k * branches + b, thread);
      choose(k);
      refine_of(k, thread);
      if (!out[k].cut_short) progress.step(thread);
    });
    return out;
  }
  // Fewer subproblems than threads: the branches' global stages in parallel, then each
  // refinement. (Either way every result depends on its subproblem only.)
  detail::parallel_for(ns * branches, threads, global_of);
  for (int k = 0; k < ns; ++k) choose(k);
  detail::parallel_for(ns, threads, [&](int k, int thread) {
    refine_of(k, thread);
    if (!out[k].cut_short) progress.step(thread);
  });
  return out;
}

std::string origin_of(int level) {
  switch (level) {
    case kAnchorF: return "anchor F_imp";
    case kAnchorW: return "anchor w_ii";
    case kLexW: return "anchor w_ii, then best F_imp";
    case kLexF: return "anchor F_imp, then least w_ii (tie-break)";
    case kLexFBack: return "anchor F_imp, then least w_ii, then best F_imp";
    case kClimbF: return "anchor F_imp, climbed from the front's top";
    case kDescendW: return "anchor w_ii, descended from the front's bottom";
    case kMarchF: return "front's top, continued to more F_imp";
    case kHopF: return "anchor F_imp, climbed from a perturbed front's top";
    default: return "eps " + std::to_string(level);
  }
}

// One solve: the state its steps share, and the steps in the order solve() runs them.
// (docs/model.md, "The optimizer".)
class Solver {
 public:
  Solver(const Model& model, const SolveOptions& opt, std::chrono::steady_clock::time_point t0)
      : model_(model), opt_(opt), space_(model, opt.max_effective_mass),
        stop_(detail::make_stop(opt.cancel, opt.time_limit, t0)),
        branches_(space_.num_branches()),
        // Every subproblem and archive is a step; the rounds may run more than this.
        progress_(opt.progress, branches_ + 5 + std::max(0, opt.points - 2)) {
    for (int i = 0; i < opt.threads; ++i) evaluators_.emplace_back(space_, std::nullopt);
    for (int a = 0; a < model.num_arms(); ++a) {
      Driven& d = driven_.emplace_back();
      d.space = std::make_unique<StanceSpace>(model, opt.max_effective_mass, a);
      for (int i = 0; i < opt.threads; ++i) d.evaluators.emplace_back(*d.space, std::nullopt);
    }
    out_.seed = opt.seed;
    out_.threads = opt.threads;
    out_.branches = branches_;
    out_.effective_mass_bound = space_.effective_mass_bound();
    out_.rate_limited_joints = model.num_rate_limited();
  }

  // 1. Archives of random stances, per branch; they also set the objectives' scales.
  void build_archives() {
    const int dim = space_.dimension(true);
    archives_.resize(branches_);
    detail::parallel_for(branches_, opt_.threads, [&](int b, int thread) {
      archives_[b] = build_archive(evaluators_[thread], static_cast<unsigned>(b),
                                   opt_.archive_samples * dim, opt_.seed, stop_);
      if (!stop_.reached()) progress_.step(thread);
    });
    for (const Archive& ar : archives_) {
      out_.evaluations += ar.evaluations;
      for (const Sample& s : ar.feasible) {
        F_scale_ = std::max(F_scale_, s.F);
        w_scale_ = std::max(w_scale_, s.w);
      }
    }
    if (F_scale_ <= 0) F_scale_ = model_.impulse_numerator() * model_.problem().tool.mass;
    if (w_scale_ <= 0) w_scale_ = 1;
  }

  // 2. The anchors, best F_imp alone and least w_ii alone, on every branch. False when
  // either found nothing feasible.
  bool anchors() {
    run_batch({{Goal::max_F_imp, 0u, INFINITY, kAnchorF}, {Goal::min_w_ii, 0u, -INFINITY, kAnchorW}});
    for (size_t i = 0; i < found_.size(); ++i) {
      const Found& f = found_[i];
      if (f.t.level == kAnchorF && (F_anchor_ < 0 || f.r.F > found_[F_anchor_].r.F))
        F_anchor_ = static_cast<int>(i);
      if (f.t.level == kAnchorW && (w_anchor_ < 0 || f.r.w < found_[w_anchor_].r.w))
        w_anchor_ = static_cast<int>(i);
    }
    return F_anchor_ >= 0 && w_anchor_ >= 0;
  }

  // Without both anchors: cut short, or infeasible with the constraint group that cannot
  // be met, from the least-violating stance the archives saw.
  void no_anchors() {
    if (out_.status == SolveStatus::cut_short) {
      out_.message = "stopped before any feasible posture was found";
      return;
    }
    const Archive* least = nullptr;
    for (const Archive& ar : archives_)
      if (!least || ar.least_violation < least->least_violation) least = &ar;
    out_.status = SolveStatus::infeasible;
    out_.message = "no feasible posture: with the contact point in the workspace and the tool "
                   "angle in its range, ";
    if (least && least->least_constraint >= 0) {
      out_.message += space_.constraint_name(least->least_constraint) +
                      " cannot be met (least violation " +
                      std::to_string(least->least_violation) + ")";
    } else {
      out_.message += "no posture could be evaluated";
    }
  }

  // 3a. The lexicographic anchor at the least w_ii, from that anchor (many stances may
  // share the least w_ii: w_ii = 0 for one arm hit at the saw's centre of percussion about
  // the wrist; the filter then drops the weaker anchor), with a quarter of the levels evenly
  // spaced in w_ii up to the F_imp anchor's. Returns the number of levels used.
  int even_levels(int levels) {
    const Found wa = found_[w_anchor_];
    const double w_lo = wa.r.w, w_hi = found_[F_anchor_].r.w;
    std::vector<Task> first = {
        {Goal::max_F_imp, 0u, w_lo + 1e-10 * std::max(1.0, w_lo), kLexW, {{wa.r.x, wa.t.branch}}}};
    const int even = w_hi > w_lo ? std::min(levels, std::max(1, levels / 4)) : 0;
    for (int k = 1; k <= even; ++k) {
      first.push_back({Goal::max_F_imp, 0u, w_lo + (w_hi - w_lo) * k / (even + 1), k,
                       {{wa.r.x, wa.t.branch}}});
    }
    run_batch(std::move(first));
    return even;
  }

  // 3b. The other levels where they add most (front_levels.hpp): batches of kBatch levels
  // go to the gaps of the front found so far by worth, each "maximise F_imp s.t. w_ii <=
  // eps" or "minimise w_ii s.t. F_imp >= eps", started from both ends of its gap; a gap
  // they show empty shrinks. Levels that bring nothing do not count against the points
  // asked for: the rounds go on until the front has `target` points, or the levels reach
  // `budget` (solve(): twice the levels asked for). Evenly spaced levels alone waste most
  // of their points on fronts like the paper's single arm's, nearly flat over half its
  // w_ii range and nearly vertical over a tenth of it.
  // Returns the last level used; `budget` is the last level it may use.
  int adaptive_rounds(int level, int budget, int target) {
    constexpr int kBatch = 6;
    detail::ShrunkGaps shrunk;
    while (level < budget && !stop_.reached()) {
      const std::vector<Eigen::Vector2d> objectives = found_objectives();
      const std::vector<int> front = non_dominated(objectives);
      if (front.size() < 2 || static_cast<int>(front.size()) >= target) break;
      const double F_range = objectives[front.back()].x() - objectives[front.front()].x();
      const double w_range = objectives[front.back()].y() - objectives[front.front()].y();
      if (!(F_range > 0) || !(w_range > 0)) break;
      const std::vector<detail::FrontGap> gaps =
          detail::front_gaps(objectives, front, shrunk, F_range, w_range);
      if (gaps.empty()) break;
      const int batch_size =
          std::min({kBatch, target - static_cast<int>(front.size()), budget - level});
      const std::vector<int> share = detail::share_levels(gaps, batch_size);
      const std::vector<detail::FrontLevel> placed =
          detail::place_levels(objectives, gaps, share, F_range, w_range);
      std::vector<Task> batch;
      for (const detail::FrontLevel& p : placed) {
        const Found& l = found_[gaps[p.gap].left];
        const Found& r = found_[gaps[p.gap].right];
        if (p.bound_on_F_imp) {
          batch.push_back({Goal::min_w_ii, 0u, p.bound, ++level,
                           {{r.r.x, r.t.branch}, {l.r.x, l.t.branch}}});
        } else {
          batch.push_back({Goal::max_F_imp, 0u, p.bound, ++level,
                           {{l.r.x, l.t.branch}, {r.r.x, r.t.branch}}});
        }
      }
      const std::vector<int> index = run_batch(std::move(batch));
      std::vector<bool> answered(index.size());
      std::vector<Eigen::Vector2d> answers(index.size(), Eigen::Vector2d::Zero());
      for (size_t k = 0; k < index.size(); ++k) {
        answered[k] = index[k] >= 0;
        if (answered[k]) answers[k] = {found_[index[k]].r.F, found_[index[k]].r.w};
      }
      detail::shrink_gaps(objectives, gaps, placed, answered, answers, shrunk);
    }
    return level;
  }

  // 3c. The front continued past its top. The F_imp anchor's global stage can end far below
  // the front's upper reach (on a random 2 x 4-link rate-limited cell with 13 stance
  // coordinates, at F_imp 37.6 while the front goes on to 65 and beyond), and the levels
  // then stop where they meet it. So, from the front's top: "least w_ii s.t. F_imp >= (1 +
  // step) F_top", local stages only, both from every start, started from the top's stance
  // on its branch and across its arms' folds (add_starts_across_folds). The step grows by
  // kMarchGrow after each gain and halves after each miss; the march ends after
  // kMarchMisses misses in a row or kMarchSteps subproblems: continuation from the
  // neighbour, as the eps levels follow the front. (Where the top is the end of the front,
  // as on the paper's cells, it costs kMarchMisses local subproblems.)
  void march_top() {
    constexpr int kMarchSteps = 12, kMarchMisses = 2;
    constexpr double kMarchFirstStep = 0.05, kMarchGrow = 1.5;
    double step = kMarchFirstStep;
    for (int k = 0, misses = 0; k < kMarchSteps && misses < kMarchMisses && !stop_.reached(); ++k) {
      const std::vector<Eigen::Vector2d> objectives = found_objectives();
      const std::vector<int> front = non_dominated(objectives);
      if (front.empty()) break;
      const Found& top = found_[front.back()];
      const double F_top = top.r.F;
      Task march{Goal::min_w_ii, 0u, F_top + step * std::max(std::abs(F_top), 1e-6 * F_scale_),
                 kMarchF};
      add_starts_across_folds(top.r.x, top.t.branch, march.starts);
      march.local_only = true;
      march.refine_every_start = true;
      const std::vector<int> got = run_batch({march});
      if (got[0] >= 0 && found_[got[0]].r.F > F_top) {
        step *= kMarchGrow;
        misses = 0;
      } else {
        step /= 2;
        ++misses;
      }
    }
  }

  // Stance x of `branch` as a start on its own branch, and on the branches that flip the elbow
  // of every subset of the arms whose last two links are near their fold or full stretch
  // (either reach row of the arm within kNearFold of 0, in cos(elbow)). There the two elbow
  // branches meet, and a local optimum against that boundary on one branch goes on on the
  // other: the same stance on the other branch is nearly the same posture, but the local
  // stages, whose coordinates are singular at the fold (the last two joints vary like the
  // square root of the distance to it), stall on the way in. On a random 2 x 4-link
  // rate-limited cell the best F_imp was at such a fold, at 49 on one branch and 102.8
  // from the same stances on the other.
  void add_starts_across_folds(const std::vector<double>& x, unsigned branch,
                               std::vector<Task::Start>& starts) {
    constexpr double kNearFold = 1e-3;
    starts.push_back({x, branch});
    const StanceValue& v = evaluators_[0].evaluate(x.data(), branch, false);
    if (v.status != EvalStatus::ok) return;
    unsigned near = 0;
    for (int a = 0; a < model_.num_arms(); ++a) {
      const double reach = std::max(v.g[a * kConstraintsPerArm], v.g[a * kConstraintsPerArm + 1]);
      if (reach > -kNearFold) near |= 1u << a;
    }
    // Every non-empty subset of `near`; on the other branch, the stroke's rates of the
    // stance's posture there (fit_stroke).
    for (unsigned flip = near; flip != 0; flip = (flip - 1) & near) {
      std::vector<double> across = x;
      evaluators_[0].fit_stroke(across.data(), branch ^ flip);
      starts.push_back({std::move(across), branch ^ flip});
    }
  }

  // 3d. Both ends again. An anchor's global stage can end on a worse local optimum than
  // the levels next to it reach from their neighbours' starts (on a random 2 x 4-link
  // rate-limited cell with 13 stance coordinates, two thirds of the best F_imp; on a random
  // 3-arm cell, a least w_ii 5 % above the best known). So each anchor's subproblem runs
  // once more, local stages only (SLSQP, Ipopt) at kClimbBudget times their budgets, from
  // the kClimbStarts points of the front nearest that end, and again while that gains; the
  // anchors are then the best found. (On that 13-coordinate cell one climb at 1x the
  // budgets gained 2.5 % and stopped short of the best known F_imp; at 3x one climb
  // reached it.) The F_imp climb starts also across the folds of those points' arms
  // (add_starts_across_folds) and takes both local stages from every start. A better least
  // w_ii gets its lexicographic anchor again, from it. With descend_w false, the F_imp end
  // alone: again after lexicographic_F_anchor when that raised the best F_imp (its answer
  // may stop against a fold that a climb from it crosses).
  void climb_ends(bool descend_w = true) {
    constexpr int kClimbs = 3;
    constexpr std::size_t kClimbStarts = 3;
    bool climb_F = true, climb_w = descend_w, w_gained = false;
    for (int round = 0; round < kClimbs && (climb_F || climb_w) && !stop_.reached(); ++round) {
      const std::vector<Eigen::Vector2d> objectives = found_objectives();
      const std::vector<int> front = non_dominated(objectives);
      if (front.empty()) break;
      std::vector<Task> batch;
      if (climb_F) {
        Task top{Goal::max_F_imp, 0u, INFINITY, kClimbF};
        top.refine_every_start = true;
        for (std::size_t i = front.size(), used = 0; i-- > 0 && used < kClimbStarts; ++used)
          add_starts_across_folds(found_[front[i]].r.x, found_[front[i]].t.branch, top.starts);
        batch.push_back(std::move(top));
      }
      if (climb_w) {
        Task bottom{Goal::min_w_ii, 0u, -INFINITY, kDescendW};
        for (std::size_t i = 0; i < front.size() && bottom.starts.size() < kClimbStarts; ++i)
          bottom.starts.push_back({found_[front[i]].r.x, found_[front[i]].t.branch});
        batch.push_back(std::move(bottom));
      }
      for (Task& task : batch) {
        task.local_only = true;
        task.local_budget = kClimbBudget;
      }
      const double F_before = objectives[front.back()].x(), w_before = objectives[front.front()].y();
      const std::vector<int> got = run_batch(std::move(batch));
      int k = 0;
      if (climb_F) {
        climb_F = got[k] >= 0 && found_[got[k]].r.F > F_before * (1 + 1e-6);
        ++k;
      }
      if (climb_w) {
        climb_w = got[k] >= 0 && found_[got[k]].r.w < w_before - 1e-6 * std::max(1.0, w_before);
        w_gained |= climb_w;
      }
    }
    for (std::size_t i = 0; i < found_.size(); ++i) {
      if (found_[i].r.F > found_[F_anchor_].r.F) F_anchor_ = static_cast<int>(i);
      if (found_[i].r.w < found_[w_anchor_].r.w) w_anchor_ = static_cast<int>(i);
    }
    if (w_gained && !stop_.reached()) {
      const Found wa = found_[w_anchor_];
      Task lex{Goal::max_F_imp, 0u, wa.r.w + 1e-10 * std::max(1.0, wa.r.w), kLexW, {{wa.r.x, wa.t.branch}}};
      lex.local_only = true;
      lex.local_budget = kClimbBudget;
      run_batch({lex});
    }
  }

  // 3d'. Hops from the top (monotonic basin hopping). The best F_imp is a vertex of many
  // constraints, and so are its neighbours: local climbs from the front's top stop at the
  // nearest one, which on a random 2 x 4-link rate-limited cell (seed 1) was 73.6 while
  // 102.8 lies one hop away. So each round perturbs the top's posture coordinates (a normal
  // step of kHopStep times each coordinate's box), fits the stroke to the new posture
  // (fit_stroke) and climbs (local stages, kClimbBudget times their budgets), kHopsPerSpace
  // hops in parallel in the default layout and as many in each space driven by one arm's
  // joints (stance.hpp: regular where that arm folds or stretches, where the default
  // coordinates are singular and the best F_imp of that cell lay). The top moves to the best
  // answer; kHopRounds rounds, and more (up to kMaxHopRounds) while a round gains. On that
  // cell, 12 hops from 73.6 with this step reached 102.8 in 4 (default layout) and 5
  // (driven by the folding arm) cases; with twice the step, in 4 and 3. Returns whether the
  // best F_imp rose.
  bool hop_top() {
    constexpr int kHopRounds = 2, kMaxHopRounds = 4, kHopsPerSpace = 2;
    constexpr double kHopStep = 0.05;
    std::mt19937_64 rng(opt_.seed * 1000003u + 977u);
    std::normal_distribution<double> normal(0.0, 1.0);
    const double F_start = best_F_imp();
    for (int round = 0; round < kMaxHopRounds && !stop_.reached(); ++round) {
      const std::vector<Eigen::Vector2d> objectives = found_objectives();
      const std::vector<int> front = non_dominated(objectives);
      if (front.empty()) break;
      const Found top = found_[front.back()];
      bool gained = false;
      for (int driver = StanceSpace::kNoDriver; driver < model_.num_arms(); ++driver) {
        const bool driven = driver != StanceSpace::kNoDriver;
        const StanceSpace& space = driven ? *driven_[driver].space : space_;
        StanceEvaluator& ev = driven ? driven_[driver].evaluators[0] : evaluators_[0];
        std::vector<Task> batch;
        for (int k = 0; k < kHopsPerSpace; ++k) {
          std::vector<double> x = top.r.x;
          unsigned branch = top.t.branch;
          if (driven) branch = restance(top.r.x, top.t.branch, driver, x);
          for (int i = 0; i < space.stroke_offset(); ++i) {
            const double lo = space.lower()[i], hi = space.upper()[i];
            x[i] = std::clamp(x[i] + kHopStep * (hi - lo) * normal(rng), lo, hi);
          }
          ev.fit_stroke(x.data(), branch);
          Task hop{Goal::max_F_imp, 0u, INFINITY, kHopF, {{std::move(x), branch}}};
          hop.local_only = true;
          hop.refine_every_start = true;
          hop.local_budget = kClimbBudget;
          batch.push_back(std::move(hop));
        }
        for (int i : run_batch(std::move(batch), driver))
          gained |= i >= 0 && found_[i].r.F > top.r.F * (1 + 1e-6);
      }
      if (round + 1 >= kHopRounds && !gained) break;
    }
    return best_F_imp() > F_start * (1 + 1e-6);
  }

  // 3e. The lexicographic anchor at the best F_imp, last, when the front below it is known.
  // Where the best F_imp is the effective-mass bound's, F_imp = bound on a whole plateau of
  // stances and "maximise F_imp" ends anywhere on it: on the single arm at w_ii = 0.72
  // while 0.43 exists. "Least w_ii s.t. F_imp >= the best" does not work there: it is a
  // slab as thin as its tolerance against the bound itself, and neither SLSQP nor Ipopt was
  // measured to move in it. So kLexF maximises F_imp - kTieBreak (w_ii)^2 (scaled), which on
  // a plateau is the least w_ii at the best F_imp and elsewhere gives up at most a little
  // F_imp; started from the anchor and from its neighbour on the front (and across their
  // arms' folds, add_starts_across_folds). Then kLexFBack, the
  // best F_imp at kLexF's w_ii, from kLexF's point, climbs back what kLexF gave up.
  void lexicographic_F_anchor() {
    if (stop_.reached()) return;
    const Found fa = found_[F_anchor_];
    const std::vector<Eigen::Vector2d> objectives = found_objectives();
    const std::vector<int> front = non_dominated(objectives);
    Task least_w{Goal::max_F_imp, 0u, INFINITY, kLexF, {}, kTieBreak};
    least_w.local_budget = kClimbBudget;
    add_starts_across_folds(fa.r.x, fa.t.branch, least_w.starts);
    for (size_t i = front.size(); i-- > 0;) {
      const Found& f = found_[front[i]];
      if (f.r.F < fa.r.F * (1 - 1e-9)) {
        add_starts_across_folds(f.r.x, f.t.branch, least_w.starts);
        break;
      }
    }
    const std::vector<int> near = run_batch({least_w});
    if (near[0] >= 0 && !stop_.reached()) {
      const Found n = found_[near[0]];
      Task back{Goal::max_F_imp, 0u, n.r.w, kLexFBack};
      add_starts_across_folds(n.r.x, n.t.branch, back.starts);
      back.local_budget = kClimbBudget;
      run_batch({back});
    }
  }

  // 4. Every answer through evaluate() and violations(), then the non-dominance filter,
  // then the `points` that hold most hypervolume (a batch may overshoot; the ends stay).
  void verify_and_filter() {
    Data ws(model_);
    StanceEvaluator& ev = evaluators_[0];
    std::vector<ParetoPoint> candidates;
    std::vector<Eigen::Vector2d> objectives;
    for (const Found& f : found_) {
      Eigen::VectorXd q = f.q;
      double s = f.s;
      if (q.size() == 0) ev.posture(f.r.x.data(), f.t.branch, q, s);
      ParetoPoint p = point_at(model_, ws, q, s, f.t.branch);
      const Evaluation& e = ws.result;
      if (e.status != EvalStatus::ok || !violations(model_, e, p.q).empty()) continue;
      p.origin = origin_of(f.t.level);
      objectives.emplace_back(p.F_imp, p.w_ii);
      candidates.push_back(std::move(p));
    }
    std::vector<ParetoPoint> front;
    std::vector<Eigen::Vector2d> front_objectives;
    for (int i : non_dominated(objectives)) {
      front.push_back(candidates[i]);
      front_objectives.push_back(objectives[i]);
    }
    for (int i : detail::keep_most_hypervolume(front_objectives, opt_.points))
      out_.points.push_back(std::move(front[i]));
  }

  // Runs a batch of subproblems; their answers join found_. Returns, per task, its index
  // into found_, or -1 for nothing feasible.
  // With `driver` an arm, the batch's tasks and starts are in the space it drives; their
  // answers join found_ in the default layout, with their postures.
  std::vector<int> run_batch(std::vector<Task> batch, int driver = StanceSpace::kNoDriver) {
    std::vector<Task> chosen;
    const bool driven = driver != StanceSpace::kNoDriver;
    Driven* d = driven ? &driven_[driver] : nullptr;
    const std::vector<TaskResult> results =
        run_subproblems(batch, branches_, driven ? 1u << driver : 0u,
                        driven ? d->evaluators : evaluators_, archives_,
                        F_scale_, w_scale_, opt_, stop_, chosen, progress_);
    std::vector<int> index(chosen.size(), -1);
    for (size_t i = 0; i < chosen.size(); ++i) {
      const TaskResult& r = results[i];
      out_.evaluations += r.evaluations;
      for (const std::string& st : r.nlopt_statuses) ++out_.nlopt_outcomes[st];
      if (!r.ipopt_status.empty()) ++out_.ipopt_outcomes[r.ipopt_status];
      if (r.cut_short) out_.status = SolveStatus::cut_short;
      if (!r.found) continue;
      index[i] = static_cast<int>(found_.size());
      Found f{r, chosen[i], {}, 0.0};
      if (driven) {
        d->evaluators[0].posture(r.x.data(), chosen[i].branch, f.q, f.s);
        Eigen::VectorXd x;
        f.t.branch = stance_coordinates(space_, f.q, f.s, x);
        copy_stroke(r.x, x);
        f.r.x.assign(x.data(), x.data() + x.size());
      }
      found_.push_back(std::move(f));
    }
    return index;
  }

  // Stance x of the default layout on `branch` in the space arm `driver` drives: into
  // `out`; returns its branch there.
  unsigned restance(const std::vector<double>& x, unsigned branch, int driver,
                    std::vector<double>& out) {
    Eigen::VectorXd q, xd;
    double s = 0;
    evaluators_[0].posture(x.data(), branch, q, s);
    const unsigned b = stance_coordinates(*driven_[driver].space, q, s, xd);
    copy_stroke(x, xd);
    out.assign(xd.data(), xd.data() + xd.size());
    return b;
  }
  // The stroke's rates of `from` into `to`: the layouts share them (stance.hpp).
  void copy_stroke(const std::vector<double>& from, Eigen::VectorXd& to) const {
    for (int i = space_.stroke_offset(); i < static_cast<int>(from.size()); ++i) to[i] = from[i];
  }

  ParetoSet& result() { return out_; }
  // The number of non-dominated answers so far.
  int front_size() const { return static_cast<int>(non_dominated(found_objectives()).size()); }
  // The best F_imp found so far.
  double best_F_imp() const {
    double best = -INFINITY;
    for (const Found& f : found_) best = std::max(best, f.r.F);
    return best;
  }
  detail::ProgressReporter& progress() { return progress_; }

 private:
  struct Found {
    TaskResult r;
    Task t;  // in the default layout, whatever space the task ran in
    // The answer's posture, when it came from a driven space: r.x is then its stance in
    // the default layout, which near the driver's fold holds it only to the reach margin.
    Eigen::VectorXd q;
    double s = 0;
  };
  // A space driven by one arm's joints (stance.hpp) and its evaluators, one per thread.
  struct Driven {
    std::unique_ptr<StanceSpace> space;
    std::vector<StanceEvaluator> evaluators;
  };

  std::vector<Eigen::Vector2d> found_objectives() const {
    std::vector<Eigen::Vector2d> objectives;
    objectives.reserve(found_.size());
    for (const Found& f : found_) objectives.emplace_back(f.r.F, f.r.w);
    return objectives;
  }

  const Model& model_;
  const SolveOptions& opt_;
  const StanceSpace space_;
  const StopCondition stop_;
  const int branches_;
  detail::ProgressReporter progress_;
  std::vector<StanceEvaluator> evaluators_;
  std::vector<Archive> archives_;
  std::vector<Driven> driven_;  // one per arm
  double F_scale_ = 0, w_scale_ = 0;
  std::vector<Found> found_;
  int F_anchor_ = -1, w_anchor_ = -1;  // into found_
  ParetoSet out_;
};

// The front's ideal, nadir, reference, hypervolume and knee.
void summarise(ParetoSet& out) {
  if (out.points.empty()) return;
  const ParetoPoint& lo = out.points.front();  // least F_imp, least w_ii
  const ParetoPoint& hi = out.points.back();   // most F_imp, most w_ii
  out.ideal = {hi.F_imp, lo.w_ii};
  out.nadir = {lo.F_imp, hi.w_ii};
  // Reference: no impulse at all, and 10 % beyond the worst w_ii of the front.
  out.reference = {0.0, hi.w_ii + 0.1 * std::max(hi.w_ii - lo.w_ii, 1e-3 * hi.w_ii)};
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : out.points) pts.emplace_back(p.F_imp, p.w_ii);
  out.hypervolume = hypervolume(pts, out.reference);
  out.knee = detail::knee_index(pts);  // the rule in front_levels.hpp
}

}  // namespace

ParetoSet solve(const Model& model, const SolveOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  opt.validate();
  Solver solver(model, opt, t0);
  ParetoSet& out = solver.result();
  auto finish = [&] {
    out.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    return std::move(out);
  };
  solver.build_archives();
  if (!solver.anchors()) {
    solver.no_anchors();
    solver.progress().finish(out.status == SolveStatus::cut_short);
    return finish();
  }
  // The rounds aim at a quarter more points than asked for, and the final filter keeps the
  // `points` that hold the most hypervolume among them: choosing from more adds a little
  // hypervolume (about 0.2 % on the paper's single arm) for a little time.
  const int levels = opt.points - 2;
  const int even = solver.even_levels(levels);
  const int target = opt.points + opt.points / 4;
  int level = solver.adaptive_rounds(even, 2 * levels, target);
  solver.march_top();
  solver.climb_ends();
  if (solver.hop_top()) {
    // A new top leaves a gap below it (and dominates part of the front): more levels, until
    // the front has grown by (points - 2) / 2 points or as many levels again are spent,
    // then the same continuation and climbs. (The rounds' own target, points + points / 4, is
    // usually met already: on the 2 x 4-link cell the new top dominated three points.)
    level = solver.adaptive_rounds(level, level + levels, solver.front_size() + levels / 2);
    solver.march_top();
    solver.climb_ends();
  }
  const double F_before_lexicographic = solver.best_F_imp();
  solver.lexicographic_F_anchor();
  if (solver.best_F_imp() > F_before_lexicographic * (1 + 1e-6)) solver.climb_ends(false);
  solver.verify_and_filter();
  summarise(out);
  solver.progress().finish(out.status == SolveStatus::cut_short);
  return finish();
}

}  // namespace sawopt
