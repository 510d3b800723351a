#!/usr/bin/env bash
# Instructions executed by one closed-loop run of paper_corridor (BM_ClosedLoopPaperCorridor),
# counted by valgrind's callgrind inside phri::Simulator::Impl::Run only: a figure that does not
# depend on how fast this shared machine is in a given minute (its speed was seen to switch by
# 1.3-1.4x within seconds), for before/after comparisons of the simulator and the monitor. It is
# a proxy for time, not time: bench/alternate.sh measures the time.
# Usage: bench/instructions.sh [--cvodes|--dormand-prince] PHRI_BENCH [PHRI_BENCH ...]
#   e.g. bench/instructions.sh /tmp/phri_bench.old build/bin/phri_bench
#   the run integrated with the default Dormand-Prince (dormand_prince:1), or with --cvodes with
#   CVODES (dormand_prince:0, or the benchmark without arguments in binaries that predate it).
set -euo pipefail
filter='BM_ClosedLoopPaperCorridor/dormand_prince:1$'
case "${1:-}" in
  --cvodes) filter='BM_ClosedLoopPaperCorridor(/dormand_prince:0)?$'; shift ;;
  --dormand-prince) shift ;;
esac
if [[ $# -lt 1 ]]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
command -v valgrind >/dev/null || { echo "instructions.sh: needs valgrind (apt-get install valgrind)" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for bench in "$@"; do
  [[ -x "$bench" ]] || { echo "instructions.sh: $bench is not an executable phri_bench" >&2; exit 1; }
  out="$tmp/callgrind.out"
  valgrind --tool=callgrind --callgrind-out-file="$out" \
    --toggle-collect='phri::Simulator::Impl::Run*' "$bench" \
    --benchmark_filter="$filter" --benchmark_min_time=0.01 >/dev/null 2>&1
  # Runs counted: the calls of Run recorded in the profile (one per benchmark iteration).
  runs=$(awk '/^cfn=.*Simulator::Impl::Run/{getline; if ($1 ~ /^calls=/) {sub("calls=", "", $1); n += $1}} END {print n + 0}' "$out")
  total=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/{gsub(",", "", $1); print $1}')
  [[ "$runs" -gt 0 ]] || runs=1
  echo "$bench: $((total / runs)) instructions per closed-loop run ($runs run(s) counted)"
done
