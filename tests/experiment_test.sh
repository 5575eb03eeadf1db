#!/usr/bin/env bash
# Short runs of `smoothbeta experiment`: the files, their columns and rows, the figures, that the
# same seed gives the same bytes whatever the number of threads, and clear errors. The numbers
# themselves are what docs/RESULTS.md reports from the full runs.
#   usage: experiment_test.sh <path to smoothbeta>
set -u

if [ $# -ne 1 ]; then
  echo "usage: $0 <smoothbeta>" >&2
  exit 2
fi
BIN=$1
PY=/usr/bin/python3
if ! "$PY" -c 'import matplotlib' 2>/dev/null; then
  echo "experiment_test: $PY cannot import matplotlib; run scripts/install-deps.sh" >&2
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-experiment.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# shape FILE HEADER ROWS: the header line is HEADER and there are ROWS rows below it.
shape() {
  [ "$(head -n 1 "$1")" = "$2" ] || fail "$1: header '$(head -n 1 "$1")', expected '$2'"
  [ "$(($(wc -l <"$1") - 1))" -eq "$3" ] || fail "$1: $(($(wc -l <"$1") - 1)) rows, expected $3"
}

# --- sine: 2 runs of 12 queries, 5 criteria ------------------------------------------------------
expect_ok "sine" experiment sine --runs 2 --queries 12 --seed 3 --out "$WORK/sine"
grep -q "sine: variance: 2 runs of 12 queries" "$ERR" || fail "sine progress: $(cat "$ERR")"
S=$WORK/sine
shape "$S/fig1_observations.csv" "x,outcome" 60
shape "$S/fig1_posterior.csv" "x,p_true,mean,mode,lower,upper" 201
shape "$S/fig1_density.csv" "x,p,density" $((201 * 101))
shape "$S/fig2_criteria.csv" "alpha,beta,variance,entropy,ei,ei-extreme" $((59 * 59))
shape "$S/fig5_density.csv" "criterion,x,p,density" $((4 * 201 * 101))
shape "$S/fig5_queries.csv" "criterion,order,x,outcome" $((4 * 12))
shape "$S/fig6_runs.csv" "criterion,run,queries,sse_mean,sse_mode,precision" $((5 * 2 * 12))
shape "$S/fig6_error.csv" "criterion,queries,sse_mean,sse_mean_sd,sse_mode,sse_mode_sd" $((5 * 12))
shape "$S/summary.csv" "criterion,sse_mean_at_1,sse_mean_at_5,sse_mean_at_10,sse_mean_final,sse_mode_final,peak_query_fraction,peak_query_fraction_at_figure,peak_sse_at_figure,off_peak_sse_at_figure" 5
for png in fig1 fig2 fig5 fig6; do
  [ "$(head -c 4 "$S/$png.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "sine: $png.png is not a PNG"
done
# Relearning the precision every 4 queries, and the same seed on one thread: the same bytes.
OMP_NUM_THREADS=1 expect_ok "sine, 1 thread" experiment sine --runs 2 --queries 12 --seed 3 --out "$WORK/sine1" --no-plots
for f in "$S"/*.csv; do
  cmp -s "$f" "$WORK/sine1/$(basename "$f")" || fail "sine: $(basename "$f") differs on 1 thread"
done
[ ! -e "$WORK/sine1/fig1.png" ] || fail "--no-plots drew figures"
expect_ok "sine --relearn" experiment sine --runs 1 --queries 12 --relearn 4 --out "$WORK/relearn" --no-plots
grep -q "^relearn_every,4$" "$WORK/relearn/settings.csv" || fail "sine --relearn: settings say $(cat "$WORK/relearn/settings.csv")"
cmp -s "$S/fig6_runs.csv" "$WORK/relearn/fig6_runs.csv" && fail "sine --relearn changed nothing"
expect_ok "sine, other seed" experiment sine --runs 2 --queries 12 --seed 4 --out "$WORK/sine4" --no-plots
cmp -s "$S/fig6_runs.csv" "$WORK/sine4/fig6_runs.csv" && fail "sine: another seed gave the same runs"

# --- controller: 2 runs of 2 epochs of 10, 3 criteria ------------------------------------------
expect_ok "controller" experiment controller --runs 2 --queries 20 --seed 5 --out "$WORK/ctl"
grep -q "controller: ei: 2 runs of 2 epochs" "$ERR" || fail "controller progress: $(cat "$ERR")"
C=$WORK/ctl
shape "$C/fig7_runs.csv" "criterion,run,epoch,trials,successes,expected_successes,mse,w_x1,w_x2,w_x3,w_rho" $((3 * 2 * 3))
shape "$C/fig7.csv" "criterion,epoch,trials,successes,successes_sd,expected_successes,expected_successes_sd,mse,mse_sd" $((3 * 3))
shape "$C/summary.csv" "criterion,successes_first,successes_final,expected_final,mse_first,mse_final,mse_mean_over_epochs,runs_with_x3_off_final" 3
[ "$(head -c 4 "$C/fig7.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "controller: fig7.png is not a PNG"
"$PY" - "$C/fig7_runs.csv" <<'PYEOF' || fail "controller: epochs do not add 10 trials each, or counts out of range"
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    assert int(r["trials"]) == 10 + 10 * int(r["epoch"]), r
    assert 0 <= float(r["successes"]) <= 100 and 0 <= float(r["mse"]) <= 1, r
PYEOF
OMP_NUM_THREADS=1 expect_ok "controller, 1 thread" experiment controller --runs 2 --queries 20 --seed 5 --out "$WORK/ctl1" --no-plots
for f in "$C"/*.csv; do
  cmp -s "$f" "$WORK/ctl1/$(basename "$f")" || fail "controller: $(basename "$f") differs on 1 thread"
done

# --- grasp-active on a synthetic view set with labels: 2 epochs --------------------------------
"$PY" "$(dirname "$0")/data/make_views.py" "$WORK/views" || fail "make_views.py failed"
expect_ok "grasp-active" experiment grasp-active --views "$WORK/views" --epochs 2 --seed 2 --out "$WORK/ga"
G=$WORK/ga
grep -q "^criterion  *strict  *graspable  *non-graspable  *true p$" "$OUT" || fail "grasp-active prints no Table 2: $(cat "$OUT")"
grep -q "^baseline:upper_bound  *18/18  *18/18  *3/3  *0.90$" "$OUT" || fail "grasp-active prints no upper bound: $(cat "$OUT")"
shape "$G/trials.csv" "criterion,epoch,view,row,col,outcome,score" $((3 * (5 + 21 * 2)))
# The 3 criteria, then the 2 baselines that need no segmentation (make_views.py writes none).
shape "$G/views.csv" "criterion,view,graspable,best_row,best_col,best_mean,above_half,correct,on_object,true_probability,strict_correct" $((5 * 21))
shape "$G/table2.csv" "criterion,graspable_correct,graspable_total,non_graspable_correct,non_graspable_total,graspable_on_object,strict_correct,true_at_best_mean,expected_strict_fraction" 5
grep -q "^ei,[0-9]*,18,[0-9]*,3,0,[0-9]*,[0-9.e-]*,nan$" "$G/table2.csv" || fail "grasp-active table2: $(cat "$G/table2.csv")"
grep -q "^baseline:image_centre,0,18,0,3,0,0,0,nan$" "$G/table2.csv" || fail "grasp-active table2 baseline: $(cat "$G/table2.csv")"
shape "$G/difficulty.csv" "view,graspable,grid_graspable,object_pixels,grasp_pixels,fraction,max_true" 22
[ "$(ls "$G/maps" | wc -l)" -eq $((3 * 21)) ] || fail "grasp-active: $(ls "$G/maps" | wc -l) maps, expected 63"
[ "$(ls "$G/panels" | wc -l)" -eq 21 ] || fail "grasp-active: $(ls "$G/panels" | wc -l) panels, expected 21"
# The saved model carries the standardisation: `predict --image` on a view, at the experiment's
# stride (2), gives the experiment's own map of that view (computed there from its pool cache).
for c in ei variance random; do [ -s "$G/models/$c.sbm" ] || fail "grasp-active: no models/$c.sbm"; done
cmp -s "$G/model.sbm" "$G/models/ei.sbm" || fail "grasp-active: model.sbm is not the first criterion's"
expect_ok "info of the grasp-active model" info --model "$G/model.sbm"
grep -q '"standardization": *{' "$OUT" || fail "grasp-active: model.sbm carries no standardisation: $(head -c 300 "$OUT")"
expect_ok "predict --image with the grasp-active model" predict --model "$G/model.sbm" \
  --image "$WORK/views/view3.png" --stride 2 --out "$WORK/ga_predict"
"$PY" - "$WORK/ga_predict/posterior.npy" "$G/maps/ei_view3.npy" <<'PYEOF' || fail "grasp-active: predict --image with model.sbm differs from the experiment's map"
import sys
import numpy as np
ours, theirs = np.load(sys.argv[1])[:, :, 2], np.load(sys.argv[2])
assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
assert np.abs(ours - theirs).max() < 1e-6, np.abs(ours - theirs).max()
PYEOF
# --- the grasping experiments with a learned or adaptive prior (issue 15, item 5) --------------------
# Every learning learns the prior too; what each chose is in prior.csv, and the saved model holds
# it: predict --image with it gives the experiment's own map again.
expect_ok "grasp-active --prior adaptive" experiment grasp-active --views "$WORK/views" --epochs 2 \
  --seed 2 --criteria ei --prior adaptive --no-plots --out "$WORK/ga_adaptive"
grep -q "^prior,adaptive$" "$WORK/ga_adaptive/settings.csv" || fail "grasp-active --prior adaptive: settings say $(cat "$WORK/ga_adaptive/settings.csv")"
shape "$WORK/ga_adaptive/prior.csv" "criterion,epoch,alpha0,beta0,count_weight,strength,regression_features,penalty" 1
grep -q "^ei,2,nan,nan,1,[0-9.e+-]*,[0-9]*,[0-9.e+-]*$" "$WORK/ga_adaptive/prior.csv" || fail "grasp-active prior.csv: $(cat "$WORK/ga_adaptive/prior.csv")"
expect_ok "info of the adaptive grasp-active model" info --model "$WORK/ga_adaptive/model.sbm"
grep -q '"prior_mode": *"adaptive"' "$OUT" || fail "grasp-active --prior adaptive: model.sbm says $(grep prior "$OUT")"
expect_ok "predict --image with the adaptive model" predict --model "$WORK/ga_adaptive/model.sbm" \
  --image "$WORK/views/view3.png" --stride 2 --out "$WORK/ga_adaptive_predict"
"$PY" - "$WORK/ga_adaptive_predict/posterior.npy" "$WORK/ga_adaptive/maps/ei_view3.npy" "$WORK/ga/maps/ei_view3.npy" <<'PYEOF' || fail "grasp-active --prior adaptive: predict --image differs from the experiment's map, or the map is the fixed prior's"
import sys
import numpy as np
ours, theirs, fixed = np.load(sys.argv[1])[:, :, 2], np.load(sys.argv[2]), np.load(sys.argv[3])
assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
assert np.abs(ours - theirs).max() < 1e-6, np.abs(ours - theirs).max()
assert np.abs(theirs - fixed).max() > 1e-3, "the adaptive prior changed nothing"
PYEOF
expect_error "grasp-active --prior with --relearn 0" "$WORK/none" "--relearn 0 never learns" \
  experiment grasp-active --views "$WORK/views" --epochs 1 --relearn 0 --prior learned --out "$WORK/none"
expect_error "grasp-active, an unknown --prior" "$WORK/none" "--prior: prior 'beta'" \
  experiment grasp-active --views "$WORK/views" --epochs 1 --prior beta --out "$WORK/none"
expect_error "sine with --prior" "$WORK/none" "--prior applies to the grasping" \
  experiment sine --runs 1 --queries 5 --prior learned --out "$WORK/none"

# --- grasp-single and grasp-transfer on synthetic view sets ----------------------------------------
"$PY" "$(dirname "$0")/data/make_views.py" "$WORK/views1" 1 || fail "make_views.py 1 failed"
expect_ok "grasp-single" experiment grasp-single --views "$WORK/views" --trials 6 --runs 2 --out "$WORK/gs"
shape "$WORK/gs/accumulated.csv" "criterion,run,trial,view,row,col,outcome,successes" $((2 * 2 * 6))
shape "$WORK/gs/accumulated_mean.csv" "criterion,trial,successes,successes_sd" $((2 * 6))
shape "$WORK/gs/map_error.csv" "criterion,run,high_error,low_error,object_error_true,table_error_true,object_error_reference,table_error_reference,active" $((2 * 2))
grep -q "^relearn_every,5$" "$WORK/gs/settings.csv" || fail "grasp-single: settings say $(cat "$WORK/gs/settings.csv")"
# Without a segmentation the region columns cannot be filled.
grep -q "^ei,0,[0-9.e-]*,[0-9.e-]*,nan,nan,nan,nan,[0-9]*$" "$WORK/gs/map_error.csv" || fail "grasp-single map_error: $(cat "$WORK/gs/map_error.csv")"
expect_ok "grasp-single --relearn 0" experiment grasp-single --views "$WORK/views" --trials 6 --runs 1 \
  --relearn 0 --criteria ei --no-plots --out "$WORK/gs0"
grep -q "^ei,0,[0-9.e-]*,[0-9.e-]*,nan,nan,nan,nan,151$" "$WORK/gs0/map_error.csv" || fail "grasp-single --relearn 0 relearned: $(cat "$WORK/gs0/map_error.csv")"
expect_error "grasp-single --epochs" "$WORK/none" "--epochs" \
  experiment grasp-single --views "$WORK/views" --epochs 2 --out "$WORK/none"
for f in reference ei random; do [ -s "$WORK/gs/maps/$f.npy" ] || fail "grasp-single: no maps/$f.npy"; done
[ -s "$WORK/gs/model.sbm" ] && [ -s "$WORK/gs/models/random.sbm" ] || fail "grasp-single: no model.sbm or models/random.sbm"
[ "$(head -c 4 "$WORK/gs/fig10.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "grasp-single: fig10.png is not a PNG"
expect_ok "grasp-transfer" experiment grasp-transfer --train "$WORK/views,$WORK/views1" \
  --test "$WORK/views1,$WORK/views" --trials 60 --out "$WORK/gt"
shape "$WORK/gt/trials.csv" "trial,object,view,row,col,outcome" 60
[ -s "$WORK/gt/model.sbm" ] || fail "grasp-transfer: no model.sbm"
"$PY" - "$WORK/gt/trials.csv" "$WORK/views/views.json" <<'PYEOF' || fail "grasp-transfer: the batch trials do not follow the schedule, or disagree with the labels"
import csv, json, os, sys
import numpy as np
rows = list(csv.DictReader(open(sys.argv[1])))
folder = os.path.dirname(sys.argv[2])
views = json.load(open(sys.argv[2]))["views"]
for r in rows:
    t = int(r["trial"])
    assert r["object"] == ("synthetic0", "synthetic1")[t % 2], r  # in turn over the objects
    assert int(r["view"]) == (t // 2) % 21, r                     # and over each one's views
    if t % 2 == 0:  # a pixel the labels make impossible (p = 0) must not have succeeded
        p = np.load(os.path.join(folder, views[int(r["view"])]["probability"]))
        assert p[int(r["row"]), int(r["col"])] > 0 or r["outcome"] == "0", r
PYEOF
shape "$WORK/gt/starts.csv" "start,loss,active,features" 5
shape "$WORK/gt/table3.csv" "object,view,point,row,col,predicted,expected,variance,successes,trials,true,view_max_true,object_max_true" 4
# make_views.py's handle is at 0.9 in every view but the hidden ones, and no view has a segmentation.
grep -q "^synthetic1,0,best,.*,0.8999999761581421,0.8999999761581421$" "$WORK/gt/table3.csv" || fail "grasp-transfer: view_max_true, object_max_true: $(cat "$WORK/gt/table3.csv")"
grep -q "^synthetic1,0,robust," "$WORK/gt/table3.csv" || fail "grasp-transfer: table3 lacks the robust point of synthetic1"
[ "$(head -c 4 "$WORK/gt/fig12.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "grasp-transfer: fig12.png is not a PNG"
[ "$(head -c 4 "$WORK/gt/fig9.png" | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "grasp-transfer: fig9.png is not a PNG"
expect_ok "grasp-transfer --prior learned" experiment grasp-transfer --train "$WORK/views,$WORK/views1" \
  --test "$WORK/views1,$WORK/views" --trials 60 --prior learned --no-plots --out "$WORK/gt_learned"
grep -q "^prior,learned$" "$WORK/gt_learned/settings.csv" || fail "grasp-transfer --prior learned: settings say $(cat "$WORK/gt_learned/settings.csv")"
shape "$WORK/gt_learned/prior.csv" "start,alpha0,beta0,count_weight,strength,regression_features,penalty" 5
# The saved model's prior is the best start's (the lowest loss of starts.csv).
expect_ok "info of the learned-prior transfer model" info --model "$WORK/gt_learned/model.sbm"
"$PY" - "$OUT" "$WORK/gt_learned/starts.csv" "$WORK/gt_learned/prior.csv" <<'PYEOF' || fail "grasp-transfer --prior learned: model.sbm's prior is not the best start's"
import csv, json, sys
info = json.load(open(sys.argv[1]))
starts = list(csv.DictReader(open(sys.argv[2])))
priors = list(csv.DictReader(open(sys.argv[3])))
best = min(range(len(starts)), key=lambda s: float(starts[s]["loss"]))
assert info["prior_mode"] == "learned", info["prior_mode"]
for key in ("alpha0", "beta0"):
    assert info[key] == float(priors[best][key]), (info[key], priors[best])
PYEOF
expect_ok "grasp-transfer --balance-classes" experiment grasp-transfer --train "$WORK/views,$WORK/views1" \
  --test "$WORK/views1,$WORK/views" --trials 60 --loss pseudo-likelihood --balance-classes --no-plots \
  --out "$WORK/gt_balanced"
grep -q "^loss,pseudo-likelihood$" "$WORK/gt_balanced/settings.csv" &&
  grep -q "^balance_classes,1$" "$WORK/gt_balanced/settings.csv" &&
  grep -q "^strength_lower,1$" "$WORK/gt_balanced/settings.csv" ||
  fail "grasp-transfer --balance-classes: settings say $(cat "$WORK/gt_balanced/settings.csv")"
expect_error "grasp-transfer --min-strength without --prior adaptive" "$WORK/none" "add --prior adaptive" \
  experiment grasp-transfer --train "$WORK/views" --test "$WORK/views1" --min-strength 2 --out "$WORK/none"
expect_error "grasp-single --loss" "$WORK/none" "apply to grasp-transfer" \
  experiment grasp-single --views "$WORK/views" --loss pseudo-likelihood --out "$WORK/none"
expect_error "grasp-transfer without --test" "$WORK/none" "--test" experiment grasp-transfer --train "$WORK/views" --out "$WORK/none"
expect_error "grasp-single with --train" "$WORK/none" "grasp-transfer" \
  experiment grasp-single --views "$WORK/views" --train "$WORK/views" --out "$WORK/none"

# --- grasp-ceiling: learners trained on the ground truth of other views -------------------------
expect_ok "grasp-ceiling" experiment grasp-ceiling --views "$WORK/views" --folds 2 --trials 120 \
  --seed 4 --out "$WORK/gc"
grep -q "^baseline:upper_bound  *18/18$" "$OUT" || fail "grasp-ceiling prints no upper bound: $(cat "$OUT")"
CEILING_HEADER="fold,object,view,graspable,rule,row,col,true,strict"
# make_views.py's views have no segmentation: 3 learners, 3 model rules and the upper bound.
shape "$WORK/gc/choices.csv" "$CEILING_HEADER" $((21 * 7))
shape "$WORK/gc/training.csv" "fold,examples,grasp_points,model_trials,model_active" 2
shape "$WORK/gc/ceiling.csv" "rule,strict,graspable,rate,standard_error" 7
expect_ok "grasp-ceiling, novel objects" experiment grasp-ceiling --train "$WORK/views" \
  --test "$WORK/views1" --trials 120 --out "$WORK/gct"
shape "$WORK/gct/choices.csv" "$CEILING_HEADER" 7
"$PY" - "$WORK/views" "$WORK/gc" "$WORK/views1" "$WORK/gct" <<'PYEOF' || fail "grasp-ceiling: the folds, the verdicts, the examples or the summary disagree with the views"
import csv, json, os, sys
import numpy as np
def study(folder, out, test_folder, folds):
    views = json.load(open(os.path.join(folder, "views.json")))["views"]
    test_views = json.load(open(os.path.join(test_folder, "views.json")))["views"]
    p_of = lambda d, v: np.load(os.path.join(d, v["probability"]))
    choices = list(csv.DictReader(open(os.path.join(out, "choices.csv"))))
    for r in choices:
        v = test_views[int(r["view"])]
        p = p_of(test_folder, v)[int(r["row"]), int(r["col"])]
        assert abs(float(r["true"]) - p) < 1e-6, r
        assert int(r["graspable"]) == v["graspable"], r
        # No segmentation: the strict verdict asks only for a true grasp point.
        assert float(r["strict"]) == float(v["graspable"] and p >= 0.5), r
        assert int(r["row"]) % 2 == 0 and int(r["col"]) % 2 == 0, r  # on the stride-2 grid
        if folds > 1:
            assert int(r["fold"]) == int(r["view"]) % folds, r
    # Each view's examples: up to 200 grasp points of the grid and 200 others (no
    # segmentation, so none off the object); the model draws at most 120 of them.
    count = lambda v: (min(int((p_of(folder, v)[::2, ::2] >= 0.5).sum()), 200),
                       min(int((p_of(folder, v)[::2, ::2] < 0.5).sum()), 200))
    for t in csv.DictReader(open(os.path.join(out, "training.csv"))):
        f = int(t["fold"])
        mine = [count(v) for v in views if folds == 1 or v["index"] % folds != f]
        assert int(t["grasp_points"]) == sum(g for g, _ in mine), (t, mine)
        assert int(t["examples"]) == sum(g + o for g, o in mine), (t, mine)
        assert int(t["model_trials"]) == min(120, int(t["examples"])), t
    for s in csv.DictReader(open(os.path.join(out, "ceiling.csv"))):
        mine = [r for r in choices if r["rule"] == s["rule"] and r["graspable"] == "1"]
        assert int(s["graspable"]) == len(mine), s
        assert abs(float(s["strict"]) - sum(float(r["strict"]) for r in mine)) < 1e-9, s
    return {s["rule"] for s in csv.DictReader(open(os.path.join(out, "ceiling.csv")))}
rules = study(sys.argv[1], sys.argv[2], sys.argv[1], 2)
assert rules == {"boosted_trees+object", "knn+object", "logistic_regression+object",
                 "model:mean+object", "model:lower+object", "model:robust+object",
                 "baseline:upper_bound"}, rules
assert study(sys.argv[1], sys.argv[4], sys.argv[3], 1) == rules
# The novel object's judged view is its first with a grasp point, as grasp-transfer's.
assert {r["view"] for r in csv.DictReader(open(os.path.join(sys.argv[4], "choices.csv")))} == {"0"}
PYEOF
# The learners train in each fold, so the one-fold study is the cheaper one to repeat.
OMP_NUM_THREADS=1 expect_ok "grasp-ceiling, 1 thread" experiment grasp-ceiling --train "$WORK/views" \
  --test "$WORK/views1" --trials 120 --out "$WORK/gct1"
for f in choices training ceiling; do
  cmp -s "$WORK/gct/$f.csv" "$WORK/gct1/$f.csv" || fail "grasp-ceiling: $f.csv differs on 1 thread"
done
expect_error "grasp-ceiling --folds 1" "$WORK/none" "--folds" \
  experiment grasp-ceiling --views "$WORK/views" --folds 1 --out "$WORK/none"
expect_error "grasp-ceiling with --views and --train" "$WORK/none" "either --views" \
  experiment grasp-ceiling --views "$WORK/views" --train "$WORK/views" --test "$WORK/views1" --out "$WORK/none"
expect_error "grasp-ceiling --train without --test" "$WORK/none" "both --train and --test" \
  experiment grasp-ceiling --train "$WORK/views" --out "$WORK/none"
expect_error "grasp-ceiling --prior" "$WORK/none" "grasp-ceiling takes" \
  experiment grasp-ceiling --views "$WORK/views" --prior learned --out "$WORK/none"
expect_error "grasp-ceiling --folds with --train" "$WORK/none" "--folds applies to one object" \
  experiment grasp-ceiling --train "$WORK/views" --test "$WORK/views1" --folds 3 --out "$WORK/none"

expect_error "grasp-active without --views" "$WORK/none" "--views" experiment grasp-active --out "$WORK/none"
expect_error "grasp-active bad criterion" "$WORK/none" "--criteria" \
  experiment grasp-active --views "$WORK/views" --criteria ei,best --out "$WORK/none"

# Options that do not apply are refused, not ignored (issue 11).
expect_error "sine with a grasping option" "$WORK/none" "--epochs applies to the grasping" \
  experiment sine --runs 1 --queries 5 --epochs 3 --out "$WORK/none"
expect_error "controller with a grasping option" "$WORK/none" "--stride applies to the grasping" \
  experiment controller --runs 1 --stride 2 --out "$WORK/none"
expect_error "grasp-active with empty criteria" "$WORK/none" "--criteria: an empty list" \
  experiment grasp-active --views "$WORK/views" --criteria '' --out "$WORK/none"
expect_error "grasp-transfer, an empty name in --train" "$WORK/none" "--train" \
  experiment grasp-transfer --train "$WORK/views,," --test "$WORK/views" --out "$WORK/none"

# --- render (with the simulated world): a few small views and their files -----------------------
# (a build without MuJoCo has no render subcommand)
if "$BIN" --help | grep -q "^  render "; then
  expect_ok "render --list" render --list
  [ "$(wc -l <"$OUT")" -ge 16 ] || fail "render --list lists $(wc -l <"$OUT") objects"
  grep -q "^martini_glass " "$OUT" || fail "render --list lacks martini_glass"
  expect_error "render --list with another option" "$WORK/none" "excludes --width" \
    render --list --width 3
  # A cache that cannot be a folder, and a grid of billions of points, are refused before any
  # simulated grasp (issue 11: both failed only after the ground truth, or ran out of memory).
  : >"$WORK/cache_file"
  expect_error "render --cache a file" "$WORK/none" "--cache: " \
    render --object ball --views 1 --trials 1 --cache "$WORK/cache_file" --out "$WORK/none"
  expect_error "render --spacing too fine" "$WORK/none" "--spacing 1e-9" \
    render --object ball --views 1 --trials 1 --spacing 1e-9 --cache "$WORK/cache" --out "$WORK/none"
  # The box, seed 5: views 0 and 1 hold grasp points, view 2 is the hidden one (the Franka
  # hand takes the box across its 6 cm side only, so most poses and yaws have none).
  expect_ok "render" render --object box --views 3 --hidden 1 --width 64 --height 48 --trials 2 \
    --spacing 0.01 --seed 5 --cache "$WORK/cache" --out "$WORK/sim"
  for f in view0.png view0_mask.png view0_depth.npy view0_probability.npy view0_segmentation.npy views.json; do
    [ -s "$WORK/sim/$f" ] || fail "render: no $f"
  done
  "$PY" - "$WORK/sim" <<'PYEOF' || fail "render: views.json or the arrays are not as documented"
import json, os, sys
import numpy as np
d = sys.argv[1]
j = json.load(open(os.path.join(d, "views.json")))
assert j["object"] == "box" and len(j["views"]) == 3
for v in j["views"]:
    depth = np.load(os.path.join(d, v["depth"]))
    seg = np.load(os.path.join(d, v["segmentation"]))
    p = np.load(os.path.join(d, v["probability"]))
    assert depth.shape == seg.shape == p.shape == (48, 64)
    assert (np.isfinite(depth) == (seg >= 0)).all()
    assert ((p >= 0) & (p <= 1)).all()
    assert len(v["camera"]["intrinsics"]) == 9 and v["camera"]["object"] == "box"
    assert len(v["camera"]["object_pose"]) == 3
    assert not p[seg != v["camera"]["object_body"]].any()  # grasp points lie on the object
    assert isinstance(v["camera"]["object_body"], int) and v["camera"]["object_body"] > 0
PYEOF
  [ "$(ls "$WORK/cache" | wc -l)" -ge 1 ] || fail "render: the ground truth was not cached"
  # try: one simulated grasp at a pixel of a rendered view. Where the ground truth is certain
  # (the map is 1 at the pixel: both trials at each of the four grid lines around its point
  # succeeded; or 0 there and at the pixels around it), the trial agrees with it, and the same
  # seed gives the same answer.
  "$PY" - "$WORK/sim" >"$WORK/try_pixels" <<'PYEOF' || fail "try: no certain pixels to test"
import json, os, sys
import numpy as np
d = sys.argv[1]
v = json.load(open(os.path.join(d, "views.json")))["views"][1]
p = np.load(os.path.join(d, v["probability"]))
depth = np.load(os.path.join(d, v["depth"]))
ones = [(r, c) for r, c in zip(*np.nonzero(p == 1.0))]
zeros = [(r, c) for r in range(1, p.shape[0] - 1, 4) for c in range(1, p.shape[1] - 1, 4)
         if (p[r - 1:r + 2, c - 1:c + 2] == 0).all() and np.isfinite(depth[r, c])]
assert len(ones) >= 4 and len(zeros) >= 3, (len(ones), len(zeros))
for r, c in ones[::len(ones) // 4][:4]:
    print(1, r, c, "true")
for r, c in zeros[::len(zeros) // 3][:3]:
    print(1, r, c, "false")
PYEOF
  while read -r view row col want <&3; do
    expect_ok "try view $view ($row,$col)" try --views "$WORK/sim" --view "$view" --pixel "$row,$col" --seed 7
    "$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["success"] == (sys.argv[2] == "true"), j; assert (j["view"], j["row"], j["col"], j["seed"], j["object"]) == (int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), 7, "box"), j' \
      "$OUT" "$want" "$view" "$row" "$col" || fail "try at view $view ($row,$col): $(cat "$OUT"), the ground truth says $want"
    cp "$OUT" "$WORK/try_first"
    expect_ok "try again" try --views "$WORK/sim" --view "$view" --pixel "$row,$col" --seed 7 --object box
    cmp -s "$OUT" "$WORK/try_first" || fail "try: the same seed gave $(cat "$OUT") after $(cat "$WORK/try_first")"
  done 3<"$WORK/try_pixels"
  expect_ok "try on the table" try --views "$WORK/sim" --view 0 --pixel 0,0 --seed 1
  grep -q '"success":false' "$OUT" || fail "try on the table: $(cat "$OUT")"
  expect_error "try outside the image" "$WORK/none" "outside" try --views "$WORK/sim" --view 0 --pixel 48,0
  expect_error "try, no such view" "$WORK/none" "--view" try --views "$WORK/sim" --view 3 --pixel 0,0
  expect_error "try, bad pixel" "$WORK/none" "--pixel" try --views "$WORK/sim" --view 0 --pixel 5
  expect_error "try, unknown object" "$WORK/none" "teapot" try --views "$WORK/sim" --view 0 --pixel 5,5 --object teapot
  expect_error "try on views without cameras" "$WORK/none" "camera" try --views "$WORK/views" --view 0 --pixel 5,5
  # grasp-active on the rendered views: the simulated hand decides, and the per-view checks
  # (on the object, true probability at the best point) are read back from the arrays.
  expect_ok "grasp-active, simulated hand" experiment grasp-active --views "$WORK/sim" --epochs 2 \
    --seed 1 --no-plots --out "$WORK/gab"
  grep -q "^oracle,\"\?simulated hand" "$WORK/gab/settings.csv" || fail "grasp-active: the rendered views were not tried by the simulated hand"
  shape "$WORK/gab/trials.csv" "criterion,epoch,view,row,col,outcome,score" $((3 * (5 + 3 * 2)))
  "$PY" - "$WORK/sim" "$WORK/gab" <<'PYEOF' || fail "grasp-active: on_object, true_probability, the strict verdict or the baselines disagree with the view's arrays"
import csv, json, os, sys
import numpy as np
d, out = sys.argv[1], sys.argv[2]
views = {v["index"]: v for v in json.load(open(os.path.join(d, "views.json")))["views"]}
assert [i for i, v in views.items() if not v["graspable"]] == [2], "view 2 is the hidden one"
rows = list(csv.DictReader(open(os.path.join(out, "views.csv"))))
baselines = ["baseline:centroid", "baseline:image_centre", "baseline:uniform_silhouette",
             "baseline:upper_bound"]
assert len(rows) == (3 + len(baselines)) * 3, len(rows)
for r in rows:
    v = views[int(r["view"])]
    y, x = int(r["best_row"]), int(r["best_col"])
    seg = np.load(os.path.join(d, v["segmentation"]))
    p = np.load(os.path.join(d, v["probability"]))
    on = round(seg[y, x]) == v["camera"]["object_body"]
    assert int(r["on_object"]) == int(on), r
    assert abs(float(r["true_probability"]) - p[y, x]) < 1e-6, r
    strict = (on and p[y, x] >= 0.5) if v["graspable"] else r["above_half"] == "0"
    assert int(r["strict_correct"]) == int(strict), r
    # The baselines from the arrays, on the stride-2 grid.
    obj = np.round(seg[::2, ::2]) == v["camera"]["object_body"]
    grid = p[::2, ::2]
    if r["criterion"] == "baseline:upper_bound":  # the object's best candidate, if it shows
        best = grid[obj].max() if obj.any() else 0.0
        assert not obj.any() or (abs(p[y, x] - best) < 1e-6 and obj[y // 2, x // 2]), r
        assert r["above_half"] == ("1" if best >= 0.5 else "0"), r
    if r["criterion"] == "baseline:uniform_silhouette" and obj.any():
        assert obj[y // 2, x // 2], r
    if r["criterion"] == "baseline:centroid" and obj.any():
        ys, xs = np.nonzero(np.round(seg) == v["camera"]["object_body"])
        near = lambda m: 2 * int(np.floor(m / 2 + 0.5))  # the nearest grid line, halves up
        assert (y, x) == (near(ys.mean()), near(xs.mean())), (r, ys.mean(), xs.mean())
table2 = list(csv.DictReader(open(os.path.join(out, "table2.csv"))))
assert [r["criterion"] for r in table2] == ["ei", "variance", "random"] + baselines
for r in table2:
    mine = [x for x in rows if x["criterion"] == r["criterion"] and x["graspable"] == "1"]
    assert int(r["graspable_on_object"]) == sum(x["correct"] == "1" and x["on_object"] == "1" for x in mine), r
    assert int(r["strict_correct"]) == sum(x["strict_correct"] == "1" for x in mine), r
PYEOF
  # grasp-ceiling on them: the strict verdict asks for the object too, and the baselines that
  # need its pixels are there.
  expect_ok "grasp-ceiling, rendered views" experiment grasp-ceiling --views "$WORK/sim" --folds 3 \
    --trials 60 --out "$WORK/gcs"
  "$PY" - "$WORK/sim" "$WORK/gcs" <<'PYEOF' || fail "grasp-ceiling on rendered views: the strict verdict or the baselines disagree with the view's arrays"
import csv, json, os, sys
import numpy as np
d, out = sys.argv[1], sys.argv[2]
views = {v["index"]: v for v in json.load(open(os.path.join(d, "views.json")))["views"]}
rules = set()
for r in csv.DictReader(open(os.path.join(out, "choices.csv"))):
    v = views[int(r["view"])]
    y, x = int(r["row"]), int(r["col"])
    obj = np.round(np.load(os.path.join(d, v["segmentation"]))) == v["camera"]["object_body"]
    p = np.load(os.path.join(d, v["probability"]))
    rules.add(r["rule"])
    if r["rule"] == "baseline:uniform_silhouette":  # the share of the object's grasp points
        grid = obj[::2, ::2]
        share = (p[::2, ::2][grid] >= 0.5).mean() if grid.any() else 0.0
        assert abs(float(r["strict"]) - (share if v["graspable"] else 0.0)) < 1e-9, (r, share)
    else:
        assert float(r["strict"]) == float(v["graspable"] and obj[y, x] and p[y, x] >= 0.5), r
assert {"baseline:centroid", "baseline:uniform_silhouette", "baseline:upper_bound"} <= rules, rules
PYEOF
  expect_ok "grasp-single, simulated hand" experiment grasp-single --views "$WORK/sim" --trials 4 \
    --runs 1 --no-plots --out "$WORK/gsb"
  grep -q "^ei,0,[^,]*,[^,]*,[0-9.e-]*,[0-9.e-]*,[0-9.e-]*,[0-9.e-]*,[0-9]*$" "$WORK/gsb/map_error.csv" ||
    fail "grasp-single on rendered views: no map error by region: $(cat "$WORK/gsb/map_error.csv")"
  # A user's object as an MJCF file: rendered, named after the file, and tried by the hand from
  # the file's absolute path.
  cat >"$WORK/my_box.xml" <<'XML'
<mujoco>
  <worldbody>
    <body name="object">
      <geom name="object_body" type="box" size="0.03 0.04 0.045" rgba="0.2 0.5 0.9 1" mass="0.1"/>
    </body>
  </worldbody>
</mujoco>
XML
  (cd "$WORK" && "$BIN" render --object my_box.xml --views 3 --hidden 1 --width 64 --height 48 \
    --trials 1 --spacing 0.04 --cache "$WORK/cache" --out "$WORK/my_box" >/dev/null 2>&1) ||
    fail "render of an MJCF file failed"
  "$PY" - "$WORK/my_box/views.json" "$WORK/my_box.xml" <<'PYEOF' || fail "render of an MJCF file: views.json does not name the object and its file"
import json, os, sys
j = json.load(open(sys.argv[1]))
assert j["object"] == "my_box", j["object"]
assert all(v["camera"]["object"] == os.path.realpath(sys.argv[2]) for v in j["views"])
PYEOF
  expect_ok "grasp-active on an MJCF file's views" experiment grasp-active --views "$WORK/my_box" \
    --epochs 1 --no-plots --out "$WORK/gamb"
  shape "$WORK/gamb/trials.csv" "criterion,epoch,view,row,col,outcome,score" $((3 * (5 + 3)))
  expect_error "render a missing MJCF file" "$WORK/none" "$WORK/missing.xml" \
    render --object "$WORK/missing.xml" --out "$WORK/none"
  expect_error "render unknown object" "$WORK/none" "unknown" render --object teapot --out "$WORK/none"
  # A mesh that is an empty file or a folder: MuJoCo's own handler asked to "Press Enter" and
  # ended the process with status 1 (the stdin of run() is the terminal's or /dev/null).
  : >"$WORK/empty.stl"
  mkdir -p "$WORK/folder.stl"
  for mesh in empty.stl folder.stl; do
    printf '<mujoco><asset><mesh name="object_shell" file="%s"/></asset><worldbody><body name="object"><geom type="mesh" mesh="object_shell"/></body></worldbody></mujoco>\n' \
      "$mesh" >"$WORK/bad_mesh.xml"
    expect_error "render with the mesh $mesh" "$WORK/none" "$mesh" \
      render --object "$WORK/bad_mesh.xml" --out "$WORK/none" </dev/null
  done
  expect_error "render --hidden" "$WORK/none" "hidden" render --object ball --views 2 --hidden 2 --out "$WORK/none"
fi

# --- bad input ---------------------------------------------------------------------------------
expect_error "unknown experiment" "$WORK/none" "unknown experiment 'cosine'" experiment cosine --out "$WORK/none"
expect_error "--runs 0" "$WORK/none" "--runs" experiment sine --runs 0 --out "$WORK/none"
expect_error "--queries x" "$WORK/none" "--queries" experiment sine --queries x --out "$WORK/none"
expect_error "--c for controller" "$WORK/none" "--c applies to the sine experiment only" experiment controller --c 3 --out "$WORK/none"
expect_error "--c 0" "$WORK/none" "--c" experiment sine --c 0 --out "$WORK/none"
expect_error "--relearn -1" "$WORK/none" "--relearn" experiment sine --relearn -1 --out "$WORK/none"
printf 'x' >"$WORK/file"
expect_error "--out is a file" "$WORK/none" "$WORK/file" experiment sine --runs 1 --queries 2 --out "$WORK/file"
SMOOTHBETA_PLOT_DIR=$WORK/noplots expect_error "no plotting scripts" "$WORK/none" "SMOOTHBETA_PLOT_DIR" \
  experiment sine --runs 1 --queries 2 --out "$WORK/p"

if [ "$failed" -ne 0 ]; then
  echo "experiment_test: $failed checks failed ($checks runs of smoothbeta)" >&2
  exit 1
fi
echo "experiment_test: all checks passed ($checks runs of smoothbeta)"
