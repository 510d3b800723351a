#!/usr/bin/env bash
# `mpirun -np N phri tune|certify` writes the same files as the single-process command, byte for
# byte, for N = 1, 2, 3; a bad input ends every rank with the same status, without hanging; and
# an input that only one rank cannot read ends the job (abort) instead of hanging it.
# A run that faults on one rank ends the job with a message naming the rank and the run, and
# --resume on another number of ranks completes it; `tune-starts` checks a local stage with
# several starts in lock-step the same way as `tune`, `tune-population` a global DE stage (a
# generation per batch).
# Usage: tests/mpi/mpi_test.sh
#        certify|tune|tune-starts|tune-population|bad-input|interrupt|diverged|fault
#        PHRI_BINARY WITH_MPI(ON|OFF)
# Exits 77 (ctest: skipped) when phri is built without MPI or mpirun is missing.
# The manifest is compared without "created_utc" and "time_s" (clock readings, which differ
# between any two runs); every other file is compared whole. The ranks are printed on stdout and
# stderr only, never written to a file.
# mpirun's environment (set by ctest, see tests/CMakeLists.txt; docs/cluster.md): as root it
# needs OMPI_ALLOW_RUN_AS_ROOT=1 and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; more ranks than cores
# need --oversubscribe; containers that forbid cross-process memory access (CMA) need
# OMPI_MCA_btl_vader_single_copy_mechanism=none.
set -euo pipefail
mode=$1; phri=$(realpath "$2"); with_mpi=$3
if [ "$with_mpi" != ON ]; then echo "mpi_test: phri is built without MPI: skipped"; exit 77; fi
command -v mpirun >/dev/null || { echo "mpi_test: no mpirun: skipped"; exit 77; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "mpi_test: $*" >&2; exit 1; }
mpi() { local n=$1; shift; timeout 600 mpirun --oversubscribe -np "$n" "$@"; }
# The tuning spec the tests start from (also tests/cli/tune_cli_test.cc's).
tiny=$(dirname "$(realpath "$0")")/../data/good/tiny_spec.yaml

# The manifest without its clock readings.
strip_clock() {
  python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j.pop("created_utc"); j.pop("time_s")
print(json.dumps(j, sort_keys=True))' "$1"
}
same() {  # same FILE_A FILE_B
  cmp "$1" "$2" || { diff "$1" "$2" | head -20; fail "$2 differs from the single-process $1"; }
}

case "$mode" in
certify)
  args=(certify --preset paper --profile healthy --runs 5 --threads 1)
  "$phri" "${args[@]}" --report "$tmp/ref.json" --markdown "$tmp/ref.md" > "$tmp/ref.out"
  for n in 1 2 3; do
    mpi "$n" "$phri" "${args[@]}" --report "$tmp/r$n.json" --markdown "$tmp/r$n.md" \
      > "$tmp/r$n.out" 2> "$tmp/r$n.err" || { cat "$tmp/r$n.err"; fail "-np $n failed"; }
    same "$tmp/ref.json" "$tmp/r$n.json"
    same "$tmp/ref.md" "$tmp/r$n.md"
    # Only rank 0 prints: one summary, not one per rank.
    [ "$(grep -c '^certify: ' "$tmp/r$n.out")" -eq 1 ] || fail "-np $n: the summary is not printed once"
    if [ "$n" -gt 1 ]; then
      grep -q "$n MPI ranks" "$tmp/r$n.out" || fail "-np $n: the ranks are not reported"
      grep -q "^phri: rank $((n - 1)): .* busy" "$tmp/r$n.err" || fail "-np $n: no efficiency line"
      cat "$tmp/r$n.err"
    fi
  done
  echo "mpi_test: certify with 1, 2 and 3 ranks wrote the single-process report"
  ;;
tune|tune-starts|tune-population)
  starts=1; [ "$mode" = tune-starts ] && starts=3
  # With the default validation stage (its candidates are one batch) and $starts local starts;
  # tune-population replaces the global stage by the batched population stage.
  population=()
  [ "$mode" = tune-population ] &&
    population=(-e "s/GN_DIRECT_L, max_evaluations: 24/DE, max_evaluations: 22, population: 6/")
  sed -e '/^validation:/d' "${population[@]}" \
    -e "s/max_evaluations: 12}/max_evaluations: 12, starts: $starts}/" "$tiny" > "$tmp/tiny.yaml"
  tune() {  # tune DIR [mpirun -np N]: in $tmp/run (the files name their paths), then to DIR
    local d=$1; shift; rm -rf "$tmp/run"; mkdir -p "$tmp/run"
    "$@" "$phri" tune --spec "$tmp/tiny.yaml" --no-progress --certify-runs 2 --allow-uncertified \
      --out "$tmp/run/c.yaml" --manifest "$tmp/run/m.json" ${threads:+--threads "$threads"} \
      > "$tmp/run/out" 2> "$tmp/run/err" ||
      { cat "$tmp/run/err"; fail "$* tune failed"; }
    mv "$tmp/run" "$d"
  }
  tune "$tmp/ref"
  if [ "$mode" != tune ]; then  # a second thread count: the same files
    threads=2 tune "$tmp/ref2"
    for f in c.yaml c.tuning/checkpoint.json c.tuning/pareto.csv; do
      same "$tmp/ref/$f" "$tmp/ref2/$f"
    done
  fi
  if [ "$starts" -gt 1 ]; then
    grep -q '"start": 2' "$tmp/ref/c.tuning/checkpoint.json" || fail "no evaluation of start 2"
  fi
  if [ "$mode" = tune-population ]; then
    grep -q '"algorithm": "DE"' "$tmp/ref/c.tuning/checkpoint.json" || fail "no DE stage"
    grep -q '^  global (DE): MAXEVAL_REACHED, 22 evaluations' "$tmp/ref/out" ||
      { cat "$tmp/ref/out"; fail "the DE stage did not make its 22 evaluations"; }
  fi
  for n in 1 2 3; do
    tune "$tmp/np$n" mpi "$n"
    for f in c.yaml c.tuning/checkpoint.json c.tuning/pareto.csv; do
      same "$tmp/ref/$f" "$tmp/np$n/$f"
    done
    [ "$(strip_clock "$tmp/ref/m.json")" = "$(strip_clock "$tmp/np$n/m.json")" ] ||
      fail "-np $n: the manifest differs from the single-process one"
    [ "$(grep -c '^profile ' "$tmp/np$n/out")" -eq 1 ] || fail "-np $n: printed more than once"
    [ "$n" -gt 1 ] && cat "$tmp/np$n/err"
  done
  echo "mpi_test: $mode with 1, 2 and 3 ranks wrote the single-process files"
  ;;
bad-input)
  printf 'kinematic: {k_rho: [oops\n' > "$tmp/bad.yaml"
  # Each rank records its own status (mpirun reports only one).
  status=0
  mpi 3 sh -c '"$1" certify --config "$2" --profile healthy --runs 2 --report "$3/r.json"; \
               echo $? > "$3/status.$OMPI_COMM_WORLD_RANK"' sh "$phri" "$tmp/bad.yaml" "$tmp" \
    > "$tmp/out" 2>&1 || status=$?
  cat "$tmp/out"
  [ "$status" -ne 124 ] || fail "mpirun timed out (a rank hung)"
  for r in 0 1 2; do
    [ -f "$tmp/status.$r" ] || fail "rank $r left no status"
    [ "$(cat "$tmp/status.$r")" = 2 ] || fail "rank $r exited $(cat "$tmp/status.$r"), not 2"
  done
  [ "$(grep -c 'phri: error' "$tmp/out")" -eq 1 ] || fail "the error is not printed exactly once"
  [ ! -e "$tmp/r.json" ] || fail "a report was written for a bad input"
  # A status other than 0 from phri itself also reaches mpirun's.
  status=0
  mpi 2 "$phri" certify --config "$tmp/bad.yaml" --profile healthy --runs 2 \
    --report "$tmp/r.json" > /dev/null 2>&1 || status=$?
  [ "$status" = 2 ] || fail "mpirun exited $status, not 2"
  echo "mpi_test: a bad input ends all 3 ranks with status 2"
  ;;
interrupt)
  # SIGINT reaching one rank only (srun forwards signals to the ranks at different moments):
  # every rank stops at the same evaluation and the best point so far is exported (status 130);
  # --resume on 2 ranks then ends with the checkpoint of an uninterrupted single-process run.
  cat > "$tmp/long.yaml" <<'SPEC'
name: long
variables:
  human.mass: free
  human.damping: free
  kinematic.k_rho: free
only_listed_variables: true
bank: {scenarios: [door], operators: [healthy], operator_samples: 2}
optimizer:
  threads: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 300}
SPEC
  cd "$tmp"
  args=(tune --spec long.yaml --certify-runs 2 --allow-uncertified --out c.yaml --manifest m.json)
  "$phri" "${args[@]}" --no-progress > out 2>&1 || { cat out; fail "the single-process run failed"; }
  mkdir ref && mv c.yaml m.json c.tuning ref/
  status=0
  mpirun --oversubscribe -np 2 "$phri" "${args[@]}" --progress > out 2> err & launcher=$!
  for _ in $(seq 600); do grep -q 'eval 5/' err 2>/dev/null && break; sleep 0.1; done
  rank=$(pgrep -P "$launcher" -f 'phri tune' | tail -1)
  [ -n "$rank" ] || fail "no rank process found under mpirun"
  kill -INT "$rank"
  wait "$launcher" || status=$?
  [ "$status" = 130 ] || { tail err; fail "interrupted job exited $status, not 130"; }
  grep -q 'Tuning interrupted' out || fail "the interruption was not reported"
  [ -f c.yaml ] && [ -f m.json ] || fail "the best point so far was not exported"
  python3 -c 'import json,sys; c=json.load(open("c.tuning/checkpoint.json"))
sys.exit(0 if c["termination"] == "interrupted" and len(c["evaluations"]) < 300 else 1)' ||
    fail "the checkpoint is not that of an interrupted search"
  timeout 600 mpirun --oversubscribe -np 2 "$phri" "${args[@]}" --no-progress \
    --resume c.tuning > out 2> err || { cat err; fail "the resumed job failed"; }
  same ref/c.tuning/checkpoint.json c.tuning/checkpoint.json
  echo "mpi_test: interrupted on one rank, resumed on 2: the uninterrupted run's checkpoint"
  ;;
diverged)
  # An input only rank 1 cannot read (a file missing on its node): rank 1 fails at once while
  # rank 0 waits for it in the first bank evaluation. The job must end (abort), not hang.
  printf 'kinematic: {k_rho: [oops\n' > "$tmp/bad.yaml"
  "$phri" config show --preset paper --format yaml > "$tmp/good.yaml"
  status=0
  start=$SECONDS
  timeout 300 mpirun --oversubscribe -np 2 sh -c \
    'c=$2; [ "$OMPI_COMM_WORLD_RANK" = 1 ] && c=$3; exec "$1" certify --config "$c" \
       --profile healthy --runs 4 --threads 1 --report "$4/r.json"' \
    sh "$phri" "$tmp/good.yaml" "$tmp/bad.yaml" "$tmp" > "$tmp/out" 2>&1 || status=$?
  cat "$tmp/out"
  [ "$status" -ne 124 ] || fail "mpirun timed out (the ranks hung)"
  [ "$status" -ne 0 ] || fail "mpirun exited 0 although rank 1 failed"
  grep -q "phri: rank 1 of 2 ended with status 2 but the other ranks went on" "$tmp/out" ||
    fail "rank 1 did not say why it aborted the job"
  echo "mpi_test: a rank that failed alone aborted the job after $((SECONDS - start)) s"
  ;;
fault)
  # The first run rank 1 executes in its 6th bank evaluation throws (PHRI_INJECT_FAULT, a fault
  # of that process): the job ends with a status other than 0 and a message naming rank 1 and
  # the run, the checkpoint holds the evaluations before it, and --resume on 3 ranks ends with
  # the checkpoint of an uninterrupted single-process run.
  # A second scene, the default cost and the global stage only, of 20 evaluations.
  sed -e 's/scenarios: \[door\]/scenarios: [door, cluttered]/' -e '/^cost:/d' -e '/label: local/d' \
    -e 's/max_evaluations: 24/max_evaluations: 20/' "$tiny" > "$tmp/tiny.yaml"
  cd "$tmp"
  args=(tune --spec tiny.yaml --no-progress --certify-runs 2 --allow-uncertified --out c.yaml
        --manifest m.json)
  "$phri" "${args[@]}" > out 2>&1 || { cat out; fail "the single-process run failed"; }
  mkdir ref && mv c.yaml m.json c.tuning ref/
  status=0
  PHRI_INJECT_FAULT=1:6 mpi 2 -x PHRI_INJECT_FAULT "$phri" "${args[@]}" > out 2> err ||
    status=$?
  cat err
  [ "$status" -ne 124 ] || fail "mpirun timed out (a rank hung)"
  [ "$status" -ne 0 ] || fail "mpirun exited 0 although a run faulted on rank 1"
  named='^phri: error: evaluation [0-9]*: rank 1 of 2: run [0-9]* (.*, seed [0-9]*): injected'
  grep -q "$named" err ||
    fail "rank 0 did not name the rank and the run"
  grep -q "^phri: rank 1 of 2: run [0-9]* (" err || fail "rank 1 did not say it on its own stderr"
  [ ! -e c.yaml ] || fail "a controller was exported after a fault"
  python3 -c 'import json,sys; c=json.load(open("c.tuning/checkpoint.json"))
sys.exit(0 if c["termination"] == "fault" and 0 < len(c["evaluations"]) < 20 else 1)' ||
    fail "the checkpoint is not that of a search ended by a fault"
  mpi 3 "$phri" "${args[@]}" --resume c.tuning > out 2> err || { cat err; fail "the resumed job failed"; }
  same ref/c.tuning/checkpoint.json c.tuning/checkpoint.json
  echo "mpi_test: a fault on rank 1 named the rank and the run; resumed on 3 ranks: the same checkpoint"
  ;;
*) fail "unknown mode $mode" ;;
esac
