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
echo "package_test: installed, found, built and ran the downstream project"
