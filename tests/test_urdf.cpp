// load_urdf_arm (urdf.hpp): URDF chains against arms merged by hand in the test, through
// routes that share no code with the loader (Eigen's angle-axis placements and Euler
// angles, inertias summed about the link origin rather than the centre of mass), the
// bundled UR5e against the numbers written in its file, and every input error word for word.

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include <unistd.h>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "sawopt/error.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/urdf.hpp"

#include "test_saw.hpp"

#ifndef SAWOPT_SOURCE_DIR
#define SAWOPT_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using sawopt::InputError;
using sawopt::Pose;
using sawopt::SpatialArm;
using std::numbers::pi;

/// A scratch directory, removed with everything in it.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("sawopt-urdf-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = path / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }
};

/// URDF's R = Rz(yaw) Ry(pitch) Rx(roll), built from angle-axis factors.
Matrix3d rot(double roll, double pitch, double yaw) {
  return (AngleAxisd(yaw, Vector3d::UnitZ()) * AngleAxisd(pitch, Vector3d::UnitY()) *
          AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

Isometry3d placement(const Vector3d& xyz, double roll, double pitch, double yaw) {
  Isometry3d x = Isometry3d::Identity();
  x.linear() = rot(roll, pitch, yaw);
  x.translation() = xyz;
  return x;
}

/// The Pose of a placement, through Eigen's Euler angles (R = Rz(a0) Ry(a1) Rx(a2)).
Pose pose_of(const Isometry3d& x) {
  const Vector3d zyx = x.linear().eulerAngles(2, 1, 0);
  return {x.translation(), {zyx[2], zyx[1], zyx[0]}};
}

Isometry3d placement_of(const Pose& p) {
  Isometry3d x = Isometry3d::Identity();
  x.linear() = sawopt::rotation_from_rpy(p.rpy);
  x.translation() = p.xyz;
  return x;
}

bool close(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol) {
  return (a - b).norm() <= tol * (1.0 + b.norm());
}

/// The inertia about a body's frame origin of a body of mass m, centre of mass c and inertia
/// I_c about it (all in that frame): I_c + m (|c|^2 1 - c c^T).
Matrix3d about_origin(double m, const Vector3d& c, const Matrix3d& I_c) {
  return I_c + m * (c.squaredNorm() * Matrix3d::Identity() - c * c.transpose());
}

/// The message of the InputError that loading throws, without the file's name ("" if none).
std::string load_error(const fs::path& file, const std::string& base, const std::string& tip,
                       const std::map<std::string, sawopt::UrdfJointOverride>& overrides = {}) {
  try {
    sawopt::load_urdf_arm(file, base, tip, overrides);
  } catch (const InputError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics()[0].file == file.string());
    return e.diagnostics()[0].message;
  }
  return "";
}

// Three moving joints (revolute, revolute, continuous with an unnormalised axis), a fixed
// joint on the chain between joints 1 and 2 whose child carries mass, a massive side branch
// fixed to link 0, a fixed tip frame, and inertial origins turned by rpy.
const char* const kChain = R"(<?xml version="1.0"?>
<robot name="chain3">
  <link name="world_base"/>
  <link name="l0">
    <inertial><origin xyz="0.1 0.02 -0.01" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="sensor">
    <inertial><origin xyz="0 0.05 0" rpy="0.4 0 0"/><mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00025"/></inertial>
  </link>
  <link name="l1">
    <inertial><origin xyz="0.15 0.01 0" rpy="0 0 0.5"/><mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.031"/></inertial>
  </link>
  <link name="l1b">
    <inertial><origin xyz="0.02 0 0.01" rpy="0.1 0.7 -0.2"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.05 0 0.02" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0005" iyy="0.005" iyz="0" izz="0.006"/></inertial>
  </link>
  <link name="tcp"/>
  <joint name="j0" type="revolute">
    <parent link="world_base"/><child link="l0"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.0" effort="10" velocity="1.5"/>
  </joint>
  <joint name="to_sensor" type="fixed">
    <parent link="l0"/><child link="sensor"/>
    <origin xyz="0.05 0 0.04" rpy="0 0.3 0"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="l0"/><child link="l1"/>
    <origin xyz="0.3 0 0" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="to_l1b" type="fixed">
    <parent link="l1"/><child link="l1b"/>
    <origin xyz="0.3 0 0.05" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1b"/><child link="l2"/>
    <origin xyz="0.1 0 0" rpy="0.2 0.1 -0.3"/><axis xyz="1 1 0"/>
  </joint>
  <joint name="to_tcp" type="fixed">
    <parent link="l2"/><child link="tcp"/>
    <origin xyz="0 0 0.1" rpy="0 0.5 0"/>
  </joint>
</robot>
)";

/// The arm of kChain merged by hand: placements composed with Isometry3d, inertias about
/// each link origin. grasp_tip_in_T: tcp's pose in T.
SpatialArm hand_merged_chain(const Isometry3d& X_T_tcp) {
  SpatialArm arm;
  arm.name = "chain3";
  const auto joint = [](const char* name, const Isometry3d& origin, const Vector3d& axis,
                        sawopt::Interval limits, std::optional<double> rate) {
    sawopt::SpatialJoint j;
    j.name = name;
    j.origin = pose_of(origin);
    j.axis = axis.normalized();
    j.limits = limits;
    j.max_rate = rate;
    return j;
  };
  const double inf = std::numeric_limits<double>::infinity();
  arm.joints = {
      joint("j0", placement({0, 0, 0.1}, 0, 0, 0.3), {0, 0, 1}, {-2.5, 2.0}, 1.5),
      joint("j1", placement({0.3, 0, 0}, 0.3, 0, 0), {0, 1, 0}, {-1, 1}, 2.0),
      joint("j2", placement({0.3, 0, 0.05}, 0, 0, pi / 2) * placement({0.1, 0, 0}, 0.2, 0.1, -0.3),
            {1, 1, 0}, {-inf, inf}, std::nullopt)};
  // A body: mass, com and inertia (about com, in its inertial frame), placed in the link.
  struct Part {
    double m;
    Vector3d c;
    Matrix3d I;
  };
  const auto part = [](double m, const Isometry3d& X_L_inertial, const Matrix3d& I) {
    return Part{m, X_L_inertial.translation(),
                X_L_inertial.linear() * I * X_L_inertial.linear().transpose()};
  };
  const auto merged = [](const char* name, const std::vector<Part>& parts) {
    double m = 0;
    Vector3d first = Vector3d::Zero();
    Matrix3d I_origin = Matrix3d::Zero();
    for (const Part& p : parts) {
      m += p.m;
      first += p.m * p.c;
      I_origin += about_origin(p.m, p.c, p.I);
    }
    const Vector3d c = first / m;
    // Back from the origin to the merged centre of mass.
    const Matrix3d I_c = I_origin - m * (c.squaredNorm() * Matrix3d::Identity() - c * c.transpose());
    sawopt::SpatialLink link;
    link.name = name;
    link.mass = m;
    link.p_Lcom = c;
    link.inertia = {I_c(0, 0), I_c(0, 1), I_c(0, 2), I_c(1, 1), I_c(1, 2), I_c(2, 2)};
    return link;
  };
  Matrix3d I0, Is, I1, I1b, I2;
  I0 << 0.01, 0.001, 0, 0.001, 0.02, 0, 0, 0, 0.03;
  Is = Vector3d(0.0001, 0.0002, 0.00025).asDiagonal();
  I1 = Vector3d(0.002, 0.03, 0.031).asDiagonal();
  I1b = Vector3d(0.001, 0.002, 0.0025).asDiagonal();
  I2 << 0.004, 0, 0.0005, 0, 0.005, 0, 0.0005, 0, 0.006;
  arm.links = {
      merged("l0", {part(2.0, placement({0.1, 0.02, -0.01}, 0, 0, 0), I0),
                    part(0.2, placement({0.05, 0, 0.04}, 0, 0.3, 0) * placement({0, 0.05, 0}, 0.4, 0, 0), Is)}),
      merged("l1", {part(1.5, placement({0.15, 0.01, 0}, 0, 0, 0.5), I1),
                    part(0.5, placement({0.3, 0, 0.05}, 0, 0, pi / 2) *
                                  placement({0.02, 0, 0.01}, 0.1, 0.7, -0.2), I1b)}),
      merged("l2", {part(1.0, placement({0.05, 0, 0.02}, 0, 0, 0), I2)})};
  arm.grasp = pose_of(X_T_tcp * placement({0, 0, 0.1}, 0, 0.5, 0).inverse());
  return arm;
}

sawopt::SpatialProblem with_tool(SpatialArm arm) {
  return sawopt::test::holding_test_saw(std::move(arm), "urdf-test");
}

}  // namespace

TEST_CASE("urdf: a 3-joint chain with fixed joints equals the arm merged by hand") {
  TempDir dir;
  const fs::path file = dir.write("chain.urdf", kChain);
  const Isometry3d X_T_tcp = placement({-0.05, 0.02, 0.01}, 0.3, -0.2, 0.6);
  const SpatialArm urdf_arm = sawopt::load_urdf_arm(file, "world_base", "tcp", {}, pose_of(X_T_tcp));
  const SpatialArm hand = hand_merged_chain(X_T_tcp);

  SUBCASE("the arm's fields") {
    CHECK(urdf_arm.name == "chain3");
    REQUIRE(urdf_arm.joints.size() == 3);
    REQUIRE(urdf_arm.links.size() == 3);
    for (std::size_t k = 0; k < 3; ++k) {
      CAPTURE(k);
      const sawopt::SpatialJoint& a = urdf_arm.joints[k];
      const sawopt::SpatialJoint& b = hand.joints[k];
      CHECK(a.name == b.name);
      CHECK(close(placement_of(a.origin).matrix(), placement_of(b.origin).matrix(), 1e-12));
      CHECK(close(a.axis, b.axis, 1e-14));
      CHECK(a.limits.lo == b.limits.lo);
      CHECK(a.limits.hi == b.limits.hi);
      CHECK(a.max_rate == b.max_rate);
      CHECK(a.armature == 0.0);
      const sawopt::SpatialLink& la = urdf_arm.links[k];
      const sawopt::SpatialLink& lb = hand.links[k];
      CHECK(la.name == lb.name);
      CHECK(la.mass == doctest::Approx(lb.mass).epsilon(1e-14));
      CHECK(close(la.p_Lcom, lb.p_Lcom, 1e-13));
      CHECK(close(la.inertia.matrix(), lb.inertia.matrix(), 1e-12));
    }
    CHECK(std::isinf(urdf_arm.joints[2].limits.lo));
    CHECK(std::isinf(urdf_arm.joints[2].limits.hi));
    CHECK(urdf_arm.links[0].mass == doctest::Approx(2.2));  // l0 + sensor
    CHECK(urdf_arm.links[1].mass == doctest::Approx(2.0));  // l1 + l1b
    CHECK(close(placement_of(urdf_arm.grasp).matrix(), placement_of(hand.grasp).matrix(), 1e-12));
  }

  SUBCASE("the same evaluation through a SpatialModel with a tool") {
    const sawopt::SpatialModel model_urdf(with_tool(urdf_arm));
    const sawopt::SpatialModel model_hand(with_tool(hand));
    sawopt::SpatialData data_urdf(model_urdf), data_hand(model_hand);
    for (const Eigen::Vector3d& q : {Vector3d(0.4, -0.7, 1.1), Vector3d(-1.2, 0.3, -2.6)}) {
      CAPTURE(q.transpose());
      const auto& a = sawopt::evaluate(model_urdf, data_urdf, q, 0.4);
      const auto& b = sawopt::evaluate(model_hand, data_hand, q, 0.4);
      REQUIRE(a.status == sawopt::EvalStatus::ok);
      REQUIRE(b.status == sawopt::EvalStatus::ok);
      CHECK(a.F_imp == doctest::Approx(b.F_imp).epsilon(1e-10));
      CHECK(a.effective_mass == doctest::Approx(b.effective_mass).epsilon(1e-10));
      CHECK(close(a.p_WC, b.p_WC, 1e-12));
      CHECK(close(a.R_WT, b.R_WT, 1e-12));
      CHECK(close(a.joint_forces_W, b.joint_forces_W, 1e-10));
      CHECK(close(a.joint_moments_W, b.joint_moments_W, 1e-10));
    }
  }

  SUBCASE("the tip link's frame sits at the grasp in T") {
    // tcp = l2 turned by to_tcp; l2's frame in W from the model's placements must put tcp
    // at X_T_tcp in the tool frame.
    const sawopt::SpatialModel model(with_tool(urdf_arm));
    sawopt::SpatialData data(model);
    const Vector3d q(0.4, -0.7, 1.1);
    const auto& e = sawopt::evaluate(model, data, q, 0.0);
    REQUIRE(e.status == sawopt::EvalStatus::ok);
    Isometry3d X_W_L = placement_of(model.problem().arms[0].base);
    for (int k = 0; k < 3; ++k) {
      const sawopt::SpatialJoint& j = urdf_arm.joints[k];
      X_W_L = X_W_L * placement_of(j.origin) * Isometry3d(AngleAxisd(q[k], j.axis));
    }
    Isometry3d X_W_T = Isometry3d::Identity();
    X_W_T.linear() = e.R_WT;
    X_W_T.translation() = e.p_WT;
    const Isometry3d X_W_tcp = X_W_L * placement({0, 0, 0.1}, 0, 0.5, 0);
    CHECK(close((X_W_T.inverse() * X_W_tcp).matrix(), X_T_tcp.matrix(), 1e-12));
  }
}

TEST_CASE("urdf: overrides replace the URDF's limits, max_rate and armature by joint name") {
  TempDir dir;
  const fs::path file = dir.write("chain.urdf", kChain);
  sawopt::UrdfJointOverride o1, o2;
  o1.limits = sawopt::Interval{-0.5, 0.25};
  o1.armature = 0.03;
  o2.max_rate = 4.0;
  const SpatialArm arm = sawopt::load_urdf_arm(file, "world_base", "tcp", {{"j1", o1}, {"j2", o2}});
  CHECK(arm.joints[1].limits.lo == -0.5);
  CHECK(arm.joints[1].limits.hi == 0.25);
  CHECK(arm.joints[1].armature == 0.03);
  CHECK(arm.joints[1].max_rate == 2.0);  // from the URDF, not overridden
  CHECK(arm.joints[2].max_rate == 4.0);
  CHECK(std::isinf(arm.joints[2].limits.hi));
  CHECK(arm.joints[0].limits.lo == -2.5);
  CHECK(arm.joints[0].armature == 0.0);
}

TEST_CASE("urdf: the bundled UR5e from base_link to tool0 has the file's numbers") {
  const fs::path file = fs::path(SAWOPT_SOURCE_DIR) / "problems" / "urdf" / "ur5e.urdf";
  const SpatialArm arm = sawopt::load_urdf_arm(file, "base_link", "tool0");
  CHECK(arm.name == "ur5e");
  REQUIRE(arm.joints.size() == 6);
  REQUIRE(arm.links.size() == 6);
  const char* const names[] = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                               "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"};
  for (int k = 0; k < 6; ++k) {
    CHECK(arm.joints[k].name == names[k]);
    CHECK(close(arm.joints[k].axis, Vector3d::UnitZ(), 1e-15));
    CHECK(arm.joints[k].max_rate == doctest::Approx(pi));  // velocity="3.141592653589793"
  }
  // shoulder_pan_joint: xyz 0 0 0.1625 in base_link_inertia, itself turned by pi about z
  // (fixed joint base_link-base_link_inertia).
  CHECK(close(placement_of(arm.joints[0].origin).matrix(),
              (placement({0, 0, 0}, 0, 0, pi) * placement({0, 0, 0.1625}, 0, 0, 0)).matrix(), 1e-12));
  CHECK(arm.joints[0].limits.lo == doctest::Approx(-2 * pi));
  CHECK(arm.joints[0].limits.hi == doctest::Approx(2 * pi));
  // elbow_joint: xyz -0.425 0 0, rpy 0 0 0; limits +-pi.
  CHECK(close(placement_of(arm.joints[2].origin).matrix(),
              placement({-0.425, 0, 0}, 0, 0, 0).matrix(), 1e-15));
  CHECK(arm.joints[2].limits.lo == doctest::Approx(-pi));
  CHECK(arm.joints[2].limits.hi == doctest::Approx(pi));
  // upper_arm_link: mass 8.058, com -0.2125 0 0.11336, inertia diag(a, a, b) turned by
  // pitch pi/2 into the link's axes: diag(b, a, a).
  CHECK(arm.links[1].name == "upper_arm_link");
  CHECK(arm.links[1].mass == 8.058);
  CHECK(close(arm.links[1].p_Lcom, Vector3d(-0.2125, 0.0, 0.11336), 1e-15));
  CHECK(close(arm.links[1].inertia.matrix(),
              Vector3d(0.0151074, 0.13388583541666665, 0.13388583541666665).asDiagonal().toDenseMatrix(),
              1e-12));
  // wrist_3_link: 0.365 kg; ft_frame, flange and tool0 are massless frames fixed to it.
  CHECK(arm.links[5].name == "wrist_3_link");
  CHECK(arm.links[5].mass == 0.365);
  CHECK(close(arm.links[5].p_Lcom, Vector3d(0, 0, -0.001159), 1e-15));
  // base_link_inertia (4 kg) is fixed to base_link: not part of the arm.
  double total = 0;
  for (const auto& l : arm.links) total += l.mass;
  CHECK(total == doctest::Approx(3.761 + 8.058 + 2.846 + 1.37 + 1.3 + 0.365).epsilon(1e-14));
  // grasp (tool0 at T's origin): wrist_3_link in tool0, the inverse of flange then tool0.
  const Isometry3d X_w3_tool0 =
      placement({0, 0, 0}, 0, -pi / 2, -pi / 2) * placement({0, 0, 0}, pi / 2, 0, pi / 2);
  CHECK(close(placement_of(arm.grasp).matrix(), X_w3_tool0.inverse().matrix(), 1e-12));
  // The whole problem is valid.
  CHECK(sawopt::validate_spatial_problem(with_tool(arm)).empty());
}

TEST_CASE("urdf: a joint origin composed to pitch pi/2 keeps its placement") {
  // Fixed Ry(pi/2) then a joint turned by roll 0.3: the composed rotation is at the rpy
  // singularity (pitch pi/2), where only roll - yaw is defined.
  TempDir dir;
  const fs::path file = dir.write("gimbal.urdf", R"(<robot name="gimbal">
  <link name="b"/><link name="m"/>
  <link name="l"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="turn" type="fixed"><parent link="b"/><child link="m"/><origin xyz="0.1 0.2 0.3" rpy="0 1.5707963267948966 0"/></joint>
  <joint name="j" type="revolute"><parent link="m"/><child link="l"/><origin xyz="0.4 0 0" rpy="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="0"/></joint>
</robot>)");
  const SpatialArm arm = sawopt::load_urdf_arm(file, "b", "l");
  REQUIRE(arm.joints.size() == 1);
  const Isometry3d expected = placement({0.1, 0.2, 0.3}, 0, pi / 2, 0) * placement({0.4, 0, 0}, 0.3, 0, 0);
  CHECK(close(placement_of(arm.joints[0].origin).matrix(), expected.matrix(), 1e-12));
  CHECK(!arm.joints[0].max_rate.has_value());  // velocity="0": no rate limit
}

TEST_CASE("urdf: input errors name the file and the element") {
  TempDir dir;
  const fs::path chain = dir.write("chain.urdf", kChain);
  // A robot with one joint of each kind the loader refuses, and a link without <inertial>.
  const fs::path kinds = dir.write("kinds.urdf", R"(<?xml version="1.0"?>
<robot name="kinds">
  <link name="b"/>
  <link name="p"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="f"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="pl"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="bare"/>
  <link name="massless"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="frame"/>
  <joint name="slide" type="prismatic"><parent link="b"/><child link="p"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="free" type="floating"><parent link="b"/><child link="f"/></joint>
  <joint name="plane" type="planar"><parent link="b"/><child link="pl"/><axis xyz="0 0 1"/></joint>
  <joint name="hinge" type="continuous"><parent link="b"/><child link="bare"/><axis xyz="0 0 1"/></joint>
  <joint name="hinge0" type="continuous"><parent link="b"/><child link="massless"/><axis xyz="0 1 0"/></joint>
  <joint name="weld" type="fixed"><parent link="b"/><child link="frame"/></joint>
  <link name="za"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="noaxis" type="continuous"><parent link="b"/><child link="za"/><axis xyz="0 0 0"/></joint>
  <link name="mm"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="follower" type="continuous"><parent link="za"/><child link="mm"/><axis xyz="0 0 1"/>
    <mimic joint="noaxis" multiplier="2" offset="0"/></joint>
</robot>
)");

  CHECK(load_error(chain, "nowhere", "tcp") ==
        "base_link \"nowhere\": the URDF has no link of that name");
  CHECK(load_error(chain, "world_base", "tool") ==
        "tip_link \"tool\": the URDF has no link of that name");
  CHECK(load_error(chain, "l1", "sensor") ==
        "link \"sensor\" (tip_link) is not below link \"l1\" (base_link)");
  CHECK(load_error(chain, "tcp", "l1") ==
        "link \"l1\" (tip_link) is not below link \"tcp\" (base_link)");
  CHECK(load_error(chain, "l2", "tcp") ==
        "no revolute or continuous joint on the chain from base_link \"l2\" to tip_link \"tcp\"");
  CHECK(load_error(chain, "l1", "l1") ==
        "no revolute or continuous joint on the chain from base_link \"l1\" to tip_link \"l1\"");
  CHECK(load_error(kinds, "b", "p") ==
        "joint \"slide\" (prismatic) on the chain from base_link \"b\" to tip_link \"p\": an arm's "
        "joints must be revolute, continuous or fixed");
  CHECK(load_error(kinds, "b", "f") ==
        "joint \"free\" (floating) on the chain from base_link \"b\" to tip_link \"f\": an arm's "
        "joints must be revolute, continuous or fixed");
  CHECK(load_error(kinds, "b", "pl") ==
        "joint \"plane\" (planar) on the chain from base_link \"b\" to tip_link \"pl\": an arm's "
        "joints must be revolute, continuous or fixed");
  CHECK(load_error(kinds, "b", "bare") ==
        "link \"bare\" (moved by joint \"hinge\") has no <inertial>; write <mass value=\"0\"/> for "
        "a massless link");
  CHECK(load_error(kinds, "b", "frame") ==
        "no revolute or continuous joint on the chain from base_link \"b\" to tip_link \"frame\"");
  CHECK(load_error(kinds, "b", "za") == "joint \"noaxis\": its axis is zero");
  CHECK(load_error(kinds, "za", "mm") ==
        "joint \"follower\" mimics joint \"noaxis\": an arm's joints move independently");
  sawopt::UrdfJointOverride o;
  o.max_rate = 1.0;
  CHECK(load_error(chain, "world_base", "tcp", {{"to_l1b", o}}) ==
        "override for joint \"to_l1b\": no revolute or continuous joint of that name on the chain "
        "from base_link \"world_base\" to tip_link \"tcp\"");
  CHECK(load_error(chain, "world_base", "l1", {{"j2", o}}) ==
        "override for joint \"j2\": no revolute or continuous joint of that name on the chain "
        "from base_link \"world_base\" to tip_link \"l1\"");

  // A link whose URDF mass is 0 is a massless link, not an error.
  const SpatialArm massless = sawopt::load_urdf_arm(kinds, "b", "massless");
  REQUIRE(massless.links.size() == 1);
  CHECK(massless.links[0].mass == 0.0);
  CHECK(std::isinf(massless.joints[0].limits.lo));
  CHECK(!massless.joints[0].max_rate.has_value());

  // Files urdfdom cannot read.
  const fs::path broken = dir.write("broken.urdf", "<robot name=\"x\"><link name=\"a\"></robot>");
  const std::string broken_message = load_error(broken, "a", "a");
  CHECK(broken_message.rfind("urdfdom cannot parse this URDF file: ", 0) == 0);
  const fs::path unknown_parent = dir.write("orphan.urdf", R"(<robot name="x">
  <link name="a"/><link name="c"/>
  <joint name="j" type="revolute"><parent link="nope"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  CHECK(load_error(unknown_parent, "a", "c").rfind("urdfdom cannot parse this URDF file", 0) == 0);
  CHECK(load_error(dir.path / "missing.urdf", "a", "b") ==
        "cannot open: No such file or directory");
  CHECK(load_error(dir.path, "a", "b") == "is a directory, not a file");
}
