#pragma once
// Spatial arms read from URDF files (docs/format.md, Problem file), parsed by urdfdom.
//
// The chain runs from `base_link` down to `tip_link`. Every revolute or continuous joint on
// it becomes a SpatialJoint; fixed joints are merged away:
//  - a joint's origin is its URDF origin composed with those of the fixed joints between it
//    and the previous moving joint (or base_link);
//  - a moving link (the child of a moving joint) carries, besides its own <inertial>, every
//    body rigidly attached below it through fixed joints, on the chain or off it: masses
//    add, the centre of mass is their mass-weighted mean, and the inertia about it follows
//    from each body's inertia (turned from its <inertial> origin's axes into the link's) by
//    the parallel-axis theorem. Bodies beyond a moving joint that is not on the chain, and
//    bodies fixed to base_link (they do not move), are not part of the arm.
// Limits: a revolute joint's <limit lower upper>; a continuous joint has none ([-inf, inf]).
// max_rate: the <limit velocity> (rad/s) where it is > 0, else none. armature: 0 (URDF has
// no such field). Each of the three can be overridden per joint by name.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "sawopt/problem.hpp"
#include "sawopt/spatial.hpp"

namespace sawopt {

/// What a problem file may set for one URDF joint instead of the URDF's value. Unset fields
/// keep the URDF's (see the header comment).
struct UrdfJointOverride {
  std::optional<Interval> limits;    ///< rad; [-inf, inf] removes the limits
  std::optional<double> max_rate;    ///< rad/s
  std::optional<double> armature;    ///< kg m^2
};

/// Reads the arm from `file`, between `base_link` and `tip_link` (URDF link names).
///
/// Returns a SpatialArm with name = the URDF robot's name, base = identity (joint 0's origin
/// is in base_link's frame; the caller sets `base`, base_link's pose in W), one SpatialJoint
/// and one SpatialLink per revolute or continuous joint from base_link to tip_link (names as
/// in the URDF: each joint's and its child link's), and
///   grasp = grasp_tip_in_T composed with the last moving link's frame in tip_link's frame,
/// so that `grasp_tip_in_T` is tip_link's pose in the tool frame T (what a problem file
/// gives as the grasp of a URDF arm); it equals the result's grasp when tip_link is the
/// last moving link itself.
///
/// `overrides` maps a joint name to what replaces the URDF's values for it.
///
/// Throws InputError (file = `file`, message naming the element) if urdfdom cannot parse
/// the file, a link name is unknown, tip_link is not below base_link, the chain has no
/// revolute or continuous joint, a joint on the chain is prismatic, floating or planar or
/// mimics another (<mimic>), a joint's axis is zero, a moving link has no <inertial> (an
/// <inertial> of mass 0 is fine), or an override names no revolute or continuous joint of
/// the chain. The result is not validated further: SpatialModel (validate_spatial_problem)
/// checks it with the rest of the problem.
SpatialArm load_urdf_arm(const std::filesystem::path& file, const std::string& base_link,
                         const std::string& tip_link,
                         const std::map<std::string, UrdfJointOverride>& overrides = {},
                         const Pose& grasp_tip_in_T = {});

}  // namespace sawopt
