// bench_random: is sawopt::solve's front as good on random problems, which it was not tuned
// on, as on the paper's? Prints figures and a PASS/FAIL per problem; not a test (its exit
// code is 0 whatever the verdicts, 2 on a bad command line).
//
//   bench_random [--problems N] [--seed S] [--ref-seeds R] [--factor F] [--only I]
//                [--first I] [--quick] [--markdown FILE]
//
// Problems (seeded; problem i has arms 1 + i mod 3): 2 to 4 links per arm of random lengths,
// masses and off-axis centres of mass, bases at random positions and angles, a random tool,
// blade and cutting direction, a chip on about half of them, and a max_rate on every joint
// of every odd-numbered problem. Each is built around a random posture that closes
// (tests/reference/random_problems.hpp): joint limits, the workspace box and the tool-angle
// range are drawn around that posture, and the problem is kept only if that posture is a
// feasible stance of the optimizer (every g <= 0 at its stance coordinates, effective mass
// at most 80 % of the bound) and, with rate limits, if its stroke is feasible: the rate
// limits are scaled so that the posture's least peak-rate ratio (Evaluation::stroke) is
// 1/1.25 to 1/2.
//
// Per problem:
//   solve      solve() with SolveOptions{} (25 points, two threads), timed alone;
//   reference  independent of that run: solve() with R other seeds (default 2: six make
//              the default run take far longer than 15 minutes on 2 cores, the 3-arm
//              problems above all) at F = 10 times every budget (archive_samples, global_evaluations, polish_evaluations,
//              refine_iterations), and pagmo2's NSGA-II (population 100, as many generations
//              as make F times the evaluations solve() reported) on the stance coordinates
//              of StanceEvaluator (the rate coordinates included), the elbow branch an
//              integer gene, fitness penalised by the constraints g (as bench_pareto's: a
//              feasible stance scores (-F_imp, w_ii), an infeasible one (P + v, P + v), v its
//              largest excess); every feasible stance NSGA-II evaluates goes into an archive.
//              NSGA-II and the reference solves are tasks for two workers of one thread each.
//   verified   every point, solve()'s and the reference's, is re-evaluated from its posture
//              (q, s) by evaluate() and kept only if its status is ok, violations() is
//              empty, s is in [0, 1], the effective mass is within the optimizer's bound and
//              (with rate limits) the stroke's peak-rate ratio is at most 1.
//   metrics    the reference front is the non-dominated union of the verified reference
//              points; its best K = 25 points by hypervolume (greedy by contribution) are
//              compared with solve()'s 25, against one reference point: the reference
//              front's nadir pushed out by 10 % of its range in both measures.
//              shortfall = 1 - F_max(solve) / F_max(reference),
//              HV ratio  = HV(solve) / HV(best K of the reference).
// Targets: shortfall <= 0.2 %, HV ratio >= 99.5 %.
//
// --factor F: the reference's budgets at F (>= 1, default 10) times solve()'s; --only I: only
// problem I of the N (the same problem as in the full run); --first I: problems I to N-1.
// --quick: 2 problems, 2 reference seeds and F = 3, a smoke run of under a minute.
// --fronts: also prints solve()'s front and the reference's best K, a point per line.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "bench_fronts.hpp"
#include "reference/random_problems.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/problem.hpp"
#include "sawopt/stance.hpp"

#ifdef SAWOPT_HAVE_PAGMO
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "pagmo_stance.hpp"
#endif


// --fronts (main sets it before any problem runs).
bool print_fronts = false;
namespace {

using bench::clock_type;
using bench::Front;
using bench::seconds_since;
constexpr double kPi = std::numbers::pi;
constexpr int kPoints = 25;
constexpr double kShortfallTarget = 0.002;
constexpr double kRatioTarget = 0.995;

// ---- rate limits ---------------------------------------------------------------------

// The stroke's least peak joint-rate ratio (max_j |qdot_j| / max_rate_j at the best free
// rates; <= 1 is feasible) of an evaluation: nullopt when evaluate() did not compute it,
// infinity when no stroke moves the contact point along n.
std::optional<double> stroke_ratio(const sawopt::Evaluation& e) {
  if (!e.stroke.computed) return std::nullopt;
  if (!e.stroke.possible) return INFINITY;
  return e.stroke.peak_rate_ratio;
}

// ---- the random problems ----------------------------------------------------------------

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

struct BenchProblem {
  sawopt::Problem problem;
  Eigen::VectorXd q;  // the posture it was built around
  double s = 0;
  std::string links;  // e.g. "3+2"
  bool chip = false, rates = false;
  double posture_stroke = 0;  // that posture's peak-rate ratio, with rate limits
  int attempts = 0;
};

// The stance coordinates (free contact) of posture (q, s) and its elbow branch
// (stance.hpp): p_WC, phi_tool, s, each arm's leading joints; bit a of the branch set when
// arm a's joint between its last two links is negative.
void stance_of(const sawopt::StanceSpace& space, const sawopt::Evaluation& e,
               const Eigen::VectorXd& q, double s, Eigen::VectorXd& x, unsigned& branch) {
  const sawopt::Model& model = space.model();
  x.resize(space.dimension(true));
  x << e.p_WC.x(), e.p_WC.y(), e.tool_angle, s, Eigen::VectorXd::Zero(x.size() - 4);
  branch = 0;
  int first = 0;
  for (int a = 0; a < model.num_arms(); ++a) {
    const int links = model.num_links(a);
    for (int k = 0; k < links - 2; ++k) x[space.redundant_offset(a) + k] = q[first + k];
    if (q[first + links - 1] < 0) branch |= 1u << a;
    first += links + 1;
  }
}

// Draws until the posture is a feasible stance (see the header); throws after many tries.
BenchProblem make_problem(std::mt19937_64& rng, int arms, bool rates) {
  sawopt::reference::RandomOptions ro;
  ro.min_arms = ro.max_arms = arms;
  ro.min_links = 2;
  ro.max_links = 4;
  for (int attempt = 1; attempt <= 2000; ++attempt) {
    sawopt::reference::RandomCase c = sawopt::reference::random_case(rng, ro);
    sawopt::Problem& p = c.problem;
    int qi = 0;
    for (sawopt::ArmSpec& arm : p.arms)
      for (sawopt::JointSpec& joint : arm.joints) {
        const double q = c.q[qi++];
        joint.limits = {q - uniform(rng, 0.5, 1.5), q + uniform(rng, 0.5, 1.5)};
      }
    try {
      const sawopt::Model model0(p);
      sawopt::Data data0(model0);
      const sawopt::Evaluation& e0 = sawopt::evaluate(model0, data0, c.q, c.s);
      if (e0.status != sawopt::EvalStatus::ok) continue;
      const Eigen::Vector2d p_WC = e0.p_WC;
      const double phi = e0.tool_angle;
      p.task.workspace.x = {p_WC.x() - uniform(rng, 0.1, 0.3), p_WC.x() + uniform(rng, 0.1, 0.3)};
      p.task.workspace.y = {p_WC.y() - uniform(rng, 0.1, 0.3), p_WC.y() + uniform(rng, 0.1, 0.3)};
      p.task.tool_angle = {phi - uniform(rng, 0.4, 1.2), phi + uniform(rng, 0.4, 1.2)};

      const sawopt::Model model(p);
      sawopt::Data data(model);
      const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
      if (e.status != sawopt::EvalStatus::ok || !sawopt::violations(model, e, c.q).empty()) continue;
      const sawopt::StanceSpace space(model);
      if (e.effective_mass > 0.8 * space.max_effective_mass()) continue;
      Eigen::VectorXd x;
      unsigned branch = 0;
      stance_of(space, e, c.q, c.s, x, branch);
      sawopt::StanceEvaluator ev(space, std::nullopt);
      const sawopt::StanceValue& v = ev.evaluate(x, branch, false);
      if (v.status != sawopt::EvalStatus::ok || v.g.maxCoeff() > 0) continue;
      // The stance rebuilds the posture (a check of stance_of, not of the problem).
      Eigen::VectorXd q_back;
      double s_back = 0;
      ev.posture(x, branch, q_back, s_back);
      for (int i = 0; i < c.q.size(); ++i) {
        if (std::abs(std::remainder(q_back[i] - c.q[i], 2 * kPi)) > 1e-6)
          throw std::logic_error("bench_random: the stance of the drawn posture does not rebuild it");
      }

      BenchProblem b;
      b.chip = p.task.chip.has_value();
      for (int a = 0; a < model.num_arms(); ++a)
        b.links += (a ? "+" : "") + std::to_string(model.num_links(a));
      if (rates) {
        // Rates of the same order on every joint, then one common scale that makes the
        // posture's least peak-rate ratio 1/1.25 .. 1/2 (the ratio is inversely
        // proportional to a common scale of the limits).
        std::vector<double> base;
        for (sawopt::ArmSpec& arm : p.arms)
          for (sawopt::JointSpec& joint : arm.joints) {
            base.push_back(uniform(rng, 1.0, 4.0));
            joint.max_rate = base.back();
          }
        const sawopt::Model rated(p);
        sawopt::Data rated_data(rated);
        const std::optional<double> rho = stroke_ratio(sawopt::evaluate(rated, rated_data, c.q, c.s));
        if (!rho || !std::isfinite(*rho) || *rho <= 0) continue;
        const double scale = *rho * uniform(rng, 1.25, 2.0);
        int k = 0;
        for (sawopt::ArmSpec& arm : p.arms)
          for (sawopt::JointSpec& joint : arm.joints) joint.max_rate = base[k++] * scale;
        const sawopt::Model scaled(p);
        sawopt::Data scaled_data(scaled);
        const sawopt::Evaluation& es = sawopt::evaluate(scaled, scaled_data, c.q, c.s);
        const std::optional<double> rho_scaled = stroke_ratio(es);
        if (es.status != sawopt::EvalStatus::ok || !rho_scaled || *rho_scaled > 0.9 ||
            !sawopt::violations(scaled, es, c.q).empty())
          continue;
        b.rates = true;
        b.posture_stroke = *rho_scaled;
      }
      b.problem = p;
      b.q = c.q;
      b.s = c.s;
      b.attempts = attempt;
      return b;
    } catch (const sawopt::InputError&) {
      continue;  // a drawn problem the validation refuses: draw again
    }
  }
  throw std::runtime_error("bench_random: no feasible random problem in 2000 draws");
}

// ---- verification -----------------------------------------------------------------------

// Re-evaluates posture (q, s) from scratch; (F_imp, w_ii) if it is feasible (see the header).
class Verifier {
 public:
  Verifier(const sawopt::Model& model, double max_effective_mass, bool rates)
      : model_(model), data_(model), max_effective_mass_(max_effective_mass), rates_(rates) {}

  std::optional<Eigen::Vector2d> check(const Eigen::VectorXd& q, double s) {
    if (!(s >= -1e-9 && s <= 1 + 1e-9)) return std::nullopt;
    const sawopt::Evaluation& e = sawopt::evaluate(model_, data_, q, s);
    if (e.status != sawopt::EvalStatus::ok) return std::nullopt;
    if (!sawopt::violations(model_, e, q).empty()) return std::nullopt;
    if (e.effective_mass > max_effective_mass_ * (1 + 1e-9)) return std::nullopt;
    if (rates_) {
      const std::optional<double> rho = stroke_ratio(e);
      if (!rho || *rho > 1 + 1e-6) return std::nullopt;
    }
    return Eigen::Vector2d(e.F_imp, e.w_ii);
  }

 private:
  const sawopt::Model& model_;
  sawopt::Data data_;
  double max_effective_mass_;
  bool rates_;
};

// A verified point and where it came from: 0 .. R-1 the reference seeds, R NSGA-II.
struct Candidate {
  Eigen::Vector2d fw;
  int source = 0;
};

struct Verified {
  Front front;        // the verified points
  int rejected = 0;   // points that failed verification
};

Verified verify_set(Verifier& verifier, const sawopt::ParetoSet& set) {
  Verified r;
  for (const sawopt::ParetoPoint& p : set.points) {
    if (const auto fw = verifier.check(p.q, p.blade)) r.front.push_back(*fw);
    else ++r.rejected;
  }
  return r;
}

// ---- NSGA-II --------------------------------------------------------------------------------

#ifdef SAWOPT_HAVE_PAGMO
constexpr int kPopulation = 100;  // a multiple of 4, as pagmo's NSGA-II requires
using bench::ArchivedStance;
using bench::StanceUdp;

struct NsgaResult {
  std::vector<ArchivedStance> archive;  // non-dominated feasible stances it evaluated
  long evaluations = 0, generations = 0;
  double wall = 0;
};

NsgaResult run_nsga2(const sawopt::StanceSpace& space, long max_evaluations, unsigned seed) {
  const auto t0 = clock_type::now();
  StanceUdp udp(space, /*keep_archive=*/true);
  pagmo::problem prob{udp};
  const double n = static_cast<double>(space.dimension(true) + 1);
  NsgaResult r;
  r.generations = std::max<long>(1, (max_evaluations - kPopulation) / kPopulation);
  // Deb's usual settings: crossover 0.9, eta 20, mutation 1/n.
  pagmo::nsga2 algo(static_cast<unsigned>(r.generations), 0.9, 20.0, 1.0 / n, 20.0, seed);
  pagmo::population pop(prob, kPopulation, seed);
  pop = algo.evolve(pop);
  r.evaluations = static_cast<long>(pop.get_problem().get_fevals());
  udp.prune();
  r.archive = udp.ctx->archive;
  r.wall = seconds_since(t0);
  return r;
}
#endif

// ---- one problem ------------------------------------------------------------------------

struct Result {
  int index = 0;
  int arms = 0;
  std::string links;
  bool chip = false, rates = false;
  int dimension = 0, branches = 0;
  double solve_wall = 0;
  long solve_evaluations = 0;
  int solve_points = 0, solve_rejected = 0;
  std::string solve_status;
  int reference_points = 0, reference_rejected = 0;
  double reference_wall = 0;
  long nsga_evaluations = 0;
  double F_solve = 0, F_reference = 0, shortfall = 1, ratio = 0, ratio_full = 0;
  std::string best_k_from;  // how many of the best K came from the seeds and from NSGA-II
  bool pass = false;
};

Result run_problem(int index, const BenchProblem& bp, std::uint64_t seed, int reference_seeds,
                   double factor) {
  Result r;
  r.index = index;
  r.arms = static_cast<int>(bp.problem.arms.size());
  r.links = bp.links;
  r.chip = bp.chip;
  r.rates = bp.rates;
  const sawopt::Model model(bp.problem);
  const sawopt::StanceSpace space(model);
  r.dimension = space.dimension(true);
  r.branches = space.num_branches();
  std::printf("problem %d: %d arm(s), links %s, chip %s, rate limits %s, %d stance coordinates, "
              "%d branches (drawn in %d attempt(s); load average %.2f)\n",
              index, r.arms, r.links.c_str(), r.chip ? "yes" : "no", r.rates ? "yes" : "no",
              r.dimension, r.branches, bp.attempts, bench::load_average());
  if (r.rates) std::printf("  the drawn posture's peak-rate ratio: %.3f\n", bp.posture_stroke);
  std::fflush(stdout);

  sawopt::SolveOptions options;
  options.seed = seed;
  options.points = kPoints;
  const auto t0 = clock_type::now();
  const sawopt::ParetoSet set = sawopt::solve(model, options);
  r.solve_wall = seconds_since(t0);
  r.solve_evaluations = set.evaluations;
  r.solve_status = set.status == sawopt::SolveStatus::ok          ? "ok"
                   : set.status == sawopt::SolveStatus::cut_short ? "cut short"
                                                                  : "infeasible";
  Verifier verifier(model, space.max_effective_mass(), r.rates);
  const Verified mine = verify_set(verifier, set);
  r.solve_points = static_cast<int>(mine.front.size());
  r.solve_rejected = mine.rejected;
  std::printf("  solve(): %s, %zu points (%d fail verification), %ld evaluations, %.2f s%s%s\n",
              r.solve_status.c_str(), set.points.size(), mine.rejected, set.evaluations,
              r.solve_wall, set.message.empty() ? "" : ": ", set.message.c_str());
  std::fflush(stdout);

  // The reference: NSGA-II and the R seeded solves at `factor` times the budgets, as tasks
  // for two workers of one thread each (NSGA-II, the longest, first).
  const auto t1 = clock_type::now();
  std::vector<sawopt::ParetoSet> sets(reference_seeds);
  sawopt::SolveOptions big = options;
  big.threads = 1;
  big.archive_samples = static_cast<int>(factor * options.archive_samples);
  big.global_evaluations = static_cast<int>(factor * options.global_evaluations);
  big.polish_evaluations = static_cast<int>(factor * options.polish_evaluations);
  big.refine_iterations = static_cast<int>(factor * options.refine_iterations);
#ifdef SAWOPT_HAVE_PAGMO
  NsgaResult nsga;
  const int first_task = -1;  // task -1 is NSGA-II
#else
  const int first_task = 0;
#endif
  std::atomic<int> next_task{first_task};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (int k = next_task++; k < reference_seeds; k = next_task++) {
      try {
#ifdef SAWOPT_HAVE_PAGMO
        if (k < 0) {
          nsga = run_nsga2(space, static_cast<long>(factor * static_cast<double>(set.evaluations)),
                           static_cast<unsigned>(seed * 31 + 7));
          continue;
        }
#endif
        sawopt::SolveOptions o = big;
        o.seed = seed + 1000 + static_cast<std::uint64_t>(k);
        sets[k] = sawopt::solve(model, o);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::thread second(worker);
  worker();
  second.join();
  if (error) std::rethrow_exception(error);
  r.reference_wall = seconds_since(t1);

  std::vector<Candidate> candidates;
  for (int k = 0; k < reference_seeds; ++k) {
    const Verified v = verify_set(verifier, sets[k]);
    r.reference_rejected += v.rejected;
    for (const auto& fw : v.front) candidates.push_back({fw, k});
    std::printf("  reference solve seed %llu: %zu points (%d fail verification), %ld evaluations, "
                "%.2f s\n",
                static_cast<unsigned long long>(sets[k].seed), sets[k].points.size(), v.rejected,
                sets[k].evaluations, sets[k].wall_seconds);
  }
#ifdef SAWOPT_HAVE_PAGMO
  {
    sawopt::StanceEvaluator ev(space, std::nullopt);
    Eigen::VectorXd q;
    double s = 0;
    int rejected = 0;
    for (const ArchivedStance& a : nsga.archive) {
      const unsigned b = static_cast<unsigned>(std::lround(a.x.back()));
      ev.posture(a.x.data(), b, q, s);
      if (const auto fw = verifier.check(q, s)) candidates.push_back({*fw, reference_seeds});
      else ++rejected;
    }
    r.reference_rejected += rejected;
    r.nsga_evaluations = nsga.evaluations;
    std::printf("  reference NSGA-II: %ld generations, %ld evaluations, %zu non-dominated feasible "
                "stances archived (%d fail verification), %.2f s\n",
                nsga.generations, nsga.evaluations, nsga.archive.size(), rejected, nsga.wall);
  }
#else
  std::printf("  reference NSGA-II: not built (no pagmo2)\n");
#endif

  Front all;
  for (const Candidate& c : candidates) all.push_back(c.fw);
  const std::vector<std::size_t> nd = bench::non_dominated_indices(all);
  Front reference;
  for (const std::size_t i : nd) reference.push_back(all[i]);
  r.reference_points = static_cast<int>(reference.size());
  if (reference.empty() || mine.front.empty()) {
    std::printf("  no verified %s points: FAIL\n\n", reference.empty() ? "reference" : "solve()");
    return r;
  }
  double F_lo = INFINITY, F_hi = -INFINITY, w_lo = INFINITY, w_hi = -INFINITY;
  for (const auto& p : reference) {
    F_lo = std::min(F_lo, p.x());
    F_hi = std::max(F_hi, p.x());
    w_lo = std::min(w_lo, p.y());
    w_hi = std::max(w_hi, p.y());
  }
  const Eigen::Vector2d ref_point(F_lo - 0.1 * (F_hi - F_lo), w_hi + 0.1 * (w_hi - w_lo));
  const Front best_k = bench::best_subset(reference, kPoints, ref_point);
  int from_seeds = 0, from_nsga = 0;
  for (const auto& p : best_k) {
    for (const std::size_t i : nd) {
      if (all[i] == p) {
        (candidates[i].source < reference_seeds ? from_seeds : from_nsga)++;
        break;
      }
    }
  }
  r.best_k_from = std::to_string(from_seeds) + " / " + std::to_string(from_nsga);
  for (const auto& p : mine.front) r.F_solve = std::max(r.F_solve, p.x());
  r.F_reference = F_hi;
  r.shortfall = 1 - r.F_solve / r.F_reference;
  const double hv_solve = sawopt::hypervolume(mine.front, ref_point);
  const double hv_best_k = sawopt::hypervolume(best_k, ref_point);
  const double hv_reference = sawopt::hypervolume(reference, ref_point);
  r.ratio = hv_best_k > 0 ? hv_solve / hv_best_k : 0;
  r.ratio_full = hv_reference > 0 ? hv_solve / hv_reference : 0;
  r.pass = r.shortfall <= kShortfallTarget && r.ratio >= kRatioTarget && r.solve_rejected == 0;
  std::printf("  reference front: %zu points from %zu verified candidates, F_imp %.6g .. %.6g, "
              "w_ii %.6g .. %.6g; best %d: %d from the seeds, %d from NSGA-II; %.1f s\n",
              reference.size(), candidates.size(), F_lo, F_hi, w_lo, w_hi, kPoints, from_seeds,
              from_nsga, r.reference_wall);
  std::printf("  reference point (F_imp, w_ii) = (%.6g, %.6g); HV solve %.6g, best %d %.6g, "
              "whole reference %.6g\n",
              ref_point.x(), ref_point.y(), hv_solve, kPoints, hv_best_k, hv_reference);
  if (print_fronts) {
    for (const auto& p : mine.front) std::printf("  front solve %.6g %.6g\n", p.x(), p.y());
    for (const auto& p : best_k) std::printf("  front reference %.6g %.6g\n", p.x(), p.y());
  }
  std::printf("  F_max solve %.6g, reference %.6g: shortfall %.3f %% (target <= %.1f %%); HV "
              "ratio %.3f %% (target >= %.1f %%): %s\n\n",
              r.F_solve, r.F_reference, 100 * r.shortfall, 100 * kShortfallTarget, 100 * r.ratio,
              100 * kRatioTarget, r.pass ? "PASS" : "FAIL");
  std::fflush(stdout);
  return r;
}

std::string markdown_table(const std::vector<Result>& results) {
  std::string md =
      "| # | arms | links | chip | rates | coordinates | solve s | solve evaluations | solve "
      "points | reference points | best 25 from seeds / NSGA-II | F_max solve | F_max "
      "reference | shortfall | HV ratio | HV ratio to whole reference | verdict |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
      "| --- | --- |\n";
  char buf[512];
  for (const Result& r : results) {
    std::string points = std::to_string(r.solve_points);
    if (r.solve_rejected) points += " (+" + std::to_string(r.solve_rejected) + " unverified)";
    if (r.solve_status != "ok") points += " [" + r.solve_status + "]";
    std::snprintf(buf, sizeof buf,
                  "| %d | %d | %s | %s | %s | %d | %.2f | %ld | %s | %d | %s | %.6g | %.6g | "
                  "%.3f %% | %.3f %% | %.3f %% | %s |\n",
                  r.index, r.arms, r.links.c_str(), r.chip ? "yes" : "no",
                  r.rates ? "yes" : "no", r.dimension, r.solve_wall, r.solve_evaluations,
                  points.c_str(), r.reference_points, r.best_k_from.c_str(), r.F_solve,
                  r.F_reference, 100 * r.shortfall, 100 * r.ratio, 100 * r.ratio_full,
                  r.pass ? "PASS" : "FAIL");
    md += buf;
  }
  return md;
}

int usage() {
  std::fprintf(stderr, "usage: bench_random [--problems N] [--seed S] [--ref-seeds R] "
                       "[--factor F] [--only I] [--first I] [--quick] [--fronts] [--markdown FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int problems = 8, reference_seeds = 2, only = -1, first = 0;
  double factor = 10;
  bool problems_set = false, seeds_set = false, factor_set = false;
  std::uint64_t seed = 1;
  std::string markdown;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--problems" && i + 1 < argc) {
      problems = std::atoi(argv[++i]);
      problems_set = true;
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--ref-seeds" && i + 1 < argc) {
      reference_seeds = std::atoi(argv[++i]);
      seeds_set = true;
    } else if (a == "--factor" && i + 1 < argc) {
      factor = std::atof(argv[++i]);
      factor_set = true;
    } else if (a == "--only" && i + 1 < argc) {
      only = std::atoi(argv[++i]);
    } else if (a == "--first" && i + 1 < argc) {
      first = std::atoi(argv[++i]);
    } else if (a == "--quick") {
      if (!problems_set) problems = 2;
      if (!seeds_set) reference_seeds = 2;
      if (!factor_set) factor = 3;
    } else if (a == "--fronts") {
      print_fronts = true;
    } else if (a == "--markdown" && i + 1 < argc) {
      markdown = argv[++i];
    } else {
      return usage();
    }
  }
  if (problems < 1 || reference_seeds < 0 || !(factor >= 1) || only >= problems) return usage();

  const auto t0 = clock_type::now();
#ifdef SAWOPT_HAVE_PAGMO
  const char* nsga = "pagmo2 NSGA-II";
#else
  const char* nsga = "no NSGA-II (built without pagmo2)";
#endif
  std::printf("bench_random: %d problems, seed %llu; solve() with %d points against a reference "
              "of %d solve() seeds at %gx the budgets and %s; rate limits on the odd-numbered problems\n\n",
              problems, static_cast<unsigned long long>(seed), kPoints, reference_seeds,
              factor, nsga);
  std::vector<Result> results;
  for (int i = 0; i < problems; ++i) {
    if ((only >= 0 && i != only) || i < first) continue;
    std::mt19937_64 rng(seed * 1000003u + static_cast<std::uint64_t>(i));
    const BenchProblem bp = make_problem(rng, 1 + i % 3, i % 2 == 1);
    results.push_back(run_problem(i, bp, seed, reference_seeds, factor));
  }
  const std::string md = markdown_table(results);
  int failed = 0;
  for (const Result& r : results) failed += !r.pass;
  char summary[256];
  std::snprintf(summary, sizeof summary,
                "%d of %d problems pass (shortfall <= %.1f %%, HV ratio >= %.1f %%, every point "
                "of solve() verified); %.0f s in all.\n",
                static_cast<int>(results.size()) - failed, static_cast<int>(results.size()), 100 * kShortfallTarget, 100 * kRatioTarget,
                seconds_since(t0));
  std::printf("%s\n%s", md.c_str(), summary);
  if (!markdown.empty()) {
    std::FILE* f = std::fopen(markdown.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "bench_random: cannot write %s\n", markdown.c_str());
      return 2;
    }
    std::fprintf(f, "%s\n%s", md.c_str(), summary);
    std::fclose(f);
  }
  return 0;
}
