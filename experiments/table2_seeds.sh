#!/usr/bin/env bash
# Table 2 over several seeds: `smoothbeta experiment grasp-active --object OBJ --seed S` for
# each object and seed, at the experiment's defaults (640 x 480, stride 2, 24 epochs, EI,
# variance and random; the seed draws the views, poses, cameras, looks and which views hide
# their grasp points (docs/SIM_OBJECTS.md), and the outcomes of the trials, the random
# baseline's picks, the uniform-silhouette baseline's draws and the tie-breaks), then one CSV of every run and one of the spread per object and criterion.
#   usage: experiments/table2_seeds.sh [path to smoothbeta] [seeds] [out dir]
#          (defaults: build/bin/smoothbeta, 5, out/table2_seeds)
# Environment: OBJECTS="martini_glass mug ..." (default: the paper's five and plain_bowl);
# PRIOR=learned or adaptive runs every learning with that --prior (issue 15; default: fixed,
# the paper's model, as docs/RESULTS.md's Table 2).
# Writes OUT/runs.csv (object,seed,criterion, table2.csv's columns, the successes among the
# chosen grasps, nan for the baselines, which make none, and the mean true probability at the
# best point of the graspable views, from views.csv), OUT/summary.csv (object,criterion,runs,
# and the mean, sd, min and max of each), OUT/difficulty.csv (per object, from difficulty.csv:
# the graspable views, the object's candidates on them, those that are true grasp points, their
# pooled fraction and the mean of the views' fractions) and OUT/table2.md: Table 2 as Markdown,
# the strict count first (a true grasp point, p >= 0.5, on the object), with the criteria, the
# baselines and the upper bound of every object, mean +- sd [min-max] over the seeds. A
# finished run (OUT/OBJ/seedS/table2.csv present, with the strict_correct column) is not run
# again.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-5}
OUT=${3:-out/table2_seeds}
OBJECTS=${OBJECTS:-martini_glass mug thick_pencil stapler cereal_bowl plain_bowl}
PRIOR=${PRIOR:-fixed}
mkdir -p "$OUT"
for object in $OBJECTS; do
  for seed in $(seq 1 "$SEEDS"); do
    run=$OUT/$object/seed$seed
    # A run from before the strict count (no strict_correct column) is run again.
    [ -s "$run/table2.csv" ] && head -n 1 "$run/table2.csv" | grep -q strict_correct && continue
    [ -e "$run/no_grasp_point" ] && continue
    echo "table2_seeds: $object, seed $seed" >&2
    log=$OUT/$object.seed$seed.log
    if ! "$BIN" experiment grasp-active --object "$object" --seed "$seed" --prior "$PRIOR" \
      --no-plots --out "$run" >/dev/null 2>"$log"; then
      # A set of views without a single grasp point cannot start (the bootstrap needs one
      # success): recorded, and listed apart in table2.md. Any other failure stops the script.
      grep -q "no view has a grasp point" "$log" || { cat "$log" >&2; exit 1; }
      touch "$run/no_grasp_point"
    fi
  done
done
/usr/bin/python3 - "$OUT" $OBJECTS <<'PY'
import csv, math, os, statistics, sys
out, objects = sys.argv[1], sys.argv[2:]
counts = ["graspable_correct", "graspable_total", "non_graspable_correct",
          "non_graspable_total", "graspable_on_object", "strict_correct", "true_at_best_mean",
          "expected_strict_fraction"]
# Besides table2.csv's columns: the successes among the 504 chosen grasps (trials.csv, epochs
# >= 1; nan for a baseline) and the mean true probability at the best point of the graspable
# views (views.csv; the same as true_at_best_mean, kept for older readers of runs.csv).
counts += ["successes", "true_at_best"]
runs = []
unrunnable = {}  # object -> the seeds whose views hold no grasp point at all
for obj in objects:
    for seed_dir in sorted(os.listdir(os.path.join(out, obj))):
        run = os.path.join(out, obj, seed_dir)
        if not os.path.isdir(run) or not seed_dir.startswith("seed"):
            continue
        if os.path.exists(os.path.join(run, "no_grasp_point")):
            unrunnable.setdefault(obj, []).append(seed_dir[len("seed"):])
            continue
        trials = list(csv.DictReader(open(os.path.join(run, "trials.csv"))))
        views = list(csv.DictReader(open(os.path.join(run, "views.csv"))))
        for r in csv.DictReader(open(os.path.join(run, "table2.csv"))):
            c = r["criterion"]
            mine = [float(t["outcome"]) for t in trials if t["criterion"] == c and int(t["epoch"]) >= 1]
            r["successes"] = sum(mine) if mine else float("nan")
            best = [float(v["true_probability"]) for v in views
                    if v["criterion"] == c and v["graspable"] == "1"]
            r["true_at_best"] = "%.3f" % statistics.mean(best)
            runs.append(dict(object=obj, seed=seed_dir[len("seed"):], **r))
with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, ["object", "seed", "criterion"] + counts)
    w.writeheader()
    w.writerows(runs)


def values(obj, crit, c):
    """The finite values of column c over the seeds (a baseline has no successes)."""
    v = [float(r[c]) for r in runs if r["object"] == obj and r["criterion"] == crit]
    return [x for x in v if math.isfinite(x)]


def criteria_of(obj):
    return list(dict.fromkeys(r["criterion"] for r in runs if r["object"] == obj))


# summary.csv leaves out true_at_best_mean, the same numbers as true_at_best, whose statistics
# keep their older names (true_at_best_mean is their mean).
summarised = [c for c in counts if c != "true_at_best_mean"]
with open(os.path.join(out, "summary.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["object", "criterion", "runs"] +
                [c + "_" + s for c in summarised for s in ("mean", "sd", "min", "max")])
    for obj in objects:
        for crit in criteria_of(obj):
            row = [obj, crit, sum(1 for r in runs if r["object"] == obj and r["criterion"] == crit)]
            for c in summarised:
                v = values(obj, crit, c)
                row += (["%.3g" % statistics.mean(v), "%.2g" % (statistics.stdev(v) if len(v) > 1 else 0.0),
                         "%g" % min(v), "%g" % max(v)] if v else ["nan"] * 4)
            w.writerow(row)
# How hard each object is, pooled over the seeds (each seed draws its own views): the graspable
# views, the object's candidates in them and, of those, the true grasp points.
hard = {}
for obj in objects:
    seeds = sorted(d for d in os.listdir(os.path.join(out, obj))
                   if os.path.exists(os.path.join(out, obj, d, "difficulty.csv")))
    views = objects_px = grasp_px = 0
    per_view = []
    for seed in seeds:
        rows = list(csv.DictReader(open(os.path.join(out, obj, seed, "difficulty.csv"))))
        total = next(r for r in rows if r["view"] == "total")
        views += int(total["graspable"])
        objects_px += int(total["object_pixels"])
        grasp_px += int(total["grasp_pixels"])
        per_view += [float(r["fraction"]) for r in rows
                     if r["view"] != "total" and r["graspable"] == "1"]
    hard[obj] = dict(object=obj, graspable_views=views, object_pixels=objects_px,
                     grasp_pixels=grasp_px, fraction="%.4g" % (grasp_px / max(1, objects_px)),
                     mean_view_fraction="%.4g" % statistics.mean(per_view) if per_view else "nan")
with open(os.path.join(out, "difficulty.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, ["object", "graspable_views", "object_pixels", "grasp_pixels", "fraction",
                           "mean_view_fraction"])
    w.writeheader()
    w.writerows(hard[o] for o in objects)


# The same as Markdown tables, for docs/RESULTS.md: mean +- sd [min-max] over the seeds.
def cell(obj, crit, c, total=None, digits=1):
    v = values(obj, crit, c)
    if not v:
        return "-"
    m, sd = statistics.mean(v), statistics.stdev(v) if len(v) > 1 else 0.0
    if digits == 1:  # counts: their extremes are whole numbers
        text = "%.1f ± %.1f [%g-%g]" % (m, sd, min(v), max(v))
    else:
        text = "%.*f ± %.*f [%.*f-%.*f]" % (digits, m, digits, sd, digits, min(v), digits, max(v))
    if total is None:
        return text
    # The views' totals: the same in every run, or (the seed draws the views) their mean.
    totals = values(obj, crit, total)
    if min(totals) == max(totals):
        return text + " / %d" % totals[0]
    return text + " / %.1f [%g-%g]" % (statistics.mean(totals), min(totals), max(totals))


with open(os.path.join(out, "table2.md"), "w") as f:
    f.write("Strict: the best point is a true grasp point (p >= 0.5) on the object. The baselines "
            "learn nothing; those that always name a point score 0 on views without a grasp "
            "point. Upper bound: the object's candidate of largest true probability.\n\n")
    f.write("| object | criterion | strict, graspable | non-graspable | true p at the best point | "
            "graspable (mask) | graspable (mask), on the object | successes in 504 grasps |\n"
            "|---|---|---|---|---|---|---|---|\n")
    for obj in objects:
        for crit in criteria_of(obj):
            g, n = "graspable_total", "non_graspable_total"
            strict = cell(obj, crit, "strict_correct", g)
            # Pooled over the seeds: the share of all graspable views that were right.
            strict += " (%.0f%%)" % (100 * sum(values(obj, crit, "strict_correct")) /
                                     max(1, sum(values(obj, crit, g))))
            expected = values(obj, crit, "expected_strict_fraction")
            if expected:  # uniform_silhouette: what it scores in expectation
                strict += " (expected %.1f)" % (statistics.mean(values(obj, crit, g)) *
                                                 statistics.mean(expected))
            f.write("| %s | %s | %s | %s | %s | %s | %s | %s |\n" % (
                obj.replace("_", " "), crit.replace("baseline:", "baseline: "), strict,
                cell(obj, crit, "non_graspable_correct", n),
                cell(obj, crit, "true_at_best_mean", digits=2),
                cell(obj, crit, "graspable_correct", g), cell(obj, crit, "graspable_on_object", g),
                cell(obj, crit, "successes")))
    for obj, seeds in unrunnable.items():
        f.write("\n%s, seed%s %s: none of the 21 views holds a grasp point, so the run cannot "
                "start (the bootstrap needs one success); not in the table.\n" % (
                    obj.replace("_", " "), "s" if len(seeds) > 1 else "", ", ".join(seeds)))
    f.write("\nHow hard: of the object's candidates in the graspable views of all the seeds, the "
            "share that are true grasp points (p >= 0.5).\n\n| object | graspable views | object candidates | "
            "grasp points | fraction | mean over the views |\n|---|---|---|---|---|---|\n")
    for obj in objects:
        h = hard[obj]
        f.write("| %s | %s | %s | %s | %s | %s |\n" % (
            obj.replace("_", " "), h["graspable_views"], h["object_pixels"], h["grasp_pixels"],
            h["fraction"], h["mean_view_fraction"]))
print("table2_seeds: %d runs; %s/summary.csv, difficulty.csv, table2.md" % (len(runs), out))
PY
