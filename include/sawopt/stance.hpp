#pragma once
// The optimizer's coordinates of a posture: a "stance".
//
//   x = (p_WC.x, p_WC.y, phi_tool, s, r_0, r_1, ..., [omega, rdot_0, rdot_1, ...])
//   x = (phi_tool, s, r_0, r_1, ..., [omega, rdot_0, ...])   (contact point held fixed)
//
// p_WC is the contact point in W, phi_tool the tool angle, s the blade fraction, and r_a
// arm a's leading joint angles (all but the joints of its last two links and its wrist;
// none for a 2-link arm). The tool pose follows from (p_WC, phi_tool, s); each arm's last
// two joints follow by 2-link inverse kinematics from its base chain to its grasp point,
// on the elbow branch given by bit a of `branch` (0: the joint between the last two links
// is >= 0, 1: <= 0), and its wrist from the tool angle. Every stance therefore closes
// exactly, for one arm or many, and the workspace and tool-angle bounds become box bounds.
// What remains as inequality constraints g(x) <= 0 is, per arm, reachability and the
// limits of the three joints that inverse kinematics sets (kConstraintsPerArm entries);
// with rate limits, per arm the stroke rates of those three joints (kRateConstraintsPerArm);
// last one constraint for the whole mechanism: effective mass <= the bound, when one applies.
//
// The stroke (stroke.hpp). When some joint has a max_rate, the stance also carries the
// stroke's free rates: the tool's angular rate omega (unless the task fixes it) and every
// leading joint's rate rdot (box-bounded by its max_rate). Each arm's last three joint rates
// then follow from the arm's velocity equations at the contact point,
//   J_dep qdot_dep = (speed n, omega) - J_lead rdot,
// and the rows |qdot_j| <= max_rate_j are smooth functions of the stance: exact gradients.
// A stance is feasible only with a stroke the arms can make.
//
// The effective-mass bound. Near a singular posture (an arm stretched so that the contact
// point can barely move along n) the effective mass, and with it F_imp, grows without bound
// while the joints take the blow. Rate limits keep the stances off such postures
// physically: the stroke would need unbounded joint rates. Without rate limits on every
// joint, a bound on the effective mass is the fallback that keeps F_imp finite: by default
// kDefaultEffectiveMassFactor times the mechanism's total mass (links and tool). With every
// joint rate-limited no bound applies unless one is asked for explicitly.
//
// Joint coordinates for one arm ("driver" arm k, StanceSpace's driver_arm). At an arm's fold
// or full stretch the coordinates above are singular: its last two joints vary like the
// square root of the distance to it, so a local search creeps towards an optimum there and
// the archive's random stances almost never fall into its basin. A space driven by arm k
// instead takes arm k's last three joint angles (last-but-one, last, wrist) in place of
// (p_WC.x, p_WC.y, phi_tool); the tool pose follows from arm k's forward kinematics and the
// other arms close on it as before. Arm k's eight constraint rows then hold the workspace
// box and the tool-angle range (the bounds the default layout has as its box), and two rows
// that read -1; its reach rows are gone (arm k may fold through the fold when its joint
// limits allow). Same dimension, constraint count and stroke layout as the default space;
// free contact only. The optimizer climbs in it from stances of the default space
// (restance() converts both ways).
//
// Requires every arm to have at least two links (checked by supports()).

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sawopt/evaluation.hpp"

namespace sawopt {

/// Per arm: cos(elbow) <= 1 - margin, -1 + margin <= cos(elbow), then lo <= q <= hi for the
/// last-but-one joint, the last link's joint and the wrist.
inline constexpr int kConstraintsPerArm = 8;

/// Per arm, with rate limits: -max_rate <= qdot <= max_rate as qdot / max_rate - 1 <= 0 and
/// -qdot / max_rate - 1 <= 0 for the last-but-one joint, the last link's joint and the wrist
/// (a joint without a max_rate gives rows that read -1).
inline constexpr int kRateConstraintsPerArm = 6;

/// The box of a stroke rate the problem leaves unbounded (a leading joint without a
/// max_rate, or omega when no arm has a max_rate on every joint), rad/s.
inline constexpr double kUnboundedStrokeRate = 100.0;

/// Keeps every arm's last two links off full stretch: |cos(elbow)| <= 1 - kReachMargin.
/// This bounds the effective mass of a stretched arm and with it F_imp (docs/model.md, "Keeping F_imp finite").
inline constexpr double kReachMargin = 1e-6;

/// Default max_effective_mass = this factor times the total mass of all links and the tool.
inline constexpr double kDefaultEffectiveMassFactor = 10.0;

/// The default bound on the effective mass for `model` (kg).
double default_max_effective_mass(const Model& model);

class StanceSpace {
 public:
  /// Throws InputError (naming the problem file and the arm) if an arm has one link.
  /// max_effective_mass (kg, > 0 and finite, else ArgumentError): the bound asked for;
  /// nullopt for the default: none when every joint has a max_rate, else
  /// default_max_effective_mass(model). Keeps a pointer to `model`, which must outlive it.
  /// driver_arm: kNoDriver for the default layout, else the arm whose joints replace
  /// (p_WC, phi_tool) (see the top of this file; in [0, num_arms), else ArgumentError).
  explicit StanceSpace(const Model& model, std::optional<double> max_effective_mass = {},
                       int driver_arm = kNoDriver);
  static constexpr int kNoDriver = -1;

  const Model& model() const { return *model_; }
  /// The arm whose joints are coordinates 0-2, or kNoDriver (the default layout).
  int driver_arm() const { return driver_arm_; }
  /// The box of (p_WC.x, p_WC.y, phi_tool) of the default layout: a driven space's
  /// constraint rows for them.
  const Eigen::Vector3d& frame_lower() const { return frame_lower_; }
  const Eigen::Vector3d& frame_upper() const { return frame_upper_; }
  /// Number of stance coordinates with a free (true) or fixed (false) contact point.
  int dimension(bool free_contact) const {
    return (free_contact ? 4 : 2) + num_redundant_ + num_stroke_;
  }
  int num_constraints() const {
    return (kConstraintsPerArm + (rates_ ? kRateConstraintsPerArm : 0)) * model_->num_arms() + 1;
  }
  /// The bound on the effective mass in force (kg), or nullopt when none applies.
  const std::optional<double>& effective_mass_bound() const { return effective_mass_bound_; }
  /// The bound in force, or +infinity when none applies.
  double max_effective_mass() const {
    return effective_mass_bound_.value_or(std::numeric_limits<double>::infinity());
  }
  /// True when the stances carry the stroke's rates and rate constraints (some max_rate).
  bool has_stroke() const { return rates_; }
  /// Index (free-contact layout) of the first stroke rate: omega when the task leaves it
  /// free, then each leading joint's rate in the order of the r's. dimension(true) when none.
  int stroke_offset() const { return 4 + num_redundant_; }
  bool stroke_omega_free() const { return rates_ && !model_->problem().task.tool_rate; }
  int num_branches() const { return 1 << model_->num_arms(); }
  /// The box of the free-contact coordinates: workspace (or the arms' common reach when
  /// the workspace is unbounded), tool-angle range (or [-pi, pi]), [0, 1], joint limits;
  /// in a driven space, coordinates 0-2 by the driver's joint limits, each cut to 2 pi
  /// around its middle as the leading joints are.
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Index in x of arm a's first leading joint angle (free-contact layout).
  int redundant_offset(int arm) const { return redundant_offset_[arm]; }
  /// Human-readable name of constraint i, e.g. "left: reach" or "left/elbow: limits".
  std::string constraint_name(int i) const;
  /// Human-readable name of coordinate i of the free-contact layout.
  std::string coordinate_name(int i) const;

  static bool supports(const Model& model, std::string* why = nullptr);

 private:
  const Model* model_;
  int driver_arm_ = kNoDriver;
  Eigen::Vector3d frame_lower_, frame_upper_;
  int num_redundant_ = 0;
  int num_stroke_ = 0;
  bool rates_ = false;
  std::optional<double> effective_mass_bound_;
  std::vector<int> redundant_offset_;
  Eigen::VectorXd lower_, upper_;
};

/// What a stance evaluates to. Gradients are with respect to the stance coordinates in
/// use (free or fixed contact) and filled only when asked.
struct StanceValue {
  EvalStatus status = EvalStatus::ok;
  double F_imp = 0, w_ii = 0;
  Eigen::VectorXd g;                 ///< num_constraints()
  Eigen::VectorXd d_F_imp, d_w_ii;   ///< dimension()
  Eigen::MatrixXd d_g;               ///< num_constraints() x dimension()
};

/// Per-thread evaluator of stances (owns its workspaces; allocates nothing per call).
class StanceEvaluator {
 public:
  /// `fixed_contact`: hold p_WC (world frame, m; finite, else ArgumentError) there (map
  /// cells); nullopt: p_WC is a coordinate. Keeps a pointer to `space`, which must outlive it.
  StanceEvaluator(const StanceSpace& space, std::optional<Eigen::Vector2d> fixed_contact);
  ~StanceEvaluator();
  StanceEvaluator(StanceEvaluator&&) noexcept;

  const StanceSpace& space() const { return *space_; }
  int dimension() const { return space_->dimension(!fixed_contact_); }
  const std::optional<Eigen::Vector2d>& fixed_contact() const { return fixed_contact_; }
  /// Holds the contact point at p_WC (world frame, m; finite, else ArgumentError).
  void set_fixed_contact(const Eigen::Vector2d& p_WC);
  /// Box of the coordinates in use: lower and upper each point to dimension() entries.
  void bounds(double* lower, double* upper) const;

  /// F_imp, w_ii and g at x on `branch`; with gradients when `gradients`. x points to
  /// dimension() entries (the hot path's form, unchecked); branch < space().num_branches(),
  /// else ArgumentError. The result lives until the next call.
  const StanceValue& evaluate(const double* x, unsigned branch, bool gradients);
  /// As above, with x's size checked: ArgumentError unless x.size() == dimension().
  const StanceValue& evaluate(const Eigen::VectorXd& x, unsigned branch, bool gradients);
  /// The posture of stance x (dimension() entries, unchecked) on `branch` (<
  /// space().num_branches(), else ArgumentError): all joint angles q (docs/format.md,
  /// Posture file) and the blade fraction s.
  void posture(const double* x, unsigned branch, Eigen::VectorXd& q, double& s);
  /// As above, with x's size checked: ArgumentError unless x.size() == dimension().
  void posture(const Eigen::VectorXd& x, unsigned branch, Eigen::VectorXd& q, double& s);

  /// Coordinates of the posture: all but the stroke's rates, which come last (dimension()
  /// when the stances carry no stroke).
  int posture_dimension() const {
    return space_->has_stroke() ? space_->stroke_offset() - (fixed_contact_ ? 2 : 0) : dimension();
  }
  /// Sets x's stroke rates (dimension() entries, unchecked) to those of the least-peak
  /// stroke of its posture on `branch` (the weighted minimax of stroke.hpp, solved exactly on
  /// the stance's own parametrisation of the rates), each clamped to its box. False (x
  /// unchanged) when the stances carry no stroke or an arm's last three joints are singular.
  /// Allocates nothing.
  bool fit_stroke(double* x, unsigned branch);

  struct Impl;

 private:
  const StanceSpace* space_;
  std::optional<Eigen::Vector2d> fixed_contact_;
  StanceValue value_;
  std::unique_ptr<Impl> impl_;
};

/// The free-contact stance, in `space`'s layout, of posture (q, s): q all joints
/// (docs/format.md, Posture file; size model().num_joints(), else ArgumentError), s the blade
/// fraction. x gets space.dimension(true) entries, its stroke rates 0 (fit_stroke fits
/// them). Returns the posture's branch: bit a set where arm a's joint between its last two
/// links has a negative sine (for a driven space, the driver's bit is 0: it has no branch).
/// Each angle is taken as its representative nearest its box's middle.
unsigned stance_coordinates(const StanceSpace& space, const Eigen::VectorXd& q, double s,
                            Eigen::VectorXd& x);

}  // namespace sawopt
