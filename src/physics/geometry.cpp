#include "sawopt/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "physics/check.hpp"

namespace sawopt {

ImpulseGeometry impulse_geometry(const Model& model, const Evaluation& ev, int samples) {
  constexpr const char* kFunction = "sawopt::impulse_geometry";
  if (samples < 1) {
    detail::throw_argument(kFunction, "samples must be >= 1, got " + std::to_string(samples));
  }
  if (ev.status != EvalStatus::ok) {
    detail::throw_argument(kFunction, std::string("the evaluation's status is ") +
                                          to_string(ev.status) + "; the geometries need ok");
  }
  detail::check_evaluation_sizes(kFunction, model, ev);
  const int jn = model.num_joints();
  ImpulseGeometry g;
  g.dynamic_ellipse.resize(2, samples);
  g.external.resize(2, samples);
  g.internal.assign(jn, Eigen::Matrix2Xd(2, samples));
  const TaskSpec& task = model.problem().task;
  const double e = task.restitution;
  // u^T A u is >= 0 in exact arithmetic, but where A is (nearly) singular, a direction in
  // which the contact point cannot move, rounding can make it 0 or negative (fuzzing found
  // a light saw whose ellipse had NaN radii). The floor, 1e-12 of A's trace, caps the
  // radius there at a large finite value; elsewhere it changes nothing.
  const double uAu_floor = 1e-12 * std::max(ev.A_W.trace(), 1e-300);
  for (int k = 0; k < samples; ++k) {
    const double t = 2 * std::numbers::pi * k / samples;
    const Eigen::Vector2d u(std::cos(t), std::sin(t));
    const double uAu = std::max(u.dot(ev.A_W * u), uAu_floor);
    g.dynamic_ellipse.col(k) = u / std::sqrt(uAu);
    double chip = 0;
    if (task.chip) {
      const Eigen::Vector2d& r = task.chip->r_W;
      const double lever = u.y() * r.x() - u.x() * r.y();
      chip = lever * lever / task.chip->inertia;
    }
    const Eigen::Vector2d on_work = (1 + e) / (uAu + chip) * u;
    g.external.col(k) = on_work;
    for (int j = 0; j < jn; ++j) {
      g.internal[j].col(k) = ev.S.middleRows<2>(2 * j) * (-on_work);
    }
  }
  return g;
}

double enclosed_area(const Eigen::Matrix2Xd& curve) {
  constexpr const char* kFunction = "sawopt::enclosed_area";
  if (curve.cols() < 3) {
    detail::throw_argument(kFunction, "curve must have at least 3 columns (vertices), got " +
                                          std::to_string(curve.cols()));
  }
  for (Eigen::Index k = 0; k < curve.cols(); ++k) {
    detail::check_finite(kFunction, "curve", curve(0, k));
    detail::check_finite(kFunction, "curve", curve(1, k));
  }
  // Shoelace: twice the signed area is the sum of the cross products of consecutive vertices.
  double twice_signed = 0;
  const Eigen::Index n = curve.cols();
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index next = (k + 1) % n;
    twice_signed += curve(0, k) * curve(1, next) - curve(0, next) * curve(1, k);
  }
  return 0.5 * std::abs(twice_signed);
}

}  // namespace sawopt
