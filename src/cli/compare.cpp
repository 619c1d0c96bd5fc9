// sawopt compare A.json B.json [--at X Y]...
// Two problems at the same contact points (paper VII, Fig. 8 and 9): the best F_imp each
// reaches there, its internal impulses, and what A's joints would take if A delivered B's
// external impulse (Fig. 8 (c)): A's joint impulses scale with its F_imp, so by F_B / F_A.
// Each side also reports the areas enclosed by the impulse curves of its best-F_imp posture
// (geometry.hpp, sampled at kAreaSamples directions), and the point B's areas over A's
// (paper Fig. 8, 9 (a) against (b)). docs/format.md, "Workspace map", describes the output.

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"
#include "sawopt/pareto.hpp"
#include "sawopt/results_io.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/workspace_map.hpp"

namespace sawopt::cli {
namespace {

struct CompareCli {
  std::string a, b, output;
  std::vector<double> at;
};

// Directions per impulse curve for the areas: the polygon's shortfall, O(1/K^2), is then
// about 1e-5 of the area for the paper's postures (1e-4 with 720 directions).
constexpr int kAreaSamples = 2880;

// The areas (kg^2) enclosed by the external curve and by each joint's internal curve of
// `point`'s posture, per unit approach speed as ImpulseGeometry draws them.
struct CurveAreas {
  double external = 0;
  std::vector<double> internal;
};

CurveAreas curve_areas(const Model& model, const ParetoPoint& point) {
  Data data(model);
  const Evaluation& ev = evaluate(model, data, point.q, point.blade);
  const ImpulseGeometry g = impulse_geometry(model, ev, kAreaSamples);
  CurveAreas areas;
  areas.external = enclosed_area(g.external);
  for (const Eigen::Matrix2Xd& c : g.internal) areas.internal.push_back(enclosed_area(c));
  return areas;
}

nlohmann::json areas_to_json(const Model& model, const CurveAreas& areas) {
  nlohmann::json internal = nlohmann::json::array();
  const Problem& pb = model.problem();
  for (int arm = 0; arm < model.num_arms(); ++arm) {
    for (size_t k = 0; k < pb.arms[arm].joints.size(); ++k) {
      internal.push_back({{"arm", pb.arms[arm].name},
                          {"joint", pb.arms[arm].joints[k].name},
                          {"area", areas.internal[model.joint_offset(arm) + k]}});
    }
  }
  return {{"samples", kAreaSamples},
          {"external", areas.external},
          {"internal", internal},
          {"internal_largest", *std::max_element(areas.internal.begin(), areas.internal.end())}};
}

nlohmann::json side(const Model& model, const MapCell& cell, const CurveAreas* areas) {
  if (!cell.reachable) return {{"reachable", false}};
  return {{"reachable", true},
          {"best_F_imp", point_to_json(model, cell.best_F_imp)},
          {"least_w_ii", point_to_json(model, cell.least_w_ii)},
          {"knee", point_to_json(model, cell.front.at(cell.knee))},
          {"impulse_areas", areas_to_json(model, *areas)}};
}

void run_compare(const CompareCli& o) {
  const Model a(load_problem(o.a));
  const Model b(load_problem(o.b));
  std::vector<double> at = o.at;
  if (at.empty()) at = {0.5, -0.3, 0.5, -0.1};  // the paper's two heights (Fig. 8, 9)
  if (at.size() % 2 != 0) throw CLI::ValidationError("--at", "takes X Y pairs");
  nlohmann::json points = nlohmann::json::array();
  MapOptions opt_a, opt_b;
  opt_a.max_effective_mass = a.problem().solver.max_effective_mass;
  opt_b.max_effective_mass = b.problem().solver.max_effective_mass;
  for (size_t i = 0; i + 1 < at.size(); i += 2) {
    const Eigen::Vector2d p(at[i], at[i + 1]);
    const MapCell ca = best_stances_at(a, p, opt_a);
    const MapCell cb = best_stances_at(b, p, opt_b);
    CurveAreas areas_a, areas_b;
    if (ca.reachable) areas_a = curve_areas(a, ca.best_F_imp);
    if (cb.reachable) areas_b = curve_areas(b, cb.best_F_imp);
    nlohmann::json j = {{"contact_point", {p.x(), p.y()}},
                        {"a", side(a, ca, &areas_a)},
                        {"b", side(b, cb, &areas_b)}};
    if (ca.reachable && cb.reachable) {
      const double scale = cb.best_F_imp.F_imp / ca.best_F_imp.F_imp;
      nlohmann::json scaled = nlohmann::json::array();
      for (const auto& ji : j["a"]["best_F_imp"]["joint_impulses"]) {
        scaled.push_back({{"arm", ji["arm"]}, {"joint", ji["joint"]},
                          {"magnitude", scale * ji["magnitude"].get<double>()}});
      }
      j["F_imp_ratio_b_over_a"] = scale;
      j["a_at_b_external_impulse"] = {{"scale", scale}, {"joint_impulses", scaled}};
      const double largest_a = *std::max_element(areas_a.internal.begin(), areas_a.internal.end());
      const double largest_b = *std::max_element(areas_b.internal.begin(), areas_b.internal.end());
      j["area_ratio_b_over_a"] = {{"external", areas_b.external / areas_a.external},
                                  {"internal_largest", largest_b / largest_a}};
    }
    points.push_back(std::move(j));
  }
  emit_json({{"format", "sawopt.comparison"},
             {"version", 1},
             {"a", a.problem().name},
             {"b", b.problem().name},
             {"points", points}},
            o.output);
}

}  // namespace

void add_compare(CLI::App& app) {
  auto o = std::make_shared<CompareCli>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Two problems at the same contact points: best F_imp, internal impulses, and "
                 "A's joint impulses at B's external impulse (paper Fig. 8 (c)).");
  cmd->add_option("A", o->a, "first problem (e.g. the single arm)")->required();
  cmd->add_option("B", o->b, "second problem (e.g. the dual arm)")->required();
  cmd->add_option("--at", o->at, "contact point X Y (repeatable; default 0.5 -0.3 and 0.5 -0.1)")
      ->option_text("X Y")
      ->expected(2)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  add_output_option(*cmd, o->output);
  cmd->callback([o] { run_compare(*o); });
}

}  // namespace sawopt::cli
