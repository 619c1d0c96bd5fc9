#!/usr/bin/env bash
# Runs bench/bench_spatial (the spatial kernel's cost per evaluation, with and without exact
# gradients, beside the straightforward general route, on the bundled version-2 problems and
# the paper's planar problems written as version 2) and writes docs/benchmarks-spatial.md:
# the machine, the command, the table and the whole output. The table also goes into
# docs/benchmarks.md, "Spatial evaluation", and the README (scripts/embed_results.py spatial).
#   bash scripts/bench-spatial.sh [BENCH_SPATIAL_ARGS...]   (default: --seconds 0.3 --runs 7)
#   SAWOPT_BUILD_DIR   build directory (default: build)
# Builds bench_spatial only; about half a minute on a quiet machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir="${SAWOPT_BUILD_DIR:-build}"
bash scripts/build.sh bench_spatial
args=("$@")
if [ ${#args[@]} -eq 0 ]; then args=(--seconds 0.3 --runs 7); fi
out="$build_dir/bench-spatial"
mkdir -p "$out"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$build_dir/bench/bench_spatial" "${args[@]}" | tee "$out/output.txt"
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

python3 - "$out/output.txt" "build/bench/bench_spatial ${args[*]}" "$load_before" "$load_after" <<'PY'
import re, subprocess, sys

output_file, command, load_before, load_after = sys.argv[1:5]
output = open(output_file).read()
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                       text=True).stdout.strip()
date = subprocess.run(["date", "-u", "+%Y-%m-%d %H:%M UTC"], capture_output=True, text=True).stdout.strip()
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
cores = subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip()

rows = []
for line in output.splitlines():
    m = re.match(r"^(.+?)\s+(\d+)\s+(\d+) \|\s+(\d+) \(\s*(\d+)\) \|\s+(\d+) \(\s*(\d+)\)\s+(\S+)x \|\s+(\d+) \(\s*(\d+)\)\s+(\S+)x \| (\S+) (\S+) (\S+), (\S+)$", line)
    if m:
        rows.append(m.groups())
table = ["| problem | arms | joints | evaluate ns | general route ns | general / evaluate | with gradient ns | with gradient / evaluate | allocations per call | routes agree to |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
for r in rows:
    table.append("| %s | %s | %s | %s | %s | %sx | %s | %sx | %s, %s, %s | %s |" % (
        r[0], r[1], r[2], r[3], r[5], r[7], r[8], r[10], r[11], r[12], r[13], r[14]))
targets = []
for r in rows:
    if r[0] == "dual-robot-saw-3d":
        ev, ratio = float(r[3]), float(r[10])
        targets.append("Targets for the dual robot cell (dual-robot-saw-3d): evaluate below 2000 ns: %s "
                       "(%s ns); with gradients below 5x evaluate: %s (%.2fx)." % (
                           "met" if ev < 2000 else "NOT MET", r[3], "met" if ratio < 5 else "NOT MET", ratio))
measured = "Measured on %s, commit %s%s, %s cores (%s), load average %s before, %s after." % (
    date, commit, " (uncommitted changes)" if dirty else "", cores, cpu, load_before, load_after)
doc = "\n".join([
    "# Spatial evaluation benchmark", "",
    "Written by `bash scripts/bench-spatial.sh`; do not edit by hand. " + measured, "",
    "bench_spatial times `sawopt::evaluate` on a `SpatialModel` (the automatic route), the same "
    "evaluation by the general route (`SpatialSolver::general`: the welds' null space from an SVD, the "
    "straightforward formulation, in the same run), and `evaluate_with_gradient` (exact gradients of "
    "`F_imp`, the effective mass and `w_ii`), each at the problem's bundled posture; figures are this thread's "
    "CPU time per call (ns), medians over the runs. \"Routes agree to\" is the largest relative "
    "difference of `F_imp`, the effective mass and `w_ii` between the two routes. On a machine with "
    "a load above its cores the CPU times are still inflated somewhat (shared caches).", "",
    "```sh", command, "```", "",
    "## Result", "", "\n".join(table), "", " ".join(targets), "",
    "## Output", "", "```", output.rstrip(), "```", ""])
open("docs/benchmarks-spatial.md", "w").write(doc)
PY
python3 scripts/embed_results.py spatial
