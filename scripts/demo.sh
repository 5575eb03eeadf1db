#!/usr/bin/env bash
# The demo of `make demo`: fits the built-in toy grasping example, shows what was learned and
# predicts on a small grid.   usage: scripts/demo.sh <path to smoothbeta>
# Files go to demo/ beside the binary's folder (build/demo for build/bin/smoothbeta).
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: $0 <path to smoothbeta>" >&2
  exit 2
fi
BIN=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$(cd "$(dirname "$BIN")/.." && pwd)/demo
TRAIN=$ROOT/examples/grasp_toy.csv
QUERY=$ROOT/examples/grasp_toy_query.csv
mkdir -p "$OUT"

say() { printf '\n== %s\n' "$*"; }
# Shows a command, then runs it.
show() {
  printf '$ smoothbeta'
  printf ' %s' "${@:2}"
  printf '\n'
  "$@"
}

echo "smoothbeta demo: the success probability of a grasp, learned from a few toy trials"
echo "($(($(wc -l <"$TRAIN") - 1)) trials in examples/grasp_toy.csv: features width, height and"
echo " noise; the outcome depends on width and height only, see examples/make_grasp_toy.py)"

say "Learn the kernel precisions by leave-one-out (paper Sec. 3.3)."
echo "   The irrelevant 'noise' feature should come out switched off (precision 0)."
show "$BIN" fit --data "$TRAIN" --model "$OUT/grasp_toy.sbm"

say "What the model file holds."
show "$BIN" info --model "$OUT/grasp_toy.sbm"

say "Posterior of the success probability on a small grid (noise = 0.5)."
show "$BIN" predict --model "$OUT/grasp_toy.sbm" --data "$QUERY" --out "$OUT/grasp_toy_pred.csv"
echo
# Query and prediction rows line up, so the two files are pasted side by side.
paste -d, "$QUERY" "$OUT/grasp_toy_pred.csv" | awk -F, '
  NR == 1 { printf "%7s %7s   %6s  %-17s  %s\n", "width", "height", "mean", "95% interval", "alpha, beta"; next }
  { printf "%7.1f %7.1f   %6.3f  [%5.3f, %5.3f]  %.2f, %.2f\n", $1, $2, $6, $8, $9, $4, $5 }'
echo
echo "Grasps succeed most often at widths around 5 cm once the grasp point is high enough."
echo "Files are in $OUT."
