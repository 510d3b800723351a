#!/usr/bin/env bash
# Measures `phri tune` on bench/scaling_spec.yaml (one candidate per round),
# bench/scaling_starts.yaml (a local stage of 4 starts) and bench/scaling_population.yaml (a DE
# stage of 16 per generation) at 1 rank x 1 thread (with the timing trace), 1 rank x 2 threads
# and 2 ranks x 1 thread, then runs the scaling model on the trace (docs/performance.md,
# "Scaling over ranks").
# Usage: bench/scaling_measure.sh BUILD_DIR [OUT_DIR [SPEC...]]   (needs mpirun for 2 ranks)
set -euo pipefail
build=$(realpath "$1"); out=$(realpath -m "${2:-bench/results/scaling}")
specs=("${@:3}"); [ ${#specs[@]} -gt 0 ] || specs=(scaling_spec scaling_starts scaling_population)
here=$(cd "$(dirname "$0")" && pwd)
phri=$build/bin/phri
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
wall() {  # wall NAME COMMAND...: seconds of wall time, the files in $out/NAME
  local name=$1; shift
  rm -rf "${out:?}/$name"; mkdir -p "$out/$name"
  local t0; t0=$(date +%s.%N)
  (cd "$out/$name" && "$@" --no-progress --certify-runs 2 --allow-uncertified --out c.yaml \
     --manifest m.json > out.txt 2> err.txt)
  echo "$(date +%s.%N) - $t0" | bc
}
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
for spec in "${specs[@]}"; do
  args=(tune --spec "$here/$spec.yaml")
  t11=$(PHRI_TIMING_TRACE="$out/$spec.trace.json" wall "$spec-1x1" "$phri" "${args[@]}" --threads 1)
  t12=$(wall "$spec-1x2" "$phri" "${args[@]}" --threads 2)
  t21=$(wall "$spec-2x1" mpirun --oversubscribe -np 2 "$phri" "${args[@]}" --threads 1)
  for shape in 1x2 2x1; do
    cmp "$out/$spec-1x1/c.tuning/checkpoint.json" "$out/$spec-$shape/c.tuning/checkpoint.json"
  done
  echo "$spec: 1x1 $t11 s, 1x2 $t12 s, 2x1 $t21 s (the same checkpoint);" \
    "load $(cut -d' ' -f1-3 /proc/loadavg)"
  model=(--starts 4 16)
  [ "$spec" = scaling_starts ] && model=(--starts --first-label "rounds as traced (4 starts)")
  [ "$spec" = scaling_population ] &&
    model=(--starts --first-label "rounds as traced (DE, 16 per generation)" --by-round-size)
  measured=(--measured "1x1=$t11" "1x2=$t12" "2x1=$t21")
  # The check against the measured points: wall times as measured (a loaded machine included).
  /usr/bin/python3 "$here/scaling_model.py" "$out/$spec.trace.json" --clock wall \
    "${measured[@]}" "${model[@]}" | tee "$out/$spec.check.txt"
  # The prediction for idle cores: every run's and the search's CPU time.
  /usr/bin/python3 "$here/scaling_model.py" "$out/$spec.trace.json" --clock cpu \
    "${measured[@]}" "${model[@]}" --png "$out/$spec.png" | tee "$out/$spec.txt"
done
