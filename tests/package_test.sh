#!/usr/bin/env bash
# Installs the built smoothbeta into a temporary prefix and builds and runs a downstream project
# that finds it with find_package(smoothbeta), as a user's project would.
#   usage: package_test.sh <build dir> <downstream source dir> <cmake>
set -euo pipefail
build=$1 source=$2 cmake=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cmake" --install "$build" --prefix "$work/prefix" >/dev/null
"$cmake" -S "$source" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/build" -j 2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/downstream" >/dev/null
# The simulated world is in the package when it was built; then the downstream project has it.
if grep -rqs "smoothbeta::sim" "$work/prefix"/lib*/cmake/smoothbeta/; then
  [ -x "$work/build/downstream_sim" ] || { echo "package_test: smoothbeta::sim installed but not found"; exit 1; }
  "$work/build/downstream_sim" >/dev/null
  echo "package_test: installed, found, built and ran the downstream project, with the simulated world"
else
  echo "package_test: installed, found, built and ran the downstream project"
fi
