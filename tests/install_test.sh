#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds examples/robot_node and
# tests/install_consumer against it with find_package(phri), runs the robot node on the paper
# preset and the consumer's CVODES simulation, and checks that the consumer compiled against the
# SUNDIALS headers phri was built with and linked the same library (PHRI_SUNDIALS): the bundled
# static copy installed beside phri, or the system's shared one.
set -euo pipefail
build=$1; source=$2; phri=$3; used=$4  # used: bundled or system (PHRI_SUNDIALS)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
for project in robot_node:"$source/examples/robot_node" consumer:"$source/tests/install_consumer"
do
  name=${project%%:*}
  cmake -S "${project#*:}" -B "$tmp/$name" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$tmp/prefix" > /dev/null
  cmake --build "$tmp/$name" > /dev/null
done
"$phri" config show --preset paper > "$tmp/controller.yaml"
"$tmp/robot_node/robot_node" "$tmp/controller.yaml"
"$tmp/consumer/simulate_robot"

bundled="$tmp/prefix/lib/phri/sundials"
commands="$tmp/consumer/compile_commands.json"
links=$(ldd "$tmp/consumer/simulate_robot")
case "$used" in
  bundled)
    [ -f "$bundled/lib/libsundials_cvodes.a" ] || fail "no bundled SUNDIALS in $bundled"
    grep -q -- "-isystem $bundled/include" "$commands" ||
      fail "the consumer does not compile against $bundled/include"
    grep -q "$bundled/lib/libsundials_cvodes.a" "$tmp/consumer/build.ninja" ||
      fail "the consumer does not link $bundled/lib/libsundials_cvodes.a"
    if grep -q libsundials <<< "$links"; then fail "the consumer loads a shared SUNDIALS too"; fi
    ;;
  system)
    [ ! -e "$bundled" ] || fail "a bundled SUNDIALS was installed by a system build"
    grep -q "libsundials_cvodes.so" <<< "$links" ||
      fail "the consumer does not load the system's libsundials_cvodes"
    ;;
  *) fail "unknown SUNDIALS choice '$used' (expected bundled or system)" ;;
esac
echo "install_test: robot_node and the CVODES consumer built and ran on the $used SUNDIALS"
