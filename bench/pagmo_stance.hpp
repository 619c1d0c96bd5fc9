#pragma once
// The stance problem as a pagmo2 user-defined problem, for the benchmarks' NSGA-II: the stance
// coordinates of sawopt::StanceEvaluator (free contact, the stroke's rates included) and the
// elbow branch as a last, integer gene; two objectives (-F_imp, w_ii); constraints by
// penalty: a feasible stance scores (-F_imp, w_ii), one that breaks a constraint (P + v,
// P + v) with v its largest excess, one that cannot be evaluated (2P, 2P). Include only
// where pagmo2 is available (SAWOPT_HAVE_PAGMO).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <pagmo/types.hpp>

#include "bench_fronts.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/stance.hpp"

namespace bench {

/// A feasible stance NSGA-II evaluated: its (F_imp, w_ii) and its genes.
struct ArchivedStance {
  Eigen::Vector2d fw;
  std::vector<double> x;  // stance coordinates, the branch gene last
};

struct StanceUdp {
  static constexpr double kPenalty = 1e3;
  struct Context {
    const sawopt::StanceSpace* space = nullptr;
    std::unique_ptr<sawopt::StanceEvaluator> ev;
    bool keep_archive = false;
    std::vector<ArchivedStance> archive;  // feasible stances seen, pruned to non-dominated
    std::size_t prune_at = 20000;         // archive size that triggers the next prune
  };
  std::shared_ptr<Context> ctx;  // copies share one evaluator: NSGA-II evaluates serially

  StanceUdp() = default;
  /// keep_archive: every feasible stance evaluated goes into ctx->archive (non-dominated).
  explicit StanceUdp(const sawopt::StanceSpace& space, bool keep_archive = false)
      : ctx(std::make_shared<Context>()) {
    ctx->space = &space;
    ctx->ev = std::make_unique<sawopt::StanceEvaluator>(space, std::nullopt);
    ctx->keep_archive = keep_archive;
  }
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const unsigned b = static_cast<unsigned>(std::lround(x.back()));
    const sawopt::StanceValue& v = ctx->ev->evaluate(x.data(), b, false);
    if (v.status != sawopt::EvalStatus::ok) return {2 * kPenalty, 2 * kPenalty};
    const double excess = v.g.size() ? v.g.maxCoeff() : 0.0;
    if (excess > 0) return {kPenalty + excess, kPenalty + excess};
    if (ctx->keep_archive) {
      ctx->archive.push_back({Eigen::Vector2d(v.F_imp, v.w_ii), x});
      if (ctx->archive.size() >= ctx->prune_at) {
        prune();
        // Twice what survives, so that a large non-dominated set is not re-sorted every call.
        ctx->prune_at = std::max<std::size_t>(20000, 2 * ctx->archive.size());
      }
    }
    return {-v.F_imp, v.w_ii};
  }
  /// Drops the archive's dominated stances.
  void prune() const {
    Front fw;
    for (const ArchivedStance& a : ctx->archive) fw.push_back(a.fw);
    std::vector<ArchivedStance> kept;
    for (const std::size_t i : non_dominated_indices(fw)) kept.push_back(ctx->archive[i]);
    ctx->archive = std::move(kept);
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const int n = ctx->ev->dimension();
    pagmo::vector_double lo(n + 1), hi(n + 1);
    ctx->ev->bounds(lo.data(), hi.data());
    lo[n] = 0;
    hi[n] = ctx->space->num_branches() - 1;
    return {lo, hi};
  }
  pagmo::vector_double::size_type get_nobj() const { return 2; }
  pagmo::vector_double::size_type get_nix() const { return 1; }
  std::string get_name() const { return "sawopt stance (penalised)"; }
};

}  // namespace bench
