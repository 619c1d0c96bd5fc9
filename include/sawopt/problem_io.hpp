#pragma once
// Reading and validating problem files (CONTRACT section 2).

#include <filesystem>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "sawopt/error.hpp"
#include "sawopt/problem.hpp"

namespace sawopt {

/// Largest problem or posture file accepted (bytes); a larger one is refused unread.
inline constexpr std::uintmax_t kMaxInputFileBytes = 4u << 20;

/// Every problem of a problem document, in document order; empty when it is valid.
/// `source` names the document in the diagnostics.
std::vector<Diagnostic> validate_problem(const nlohmann::json& doc, std::string_view source);

/// Parses and validates; throws InputError with every problem found.
Problem parse_problem(const nlohmann::json& doc, std::string_view source);

/// Reads `file` (size-limited), parses JSON, validates; throws InputError.
Problem load_problem(const std::filesystem::path& file);

/// Reads a file of at most kMaxInputFileBytes into JSON; throws InputError naming the file.
nlohmann::json read_json_file(const std::filesystem::path& file);

/// The problem back as a contract document (round-trips through parse_problem).
nlohmann::json to_json(const Problem& problem);

}  // namespace sawopt
