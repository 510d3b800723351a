#!/usr/bin/env bash
# The main job on the bundled default. Grows with the project: today it prints the paper's
# configuration and runs the closed-loop paper_corridor experiment when the simulator is built.
set -euo pipefail
phri=${1:?usage: demo.sh PATH_TO_PHRI}
out=${PHRI_DEMO_OUT:-$(pwd)/phri-demo}
mkdir -p "$out"
echo "== The paper's controller configuration (ROS 2 parameter file) =="
"$phri" config show --preset paper | tee "$out/paper.yaml"
"$phri" config validate "$out/paper.yaml"
if "$phri" simulate --help >/dev/null 2>&1; then
  echo "== Closed-loop simulation of the paper's experiment (paper_corridor, healthy operator) =="
  "$phri" simulate --preset paper --scenario paper_corridor --operator healthy --seed 1 \
    --out "$out/paper_corridor.csv" --summary "$out/paper_corridor_summary.json"
  cat "$out/paper_corridor_summary.json"; echo
  if "$phri" plot --help >/dev/null 2>&1; then
    "$phri" plot sim --log "$out/paper_corridor.csv" --scenario paper_corridor \
      --out-dir "$out/figures" > /dev/null
    echo "figures: $out/figures (trajectory and the paper's Fig. 12-17)"
  fi
fi
echo "outputs in $out"
