// nlopt_global(): NLopt's global stage over NlpProblem, the one problem type.
//
// NLopt asks for f and for g in separate callbacks, usually at the same x one after the
// other; one NlpProblem::evaluate() gives both, so the last point is cached by value. The
// point returned is our own incumbent, not NLopt's x: COBYLA returns its last point and
// SLSQP may call an infeasible point a success, and after a forced stop x is unspecified.

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "sawopt/nlp.hpp"

namespace sawopt {
namespace detail {  // defined in nlp.cpp
double max_violation(int n, const double* x, const double* lower, const double* upper, int m,
                     const double* g);
bool offer(NlpResult& best, int n, const double* x, double f, double violation,
           double feasibility_tolerance);
}  // namespace detail

namespace {

std::string status_name(nlopt::result result) {
  switch (result) {
    case nlopt::FAILURE: return "NLOPT_FAILURE";
    case nlopt::INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP: return "NLOPT_FORCED_STOP";
    case nlopt::SUCCESS: return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_UNKNOWN_RESULT_" + std::to_string(static_cast<int>(result));
  }
}

// One run's state, reached from NLopt's callbacks through their void* data.
class Run {
 public:
  Run(NlpProblem& problem, const GlobalOptions& options)
      : problem_(problem),
        n_(problem.dimension()),
        m_(problem.num_constraints()),
        lower_(n_),
        upper_(n_),
        options_(options),
        x_(n_),
        g_(m_),
        grad_f_(n_),
        jac_g_(static_cast<std::size_t>(m_) * n_) {
    problem.bounds(lower_.data(), upper_.data());
  }

  int n() const { return n_; }
  int m() const { return m_; }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  void attach(nlopt::opt* opt) { opt_ = opt; }

  // nlopt_func: f(x) and its gradient when NLopt asks for one.
  static double objective(unsigned n, const double* x, double* grad, void* data) {
    Run& run = *static_cast<Run*>(data);
    if (++run.objective_calls_ > 1 && run.halted_) run.opt_->force_stop();  // see halt()
    const bool ok = run.at(x, grad != nullptr);
    if (grad != nullptr) {
      if (ok) std::copy(run.grad_f_.begin(), run.grad_f_.end(), grad);
      else std::fill(grad, grad + n, 0.0);
    }
    return ok ? run.f_ : HUGE_VAL;
  }

  // nlopt_mfunc: all of g(x) at once, and its row-major m x n Jacobian (NLopt's layout too).
  static void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
    Run& run = *static_cast<Run*>(data);
    const bool ok = run.at(x, grad != nullptr);
    if (ok) std::copy(run.g_.begin(), run.g_.end(), result);
    else std::fill(result, result + m, HUGE_VAL);
    if (grad != nullptr) {
      if (ok) std::copy(run.jac_g_.begin(), run.jac_g_.end(), grad);
      else std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    }
  }

  // After optimize() returns: the first exception evaluate() threw, if any, goes on.
  void rethrow_if_failed() const {
    if (error_) std::rethrow_exception(error_);
  }

  // Whether NLopt's forced stop was the hard evaluation budget (not the caller's stop).
  bool budget_spent() const { return budget_spent_; }

  // The incumbent; evaluates `x` itself if NLopt never evaluated a point.
  NlpResult result(const std::vector<double>& x, std::string status) {
    if (best_.x.empty()) {
      ++evaluations_;
      f_ = problem_.evaluate(x.data(), m_ > 0 ? g_.data() : nullptr, nullptr, nullptr);
      record(x.data());
    }
    NlpResult out = best_;
    out.evaluations = evaluations_;
    out.status = std::move(status);
    out.cut_short = cut_short_;
    return out;
  }

 private:
  // Makes the cache hold x (with gradients if `gradients`); false when the run is halting
  // and x is not already cached. Never throws: the callbacks are called from C.
  bool at(const double* x, bool gradients) noexcept {
    if (valid_ && (has_gradients_ || !gradients) && std::equal(x, x + n_, x_.begin())) return true;
    if (halted_) return false;
    try {
      valid_ = false;
      ++evaluations_;
      f_ = problem_.evaluate(x, m_ > 0 ? g_.data() : nullptr, gradients ? grad_f_.data() : nullptr,
                             gradients && m_ > 0 ? jac_g_.data() : nullptr);
      std::copy(x, x + n_, x_.begin());
      valid_ = true;
      has_gradients_ = gradients;
      record(x);
      if (options_.stop.reached()) {
        cut_short_ = true;
        halt();
      } else if (evaluations_ >= options_.max_evaluations) {
        // NLopt's maxeval is checked per iteration by the original DIRECT, which then
        // overshoots it by half; the budget is a hard one here.
        budget_spent_ = true;
        halt();
      }
    } catch (...) {
      error_ = std::current_exception();
      halt();
      return false;
    }
    return true;
  }

  void record(const double* x) {
    double violation = detail::max_violation(n_, x, lower_.data(), upper_.data(), m_, g_.data());
    if (!std::isfinite(f_)) violation = HUGE_VAL;
    detail::offer(best_, n_, x, f_, violation, options_.feasibility_tolerance);
  }

  // Stops NLopt (and AUGLAG's subsidiary run: NLopt forwards it). Not within the first
  // objective call: NLopt 2.7.1's original DIRECT, stopped there, reads an index it has not
  // set yet (valgrind; a crash under ASan). Until the next call the callbacks return
  // HUGE_VAL without evaluating, and that call passes the stop on.
  void halt() {
    halted_ = true;
    if (objective_calls_ > 1) opt_->force_stop();
  }

  NlpProblem& problem_;
  const int n_, m_;
  std::vector<double> lower_, upper_;
  const GlobalOptions& options_;
  nlopt::opt* opt_ = nullptr;

  // The last point evaluated.
  std::vector<double> x_, g_, grad_f_, jac_g_;
  double f_ = 0;
  bool valid_ = false, has_gradients_ = false;

  NlpResult best_;
  int evaluations_ = 0, objective_calls_ = 0;
  bool halted_ = false, cut_short_ = false, budget_spent_ = false;
  std::exception_ptr error_;
};

// NLopt's algorithm named `name` (its short names, as nlopt_algorithm_to_string gives
// them), or -1. Not nlopt_algorithm_from_string: it returns -1 as an nlopt_algorithm, a
// value outside the enumeration's range, and reading it as one is undefined behaviour
// (clang's UBSan stops there).
int algorithm_named(const std::string& name) {
  for (int i = 0; i < NLOPT_NUM_ALGORITHMS; ++i) {
    const char* known = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(i));
    if (known && name == known) return i;
  }
  return -1;
}

}  // namespace

NlpResult nlopt_global(NlpProblem& problem, const GlobalOptions& options) {
  Run run(problem, options);
  const int n = run.n(), m = run.m();
  const int algorithm = algorithm_named(options.algorithm);
  if (algorithm < 0)
    throw std::invalid_argument("nlopt_global: unknown NLopt algorithm \"" + options.algorithm +
                                "\"");
  if (options.max_evaluations <= 0)
    throw std::invalid_argument("nlopt_global: max_evaluations must be > 0, got " +
                                std::to_string(options.max_evaluations));
  if (!options.x0.empty() && static_cast<int>(options.x0.size()) != n)
    throw std::invalid_argument("nlopt_global: x0 has " + std::to_string(options.x0.size()) +
                                " entries, the problem " + std::to_string(n));

  // Algorithms that take no inequality constraints run inside AUGLAG, which does; NLopt
  // itself says which ones (add_inequality_mconstraint throws std::invalid_argument).
  bool constrained_natively = true;
  if (m > 0) {
    nlopt::opt probe(static_cast<nlopt::algorithm>(algorithm), n);
    try {
      probe.add_inequality_mconstraint(Run::constraints, &run, std::vector<double>(m, 0.0));
    } catch (const std::invalid_argument&) {
      constrained_natively = false;
    }
  }
  nlopt::opt opt(constrained_natively ? static_cast<nlopt::algorithm>(algorithm) : nlopt::AUGLAG,
                 n);
  if (!constrained_natively) {
    nlopt::opt local(static_cast<nlopt::algorithm>(algorithm), n);
    // Each subproblem stops on these; AUGLAG passes the evaluations left to it.
    local.set_ftol_rel(1e-12);
    local.set_xtol_rel(1e-10);
    opt.set_local_optimizer(local);
  }
  run.attach(&opt);
  opt.set_lower_bounds(run.lower());
  opt.set_upper_bounds(run.upper());
  opt.set_min_objective(Run::objective, &run);
  if (m > 0)
    opt.add_inequality_mconstraint(Run::constraints, &run,
                                   std::vector<double>(m, options.feasibility_tolerance));
  opt.set_maxeval(options.max_evaluations);

  // The start point for algorithms that use one: x0 clamped into the box, else its centre.
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    const double lo = run.lower()[i], hi = run.upper()[i];
    x[i] = options.x0.empty() ? 0.5 * (lo + hi) : std::clamp(options.x0[i], lo, hi);
  }

  // NLopt's random numbers are thread-local: seeding here makes ISRES, CRS, ... repeatable.
  nlopt::srand(static_cast<unsigned long>(options.seed));
  std::string status;
  double f_opt = HUGE_VAL;
  try {
    status = status_name(opt.optimize(x, f_opt));
  } catch (const nlopt::forced_stop&) {
    status = status_name(run.budget_spent() ? nlopt::MAXEVAL_REACHED : nlopt::FORCED_STOP);
  } catch (const nlopt::roundoff_limited&) {
    status = status_name(nlopt::ROUNDOFF_LIMITED);
  } catch (const std::invalid_argument& e) {
    run.rethrow_if_failed();
    throw std::invalid_argument("nlopt_global: NLopt rejected " + options.algorithm + ": " +
                                e.what());
  } catch (const std::bad_alloc&) {
    run.rethrow_if_failed();
    throw;
  } catch (const std::runtime_error&) {  // NLOPT_FAILURE
    status = status_name(nlopt::FAILURE);
  }
  run.rethrow_if_failed();
  return run.result(x, std::move(status));
}

}  // namespace sawopt
