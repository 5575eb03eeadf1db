#!/usr/bin/env bash
# Table 3 over several seeds: `smoothbeta experiment grasp-transfer --seed S` at its defaults
# (550 batch trials on the training objects, 5 leave-one-out starts, 5 grasps at each chosen
# point of view 0 of every novel object), then one Markdown summary. The seed changes the batch
# trials (pixels and outcomes), the leave-one-out starts and the test grasps' outcomes; the
# rendered views are the same for every seed.
#   usage: experiments/table3_seeds.sh [path to smoothbeta] [seeds] [out dir]
#          (defaults: build/bin/smoothbeta, 3, out/transfer_seeds)
# Environment: TRAIN and TEST, comma-separated object names (defaults: the paper's, as in
# docs/RESULTS.md). Writes OUT/seed<S>/ (the experiment's files) and OUT/table3.md: per novel
# object and point, the predicted success, the true probability there (the simulated ground
# truth) and the successes observed, every seed's next to each other; and per seed the
# active features. A finished run (OUT/seed<S>/table3.csv present) is not run again.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-3}
OUT=${3:-out/transfer_seeds}
TRAIN=${TRAIN:-martini_glass,mug,thick_pencil,stapler,box}
TEST=${TEST:-bat,can,salt_shaker,tea_box_2,pencil_box,plastic_cup,basket,tea_box,ball}
mkdir -p "$OUT"
for seed in $(seq 1 "$SEEDS"); do
  run=$OUT/seed$seed
  [ -s "$run/table3.csv" ] && continue
  echo "table3_seeds: seed $seed" >&2
  "$BIN" experiment grasp-transfer --train "$TRAIN" --test "$TEST" --seed "$seed" --out "$run" \
    >/dev/null 2>"$OUT/seed$seed.log"
done
/usr/bin/python3 - "$OUT" "$SEEDS" <<'PY'
import csv, os, sys
out, seeds = sys.argv[1], range(1, int(sys.argv[2]) + 1)
tables = {s: list(csv.DictReader(open(os.path.join(out, "seed%d" % s, "table3.csv")))) for s in seeds}
objects = list(dict.fromkeys(r["object"] for r in tables[1]))
with open(os.path.join(out, "table3.md"), "w") as f:
    f.write("Per seed (%s): predicted / true probability / observed successes of 5.\n\n"
            % ", ".join(str(s) for s in seeds))
    f.write("| object | best point | robust point |\n|---|---|---|\n")
    for obj in objects:
        cells = []
        for point in ("best", "robust"):
            parts = []
            for s in seeds:
                r = next(r for r in tables[s] if r["object"] == obj and r["point"] == point)
                parts.append("%.0f%% / %.2f / %s" % (100 * float(r["predicted"]), float(r["true"]),
                                                    r["successes"]))
            cells.append("; ".join(parts))
        f.write("| %s | %s | %s |\n" % (obj.replace("_", " "), cells[0], cells[1]))
    f.write("\n| seed | training successes | starts: active features (loss) |\n|---|---|---|\n")
    for s in seeds:
        settings = dict(csv.reader(open(os.path.join(out, "seed%d" % s, "settings.csv"))))
        starts = list(csv.DictReader(open(os.path.join(out, "seed%d" % s, "starts.csv"))))
        f.write("| %d | %.0f%% | %s |\n" % (s, 100 * float(settings["success_rate"]), ", ".join(
            "%s (%.5f)" % (r["active"], float(r["loss"])) for r in starts)))
print("table3_seeds: %s/table3.md" % out)
PY
