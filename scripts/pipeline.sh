#!/usr/bin/env bash
# The whole pipeline on bundled data, each step printing its result:
#   1. identify phi and the command delay from the bundled Pioneer 3AT log (datasets/p3at_synthetic),
#   2. tune the gains for a user profile with a small budget, against that robot,
#   3. export them (ROS 2 parameter file + manifest),
#   4. run paper_corridor in closed loop with the exported file.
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

echo "== 2-3. Tune for the '$profile' profile ($evals evaluations) and export =="
"$phri" tune --robot "$out/robot.yaml" --profile "$profile" --max-evals "$evals" \
  --checkpoint "$out/tuning" --out "$out/controller.yaml" --manifest "$out/manifest.json" \
  | sed -n '/^tuning bank/,$p'

echo "== 4. paper_corridor with the exported controller ($profile operator) =="
operator=$profile
case "$profile" in load_carrying) operator=healthy ;; esac
"$phri" simulate --config "$out/controller.yaml" --scenario paper_corridor --operator "$operator" \
  --seed 1 --summary "$out/paper_corridor_tuned.json"
"$phri" simulate --config "$out/robot.yaml" --scenario paper_corridor --operator "$operator" --seed 1 \
  --summary "$out/paper_corridor_paper.json" | sed 's/^/paper gains: /'
echo "outputs in $out"
