#!/usr/bin/env bash
# The demo of `make demo`: first the built-in toy grasping example (fit, what was learned, a
# prediction grid; files in demo/ beside the binary's folder, build/demo for
# build/bin/smoothbeta), then the main job: active learning of grasping points on 21 simulated
# views of a martini glass (paper Sec. 6.3.1), its Table 2 and its panels in out/demo/ of the
# source tree.   usage: scripts/demo.sh <path to smoothbeta>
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

if ! "$BIN" --help | grep -q "^  render "; then
  echo
  echo "This build has no simulated world (MuJoCo and OSMesa were not found), so the main job,"
  echo "grasp-active on the simulated martini glass, is skipped; scripts/install-deps.sh installs them."
  exit 0
fi
MAIN=$ROOT/out/demo
say "The main job: active learning of grasping points on a martini glass (paper Sec. 6.3.1)."
echo "   21 simulated views (3 of them with no grasp point in the frame), 5 bootstrap trials, then 24"
echo "   epochs of one grasp per view chosen by EI, variance or random around the centre, each"
echo "   decided by the simulated hand. The ground truth (simulated grasps on a grid around the"
echo "   glass) takes about half a minute the first time and is cached afterwards."
show "$BIN" experiment grasp-active --object martini_glass --out "$MAIN"
echo
echo "Paper, Table 2 (Stanford martini glass): EI 16/18 and 2/3, variance 12/18 and 2/3,"
echo "random 1/18 and 3/3. Panels per view (image, true grasp points, each criterion's map with"
echo "its points above 0.5 and its best point): $MAIN/panels/view<i>.png"

NEW=$ROOT/out/demo_new_view
say "The learned model on a view the experiment never saw."
echo "   The experiment saved each criterion's final model with its features' standardisation"
echo "   ($MAIN/model.sbm is EI's). A new camera (render --seed 99), then predict --image."
rm -rf "$NEW"
show "$BIN" render --object martini_glass --views 1 --hidden 0 --seed 99 --out "$NEW"
view() { /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["views"][0][sys.argv[2]])' "$NEW/views.json" "$1"; }
show "$BIN" predict --model "$MAIN/model.sbm" --image "$NEW/$(view image)" --stride 2 --out "$NEW/map" \
  | tee "$NEW/predict.out"
tail -1 "$NEW/predict.out" >"$NEW/best.json"  # the JSON line, after the command shown
/usr/bin/python3 - "$NEW/best.json" "$NEW/$(view probability)" <<'PYEOF'
import json, sys
import numpy as np
best = json.load(open(sys.argv[1]))
truth = np.load(sys.argv[2])
print("The best pixel (%d, %d): predicted mean %.3f, the simulated hand's true success "
      "probability there %.3f." % (best["row"], best["col"], best["mean"], truth[best["row"], best["col"]]))
PYEOF
echo "Picture (the view, the mean map, points above 0.5, the best point): $NEW/map/grasp_map.png"
