#!/usr/bin/env bash
# Every number of docs/performance.md, in one run (about 10 minutes on 2 cores):
#   bench/results/sim_model.json       open loop, integrator settings, controller, closed loop, laser
#   bench/results/wall3_tuning.json    Wall3 identification, tuning bank, short tuning run (1, 2 threads)
#   bench/results/identification_scaling.json   identification vs log length, 10 s … 1 h at 100 Hz
#   bench/results/tuning_threads.json  tuning bank on 1 and 2 threads (written by perf_figures.sh)
#   bench/results/compare.txt          phri vs the SciPy peer (bench/compare.sh)
#   docs/figures/perf_*.png            the scaling plots (bench/perf_figures.sh)
# Usage: bench/run_all.sh [BUILD_DIR] (default build-perf; build its phri and phri_bench first:
#        cmake --build BUILD_DIR --target phri phri_bench). Run it on an otherwise idle machine:
#        each JSON file records the load average it ran at.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$(dirname "$here")/build-perf}"
bench="$build/bin/phri_bench"
out="$here/results"
mkdir -p "$out"
run() {  # run <file> <filter>
  "$bench" --benchmark_filter="$2" --benchmark_out="$out/$1" --benchmark_out_format=json
}
run sim_model.json 'BM_RobotOpenLoop|BM_ControllerUpdate|BM_ClosedLoop|BM_LaserScan'
run wall3_tuning.json 'BM_IdentifyWall3|BM_TuningShortRun|BM_IdentifySynthetic100Hz/seconds:60/multisine:1/cvodes:0'
"$here/perf_figures.sh" "$build"   # identification scaling and tuning threads, and the plots
"$here/compare.sh" "$build" | tee "$out/compare.txt"
