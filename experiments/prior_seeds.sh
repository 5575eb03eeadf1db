#!/usr/bin/env bash
# The grasping experiments with a learned and an adaptive prior (issue 15, item 5), beside the
# paper's fixed prior: Table 2 (experiments/table2_seeds.sh, grasp-active) and Table 3
# (experiments/table3_seeds.sh, grasp-transfer) with PRIOR=learned and PRIOR=adaptive, at every
# other default of docs/RESULTS.md, then experiments/prior_comparison.py against the committed
# fixed-prior rows of docs/results/ (the same seeds: the same views, bootstrap and outcome draws).
#   usage: experiments/prior_seeds.sh [path to smoothbeta] [Table 2 seeds] [Table 3 seeds]
#          [out dir] [where the comparison is written]
#          (defaults: build/bin/smoothbeta, 5, 3, out/prior_seeds, docs/results/priors)
# Environment: OBJECTS for Table 2 (default: "martini_glass mug": the object the paper tabulates,
# and the other of docs/RESULTS.md's objects where the silhouette's centroid is far from the
# upper bound).
# Finished runs are not run again (as in the two scripts it runs).
set -euo pipefail
BIN=${1:-build/bin/smoothbeta}
SEEDS2=${2:-5}
SEEDS3=${3:-3}
OUT=${4:-out/prior_seeds}
WRITE=${5:-docs/results/priors}
HERE=$(cd "$(dirname "$0")" && pwd)
for prior in learned adaptive; do
  PRIOR=$prior OBJECTS=${OBJECTS:-martini_glass mug} \
    "$HERE/table2_seeds.sh" "$BIN" "$SEEDS2" "$OUT/table2_$prior"
  /usr/bin/python3 "$HERE/near_misses.py" "$OUT/table2_$prior" >"$OUT/table2_$prior/near_misses.csv"
  PRIOR=$prior "$HERE/table3_seeds.sh" "$BIN" "$SEEDS3" "$OUT/transfer_$prior"
done
/usr/bin/python3 "$HERE/prior_comparison.py" "$OUT" --write "$WRITE"
