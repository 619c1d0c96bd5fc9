#pragma once
// Running the `sawopt` command (SAWOPT_CLI) from a test: scratch directories, and the
// command's exit code, stdout and stderr, through std::system with both streams captured in
// files.

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <doctest/doctest.h>

#include "test_files.hpp"

#ifndef SAWOPT_CLI
#define SAWOPT_CLI "sawopt"
#endif

namespace sawopt::test {

/// A fresh, empty directory per call, below one directory per test process in the system's
/// temporary directory. All of it is removed at exit, owner permissions restored first (a
/// test may leave a file unreadable or a directory unwritable).
inline std::filesystem::path temp_dir() {
  namespace fs = std::filesystem;
  static std::atomic<int> counter{0};
  static const fs::path root = [] {
    fs::path r = fs::temp_directory_path() / ("sawopt-test-" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  static const struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      fs::permissions(root, fs::perms::owner_all, fs::perm_options::add, ec);
      for (auto& e : fs::recursive_directory_iterator(root, ec)) {
        fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
      }
      fs::remove_all(root, ec);
    }
  } cleanup;
  (void)cleanup;
  fs::path d = root / std::to_string(counter++);
  fs::create_directories(d);
  return d;
}

/// What one run of the command did.
struct CliRun {
  int status = -1;  // std::system's raw status
  int code = -1;    // the exit code; -1 if the command did not exit by itself (a signal)
  std::string out, err;
};

/// Runs `PREFIX sawopt ARGS...` in `cwd` with stdin from /dev/null, each argument quoted for
/// the shell; `prefix` is a command that runs it (e.g. "timeout 20 "). Judging the status is
/// the caller's.
inline CliRun run_cli_unchecked(const std::vector<std::string>& args,
                                const std::filesystem::path& cwd, const std::string& prefix = "") {
  const std::filesystem::path capture = temp_dir();
  std::string cmd = "cd " + shell_quote(cwd.string()) + " && " + prefix + shell_quote(SAWOPT_CLI);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " >" + shell_quote((capture / "stdout").string()) + " 2>" +
         shell_quote((capture / "stderr").string()) + " </dev/null";
  CliRun r;
  r.status = std::system(cmd.c_str());
  if (r.status != -1 && WIFEXITED(r.status)) r.code = WEXITSTATUS(r.status);
  r.out = read_text(capture / "stdout");
  r.err = read_text(capture / "stderr");
  std::error_code ec;
  std::filesystem::remove_all(capture, ec);
  return r;
}

/// The same, and the test stops unless the command exited by itself: a signal (a crash) is
/// never acceptable.
inline CliRun run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                      const std::string& prefix = "") {
  CliRun r = run_cli_unchecked(args, cwd, prefix);
  REQUIRE(r.status != -1);
  REQUIRE(WIFEXITED(r.status));
  return r;
}

}  // namespace sawopt::test
