#!/usr/bin/env bash
# The core model's numbers in docs/RESULTS.md, through the command line:
#  1. the posterior with BKP's precisions against BKP's own (tests/peers/bkp);
#  2. the learned leave-one-out loss against BKP's;
#  3. held-out Brier score on 8x8 digits (3 against 8, 64 features), against the prior's.
#   usage: experiments/core_checks.sh [path to smoothbeta]   (default build/bin/smoothbeta)
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEER=$ROOT/tests/peers/bkp
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
PY=/usr/bin/python3

precision=$(awk '$1 == "precision" { print $2 }' "$PEER/peer2d.bkp_fit.txt")
bkp_loss=$(awk '$1 == "loss" { print $2 }' "$PEER/peer2d.bkp_fit.txt")
"$BIN" fit --data "$PEER/peer2d.train.csv" --model "$WORK/given.sbm" --precision "$precision" >/dev/null
"$BIN" predict --model "$WORK/given.sbm" --data "$PEER/peer2d.query.csv" --out "$WORK/given.csv" >/dev/null
$PY - "$WORK/given.csv" "$PEER/peer2d.bkp_posterior.csv" <<'PY'
import csv, sys
ours = list(csv.DictReader(open(sys.argv[1])))
bkp = list(csv.DictReader(open(sys.argv[2])))
worst = max(abs(float(o[k]) - float(b[k])) / abs(float(b[k])) for o, b in zip(ours, bkp) for k in ("alpha", "beta", "mean"))
print(f"1. posterior at BKP's precisions, {len(bkp)} query points: largest relative difference {worst:.2g}")
PY

for restarts in 0 4; do
  "$BIN" fit --data "$PEER/peer2d.train.csv" --model "$WORK/learned.sbm" --restarts "$restarts" >/dev/null
  $PY - "$BIN" "$WORK/learned.sbm" "$bkp_loss" "$restarts" <<'PY'
import json, subprocess, sys
info = json.loads(subprocess.run([sys.argv[1], "info", "--model", sys.argv[2]], capture_output=True, text=True, check=True).stdout)
print(f"2. learned, {sys.argv[4]} extra starts: loss {info['loss']:.16g}, BKP {float(sys.argv[3]):.16g}, ours - BKP = {info['loss'] - float(sys.argv[3]):.3g}; "
      f"precision {', '.join(f'{w:.6g}' for w in info['precision'])}")
PY
done

$PY - "$ROOT/tests/data/digits_3_8.csv" "$WORK" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
header, rows = lines[0], lines[1:]
# Even rows train, odd rows test, as in tests/bandwidth_test.cpp.
open(f"{sys.argv[2]}/train.csv", "w").write("\n".join([header] + rows[0::2]) + "\n")
open(f"{sys.argv[2]}/test.csv", "w").write("\n".join([header] + rows[1::2]) + "\n")
PY
"$BIN" fit --data "$WORK/train.csv" --model "$WORK/digits.sbm" >"$WORK/fit.txt"
"$BIN" predict --model "$WORK/digits.sbm" --data "$WORK/test.csv" --out "$WORK/digits.csv" >/dev/null
$PY - "$WORK/test.csv" "$WORK/digits.csv" "$WORK/fit.txt" <<'PY'
import csv, sys
truth = [float(r["successes"]) for r in csv.DictReader(open(sys.argv[1]))]
mean = [float(r["mean"]) for r in csv.DictReader(open(sys.argv[2]))]
brier = sum((m - t) ** 2 for m, t in zip(mean, truth)) / len(truth)
prior = sum((0.5 - t) ** 2 for t in truth) / len(truth)
wrong = sum((m > 0.5) != (t > 0.5) for m, t in zip(mean, truth))
first = open(sys.argv[3]).readline().strip()
print(f"3. digits 3 vs 8, {len(truth)} held-out images: Brier {brier:.4f} (prior {prior:.4f}), "
      f"{wrong} misclassified at 0.5\n   fit: {first}")
PY
