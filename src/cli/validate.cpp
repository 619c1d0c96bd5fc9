// sawopt validate PROBLEM [--posture POSTURE]
// Checks a problem file and says everything that is wrong with it; with a posture, also
// that the posture is a feasible start for the problem (docs/format.md, Commands and exit
// codes).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "physics/check.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/report.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_io.hpp"
#include "sawopt/spatial_report.hpp"

namespace sawopt::cli {
namespace {

constexpr const char* kFooter =
    "With --posture, validate also checks the posture against the problem: it must read "
    "(arm names, angle counts, finite numbers, blade in [0, 1]), close (every arm on the "
    "tool pose arm 0 sets, within 1e-6) and be feasible: a joint outside its limits or beyond its max_rate in the stroke, the "
    "contact point outside task.workspace or the tool angle outside task.tool_angle is an "
    "error here (exit 2), as is a singular posture, since validate certifies a posture as a "
    "feasible start. (evaluate accepts an infeasible posture and lists its violations.)";

struct ValidateOptions {
  std::string problem;
  std::string posture;
};

std::string count(std::size_t n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string number(double v) { return nlohmann::json(v).dump(); }
// "arm/joint" as a message shows a name (detail::quoted), with room for both names at the
// usual cut: the joint's name is what the message is about.
std::string quoted_joint(const std::string& arm, const std::string& joint) {
  return detail::quoted(arm + "/" + joint, 2 * detail::kQuotedLimit + 1);
}

// Everything that keeps `posture` from being a feasible start, one Diagnostic each, in the
// order of the posture file: the arms that miss the tool, the joints outside their limits,
// then the contact point and the tool angle.
std::vector<Diagnostic> posture_problems(const Model& model, const Posture& posture,
                                         const std::string& file) {
  std::vector<Diagnostic> out;
  Data data(model);
  const Evaluation& ev = evaluate(model, data, posture.q, posture.blade);
  if (ev.status == EvalStatus::not_closed) {
    out = closure_diagnostics(model, ev, posture.q, file);
    return out;  // the bounds of a posture that does not close mean nothing
  }
  const Problem& problem = model.problem();
  for (int arm = 0; arm < model.num_arms(); ++arm) {
    const ArmSpec& spec = problem.arms[arm];
    for (std::size_t k = 0; k < spec.joints.size(); ++k) {
      const double q = posture.q[model.joint_offset(arm) + static_cast<int>(k)];
      const Interval& limits = spec.joints[k].limits;
      if (q < limits.lo - kBoundTolerance || q > limits.hi + kBoundTolerance) {
        out.push_back({file, "/joints/" + json_pointer_token(spec.name) + "/" + std::to_string(k),
                       "joint " + quoted_joint(spec.name, spec.joints[k].name) +
                           " is outside its limits [" + number(limits.lo) + ", " +
                           number(limits.hi) + "], got " + number(q)});
      }
    }
  }
  if (ev.status == EvalStatus::singular) {
    out.push_back({file, "", "singular posture: the loop constraints lose rank or the effective "
                             "mass along the cutting direction is unbounded"});
    return out;
  }
  for (const std::string& v : violations(model, ev, posture.q)) {
    const WorkspaceBox& box = problem.task.workspace;
    if (v == "workspace") {
      out.push_back({file, "/blade",
                     "the contact point (" + number(ev.p_WC.x()) + ", " + number(ev.p_WC.y()) +
                         ") is outside task.workspace x [" + number(box.x.lo) + ", " +
                         number(box.x.hi) + "], y [" + number(box.y.lo) + ", " +
                         number(box.y.hi) + "]"});
    } else if (v == "tool_angle") {
      const Interval& range = problem.task.tool_angle;
      out.push_back({file, "", "the tool angle " + number(ev.tool_angle) +
                                   " is outside task.tool_angle [" + number(range.lo) + ", " +
                                   number(range.hi) + "] (modulo 2 pi)"});
    } else if (v == "stroke") {
      out.push_back({file, "", "the arms cannot move the contact point along task.direction "
                               "in this posture: no stroke is possible"});
    }
  }
  // The stroke's joints beyond their max_rate, in the order of the posture file.
  const Stroke& stroke = ev.stroke;
  if (stroke.computed && stroke.possible && stroke.limited &&
      stroke.peak_rate_ratio > 1 + kBoundTolerance) {
    for (int arm = 0; arm < model.num_arms(); ++arm) {
      const ArmSpec& spec = problem.arms[arm];
      for (std::size_t k = 0; k < spec.joints.size(); ++k) {
        const auto& max_rate = spec.joints[k].max_rate;
        const double rate = stroke.joint_rates[model.joint_offset(arm) + static_cast<int>(k)];
        if (!max_rate || std::abs(rate) <= *max_rate * (1 + kBoundTolerance)) continue;
        out.push_back({file, "/joints/" + json_pointer_token(spec.name) + "/" + std::to_string(k),
                       "the stroke needs joint " + quoted_joint(spec.name, spec.joints[k].name) +
                           " at " + number(std::abs(rate)) + " rad/s, above its max_rate " +
                           number(*max_rate) + " (least peak rate ratio " +
                           number(stroke.peak_rate_ratio) + ")"});
      }
    }
  }
  return out;
}

// A version-2 (spatial) problem: the problem's rules, then with a posture: it reads, closes,
// keeps every joint within its limits and is not singular. (Spatial problems have no
// workspace, tool-angle or stroke bounds.)
void run_spatial_validate(const ValidateOptions& o, const nlohmann::json& doc) {
  std::vector<Diagnostic> problems = validate_spatial_problem(doc, o.problem);
  if (!problems.empty()) throw InputError(std::move(problems));
  SpatialProblem problem = parse_spatial_problem(doc, o.problem);
  const std::string summary = count(problem.arms.size(), "arm") + ", " +
                              count(static_cast<std::size_t>(problem.num_joints()), "joint") +
                              ", spatial";
  if (o.posture.empty()) {
    std::cout << o.problem << ": valid (" << summary << ")" << std::endl;
    return;
  }
  const Posture posture = load_spatial_posture(o.posture, problem);
  const SpatialModel model(std::move(problem));
  SpatialData data(model);
  const SpatialEvaluation& ev = evaluate(model, data, posture.q, posture.blade);
  if (ev.status == EvalStatus::not_closed) {
    throw InputError(spatial_closure_diagnostics(ev, o.posture));
  }
  std::vector<Diagnostic> bad;
  for (int arm = 0; arm < model.num_arms(); ++arm) {
    const SpatialArm& spec = model.problem().arms[arm];
    for (std::size_t k = 0; k < spec.joints.size(); ++k) {
      const double q = posture.q[model.joint_offset(arm) + static_cast<int>(k)];
      const Interval& limits = spec.joints[k].limits;
      if (q < limits.lo - kBoundTolerance || q > limits.hi + kBoundTolerance) {
        bad.push_back({o.posture,
                       "/joints/" + json_pointer_token(spec.name) + "/" + std::to_string(k),
                       "joint " + quoted_joint(spec.name, spec.joints[k].name) +
                           " is outside its limits [" + number(limits.lo) + ", " +
                           number(limits.hi) + "], got " + number(q)});
      }
    }
  }
  if (ev.status == EvalStatus::singular) {
    bad.push_back({o.posture, "", "singular posture: the welds lose rank or the effective "
                                  "mass along the cutting direction is unbounded"});
  }
  if (!bad.empty()) throw InputError(std::move(bad));
  std::cout << o.problem << ": valid (" << summary << ")\n"
            << o.posture << ": a feasible posture that closes" << std::endl;
}

void run_validate(const ValidateOptions& o) {
  const nlohmann::json doc = read_json_file(o.problem);
  if (problem_document_version(doc) == 2) {
    run_spatial_validate(o, doc);
    return;
  }
  std::vector<Diagnostic> problems = validate_problem(doc, o.problem);
  if (!problems.empty()) throw InputError(std::move(problems));
  Problem problem = parse_problem(doc, o.problem);
  const std::string summary = count(problem.arms.size(), "arm") + ", " +
                              count(static_cast<std::size_t>(problem.num_joints()), "joint");
  if (o.posture.empty()) {
    std::cout << o.problem << ": valid (" << summary << ")" << std::endl;
    return;
  }
  const Posture posture = load_posture(o.posture, problem);
  const Model model(std::move(problem));
  if (auto bad = posture_problems(model, posture, o.posture); !bad.empty()) {
    throw InputError(std::move(bad));
  }
  std::cout << o.problem << ": valid (" << summary << ")\n"
            << o.posture << ": a feasible posture that closes" << std::endl;
}

}  // namespace

void add_validate(CLI::App& app) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Check a problem file; list every problem in it, one line each.");
  cmd->footer(kFooter);
  cmd->add_option("PROBLEM", o->problem, "problem file (sawopt.problem)")->required();
  cmd->add_option("--posture", o->posture,
                  "also check this posture file: reads, closes, within every bound")
      ->option_text("POSTURE");
  cmd->callback([o] { run_validate(*o); });
}

}  // namespace sawopt::cli
