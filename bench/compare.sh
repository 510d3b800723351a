#!/usr/bin/env bash
# Side by side: phri vs the SciPy peer (bench/scipy_peer.py) on the same work, in one run.
#   1. open-loop simulation of the robot model over 501 samples at the same tolerances (phri_bench
#      BM_RobotOpenLoopSettings, Adams + fixed point, rtol 1e-6 / atol 1e-8, vs solve_ivp RK45
#      sample to sample, rtol 1e-6 / atol 1e-8);
#   2. output-error identification on the Wall3 log (`phri identify ... --report`, default
#      options: equation-error start, residual-based weights, one reweighting pass, delay 0,
#      simulation tolerances 1e-8 / 1e-10, i.e. 100x tighter than the peer's),
#      timed end to end (process wall clock, includes loading the .mat) and as reported by phri
#      (solver.time_s), vs least_squares over solve_ivp.
# Prints both times (wall clock and CPU: on a shared machine the CPU time is the fair one), the
# ratio and both fit %.
# Usage: bench/compare.sh [BUILD_DIR]   (default: build-perf next to this script's repo)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
build="${1:-$repo/build-perf}"
phri="${PHRI_BIN:-$build/bin/phri}"  # PHRI_BIN overrides (e.g. another build)
bench="$build/bin/phri_bench"
wall3="${PHRI_WALL3:-$repo/../shared/datasets/wall3/IDENTIFICACION_DATOS.mat}"
py=/usr/bin/python3  # Debian's python with numpy/scipy (not a pyenv one on PATH)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

for f in "$phri" "$bench" "$wall3"; do
  [[ -e "$f" ]] || { echo "compare.sh: missing $f" >&2; exit 1; }
done

echo "== phri: identify Wall3"
start=$(date +%s.%N)
/usr/bin/time -f '%U %S' -o "$tmp/cpu.txt" "$phri" identify --data "$wall3" --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts \
  --report "$tmp/report.json" -q
end=$(date +%s.%N)
phri_wall=$(echo "$end - $start" | bc -l)
phri_cpu=$(awk '{print $1 + $2}' "$tmp/cpu.txt")
phri_solver=$(jq -r '.solver.time_s' "$tmp/report.json")
phri_fit_u=$(jq -r '.fit_percent.u' "$tmp/report.json")
phri_fit_w=$(jq -r '.fit_percent.omega' "$tmp/report.json")

echo "== phri: open loop 501 samples"
# At the peer's tolerances (rtol 1e-6, atol 1e-8), with phri's choice for this model (Adams +
# fixed-point iteration, as identification uses).
"$bench" --benchmark_filter='BM_RobotOpenLoopSettings/sens:0/solver:2/rtol_exp:6/errcon:1/module:0$' \
  --benchmark_format=json --benchmark_out="$tmp/open.json" --benchmark_out_format=json >/dev/null
phri_open_ms=$(jq -r '.benchmarks[0].real_time' "$tmp/open.json")
phri_open_cpu_ms=$(jq -r '.benchmarks[0].cpu_time' "$tmp/open.json")
phri_open_unit=$(jq -r '.benchmarks[0].time_unit' "$tmp/open.json")
[[ "$phri_open_unit" == "ms" ]] || { echo "unexpected unit $phri_open_unit" >&2; exit 1; }

echo "== SciPy peer (this takes minutes)"
"$py" "$here/scipy_peer.py" "$wall3" | tee "$tmp/peer.txt"
get() { sed -n "s/^$1: \([^ ]*\).*/\1/p" "$tmp/peer.txt"; }
peer_open_ms=$(get peer_open_loop_501_ms)
peer_id_s=$(get peer_identify_wall3_s)
peer_open_cpu_ms=$(get peer_open_loop_501_cpu_ms)
peer_id_cpu_s=$(get peer_identify_wall3_cpu_s)
peer_fit_u=$(get peer_fit_u_pct)
peer_fit_w=$(get peer_fit_w_pct)

echo
printf '%-36s %14s %14s %10s\n' "work" "phri" "SciPy peer" "ratio"
printf '%-36s %11.3f ms %11.1f ms %9.1fx\n' "open loop, 501 samples (wall)" "$phri_open_ms" \
  "$peer_open_ms" "$(echo "$peer_open_ms / $phri_open_ms" | bc -l)"
printf '%-36s %11.3f ms %11.1f ms %9.1fx\n' "open loop, 501 samples (CPU)" "$phri_open_cpu_ms" \
  "$peer_open_cpu_ms" "$(echo "$peer_open_cpu_ms / $phri_open_cpu_ms" | bc -l)"
printf '%-36s %12.3f s %12.2f s %9.1fx\n' "identify Wall3 (process wall clock)" "$phri_wall" \
  "$peer_id_s" "$(echo "$peer_id_s / $phri_wall" | bc -l)"
printf '%-36s %12.3f s %12.2f s %9.1fx\n' "identify Wall3 (phri solver.time_s)" "$phri_solver" \
  "$peer_id_s" "$(echo "$peer_id_s / $phri_solver" | bc -l)"
printf '%-36s %12.3f s %12.2f s %9.1fx\n' "identify Wall3 (process CPU)" "$phri_cpu" \
  "$peer_id_cpu_s" "$(echo "$peer_id_cpu_s / $phri_cpu" | bc -l)"
printf '%-36s %12.2f %% %12.2f %%\n' "fit u" "$phri_fit_u" "$peer_fit_u"
printf '%-36s %12.2f %% %12.2f %%\n' "fit omega" "$phri_fit_w" "$peer_fit_w"
