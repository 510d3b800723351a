#!/usr/bin/env bash
# The main job on the bundled default: the paper's experiment in closed loop (with figures),
# then the whole pipeline (identify → tune → export → simulate with the exported file).
set -euo pipefail
phri=${1:?usage: demo.sh PATH_TO_PHRI}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${PHRI_DEMO_OUT:-$(pwd)/phri-demo}
mkdir -p "$out"
echo "== The paper's experiment: paper_corridor, paper preset, healthy operator =="
"$phri" simulate --preset paper --scenario paper_corridor --operator healthy --seed 1 \
  --out "$out/paper_corridor.csv" --summary "$out/paper_corridor_summary.json"
cat "$out/paper_corridor_summary.json"; echo
"$phri" plot sim --log "$out/paper_corridor.csv" --scenario paper_corridor \
  --out-dir "$out/figures" > /dev/null
echo "figures: $out/figures (trajectory and the paper's Fig. 12-17)"
echo
PHRI_PIPELINE_OUT="$out/pipeline" "$here/scripts/pipeline.sh" "$phri"
echo "outputs in $out"
