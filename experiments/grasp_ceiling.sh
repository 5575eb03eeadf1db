#!/usr/bin/env bash
# The simulated world's ceiling study: `smoothbeta experiment grasp-ceiling` on Table 2's
# graspable objects (one object at a time, its 21 views in 7 folds) and on Table 3's split
# (the training objects' views against the novel objects' test views), for seeds 1..SEEDS. The
# seed draws the rendered views as Table 2's and Table 3's runs of that seed do, so the views
# judged here are theirs. Then one Markdown table of every rule's strict rate.
#   usage: experiments/grasp_ceiling.sh [path to smoothbeta] [seeds] [out dir]
#          (defaults: build/bin/smoothbeta, 1, out/grasp_ceiling)
# Environment: OBJECTS (default: martini_glass mug thick_pencil stapler), TRAIN and TEST as
# experiments/table3_seeds.sh's. A finished run (its ceiling.csv present) is not run again.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-1}
OUT=${3:-out/grasp_ceiling}
OBJECTS=${OBJECTS:-martini_glass mug thick_pencil stapler}
TRAIN=${TRAIN:-martini_glass,mug,thick_pencil,stapler,box}
TEST=${TEST:-bat,can,salt_shaker,tea_box_2,pencil_box,plastic_cup,basket,tea_box,ball}
mkdir -p "$OUT"
for seed in $(seq 1 "$SEEDS"); do
  for object in $OBJECTS; do
    run=$OUT/$object/seed$seed
    [ -s "$run/ceiling.csv" ] && continue
    echo "grasp_ceiling: $object, seed $seed" >&2
    "$BIN" experiment grasp-ceiling --object "$object" --seed "$seed" --out "$run" \
      >/dev/null 2>"$OUT/$object.seed$seed.log"
  done
  run=$OUT/table3/seed$seed
  [ -s "$run/ceiling.csv" ] && continue
  echo "grasp_ceiling: Table 3, seed $seed" >&2
  "$BIN" experiment grasp-ceiling --train "$TRAIN" --test "$TEST" --seed "$seed" --out "$run" \
    >/dev/null 2>"$OUT/table3.seed$seed.log"
done
/usr/bin/python3 "$(dirname "$0")/ceiling_table.py" "$OUT" >"$OUT/ceiling.md"
echo "grasp_ceiling: $OUT/ceiling.md" >&2
