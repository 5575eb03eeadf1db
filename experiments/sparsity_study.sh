#!/usr/bin/env bash
# How often the leave-one-out search (Sec. 3.3) switches off exactly the features that do not
# matter. For each data seed: 400 single trials in [-1, 1]^10 whose success probability
# 1 / (1 + exp(-(6 x0 - 4 x1^2 + 1))) depends on x0 and x1 only; `smoothbeta fit` with the
# default start and with 4 extra random starts; one line per fit with the active features, and
# the loss at the best point that uses x0 and x1 alone (learned on those two columns, then
# evaluated on all ten with the other precisions 0), to see whether the loss itself prefers a
# noise feature.
#   usage: experiments/sparsity_study.sh [path to smoothbeta] [seeds]   (defaults: build/bin, 8)
# Environment: RESTARTS="0 4" (the restart counts to try), LOSS=least-squares or pseudo-likelihood.
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS=${2:-8}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

for seed in $(seq 1 "$SEEDS"); do
  /usr/bin/python3 - "$seed" >"$WORK/train.csv" <<'PY'
import math, random, sys
rng = random.Random(int(sys.argv[1]))
print(",".join([f"x{k}" for k in range(10)] + ["successes", "failures"]))
for _ in range(400):
    x = [rng.uniform(-1.0, 1.0) for _ in range(10)]
    p = 1.0 / (1.0 + math.exp(-(6.0 * x[0] - 4.0 * x[1] ** 2 + 1.0)))
    s = 1 if rng.random() < p else 0
    print(",".join(f"{v:.17g}" for v in x) + f",{s},{1 - s}")
PY
  cut -d, -f1,2,11,12 "$WORK/train.csv" >"$WORK/two.csv"
  "$BIN" fit --data "$WORK/two.csv" --model "$WORK/two.sbm" --loss "${LOSS:-least-squares}" >/dev/null
  two=$("$BIN" info --model "$WORK/two.sbm" | /usr/bin/python3 -c 'import json, sys
print(",".join(repr(w) for w in json.load(sys.stdin)["precision"]))')
  "$BIN" fit --data "$WORK/train.csv" --model "$WORK/oracle.sbm" --loss "${LOSS:-least-squares}" \
    --precision "$two,0,0,0,0,0,0,0,0" >/dev/null
  oracle=$("$BIN" info --model "$WORK/oracle.sbm" | /usr/bin/python3 -c 'import json, sys
print(json.load(sys.stdin)["loss"])')
  for restarts in ${RESTARTS:-0 4}; do
    "$BIN" fit --data "$WORK/train.csv" --model "$WORK/m.sbm" --restarts "$restarts" --seed 1 --loss "${LOSS:-least-squares}" \
      >"$WORK/fit.txt"
    /usr/bin/python3 - "$WORK/m.sbm" "$seed" "$restarts" "$BIN" "$oracle" <<'PY'
import json, subprocess, sys
info = json.loads(subprocess.run([sys.argv[4], "info", "--model", sys.argv[1]],
                                 capture_output=True, text=True, check=True).stdout)
w = dict(zip(info["features"], info["precision"]))
relevant = min(w["x0"], w["x1"])
noise = {k: v for k, v in w.items() if k not in ("x0", "x1") and v > 0}
worst = max(noise.values(), default=0.0)
print(f"seed {sys.argv[2]} restarts {sys.argv[3]}: loss {info['loss']:.6f} "
      f"(x0, x1 alone: {float(sys.argv[5]):.6f})  "
      f"x0 {w['x0']:.3g}  x1 {w['x1']:.3g}  noise features on: {len(noise)}"
      + (f" (largest {worst:.3g} = {worst / relevant:.2g} of the smaller relevant)"
         if noise and relevant > 0 else "")
      + ("" if relevant > 0 else "  RELEVANT FEATURE SWITCHED OFF"))
PY
  done
done
