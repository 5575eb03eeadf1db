#!/usr/bin/env bash
# The demo of `make demo`: first the built-in toy grasping example (fit, what was learned, a
# prediction grid; files in demo/ beside the binary's folder, build/demo for
# build/bin/smoothbeta), then the main job: active learning of grasping points on 12 simulated
# views of a martini glass (paper Sec. 6.3.1; a smaller set than Table 2's 21, so that the demo
# keeps within 3 minutes), its Table 2 with the baselines and its panels in out/demo/ of the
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
VIEWS=$ROOT/out/demo_views
say "The main job: active learning of grasping points on a martini glass (paper Sec. 6.3.1)."
echo "   A smaller set than Table 2's, to keep the demo short: 12 simulated views (the glass"
echo "   upright or on its side, seen from drawn cameras on drawn tables; 3 of them show it without"
echo "   a grasp point), a ground truth of 4 simulated grasps per approach line (docs/RESULTS.md"
echo "   uses 21 views, 8 grasps, 24 epochs and 5 seeds). The ground truths take about a minute the"
echo "   first time and are cached afterwards."
rm -rf "$VIEWS"
show "$BIN" render --object martini_glass --views 12 --hidden 3 --trials 4 --out "$VIEWS"
echo
echo "   5 bootstrap trials, then 12 epochs of one grasp per view chosen by EI, variance or random"
echo "   around the centre, each decided by the simulated hand. Beside them, rules that learn"
echo "   nothing and the upper bound (the true map's best point). 'strict': the best point is on"
echo "   the glass and its true success probability is at least 0.5."
show "$BIN" experiment grasp-active --views "$VIEWS" --epochs 12 --out "$MAIN"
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
show "$BIN" predict --model "$MAIN/model.sbm" --image "$NEW/$(view image)" \
  --depth "$NEW/$(view depth)" --stride 2 --out "$NEW/map" | tee "$NEW/predict.out"
tail -1 "$NEW/predict.out" >"$NEW/best.json"  # the JSON line, after the command shown
/usr/bin/python3 - "$NEW/best.json" "$NEW/$(view probability)" <<'PYEOF'
import json, sys
import numpy as np
best = json.load(open(sys.argv[1]))
truth = np.load(sys.argv[2])
p = truth[best["row"], best["col"]]
print("The best pixel (%d, %d), by the rule %s: predicted mean %.3f, the simulated hand's true "
      "success probability there %.3f: %s." % (
          best["row"], best["col"], best["rule"], best["mean"], p,
          "a true grasp point" if p >= 0.5 else "NOT a grasp point (below 0.5)"))
PYEOF
echo "Picture (the view, the mean map, points above 0.5, the best point): $NEW/map/grasp_map.png"
