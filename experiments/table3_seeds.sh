#!/usr/bin/env bash
# Table 3 over several seeds: `smoothbeta experiment grasp-transfer --seed S` at its defaults
# (550 batch trials on the training objects, 5 leave-one-out starts, 5 grasps at each chosen
# point of the first view with a true grasp point of every novel object), then one Markdown
# summary. The seed draws the rendered views (docs/SIM_OBJECTS.md), the batch trials (pixels and
# outcomes), the leave-one-out starts and the test grasps' outcomes.
#   usage: experiments/table3_seeds.sh [path to smoothbeta] [seeds] [out dir]
#          (defaults: build/bin/smoothbeta, 3, out/transfer_seeds)
# Environment: TRAIN and TEST, comma-separated object names (defaults: the paper's, as in
# docs/RESULTS.md); PRIOR=learned or adaptive learns every start with that --prior (issue 15;
# default: fixed, the paper's model); LOSS (least-squares or pseudo-likelihood) and BALANCE=1
# (--balance-classes) choose every start's leave-one-out loss (default: least squares,
# unweighted, the paper's); MIN_STRENGTH, with PRIOR=adaptive, its least strength (default:
# grasp-transfer's). Writes OUT/seed<S>/ (the experiment's files) and OUT/table3.md: per novel
# object and point, the predicted success, the true probability there (the simulated ground
# truth) and the successes observed, every seed's next to each other, for the objects whose
# test view holds a true grasp point (view_max_true >= 0.5), and per seed how many of those
# grasps succeeded and how many chosen points are true grasp points; then, under a heading of
# their own and counted nowhere else, the objects whose test view has none (no choice of point
# could succeed; object_max_true says whether any view of the object has one); and per seed the
# active features. A finished run (OUT/seed<S>/table3.csv present, with the view_max_true
# column) is not run again.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-3}
OUT=${3:-out/transfer_seeds}
TRAIN=${TRAIN:-martini_glass,mug,thick_pencil,stapler,box}
TEST=${TEST:-bat,can,salt_shaker,tea_box_2,pencil_box,plastic_cup,basket,tea_box,ball}
PRIOR=${PRIOR:-fixed}
LOSS=${LOSS:-least-squares}
EXTRA=()
[ "${BALANCE:-0}" = 1 ] && EXTRA=(--balance-classes)
[ -n "${MIN_STRENGTH:-}" ] && EXTRA+=(--min-strength "$MIN_STRENGTH")
mkdir -p "$OUT"
for seed in $(seq 1 "$SEEDS"); do
  run=$OUT/seed$seed
  [ -s "$run/table3.csv" ] && head -n 1 "$run/table3.csv" | grep -q view_max_true && continue
  echo "table3_seeds: seed $seed" >&2
  "$BIN" experiment grasp-transfer --train "$TRAIN" --test "$TEST" --seed "$seed" \
    --prior "$PRIOR" --loss "$LOSS" "${EXTRA[@]}" --out "$run" >/dev/null 2>"$OUT/seed$seed.log"
done
/usr/bin/python3 - "$OUT" "$SEEDS" <<'PY'
import csv, math, os, sys
out, seeds = sys.argv[1], range(1, int(sys.argv[2]) + 1)
tables = {s: list(csv.DictReader(open(os.path.join(out, "seed%d" % s, "table3.csv")))) for s in seeds}
objects = list(dict.fromkeys(r["object"] for r in tables[1]))


def row(s, obj, point):
    return next(r for r in tables[s] if r["object"] == obj and r["point"] == point)


def graspable_view(obj):
    """Whether the test view of obj holds a true grasp point in every seed's table (the views
    are the same for every seed; a view without a map, nan, is kept)."""
    return not any(float(row(s, obj, "best")["view_max_true"]) < 0.5 for s in seeds)


def cells(obj):
    out = []
    for point in ("best", "robust"):
        parts = []
        for s in seeds:
            r = row(s, obj, point)
            parts.append("%.0f%% / %.2f / %s" % (100 * float(r["predicted"]), float(r["true"]),
                                                r["successes"]))
        out.append("; ".join(parts))
    return out


can = [o for o in objects if graspable_view(o)]
cannot = [o for o in objects if not graspable_view(o)]
with open(os.path.join(out, "table3.md"), "w") as f:
    f.write("Per seed (%s): predicted / true probability / observed successes of 5.\n\n"
            % ", ".join(str(s) for s in seeds))
    f.write("The novel objects whose test view has a true grasp point (largest true probability "
            "on the object >= 0.5):\n\n")
    f.write("| object | best point | robust point |\n|---|---|---|\n")
    for obj in can:
        best, robust = cells(obj)
        f.write("| %s | %s | %s |\n" % (obj.replace("_", " "), best, robust))
    f.write("\nOver these objects (%d), per seed: successes of the grasps at each point, and the "
            "chosen points that are true grasp points (true p >= 0.5).\n\n" % len(can))
    f.write("| seed | best: successes | best: true grasp points | robust: successes | "
            "robust: true grasp points |\n|---|---|---|---|---|\n")
    for s in seeds:
        parts = []
        for point in ("best", "robust"):
            rs = [row(s, o, point) for o in can]
            parts.append("%d / %d" % (sum(int(r["successes"]) for r in rs), sum(int(r["trials"]) for r in rs)))
            parts.append("%d / %d" % (sum(float(r["true"]) >= 0.5 for r in rs), len(rs)))
        f.write("| %d | %s |\n" % (s, " | ".join(parts)))
    f.write("\n### Test views without a true grasp point\n\nNo choice of point could succeed on "
            "these views; they are not counted above. The largest true probability on the object, in "
            "the test view and in any of its views: below 0.5 in all, the hand cannot lift it "
            "from any.\n\n")
    if cannot:
        f.write("| object | largest true p, test view | largest true p, any view | best point | "
                "robust point |\n|---|---|---|---|---|\n")
        for obj in cannot:
            r = row(1, obj, "best")
            best, robust = cells(obj)
            f.write("| %s | %.2f | %.2f | %s | %s |\n" % (
                obj.replace("_", " "), float(r["view_max_true"]), float(r["object_max_true"]),
                best, robust))
    else:
        f.write("None.\n")
    f.write("\n| seed | training successes | starts: active features (loss) |\n|---|---|---|\n")
    for s in seeds:
        settings = dict(csv.reader(open(os.path.join(out, "seed%d" % s, "settings.csv"))))
        starts = list(csv.DictReader(open(os.path.join(out, "seed%d" % s, "starts.csv"))))
        f.write("| %d | %.0f%% | %s |\n" % (s, 100 * float(settings["success_rate"]), ", ".join(
            "%s (%.5f)" % (r["active"], float(r["loss"])) for r in starts)))
print("table3_seeds: %s/table3.md" % out)
PY
