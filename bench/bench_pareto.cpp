// bench_pareto: how good and how fast is sawopt::solve's front on the paper's two problems?
// Prints figures; not a test (never fails on a missed target).
//
//   bench_pareto [--dense N] [--points K] [--seed S]
//
// For each problem (problems/paper-single-arm.json, problems/paper-dual-arm.json):
//   dense    a brute-force reference front: N uniform random stances (default 1e6, split
//            evenly over every elbow branch) through StanceEvaluator, feasible ones only
//            (every g <= 0: reach, the limits inverse kinematics sets, and the solver's own
//            effective-mass bound), then their non-dominated set;
//   sawopt   solve() with its default budgets (K points, two threads), and its wall time
//            with one thread;
//   nsga2    pagmo2's NSGA-II (when built with it) on the same stance coordinates, the elbow
//            branch as an integer gene, with a penalised fitness (below), at the evaluation
//            count solve() reports, and at solve()'s wall time; that front thinned to its
//            best K points (greedy by hypervolume, with hindsight), since a staircase of more
//            points holds more hypervolume; and, without hindsight, solve() asked for as many
//            points as NSGA-II's population against NSGA-II for as long as that solve took.
// Every hypervolume is measured with sawopt::hypervolume against ONE reference point per
// problem, (F_imp = 0, w_ii = 1.1 x the largest w_ii among all fronts compared).
//
// Targets: sawopt >= 99.5 % of the dense front's hypervolume within 2 s of wall
// time; sawopt more hypervolume than NSGA-II at equal wall time (and equal points: K against
// NSGA-II's best K, and a population's worth against the population).
//
// NSGA-II's fitness. pagmo's multi-objective algorithms take no nonlinear constraints, so
// the problem is unconstrained by a penalty: a feasible stance scores (-F_imp, w_ii) (pagmo
// minimises); an infeasible or singular one scores (P + v, P + v) with v its largest
// constraint excess and P = 1e3, above every feasible score, so that feasible beats
// infeasible and less violation beats more (a death penalty with a slope to follow).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "bench_fronts.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/stance.hpp"

#ifdef SAWOPT_HAVE_PAGMO
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "pagmo_stance.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using bench::best_subset;
using bench::clock_type;
using bench::Front;
using bench::load_average;
using bench::non_dominated;
using bench::seconds_since;

double w_max_of(const Front& f) {
  double w = 0;
  for (const auto& p : f) w = std::max(w, p.y());
  return w;
}

// ---- the dense reference --------------------------------------------------------------------

struct DenseResult {
  Front front;
  long evaluations = 0, feasible = 0;
  double wall = 0;
};

DenseResult dense_front(const sawopt::StanceSpace& space, long samples, std::uint64_t seed,
                        int threads) {
  const auto t0 = clock_type::now();
  const int branches = space.num_branches();
  const long per_branch = samples / branches;
  std::vector<Front> parts(threads);
  std::vector<long> feasible(threads, 0), evaluated(threads, 0);
  auto work = [&](int t) {
    sawopt::StanceEvaluator ev(space, std::nullopt);
    const int n = ev.dimension();
    std::vector<double> lo(n), hi(n), x(n);
    ev.bounds(lo.data(), hi.data());
    std::uniform_real_distribution<double> u(0, 1);
    Front local;
    for (int b = 0; b < branches; ++b) {
      // Thread t takes its slice of every branch: same samples whatever the thread count
      // would need a fixed chunking; the reference only needs to be dense, not reproducible
      // across thread counts, so each (branch, thread) gets its own stream.
      std::mt19937_64 rng(seed * 7919u + static_cast<unsigned>(b) * 131u + static_cast<unsigned>(t));
      const long count = per_branch / threads + (t < per_branch % threads ? 1 : 0);
      for (long k = 0; k < count; ++k) {
        for (int i = 0; i < n; ++i) x[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
        const sawopt::StanceValue& v = ev.evaluate(x.data(), static_cast<unsigned>(b), false);
        ++evaluated[t];
        if (v.status != sawopt::EvalStatus::ok || v.g.maxCoeff() > 0) continue;
        ++feasible[t];
        local.emplace_back(v.F_imp, v.w_ii);
        if (local.size() > 200000) local = non_dominated(local);
      }
    }
    parts[t] = non_dominated(local);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  DenseResult r;
  Front all;
  for (int t = 0; t < threads; ++t) {
    all.insert(all.end(), parts[t].begin(), parts[t].end());
    r.feasible += feasible[t];
    r.evaluations += evaluated[t];
  }
  r.front = non_dominated(all);
  r.wall = seconds_since(t0);
  return r;
}

// ---- NSGA-II --------------------------------------------------------------------------------

#ifdef SAWOPT_HAVE_PAGMO
using bench::StanceUdp;

struct NsgaResult {
  Front front;
  long evaluations = 0;
  long generations = 0;
  double wall = 0;
};

constexpr int kPopulation = 100;  // a multiple of 4, as pagmo's NSGA-II requires

// Either `max_evaluations` (then generations = (budget - population) / population), or as
// many generations as fit in `wall_seconds`.
NsgaResult run_nsga2(const sawopt::StanceSpace& space, long max_evaluations, double wall_seconds,
                     unsigned seed) {
  const auto t0 = clock_type::now();
  pagmo::problem prob{StanceUdp(space)};
  const double n = static_cast<double>(space.dimension(true) + 1);
  // Deb's usual settings: crossover 0.9, eta 20, mutation 1/n.
  pagmo::nsga2 algo(1u, 0.9, 20.0, 1.0 / n, 20.0, seed);
  pagmo::population pop(prob, kPopulation, seed);
  NsgaResult r;
  while (true) {
    if (max_evaluations > 0 && static_cast<long>(pop.get_problem().get_fevals()) + kPopulation > max_evaluations) break;
    if (wall_seconds > 0 && seconds_since(t0) >= wall_seconds) break;
    pop = algo.evolve(pop);
    ++r.generations;
  }
  r.evaluations = static_cast<long>(pop.get_problem().get_fevals());
  Front feasible;
  for (const auto& f : pop.get_f())
    if (f[0] < 0) feasible.emplace_back(-f[0], f[1]);
  r.front = non_dominated(feasible);
  r.wall = seconds_since(t0);
  return r;
}
#endif

// ---- where a front falls short of the dense one ----------------------------------------------

// Along the dense front (by w ascending), how far below it the front's attainment surface
// is: at each dense point d, deficit = F_d - max{F_p : w_p <= w_d}. Prints the largest.
void print_shortfall(const Front& dense, const Front& front) {
  struct Gap {
    double w, F_dense, F_front;
  };
  std::vector<Gap> gaps;
  for (const auto& d : dense) {
    double best = 0;
    for (const auto& p : front)
      if (p.y() <= d.y()) best = std::max(best, p.x());
    gaps.push_back({d.y(), d.x(), best});
  }
  // Largest relative deficits, one per w decile so that they show where.
  if (gaps.empty() || front.empty()) return;
  const double w_lo = dense.front().y(), w_hi = dense.back().y();
  std::printf("    where sawopt's front falls below it (largest F_imp deficit per tenth of the "
              "w_ii range; negative: sawopt above):\n");
  for (int k = 0; k < 10; ++k) {
    const double a = w_lo + (w_hi - w_lo) * k / 10, b = w_lo + (w_hi - w_lo) * (k + 1) / 10;
    const Gap* worst = nullptr;
    for (const Gap& g : gaps) {
      if (g.w < a || (g.w > b && k < 9)) continue;
      if (!worst || g.F_dense - g.F_front > worst->F_dense - worst->F_front) worst = &g;
    }
    if (!worst) continue;
    const double rel = worst->F_dense > 0 ? (worst->F_dense - worst->F_front) / worst->F_dense : 0;
    std::printf("      w_ii in [%.4f, %.4f]: at w_ii %.5f F_imp %.4f, sawopt %.4f (%.2f %%)\n",
                a, b, worst->w, worst->F_dense, worst->F_front, 100 * rel);
  }
}

struct Row {
  std::string problem, method;
  long evaluations = 0;
  double wall = 0;
  Front front;
  double hv = 0, ratio = 0, ratio_best = 0;
};

}  // namespace

int main(int argc, char** argv) {
  long dense_samples = 1000000;
  int points = 25;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dense" && i + 1 < argc) dense_samples = std::atol(argv[++i]);
    else if (a == "--points" && i + 1 < argc) points = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: bench_pareto [--dense N] [--points K] [--seed S]\n");
      return 2;
    }
  }
  const fs::path source = fs::path(__FILE__).parent_path().parent_path();
#ifdef SAWOPT_HAVE_PAGMO
  std::printf("bench_pareto: dense %ld samples per problem, solve() with %d points, seed %llu, "
              "NSGA-II population %d (pagmo2)\n\n",
              dense_samples, points, static_cast<unsigned long long>(seed), kPopulation);
#else
  std::printf("bench_pareto: dense %ld samples per problem, solve() with %d points, seed %llu; "
              "built without pagmo2: no NSGA-II rows\n\n",
              dense_samples, points, static_cast<unsigned long long>(seed));
#endif

  std::vector<Row> table;
  std::vector<std::string> verdicts;
  for (const char* name : {"paper-single-arm", "paper-dual-arm"}) {
    const sawopt::Model model(sawopt::load_problem(source / "problems" / (std::string(name) + ".json")));
    const sawopt::StanceSpace space(model);
    std::printf("%s: %d stance coordinates, %d elbow branches, effective mass <= %.3f kg "
                "(load average %.2f on %u cores)\n",
                name, space.dimension(true), space.num_branches(), space.max_effective_mass(),
                load_average(), std::thread::hardware_concurrency());

    sawopt::SolveOptions opt;
    opt.seed = seed;
    opt.points = points;
    opt.threads = 2;
    const auto t2 = clock_type::now();
    const sawopt::ParetoSet set2 = sawopt::solve(model, opt);
    const double wall2 = seconds_since(t2);
    opt.threads = 1;
    const auto t1 = clock_type::now();
    const sawopt::ParetoSet set1 = sawopt::solve(model, opt);
    const double wall1 = seconds_since(t1);
    std::printf("  solve(): %zu points, %ld evaluations; wall %.3f s with 2 threads, %.3f s with "
                "1 thread (speed-up %.2f)\n",
                set2.points.size(), set2.evaluations, wall2, wall1, wall1 / wall2);
    std::printf("  solve() ipopt outcomes:");
    for (const auto& [k, v] : set2.ipopt_outcomes) std::printf(" %s x %d", k.c_str(), v);
    std::printf("\n");
    Front sawopt_front;
    for (const auto& p : set2.points) sawopt_front.emplace_back(p.F_imp, p.w_ii);

    const DenseResult dense = dense_front(space, dense_samples, seed, 2);
    std::printf("  dense: %ld evaluations, %ld feasible (%.2f %%), %zu non-dominated, %.2f s\n",
                dense.evaluations, dense.feasible, 100.0 * dense.feasible / dense.evaluations,
                dense.front.size(), dense.wall);

    std::vector<Row> rows;
    rows.push_back({name, "dense", dense.evaluations, dense.wall, dense.front});
    rows.push_back({name, "sawopt", set2.evaluations, wall2, sawopt_front});
#ifdef SAWOPT_HAVE_PAGMO
    const NsgaResult by_evals = run_nsga2(space, set2.evaluations, 0, static_cast<unsigned>(seed));
    const NsgaResult by_time = run_nsga2(space, 0, wall2, static_cast<unsigned>(seed));
    std::printf("  NSGA-II: %ld generations at equal evaluations, %ld generations in %.3f s\n",
                by_evals.generations, by_time.generations, by_time.wall);
    rows.push_back({name, "nsga2 (equal evals)", by_evals.evaluations, by_evals.wall, by_evals.front});
    rows.push_back({name, "nsga2 (equal time)", by_time.evaluations, by_time.wall, by_time.front});
    // Equal points without hindsight: solve() asked for as many points as NSGA-II's
    // population, and NSGA-II for as long as that solve took.
    double wall_many = 0;
    Front many_front;
    long many_evaluations = 0;
    {
      sawopt::SolveOptions many = opt;
      many.points = kPopulation;
      many.threads = 2;
      const auto t = clock_type::now();
      const sawopt::ParetoSet set = sawopt::solve(model, many);
      wall_many = seconds_since(t);
      many_evaluations = set.evaluations;
      for (const auto& p : set.points) many_front.emplace_back(p.F_imp, p.w_ii);
    }
    const NsgaResult by_time_many = run_nsga2(space, 0, wall_many, static_cast<unsigned>(seed));
    rows.push_back({name, "sawopt (K = pop.)", many_evaluations, wall_many, many_front});
    rows.push_back({name, "nsga2 (time of that)", by_time_many.evaluations, by_time_many.wall,
                    by_time_many.front});
#endif
    // The best known front: the non-dominated union of every front above. Random sampling
    // misses thin parts of the front (the effective-mass ridge, w_ii -> 0 at the blade's
    // centre of percussion), so the dense front can hold less than the optimizers' fronts;
    // the ratio to the best known front says how much of what is known to exist a method
    // found.
    {
      Front all;
      for (const Row& r : rows) all.insert(all.end(), r.front.begin(), r.front.end());
      rows.push_back({name, "best known (union)", 0, 0, non_dominated(all)});
    }
    double w_ref = 0;
    for (const Row& r : rows) w_ref = std::max(w_ref, w_max_of(r.front));
    w_ref *= 1.1;
    const Eigen::Vector2d reference(0.0, w_ref);
#ifdef SAWOPT_HAVE_PAGMO
    // Equal points: NSGA-II keeps a population of kPopulation, solve() returns K points, and a
    // staircase of more points holds more hypervolume on the same front (the ceilings below).
    // So NSGA-II's equal-time front is also thinned to its best K points, chosen with
    // hindsight (greedy by hypervolume contribution): the fair comparison, and a generous one.
    rows.insert(rows.end() - 1, {name, "nsga2 (equal time, best K)", rows[3].evaluations,
                                 rows[3].wall, best_subset(rows[3].front, points, reference)});
    // (rows: 0 dense, 1 sawopt, 2-3 NSGA-II, 4-5 K = population, 6 best K, 7 union)
#endif
    for (Row& r : rows) r.hv = sawopt::hypervolume(r.front, reference);
    for (Row& r : rows) r.ratio = rows[0].hv > 0 ? r.hv / rows[0].hv : 0;
    for (Row& r : rows) r.ratio_best = rows.back().hv > 0 ? r.hv / rows.back().hv : 0;
    std::printf("  common reference point: F_imp = 0, w_ii = %.6f\n", w_ref);

    // The staircase of K points cannot hold all of a continuous front's hypervolume: the
    // best K-point subset of a front (greedy by contribution) shows the ceiling.
    {
      const double hv = sawopt::hypervolume(best_subset(dense.front, points, reference), reference);
      std::printf("  ceiling for %d points (greedy subset of the dense front): %.6f = %.2f %% of dense\n",
                  points, hv, 100 * hv / rows[0].hv);
      const double hv_best = sawopt::hypervolume(best_subset(rows.back().front, points, reference), reference);
      std::printf("  ceiling for %d points (greedy subset of the best known front): %.6f = %.2f %% of best known\n",
                  points, hv_best, 100 * hv_best / rows.back().hv);
    }
    std::printf("  vs the dense front:\n");
    print_shortfall(dense.front, sawopt_front);
    std::printf("  vs the best known front:\n");
    print_shortfall(rows.back().front, sawopt_front);
    if (const char* dir = std::getenv("SAWOPT_BENCH_DUMP")) {  // every front, for plotting
      for (const Row& r : rows) {
        std::string file = std::string(dir) + "/" + name + "-" + r.method + ".txt";
        std::replace(file.begin() + static_cast<long>(std::strlen(dir)) + 1, file.end(), ' ', '_');
        if (std::FILE* f = std::fopen(file.c_str(), "w")) {
          for (const auto& p : r.front) std::fprintf(f, "%.17g %.17g\n", p.x(), p.y());
          std::fclose(f);
        }
      }
    }
    std::printf("  sawopt's points (F_imp, w_ii, found by):\n");
    for (const auto& p : set2.points)
      std::printf("    %10.5f %10.6f  %s\n", p.F_imp, p.w_ii, p.origin.c_str());
    std::printf("\n");

    const Row& s = rows[1];
    const bool quality = s.ratio >= 0.995 && s.wall <= 2.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-17s sawopt >= 99.5 %% of dense hypervolume within 2 s: %.2f %% in %.3f s  %s",
                  name, 100 * s.ratio, s.wall, quality ? "PASS" : "FAIL");
    verdicts.push_back(buf);
#ifdef SAWOPT_HAVE_PAGMO
    const Row& t = rows[3];
    const Row& tk = rows[6];
    std::snprintf(buf, sizeof buf, "%-17s sawopt more hypervolume than NSGA-II at equal wall time and points (%zu vs %zu): %.6f vs %.6f  %s",
                  name, s.front.size(), tk.front.size(), s.hv, tk.hv, s.hv > tk.hv ? "PASS" : "FAIL");
    verdicts.push_back(buf);
    std::snprintf(buf, sizeof buf, "%-17s   (NSGA-II's whole population of %zu non-dominated points: %.6f, %s sawopt's %zu)",
                  name, t.front.size(), t.hv, s.hv > t.hv ? "below" : "above", s.front.size());
    verdicts.push_back(buf);
    const Row& sm = rows[4];
    const Row& tm = rows[5];
    std::snprintf(buf, sizeof buf, "%-17s sawopt with %d points more hypervolume than NSGA-II in its time (%zu vs %zu points): %.6f vs %.6f  %s",
                  name, kPopulation, sm.front.size(), tm.front.size(), sm.hv, tm.hv, sm.hv > tm.hv ? "PASS" : "FAIL");
    verdicts.push_back(buf);
#endif
    table.insert(table.end(), rows.begin(), rows.end());
  }

  std::printf("%-17s %-26s %12s %9s %6s %14s %9s %9s\n", "problem", "method", "evaluations",
              "wall s", "points", "hypervolume", "vs dense", "vs best");
  for (const Row& r : table) {
    std::printf("%-17s %-26s %12ld %9.3f %6zu %14.6f %8.2f%% %8.2f%%\n", r.problem.c_str(),
                r.method.c_str(), r.evaluations, r.wall, r.front.size(), r.hv, 100 * r.ratio,
                100 * r.ratio_best);
  }
  std::printf("\ntargets:\n");
  for (const auto& v : verdicts) std::printf("  %s\n", v.c_str());
  return 0;
}
