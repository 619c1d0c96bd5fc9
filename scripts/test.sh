#!/usr/bin/env bash
# Set-up, build (scripts/build.sh), then the whole test suite under CTest. Then, because
# sawopt reads files written by people and runs inside planners for hours:
#   2. the whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer (UB fails);
#   3. the thread tests (`-tc='threads*'`, and the NLP solvers in two threads) under
#      ThreadSanitizer, in a binary of just those (sawopt_thread_tests);
#   4. a bounded libFuzzer run of the loaders and evaluate (fuzz/run.sh, clang).
# Each stage has its own build directory; a second run only rebuilds what changed.
#   SAWOPT_BUILD_DIR  build directory (default: build; the others get -asan, -tsan, -fuzz)
#   SAWOPT_JOBS       parallel build jobs (default: 2)
#   SAWOPT_QUICK=1    stop after stage 1 (the whole suite in Release), for a quick check
#   SAWOPT_FUZZ_SECONDS  seconds per fuzz target in stage 4 (default: 10)
# Most of the time goes into compiling the four builds. Measured on 2 cores: stage 2 spends
# about 12 of its 14 minutes compiling (the ASan + UBSan build of the library, the CLI and
# the test suite took 25 CPU-minutes) and about 2 running the suite; stage 4 spends most of
# its time building, and 10 s per target fuzzing (fuzz/run.sh's default is 20: here the
# time goes to the whole script, which took 1974 s on a fresh Debian 12 with 2 cores at
# c1a5c0b: stage 1 563 s, stage 2 1003 s, stage 3 139 s, stage 4 235 s), and
# the inputs fuzzing has found are replayed by the suite in every stage,
# tests/fuzz-regressions/).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${SAWOPT_BUILD_DIR:-build}"
jobs="${SAWOPT_JOBS:-2}"
t0=$SECONDS
stage() { echo "==== test.sh: $* ($((SECONDS - t0)) s so far)" >&2; }

# clang and libFuzzer too, for stage 4 (build.sh's own set-up is then a no-op).
full=1
if [ "${SAWOPT_QUICK:-0}" = 1 ]; then full=0; fi
if [ "$full" = 1 ]; then bash scripts/setup.sh --with-fuzz; fi

stage "1/4 build and test ($build_dir)"
bash scripts/build.sh
ctest --test-dir "$build_dir" --output-on-failure
if [ "$full" != 1 ]; then exit 0; fi

# Sanitizer builds: -O1 -g1 (line tables) and no NDEBUG, so that assertions (ours and
# Eigen's bounds checks) are on as well; no benchmarks.
sanitizer_build() {  # DIR SANITIZERS [extra cmake args...]
  local dir="$1" sanitizers="$2"
  shift 2
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DSAWOPT_SANITIZE="$sanitizers" -DSAWOPT_BUILD_BENCH=OFF "$@" >/dev/null
}

stage "2/4 AddressSanitizer + UndefinedBehaviorSanitizer (${build_dir}-asan)"
sanitizer_build "${build_dir}-asan" address,undefined -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined"
cmake --build "${build_dir}-asan" -j"$jobs"
# The doctest binary in one process (CTest's one process per case would rebuild every
# shared fixture, e.g. the fronts several cases check, under ASan, several times over),
# then the other CTest tests (the planner example; the install test is not
# built with sanitizers).
# Four optimizer cases are left out here; stage 1 runs them in Release. They are full
# front solves repeated to check budgets and statistics (the points asked for at 8 and 25
# points on both paper problems; refinement's cost in hypervolume at the default budgets;
# the w_ii anchor against 20000 samples; the same front at 1, 2 and 4 threads), 44 of the
# suite's 140 s under ASan, and they reach no code that the other optimizer cases do not
# run here: each of those solves too, with the NLopt stages in two threads (the default).
# The randomized cases keep their full draw counts: they cost about 10 s here, and random
# inputs are where a sanitizer finds what a fixed case does not.
# (doctest splits its filters at commas: a name with a comma is given up to it, with *.)
asan_excluded='optimizer: the front holds the points asked for'
asan_excluded+=',optimizer: at the default budgets*'
asan_excluded+=',optimizer: no feasible posture with w_ii = 0 has more F_imp than the w_ii anchor'
asan_excluded+=',optimizer: the same seed gives bitwise the same front*'
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"
"${build_dir}-asan/tests/sawopt_tests" --test-case-exclude="$asan_excluded"
ctest --test-dir "${build_dir}-asan" --output-on-failure -R '^(example|install)\.'
unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS

stage "3/4 ThreadSanitizer, threads* (${build_dir}-tsan)"
sanitizer_build "${build_dir}-tsan" thread -DSAWOPT_BUILD_EXAMPLES=OFF
# sawopt_thread_tests: tests/test_threads.cpp and tests/test_nlp.cpp only (tests/CMakeLists.txt).
cmake --build "${build_dir}-tsan" -j"$jobs" --target sawopt_thread_tests
TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp" \
  "${build_dir}-tsan/tests/sawopt_thread_tests" -tc='threads*,nlp: solves in two threads*'

stage "4/4 fuzzing (${build_dir}-fuzz)"
SAWOPT_FUZZ_BUILD_DIR="${build_dir}-fuzz" SAWOPT_JOBS="$jobs" SAWOPT_FUZZ_SECONDS="${SAWOPT_FUZZ_SECONDS:-10}" \
  bash fuzz/run.sh

stage "all stages passed"
