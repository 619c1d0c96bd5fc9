#!/usr/bin/env bash
# Set-up, build (scripts/build.sh), then the whole test suite under CTest.
#   SAWOPT_BUILD_DIR  build directory (default: build)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${SAWOPT_BUILD_DIR:-build}"
bash scripts/build.sh
ctest --test-dir "$build_dir" --output-on-failure
