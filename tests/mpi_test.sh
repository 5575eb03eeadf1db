#!/usr/bin/env bash
# fit, predict and session ask under mpirun (issue 14, item 4): with 2 ranks, smoothbeta hands
# itself over to smoothbeta-mpi, which splits the leave-one-out rows and the queries across the
# ranks; the model file, the predictions and the session's choices and file must be the
# single-process ones, byte for byte, with one report, and the commands that do not split say so.
#   usage: tests/mpi_test.sh SMOOTHBETA MPIRUN DATA_DIR
set -uo pipefail
BIN=$1
MPIRUN=$2
DATA=$3
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-mpi-test.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
failed=0
fail() {
  echo "FAIL: $*" >&2
  failed=$((failed + 1))
}
# As root (CI) Open MPI needs to be told; --oversubscribe: 2 ranks even where fewer cores.
mpi() { "$MPIRUN" -n 2 --oversubscribe --allow-run-as-root "$@"; }

# 300 trials of 6 features (3 row tiles of 128 in the leave-one-out loss: 2 for rank 0, 1 for
# rank 1) and 50 queries, from a fixed seed.
/usr/bin/python3 - "$WORK" <<'PYEOF'
import sys
import numpy as np
work = sys.argv[1]
rng = np.random.default_rng(5)
x = rng.uniform(-1, 1, size=(300, 6))
s = (x[:, 0] + 0.5 * x[:, 1] ** 2 + 0.3 * rng.normal(size=300) > 0.2).astype(int)
head = ",".join("f%d" % k for k in range(6))
np.savetxt(work + "/train.csv", np.column_stack([x, s, 1 - s]), delimiter=",",
           header=head + ",successes,failures", comments="", fmt=["%.6f"] * 6 + ["%d", "%d"])
np.savetxt(work + "/query.csv", rng.uniform(-1, 1, size=(50, 6)), delimiter=",", header=head,
           comments="", fmt="%.6f")
PYEOF

for search in exact staged; do
  extra=()
  [ "$search" = staged ] && extra=(--warm-start 100 --held-out 200)
  "$BIN" fit --data "$WORK/train.csv" --model "$WORK/one_$search.sbm" --search "$search" \
    "${extra[@]}" >"$WORK/one.txt" || fail "fit --search $search on one process"
  mpi "$BIN" fit --data "$WORK/train.csv" --model "$WORK/two_$search.sbm" --search "$search" \
    "${extra[@]}" >"$WORK/two.txt" 2>"$WORK/two.err" || fail "fit --search $search on 2 ranks: $(cat "$WORK/two.err")"
  cmp -s "$WORK/one_$search.sbm" "$WORK/two_$search.sbm" ||
    fail "fit --search $search: the model of 2 ranks differs from one process's"
  # One report (rank 0's), the same as one process's but for the file name.
  diff <(sed "s/one_$search/X/" "$WORK/one.txt") <(sed "s/two_$search/X/" "$WORK/two.txt") >/dev/null ||
    fail "fit --search $search: the reports differ: $(cat "$WORK/two.txt")"
done
"$BIN" predict --model "$WORK/one_exact.sbm" --data "$WORK/query.csv" --out "$WORK/one.csv" >/dev/null ||
  fail "predict on one process"
mpi "$BIN" predict --model "$WORK/one_exact.sbm" --data "$WORK/query.csv" --out "$WORK/two.csv" >/dev/null 2>&1 ||
  fail "predict on 2 ranks"
cmp -s "$WORK/one.csv" "$WORK/two.csv" || fail "predict: 2 ranks differ from one process"
# The other ranks leave no files behind.
ls /tmp/smoothbeta-mpi-rank* >/dev/null 2>&1 && fail "scratch files of other ranks left in /tmp"

# session ask: a session on the 300 trials whose next ask relearns (20 trials told since), asked
# for 3 candidates of the 50 queries by one process and by 2 ranks, on two copies of one file:
# the same choices and the same file afterwards (the relearned precisions, the reservations).
"$BIN" session init --db "$WORK/a.db" --model "$WORK/one_exact.sbm" --relearn 20 --seed 3 \
  >/dev/null || fail "session init"
tail -n 20 "$WORK/query.csv" | while IFS=, read -r f0 f1 f2 f3 f4 f5; do
  "$BIN" session tell --db "$WORK/a.db" --features "$f0,$f1,$f2,$f3,$f4,$f5" \
    $( [ "${f0#-}" = "$f0" ] && echo --success || echo --failure ) >/dev/null || fail "session tell"
done
cp "$WORK/a.db" "$WORK/b.db"
"$BIN" session ask --db "$WORK/a.db" --pool "$WORK/query.csv" --count 3 --out "$WORK/ask_one.csv" ||
  fail "session ask on one process"
mpi "$BIN" session ask --db "$WORK/b.db" --pool "$WORK/query.csv" --count 3 \
  --out "$WORK/ask_two.csv" 2>"$WORK/two.err" || fail "session ask on 2 ranks: $(cat "$WORK/two.err")"
cmp -s "$WORK/ask_one.csv" "$WORK/ask_two.csv" ||
  fail "session ask: 2 ranks chose otherwise: $(cat "$WORK/ask_one.csv") / $(cat "$WORK/ask_two.csv")"
for db in a b; do
  "$BIN" session status --db "$WORK/$db.db" >"$WORK/status_$db.txt" || fail "session status of $db.db"
done
grep -q '"pending": 3,' "$WORK/status_a.txt" && grep -q '"searched_at": 320,' "$WORK/status_a.txt" ||
  fail "session ask on one process did not reserve 3 and relearn: $(cat "$WORK/status_a.txt")"
cmp -s "$WORK/status_a.txt" "$WORK/status_b.txt" ||
  fail "session ask: the file of 2 ranks differs: $(diff "$WORK/status_a.txt" "$WORK/status_b.txt")"
# A rank that fails ends the job, and nothing is reserved.
before=$("$BIN" session status --db "$WORK/b.db")
mpi "$BIN" session ask --db "$WORK/b.db" --pool "$WORK/missing.csv" >"$WORK/out" 2>"$WORK/err"
[ $? -ne 0 ] || fail "session ask of a missing pool under mpirun succeeded"
grep -q "missing.csv" "$WORK/err" || fail "session ask of a missing pool: $(cat "$WORK/err")"
[ "$before" = "$("$BIN" session status --db "$WORK/b.db")" ] ||
  fail "a failed session ask under mpirun changed the session"

# What does not split is refused, once, with exit status 2.
mpi "$BIN" info --model "$WORK/one_exact.sbm" >"$WORK/out" 2>"$WORK/err"
[ $? -ne 0 ] || fail "info under mpirun succeeded"
[ "$(grep -c "smoothbeta: error: under mpirun only fit, predict and session ask run" "$WORK/err")" -eq 1 ] ||
  fail "info under mpirun: expected one error line, got: $(cat "$WORK/err")"
[ -s "$WORK/out" ] && fail "info under mpirun printed: $(cat "$WORK/out")"

if [ "$failed" -gt 0 ]; then
  echo "mpi_test: $failed failure(s)" >&2
  exit 1
fi
echo "mpi_test: all checks passed"
