#!/usr/bin/env bash
# Installs the built smoothbeta into a temporary prefix and builds and runs a downstream project
# that finds it with find_package(smoothbeta), as a user's project would. With the command-line
# tool built, also checks that the installed smoothbeta draws an experiment's figures with the
# plotting scripts installed beside it, also once the prefix is moved elsewhere.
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
# The installed binary finds its installed scripts (share/smoothbeta/plots), with
# SMOOTHBETA_PLOT_DIR unset and from another working directory, and still does when the whole
# prefix is moved: nothing of the checkout or the build tree is needed.
if [ -e "$build/bin/smoothbeta" ]; then
  [ -x "$work/prefix/bin/smoothbeta" ] || { echo "package_test: bin/smoothbeta not installed"; exit 1; }
  [ -f "$work/prefix/share/smoothbeta/plots/sine.py" ] ||
    { echo "package_test: the plotting scripts are not installed in share/smoothbeta/plots"; exit 1; }
  draws() {  # draws PREFIX OUT: a short sine experiment with figures
    (cd "$work" && env -u SMOOTHBETA_PLOT_DIR "$1/bin/smoothbeta" experiment sine --runs 1 \
      --queries 3 --out "$2" >"$work/sine.log" 2>&1) ||
      { echo "package_test: the installed smoothbeta could not draw:"; cat "$work/sine.log"; exit 1; }
    [ "$(head -c 4 "$2/fig6.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] ||
      { echo "package_test: $2/fig6.png is not a PNG"; exit 1; }
  }
  draws "$work/prefix" "$work/sine"
  mv "$work/prefix" "$work/moved"
  draws "$work/moved" "$work/sine_moved"
  mv "$work/moved" "$work/prefix"
  # And without its scripts it says where it looked.
  mv "$work/prefix/share/smoothbeta/plots" "$work/hidden"
  if env -u SMOOTHBETA_PLOT_DIR "$work/prefix/bin/smoothbeta" experiment sine --runs 1 --queries 3 \
    --out "$work/sine_none" 2>"$work/none.log"; then
    echo "package_test: drew figures without the plotting scripts"; exit 1
  fi
  grep -q "$work/prefix/share/smoothbeta/plots/sine.py" "$work/none.log" ||
    { echo "package_test: unclear error without the scripts: $(cat "$work/none.log")"; exit 1; }
  mv "$work/hidden" "$work/prefix/share/smoothbeta/plots"
  echo "package_test: the installed smoothbeta draws with its installed plotting scripts"
fi
if grep -rqs "smoothbeta::sim" "$work/prefix"/lib*/cmake/smoothbeta/; then
  [ -x "$work/build/downstream_sim" ] || { echo "package_test: smoothbeta::sim installed but not found"; exit 1; }
  "$work/build/downstream_sim" >/dev/null
  echo "package_test: installed, found, built and ran the downstream project, with the simulated world"
else
  echo "package_test: installed, found, built and ran the downstream project"
fi
