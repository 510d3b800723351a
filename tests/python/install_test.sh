#!/usr/bin/env bash
# Installs the build into a temporary prefix and imports the installed package with the
# interpreter it was built for: it is the installed copy, and it finds share/phri under its
# prefix (not the source tree), also where the C++ libraries look it up themselves.
set -euo pipefail
build=$1; python=$2; site=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
case "$site" in /*) dir=$site ;; *) dir=$tmp/prefix/$site ;; esac
cd "$tmp"
PYTHONPATH="$dir" "$python" - "$tmp/prefix" <<'PY'
import os
import sys

import phri

prefix = os.path.realpath(sys.argv[1])
where = os.path.realpath(phri.__file__)
assert where.startswith(prefix + os.sep), f"imported {where}, not the copy under {prefix}"
scenario = os.path.realpath(phri.load_scenario("door").source)
assert scenario.startswith(os.path.join(prefix, "share", "phri")), scenario
assert phri.preset("paper").is_valid()
# The tuning library's own lookup (profiles, banks) searches this prefix too: a profile that
# only the installed tree has is listed.
profiles = os.path.join(prefix, "share", "phri", "tuning", "profiles")
with open(os.path.join(profiles, "elderly.yaml")) as src, \
        open(os.path.join(profiles, "only_installed.yaml"), "w") as dst:
    dst.write(src.read())
assert "only_installed" in phri.tuning_profile_names(), phri.tuning_profile_names()
print(f"installed phri {phri.__version__} imports from {where}")
PY
