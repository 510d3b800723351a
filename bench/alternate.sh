#!/usr/bin/env bash
# Two phri_bench binaries on the same benchmarks, alternating in one run, so that a before/after
# ratio does not depend on how fast this shared machine is in a given hour (the host's speed was
# seen to vary by 1.4x between hours). Each round runs both with --benchmark_repetitions=REPEAT
# (at least 2: medians need repetitions), BEFORE first in odd rounds and AFTER first in even ones,
# and prints the median CPU time of every benchmark matched by FILTER; the end prints the median
# over the rounds of each side and their ratio. The untouched brute-force laser benchmark is
# printed first and last as the host's speed canary (11.3 us in the fast hours seen, 17.2 us in
# the slow ones).
# Usage: bench/alternate.sh BEFORE_BENCH AFTER_BENCH [FILTER] [ROUNDS] [REPEAT]
#   e.g. bench/alternate.sh /tmp/phri_bench.old build/bin/phri_bench BM_ClosedLoopPaperCorridor 4 5
set -euo pipefail
if [[ $# -lt 2 ]]; then
  sed -n '2,12p' "$0" >&2
  exit 2
fi
before="$1"
after="$2"
filter="${3:-BM_ClosedLoopPaperCorridor}"
rounds="${4:-4}"
repeat="${5:-5}"
for f in "$before" "$after"; do
  [[ -x "$f" ]] || { echo "alternate.sh: $f is not an executable phri_bench" >&2; exit 1; }
done
canary='BM_LaserScanCluttered/brute_force:1$'
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Prints "name cpu_time unit" for each median row of one run (JSON: the CSV reporter refuses
# benchmarks whose counters differ).
medians() {
  "$1" --benchmark_filter="$2" --benchmark_repetitions="$3" --benchmark_report_aggregates_only=true \
    --benchmark_format=json 2>/dev/null |
    python3 -c '
import json, sys
for row in json.load(sys.stdin)["benchmarks"]:
    if row.get("aggregate_name") == "median":
        print(row["run_name"], "%.4g" % row["cpu_time"], row["time_unit"])'
}

echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "canary before: $(medians "$after" "$canary" 3)"
# ABBA: odd rounds run BEFORE first, even rounds AFTER first. The order of a pair was seen to
# move a microsecond benchmark's ratio by 7 % (0.93 one way, 1.00 the other), so a fixed order
# biases it; use an even number of rounds.
for ((r = 1; r <= rounds; ++r)); do
  order="before after"
  ((r % 2 == 0)) && order="after before"
  for side in $order; do
    bin="$before"
    [[ "$side" == after ]] && bin="$after"
    medians "$bin" "$filter" "$repeat" | tee -a "$tmp/$side" | sed "s/^/round $r $side: /"
  done
done
echo "canary after: $(medians "$after" "$canary" 3)"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== median over $rounds rounds (CPU time): before, after, before / after"
python3 - "$tmp/before" "$tmp/after" <<'EOF'
import statistics
import sys

def read(path):
    rows = {}
    for line in open(path):
        name, cpu, unit = line.split()
        rows.setdefault(name, []).append((float(cpu), unit))
    return rows

before, after = read(sys.argv[1]), read(sys.argv[2])
for name in before:
    if name not in after:
        continue
    b = statistics.median(c for c, _ in before[name])
    a = statistics.median(c for c, _ in after[name])
    unit = before[name][0][1]
    print(f"{name}: {b:.4g} {unit}, {a:.4g} {unit}, {b / a:.3f}x")
EOF
