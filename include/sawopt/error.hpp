#pragma once
// Errors by kind (STYLE 5): bad input throws InputError, which carries one Diagnostic per
// problem found, each naming the file and the JSON path. The CLI maps it to exit code 2.
// Solver and evaluation outcomes are statuses, never exceptions.

#include <stdexcept>
#include <string>
#include <vector>

namespace sawopt {

/// One problem in one input file: `file: /json/pointer: message`.
struct Diagnostic {
  std::string file;      ///< the file as the user named it ("-" or "<memory>" if none)
  std::string pointer;   ///< RFC 6901 JSON pointer of the offending value, "" for the whole file
  std::string message;   ///< what is wrong, with the offending value where there is one

  /// The one line the user reads: "problem.json: /arms/0/links/1/mass: must be > 0, got -1".
  std::string line() const;
};

/// Bad input: a file that cannot be read, is not JSON, or does not satisfy the contract.
/// Holds every problem found (at least one); what() is their lines joined by '\n'.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  InputError(std::string file, std::string pointer, std::string message);
  const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace sawopt
