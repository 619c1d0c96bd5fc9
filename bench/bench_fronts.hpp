#pragma once
// Helpers the benchmarks share: fronts of (F_imp, w_ii) points (maximise F_imp, minimise
// w_ii), their non-dominated subset, the best K of them by hypervolume, wall time and load.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "sawopt/pareto.hpp"

namespace bench {

using clock_type = std::chrono::steady_clock;
using Front = std::vector<Eigen::Vector2d>;  // (F_imp, w_ii)

inline double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// Indices of the non-dominated points (max F, min w), sorted by F ascending; of equal
// points the first is kept.
inline std::vector<std::size_t> non_dominated_indices(const Front& pts) {
  std::vector<std::size_t> order(pts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // By F descending, ties by w ascending; a sweep keeps each point whose w beats all before.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const Eigen::Vector2d &a = pts[i], &b = pts[j];
    return a.x() != b.x() ? a.x() > b.x() : a.y() < b.y();
  });
  std::vector<std::size_t> out;
  double w_best = INFINITY;
  for (const std::size_t i : order) {
    if (pts[i].y() < w_best) {
      out.push_back(i);
      w_best = pts[i].y();
    }
  }
  std::reverse(out.begin(), out.end());
  return out;
}

// The non-dominated subset (max F, min w), sorted by F ascending.
inline Front non_dominated(const Front& pts) {
  Front out;
  for (const std::size_t i : non_dominated_indices(pts)) out.push_back(pts[i]);
  return out;
}

// The K points of `front` that together hold the most hypervolume against `reference`
// (F_imp below every point's, w_ii above), for comparing fronts of equal size: exactly, by
// dynamic programming. Sorted by F ascending, a non-dominated set's hypervolume is
// sum_j (F_j - F_(j-1)) (w_ref - w_j), so with a_j = w_ref - w_j the best c points ending at
// point j hold
//   H(c, j) = F_j a_j + max_(i < j) [H(c - 1, i) - F_i a_j],   H(1, j) = (F_j - F_ref) a_j,
// a maximum over lines in a_j, kept in a Li Chao tree: O(K n log n). (An earlier greedy
// choice over thinned candidates held 13 % less hypervolume than a 25-point front of
// solve() on a reference front of 136k points; a greedy choice with swaps over all points
// fell up to 1.8 % short of this on small random fronts.)
inline Front best_subset(const Front& front, int k, const Eigen::Vector2d& reference) {
  const Front pts = non_dominated(front);  // F ascending, w ascending
  const int n = static_cast<int>(pts.size());
  if (k >= n) return pts;
  if (k <= 0) return {};
  std::vector<double> a(n), xs(n);
  for (int j = 0; j < n; ++j) xs[j] = a[j] = reference.y() - pts[j].y();
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  const int m = static_cast<int>(xs.size());
  const double kNone = -INFINITY;
  std::vector<double> prev(n), cur(n, kNone);
  std::vector<std::vector<int>> parent(k, std::vector<int>(n, -1));
  for (int j = 0; j < n; ++j) prev[j] = (pts[j].x() - reference.x()) * a[j];
  // Li Chao tree over xs: node -> index of a line (slope -F_i, intercept prev[i]) or -1.
  std::vector<int> tree(4 * m, -1);
  auto line = [&](int i, double x) { return prev[i] - pts[i].x() * x; };
  auto add = [&](int i) {
    int node = 1, lo = 0, hi = m - 1;
    while (true) {
      int& here = tree[node];
      if (here < 0) { here = i; return; }
      const int mid = (lo + hi) / 2;
      const bool left_better = line(i, xs[lo]) > line(here, xs[lo]);
      const bool mid_better = line(i, xs[mid]) > line(here, xs[mid]);
      if (mid_better) std::swap(here, i);
      if (lo == hi) return;
      if (left_better != mid_better) { node = 2 * node; hi = mid; }
      else { node = 2 * node + 1; lo = mid + 1; }
    }
  };
  auto best_at = [&](double x, int& which) {
    const int pos = static_cast<int>(std::lower_bound(xs.begin(), xs.end(), x) - xs.begin());
    int node = 1, lo = 0, hi = m - 1;
    double best = kNone;
    which = -1;
    while (node < static_cast<int>(tree.size()) && tree[node] >= 0) {
      const double v = line(tree[node], x);
      if (v > best) { best = v; which = tree[node]; }
      if (lo == hi) break;
      const int mid = (lo + hi) / 2;
      if (pos <= mid) { node = 2 * node; hi = mid; }
      else { node = 2 * node + 1; lo = mid + 1; }
    }
    return best;
  };
  for (int c = 1; c < k; ++c) {
    std::fill(tree.begin(), tree.end(), -1);
    for (int j = 0; j < n; ++j) {
      int which = -1;
      const double best = best_at(a[j], which);
      cur[j] = which >= 0 ? pts[j].x() * a[j] + best : kNone;
      parent[c][j] = which;
      if (prev[j] > kNone) add(j);
    }
    std::swap(prev, cur);
  }
  int last = static_cast<int>(std::max_element(prev.begin(), prev.end()) - prev.begin());
  Front out;
  for (int c = k - 1; c >= 0 && last >= 0; --c) {
    out.push_back(pts[last]);
    last = parent[c][last];
  }
  std::reverse(out.begin(), out.end());
  return out;
}

// The 1-minute load average, or -1 when /proc/loadavg cannot be read.
inline double load_average() {
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  return load;
}

}  // namespace bench
