// Tests of nlp.hpp: the NLopt global stage and the Ipopt refinement on small problems with
// known solutions, their contract on exceptions, stopping, infeasibility, determinism and
// threads. Each problem counts its own evaluate() calls, the independent record the
// adapters' `evaluations` is checked against; results are re-evaluated here.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "sawopt/nlp.hpp"

namespace {

using sawopt::NlpProblem;
using sawopt::NlpResult;

// Counts calls; can throw on call `throw_on`, and set `*cancel` after `cancel_after` calls.
class Instrumented : public NlpProblem {
 public:
  int calls = 0;
  int throw_on = 0;      ///< 0: never
  int cancel_after = 0;  ///< 0: never
  std::atomic<bool>* cancel = nullptr;

  double evaluate(const double* x, double* g, double* grad_f, double* jac_g) final {
    ++calls;
    if (calls == throw_on)
      throw EvaluationFailure("evaluate failed on call " + std::to_string(calls));
    if (cancel != nullptr && calls == cancel_after) cancel->store(true);
    return compute(x, g, grad_f, jac_g);
  }

  struct EvaluationFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
  };

 protected:
  virtual double compute(const double* x, double* g, double* grad_f, double* jac_g) const = 0;
};

// minimize (x-2)^2 + (y-1)^2  s.t.  x^2 - y <= 0,  x + y <= 2.
// Convex; KKT at (1,1): -grad f = (2,0) = 2/3 (2,-1) + 2/3 (1,1), both multipliers > 0.
class Constrained : public Instrumented {
 public:
  int dimension() const override { return 2; }
  int num_constraints() const override { return 2; }
  void bounds(double* lower, double* upper) const override {
    lower[0] = -1.7, upper[0] = 3.1;  // asymmetric: (1,1) is no DIRECT sample centre
    lower[1] = -2.3, upper[1] = 2.9;
  }

 protected:
  double compute(const double* x, double* g, double* grad_f, double* jac_g) const override {
    if (g != nullptr) {
      g[0] = x[0] * x[0] - x[1];
      g[1] = x[0] + x[1] - 2;
    }
    if (grad_f != nullptr) {
      grad_f[0] = 2 * (x[0] - 2);
      grad_f[1] = 2 * (x[1] - 1);
    }
    if (jac_g != nullptr) {
      jac_g[0] = 2 * x[0], jac_g[1] = -1;
      jac_g[2] = 1, jac_g[3] = 1;
    }
    return (x[0] - 2) * (x[0] - 2) + (x[1] - 1) * (x[1] - 1);
  }
};

// Shifted Rastrigin, unconstrained: sum z_i^2 + 10 (1 - cos 2 pi z_i), z = x - c. Global
// minimum 0 at x = c; a local minimum near every integer z.
class Rastrigin : public Instrumented {
 public:
  static constexpr double c[2] = {0.37, -0.81};
  int dimension() const override { return 2; }
  int num_constraints() const override { return 0; }
  void bounds(double* lower, double* upper) const override {
    lower[0] = lower[1] = -4.0;
    upper[0] = upper[1] = 4.5;
  }

 protected:
  double compute(const double* x, double* g, double* grad_f, double* jac_g) const override {
    (void)g, (void)jac_g;  // m = 0: both null
    constexpr double w = 2 * std::numbers::pi;
    double f = 0;
    for (int i = 0; i < 2; ++i) {
      const double z = x[i] - c[i];
      f += z * z + 10 * (1 - std::cos(w * z));
      if (grad_f != nullptr) grad_f[i] = 2 * z + 10 * w * std::sin(w * z);
    }
    return f;
  }
};

// Extended Rosenbrock in 6 variables with one inactive constraint |x|^2 <= 20: Ipopt needs
// many evaluations from the classical start, so an exception on call 50 happens inside it.
class Rosenbrock : public Instrumented {
 public:
  static constexpr int n = 6;
  int dimension() const override { return n; }
  int num_constraints() const override { return 1; }
  void bounds(double* lower, double* upper) const override {
    for (int i = 0; i < n; ++i) lower[i] = -2.0, upper[i] = 2.5;
  }
  static std::vector<double> start() { return {-1.2, 1, -1.2, 1, -1.2, 1}; }
  /// Enough iterations for more than 50 evaluations (L-BFGS needs about 300 to converge).
  static sawopt::RefineOptions refine() {
    sawopt::RefineOptions options;
    options.max_iterations = 60;
    return options;
  }

 protected:
  double compute(const double* x, double* g, double* grad_f, double* jac_g) const override {
    double f = 0;
    if (grad_f != nullptr) std::fill(grad_f, grad_f + n, 0.0);
    for (int i = 0; i + 1 < n; ++i) {
      const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
      f += 100 * a * a + b * b;
      if (grad_f != nullptr) {
        grad_f[i] += -400 * a * x[i] - 2 * b;
        grad_f[i + 1] += 200 * a;
      }
    }
    if (g != nullptr) {
      g[0] = -20;
      for (int i = 0; i < n; ++i) g[0] += x[i] * x[i];
    }
    if (jac_g != nullptr)
      for (int i = 0; i < n; ++i) jac_g[i] = 2 * x[i];
    return f;
  }
};

// g = 1 everywhere: no point is feasible.
class Infeasible : public Instrumented {
 public:
  int dimension() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(double* lower, double* upper) const override {
    lower[0] = lower[1] = -1.0;
    upper[0] = upper[1] = 2.0;
  }

 protected:
  double compute(const double* x, double* g, double* grad_f, double* jac_g) const override {
    if (g != nullptr) g[0] = 1;
    if (grad_f != nullptr) grad_f[0] = 2 * x[0], grad_f[1] = 2 * x[1];
    if (jac_g != nullptr) jac_g[0] = jac_g[1] = 0;
    return x[0] * x[0] + x[1] * x[1];
  }
};

// What the adapters promise about any result: f and the violation are those of x, and
// `evaluations` is the problem's own count.
void check_consistent(Instrumented& problem, const NlpResult& r, double feasibility_tolerance) {
  const int n = problem.dimension(), m = problem.num_constraints();
  REQUIRE(static_cast<int>(r.x.size()) == n);
  CHECK(r.evaluations == problem.calls);
  std::vector<double> g(m), lower(n), upper(n);
  problem.bounds(lower.data(), upper.data());
  const int calls = problem.calls;
  const double f = problem.evaluate(r.x.data(), g.data(), nullptr, nullptr);
  problem.calls = calls;
  CHECK(r.f == f);
  double violation = 0;
  for (int i = 0; i < n; ++i)
    violation = std::max({violation, lower[i] - r.x[i], r.x[i] - upper[i]});
  for (int j = 0; j < m; ++j) violation = std::max(violation, g[j]);
  CHECK(r.max_violation == violation);
  CHECK(r.feasible == (violation <= feasibility_tolerance));
}

sawopt::GlobalOptions direct(int max_evaluations) {
  sawopt::GlobalOptions options;
  options.algorithm = "GN_ORIG_DIRECT_L";
  options.max_evaluations = max_evaluations;
  return options;
}

}  // namespace

TEST_CASE("nlp: the constrained problem, globally by DIRECT and refined by Ipopt") {
  // DIRECT-L (NLopt's own, inside AUGLAG since it takes no constraints) reaches (1,1).
  Constrained problem;
  auto options = direct(3000);
  options.algorithm = "GN_DIRECT_L";
  const NlpResult global = sawopt::nlopt_global(problem, options);
  check_consistent(problem, global, options.feasibility_tolerance);
  CHECK(global.feasible);
  CHECK(global.status == "NLOPT_MAXEVAL_REACHED");
  CHECK(global.evaluations == 3000);
  CHECK_FALSE(global.cut_short);
  CHECK(std::abs(global.x[0] - 1) < 1e-3);
  CHECK(std::abs(global.x[1] - 1) < 1e-3);
  CHECK(std::abs(global.f - 1) < 1e-3);

  // Gablonsky's original DIRECT-L treats infeasible samples as hidden constraints and stalls
  // short of an optimum in a corner of the feasible set (here at (0.9667, 1) from 1000 to
  // 18000 evaluations); it still gives a feasible point in the right basin.
  Constrained original;
  const NlpResult coarse = sawopt::nlopt_global(original, direct(1000));
  check_consistent(original, coarse, 1e-8);
  CHECK(coarse.feasible);
  CHECK(coarse.evaluations <= 1000);
  CHECK(std::abs(coarse.x[0] - 1) < 0.05);
  CHECK(std::abs(coarse.x[1] - 1) < 0.05);

  // Both Hessians: central differences of the exact gradients (the default) and L-BFGS.
  for (const auto hessian : {sawopt::RefineOptions::Hessian::differences,
                             sawopt::RefineOptions::Hessian::limited_memory})
  for (const std::vector<double>& x0 : {global.x, coarse.x, std::vector<double>{-1.5, 2.5}}) {
    CAPTURE(x0[0]);
    CAPTURE(static_cast<int>(hessian));
    Constrained fresh;
    sawopt::RefineOptions refine;
    refine.hessian = hessian;
    const NlpResult refined = sawopt::ipopt_refine(fresh, x0, refine);
    check_consistent(fresh, refined, refine.feasibility_tolerance);
    CHECK(refined.feasible);
    CHECK(refined.status == "Solve_Succeeded");
    CHECK_FALSE(refined.cut_short);
    CHECK(std::abs(refined.x[0] - 1) < 1e-7);
    CHECK(std::abs(refined.x[1] - 1) < 1e-7);
    CHECK(std::abs(refined.f - 1) < 1e-7);
  }
}

TEST_CASE("nlp: multimodal: DIRECT finds the global minimum, Ipopt from a bad start a local one") {
  Rastrigin problem;
  const auto options = direct(2000);
  const NlpResult global = sawopt::nlopt_global(problem, options);
  check_consistent(problem, global, options.feasibility_tolerance);
  CHECK(std::abs(global.x[0] - Rastrigin::c[0]) < 1e-2);
  CHECK(std::abs(global.x[1] - Rastrigin::c[1]) < 1e-2);
  CHECK(global.f < 1e-2);

  // Refinement from the global point stays in its basin and never makes it worse.
  Rastrigin again;
  const NlpResult refined = sawopt::ipopt_refine(again, global.x, {});
  check_consistent(again, refined, 1e-8);
  CHECK(refined.f <= global.f + 1e-12);
  CHECK(std::abs(refined.x[0] - Rastrigin::c[0]) < 1e-7);
  CHECK(std::abs(refined.x[1] - Rastrigin::c[1]) < 1e-7);

  // From z = (2.9, -2.1) Ipopt converges to some local minimum (near integer z, where the
  // gradient vanishes), not the global one.
  Rastrigin local;
  const NlpResult stuck =
      sawopt::ipopt_refine(local, {Rastrigin::c[0] + 2.9, Rastrigin::c[1] - 2.1}, {});
  check_consistent(local, stuck, 1e-8);
  CHECK(stuck.status == "Solve_Succeeded");
  std::vector<double> grad(2);
  local.evaluate(stuck.x.data(), nullptr, grad.data(), nullptr);
  for (int i = 0; i < 2; ++i) {
    const double z = stuck.x[i] - Rastrigin::c[i];
    CHECK(std::abs(z - std::round(z)) < 0.05);
    CHECK(std::abs(grad[i]) < 1e-6);
  }
  CHECK(stuck.f > global.f + 0.9);  // the smallest local minimum above 0 is about 0.995
}

TEST_CASE("nlp: an exception from evaluate() leaves both solvers; the next run is normal") {
  // Baselines, and the evidence that call 50 happens inside each solver.
  Rosenbrock reference_problem;
  const NlpResult reference_global = sawopt::nlopt_global(reference_problem, direct(500));
  REQUIRE(reference_global.evaluations > 50);
  Rosenbrock reference_local_problem;
  const NlpResult reference_local =
      sawopt::ipopt_refine(reference_local_problem, Rosenbrock::start(), Rosenbrock::refine());
  REQUIRE(reference_local.evaluations > 50);
  CHECK(reference_global.evaluations == 500);  // a hard budget, even for the original DIRECT

  for (const int n : {1, 5, 50}) {  // 1: NLopt's original DIRECT must not be stopped there
    CAPTURE(n);
    const std::string message = "evaluate failed on call " + std::to_string(n);
    Rosenbrock problem;

    problem.throw_on = n;
    CHECK_THROWS_WITH_AS(sawopt::nlopt_global(problem, direct(500)), message.c_str(),
                         Instrumented::EvaluationFailure);
    CHECK(problem.calls == n);  // nothing evaluated after the failure

    problem.calls = 0;
    CHECK_THROWS_WITH_AS(sawopt::ipopt_refine(problem, Rosenbrock::start(), Rosenbrock::refine()),
                         message.c_str(), Instrumented::EvaluationFailure);
    CHECK(problem.calls == n);

    problem.calls = 0;
    problem.throw_on = 0;
    const NlpResult global = sawopt::nlopt_global(problem, direct(500));
    CHECK(global.x == reference_global.x);
    CHECK(global.evaluations == reference_global.evaluations);
    CHECK(global.status == reference_global.status);

    problem.calls = 0;
    const NlpResult local =
        sawopt::ipopt_refine(problem, Rosenbrock::start(), Rosenbrock::refine());
    CHECK(local.x == reference_local.x);
    CHECK(local.evaluations == reference_local.evaluations);
    CHECK(local.status == reference_local.status);
  }
}

TEST_CASE("nlp: the cancel flag and a past deadline cut both solvers short with a point") {
  const std::vector<double> x0{-1.5, 2.5};  // feasible: 2.25 - 2.5 <= 0, -1.5 + 2.5 <= 2

  SUBCASE("cancel flag set inside evaluate() after K calls") {
    constexpr int k = 7;
    std::atomic<bool> cancel{false};
    Constrained problem;
    problem.cancel = &cancel;
    problem.cancel_after = k;
    auto options = direct(3000);
    options.stop.cancel = &cancel;
    const NlpResult global = sawopt::nlopt_global(problem, options);
    check_consistent(problem, global, options.feasibility_tolerance);
    CHECK(global.cut_short);
    CHECK(global.status == "NLOPT_FORCED_STOP");
    CHECK(global.evaluations == k);  // checked after every evaluation

    cancel = false;
    Constrained local;
    local.cancel = &cancel;
    local.cancel_after = k;
    sawopt::RefineOptions refine;
    refine.stop.cancel = &cancel;
    const NlpResult refined = sawopt::ipopt_refine(local, x0, refine);
    check_consistent(local, refined, refine.feasibility_tolerance);
    CHECK(refined.cut_short);
    CHECK(refined.status == "User_Requested_Stop");
    CHECK(refined.evaluations >= k);
    CHECK(refined.evaluations < k + 10);  // checked once per Ipopt iteration
    CHECK(refined.feasible);              // x0 was
    CHECK(refined.f <= 3.5 * 3.5 + 1.5 * 1.5);
  }

  SUBCASE("deadline in the past") {
    const auto past = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    Constrained problem;
    auto options = direct(3000);
    options.stop.deadline = past;
    const NlpResult global = sawopt::nlopt_global(problem, options);
    check_consistent(problem, global, options.feasibility_tolerance);
    CHECK(global.cut_short);
    CHECK(global.status == "NLOPT_FORCED_STOP");
    CHECK(global.evaluations == 1);

    Constrained local;
    sawopt::RefineOptions refine;
    refine.stop.deadline = past;
    const NlpResult refined = sawopt::ipopt_refine(local, x0, refine);
    check_consistent(local, refined, refine.feasibility_tolerance);
    CHECK(refined.cut_short);
    CHECK(refined.status == "User_Requested_Stop");
    CHECK(refined.feasible);
    CHECK(refined.f <= 3.5 * 3.5 + 1.5 * 1.5);  // x0 or better
  }
}

TEST_CASE("nlp: two runs give identical results") {
  Constrained a, b;
  const NlpResult ga = sawopt::nlopt_global(a, direct(1000));
  const NlpResult gb = sawopt::nlopt_global(b, direct(1000));
  CHECK(ga.x == gb.x);
  CHECK(ga.evaluations == gb.evaluations);

  const NlpResult ra = sawopt::ipopt_refine(a, ga.x, {});
  const NlpResult rb = sawopt::ipopt_refine(b, gb.x, {});
  CHECK(ra.x == rb.x);
  CHECK(ra.evaluations == rb.evaluations);

  // A stochastic algorithm repeats itself under the same seed.
  auto isres = direct(1500);
  isres.algorithm = "GN_ISRES";
  isres.seed = 42;
  Constrained c, d;
  const NlpResult ic = sawopt::nlopt_global(c, isres);
  const NlpResult id = sawopt::nlopt_global(d, isres);
  CHECK(ic.x == id.x);
  CHECK(ic.feasible);
  CHECK(std::abs(ic.x[0] - 1) < 0.1);
  CHECK(std::abs(ic.x[1] - 1) < 0.1);
}

TEST_CASE("nlp: an infeasible problem returns feasible = false") {
  Infeasible problem;
  const auto options = direct(300);
  const NlpResult global = sawopt::nlopt_global(problem, options);
  check_consistent(problem, global, options.feasibility_tolerance);
  CHECK_FALSE(global.feasible);
  CHECK(global.max_violation == 1);

  Infeasible local;
  const NlpResult refined = sawopt::ipopt_refine(local, {0.5, 0.5}, {});
  check_consistent(local, refined, 1e-8);
  CHECK_FALSE(refined.feasible);
  CHECK(refined.max_violation == 1);
  CHECK_FALSE(refined.cut_short);
}

TEST_CASE("nlp: algorithms without constraint support run inside AUGLAG") {
  Constrained problem;
  auto options = direct(4000);
  options.algorithm = "LN_NELDERMEAD";
  options.x0 = {0.0, 0.0};
  const NlpResult r = sawopt::nlopt_global(problem, options);
  check_consistent(problem, r, options.feasibility_tolerance);
  CHECK(std::abs(r.x[0] - 1) < 1e-3);
  CHECK(std::abs(r.x[1] - 1) < 1e-3);
}

TEST_CASE("nlp: bad options are reported by name") {
  Constrained problem;
  auto options = direct(100);
  options.algorithm = "GN_NO_SUCH";
  CHECK_THROWS_WITH_AS(sawopt::nlopt_global(problem, options),
                       "nlopt_global: unknown NLopt algorithm \"GN_NO_SUCH\"",
                       std::invalid_argument);
  options = direct(0);
  CHECK_THROWS_WITH_AS(sawopt::nlopt_global(problem, options),
                       "nlopt_global: max_evaluations must be > 0, got 0", std::invalid_argument);
  CHECK_THROWS_WITH_AS(sawopt::ipopt_refine(problem, {1.0}, {}),
                       "ipopt_refine: x0 has 1 entries, the problem 2", std::invalid_argument);
  sawopt::RefineOptions refine;
  refine.tolerance = -1;
  CHECK_THROWS_WITH_AS(sawopt::ipopt_refine(problem, {0.0, 0.0}, refine),
                       "ipopt_refine: Ipopt rejected tol = -1", std::invalid_argument);
}

TEST_CASE("nlp: solves in two threads at once give the serial results") {
  const auto options = direct(1000);
  Constrained serial_constrained;
  Rastrigin serial_rastrigin;
  const NlpResult s1 = sawopt::nlopt_global(serial_constrained, options);
  const NlpResult s2 = sawopt::nlopt_global(serial_rastrigin, options);
  const std::vector<double> x0{-1.5, 2.5};
  Rosenbrock serial_rosenbrock;
  const NlpResult r1 = sawopt::ipopt_refine(serial_constrained, x0, {});
  const NlpResult r2 =
      sawopt::ipopt_refine(serial_rosenbrock, Rosenbrock::start(), Rosenbrock::refine());

  for (int repeat = 0; repeat < 2; ++repeat) {
    Constrained pc;
    Rastrigin pr;
    NlpResult t1, t2;
    {
      std::jthread a([&] { t1 = sawopt::nlopt_global(pc, options); });
      std::jthread b([&] { t2 = sawopt::nlopt_global(pr, options); });
    }
    CHECK(t1.x == s1.x);
    CHECK(t1.evaluations == s1.evaluations);
    CHECK(t2.x == s2.x);
    CHECK(t2.evaluations == s2.evaluations);

    Constrained qc;
    Rosenbrock qr;
    NlpResult u1, u2;
    {
      std::jthread a([&] { u1 = sawopt::ipopt_refine(qc, x0, {}); });
      std::jthread b(
          [&] { u2 = sawopt::ipopt_refine(qr, Rosenbrock::start(), Rosenbrock::refine()); });
    }
    CHECK(u1.x == r1.x);
    CHECK(u1.status == r1.status);
    CHECK(u2.x == r2.x);
    CHECK(u2.status == r2.status);
  }
}
