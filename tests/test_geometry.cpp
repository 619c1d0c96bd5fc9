// Tests of geometry.hpp: the sampled impulse geometries against their defining equations,
// each computed by a route that does not go through impulse_geometry():
//   - Walker's dynamic impulse ellipse (paper eq. 31): every sample F lies on F^T A F = 1,
//     with A from the maximal-coordinate reference, and points along its direction u_k;
//   - the normalized impact geometry (eq. 32-34): the sample along u equals, per unit
//     approach speed, the external impulse that evaluate() gives for a task whose cutting
//     direction is u (chip and restitution included); along n it is F_imp n / speed;
//   - the internal curves: joint j's sample along u equals joint j's impulse that evaluate()
//     gives for the task along u, per unit speed;
//   - every curve is centrally symmetric (the sample at u + pi is minus the one at u);
//   - enclosed_area(): a polygon's area by decomposition into rectangles and triangles, an
//     ellipse's inscribed polygon by the regular polygon's area (K/2) a b sin(2 pi / K), its
//     convergence to pi a b as O(1/K^2), the dynamic ellipse's area pi / sqrt(det A), and each
//     internal curve's area |det S_j| times the external curve's (a linear image).
// Random problems are general and seeded (tests/reference/random_problems.hpp).

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "reference/maximal.hpp"
#include "reference/random_problems.hpp"
#include "sawopt/error.hpp"
#include "sawopt/evaluation.hpp"
#include "sawopt/geometry.hpp"
#include "sawopt/model.hpp"

namespace {

using sawopt::reference::RandomCase;

// The relative distance of a and b, against the larger norm or `scale`.
double rel_diff(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double scale = 0) {
  const double s = std::max({a.norm(), b.norm(), scale});
  return s > 0 ? (a - b).norm() / s : 0.0;
}

std::vector<RandomCase> cases(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::vector<RandomCase> out;
  while (static_cast<int>(out.size()) < count) {
    RandomCase c = sawopt::reference::random_case(rng);
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    if (sawopt::evaluate(model, data, c.q, c.s).status == sawopt::EvalStatus::ok) {
      out.push_back(std::move(c));
    }
  }
  return out;
}

constexpr int kSamples = 24;  // a multiple of 2, so that u + pi is a sample too

}  // namespace

TEST_CASE("geometry: the dynamic ellipse is F^T A F = 1 with A from maximal coordinates (eq. 31)") {
  int checked = 0;
  for (const RandomCase& c : cases(4242, 40)) {
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const auto reference = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    REQUIRE_FALSE(reference.singular);
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(model, e, kSamples);
    REQUIRE(g.dynamic_ellipse.cols() == kSamples);
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector2d F = g.dynamic_ellipse.col(k);
      const double t = 2 * std::numbers::pi * k / kSamples;
      const Eigen::Vector2d u(std::cos(t), std::sin(t));
      CHECK(std::abs(F.dot(reference.A * F) - 1.0) <= 1e-9);
      CHECK(std::abs(u.x() * F.y() - u.y() * F.x()) <= 1e-12 * F.norm());  // F parallel to u
      CHECK(F.dot(u) > 0);
      ++checked;
    }
  }
  CHECK(checked == 40 * kSamples);
}

TEST_CASE("geometry: the normalized impact geometry and the internal curves are evaluate() along each direction (eq. 34, 36)") {
  int checked = 0;
  for (const RandomCase& c : cases(777, 30)) {
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const double speed = c.problem.task.speed;
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(model, e, kSamples);
    REQUIRE(static_cast<int>(g.internal.size()) == model.num_joints());

    for (int k = 0; k < kSamples; ++k) {
      const double t = 2 * std::numbers::pi * k / kSamples;
      const Eigen::Vector2d u(std::cos(t), std::sin(t));
      // The same problem and posture, cut along u.
      sawopt::Problem turned = c.problem;
      turned.task.n_W = u;
      const sawopt::Model model_u(turned);
      sawopt::Data data_u(model_u);
      const sawopt::Evaluation& eu = sawopt::evaluate(model_u, data_u, c.q, c.s);
      if (eu.status != sawopt::EvalStatus::ok) continue;  // the contact point cannot move along u
      const Eigen::Vector2d on_work = eu.F_imp / speed * u;  // impulse on the work per m/s
      CHECK(rel_diff(g.external.col(k), on_work) <= 1e-10);
      for (int j = 0; j < model.num_joints(); ++j) {
        const Eigen::Vector2d joint_u = eu.joint_impulses_W.segment<2>(2 * j) / speed;
        CHECK(rel_diff(g.internal[j].col(k), joint_u, 1e-12 * on_work.norm()) <= 1e-9);
      }
      ++checked;
    }
  }
  CHECK(checked > 30 * kSamples / 2);
}

TEST_CASE("geometry: along the cutting direction the external curve times the speed is F_imp n (eq. 34, 35)") {
  std::mt19937_64 pick(5);
  int checked = 0;
  for (RandomCase c : cases(31337, 30)) {
    // Turn the task to a sampled direction, so that the curve has a sample along n.
    const int k = static_cast<int>(pick() % kSamples);
    const double t = 2 * std::numbers::pi * k / kSamples;
    c.problem.task.n_W = Eigen::Vector2d(std::cos(t), std::sin(t));
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    if (e.status != sawopt::EvalStatus::ok) continue;
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(model, e, kSamples);
    const Eigen::Vector2d expected = e.F_imp * c.problem.task.n_W;
    CHECK(rel_diff(g.external.col(k) * c.problem.task.speed, expected) <= 1e-12);
    // and the joints' curves at that sample are the joint impulses of evaluate(), per m/s.
    for (int j = 0; j < model.num_joints(); ++j) {
      CHECK(rel_diff(g.internal[j].col(k) * c.problem.task.speed,
                     e.joint_impulses_W.segment<2>(2 * j), 1e-12 * e.F_imp) <= 1e-10);
    }
    ++checked;
  }
  CHECK(checked >= 25);
}

TEST_CASE("geometry: every curve is centrally symmetric") {
  for (const RandomCase& c : cases(99, 20)) {
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(model, e, kSamples);
    const int half = kSamples / 2;
    for (int k = 0; k < half; ++k) {
      CHECK(rel_diff(g.dynamic_ellipse.col(k), -g.dynamic_ellipse.col(k + half)) <= 1e-12);
      CHECK(rel_diff(g.external.col(k), -g.external.col(k + half)) <= 1e-12);
      for (const Eigen::Matrix2Xd& curve : g.internal) {
        CHECK(rel_diff(curve.col(k), -curve.col(k + half), 1e-12 * g.external.col(k).norm()) <= 1e-12);
      }
    }
  }
}

namespace {

// K samples of the ellipse with semi-axes a, b, turned by `angle` and centred at `centre`,
// at the parameters 2 pi k / K (clockwise when `clockwise`).
Eigen::Matrix2Xd ellipse(double a, double b, double angle, const Eigen::Vector2d& centre, int K,
                         bool clockwise = false) {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(angle).toRotationMatrix();
  Eigen::Matrix2Xd c(2, K);
  for (int k = 0; k < K; ++k) {
    const double t = (clockwise ? -2 : 2) * std::numbers::pi * k / K;
    c.col(k) = centre + R * Eigen::Vector2d(a * std::cos(t), b * std::sin(t));
  }
  return c;
}

}  // namespace

TEST_CASE("geometry: enclosed_area of a polygon is its area by decomposition, either orientation") {
  // A 4 x 3 rectangle with the triangle (0, 3), (2, 1), (4, 3) cut from its top: 12 - 4 = 8.
  Eigen::Matrix2Xd notched(2, 5);
  notched << 0, 4, 4, 2, 0,
             0, 0, 3, 1, 3;
  CHECK(sawopt::enclosed_area(notched) == doctest::Approx(8.0).epsilon(1e-14));
  CHECK(sawopt::enclosed_area(notched.rowwise().reverse()) == doctest::Approx(8.0).epsilon(1e-14));
  // Moved far from the origin: the same area (to the rounding of the larger coordinates).
  const Eigen::Matrix2Xd moved = notched.colwise() + Eigen::Vector2d(-1e3, 2.5e3);
  CHECK(sawopt::enclosed_area(moved) == doctest::Approx(8.0).epsilon(1e-9));
  // An L of two rectangles, 3 x 1 and 1 x 2 on top of its left end: 3 + 2 = 5.
  Eigen::Matrix2Xd ell(2, 6);
  ell << 0, 3, 3, 1, 1, 0,
         0, 0, 1, 1, 3, 3;
  CHECK(sawopt::enclosed_area(ell) == doctest::Approx(5.0).epsilon(1e-14));
  // A triangle: half the cross product of two edges.
  Eigen::Matrix2Xd tri(2, 3);
  tri << 0.3, 1.7, -0.4,
         -0.2, 0.5, 2.1;
  const Eigen::Vector2d e1 = tri.col(1) - tri.col(0), e2 = tri.col(2) - tri.col(0);
  CHECK(sawopt::enclosed_area(tri) ==
        doctest::Approx(0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x())).epsilon(1e-14));
}

TEST_CASE("geometry: enclosed_area of a sampled ellipse converges to pi a b as O(1/K^2)") {
  const double a = 0.7, b = 0.23;
  const Eigen::Vector2d centre(0.4, -1.1);
  double previous_error = 0;
  for (int K : {12, 24, 48, 96, 192, 384}) {
    // The samples are an affine image of the regular K-gon: exactly (K / 2) a b sin(2 pi / K).
    const double inscribed = 0.5 * K * a * b * std::sin(2 * std::numbers::pi / K);
    CHECK(sawopt::enclosed_area(ellipse(a, b, 0.6, centre, K)) ==
          doctest::Approx(inscribed).epsilon(1e-13));
    CHECK(sawopt::enclosed_area(ellipse(a, b, 0.6, centre, K, true)) ==
          doctest::Approx(inscribed).epsilon(1e-13));
    const double error = std::numbers::pi * a * b - sawopt::enclosed_area(ellipse(a, b, 0.6, centre, K));
    CHECK(error > 0);  // an inscribed polygon falls short
    if (previous_error > 0) CHECK(previous_error / error == doctest::Approx(4.0).epsilon(0.02));
    previous_error = error;
  }
  CHECK(previous_error < 1e-4 * std::numbers::pi * a * b);
}

TEST_CASE("geometry: enclosed_area refuses fewer than 3 vertices and non-finite ones") {
  Eigen::Matrix2Xd two(2, 2);
  two << 0, 1, 0, 1;
  CHECK_THROWS_WITH_AS(sawopt::enclosed_area(two),
                       doctest::Contains("curve must have at least 3 columns (vertices), got 2"),
                       sawopt::ArgumentError);
  Eigen::Matrix2Xd bad = ellipse(1, 1, 0, Eigen::Vector2d::Zero(), 8);
  bad(1, 5) = std::nan("");
  CHECK_THROWS_WITH_AS(sawopt::enclosed_area(bad), doctest::Contains("curve"),
                       sawopt::ArgumentError);
}

TEST_CASE("geometry: the dynamic ellipse's area is pi / sqrt(det A); an internal curve's is |det S_j| times the external's") {
  constexpr int K = 720;
  int checked = 0;
  for (const RandomCase& c : cases(2718, 20)) {
    const sawopt::Model model(c.problem);
    sawopt::Data data(model);
    const sawopt::Evaluation& e = sawopt::evaluate(model, data, c.q, c.s);
    const auto reference = sawopt::reference::solve_maximal(c.problem, c.q, c.s);
    REQUIRE_FALSE(reference.singular);
    const sawopt::ImpulseGeometry g = sawopt::impulse_geometry(model, e, K);
    // F^T A F = 1 bounds an ellipse of area pi / sqrt(det A). The samples, evenly spaced in
    // direction rather than along the ellipse, fall short of it as O(1/K^2) (by more where
    // the ellipse is eccentric): four times the samples, about a sixteenth of the shortfall.
    const double ellipse_area = std::numbers::pi / std::sqrt(reference.A.determinant());
    const double short_K = ellipse_area - sawopt::enclosed_area(g.dynamic_ellipse);
    const double short_4K =
        ellipse_area - sawopt::enclosed_area(sawopt::impulse_geometry(model, e, 4 * K).dynamic_ellipse);
    CHECK(short_K > 0);
    CHECK(short_4K > 0);
    CHECK(short_4K < short_K / 10);
    CHECK(short_4K <= 1e-4 * ellipse_area);
    // internal[j] = S_j (-external): a linear map scales every area by |det S_j|.
    const double external_area = sawopt::enclosed_area(g.external);
    CHECK(external_area > 0);
    for (int j = 0; j < model.num_joints(); ++j) {
      const Eigen::Matrix2d S_j = e.S.middleRows<2>(2 * j);
      const double expected = std::abs(S_j.determinant()) * external_area;
      CHECK(std::abs(sawopt::enclosed_area(g.internal[j]) - expected) <=
            1e-9 * std::max(expected, 1e-12 * external_area));
    }
    ++checked;
  }
  CHECK(checked == 20);
}
