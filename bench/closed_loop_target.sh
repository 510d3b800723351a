#!/usr/bin/env bash
# The closed-loop speed target (docs/performance.md): one paper_corridor run (healthy operator,
# paper preset, collision monitor and anti-windup on, 57.7 s simulated) at least 5000 times
# faster than real time on one core. This shared machine's speed was seen to switch by 1.3-1.5x
# within seconds, so one timing says little: the script times ROUNDS rounds, each the median of 3
# repetitions, with the brute-force laser scan beside it as a canary of the host's state (about
# 12 us in its fast state, 14 us and more in its slow one), and prints every round and the spread.
# Usage: bench/closed_loop_target.sh [PHRI_BENCH] [ROUNDS]   (default build/bin/phri_bench, 20)
#   PHRI_BENCH_FILTER=BM_ClosedLoopPaperCorridor/dormand_prince:0 for the CVODES plant.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bench="${1:-$here/../build/bin/phri_bench}"
rounds="${2:-20}"
run="${PHRI_BENCH_FILTER:-BM_ClosedLoopPaperCorridor/dormand_prince:1}"
[[ -x "$bench" ]] || { echo "closed_loop_target.sh: $bench is not an executable phri_bench" >&2; exit 1; }
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT
# One benchmark per process: the CSV reporter wants the same counters on every row.
median() {  # BENCHMARK_NAME -> "cpu_time unit sim_s" of the median of 3 repetitions
  "$bench" --benchmark_filter="^$1\$" --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
    awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "\"sim_s\"") sim_column = i }
      /_median"/ { print $4, $5, (sim_column ? $sim_column : 0) }'
}
for ((r = 1; r <= rounds; ++r)); do
  echo "$r $(median "$run") $(median BM_LaserScanCluttered/brute_force:1)"
done | awk '
  function ms(v, unit) { return unit == "ns" ? v / 1e6 : unit == "us" ? v / 1e3 : unit == "s" ? v * 1e3 : v }
  function us(v, unit) { return unit == "ns" ? v / 1e3 : unit == "ms" ? v * 1e3 : unit == "s" ? v * 1e6 : v }
  { loop = ms($2, $3); laser = us($5, $6)
    printf "round %2d: %6.2f ms = %5.0fx real time (laser canary %5.2f us)\n", $1, loop, $4 / (loop / 1e3), laser }' |
  cat >"$tmp"
cat "$tmp"
awk '{ sub("x", "", $6); print $6 }' "$tmp" | sort -n | awk '
  { f[NR] = $1; if ($1 >= 5000) met++ }
  END { n = NR; printf "%d rounds: %.0f-%.0fx real time, median %.0fx; >= 5000x in %d of %d\n",
        n, f[1], f[n], (n % 2 ? f[(n + 1) / 2] : (f[n / 2] + f[n / 2 + 1]) / 2), met + 0, n }'
