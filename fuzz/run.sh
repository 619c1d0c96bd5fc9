#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/CMakeLists.txt: clang, AddressSanitizer, UB sanitizer,
# assertions on) and runs each for a bounded time on seeds copied from problems/,
# problems/postures/, tests/bad/ and tests/fuzz-regressions/ (fuzz_library, whose input is
# not JSON, starts from tests/fuzz-regressions/library/ and an empty input). Exits non-zero
# if a target finds a crash, leaving the input in $build_dir/artifacts/; such an input belongs in
# tests/fuzz-regressions/<target>/ (replayed by the test suite) once its bug is fixed.
#   SAWOPT_FUZZ_BUILD_DIR  build directory (default: build-fuzz)
#   SAWOPT_FUZZ_SECONDS    seconds per target (default: 20)
#   SAWOPT_JOBS            parallel build jobs (default: 2)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${SAWOPT_FUZZ_BUILD_DIR:-build-fuzz}"
seconds="${SAWOPT_FUZZ_SECONDS:-20}"
bash scripts/setup.sh --with-fuzz

# -O1 -g1 (line tables) without NDEBUG: assertions stay on, since an assertion failing on a
# user's file is a bug too. The CLI, the tests and the benchmarks are not needed here.
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined" \
  -DSAWOPT_FUZZ=ON -DSAWOPT_SANITIZE=address,undefined \
  -DSAWOPT_BUILD_TESTS=OFF -DSAWOPT_BUILD_BENCH=OFF -DSAWOPT_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$build_dir" -j"${SAWOPT_JOBS:-2}" --target sawopt_fuzz_targets

work="$(mktemp -d "${TMPDIR:-/tmp}/sawopt-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/problem" "$work/posture" "$work/evaluate" "$work/library" "$work/spatial" "$build_dir/artifacts"
# The empty input decodes to a valid one-arm problem: every read past the end gives a default.
: >"$work/library/empty"
cp problems/*.json tests/bad/*.json "$work/problem/"
cp problems/postures/*.json tests/bad/posture-*.json "$work/posture/"
for p in problems/*.json; do
  name="$(basename "$p")"
  if [ -f "problems/postures/$name" ]; then
    { printf '{"problem": '; cat "$p"; printf ', "posture": '; cat "problems/postures/$name"; printf '}\n'; } \
      >"$work/evaluate/$name"
  fi
done
# fuzz_spatial: the version-2 problems, alone and with their postures.
for p in problems/*.json; do
  grep -q '"version": *2' "$p" || continue
  name="$(basename "$p")"
  cp "$p" "$work/spatial/$name"
  if [ -f "problems/postures/$name" ]; then
    { printf '{"problem": '; cat "$p"; printf ', "posture": '; cat "problems/postures/$name"; printf '}\n'; } \
      >"$work/spatial/pair-$name"
  fi
done
for t in problem posture evaluate library spatial; do
  if [ -d "tests/fuzz-regressions/$t" ]; then
    find "tests/fuzz-regressions/$t" -type f -exec cp {} "$work/$t/" \;
  fi
done

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for t in problem posture evaluate library spatial; do
  dict=(-dict=fuzz/json.dict)
  [ "$t" = library ] && dict=()  # its bytes are not JSON
  echo "fuzz_$t: ${seconds} s on $(find "$work/$t" -type f | wc -l) seeds" >&2
  if "$build_dir/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 "${dict[@]}" -print_final_stats=1 \
      -artifact_prefix="$build_dir/artifacts/$t-" "$work/$t" >"$work/$t.log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$t.log" | grep -o '[0-9]*$' || true)"
    cov="$(grep -o 'cov: [0-9]*' "$work/$t.log" | tail -1 || true)"
    echo "fuzz_$t: ${runs:-?} inputs, ${cov:-cov: ?}, no failure" >&2
  else
    status=1
    echo "fuzz_$t: FAILED; the log follows, the input is in $build_dir/artifacts/" >&2
    tail -n 60 "$work/$t.log" >&2
  fi
done
exit "$status"
