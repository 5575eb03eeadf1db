#!/usr/bin/env bash
# Table 2 over several seeds: `smoothbeta experiment grasp-active --object OBJ --seed S` for
# each object and seed, at the experiment's defaults (640 x 480, stride 2, 24 epochs, EI,
# variance and random; the views are the same for every seed, the seed changes the outcomes of
# the trials, the random baseline's picks and the tie-breaks), then one CSV of every run and
# one of the spread per object and criterion.
#   usage: experiments/table2_seeds.sh [path to smoothbeta] [seeds] [out dir]
#          (defaults: build/bin/smoothbeta, 5, out/table2_seeds)
# Environment: OBJECTS="martini_glass mug ..." (default: the paper's five and plain_bowl).
# Writes OUT/runs.csv (object,seed,criterion, table2.csv's counts, the successes among the
# chosen grasps, and the mean true probability at the best point of the graspable views) and
# OUT/summary.csv (object,criterion,runs, and the mean, sd, min and max of each), and
# OUT/table2.md, the same as a Markdown table. A finished run
# (OUT/OBJ/seedS/table2.csv present) is not run again.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-5}
OUT=${3:-out/table2_seeds}
OBJECTS=${OBJECTS:-martini_glass mug thick_pencil stapler cereal_bowl plain_bowl}
mkdir -p "$OUT"
for object in $OBJECTS; do
  for seed in $(seq 1 "$SEEDS"); do
    run=$OUT/$object/seed$seed
    [ -s "$run/table2.csv" ] && continue
    echo "table2_seeds: $object, seed $seed" >&2
    "$BIN" experiment grasp-active --object "$object" --seed "$seed" --no-plots --out "$run" \
      >/dev/null 2>"$OUT/$object.seed$seed.log"
  done
done
/usr/bin/python3 - "$OUT" $OBJECTS <<'PY'
import csv, os, statistics, sys
out, objects = sys.argv[1], sys.argv[2:]
counts = ["graspable_correct", "graspable_total", "non_graspable_correct",
          "non_graspable_total", "graspable_on_object"]
# Besides table2.csv's counts: the successes among the 504 chosen grasps (trials.csv, epochs
# >= 1) and the mean true probability at the best point of the graspable views (views.csv).
counts += ["successes", "true_at_best"]
runs = []
for obj in objects:
    for seed_dir in sorted(os.listdir(os.path.join(out, obj))):
        run = os.path.join(out, obj, seed_dir)
        trials = list(csv.DictReader(open(os.path.join(run, "trials.csv"))))
        views = list(csv.DictReader(open(os.path.join(run, "views.csv"))))
        for r in csv.DictReader(open(os.path.join(run, "table2.csv"))):
            c = r["criterion"]
            r["successes"] = sum(float(t["outcome"]) for t in trials
                                 if t["criterion"] == c and int(t["epoch"]) >= 1)
            best = [float(v["true_probability"]) for v in views
                    if v["criterion"] == c and v["graspable"] == "1"]
            r["true_at_best"] = "%.3f" % statistics.mean(best)
            runs.append(dict(object=obj, seed=seed_dir[len("seed"):], **r))
with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, ["object", "seed", "criterion"] + counts)
    w.writeheader()
    w.writerows(runs)
with open(os.path.join(out, "summary.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["object", "criterion", "runs"] +
                [c + "_" + s for c in counts for s in ("mean", "sd", "min", "max")])
    for obj in objects:
        for crit in dict.fromkeys(r["criterion"] for r in runs if r["object"] == obj):
            rs = [r for r in runs if r["object"] == obj and r["criterion"] == crit]
            row = [obj, crit, len(rs)]
            for c in counts:
                v = [float(r[c]) for r in rs]
                row += ["%.3g" % statistics.mean(v), "%.2g" % (statistics.stdev(v) if len(v) > 1 else 0.0),
                        "%g" % min(v), "%g" % max(v)]
            w.writerow(row)
# The same as a Markdown table, for docs/RESULTS.md: mean +- sd [min-max] over the seeds.
def cell(obj, crit, c, total=None):
    rs = [float(r[c]) for r in runs if r["object"] == obj and r["criterion"] == crit]
    m, sd = statistics.mean(rs), statistics.stdev(rs) if len(rs) > 1 else 0.0
    text = "%.1f ± %.1f [%g-%g]" % (m, sd, min(rs), max(rs))
    return text + (" / %d" % total if total is not None else "")
with open(os.path.join(out, "table2.md"), "w") as f:
    f.write("| object | criterion | graspable | non-graspable | graspable, on the object | "
            "successes in 504 grasps | true p at the best point |\n|---|---|---|---|---|---|---|\n")
    for obj in objects:
        for crit in dict.fromkeys(r["criterion"] for r in runs if r["object"] == obj):
            first = next(r for r in runs if r["object"] == obj and r["criterion"] == crit)
            g, n = int(first["graspable_total"]), int(first["non_graspable_total"])
            f.write("| %s | %s | %s | %s | %s | %s | %s |\n" % (
                obj.replace("_", " "), crit, cell(obj, crit, "graspable_correct", g),
                cell(obj, crit, "non_graspable_correct", n), cell(obj, crit, "graspable_on_object", g),
                cell(obj, crit, "successes"), "%.2f" % statistics.mean(
                    float(r["true_at_best"]) for r in runs if r["object"] == obj and r["criterion"] == crit)))
print("table2_seeds: %d runs; %s/summary.csv, table2.md" % (len(runs), out))
PY
