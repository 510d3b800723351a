#!/usr/bin/env bash
# Debian's SUNDIALS (compiled without optimisation) vs the optimised copy built from the same
# Debian source package (scripts/build-sundials), side by side in one run, with the SciPy peer:
#   1. `phri identify` on the Wall3 log, the whole process (loads the .mat, writes the report):
#      wall clock and CPU, median of PHRI_COMPARE_REPEAT runs (default 7), the two builds
#      alternating so that both see the same machine load;
#   2. phri_bench: BM_IdentifyWall3 (in process), the open loop at the peer's tolerances,
#      BM_ClosedLoopPaperCorridor (real-time factor) and, unless PHRI_COMPARE_LONG=0, the 1 h
#      100 Hz multisine identification (BM_IdentifySynthetic100Hz/seconds:3600/multisine:1/cvodes:1);
#   3. bench/scipy_peer.py on Wall3 (once);
# all on the CVODES path (`--method adams`, the `cvodes:1` benchmarks; identification's default
# integrator, Dormand-Prince, does not use SUNDIALS), then a table of both builds, the speed-up,
# and the ratio to the peer. Exits non-zero if the two builds' Wall3 fits differ (they must give
# the same answer) or a build links the wrong SUNDIALS.
# Usage: bench/sundials_compare.sh BUNDLED_BUILD_DIR SYSTEM_BUILD_DIR
#   e.g. cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPHRI_SUNDIALS=bundled
#        cmake -S . -B build-system -G Ninja -DCMAKE_BUILD_TYPE=Release -DPHRI_SUNDIALS=system
#        cmake --build build --target phri phri_bench; cmake --build build-system --target ...
#        bench/sundials_compare.sh build build-system | tee bench/results/sundials_compare.txt
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
[[ $# -eq 2 ]] || { echo "usage: $0 BUNDLED_BUILD_DIR SYSTEM_BUILD_DIR" >&2; exit 2; }
declare -A dir=([bundled]="$1" [system]="$2")
wall3="${PHRI_WALL3:-${PHRI_DATA_DIR:-$repo/../shared}/datasets/wall3/IDENTIFICACION_DATOS.mat}"
repeat="${PHRI_COMPARE_REPEAT:-7}"
py=/usr/bin/python3  # Debian's python with numpy/scipy
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "sundials_compare.sh: $*" >&2; exit 1; }

[[ -f "$wall3" ]] || fail "missing the Wall3 log $wall3 (set PHRI_WALL3 or PHRI_DATA_DIR)"
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || fail "PHRI_COMPARE_REPEAT must be a positive integer"
for which in bundled system; do
  for f in phri phri_bench; do
    [[ -x "${dir[$which]}/bin/$f" ]] || fail "missing ${dir[$which]}/bin/$f (build it first)"
  done
  # The system build loads Debian's shared libsundials_cvodes; the bundled one links it in.
  if ldd "${dir[$which]}/bin/phri" | grep -q libsundials_cvodes; then linked=system
  else linked=bundled; fi
  [[ "$linked" == "$which" ]] || fail "${dir[$which]}/bin/phri links the $linked SUNDIALS"
done

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPUs," \
     "$(free -g | awk '/^Mem:/ {print $2}') GiB; load average at start:" \
     "$(cut -d' ' -f1-3 /proc/loadavg)"

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

echo "== phri identify Wall3, whole process, $repeat runs per build, alternating"
for ((i = 0; i < repeat; ++i)); do
  for which in system bundled; do
    start=$(date +%s.%N)
    /usr/bin/time -f '%U %S' -o "$tmp/cpu.txt" "${dir[$which]}/bin/phri" identify --method adams --data "$wall3" \
      --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts --report "$tmp/$which.json" -q
    end=$(date +%s.%N)
    echo "$end - $start" | bc -l >> "$tmp/$which.wall"
    awk '{print $1 + $2}' "$tmp/cpu.txt" >> "$tmp/$which.cpu"
  done
done
declare -A wall cpu fit_u fit_w solver
for which in system bundled; do
  wall[$which]=$(median < "$tmp/$which.wall")
  cpu[$which]=$(median < "$tmp/$which.cpu")
  fit_u[$which]=$(jq -r '.fit_percent.u' "$tmp/$which.json")
  fit_w[$which]=$(jq -r '.fit_percent.omega' "$tmp/$which.json")
  solver[$which]=$(jq -r '.solver.time_s' "$tmp/$which.json")
  echo "$which: phi = $(jq -c '.phi' "$tmp/$which.json")"
done

filter='^(BM_IdentifyWall3/cvodes:1|BM_ClosedLoopPaperCorridor/dormand_prince:0'
filter+='|BM_RobotOpenLoopSettings/sens:0/solver:2/rtol_exp:6/errcon:1/module:0'
[[ "${PHRI_COMPARE_LONG:-1}" == 0 ]] || filter+='|BM_IdentifySynthetic100Hz/seconds:3600/multisine:1/cvodes:1'
filter+=')$'
for which in system bundled; do
  echo "== phri_bench, $which SUNDIALS"
  "${dir[$which]}/bin/phri_bench" --benchmark_filter="$filter" --benchmark_out="$tmp/$which.bench.json" \
    --benchmark_out_format=json 2>&1 | grep -v "^\*\*\*WARNING\|^$"
done
# bench <which> <name prefix> <field>: a field of the first benchmark whose name starts so.
bench() {
  jq -r --arg n "$2" --arg f "$3" \
    '[.benchmarks[] | select(.name | startswith($n))][0][$f] // "nan"' "$tmp/$1.bench.json"
}
to_ms() {  # to_ms <which> <name prefix>: CPU time in ms (the fair one on a shared machine)
  local t unit
  t=$(bench "$1" "$2" cpu_time); unit=$(bench "$1" "$2" time_unit)
  case "$unit" in ns) echo "$t / 1000000" | bc -l ;; us) echo "$t / 1000" | bc -l ;;
    ms) echo "$t" ;; s) echo "$t * 1000" | bc -l ;; *) echo nan ;; esac
}

echo "== SciPy peer on Wall3 (once)"
"$py" "$here/scipy_peer.py" "$wall3" | tee "$tmp/peer.txt"
get() { sed -n "s/^$1: \([^ ]*\).*/\1/p" "$tmp/peer.txt"; }
peer_id_s=$(get peer_identify_wall3_s)
peer_id_cpu_s=$(get peer_identify_wall3_cpu_s)
peer_open_ms=$(get peer_open_loop_501_ms)

ratio() { echo "$1 / $2" | bc -l; }
echo
printf '%-44s %12s %12s %9s %12s\n' "work" "system" "bundled" "speed-up" "SciPy/bundled"
row() {  # row <label> <system> <bundled> <unit> [<peer>]
  local peer_ratio=""
  [[ -n "${5:-}" ]] && peer_ratio=$(printf '%.1fx' "$(ratio "$5" "$3")")
  printf '%-44s %10.4g %s %10.4g %s %8.2fx %12s\n' "$1" "$2" "$4" "$3" "$4" "$(ratio "$2" "$3")" \
    "$peer_ratio"
}
row "identify Wall3, process wall clock" "${wall[system]}" "${wall[bundled]}" s "$peer_id_s"
row "identify Wall3, process CPU" "${cpu[system]}" "${cpu[bundled]}" s "$peer_id_cpu_s"
row "identify Wall3, report's solver.time_s" "${solver[system]}" "${solver[bundled]}" s "$peer_id_s"
row "BM_IdentifyWall3 (in process, CPU)" "$(to_ms system BM_IdentifyWall3)" \
  "$(to_ms bundled BM_IdentifyWall3)" ms "$(echo "$peer_id_cpu_s * 1000" | bc -l)"
row "open loop 501 samples, peer tol., CPU" "$(to_ms system BM_RobotOpenLoopSettings)" \
  "$(to_ms bundled BM_RobotOpenLoopSettings)" ms "$(get peer_open_loop_501_cpu_ms)"
row "closed loop paper_corridor, CPU" "$(to_ms system BM_ClosedLoopPaperCorridor)" \
  "$(to_ms bundled BM_ClosedLoopPaperCorridor)" ms
printf '%-44s %10.0f x  %10.0f x\n' "  real-time factor (wall clock)" \
  "$(bench system BM_ClosedLoopPaperCorridor real_time_factor)" \
  "$(bench bundled BM_ClosedLoopPaperCorridor real_time_factor)"
if [[ "${PHRI_COMPARE_LONG:-1}" != 0 ]]; then
  row "identify 1 h 100 Hz multisine log, CPU" \
    "$(echo "$(to_ms system BM_IdentifySynthetic100Hz) / 1000" | bc -l)" \
    "$(echo "$(to_ms bundled BM_IdentifySynthetic100Hz) / 1000" | bc -l)" s
fi
printf '%-44s %5.2f / %5.2f %5.2f / %5.2f %12s\n' "fit u / omega % (Wall3; SciPy last)" \
  "${fit_u[system]}" "${fit_w[system]}" "${fit_u[bundled]}" "${fit_w[bundled]}" \
  "$(get peer_fit_u_pct) / $(get peer_fit_w_pct)"
echo "SciPy peer: identify Wall3 $peer_id_s s wall clock, $peer_id_cpu_s s CPU" \
     "(ratios: wall clock to wall clock, CPU to CPU)"
same=$(echo "define abs(x) { if (x < 0) return -x; return x; };
  abs(${fit_u[system]} - ${fit_u[bundled]}) < 0.01 && abs(${fit_w[system]} - ${fit_w[bundled]}) < 0.01" | bc -l)
[[ "$same" == 1 ]] || fail "the two builds' Wall3 fits differ"
