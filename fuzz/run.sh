#!/usr/bin/env bash
# Builds the libFuzzer targets with clang into build-fuzz and runs each for N seconds.
#   fuzz/run.sh [SECONDS] [TARGET...]     default 60 s each, all targets
# Environment: PHRI_FUZZ_BUILD_DIR (default ./build-fuzz), PHRI_JOBS (build jobs, default 2),
#              PHRI_FUZZ_SEED (libFuzzer -seed, default 1: the same mutations on every run),
#              PHRI_FUZZ_TIMEOUT (seconds one input may take before it counts as a hang, default 60:
#              wall clock, so generous on a loaded machine).
# Prints executions per target; exits non-zero when a target crashed (sanitizer report, trap,
# timeout or out-of-memory). Crashing inputs are kept in fuzz/crashes/<target>-<kind>-<sha1>;
# turn each into a regression test (tests/data/regression/ + a test asserting a clean error).
# The grown corpus is kept in <build>/corpus/<target> between runs (longer runs: docs/reliability.md).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${PHRI_FUZZ_BUILD_DIR:-$here/build-fuzz}
jobs=${PHRI_JOBS:-2}
seconds=${1:-60}
shift || true
all_targets=(dataset_csv_fuzzer dataset_mat_fuzzer config_yaml_fuzzer config_json_fuzzer
             scenario_yaml_fuzzer controller_fuzzer)
targets=("$@")
((${#targets[@]})) || targets=("${all_targets[@]}")

if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPHRI_BUILD_FUZZERS=ON -DPHRI_BUILD_TESTS=OFF -DPHRI_BUILD_BENCHMARKS=OFF >/dev/null || exit 1
fi
cmake --build "$build" --target "${targets[@]}" -j "$jobs" || exit 1

# Seed corpora: small files from the repository (read-only inputs to libFuzzer).
seed_files() {
  case "$1" in
    dataset_csv_fuzzer) ls "$here"/fuzz/seeds/dataset_csv/* "$here"/tests/data/bad/dataset/*.csv
                        ls "$here"/tests/data/bad/dataset/*.bin ;;
    dataset_mat_fuzzer) ls "$here"/fuzz/seeds/dataset_mat/* "$here"/tests/data/bad/dataset/*.mat ;;
    config_yaml_fuzzer) ls "$here"/fuzz/seeds/config_yaml/* "$here"/tests/data/bad/config/*.yaml ;;
    config_json_fuzzer) ls "$here"/fuzz/seeds/config_json/* "$here"/tests/data/bad/config/*.json ;;
    scenario_yaml_fuzzer) ls "$here"/share/scenarios/*.yaml "$here"/share/operators/*.yaml
                          ls "$here"/tests/data/bad/scenario/* "$here"/tests/data/bad/operator/* ;;
    controller_fuzzer) ls "$here"/fuzz/seeds/controller/* ;;
  esac 2>/dev/null
}

mkdir -p "$here/fuzz/crashes"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
status=0
summary=()
for t in "${targets[@]}"; do
  seeds="$build/seeds/$t" corpus="$build/corpus/$t" log="$build/fuzz/$t.log"
  rm -rf "$seeds" && mkdir -p "$seeds" "$corpus"
  seed_files "$t" | while read -r f; do [ -f "$f" ] && cp "$f" "$seeds/"; done
  max_len=16384
  [ "$t" = controller_fuzzer ] && max_len=8192
  echo "fuzz: $t for ${seconds}s ($(ls "$seeds" | wc -l) seeds, $(ls "$corpus" | wc -l) corpus)"
  "$build/fuzz/$t" -seed="${PHRI_FUZZ_SEED:-1}" -max_total_time="$seconds" \
    -timeout="${PHRI_FUZZ_TIMEOUT:-60}" -rss_limit_mb=2048 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$here/fuzz/crashes/$t-" \
    "$corpus" "$seeds" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  result=ok
  if [ "$rc" != 0 ]; then
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    result="CRASH (exit $rc; ${artifact:-see $log})"
    status=1
    grep -m3 -E 'ERROR|SUMMARY|contract violated|deadly signal' "$log" | sed 's/^/    /'
  fi
  summary+=("$(printf '%-22s %12s execs %8s exec/s  corpus %5s  %s' "$t" "${execs:-?}" \
    "${rate:-?}" "$(ls "$corpus" | wc -l)" "$result")")
done
echo "fuzz summary (${seconds}s per target; logs in $build/fuzz/*.log):"
printf '  %s\n' "${summary[@]}"
exit $status
