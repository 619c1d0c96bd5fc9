#pragma once
// Argument checks at the door of every public function (all layers include this header as
// "physics/check.hpp"). Each check is an integer comparison or an isfinite test inline; the
// message is built out of line, only when a check fails, so the hot path behind the door
// allocates nothing. Every failure throws sawopt::ArgumentError (error.hpp) with a message
// of the form
//   "sawopt::evaluate: q has 5 entries, the model needs 7 (Model::num_joints())"
//   "sawopt::evaluate: s (blade fraction) must be finite, got nan"
//   "sawopt::evaluate: q[3] must be finite, got inf"

#include <cmath>
#include <cstddef>
#include <string>

#include <Eigen/Core>

#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/model.hpp"

namespace sawopt::detail {

/// "FUNCTION: NAME has ACTUAL UNIT, OWNER needs EXPECTED (SOURCE)"; unit is plural
/// ("entries", "rows", "columns") and is made singular for an ACTUAL of 1.
[[noreturn]] void throw_size_mismatch(const char* function, const char* name, long long actual,
                                      long long expected, const char* owner, const char* source,
                                      const char* unit);
/// "FUNCTION: NAME must be finite, got VALUE"
[[noreturn]] void throw_not_finite(const char* function, const std::string& name, double value);
/// "FUNCTION: MESSAGE"
[[noreturn]] void throw_argument(const char* function, const std::string& message);
/// "FUNCTION: data was built for a model with links per arm [..], this model has [..] ..."
/// (defined with Data, in evaluation.cpp).
[[noreturn]] void throw_data_mismatch(const char* function, const Model& model, const Data& data);

/// The shortest text that reads back as `value`: "nan", "inf", "-inf", "0.25", "1e+300".
std::string format_number(double value);

/// Longest quoted name a message shows, in bytes, before it is cut and "..." appended.
inline constexpr std::size_t kQuotedLimit = 40;

/// A name as a JSON string literal for a message: quotes, escapes (so that the message stays
/// one line), invalid UTF-8 replaced by U+FFFD, cut after about `max_bytes` bytes (at a
/// character's start) with "...".
std::string quoted(const std::string& s, std::size_t max_bytes = kQuotedLimit);

/// `actual` == `expected`, or ArgumentError: "FUNCTION: NAME has ACTUAL UNIT, OWNER needs
/// EXPECTED (SOURCE)", e.g. owner "the model", source "Model::num_joints()".
inline void check_size(const char* function, const char* name, Eigen::Index actual,
                       Eigen::Index expected, const char* owner, const char* source,
                       const char* unit = "entries") {
  if (actual != expected) [[unlikely]] {
    throw_size_mismatch(function, name, actual, expected, owner, source, unit);
  }
}

/// `value` is finite, or ArgumentError "FUNCTION: NAME must be finite, got VALUE".
inline void check_finite(const char* function, const char* name, double value) {
  if (!std::isfinite(value)) [[unlikely]] throw_not_finite(function, name, value);
}

/// Every entry of `v` is finite, or ArgumentError naming the first one that is not:
/// "FUNCTION: NAME[i] must be finite, got VALUE".
inline void check_all_finite(const char* function, const char* name,
                             const Eigen::Ref<const Eigen::VectorXd>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) [[unlikely]] {
      throw_not_finite(function, std::string(name) + "[" + std::to_string(i) + "]", v[i]);
    }
  }
}

/// `data` was built by Data(m) for a model m of the same shape as `model` (the same links
/// in every arm, hence the same buffer sizes), and has not been moved from.
inline void check_data(const char* function, const Model& model, const Data& data) {
  if (!data.fits(model)) [[unlikely]] throw_data_mismatch(function, model, data);
}

/// The sizes of `evaluation`'s per-joint members match `model` (an Evaluation filled by
/// evaluate() with a Data of that model always does): S is 2J x 2, joint_impulses_W has 2J
/// entries and p_W_joints J columns, J = model.num_joints().
inline void check_evaluation_sizes(const char* function, const Model& model,
                                   const Evaluation& evaluation) {
  const Eigen::Index jn = model.num_joints();
  check_size(function, "evaluation.S", evaluation.S.rows(), 2 * jn, "the model",
             "2 Model::num_joints()", "rows");
  check_size(function, "evaluation.joint_impulses_W", evaluation.joint_impulses_W.size(), 2 * jn,
             "the model", "2 Model::num_joints()");
  check_size(function, "evaluation.p_W_joints", evaluation.p_W_joints.cols(), jn, "the model",
             "Model::num_joints()", "columns");
}

}  // namespace sawopt::detail
