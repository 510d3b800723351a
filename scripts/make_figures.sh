#!/usr/bin/env bash
# Reproduces docs/figures/: the paper's experiment (paper_corridor, paper preset, healthy
# operator, seed 1) and the admittance figure. Usage: scripts/make_figures.sh [PATH_TO_PHRI]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
phri=${1:-$here/build/bin/phri}
out=$here/docs/figures
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
"$phri" simulate --preset paper --scenario paper_corridor --operator healthy --seed 1 \
  --out "$tmp/paper_corridor.csv" --summary "$out/paper_corridor_summary.json"
"$phri" plot sim --log "$tmp/paper_corridor.csv" --scenario paper_corridor --out-dir "$tmp/fig"
"$phri" plot admittance --out-dir "$tmp/fig"
cp "$tmp"/fig/*.png "$out/"
echo "figures in $out"
