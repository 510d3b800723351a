#!/usr/bin/env bash
# The whole pipeline on bundled data, each step printing its result:
#   1. identify phi and the command delay from the bundled Pioneer 3AT log (datasets/p3at_synthetic),
#   1b. identify the person: an interaction log of the profile's operator walking the open floor
#       (made here by `phri simulate`, standing in for a logged session), fitted from the healthy
#       profile by `phri identify-person` into an operator file,
#   2. tune the gains for a user profile and that person with a small budget, against that robot,
#   3. export them (ROS 2 parameter file + manifest),
#   4. run paper_corridor in closed loop with the exported file and the identified person.
# Usage: scripts/pipeline.sh [PATH_TO_PHRI] [PROFILE] [MAX_EVALS]   (defaults: elderly, 60)
# Outputs in $PHRI_PIPELINE_OUT (default ./phri-pipeline). About a minute on 2 cores.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
phri=${1:-$here/build/bin/phri}
profile=${2:-elderly}
evals=${3:-60}
out=${PHRI_PIPELINE_OUT:-$(pwd)/phri-pipeline}
mkdir -p "$out"
data=$here/datasets/p3at_synthetic

echo "== 1. Identify the robot (phi1..phi6) from $data/estimation.csv =="
"$phri" identify --data "$data/estimation.csv" --validate "$data/validation.csv" --delay auto \
  --out "$out/robot.yaml" --report "$out/robot.report.json" --quiet

operator=$profile
case "$profile" in load_carrying) operator=healthy ;; esac
echo "== 1b. Identify the person ('$operator' operator, from an open-floor interaction log) =="
"$phri" simulate --scenario open_floor_load --operator "$operator" --seed 2 \
  --out "$out/interaction.csv" >/dev/null
"$phri" identify-person --data "$out/interaction.csv" --scenario open_floor_load \
  --operator healthy --name "${operator}_identified" --out "$out/operator.yaml" \
  --report "$out/operator.report.json" --quiet

# Tune for that person: the profile's objectives and constraints, its bank's people replaced by
# the identified one (and the people sampled around them).
cat > "$out/person.spec.yaml" <<SPEC
bank: {operators: ["$out/operator.yaml"]}
held_out: {operators: ["$out/operator.yaml"]}
SPEC

echo "== 2-3. Tune for the '$profile' profile and the identified person ($evals evaluations), export =="
# The tuner exports only gains that are feasible (no collision, the clearance, the goals) and
# better than the paper's, and that certify on a bank of runs nobody tuned for (phri certify);
# otherwise it writes nothing and exits non-zero, which the pipeline reports and goes on without
# a tuned file.
exported=1
"$phri" tune --robot "$out/robot.yaml" --profile "$profile" --spec "$out/person.spec.yaml" \
  --max-evals "$evals" \
  --checkpoint "$out/tuning" --out "$out/controller.yaml" --manifest "$out/manifest.json" \
  > "$out/tune.log" 2>&1 || exported=0
sed -n '/^tuning bank/,$p' "$out/tune.log" | grep -v '^phri: error' || true
if [ "$exported" = 0 ]; then
  grep -m1 '^phri: error' "$out/tune.log" || true
  echo "NOT EXPORTED: the chosen candidate of the $evals evaluations did not pass the profile's" \
       "constraints on the tuning or the certification bank (above); step 4 runs the paper's" \
       "gains only (tuning log: $out/tune.log)"
fi

echo "== 4. paper_corridor with the exported controller (the identified person) =="
if [ "$exported" = 1 ]; then
  "$phri" simulate --config "$out/controller.yaml" --scenario paper_corridor \
    --operator "$out/operator.yaml" --seed 1 --summary "$out/paper_corridor_tuned.json"
fi
"$phri" simulate --config "$out/robot.yaml" --scenario paper_corridor --operator "$out/operator.yaml" \
  --seed 1 --summary "$out/paper_corridor_paper.json" | sed 's/^/paper gains: /'
echo "outputs in $out"
