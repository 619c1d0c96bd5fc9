// bench_spatial: how fast is the spatial kernel (sawopt::evaluate on a SpatialModel, and
// evaluate_with_gradient), does it allocate, and how does its arm-0 route compare with the
// straightforward general route (SpatialSolver::general: every arm's joint rates and the
// tool's twist as coordinates, the welds' null space from an SVD) in the same run?
// Prints figures; not a test.
//
//   bench_spatial [--seconds S] [--runs N] [PROBLEM.json POSTURE.json]...
//   bench_spatial --profile evaluate|gradient|general N [PROBLEM.json POSTURE.json]
//
// The second form only runs N calls of one kernel on the first problem (for perf or
// valgrind --tool=callgrind).
// Without files: the bundled version-2 problems with their postures (problems/), and the
// paper's planar problems written as version 2 (each planar wrist a joint and a massless
// hand link, as the tests' embedding does), the source dir taken from __FILE__.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reference/spatial_random.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/spatial_io.hpp"

#include "alloc_counter.hpp"
#include "timing.hpp"

namespace {

namespace fs = std::filesystem;
using sawopt::SpatialSolver;

struct Case {
  std::string name;
  sawopt::SpatialProblem problem;
  Eigen::VectorXd q;
  double s = 0;
};

fs::path source_dir() { return fs::path(__FILE__).parent_path().parent_path(); }

std::vector<Case> bundled_cases() {
  const fs::path problems = source_dir() / "problems";
  std::vector<Case> out;
  for (const char* name : {"paper-single-arm", "paper-dual-arm"}) {
    const sawopt::Problem planar = sawopt::load_problem(problems / (std::string(name) + ".json"));
    const sawopt::Posture posture =
        sawopt::load_posture(problems / "postures" / (std::string(name) + ".json"), planar);
    out.push_back({std::string(name) + " (as v2)", sawopt::reference::embed_planar(planar),
                   posture.q, posture.blade});
  }
  for (const char* name : {"human-arm-saw", "crosscut-two-people", "dual-robot-saw-3d"}) {
    const fs::path file = problems / (std::string(name) + ".json");
    const fs::path posture_file = problems / "postures" / (std::string(name) + ".json");
    if (!fs::exists(file) || !fs::exists(posture_file)) {
      std::cerr << "bench_spatial: " << file.string() << " or its posture is missing; skipped\n";
      continue;
    }
    sawopt::SpatialProblem problem = sawopt::load_spatial_problem(file);
    const sawopt::Posture posture = sawopt::load_spatial_posture(posture_file, problem);
    out.push_back({name, std::move(problem), posture.q, posture.blade});
  }
  return out;
}

struct Row {
  std::string name;
  int arms = 0, joints = 0;
  bench::Stats automatic, general, gradient;
  double allocs_automatic = 0, allocs_general = 0, allocs_gradient = 0;
  double agreement = 0;  // largest relative difference of F_imp, m_eff, w_ii between routes
};

using bench::allocs_per_call;

Row measure(const Case& c, double seconds, int runs) {
  const sawopt::SpatialModel model(c.problem);
  sawopt::SpatialData data(model);
  sawopt::SpatialGradient gradient(model);
  Row row{c.name, model.num_arms(), model.num_joints()};

  const sawopt::SpatialEvaluation a = sawopt::evaluate(model, data, c.q, c.s);
  const sawopt::SpatialEvaluation b = sawopt::evaluate(model, data, c.q, c.s, SpatialSolver::general);
  if (a.status != sawopt::EvalStatus::ok || b.status != sawopt::EvalStatus::ok) {
    throw std::runtime_error(c.name + ": the posture does not evaluate (status not ok)");
  }
  auto rel = [](double x, double y) { return std::abs(x - y) / std::max({std::abs(x), std::abs(y), 1e-300}); };
  row.agreement = std::max({rel(a.F_imp, b.F_imp), rel(a.effective_mass, b.effective_mass),
                            rel(a.w_ii, b.w_ii)});

  auto automatic = [&](long iters) {
    for (long k = 0; k < iters; ++k) bench::g_sink = sawopt::evaluate(model, data, c.q, c.s).F_imp;
  };
  auto general = [&](long iters) {
    for (long k = 0; k < iters; ++k) {
      bench::g_sink = sawopt::evaluate(model, data, c.q, c.s, SpatialSolver::general).F_imp;
    }
  };
  auto with_gradient = [&](long iters) {
    for (long k = 0; k < iters; ++k) {
      sawopt::evaluate_with_gradient(model, data, c.q, c.s, gradient);
      bench::g_sink = gradient.dF_imp_dq[0];
    }
  };
  bench::time_pair(automatic, general, seconds, runs, row.automatic, row.general);
  bench::Stats unused;
  bench::time_pair(with_gradient, automatic, seconds, runs, row.gradient, unused);
  row.allocs_automatic = allocs_per_call(automatic, 1000);
  row.allocs_general = allocs_per_call(general, 1000);
  row.allocs_gradient = allocs_per_call(with_gradient, 1000);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 0.3;
  int runs = 7;
  std::string profile;
  long profile_calls = 0;
  std::vector<Case> cases;
  try {
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--seconds" && i + 1 < argc) {
        seconds = std::stod(argv[++i]);
      } else if (arg == "--runs" && i + 1 < argc) {
        runs = std::stoi(argv[++i]);
      } else if (arg == "--profile" && i + 2 < argc) {
        profile = argv[++i];
        profile_calls = std::stol(argv[++i]);
        if (profile != "evaluate" && profile != "gradient" && profile != "general") {
          std::cerr << "bench_spatial: --profile takes evaluate, gradient or general\n";
          return 2;
        }
      } else if (!arg.empty() && arg[0] == '-') {
        std::cerr << "usage: bench_spatial [--seconds S] [--runs N] [PROBLEM.json POSTURE.json]...\n";
        return 2;
      } else {
        files.push_back(arg);
      }
    }
    if (files.size() % 2 != 0) {
      std::cerr << "bench_spatial: give problems and postures in pairs\n";
      return 2;
    }
    for (std::size_t k = 0; k < files.size(); k += 2) {
      sawopt::SpatialProblem problem = sawopt::load_spatial_problem(files[k]);
      const sawopt::Posture posture = sawopt::load_spatial_posture(files[k + 1], problem);
      cases.push_back({fs::path(files[k]).stem().string(), std::move(problem), posture.q, posture.blade});
    }
    if (cases.empty()) cases = bundled_cases();
    if (!profile.empty()) {
      const Case& c = cases.front();
      const sawopt::SpatialModel model(c.problem);
      sawopt::SpatialData data(model);
      sawopt::SpatialGradient gradient(model);
      for (long k = 0; k < profile_calls; ++k) {
        if (profile == "evaluate") {
          bench::g_sink = sawopt::evaluate(model, data, c.q, c.s).F_imp;
        } else if (profile == "general") {
          bench::g_sink = sawopt::evaluate(model, data, c.q, c.s, SpatialSolver::general).F_imp;
        } else {
          bench::g_sink = sawopt::evaluate_with_gradient(model, data, c.q, c.s, gradient).F_imp;
        }
      }
      std::printf("bench_spatial: %ld calls of %s on %s\n", profile_calls, profile.c_str(), c.name.c_str());
      return 0;
    }

    std::printf("bench_spatial: ns per call, this thread's CPU time, median of %d runs of %.2f s "
                "(wall median in brackets)\n", runs, seconds);
    std::printf("%-28s %4s %6s | %16s | %16s %7s | %16s %7s | %s\n", "problem", "arms", "joints",
                "evaluate", "general route", "ratio", "with gradient", "ratio", "allocs/call, route agreement");
    for (const Case& c : cases) {
      const Row r = measure(c, seconds, runs);
      std::printf("%-28s %4d %6d | %7.0f (%6.0f) | %7.0f (%6.0f) %6.2fx | %7.0f (%6.0f) %6.2fx | %g %g %g, %.1e\n",
                  r.name.c_str(), r.arms, r.joints, r.automatic.cpu_median, r.automatic.median,
                  r.general.cpu_median, r.general.median,
                  r.general.cpu_median / r.automatic.cpu_median, r.gradient.cpu_median,
                  r.gradient.median, r.gradient.cpu_median / r.automatic.cpu_median,
                  r.allocs_automatic, r.allocs_general, r.allocs_gradient, r.agreement);
    }
    std::printf("ratio: general route / evaluate, and with gradient / evaluate (CPU medians)\n");
  } catch (const std::exception& e) {
    std::cerr << "bench_spatial: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
