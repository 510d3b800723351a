#!/usr/bin/env bash
# Two `phri` binaries side by side on the whole process: `phri identify` on the Wall3 log (loads
# the .mat, writes the report) and `phri --version` (start-up alone). CPU time is perf stat's
# task-clock over `perf stat -r REPEAT` runs, in ROUNDS rounds that alternate the binaries so
# that both see the same machine load; printed per round and as the median of the rounds, with
# the fit % each binary reports. The SciPy peer's CPU time, if given (PHRI_PEER_CPU_S), turns
# the medians into ratios.
# Usage: bench/process_compare.sh BEFORE_PHRI AFTER_PHRI [ROUNDS [REPEAT]]
#   e.g. bench/process_compare.sh /tmp/before/phri build/bin/phri 5 10
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
[[ $# -ge 2 ]] || { echo "usage: $0 BEFORE_PHRI AFTER_PHRI [ROUNDS [REPEAT]]" >&2; exit 2; }
declare -A bin=([before]="$1" [after]="$2")
rounds="${3:-5}"
repeat="${4:-10}"
wall3="${PHRI_WALL3:-${PHRI_DATA_DIR:-$repo/../shared}/datasets/wall3/IDENTIFICACION_DATOS.mat}"
[[ -f "$wall3" ]] || { echo "missing the Wall3 log $wall3" >&2; exit 1; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# task_clock_ms OUT CMD...: mean task-clock [ms] of REPEAT runs of CMD, appended to OUT.
task_clock_ms() {
  local out="$1"; shift
  perf stat -x, -e task-clock -r "$repeat" -o "$tmp/stat.csv" "$@" > /dev/null 2>&1
  awk -F, '/task-clock/ {print $1}' "$tmp/stat.csv" >> "$out"
}

echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((i = 0; i < rounds; ++i)); do
  for which in before after; do
    task_clock_ms "$tmp/$which.identify" "${bin[$which]}" identify --data "$wall3" \
      --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts --report "$tmp/$which.json" -q
    task_clock_ms "$tmp/$which.version" "${bin[$which]}" --version
  done
  echo "round $((i + 1)): identify before $(tail -1 "$tmp/before.identify") ms," \
       "after $(tail -1 "$tmp/after.identify") ms; --version before" \
       "$(tail -1 "$tmp/before.version") ms, after $(tail -1 "$tmp/after.version") ms"
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
for which in before after; do
  id=$(median < "$tmp/$which.identify")
  ver=$(median < "$tmp/$which.version")
  line="$which: identify $id ms CPU, --version $ver ms CPU, fit % u / omega"
  line+=" $(jq -r '"\(.fit_percent.u) / \(.fit_percent.omega)"' "$tmp/$which.json")"
  if [[ -n "${PHRI_PEER_CPU_S:-}" ]]; then
    line+=", peer / identify = $(echo "$PHRI_PEER_CPU_S * 1000 / $id" | bc -l | xargs printf '%.1f')x"
  fi
  echo "$line"
done
