#!/usr/bin/env bash
# `smoothbeta experiment cornell` on the five Cornell images of tests/data/cornell, two folds:
# the files and their rows, every recorded verdict recomputed here from the rectangle files
# (an independent point-in-quadrilateral test), the upper bound recomputed over the grid, the
# same bytes for the same seed on 1 and 2 threads, and clear errors.
#   usage: cornell_experiment_test.sh <path to smoothbeta> <tests/data>
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <smoothbeta> <tests/data>" >&2
  exit 2
fi
BIN=$1
DATA=$2/cornell
PY=/usr/bin/python3
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-cornell.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# The strict verdict, computed here from the rectangle files with a point-in-quadrilateral test
# of its own, for both checks below.
cat >"$WORK/verdict.py" <<'PYEOF'
import math, os

def rectangles(path):
    values = [l.split() for l in open(path) if l.strip()] if os.path.exists(path) else []
    quads = [[tuple(map(float, v)) for v in values[i:i + 4]] for i in range(0, len(values), 4)]
    return [q for q in quads if not any(math.isnan(c) for p in q for c in p)]

def inside(quad, x, y):  # the sign of every edge's cross product agrees (edges count inside)
    s = [(b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
         for a, b in zip(quad, quad[1:] + quad[:1])]
    return all(v >= -1e-9 for v in s) or all(v <= 1e-9 for v in s)

def hit(data, image, x, y):
    base = os.path.join(data, "pcd%04d" % int(image))
    return (any(inside(q, x, y) for q in rectangles(base + "cpos.txt")) and
            not any(inside(q, x, y) for q in rectangles(base + "cneg.txt")))
PYEOF
export PYTHONPATH="$WORK"

ARGS=(experiment cornell --data "$DATA" --folds 2 --stride 8 --seed 4)
expect_ok "cornell" "${ARGS[@]}" --out "$WORK/a"
grep -q "cornell: fold 2 of 2" "$ERR" || fail "cornell progress: $(cat "$ERR")"
for f in hits.csv summary.csv ranking.csv precisions.csv settings.csv panels.png; do
  [ -s "$WORK/a/$f" ] || fail "cornell: no $f"
done
# 5 images, each with 10 rules of the model, 6 of the learners, 3 of the ceiling, 5 baselines and
# the upper bound.
rows=$(($(wc -l <"$WORK/a/hits.csv") - 1))
[ "$rows" -eq $((5 * 25)) ] || fail "cornell: hits.csv has $rows rows, expected 125"

"$PY" - "$WORK/a" "$DATA" <<'PYEOF' || fail "cornell: the verdicts do not match the rectangles"
import csv, os, sys
from verdict import hit as verdict
out, data = sys.argv[1], sys.argv[2]

def hit(image, x, y):
    return verdict(data, image, x, y)

bad = 0
for r in csv.DictReader(open(os.path.join(out, "hits.csv"))):
    if r["rule"] in ("baseline:uniform_object", "upper_bound"):
        continue
    x, y = float(r["col"]), float(r["row"])
    # The mean grasp and the centroid are not whole pixels: their verdict is the exact
    # point's, which the file rounds, so it is not recomputed here.
    if r["rule"] in ("baseline:mean_grasp", "baseline:centroid"):
        continue
    if hit(r["image"], x, y) != (float(r["hit"]) == 1.0):
        print("verdict differs:", r); bad += 1
for r in csv.DictReader(open(os.path.join(out, "hits.csv"))):
    if r["rule"] != "upper_bound":
        continue
    any_hit = any(hit(r["image"], c, rr) for rr in range(0, 480, 8) for c in range(0, 640, 8))
    if any_hit != (float(r["hit"]) == 1.0):
        print("upper bound differs:", r); bad += 1
summary = {r["rule"]: r for r in csv.DictReader(open(os.path.join(out, "summary.csv")))}
if summary["upper_bound"]["images"] != "5":
    print("summary:", summary["upper_bound"]); bad += 1
sys.exit(1 if bad else 0)
PYEOF

# The active protocol: 2 epochs of EI and random on each fold's training images.
expect_ok "cornell active" experiment cornell --data "$DATA" --folds 2 --stride 16 --seed 4 \
  --no-learners --epochs 2 --criteria ei,random --relearn 1 --no-plots --out "$WORK/act"
shape() {
  [ "$(head -n 1 "$1")" = "$2" ] || fail "$1: header '$(head -n 1 "$1")', expected '$2'"
  [ "$(($(wc -l <"$1") - 1))" -eq "$3" ] || fail "$1: $(($(wc -l <"$1") - 1)) rows, expected $3"
}
shape "$WORK/act/active_learning.csv" "fold,criterion,epoch,trials,successes" 8
shape "$WORK/act/active_hits.csv" "fold,criterion,set,image,row,col,hit" $((2 * 2 * 5))
shape "$WORK/act/active_summary.csv" \
  "criterion,set,hits,images,rate,standard_error,successes_during_learning" 4
"$PY" - "$WORK/act" "$DATA" <<'PYEOF' || fail "cornell active: the verdicts do not match"
import csv, os, sys
from verdict import hit
out, data = sys.argv[1], sys.argv[2]
bad = 0
for r in csv.DictReader(open(os.path.join(out, "active_hits.csv"))):
    if hit(data, r["image"], float(r["col"]), float(r["row"])) != (float(r["hit"]) == 1.0):
        print("differs:", r); bad += 1
    if int(r["row"]) % 16 or int(r["col"]) % 16:
        print("not a candidate:", r); bad += 1
for r in csv.DictReader(open(os.path.join(out, "active_learning.csv"))):
    if not 0 <= int(r["successes"]) <= int(r["trials"]):
        print("successes:", r); bad += 1
sys.exit(1 if bad else 0)
PYEOF

# Deterministic: the same seed gives the same files, on one thread and on two.
OMP_NUM_THREADS=1 expect_ok "cornell, 1 thread" "${ARGS[@]}" --no-plots --out "$WORK/b"
OMP_NUM_THREADS=2 expect_ok "cornell, 2 threads" "${ARGS[@]}" --no-plots --out "$WORK/c"
for f in hits.csv summary.csv ranking.csv precisions.csv; do
  cmp -s "$WORK/a/$f" "$WORK/b/$f" || fail "cornell: $f differs between runs"
  cmp -s "$WORK/b/$f" "$WORK/c/$f" || fail "cornell: $f differs between 1 and 2 threads"
done

expect_error "cornell without --data" "$WORK/none" "cornell needs --data" experiment cornell \
  --out "$WORK/none"
expect_error "cornell --ids" "$WORK/none" "--ids" experiment cornell --data "$DATA" --ids 100 \
  --out "$WORK/none"
expect_error "cornell --feature-set" "$WORK/none" "not a feature set" experiment cornell \
  --data "$DATA" --feature-set rgb --out "$WORK/none"
expect_error "cornell with a world option" "$WORK/none" "not the simulated world's" experiment \
  cornell --data "$DATA" --trials 3 --out "$WORK/none"

echo "cornell_experiment_test: $checks checks, $failed failed"
[ "$failed" -eq 0 ]
