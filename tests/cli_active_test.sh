#!/usr/bin/env bash
# End-to-end checks of `smoothbeta score` and `smoothbeta select` (Eq. 11): outputs recomputed
# in Python from the posterior that `predict` reports, and every bad input a clear error.
#   usage: cli_active_test.sh <path to smoothbeta> <tests/data folder>
# Prints every check that failed and exits non-zero if any did.
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <smoothbeta> <tests/data folder>" >&2
  exit 2
fi
BIN=$1
DATA=$2
PY=/usr/bin/python3
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-active.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

MODEL=$WORK/model.sbm
POOL=$WORK/pool.csv
# A pool of 41 points on a line through the data, columns in another order than the model's.
"$PY" - "$POOL" <<'PYEOF'
import sys
with open(sys.argv[1], "w") as f:
    f.write("id,v,u\n")
    for i in range(41):
        f.write(f"{i},{i / 40:.6f},{1 - i / 40:.6f}\n")
PYEOF
expect_ok "fit" fit --data "$DATA/cli_train.csv" --model "$MODEL" --precision 6,2
expect_ok "predict on the pool" predict --model "$MODEL" --data "$POOL" --out "$WORK/pred.csv"

# --- score: alpha and beta are predict's, the score its criterion's formula -------------------
for criterion in variance ei ei-extreme mean random ucb:0.9 entropy; do
  expect_ok "score $criterion" score --model "$MODEL" --pool "$POOL" --criterion "$criterion" \
    --out "$WORK/score.csv"
  "$PY" - "$WORK/pred.csv" "$WORK/score.csv" "$criterion" <<'PYEOF' || fail "score $criterion: values differ from the formula"
import csv, math, sys
pred = list(csv.DictReader(open(sys.argv[1])))
score = list(csv.DictReader(open(sys.argv[2])))
name = sys.argv[3]
assert list(score[0].keys()) == ["alpha", "beta", "score"], score[0].keys()
assert len(score) == len(pred) == 41
def lbeta(a, b):
    return math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b)
def digamma(x):  # asymptotic series after shifting x above 6
    r = 0.0
    while x < 6:
        r -= 1 / x; x += 1
    return r + math.log(x) - 1 / (2 * x) - 1 / (12 * x**2) + 1 / (120 * x**4) - 1 / (252 * x**6)
for p, s in zip(pred, score):
    a, b = float(p["alpha"]), float(p["beta"])
    assert abs(float(s["alpha"]) - a) <= 1e-12 * a and abs(float(s["beta"]) - b) <= 1e-12 * b
    m, v = a / (a + b), a * b / ((a + b) ** 2 * (a + b + 1))
    if name == "ucb:0.9":
        # the 0.9 quantile q: the Beta CDF at q, integrated here by Simpson's rule, is 0.9
        q = float(s["score"]); n = 4000
        f = lambda t: math.exp((a - 1) * math.log(t) + (b - 1) * math.log(1 - t) - lbeta(a, b)) if 0 < t < 1 else 0.0
        h = q / n
        cdf = h / 3 * sum((1 if k in (0, n) else 4 if k % 2 else 2) * f(k * h) for k in range(n + 1))
        assert abs(cdf - 0.9) < 1e-4, (a, b, q, cdf)
        continue
    expected = {"variance": v, "ei": m * v, "ei-extreme": abs(m - 0.5) * v, "mean": m, "random": 0.0,
                "entropy": lbeta(a, b) - (a - 1) * digamma(a) - (b - 1) * digamma(b) + (a + b - 2) * digamma(a + b)}[name]
    assert abs(float(s["score"]) - expected) <= 1e-9 * max(1.0, abs(expected)), (name, a, b, s["score"], expected)
PYEOF
done

# --- select: the argmax of score's column; batches of distinct rows ------------------------------
expect_ok "score ei" score --model "$MODEL" --pool "$POOL" --criterion ei --out "$WORK/score.csv"
expect_ok "select ei" select --model "$MODEL" --pool "$POOL" --criterion ei --out "$WORK/sel.csv"
grep -q "chose 1 point of 41" "$OUT" || fail "select summary: $(cat "$OUT")"
"$PY" - "$WORK/score.csv" "$WORK/sel.csv" <<'PYEOF' || fail "select ei is not the argmax of score ei"
import csv, sys
scores = [float(r["score"]) for r in csv.DictReader(open(sys.argv[1]))]
sel = list(csv.DictReader(open(sys.argv[2])))
assert list(sel[0].keys()) == ["index", "score"] and len(sel) == 1
i = int(float(sel[0]["index"]))
assert scores[i] == max(scores) and float(sel[0]["score"]) == scores[i], (i, scores[i], max(scores))
PYEOF
for batch in greedy top; do
  expect_ok "select --batch $batch" select --model "$MODEL" --pool "$POOL" --criterion variance \
    --count 7 --batch "$batch" --seed 5 --out "$WORK/sel_$batch.csv"
  "$PY" -c 'import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
idx = [int(float(r["index"])) for r in rows]
assert len(idx) == 7 and len(set(idx)) == 7 and all(0 <= i < 41 for i in idx)' "$WORK/sel_$batch.csv" ||
    fail "select --batch $batch: not 7 distinct pool rows"
done
[ "$(sed -n 2p "$WORK/sel_greedy.csv")" = "$(sed -n 2p "$WORK/sel_top.csv")" ] ||
  fail "greedy and top batches start with different points"
expect_ok "select random" select --model "$MODEL" --pool "$POOL" --criterion random --count 41 \
  --seed 9 --out "$WORK/sel_random.csv"
expect_ok "select random again" select --model "$MODEL" --pool "$POOL" --criterion random \
  --count 41 --seed 9 --out "$WORK/sel_random2.csv"
cmp -s "$WORK/sel_random.csv" "$WORK/sel_random2.csv" || fail "select random is not seeded"

# --- bad inputs --------------------------------------------------------------------------------
printf 'u,id\n0,1\n' >"$WORK/pool_no_v.csv"
printf 'u,v\n' >"$WORK/pool_empty.csv"
S=$WORK/s.csv
sel_args=(select --model "$MODEL" --pool "$POOL" --out "$S")
expect_error "unknown criterion" "$S" "--criterion: unknown criterion 'best'" "${sel_args[@]}" --criterion best
expect_error "ucb level" "$S" "ucb:2" "${sel_args[@]}" --criterion ucb:2
expect_error "missing criterion" "$S" "--criterion is required" "${sel_args[@]}"
expect_error "--count 0" "$S" "--count" "${sel_args[@]}" --criterion ei --count 0
expect_error "--count too large" "$S" "more than the 41 points" "${sel_args[@]}" --criterion ei --count 42
expect_error "--batch" "$S" "--batch" "${sel_args[@]}" --criterion ei --batch best
expect_error "--seed -1" "$S" "--seed" "${sel_args[@]}" --criterion ei --seed -1
expect_error "pool lacks a feature" "$S" "no column named 'v'" \
  select --model "$MODEL" --pool "$WORK/pool_no_v.csv" --criterion ei --out "$S"
expect_error "empty pool" "$S" "no rows" \
  select --model "$MODEL" --pool "$WORK/pool_empty.csv" --criterion ei --out "$S"
expect_error "missing pool" "$S" "cannot open" \
  score --model "$MODEL" --pool "$WORK/none.csv" --criterion ei --out "$S"
expect_error "missing model" "$S" "cannot open" \
  score --model "$WORK/none.sbm" --pool "$POOL" --criterion ei --out "$S"
expect_error "score out folder missing" "$WORK/no/s.csv" "does not exist" \
  score --model "$MODEL" --pool "$POOL" --criterion ei --out "$WORK/no/s.csv"

if [ "$failed" -ne 0 ]; then
  echo "cli_active_test: $failed checks failed ($checks runs of smoothbeta)" >&2
  exit 1
fi
echo "cli_active_test: all checks passed ($checks runs of smoothbeta)"
