#!/usr/bin/env bash
# Installs uavrelay from an existing build tree into a temporary prefix and
# builds examples/cpp/coverage_example (uavrelay::uavrelay) and, when the
# agents library was built, examples/cpp/train_example (uavrelay::uavrelay_rl)
# against it with find_package(uavrelay): the CMake package test of the
# install rules.
set -euo pipefail
build=${1:?usage: run_package_test.sh BUILD_DIR}
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
gen=()
command -v ninja > /dev/null && gen=(-G Ninja)
cmake -S "$root/examples/cpp/coverage_example" -B "$work/example" "${gen[@]}" \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$("$work/example/coverage_example")
echo "$out"
grep -q "mean .* dBm" <<< "$out"
passed=1
if compgen -G "$work/prefix/lib*/cmake/uavrelay/uavrelayRlTargets.cmake" > /dev/null; then
  cmake -S "$root/examples/cpp/train_example" -B "$work/train" "${gen[@]}" \
    -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure_rl.log" \
    || { cat "$work/configure_rl.log"; exit 1; }
  cmake --build "$work/train" > "$work/build_rl.log" || { cat "$work/build_rl.log"; exit 1; }
  out=$("$work/train/train_example" "$work/run" 2> "$work/train.log") \
    || { cat "$work/train.log"; exit 1; }
  echo "$out"
  grep -q "trained 4 episodes" <<< "$out"
  test -f "$work/run/checkpoint.bin"
  passed=2
fi
echo "package test: $passed passed, 0 failed"
