#pragma once
// A progress line on stderr (fraction done, elapsed, estimate to go), only when stderr is
// a terminal and not --quiet; redrawn in place at most ten times a second.

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include <unistd.h>

namespace sawopt::cli {

class Progress {
 public:
  Progress(std::string what, bool quiet)
      : what_(std::move(what)), enabled_(!quiet && isatty(fileno(stderr)) == 1),
        start_(std::chrono::steady_clock::now()) {}
  ~Progress() {
    if (enabled_ && drawn_) std::fputc('\n', stderr);
  }

  /// The callback to give the library, or an empty function when disabled.
  std::function<void(double)> callback() {
    if (!enabled_) return {};
    return [this](double f) { update(f); };
  }

 private:
  void update(double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    drawn_ = true;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
    std::fprintf(stderr, "\r%s: %5.1f %% done, %.1f s elapsed, about %.1f s to go   ",
                 what_.c_str(), 100 * fraction, elapsed, left);
    std::fflush(stderr);
  }

  std::string what_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace sawopt::cli
