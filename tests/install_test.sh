#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds examples/robot_node against it with
# find_package(phri), and runs it on the paper preset.
set -euo pipefail
build=$1; source=$2; phri=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
cmake -S "$source/examples/robot_node" -B "$tmp/node" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > /dev/null
cmake --build "$tmp/node" > /dev/null
"$phri" config show --preset paper > "$tmp/controller.yaml"
"$tmp/node/robot_node" "$tmp/controller.yaml"
