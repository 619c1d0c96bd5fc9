// Argument checks at the door of the physics and io functions: a wrong size, a NaN, or a
// Data built for another model throws sawopt::ArgumentError with a message that names the
// function, the argument and both sizes (tested word for word); the right arguments do not
// throw. The sizes in the expected messages are counted from the problem files by hand
// (paper-single-arm: one arm of 2 links and 3 joints; paper-dual-arm: two such arms;
// triple-arm: arms of 2, 2 and 3 links), not taken from the Model.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "../fuzz/library_harness.hpp"
#include "physics/check.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/feasibility.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/problem_io.hpp"
#include "sawopt/report.hpp"

namespace {

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using sawopt::ArgumentError;
using sawopt::Data;
using sawopt::EvalStatus;
using sawopt::Model;

const fs::path kProblems = fs::path(SAWOPT_SOURCE_DIR) / "problems";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Case {
  Model model;
  sawopt::Posture posture;
};

Case bundled(const std::string& name) {
  sawopt::Problem problem = sawopt::load_problem(kProblems / (name + ".json"));
  sawopt::Posture posture = sawopt::load_posture(kProblems / "postures" / (name + ".json"), problem);
  return {Model(std::move(problem)), std::move(posture)};
}

// The message of the ArgumentError that f throws, or a note saying what happened instead.
template <class F>
std::string argument_error_of(F&& f) {
  try {
    f();
  } catch (const ArgumentError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<another exception: ") + e.what() + ">";
  }
  return "<no exception>";
}

}  // namespace

TEST_CASE("arguments: ArgumentError is an invalid_argument, distinct from InputError") {
  static_assert(std::is_base_of_v<std::invalid_argument, ArgumentError>);
  static_assert(!std::is_base_of_v<sawopt::InputError, ArgumentError>);
  static_assert(!std::is_base_of_v<ArgumentError, sawopt::InputError>);
  CHECK(std::string(ArgumentError("sawopt::f: x is wrong").what()) == "sawopt::f: x is wrong");
}

TEST_CASE("arguments: evaluate checks q, s and data") {
  const Case c = bundled("paper-single-arm");
  const Model& m = c.model;
  Data data(m);
  const Eigen::VectorXd& q = c.posture.q;
  const double s = c.posture.blade;
  REQUIRE(q.size() == 3);

  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, q.head(2), s); }) ==
        "sawopt::evaluate: q has 2 entries, the model needs 3 (Model::num_joints())");
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, q.head(1), s); }) ==
        "sawopt::evaluate: q has 1 entry, the model needs 3 (Model::num_joints())");
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, Eigen::VectorXd(), s); }) ==
        "sawopt::evaluate: q has 0 entries, the model needs 3 (Model::num_joints())");
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, Eigen::VectorXd::Zero(7), s); }) ==
        "sawopt::evaluate: q has 7 entries, the model needs 3 (Model::num_joints())");

  Eigen::VectorXd bad = q;
  bad[1] = kNaN;
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, bad, s); }) ==
        "sawopt::evaluate: q[1] must be finite, got nan");
  bad = q;
  bad[2] = -kInf;
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, bad, s); }) ==
        "sawopt::evaluate: q[2] must be finite, got -inf");
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, q, kNaN); }) ==
        "sawopt::evaluate: s (blade fraction) must be finite, got nan");
  CHECK(argument_error_of([&] { sawopt::evaluate(m, data, q, kInf); }) ==
        "sawopt::evaluate: s (blade fraction) must be finite, got inf");

  // The right arguments: no exception, and the same result as a Data that never saw a
  // refused call (a refused call leaves the Data as it was).
  const sawopt::Evaluation& ev = sawopt::evaluate(m, data, q, s);
  REQUIRE(ev.status == EvalStatus::ok);
  Data fresh(m);
  const sawopt::Evaluation& again = sawopt::evaluate(m, fresh, q, s);
  CHECK(again.F_imp == ev.F_imp);
  CHECK(again.w_ii == ev.w_ii);
  CHECK(again.S == ev.S);
}

TEST_CASE("arguments: evaluate_gradients checks q, s, data and the sizes of its outputs") {
  const Case c = bundled("paper-single-arm");
  const Model& m = c.model;
  Data data(m);
  const Eigen::VectorXd& q = c.posture.q;
  const double s = c.posture.blade;
  Eigen::VectorXd dF = Eigen::VectorXd::Constant(4, 7.0), dw = Eigen::VectorXd::Constant(4, 7.0);

  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(m, data, q.head(2), s, dF, dw); }) ==
        "sawopt::evaluate_gradients: q has 2 entries, the model needs 3 (Model::num_joints())");
  Eigen::VectorXd bad = q;
  bad[0] = kInf;
  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(m, data, bad, s, dF, dw); }) ==
        "sawopt::evaluate_gradients: q[0] must be finite, got inf");
  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(m, data, q, kNaN, dF, dw); }) ==
        "sawopt::evaluate_gradients: s (blade fraction) must be finite, got nan");

  Eigen::VectorXd short_dF(3), long_dw(5);
  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(m, data, q, s, short_dF, dw); }) ==
        "sawopt::evaluate_gradients: d_F_imp has 3 entries, the model needs 4 "
        "(Model::num_coordinates())");
  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(m, data, q, s, dF, long_dw); }) ==
        "sawopt::evaluate_gradients: d_w_ii has 5 entries, the model needs 4 "
        "(Model::num_coordinates())");
  // Refused before anything was written.
  CHECK(dF == Eigen::VectorXd::Constant(4, 7.0));
  CHECK(dw == Eigen::VectorXd::Constant(4, 7.0));

  // The right sizes: no exception, and the values are evaluate()'s.
  const sawopt::MeasureGradients g = sawopt::evaluate_gradients(m, data, q, s, dF, dw);
  REQUIRE(g.status == EvalStatus::ok);
  Data other(m);
  const sawopt::Evaluation& ev = sawopt::evaluate(m, other, q, s);
  CHECK(std::abs(g.F_imp - ev.F_imp) <= 1e-12 * ev.F_imp);
  CHECK(std::abs(g.w_ii - ev.w_ii) <= 1e-12 * ev.w_ii);
  CHECK(dF != Eigen::VectorXd::Constant(4, 7.0));
}

TEST_CASE("arguments: a Data built for a model of another shape, or moved from, is refused") {
  const Case single = bundled("paper-single-arm");
  const Case triple = bundled("triple-arm");
  Data data(single.model);
  CHECK(data.fits(single.model));
  CHECK_FALSE(data.fits(triple.model));
  const Eigen::VectorXd& q = triple.posture.q;
  REQUIRE(q.size() == 10);
  CHECK(argument_error_of([&] { sawopt::evaluate(triple.model, data, q, 0.5); }) ==
        "sawopt::evaluate: data was built for a model with links per arm [2], this model has "
        "[2, 2, 3]; build one with sawopt::Data(model)");
  Eigen::VectorXd dF(11), dw(11);
  CHECK(argument_error_of([&] { sawopt::evaluate_gradients(triple.model, data, q, 0.5, dF, dw); }) ==
        "sawopt::evaluate_gradients: data was built for a model with links per arm [2], this "
        "model has [2, 2, 3]; build one with sawopt::Data(model)");

  // The same number of links and joints in all, spread differently over the arms: the
  // buffers of one do not fit the other. Arms of 3 and 1 links against 2 and 2.
  sawopt::Problem two_two = sawopt::load_problem(kProblems / "paper-dual-arm.json");
  sawopt::Problem three_one = two_two;
  three_one.arms[0].links.push_back(three_one.arms[0].links.back());
  three_one.arms[0].links.back().name = "extra";
  three_one.arms[0].joints.push_back({"extra", {-3, 3}});
  three_one.arms[1].links.pop_back();
  three_one.arms[1].joints.pop_back();
  const Model m22(two_two), m31(three_one);
  REQUIRE(m22.num_joints() == m31.num_joints());
  REQUIRE(m22.num_links_total() == m31.num_links_total());
  Data d22(m22);
  CHECK(argument_error_of([&] { sawopt::evaluate(m31, d22, Eigen::VectorXd::Zero(6), 0.5); }) ==
        "sawopt::evaluate: data was built for a model with links per arm [2, 2], this model has "
        "[3, 1]; build one with sawopt::Data(model)");

  // A Data fits every model of its shape: one built for paper-dual-arm evaluates a copy
  // with other masses exactly as a Data built for that copy does.
  sawopt::Problem heavier = two_two;
  heavier.arms[1].links[0].mass *= 1.7;
  const Model mh(heavier);
  CHECK(d22.fits(mh));
  const Case dual = bundled("paper-dual-arm");
  const sawopt::Evaluation& borrowed = sawopt::evaluate(mh, d22, dual.posture.q, dual.posture.blade);
  Data own(mh);
  const sawopt::Evaluation& fresh = sawopt::evaluate(mh, own, dual.posture.q, dual.posture.blade);
  REQUIRE(fresh.status == EvalStatus::ok);
  CHECK(borrowed.F_imp == fresh.F_imp);
  CHECK(borrowed.S == fresh.S);

  // Moved from: its buffers are gone.
  Data taken = std::move(data);
  CHECK(taken.fits(single.model));
  CHECK_FALSE(data.fits(single.model));  // NOLINT(bugprone-use-after-move): the point
  CHECK(argument_error_of([&] { sawopt::evaluate(single.model, data, single.posture.q, 0.5); }) ==
        "sawopt::evaluate: data was moved from; build one with sawopt::Data(model)");
  CHECK_NOTHROW(sawopt::evaluate(single.model, taken, single.posture.q, 0.5));
}

TEST_CASE("arguments: violations checks q") {
  const Case c = bundled("paper-single-arm");
  Data data(c.model);
  const sawopt::Evaluation& ev = sawopt::evaluate(c.model, data, c.posture.q, c.posture.blade);
  CHECK(argument_error_of([&] { sawopt::violations(c.model, ev, Eigen::VectorXd::Zero(4)); }) ==
        "sawopt::violations: q has 4 entries, the model needs 3 (Model::num_joints())");
  Eigen::VectorXd bad = c.posture.q;
  bad[2] = kNaN;
  CHECK(argument_error_of([&] { sawopt::violations(c.model, ev, bad); }) ==
        "sawopt::violations: q[2] must be finite, got nan");
  CHECK(sawopt::violations(c.model, ev, c.posture.q).empty());  // the bundled posture is feasible
}

TEST_CASE("arguments: impulse_geometry checks samples, the status and the evaluation's sizes") {
  const Case single = bundled("paper-single-arm");
  const Case dual = bundled("paper-dual-arm");
  Data ds(single.model), dd(dual.model);
  const sawopt::Evaluation& ev_single = sawopt::evaluate(single.model, ds, single.posture.q, 0.3);
  REQUIRE(ev_single.status == EvalStatus::ok);

  CHECK(argument_error_of([&] { sawopt::impulse_geometry(single.model, ev_single, 0); }) ==
        "sawopt::impulse_geometry: samples must be >= 1, got 0");
  CHECK(argument_error_of([&] { sawopt::impulse_geometry(single.model, ev_single, -3); }) ==
        "sawopt::impulse_geometry: samples must be >= 1, got -3");
  // An evaluation of the one-arm model handed over with the two-arm model.
  CHECK(argument_error_of([&] { sawopt::impulse_geometry(dual.model, ev_single, 8); }) ==
        "sawopt::impulse_geometry: evaluation.S has 6 rows, the model needs 12 "
        "(2 Model::num_joints())");

  Eigen::VectorXd open = dual.posture.q;
  open[3] += 0.01;  // the second arm's base joint: the chain no longer closes
  const sawopt::Evaluation& ev_open = sawopt::evaluate(dual.model, dd, open, dual.posture.blade);
  REQUIRE(ev_open.status == EvalStatus::not_closed);
  CHECK(argument_error_of([&] { sawopt::impulse_geometry(dual.model, ev_open, 8); }) ==
        "sawopt::impulse_geometry: the evaluation's status is not_closed; the geometries need ok");

  const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(single.model, ev_single, 1);
  CHECK(g.dynamic_ellipse.cols() == 1);
  CHECK(g.internal.size() == 3);
}

TEST_CASE("arguments: arm_closure_residuals checks q and the evaluation's joints") {
  const Case single = bundled("paper-single-arm");
  const Case dual = bundled("paper-dual-arm");
  Data ds(single.model), dd(dual.model);
  const sawopt::Evaluation& ev_single = sawopt::evaluate(single.model, ds, single.posture.q, 0.3);
  const sawopt::Evaluation& ev_dual = sawopt::evaluate(dual.model, dd, dual.posture.q, 0.3);
  CHECK(argument_error_of([&] { sawopt::arm_closure_residuals(dual.model, ev_dual, single.posture.q); }) ==
        "sawopt::arm_closure_residuals: q has 3 entries, the model needs 6 (Model::num_joints())");
  CHECK(argument_error_of([&] { sawopt::arm_closure_residuals(dual.model, ev_single, dual.posture.q); }) ==
        "sawopt::arm_closure_residuals: evaluation.p_W_joints has 3 columns, the model needs 6 "
        "(Model::num_joints())");
  const std::vector<double> r = sawopt::arm_closure_residuals(dual.model, ev_dual, dual.posture.q);
  REQUIRE(r.size() == 2);
  CHECK(r[1] <= sawopt::kClosureTolerance);
}

TEST_CASE("arguments: the evaluation report (report.hpp to_json) checks its arguments") {
  const Case single = bundled("paper-single-arm");
  const Case dual = bundled("paper-dual-arm");
  const Model& m = single.model;
  Data ds(m), dd(dual.model);
  const Eigen::VectorXd& q = single.posture.q;
  const double s = single.posture.blade;
  const sawopt::Evaluation& ev = sawopt::evaluate(m, ds, q, s);
  REQUIRE(ev.status == EvalStatus::ok);

  CHECK(argument_error_of([&] { sawopt::to_json(m, ev, q.head(2), s); }) ==
        "sawopt::to_json: q has 2 entries, the model needs 3 (Model::num_joints())");
  Eigen::VectorXd bad = q;
  bad[0] = kNaN;
  CHECK(argument_error_of([&] { sawopt::to_json(m, ev, bad, s); }) ==
        "sawopt::to_json: q[0] must be finite, got nan");
  CHECK(argument_error_of([&] { sawopt::to_json(m, ev, q, -kInf); }) ==
        "sawopt::to_json: s (blade fraction) must be finite, got -inf");
  CHECK(argument_error_of([&] { sawopt::to_json(m, ev, q, s, -1); }) ==
        "sawopt::to_json: geometry_samples must be >= 0 (0: no geometry), got -1");
  CHECK(argument_error_of([&] { sawopt::to_json(dual.model, ev, dual.posture.q, s); }) ==
        "sawopt::to_json: evaluation.S has 6 rows, the model needs 12 (2 Model::num_joints())");

  Eigen::VectorXd open = dual.posture.q;
  open[3] += 0.01;
  const sawopt::Evaluation& ev_open = sawopt::evaluate(dual.model, dd, open, s);
  REQUIRE(ev_open.status == EvalStatus::not_closed);
  CHECK(argument_error_of([&] { sawopt::to_json(dual.model, ev_open, open, s); }) ==
        "sawopt::to_json: the evaluation's status is not_closed; a report needs ok");

  const nlohmann::json doc = sawopt::to_json(m, ev, q, s, 4);
  CHECK(doc.at("F_imp").get<double>() == ev.F_imp);
  CHECK(doc.at("geometry").at("samples") == 4);
}

TEST_CASE("arguments: the posture writer (posture.hpp to_json) checks the posture") {
  const Case c = bundled("paper-dual-arm");
  const sawopt::Problem& pb = c.model.problem();
  sawopt::Posture p = c.posture;
  p.q.conservativeResize(5);
  CHECK(argument_error_of([&] { sawopt::to_json(p, pb); }) ==
        "sawopt::to_json: posture.q has 5 entries, the problem needs 6 (Problem::num_joints())");
  p = c.posture;
  p.q[4] = kInf;
  CHECK(argument_error_of([&] { sawopt::to_json(p, pb); }) ==
        "sawopt::to_json: posture.q[4] must be finite, got inf");
  p = c.posture;
  p.blade = kNaN;
  CHECK(argument_error_of([&] { sawopt::to_json(p, pb); }) ==
        "sawopt::to_json: posture.blade must be finite, got nan");
  const nlohmann::json doc = sawopt::to_json(c.posture, pb);
  const sawopt::Posture back = sawopt::parse_posture(doc, pb, "<memory>");
  CHECK(back.q == c.posture.q);
  CHECK(back.blade == c.posture.blade);
}

// The fuzz_library checks (fuzz/library_harness.hpp) on seeded random bytes, so that the
// ordinary suite, and its AddressSanitizer stage, call every function with random problems
// and random argument sizes too. The harness aborts on a broken promise; the counts show
// that the inputs got as far as a Model and an ok evaluation, not only to the first refusal.
TEST_CASE("arguments: the library fuzz checks on seeded random bytes") {
  std::mt19937 rng(20261216);
  std::uniform_int_distribution<int> length(0, 400), byte(0, 255);
  constexpr int kInputs = 1500;
  int built = 0, ok = 0;
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < kInputs; ++i) {
    bytes.resize(static_cast<std::size_t>(length(rng)));
    for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>(byte(rng));
    const sawopt::fuzz::LibraryOutcome outcome = sawopt::fuzz::library_calls(bytes.data(), bytes.size());
    built += outcome.model_built;
    ok += outcome.evaluated_ok;
  }
  MESSAGE(built << " of " << kInputs << " random inputs built a Model, " << ok
                << " evaluated with status ok");
  CHECK(built >= kInputs / 20);
  CHECK(ok >= kInputs / 100);
  // The empty input decodes to a valid one-arm problem at its default posture.
  const sawopt::fuzz::LibraryOutcome empty = sawopt::fuzz::library_calls(nullptr, 0);
  CHECK(empty.model_built);
}

TEST_CASE("messages: a quoted name is escaped, and cut at a character's start after max_bytes") {
  namespace detail = sawopt::detail;
  CHECK(detail::quoted("arm \"a\"\n") == "\"arm \\\"a\\\"\\n\"");
  // 52 bytes quoted: the usual cut (40) keeps the opening quote and 39 letters.
  const std::string fifty(50, 'a');
  CHECK(detail::quoted(fifty) == "\"" + std::string(39, 'a') + "...");
  CHECK(detail::quoted(fifty, 81) == "\"" + fifty + "\"");
  // 30 two-byte letters: byte 40 continues a letter, so the cut falls at 39, after 19 of them.
  std::string accents;
  for (int i = 0; i < 30; ++i) accents += "\xC3\xA9";
  CHECK(detail::quoted(accents) == "\"" + accents.substr(0, 38) + "...");
}
