#!/usr/bin/env bash
# The precision search against the number of trials (docs/SCALING.md, issue 14): the whole
# `smoothbeta fit` command, exact and staged, its wall time and peak memory, and the staged
# result's loss against the exact search's. The data: n trials of d = 151 features uniform in
# [0, 1], one Bernoulli outcome each whose log-odds are 1.5 sum_{k<12} sin(4 x_k + k) (12
# relevant features, the shape of bench/bench_data.hpp; numpy's generator, seed 3).
#   usage: bench/scaling.sh [BUILD_DIR] [sizes]   (defaults: build, "550 2000 5000 10000 100000")
# Environment: EXACT_MAX (default 10000): the largest n the exact search runs on (it took
# 6 minutes at 10,000 on 2 cores); EXACT_LOSS_MAX (default 100000): the largest n whose exact
# leave-one-out loss at the staged precisions is computed (`fit --precision`, one evaluation).
# MPI_SIZES (default "3000:exact 20000:staged"): the fits timed on 1 process and on 2 MPI ranks,
# one thread each, when smoothbeta-mpi and mpirun are there; MPI_SESSION (default "3000:20000",
# trials:pool rows): the same for a session's ask that relearns.
set -euo pipefail
BUILD=${1:-build}
SIZES=${2:-550 2000 5000 10000 100000}
BIN=$BUILD/bin/smoothbeta
PY=/usr/bin/python3
EXACT_MAX=${EXACT_MAX:-10000}
EXACT_LOSS_MAX=${EXACT_LOSS_MAX:-100000}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-scaling.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

# model_loss MODEL: the loss its file records (info), to 6 significant digits.
model_loss() {
  "$BIN" info --model "$1" | "$PY" -c 'import json, sys; print("%.6g" % json.load(sys.stdin)["loss"])'
}
# run_fit MODEL ARGS...: one fit into MODEL; prints "seconds peak_MB loss".
run_fit() {
  local model=$1
  shift
  /usr/bin/time -f "%e %M" -o "$WORK/time" "$BIN" fit --model "$model" "$@" >"$WORK/report"
  echo "$(cut -d' ' -f1 "$WORK/time") $(($(cut -d' ' -f2 "$WORK/time") / 1024)) $(model_loss "$model")"
}

echo "| n | exact: time (s) | exact: peak (MB) | exact loss | staged: time (s) | staged: peak (MB) | staged: its reported loss (rows) | staged precisions' exact loss | against the exact search |"
echo "|---|---|---|---|---|---|---|---|---|"
# make_data N: the data set of N trials in $WORK/data.csv.
make_data() {
  "$PY" - "$1" "$WORK/data.csv" <<'PYEOF'
import sys
import numpy as np
n, path = int(sys.argv[1]), sys.argv[2]
rng = np.random.default_rng(3)
x = rng.uniform(size=(n, 151))
z = sum(np.sin(4 * x[:, k] + k) for k in range(12))
s = (rng.uniform(size=n) < 1 / (1 + np.exp(-1.5 * z))).astype(int)
header = ",".join("x%d" % k for k in range(151)) + ",successes,failures"
np.savetxt(path, np.column_stack([x, s, 1 - s]), delimiter=",", header=header, comments="",
           fmt=["%.6f"] * 151 + ["%d", "%d"])
PYEOF
}
for n in $SIZES; do
  make_data "$n"
  exact="- - -"
  [ "$n" -le "$EXACT_MAX" ] && exact=$(run_fit "$WORK/exact.sbm" --data "$WORK/data.csv" --search exact)
  staged=$(run_fit "$WORK/staged.sbm" --data "$WORK/data.csv" --search staged)
  rows=$(sed -n 's/.*the loss over \([0-9]*\) trials.*/\1/p' "$WORK/report")
  staged_exact=-
  if [ "$n" -le "$EXACT_LOSS_MAX" ]; then
    # The exact loss at the staged precisions: fit with them given computes it (all rows).
    precision=$("$BIN" info --model "$WORK/staged.sbm" |
      "$PY" -c 'import json, sys; print(",".join(repr(w) for w in json.load(sys.stdin)["precision"]))')
    "$BIN" fit --data "$WORK/data.csv" --model "$WORK/given.sbm" --precision "$precision" >/dev/null
    staged_exact=$(model_loss "$WORK/given.sbm")
  fi
  read -r et em el <<<"$exact"
  read -r st sm sl <<<"$staged"
  ratio=-
  [ "$el" != "-" ] && [ "$staged_exact" != "-" ] &&
    ratio=$("$PY" -c "print('%+.2f %%' % (100 * ($staged_exact / $el - 1)))")
  echo "| $n | $et | $em | $el | $st | $sm | $sl ($rows) | $staged_exact | $ratio |"
done
echo
if [ -x "$BUILD/bin/smoothbeta-mpi" ] && command -v mpirun >/dev/null; then
  echo "| n, search | 1 process, 1 thread: time (s) | 2 MPI ranks, 1 thread each: time (s) | speed-up | the same model file |"
  echo "|---|---|---|---|---|"
  for item in ${MPI_SIZES:-3000:exact 20000:staged}; do
    n=${item%%:*}
    search=${item##*:}
    make_data "$n"
    one=$(OMP_NUM_THREADS=1 run_fit "$WORK/one.sbm" --data "$WORK/data.csv" --search "$search" | cut -d' ' -f1)
    /usr/bin/time -f "%e" -o "$WORK/time" env OMP_NUM_THREADS=1 mpirun -n 2 --oversubscribe \
      --allow-run-as-root -x OMP_NUM_THREADS "$BIN" fit --model "$WORK/two.sbm" \
      --data "$WORK/data.csv" --search "$search" >/dev/null
    two=$(cat "$WORK/time")
    same=no
    cmp -s "$WORK/one.sbm" "$WORK/two.sbm" && same=yes
    echo "| $n, $search | $one | $two | $("$PY" -c "print('%.2f' % ($one / $two))") | $same |"
  done
  echo
  # session ask on a session of n trials whose next ask relearns (one trial told since the
  # last search), choosing 3 of a pool of m rows: the relearning and the pool's posterior split.
  echo "| session ask: trials n, pool rows m | 1 process, 1 thread: time (s) | 2 MPI ranks, 1 thread each: time (s) | speed-up | the same choices and file |"
  echo "|---|---|---|---|---|"
  for item in ${MPI_SESSION:-3000:20000}; do
    n=${item%%:*}
    m=${item##*:}
    make_data "$n"
    "$PY" - "$m" "$WORK/pool.csv" <<'PYEOF'
import sys
import numpy as np
m, path = int(sys.argv[1]), sys.argv[2]
x = np.random.default_rng(4).uniform(size=(m, 151))
np.savetxt(path, x, delimiter=",", header=",".join("x%d" % k for k in range(151)), comments="",
           fmt="%.6f")
PYEOF
    "$BIN" fit --data "$WORK/data.csv" --model "$WORK/start.sbm" \
      --precision "$("$PY" -c 'print(",".join(["0.5"] * 151))')" >/dev/null
    rm -f "$WORK/one.db" "$WORK/two.db"
    "$BIN" session init --db "$WORK/one.db" --model "$WORK/start.sbm" --relearn 1 >/dev/null
    "$BIN" session tell --db "$WORK/one.db" --success \
      --features "$(sed -n 2p "$WORK/pool.csv")" >/dev/null
    cp "$WORK/one.db" "$WORK/two.db"
    /usr/bin/time -f "%e" -o "$WORK/time" env OMP_NUM_THREADS=1 "$BIN" session ask \
      --db "$WORK/one.db" --pool "$WORK/pool.csv" --count 3 >"$WORK/one.csv"
    one=$(cat "$WORK/time")
    /usr/bin/time -f "%e" -o "$WORK/time" env OMP_NUM_THREADS=1 mpirun -n 2 --oversubscribe \
      --allow-run-as-root -x OMP_NUM_THREADS "$BIN" session ask --db "$WORK/two.db" \
      --pool "$WORK/pool.csv" --count 3 >"$WORK/two.csv"
    two=$(cat "$WORK/time")
    same=no
    cmp -s "$WORK/one.csv" "$WORK/two.csv" &&
      cmp -s <("$BIN" session status --db "$WORK/one.db") <("$BIN" session status --db "$WORK/two.db") &&
      same=yes
    echo "| $n, $m | $one | $two | $("$PY" -c "print('%.2f' % ($one / $two))") | $same |"
  done
  echo
fi
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; one run each"
