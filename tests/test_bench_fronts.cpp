// bench/bench_fronts.hpp: the benchmarks compare a front of K points with the best K of a
// long reference, so that choice must be the true best K. Checked against the plain
// O(K n^2) dynamic program over the same recursion and against every subset of small fronts.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "../bench/bench_fronts.hpp"

namespace {

// The most hypervolume any k of the non-dominated points hold, by trying every subset.
double best_by_enumeration(const bench::Front& pts, int k, const Eigen::Vector2d& ref) {
  const int n = static_cast<int>(pts.size());
  double best = 0;
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    if (__builtin_popcount(mask) != k) continue;
    bench::Front subset;
    for (int i = 0; i < n; ++i)
      if (mask & (1u << i)) subset.push_back(pts[i]);
    best = std::max(best, sawopt::hypervolume(subset, ref));
  }
  return best;
}

// The same by the quadratic dynamic program (points sorted by F ascending).
double best_by_quadratic_dp(const bench::Front& pts, int k, const Eigen::Vector2d& ref) {
  const int n = static_cast<int>(pts.size());
  std::vector<std::vector<double>> H(k + 1, std::vector<double>(n, -1));
  for (int j = 0; j < n; ++j) H[1][j] = (pts[j].x() - ref.x()) * (ref.y() - pts[j].y());
  for (int c = 2; c <= k; ++c)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < j; ++i)
        if (H[c - 1][i] >= 0)
          H[c][j] = std::max(H[c][j], H[c - 1][i] + (pts[j].x() - pts[i].x()) * (ref.y() - pts[j].y()));
  return *std::max_element(H[k].begin(), H[k].end());
}

bench::Front random_front(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0, 1);
  const double shape = 0.3 + 2 * u(rng);  // concave to convex
  bench::Front f;
  for (int i = 0; i < n; ++i) {
    const double F = u(rng);
    f.push_back({F, std::pow(F, shape) + 0.05 * u(rng)});  // some dominated
  }
  return f;
}

}  // namespace

TEST_CASE("bench: best_subset holds the most hypervolume any K points of the front hold") {
  std::mt19937_64 rng(41);
  const Eigen::Vector2d ref(-0.1, 1.2);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const bench::Front f = random_front(rng, trial < 60 ? 14 : 20 + trial % 60);
    const bench::Front pts = bench::non_dominated(f);
    const int k = 2 + trial % 9;
    if (k >= static_cast<int>(pts.size())) continue;
    INFO("trial " << trial << ": " << pts.size() << " non-dominated points, K = " << k);
    const bench::Front chosen = bench::best_subset(f, k, ref);
    REQUIRE(static_cast<int>(chosen.size()) == k);
    for (const Eigen::Vector2d& p : chosen) CHECK(std::find(pts.begin(), pts.end(), p) != pts.end());
    const double hv = sawopt::hypervolume(chosen, ref);
    const double best = trial < 60 ? best_by_enumeration(pts, k, ref) : best_by_quadratic_dp(pts, k, ref);
    CHECK(hv == doctest::Approx(best).epsilon(1e-12));
    ++compared;
  }
  CHECK(compared > 150);
  // K at least the front's size: the whole front.
  const bench::Front f = random_front(rng, 10);
  CHECK(bench::best_subset(f, 50, ref) == bench::non_dominated(f));
}
