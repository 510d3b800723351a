#!/usr/bin/env bash
# Builds the libFuzzer targets with clang into build-fuzz and runs them, in one of two modes:
#   fuzz/run.sh ci [TARGET...]        fixed work (what CI runs): each target executes a fixed
#                                     number of inputs (-runs, table below) with a fixed -seed,
#                                     from an empty corpus over the committed seeds and every
#                                     regression input, in /tmp/phri-fuzz-ci/<target> with a
#                                     minimal environment and no address-space randomisation.
#                                     The same sources give the same executions, corpus and
#                                     verdict in any checkout, idle or loaded.
#   fuzz/run.sh SECONDS [TARGET...]   open-ended exploration: each target for SECONDS of wall
#                                     clock, growing a corpus kept in <build>/corpus/<target>
#                                     between runs. How far it gets depends on the machine; what
#                                     it finds becomes a regression input and a fix.
# Environment: PHRI_FUZZ_BUILD_DIR (default ./build-fuzz), PHRI_JOBS (build jobs, default 2),
#              PHRI_FUZZ_SEED (libFuzzer -seed, default 1), PHRI_FUZZ_RUNS_SCALE (ci mode: the
#              table's runs times this integer, default 1), PHRI_FUZZ_TIMEOUT (seconds one input
#              may take before it counts as a hang, default 60: wall clock, so generous enough
#              that a loaded machine never reaches it).
# Memory limits are explicit: -rss_limit_mb=2048 and -malloc_limit_mb=512 (a single allocation
# over 512 MB fails the run; every reader's per-byte bound, docs/reliability.md, is far below).
# Prints executions and a digest of the final corpus (its file names, the inputs' SHA-1) per
# target; exits non-zero when a target
# crashed (sanitizer report, trap, timeout or out-of-memory). Crashing inputs are kept in
# fuzz/crashes/<target>-<kind>-<sha1>; turn each into a regression input
# (tests/data/regression/<target prefix>_*.*) and fix the reader.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PHRI_FUZZ_BUILD_DIR:-$here/build-fuzz}
jobs=${PHRI_JOBS:-2}
mode=${1:-ci}
shift || true
all_targets=(dataset_csv_fuzzer dataset_mat_fuzzer config_yaml_fuzzer config_json_fuzzer
             scenario_yaml_fuzzer controller_fuzzer bag_mcap_fuzzer)
# Fixed work per target in ci mode: about 30 s each on an idle 2-core machine.
declare -A ci_runs=([dataset_csv_fuzzer]=50000 [dataset_mat_fuzzer]=50000
                    [config_yaml_fuzzer]=16000 [config_json_fuzzer]=80000
                    [scenario_yaml_fuzzer]=30000 [controller_fuzzer]=150000
                    [bag_mcap_fuzzer]=100000)
if [ "$mode" != ci ] && ! [[ "$mode" =~ ^[0-9]+$ ]]; then
  echo "usage: $0 ci|SECONDS [TARGET...]" >&2
  exit 2
fi
targets=("$@")
((${#targets[@]})) || targets=("${all_targets[@]}")

if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPHRI_BUILD_FUZZERS=ON -DPHRI_WITH_MPI=OFF -DPHRI_BUILD_TESTS=OFF \
    -DPHRI_BUILD_BENCHMARKS=OFF >/dev/null || exit 1
fi
cmake --build "$build" --target "${targets[@]}" -j "$jobs" || exit 1

# Seed corpora: small files from the repository (read-only inputs to libFuzzer), each target's
# regression inputs included, listed in a fixed order.
seed_files() {
  local regression="$here/tests/data/regression"
  case "$1" in
    dataset_csv_fuzzer) ls "$here"/fuzz/seeds/dataset_csv/* "$here"/tests/data/bad/dataset/*.csv
                        ls "$here"/tests/data/bad/dataset/*.bin "$regression"/dataset_csv_* ;;
    dataset_mat_fuzzer) ls "$here"/fuzz/seeds/dataset_mat/* "$here"/tests/data/bad/dataset/*.mat
                        ls "$regression"/dataset_mat_* ;;
    config_yaml_fuzzer) ls "$here"/fuzz/seeds/config_yaml/* "$here"/tests/data/bad/config/*.yaml
                        ls "$regression"/config_yaml_* ;;
    config_json_fuzzer) ls "$here"/fuzz/seeds/config_json/* "$here"/tests/data/bad/config/*.json
                        ls "$regression"/config_json_* ;;
    scenario_yaml_fuzzer) ls "$here"/share/scenarios/*.yaml "$here"/share/operators/*.yaml
                          ls "$here"/tests/data/bad/scenario/* "$here"/tests/data/bad/operator/*
                          ls "$regression"/scenario_yaml_* ;;
    controller_fuzzer) ls "$here"/fuzz/seeds/controller/* ;;
    bag_mcap_fuzzer) ls "$here"/fuzz/seeds/bag_mcap/* "$here"/tests/data/bad/dataset/bag_*.mcap
                     ls "$regression"/bag_mcap_* ;;
  esac 2>/dev/null | LC_ALL=C sort
}

mkdir -p "$here/fuzz/crashes"
asan_options=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
ubsan_options=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
if [ "$mode" = ci ]; then
  # Everything a run can see is the same in every checkout and on every machine: a fixed work
  # directory (binary, seeds, corpus, input file and artifacts inside it, given by relative
  # paths), a minimal environment, and no address-space randomisation (libFuzzer's comparison
  # tracing records operand values, pointers and paths among them, and mutates with them).
  ci_root=/tmp/phri-fuzz-ci
  mkdir -p "$ci_root"
  exec 9>"$ci_root.lock"
  flock 9  # one fixed-work run at a time on a machine
  norandom=(setarch "$(uname -m)" -R)
  "${norandom[@]}" true 2>/dev/null || {
    echo "fuzz: warning: cannot disable address-space randomisation here; runs may differ" >&2
    norandom=()
  }
fi
status=0
summary=()
for t in "${targets[@]}"; do
  seeds="$build/seeds/$t" log="$build/fuzz/$t.log"
  rm -rf "$seeds" && mkdir -p "$seeds"
  seed_files "$t" | while read -r f; do [ -f "$f" ] && cp "$f" "$seeds/"; done
  max_len=16384
  [ "$t" = controller_fuzzer ] && max_len=8192
  common=(-seed="${PHRI_FUZZ_SEED:-1}" -reload=0 -timeout="${PHRI_FUZZ_TIMEOUT:-60}"
          -rss_limit_mb=2048 -malloc_limit_mb=512 -max_len="$max_len" -print_final_stats=1)
  if [ "$mode" = ci ]; then
    runs=$((${ci_runs[$t]} * ${PHRI_FUZZ_RUNS_SCALE:-1}))
    echo "fuzz: $t, $runs executions ($(ls "$seeds" | wc -l) seeds)"
    work="$ci_root/$t"
    rm -rf "$work" && mkdir -p "$work/corpus" "$work/input" "$work/crashes"
    cp "$build/fuzz/$t" "$work/fuzzer"
    mkdir "$work/seeds"  # filled in name order: libFuzzer's order of equal-sized seeds
    ls "$seeds" | LC_ALL=C sort | while read -r f; do cp "$seeds/$f" "$work/seeds/"; done
    (cd "$work" && env -i PATH=/usr/bin:/bin ASAN_OPTIONS="$asan_options" \
       UBSAN_OPTIONS="$ubsan_options" PHRI_FUZZ_INPUT_DIR="$work/input" \
       "${norandom[@]}" ./fuzzer "${common[@]}" -runs="$runs" -artifact_prefix=crashes/ \
       corpus seeds) >"$log" 2>&1
    rc=$?
    corpus="$work/corpus"
    for f in "$work"/crashes/*; do
      [ -f "$f" ] && cp "$f" "$here/fuzz/crashes/$t-$(basename "$f")"
    done
  else
    corpus="$build/corpus/$t" scratch="$build/tmp/$t"
    rm -rf "$scratch" && mkdir -p "$corpus" "$scratch"
    echo "fuzz: $t for ${mode}s ($(ls "$seeds" | wc -l) seeds, $(ls "$corpus" | wc -l) corpus)"
    TMPDIR="$scratch" ASAN_OPTIONS="$asan_options" UBSAN_OPTIONS="$ubsan_options" \
      "$build/fuzz/$t" "${common[@]}" -max_total_time="$mode" \
      -artifact_prefix="$here/fuzz/crashes/$t-" "$corpus" "$seeds" >"$log" 2>&1
    rc=$?
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  digest=$(ls "$corpus" | LC_ALL=C sort | sha256sum | cut -c1-12)
  result=ok
  if [ "$rc" != 0 ]; then
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    result="CRASH (exit $rc; ${artifact:-see $log})"
    status=1
    grep -m3 -E 'ERROR|SUMMARY|contract violated|deadly signal' "$log" | sed 's/^/    /'
  fi
  summary+=("$(printf '%-22s %9s execs %7s exec/s  corpus %5s (%s)  %s' "$t" "${execs:-?}" \
    "${rate:-?}" "$(ls "$corpus" | wc -l)" "$digest" "$result")")
done
if [ "$mode" = ci ]; then
  echo "fuzz summary (fixed work, -seed=${PHRI_FUZZ_SEED:-1}; logs in $build/fuzz/*.log):"
else
  echo "fuzz summary (${mode}s per target; logs in $build/fuzz/*.log):"
fi
printf '  %s\n' "${summary[@]}"
exit $status
