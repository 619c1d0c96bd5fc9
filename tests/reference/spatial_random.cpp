#include "reference/spatial_random.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "reference/spatial_maximal.hpp"

namespace sawopt::reference {
namespace {

constexpr double kPi = std::numbers::pi;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int uniform_int(std::mt19937_64& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}
Eigen::Vector3d random_vector(std::mt19937_64& rng, double r) {
  return {uniform(rng, -r, r), uniform(rng, -r, r), uniform(rng, -r, r)};
}
Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v{g(rng), g(rng), g(rng)};
  return v.normalized();
}
Pose random_pose(std::mt19937_64& rng, double reach) {
  return {random_vector(rng, reach), {uniform(rng, -kPi, kPi), uniform(rng, -1.4, 1.4),
                                      uniform(rng, -kPi, kPi)}};
}
// A physical inertia: principal moments (b + c, a + c, a + b) m for a, b, c >= 0 (a
// body's second moments), turned by a random rotation.
RotationalInertia random_inertia(std::mt19937_64& rng, double mass) {
  const Eigen::Vector3d second{uniform(rng, 0.001, 0.02), uniform(rng, 0.001, 0.02),
                               uniform(rng, 0.001, 0.02)};
  const Eigen::Vector3d principal{second[1] + second[2], second[0] + second[2],
                                  second[0] + second[1]};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(uniform(rng, 0, kPi), random_unit(rng)).toRotationMatrix();
  const Eigen::Matrix3d I = mass * R * principal.asDiagonal() * R.transpose();
  return {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)};
}
Pose pose_of(const Eigen::Matrix4d& T) {
  return {T.topRightCorner<3, 1>(), rpy_of(T.topLeftCorner<3, 3>())};
}

}  // namespace

SpatialRandomCase random_spatial_case(std::mt19937_64& rng, const SpatialRandomOptions& options) {
  SpatialRandomCase c;
  SpatialProblem& p = c.problem;
  p.name = "random-spatial";
  const int arms = uniform_int(rng, options.min_arms, options.max_arms);
  std::vector<int> counts(arms);
  for (int total = -1; total + 6 - 6 * arms < 1;) {
    total = 0;
    for (int& k : counts) total += k = uniform_int(rng, options.min_joints, options.max_joints);
  }
  int joints = 0;
  for (int a = 0; a < arms; ++a) {
    SpatialArm arm;
    arm.name = "arm" + std::to_string(a);
    arm.base = random_pose(rng, 0.5);
    for (int k = 0; k < counts[a]; ++k) {
      SpatialJoint joint;
      joint.name = "joint" + std::to_string(k);
      joint.origin = random_pose(rng, 0.3);
      joint.axis = random_unit(rng);
      joint.limits = {-4, 4};
      if (uniform(rng, 0, 1) < options.armature_probability) joint.armature = uniform(rng, 0.01, 0.2);
      arm.joints.push_back(joint);
      SpatialLink link;
      link.name = "link" + std::to_string(k);
      const bool massless = k + 1 < counts[a] && uniform(rng, 0, 1) < options.massless_probability;
      link.mass = massless ? 0.0 : uniform(rng, 0.4, 3.0);
      link.p_Lcom = random_vector(rng, 0.15);
      link.inertia = random_inertia(rng, link.mass);
      arm.links.push_back(link);
    }
    joints += counts[a];
    p.arms.push_back(arm);
  }
  p.arms[0].grasp = random_pose(rng, 0.2);
  SpatialTool& tool = p.tool;
  tool.name = "tool";
  tool.mass = uniform(rng, 0.5, 2.5);
  tool.p_Tcom = random_vector(rng, 0.2);
  tool.inertia = random_inertia(rng, tool.mass);
  tool.p_T_blade_from = random_vector(rng, 0.2);
  tool.p_T_blade_to = tool.p_T_blade_from + uniform(rng, 0.2, 0.6) * random_unit(rng);
  SpatialTask& task = p.task;
  task.n_W = random_unit(rng);
  task.speed = uniform(rng, 0.2, 2.0);
  task.restitution = uniform(rng, 0, 1) < 0.5 ? uniform(rng, 0, 1) : 0.0;
  if (uniform(rng, 0, 1) < options.chip_probability) {
    task.chip = SpatialChip{uniform(rng, 0.002, 0.05), random_unit(rng), random_vector(rng, 0.1)};
  }
  c.q.resize(joints);
  for (int i = 0; i < joints; ++i) c.q[i] = uniform(rng, -kPi, kPi);
  c.s = uniform(rng, 0, 1);
  // Grasps of arms 1..: the last link's frame in the tool frame fixed by arm 0.
  const SpatialFrames f = spatial_frames(p, c.q);
  for (int a = 1; a < arms; ++a) p.arms[a].grasp = pose_of(f.tool.inverse() * f.last[a]);
  return c;
}

SpatialProblem embed_planar(const Problem& planar) {
  SpatialProblem p;
  p.name = planar.name;
  for (const ArmSpec& arm : planar.arms) {
    SpatialArm s;
    s.name = arm.name;
    s.base = {{arm.p_WB.x(), arm.p_WB.y(), 0}, {0, 0, arm.base_angle}};
    const int links = static_cast<int>(arm.links.size());
    for (int k = 0; k <= links; ++k) {
      SpatialJoint joint;
      joint.name = arm.joints[k].name;
      joint.axis = Eigen::Vector3d::UnitZ();
      joint.limits = arm.joints[k].limits;
      joint.max_rate = arm.joints[k].max_rate;
      if (k > 0) joint.origin.xyz = {arm.links[k - 1].length, 0, 0};
      s.joints.push_back(joint);
      SpatialLink link;
      if (k < links) {
        const LinkSpec& l = arm.links[k];
        link.name = l.name;
        link.mass = l.mass;
        link.p_Lcom = {l.p_Lcom.x(), l.p_Lcom.y(), 0};
        link.inertia = {l.inertia, 0, 0, l.inertia, 0, l.inertia};
      } else {
        link.name = "hand";  // massless: the wrist's distal body is the tool
      }
      s.links.push_back(link);
    }
    // The hand's frame is at the grasp point, at angle phi_tool + grasp_angle.
    s.grasp = {{arm.p_TG.x(), arm.p_TG.y(), 0}, {0, 0, arm.grasp_angle}};
    p.arms.push_back(s);
  }
  const ToolSpec& t = planar.tool;
  p.tool.name = t.name;
  p.tool.mass = t.mass;
  p.tool.p_Tcom = {t.p_Tcom.x(), t.p_Tcom.y(), 0};
  p.tool.inertia = {t.inertia, 0, 0, t.inertia, 0, t.inertia};
  p.tool.p_T_blade_from = {t.blade.p_T_from.x(), t.blade.p_T_from.y(), 0};
  p.tool.p_T_blade_to = {t.blade.p_T_to.x(), t.blade.p_T_to.y(), 0};
  p.task.n_W = {planar.task.n_W.x(), planar.task.n_W.y(), 0};
  p.task.speed = planar.task.speed;
  p.task.restitution = planar.task.restitution;
  if (planar.task.chip) {
    const ChipSpec& chip = *planar.task.chip;
    p.task.chip = SpatialChip{chip.inertia, Eigen::Vector3d::UnitZ(),
                              {chip.r_W.x(), chip.r_W.y(), 0}};
  }
  return p;
}

}  // namespace sawopt::reference
