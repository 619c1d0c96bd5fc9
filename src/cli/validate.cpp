// sawopt validate PROBLEM
// Checks a problem file and says everything that is wrong with it (CONTRACT 4).

#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sawopt/error.hpp"
#include "sawopt/problem_io.hpp"

namespace sawopt::cli {
namespace {

std::string count(std::size_t n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

void run_validate(const std::string& file) {
  const nlohmann::json doc = read_json_file(file);
  std::vector<Diagnostic> problems = validate_problem(doc, file);
  if (!problems.empty()) throw InputError(std::move(problems));
  const Problem problem = parse_problem(doc, file);
  std::cout << file << ": valid (" << count(problem.arms.size(), "arm") << ", "
            << count(static_cast<std::size_t>(problem.num_joints()), "joint") << ")"
            << std::endl;
}

}  // namespace

void add_validate(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Check a problem file; list every problem in it, one line each.");
  cmd->add_option("PROBLEM", *file, "problem file (sawopt.problem)")->required();
  cmd->callback([file] { run_validate(*file); });
}

}  // namespace sawopt::cli
