// sawopt evaluate PROBLEM --posture POSTURE [-o OUT] [--geometry K]
// The measures of one posture (docs/format.md, "Evaluation").

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/report.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_io.hpp"
#include "sawopt/spatial_report.hpp"

namespace sawopt::cli {
namespace {

struct EvaluateOptions {
  std::string problem;
  std::string posture;
  std::string output;
  int geometry = 0;
};


// A version-2 (spatial) problem: the same checks and exit codes as the planar path.
void run_spatial_evaluate(const EvaluateOptions& o, const nlohmann::json& doc) {
  if (o.geometry > 0) {
    throw Exit(kBadInput, "sawopt: evaluate: --geometry draws planar impulse geometries; " +
                              o.problem + " is a version 2 (spatial) problem");
  }
  SpatialProblem problem = parse_spatial_problem(doc, o.problem);
  const Posture posture = load_spatial_posture(o.posture, problem);
  const SpatialModel model(std::move(problem));
  SpatialData data(model);
  const SpatialEvaluation& ev = evaluate(model, data, posture.q, posture.blade);
  switch (ev.status) {
    case EvalStatus::ok:
      break;
    case EvalStatus::not_closed:
      throw InputError(spatial_closure_diagnostics(ev, o.posture));
    case EvalStatus::singular:
      throw Exit(kNoFeasiblePosture,
                 "sawopt: singular posture: " + o.posture +
                     ": the welds lose rank or the effective mass along the cutting "
                     "direction is unbounded, so the measures are not finite");
  }
  emit_json(to_json(model, ev, posture.q, posture.blade), o.output);
}

void run_evaluate(const EvaluateOptions& o) {
  const nlohmann::json doc = read_json_file(o.problem);
  if (problem_document_version(doc) == 2) {
    run_spatial_evaluate(o, doc);
    return;
  }
  Problem problem = parse_problem(doc, o.problem);
  const Posture posture = load_posture(o.posture, problem);
  const Model model(std::move(problem));
  Data data(model);
  const Evaluation& ev = evaluate(model, data, posture.q, posture.blade);
  // The report always shows the stroke; evaluate() computes it only where it decides
  // feasibility (Model::stroke_matters()).
  if (ev.status != EvalStatus::not_closed && !ev.stroke.computed) evaluate_stroke(model, data);
  switch (ev.status) {
    case EvalStatus::ok:
      break;
    case EvalStatus::not_closed:
      throw InputError(closure_diagnostics(model, ev, posture.q, o.posture));
    case EvalStatus::singular:
      throw Exit(kNoFeasiblePosture,
                 "sawopt: singular posture: " + o.posture +
                     ": the loop constraints lose rank or the effective mass along the cutting "
                     "direction is unbounded, so the measures are not finite");
  }
  emit_json(to_json(model, ev, posture.q, posture.blade, o.geometry), o.output);
}

}  // namespace

void add_evaluate(CLI::App& app) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "The measures of one posture: F_imp, w_ii, effective mass, joint impulses, "
      "violations.");
  cmd->add_option("PROBLEM", o->problem, "problem file (sawopt.problem)")->required();
  cmd->add_option("--posture", o->posture, "posture file: {\"joints\": {ARM: [...]}, \"blade\": s}")
      ->option_text("POSTURE")
      ->required();
  add_output_option(*cmd, o->output);
  cmd->add_option("--geometry", o->geometry,
                  "also write the impulse geometries (paper Fig. 8, 9), sampled at K directions")
      ->option_text("K")
      ->check(CLI::Range(3, 100000));
  cmd->callback([o] { run_evaluate(*o); });
}

}  // namespace sawopt::cli
