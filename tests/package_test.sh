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
# The view folder and its camera from the installed headers alone (smoothbeta::vision): a
# folder written and read back by a downstream program. nlohmann-json, which reads views.json
# inside the library, is not asked of downstream projects.
if grep -qs nlohmann "$work/prefix"/lib*/cmake/smoothbeta/*.cmake; then
  echo "package_test: the installed package refers to nlohmann-json"; exit 1
fi
mkdir -p "$work/dataset_src"
cat >"$work/dataset_src/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.16)
project(dataset_user LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(smoothbeta 0.1 REQUIRED)
add_executable(dataset_user main.cpp)
target_link_libraries(dataset_user PRIVATE smoothbeta::vision)
CMAKE
cat >"$work/dataset_src/main.cpp" <<'CPP'
#include <opencv2/imgcodecs.hpp>
#include <smoothbeta/vision/dataset.hpp>
int main(int, char** argv) {
  using namespace smoothbeta::vision;
  ViewSet set;
  set.dir = argv[1];
  set.object = "cup";
  ViewRecord v;
  v.image = "a.png";
  v.mask = "a_mask.png";
  v.graspable = true;
  ViewCamera camera = parse_view_camera(R"({"intrinsics": [2, 0, 1, 0, 2, 1, 0, 0, 1],
      "rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1], "position": [0, 0, 1], "object_body": 3})");
  v.camera = camera;
  set.views.push_back(v);
  cv::Mat mask = cv::Mat::zeros(4, 4, CV_8U);
  mask.at<unsigned char>(1, 2) = 255;
  cv::imwrite(set.dir + "/a.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(set.dir + "/a_mask.png", mask);
  write_view_set(set);
  const ViewSet back = read_view_set(set.dir);
  const ViewCamera& c = *back.views.at(0).camera;
  // pixel (1, 3) at depth 2: K^-1 (3, 1, 1) = (1, 0, 1), times 2, plus the position
  const Eigen::Vector3d p = c.pinhole->unproject(1, 3, 2);
  const bool ok = back.object == "cup" && *c.object_body == 3 && p == Eigen::Vector3d(2, 0, 3) &&
                  load_view(back, back.views[0]).mask.at<unsigned char>(1, 2) == 1;
  return ok ? 0 : 1;
}
CPP
"$cmake" -S "$work/dataset_src" -B "$work/dataset_build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" 2>&1 &&
  "$cmake" --build "$work/dataset_build" >"$work/build.log" 2>&1 ||
  { cat "$work/configure.log" "$work/build.log"; exit 1; }
mkdir -p "$work/folder"
"$work/dataset_build/dataset_user" "$work/folder" ||
  { echo "package_test: the installed view-folder part did not round-trip"; exit 1; }
# The Python package, when it was built: installed into the prefix's site-packages folder (the
# interpreter's own place relative to the prefix), it imports from there, from another working
# directory, with nothing of the build tree, and computes.
if [ -d "$build/python/smoothbeta" ]; then
  site=$(sed -n 's/^SMOOTHBETA_PYTHON_INSTALL_DIR:STRING=//p' "$build/CMakeCache.txt")
  python=$(sed -n 's/^SMOOTHBETA_PYTHON:FILEPATH=//p' "$build/CMakeCache.txt")
  [ -f "$work/prefix/$site/smoothbeta/__init__.py" ] ||
    { echo "package_test: the Python package is not in $work/prefix/$site"; exit 1; }
  (cd "$work" && PYTHONPATH="$work/prefix/$site" "$python" -c "
import smoothbeta, numpy
assert smoothbeta.__file__.startswith('$work/prefix/'), smoothbeta.__file__
m = smoothbeta.SmoothedBeta([[0.0], [1.0]], [1, 0], [0, 1], [1.0])
p = m.posterior(numpy.array([[0.0]]))
assert p.alpha[0] == 2 and abs(p.beta[0] - (1 + numpy.exp(-0.5))) < 1e-15
") || { echo "package_test: the installed Python package does not work"; exit 1; }
fi
# The simulated world is in the package when it was built; then the downstream project has it.
# The installed binary finds its installed scripts (share/smoothbeta/plots), with
# SMOOTHBETA_PLOT_DIR unset and from another working directory, and still does when the whole
# prefix is moved: nothing of the checkout or the build tree is needed.
if [ -e "$build/bin/smoothbeta" ]; then
  for program in smoothbeta smoothbeta-image smoothbeta-full; do
    [ -x "$work/prefix/bin/$program" ] || { echo "package_test: bin/$program not installed"; exit 1; }
  done
  # What each program loads at start-up (cli_heavy.hpp): smoothbeta neither OpenCV nor the
  # simulator, smoothbeta-image OpenCV's core and filters but not its image codecs.
  needed() { readelf -d "$work/prefix/bin/$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
  if needed smoothbeta | grep -E 'opencv|mujoco|OSMesa'; then
    echo "package_test: smoothbeta loads the libraries above"; exit 1
  fi
  if needed smoothbeta-image | grep -E 'imgcodecs|mujoco|OSMesa|gdal'; then
    echo "package_test: smoothbeta-image loads the libraries above"; exit 1
  fi
  needed smoothbeta-image | grep -q opencv_imgproc ||
    { echo "package_test: smoothbeta-image does not link OpenCV's filters"; exit 1; }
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
