#!/usr/bin/env bash
# On a clone without the data folder (../shared), the tests that read it skip, they do not fail:
# runs a test binary's data tests with PHRI_DATA_DIR pointing at an empty folder and checks that
# every one of them ran and was skipped, that none failed, and that the skip message names the
# missing file and PHRI_DATA_DIR.
# Usage: tests/data_skip_test.sh TEST_BINARY GTEST_FILTER MISSING_FILE_NAME
set -euo pipefail
binary=$1; filter=$2; missing=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/empty"
status=0
PHRI_DATA_DIR="$tmp/empty" PHRI_REQUIRE_DATA=0 "$binary" --gtest_filter="$filter" \
  > "$tmp/out.txt" 2>&1 || status=$?
cat "$tmp/out.txt"
fail() { echo "data_skip_test: $*" >&2; exit 1; }
[ "$status" -eq 0 ] || fail "$binary exited with $status (a data test failed instead of skipping)"
ran=$(sed -n 's/^\[==========\] \([0-9]*\) tests\? from .* ran\..*/\1/p' "$tmp/out.txt")
skipped=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) tests\?, listed below:.*/\1/p' "$tmp/out.txt")
[ -n "$ran" ] && [ "$ran" -gt 0 ] || fail "no test matched $filter"
[ "${skipped:-0}" -eq "$ran" ] || fail "$ran tests ran but ${skipped:-0} were skipped"
grep -q "missing data file $tmp/empty/.*$missing" "$tmp/out.txt" ||
  fail "no skip message names $tmp/empty/…/$missing"
grep -q "PHRI_DATA_DIR" "$tmp/out.txt" || fail "the skip message does not mention PHRI_DATA_DIR"
echo "data_skip_test: $ran of $ran data tests skipped with a message naming $missing"
