#!/usr/bin/env bash
# Regenerates every file of docs/results/ with the commands docs/RESULTS.md states, in a work
# folder, and copies what docs/results/ keeps. Finished runs in the work folder are not run again
# (table2_seeds.sh and table3_seeds.sh skip them), so an interrupted regeneration resumes.
#   usage: experiments/regenerate_results.sh [path to smoothbeta] [work dir]
#          (defaults: build/bin/smoothbeta, out/regenerate)
# Measured for issue 10 on 2 cores with the objects' ground truths already cached in
# ~/.cache/smoothbeta: 53 min for Table 2's 30 runs, about 16 min for Table 3 and Fig. 10 (run
# beside it), a few minutes for the rest. On a fresh machine the first run also computes the
# ground truths: the second regeneration took about 75 min in all, with Table 3 and Fig. 10
# in a second shell and half of the Table 2 runs in a third, beside builds.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
WORK=${2:-out/regenerate}
DOCS=docs/results
PY=/usr/bin/python3
mkdir -p "$WORK"
say() { echo "regenerate_results: $*" >&2; }
copy() {  # copy FROM TO: fails loudly if the experiment did not write FROM
  mkdir -p "$(dirname "$2")"
  cp "$1" "$2"
}

# Sec. 6.1: the one-dimensional example.
say "sine"
"$BIN" experiment sine --out "$WORK/sine" >/dev/null
"$BIN" experiment sine --relearn 10 --out "$WORK/sine-relearn" >/dev/null
for f in fig1.png fig2.png fig5.png fig6.png summary.csv; do copy "$WORK/sine/$f" "$DOCS/sine/$f"; done
for f in fig5.png fig6.png summary.csv; do copy "$WORK/sine-relearn/$f" "$DOCS/sine-relearn/$f"; done

# Sec. 6.2: controller parameters.
say "controller"
"$BIN" experiment controller --out "$WORK/controller" >/dev/null
"$BIN" experiment controller --relearn 0 --out "$WORK/controller-fixed" >/dev/null
for f in fig7.csv fig7.png summary.csv; do copy "$WORK/controller/$f" "$DOCS/controller/$f"; done

# Sec. 6.3.1: Table 2 over 5 seeds, and the Fig. 8 panels shown in docs/RESULTS.md.
say "Table 2"
experiments/table2_seeds.sh "$BIN" 5 "$WORK/table2_seeds"
for f in runs.csv summary.csv difficulty.csv table2.md; do
  copy "$WORK/table2_seeds/$f" "$DOCS/grasp-active/$f"
done
"$PY" experiments/near_misses.py "$WORK/table2_seeds" martini_glass mug thick_pencil stapler \
  >"$DOCS/grasp-active/near_misses.csv"
# Fig. 8-style panels of seed 1: per object, a graspable view where EI's best point is a true
# grasp point ("ei_right"), one where it is not ("ei_wrong"), and a view without a grasp point
# ("hidden"), each the first such view (views.csv); the names say which view it was.
panels() {  # panels OBJECT
  local run=$WORK/table2_seeds/$1/seed1
  [ -s "$run/table2.csv" ] || return 0  # no run: its views hold no grasp point (table2.md)
  [ -s "$run/panels/view0.png" ] || "$PY" experiments/plots/grasp_active.py "$run" >/dev/null
  rm -f "$DOCS/grasp-active/$1"_*.png
  "$PY" - "$run/views.csv" <<'PYEOF' | while read -r kind view; do
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["criterion"] == "ei"]
for kind, test in (("ei_right", lambda r: r["graspable"] == "1" and r["strict_correct"] == "1"),
                   ("ei_wrong", lambda r: r["graspable"] == "1" and r["strict_correct"] == "0"),
                   ("hidden", lambda r: r["graspable"] == "0")):
    found = [r["view"] for r in rows if test(r)]
    if found:
        print(kind, found[0])
PYEOF
    copy "$run/panels/view$view.png" "$DOCS/grasp-active/$1_$kind""_view$view.png"
  done
}
for object in martini_glass mug thick_pencil stapler cereal_bowl plain_bowl; do panels "$object"; done

# Sec. 6.3.2: active learning on one object (Fig. 10).
say "Fig. 10"
# (a run from before the map error by region is run again)
head -n 1 "$WORK/box/map_error.csv" 2>/dev/null | grep -q object_error_true ||
  "$BIN" experiment grasp-single --object box --out "$WORK/box" >/dev/null
for f in accumulated_mean.csv map_error.csv fig10.png; do copy "$WORK/box/$f" "$DOCS/grasp-single/$f"; done
"$PY" experiments/fig10_baselines.py "$WORK/box" >&2  # the maps that learn nothing (RESULTS.md)

# Sec. 6.3.2: novel objects (Table 3) over 3 seeds.
say "Table 3"
experiments/table3_seeds.sh "$BIN" 3 "$WORK/transfer_seeds"
copy "$WORK/transfer_seeds/table3.md" "$DOCS/grasp-transfer/table3.md"
"$PY" experiments/table3_baselines.py "$WORK/transfer_seeds" >"$DOCS/grasp-transfer/baselines.csv"
for s in 1 2 3; do
  copy "$WORK/transfer_seeds/seed$s/table3.csv" "$DOCS/grasp-transfer/table3_seed$s.csv"
  copy "$WORK/transfer_seeds/seed$s/starts.csv" "$DOCS/grasp-transfer/starts_seed$s.csv"
done
for f in features.csv:features_seed1.csv fig9.png:fig9.png fig12.png:fig12.png; do
  copy "$WORK/transfer_seeds/seed1/${f%%:*}" "$DOCS/grasp-transfer/${f##*:}"
done

# Issue 15: Table 2 (martini glass) and Table 3 with a learned and an adaptive prior, beside the
# fixed prior's rows copied above; calibration on scikit-learn's data sets.
say "priors"
experiments/prior_seeds.sh "$BIN" 5 3 "$WORK/prior_seeds" "$DOCS/priors" >/dev/null
BUILD=$(dirname "$(dirname "$BIN")")
"$PY" experiments/calibration.py --out "$DOCS" --build "$BUILD" >/dev/null
"$PY" experiments/calibration_loo_gap.py --build "$BUILD" >"$DOCS/calibration_loo_gap.csv"
"$PY" experiments/adaptive_strength_floor.py --build "$BUILD" >"$DOCS/adaptive_strength_floor.csv"

# The demo: its Fig. 8 panel and its model applied to a view the experiment never saw.
say "demo"
scripts/demo.sh "$BIN" >"$WORK/demo.log"
copy out/demo/panels/view0.png "$DOCS/demo_martini_view0.png"
copy out/demo_new_view/map/grasp_map.png "$DOCS/demo_new_view_martini.png"
# Real photographs: the Cornell benchmark's batch protocol on the development images, with the
# paper's features and with the rgbd set (CORNELL: the folder; default ../shared/data/cornell).
say "cornell"
CORNELL=${CORNELL:-../shared/data/cornell}
for set in paper rgbd; do
  "$BIN" experiment cornell --data "$CORNELL" --feature-set "$set" --out "$WORK/cornell/$set" \
    >/dev/null
  for f in summary.csv hits.csv ranking.csv precisions.csv settings.csv panels.png; do
    copy "$WORK/cornell/$set/$f" "$DOCS/cornell/$set/$f"
  done
done
# The adaptive prior (paper features), without the learners, which do not depend on the prior.
"$BIN" experiment cornell --data "$CORNELL" --prior adaptive --no-learners --no-plots \
  --out "$WORK/cornell/adaptive" >/dev/null
for f in summary.csv hits.csv ranking.csv precisions.csv settings.csv; do
  copy "$WORK/cornell/adaptive/$f" "$DOCS/cornell/adaptive/$f"
done
$PY experiments/cornell_table.py "$DOCS/cornell/paper" "$DOCS/cornell/rgbd" "$DOCS/cornell/adaptive" \
  >"$DOCS/cornell/table.md"
"$BIN" experiment cornell --data "$CORNELL" --no-learners --epochs 8 --no-plots \
  --out "$WORK/cornell/active" >/dev/null
for f in active_summary.csv active_learning.csv active_hits.csv; do
  copy "$WORK/cornell/active/$f" "$DOCS/cornell/active/$f"
done
$PY experiments/cornell_table.py --active "$DOCS/cornell/active" >"$DOCS/cornell/active.md"
# The best-point rules in the simulated world: Table 2's runs (above) wrote rules.csv.
$PY experiments/rules_table.py table2 "$WORK/table2_seeds" >"$DOCS/rules_table2.md"
$PY experiments/rules_table.py table3 "$WORK/transfer_seeds" >"$DOCS/rules_table3.md"

# The adaptive prior far from every trial, and the leave-one-out loss at 1 % successes: Table 3
# beside the committed rows and the adaptive prior's run of prior_seeds.sh (above).
say "adaptive prior far from the trials; losses"
"$PY" experiments/cornell_far_from_trials.py --data "$CORNELL" --build "$BUILD" \
  >"$DOCS/cornell/far_from_trials.csv"
PRIOR=adaptive MIN_STRENGTH=0.001 experiments/table3_seeds.sh "$BIN" 3 "$WORK/floor/adaptive_0.001"
LOSS=pseudo-likelihood experiments/table3_seeds.sh "$BIN" 3 "$WORK/loss_study/pseudo_likelihood"
BALANCE=1 experiments/table3_seeds.sh "$BIN" 3 "$WORK/loss_study/balanced"
LOSS=pseudo-likelihood BALANCE=1 experiments/table3_seeds.sh "$BIN" 3 "$WORK/loss_study/balanced_pl"
"$PY" experiments/table3_compare.py "fixed prior, least squares (the paper's)=committed" \
  "fixed prior, pseudo-likelihood=$WORK/loss_study/pseudo_likelihood" \
  "fixed prior, class-balanced least squares=$WORK/loss_study/balanced" \
  "fixed prior, class-balanced pseudo-likelihood=$WORK/loss_study/balanced_pl" \
  "adaptive prior, strength >= 0.001=$WORK/floor/adaptive_0.001" \
  "adaptive prior, strength >= 1 (default)=$WORK/prior_seeds/transfer_adaptive" \
  >"$DOCS/grasp-transfer/configurations.md"

# The simulated world's ceiling study: learners given all the ground truth of other views.
say "ceiling"
# Seeds 1-3, beside Table 2's own runs of those seeds (above): 4-8 min per object and seed, 5-8
# per Table 3 seed, with the ground truths cached (AMD EPYC, 2 cores, beside other runs).
experiments/grasp_ceiling.sh "$BIN" 3 "$WORK/grasp_ceiling"
mkdir -p "$DOCS/grasp-ceiling"
"$PY" experiments/ceiling_table.py "$WORK/grasp_ceiling" --table2 "$WORK/table2_seeds/runs.csv" \
  >"$DOCS/grasp-ceiling/ceiling.md"

say "done; compare with: git status docs/results"
