// bench_minimax: nanoseconds per solve of the weighted minimax program
// min_z max_j w_j |c_j + B_j z| (src/physics/minimax.hpp), on seeded random programs of the
// stroke's sizes (m = 6, d = 1: two 3-joint arms; m = 15, d = 7: the largest), by solve()
// and by the simplex alone, with the mean pivots per solve and the heap allocations counted
// during the timed loop (malloc and its kin interposed onto glibc's __libc_*; Eigen and
// operator new both allocate through them). Prints figures; not a test.
//
//   bench_minimax [--seconds S]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "alloc_counter.hpp"
#include "physics/minimax.hpp"


namespace {

struct Program {
  Eigen::VectorXd c, w;
  Eigen::MatrixXd B;
};

// Entries uniform: B in (-1, 1), c in (-2, 2), w in (0.2, 5).
std::vector<Program> programs(int count, int m, int d, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), wd(0.2, 5);
  std::vector<Program> out(count, Program{Eigen::VectorXd(m), Eigen::VectorXd(m), Eigen::MatrixXd(m, d)});
  for (Program& p : out) {
    for (int j = 0; j < m; ++j) {
      p.c[j] = 2 * u(rng);
      p.w[j] = wd(rng);
      for (int k = 0; k < d; ++k) p.B(j, k) = u(rng);
    }
  }
  return out;
}

void run(const char* label, int m, int d, bool simplex, double seconds) {
  const std::vector<Program> ps = programs(256, m, d, 1234u + static_cast<unsigned>(m * 16 + d));
  sawopt::detail::MinimaxSolver solver(m, d);
  Eigen::VectorXd z(d);
  double checksum = 0;
  long long solves = 0, pivots = 0;
  int failures = 0;
  const unsigned long long allocations_before = bench::malloc_calls();
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (const Program& p : ps) {
      const sawopt::detail::MinimaxResult r =
          simplex ? solver.solve_simplex(p.c, p.B, p.w, z) : solver.solve(p.c, p.B, p.w, z);
      checksum += r.rho;
      pivots += r.iterations;
      failures += r.ok ? 0 : 1;
    }
    solves += static_cast<long long>(ps.size());
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const unsigned long long allocations = bench::malloc_calls() - allocations_before;
  std::printf("%-24s m=%2d d=%d  %9.1f ns/solve  %5.2f pivots/solve  %llu allocations  %d not ok  (checksum %.6g)\n",
              label, m, d, 1e9 * elapsed / static_cast<double>(solves),
              static_cast<double>(pivots) / static_cast<double>(solves), allocations, failures,
              checksum / static_cast<double>(solves));
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 0.5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_minimax [--seconds S]\n");
      return 2;
    }
  }
  run("solve (closed form)", 6, 1, false, seconds);
  run("solve_simplex", 6, 1, true, seconds);
  run("solve", 15, 7, false, seconds);
  return 0;
}
