#pragma once
// Reading, validating and writing spatial (version 2) problem documents, and reading
// postures against a spatial problem (docs/format.md, Spatial problems (version 2)).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sawopt/error.hpp"
#include "sawopt/posture.hpp"
#include "sawopt/spatial.hpp"
#include "sawopt/urdf.hpp"

namespace sawopt {

/// The "urdf" object of an arm: the chain from `base_link` to `tip_link` of a URDF file,
/// with per-joint overrides by joint name, as load_urdf_arm (urdf.hpp) takes them.
struct UrdfArmSource {
  std::string file;                  ///< as written in the problem file
  std::filesystem::path path;        ///< `file` resolved against the problem file's folder
  std::string base_link;
  std::string tip_link;
  std::map<std::string, UrdfJointOverride> joints;  ///< by URDF joint name
};

/// The version of a problem document: the integer at /version, or nullopt when `doc` is not
/// an object or /version is not an integer. Lets a caller pick load_problem (1) or
/// load_spatial_problem (2) before reading.
std::optional<long> problem_document_version(const nlohmann::json& doc);

/// For a document that says version 2 but whose arms are written as a version-1 (planar)
/// problem's (a base "position", a link "length" or a grasp "point"): the message both
/// readers give at /version ("must be the integer 1, got 2: the arms are written as a
/// version 1 (planar) problem's (/arms/0/base/position)"), naming the first such key;
/// nullopt otherwise.
std::optional<std::string> planar_arms_under_version_2(const nlohmann::json& doc);

/// Every problem of a version-2 problem document, in document order; empty when it is
/// valid. The shape (kinds of values, required and unknown keys, numbers finite and at most
/// 1e6 in magnitude) is checked while the SpatialProblem is built; the semantic rules are
/// validate_spatial_problem(const SpatialProblem&)'s (spatial.hpp), checked on what was
/// built, except under a value whose shape is wrong. An arm given as "urdf" is read by
/// load_urdf_arm (its errors name the URDF file); the arm's "grasp" is then tip_link's pose
/// in the tool frame. `source` names the document in the diagnostics and is the base for
/// relative URDF paths.
std::vector<Diagnostic> validate_spatial_problem(const nlohmann::json& doc,
                                                 std::string_view source);

/// Reads and validates in one pass (as above); throws InputError with every problem found.
/// Vectors are kept as written (SpatialModel normalises them); SpatialProblem::source is
/// `source`.
SpatialProblem parse_spatial_problem(const nlohmann::json& doc, std::string_view source);

/// Reads `file` (size-limited), parses JSON, validates; throws InputError.
SpatialProblem load_spatial_problem(const std::filesystem::path& file);

/// The problem as a version-2 document with inline arms; parse_spatial_problem reads it
/// back to an equal SpatialProblem (numbers are written with round-trip precision).
nlohmann::json to_json(const SpatialProblem& problem);

/// A posture document (docs/format.md, Posture file) read against a spatial problem: arm
/// names, angle counts, finite numbers, blade in [0, 1]; throws InputError naming `source`
/// and the JSON path, worded as parse_posture's.
Posture parse_spatial_posture(const nlohmann::json& doc, const SpatialProblem& problem,
                              std::string_view source);
Posture load_spatial_posture(const std::filesystem::path& file, const SpatialProblem& problem);

}  // namespace sawopt
