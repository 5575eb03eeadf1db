#!/usr/bin/env bash
# End-to-end checks of the smoothbeta command line.
#   usage: cli_test.sh <path to smoothbeta> <tests/data folder>
# Prints every check that failed and exits non-zero if any did.
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <smoothbeta> <tests/data folder>" >&2
  exit 2
fi
BIN=$1
DATA=$2
PY=/usr/bin/python3  # Debian's interpreter: the one first on PATH may lack the json module
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-cli.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# json_check FILE PYTHON-EXPRESSION: the expression, over the parsed JSON `j`, must be true.
json_check() {
  "$PY" -c 'import json, sys
j = json.load(open(sys.argv[1]))
sys.exit(0 if eval(sys.argv[2]) else 1)' "$1" "$2" || fail "info JSON: not true: $2"
}

TRAIN=$DATA/cli_train.csv
QUERY=$DATA/cli_query.csv
MODEL=$WORK/model.sbm
PRED=$WORK/pred.csv
HEADER=alpha,beta,mean,variance,lower,upper

# --- help and version ------------------------------------------------------------------------
for sub in "" fit predict info; do
  # shellcheck disable=SC2086  # "" must vanish for the tool's own help
  expect_ok "help of '$sub'" $sub --help
  grep -q "Usage:" "$OUT" || fail "help of '$sub' prints no usage"
done
expect_ok "--version" --version

# --- fit, info, predict on the committed data --------------------------------------------------
expect_ok "fit" fit --data "$TRAIN" --model "$MODEL" --seed 3 --restarts 1
[ -s "$MODEL" ] || fail "fit wrote no model"
grep -q "loss" "$OUT" || fail "fit summary names no loss: $(cat "$OUT")"
grep -q "saved" "$OUT" || fail "fit summary does not say where the model went"

# The staged search (issue 14) on the 40 committed trials: stages on 20 and 25 of them.
expect_ok "fit --search staged" fit --data "$TRAIN" --model "$WORK/staged.sbm" --search staged \
  --warm-start 20 --held-out 25
grep -q "staged: started on 20 trials, refined on 25 held-out rows" "$OUT" ||
  fail "fit --search staged does not say what it did: $(cat "$OUT")"
expect_ok "fit --search exact" fit --data "$TRAIN" --model "$WORK/exact.sbm" --search exact
grep -q "staged" "$OUT" && fail "fit --search exact reports a staged search: $(cat "$OUT")"

expect_ok "info" info --model "$MODEL"
cp "$OUT" "$WORK/info.json"
json_check "$WORK/info.json" 'j["features"] == ["u", "v"]'
json_check "$WORK/info.json" 'len(j["precision"]) == 2 and all(w >= 0 for w in j["precision"])'
json_check "$WORK/info.json" 'j["alpha0"] == 1 and j["beta0"] == 1'
json_check "$WORK/info.json" 'j["trials"] == 40'
json_check "$WORK/info.json" 'isinstance(j["loss"], float) and j["loss"] >= 0'
json_check "$WORK/info.json" 'j["loss_name"] == "least-squares" and j["learned"] is True'
json_check "$WORK/info.json" 'j["prior_mode"] == "fixed" and j["count_weight"] == 1'

# A learned prior (issue 15): alpha0 and beta0 learned with the precisions, a lower loss than the
# fixed Be(1, 1) of the same search, and info says so.
expect_ok "fit --prior learned" fit --data "$TRAIN" --model "$WORK/learned.sbm" --prior learned \
  --seed 3 --restarts 1
grep -q "learned prior" "$OUT" || fail "fit --prior learned does not report its prior: $(cat "$OUT")"
expect_ok "info (learned prior)" info --model "$WORK/learned.sbm"
cp "$OUT" "$WORK/learned.json"
json_check "$WORK/learned.json" 'j["prior_mode"] == "learned" and (j["alpha0"], j["beta0"]) != (1, 1)'
json_check "$WORK/learned.json" 'j["format_version"] == 4 and j["count_weight"] == 1'
"$PY" -c 'import json, sys; a, b = (json.load(open(f))["loss"] for f in sys.argv[1:]); assert b < a, (a, b)' \
  "$WORK/info.json" "$WORK/learned.json" || fail "the learned prior did not lower the loss"
# The adaptive prior: info shows its regression, on the features the kernel keeps.
expect_ok "fit --prior adaptive" fit --data "$TRAIN" --model "$WORK/adaptive.sbm" --prior adaptive
grep -q "adaptive prior of strength" "$OUT" || fail "fit --prior adaptive does not say so: $(cat "$OUT")"
expect_ok "info (adaptive prior)" info --model "$WORK/adaptive.sbm"
cp "$OUT" "$WORK/adaptive.json"
json_check "$WORK/adaptive.json" 'j["prior_mode"] == "adaptive" and j["adaptive_prior"]["strength"] > 0'
json_check "$WORK/adaptive.json" 'set(j["adaptive_prior"]["features"]) <= set(j["active_features"])'
json_check "$WORK/adaptive.json" 'len(j["adaptive_prior"]["coefficients"]) == 1'
json_check "$WORK/adaptive.json" 'j["adaptive_prior"]["reach"] > 0 and len(j["adaptive_prior"]["base"]) == 2 and j["adaptive_prior"]["reference_rows"] == j["trials"]'
expect_ok "predict (adaptive prior)" predict --model "$WORK/adaptive.sbm" --data "$QUERY" --out "$WORK/adaptive.csv"
expect_ok "fit --min-strength" fit --data "$TRAIN" --model "$WORK/strong.sbm" --prior adaptive --min-strength 50
expect_ok "info (strong adaptive prior)" info --model "$WORK/strong.sbm"
cp "$OUT" "$WORK/strong.json"
json_check "$WORK/strong.json" 'j["adaptive_prior"]["strength"] >= 50 * (1 - 1e-12)'
expect_error "fit --min-strength without --prior adaptive" "$WORK/out.sbm" "add --prior adaptive" \
  fit --data "$TRAIN" --model "$WORK/out.sbm" --min-strength 2
expect_error "fit --min-strength 0" "$WORK/out.sbm" "--min-strength" \
  fit --data "$TRAIN" --model "$WORK/out.sbm" --prior adaptive --min-strength 0
expect_ok "fit --balance-classes" fit --data "$TRAIN" --model "$WORK/balanced.sbm" --balance-classes
grep -q "class-balanced least-squares loss" "$OUT" || fail "fit --balance-classes does not say so: $(cat "$OUT")"
expect_error "fit --balance-classes --precision" "$WORK/out.sbm" "leave out --precision" \
  fit --data "$TRAIN" --model "$WORK/out.sbm" --balance-classes --precision 1,1

expect_ok "predict" predict --model "$MODEL" --data "$QUERY" --out "$PRED" --level 0.9
[ "$(head -n 1 "$PRED")" = "$HEADER" ] || fail "predict header is '$(head -n 1 "$PRED")'"
[ "$(wc -l <"$PRED")" -eq 7 ] || fail "predict wrote $(wc -l <"$PRED") lines, expected 1 + 6"
"$PY" - "$PRED" <<'EOF' || fail "predictions are not consistent Beta summaries"
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    a, b, m, v, lo, hi = (float(r[k]) for k in ("alpha", "beta", "mean", "variance", "lower", "upper"))
    assert a >= 1 and b >= 1, r                      # the prior plus non-negative counts
    assert abs(m - a / (a + b)) <= 1e-15, r
    assert abs(v - a * b / ((a + b) ** 2 * (a + b + 1))) <= 1e-15, r
    assert 0 <= lo < m < hi <= 1, r
EOF

# --- --precision: compare with the model computed here, independently ------------------------
# The counts are not the last columns, so the features are a then b.
printf 'a,successes,b,failures\n0,2,0,1\n1,0,0.5,3\n\n0.5,1.5,2,0.5\n' >"$WORK/tiny.csv"
printf 'b,a\n0.2,0.3\n1,1\n1000,1000\n' >"$WORK/tiny_query.csv"
expect_ok "fit --precision" fit --data "$WORK/tiny.csv" --model "$WORK/tiny.sbm" \
  --precision 2,0.5 --alpha0 2 --beta0 1
expect_ok "predict (tiny)" predict --model "$WORK/tiny.sbm" --data "$WORK/tiny_query.csv" \
  --out "$WORK/tiny_pred.csv" --level 0.9
expect_ok "info (tiny)" info --model "$WORK/tiny.sbm"
cp "$OUT" "$WORK/tiny_info.json"
json_check "$WORK/tiny_info.json" 'j["learned"] is False and j["precision"] == [2, 0.5]'
"$PY" - "$WORK/tiny_pred.csv" "$WORK/tiny_info.json" <<'EOF' || fail "--precision model differs from the independent computation"
import csv, json, math, sys
trials = [((0.0, 0.0), 2.0, 1.0), ((1.0, 0.5), 0.0, 3.0), ((0.5, 2.0), 1.5, 0.5)]  # (a, b), S, U
w, alpha0, beta0 = (2.0, 0.5), 2.0, 1.0
def k(x, y):  # Eq. 4
    return math.exp(-0.5 * sum(wk * (xk - yk) ** 2 for wk, xk, yk in zip(w, x, y)))
def close(x, y):
    return abs(x - y) <= 1e-12 * max(abs(x), abs(y), 1e-300)
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 3, rows
for q, r in zip([(0.3, 0.2), (1.0, 1.0), (1000.0, 1000.0)], rows):  # (a, b)
    a = alpha0 + sum(k(q, x) * s for x, s, u in trials)  # Eq. 7
    b = beta0 + sum(k(q, x) * u for x, s, u in trials)
    assert close(float(r["alpha"]), a) and close(float(r["beta"]), b), (q, r, a, b)
# Far from every trial the posterior is the prior Be(2, 1), whose CDF is p^2.
far = rows[2]
assert close(float(far["lower"]), math.sqrt(0.05)) and close(float(far["upper"]), math.sqrt(0.95)), far
# The leave-one-out least-squares loss (Eq. 10 / n) saved with the model.
loss = 0.0
for i, (xi, si, ui) in enumerate(trials):
    a = alpha0 + sum(k(xi, x) * s for j, (x, s, u) in enumerate(trials) if j != i)
    b = beta0 + sum(k(xi, x) * u for j, (x, s, u) in enumerate(trials) if j != i)
    loss += (a / (a + b) - si / (si + ui)) ** 2 / len(trials)
info = json.load(open(sys.argv[2]))
assert abs(info["loss"] - loss) <= 1e-12 * loss, (info["loss"], loss)
EOF

# One trial with --precision: nothing to leave out, so no loss.
printf 'x,successes,failures\n0.5,1,0\n' >"$WORK/one.csv"
expect_ok "fit one trial --precision" fit --data "$WORK/one.csv" --model "$WORK/one.sbm" --precision 1
expect_ok "info (one trial)" info --model "$WORK/one.sbm"
cp "$OUT" "$WORK/one_info.json"
json_check "$WORK/one_info.json" 'j["loss"] is None and j["trials"] == 1'

# --- bad training data -------------------------------------------------------------------------
H='u,v,successes,failures'
bad_fit() {  # bad_fit NAME CONTENTS FRAGMENT [extra fit arguments]
  local name=$1 contents=$2 fragment=$3
  shift 3
  printf "$contents" >"$WORK/$name.csv"
  expect_error "fit on $name.csv" "$WORK/out.sbm" "$fragment" \
    fit --data "$WORK/$name.csv" --model "$WORK/out.sbm" "$@"
}
bad_fit nan_feature "$H\n0,nan,1,1\n1,1,1,1\n" "nan_feature.csv:2:2: column 'v'"
bad_fit inf_feature "$H\n0,0,1,1\ninf,1,1,1\n" "inf_feature.csv:3:1:"
bad_fit negative_count "$H\n0,0,1,1\n1,1,-1,1\n" "negative_count.csv:3:3: column 'successes': -1 is negative"
bad_fit nan_count "$H\n0,0,1,nan\n1,1,1,1\n" "nan_count.csv:2:4:"
bad_fit zero_trial "$H\n0,0,1,1\n0.5,0.5,0,0\n1,1,1,1\n" "zero_trial.csv:3: successes + failures = 0"
bad_fit ragged "$H\n0,0,1,1\n1,1,1\n" "ragged.csv:3: expected 4 fields"
bad_fit non_numeric "$H\n0,0,1,1\n1,1.5x,1,1\n" "non_numeric.csv:3:2: column 'v': '1.5x' is not a number"
bad_fit header_only "$H\n" "header_only.csv: no trials"
bad_fit empty "" "empty.csv: empty file"
bad_fit no_header "0,0,1,1\n1,1,1,1\n" "no_header.csv:1: the first line holds numbers"
bad_fit no_features "successes,failures\n1,1\n2,0\n" "no feature columns"
bad_fit no_successes "u,v,wins,failures\n0,0,1,1\n1,1,1,1\n" "no column named 'successes'"
bad_fit no_failures "u,v,successes,losses\n0,0,1,1\n1,1,1,1\n" "no column named 'failures'"
bad_fit one_trial "$H\n0,0,1,1\n" "needs at least 2"
bad_fit wrong_count_column "$H\n0,0,1,1\n1,1,1,1\n" "no column named 'wins'" --successes wins
# Counts past 2^53 are not counts of trials; 1e308 gave Boost's "lgamma: numeric overflow"
# without a file or line.
bad_fit huge_count "$H\n0,0,1e308,0\n1,1,0,1\n0.5,0.5,1,1\n" "huge_count.csv:2:3: column 'successes': 1e+308 is too large"
# A binary file as CSV: the message quotes the bytes escaped, on one printable line.
printf 'u,v\001\002,\377\376\000x\n\033[31m,1\n' >"$WORK/binary.csv"
expect_error "fit on a binary file" "$WORK/out.sbm" "binary.csv" fit --data "$WORK/binary.csv" --model "$WORK/out.sbm"
LC_ALL=C grep -q '[^[:print:]]' "$ERR" && fail "fit on a binary file: the message holds raw bytes: $(od -c "$ERR" | head -5)"
# Input limits: an endless input ends with a message naming the limit.
# An endless device is refused at its first NUL byte, at once (it was read up to the 4 GiB
# limit: 26 s and 4.2 GB); an endless pipe of text, at the limit.
expect_error "fit --data /dev/zero" "$WORK/out.sbm" "/dev/zero: byte 0 is a NUL byte" \
  fit --data /dev/zero --model "$WORK/out.sbm"
expect_error "fit --data an endless pipe" "$WORK/out.sbm" "is longer than the input limit of 1.0 MiB" \
  fit --data <(yes 1,2) --model "$WORK/out.sbm" --max-input-bytes 1048576
expect_error "--max-input-bytes below the file" "$WORK/out.sbm" "more than the input limit of 10 bytes" \
  fit --data "$TRAIN" --model "$WORK/out.sbm" --max-input-bytes 10
expect_error "--max-input-bytes text" "$WORK/out.sbm" "--max-input-bytes: '1G' is not a non-negative integer" \
  fit --data "$TRAIN" --model "$WORK/out.sbm" --max-input-bytes 1G
# A name of 255 bytes, the most Linux allows: the temporary file's name must fit too.
LONG=$WORK/$(printf 'n%.0s' $(seq 251)).sbm
expect_ok "fit --model with a 255-byte name" fit --data "$TRAIN" --model "$LONG" --precision 1,1
[ -s "$LONG" ] || fail "fit --model with a 255-byte name wrote nothing"
rm -f "$LONG"

fit_args=(fit --data "$TRAIN" --model "$WORK/out.sbm")
expect_error "missing training file" "$WORK/out.sbm" "missing.csv: cannot open" \
  fit --data "$WORK/missing.csv" --model "$WORK/out.sbm"
expect_error "--alpha0 0" "$WORK/out.sbm" "--alpha0 must be > 0" "${fit_args[@]}" --alpha0 0
expect_error "--alpha0 -1" "$WORK/out.sbm" "--alpha0 must be > 0" "${fit_args[@]}" --alpha0=-1
expect_error "--alpha0 abc" "$WORK/out.sbm" "--alpha0: 'abc' is not a number" "${fit_args[@]}" --alpha0 abc
expect_error "--beta0 0" "$WORK/out.sbm" "--beta0 must be > 0" "${fit_args[@]}" --beta0 0
expect_error "--beta0 inf" "$WORK/out.sbm" "--beta0: 'inf' is not a finite number" "${fit_args[@]}" --beta0 inf
expect_error "negative --precision" "$WORK/out.sbm" "precisions must be >= 0" "${fit_args[@]}" --precision 1,-2
expect_error "--precision count" "$WORK/out.sbm" "--precision has 3 values" "${fit_args[@]}" --precision 1,2,3
expect_error "--precision text" "$WORK/out.sbm" "'x' is not a number" "${fit_args[@]}" --precision 1,x
expect_error "--precision nan" "$WORK/out.sbm" "not a finite number" "${fit_args[@]}" --precision nan,1
expect_error "--loss" "$WORK/out.sbm" "--loss" "${fit_args[@]}" --loss squares
expect_error "--seed -1" "$WORK/out.sbm" "--seed" "${fit_args[@]}" --seed -1
expect_error "--restarts -1" "$WORK/out.sbm" "--restarts" "${fit_args[@]}" --restarts=-1
# Every count has an upper bound, stated in the help: 2e9 restarts ran on for ever.
expect_error "--restarts 2000000000" "$WORK/out.sbm" "--restarts must be in [0, 1000]" \
  "${fit_args[@]}" --restarts 2000000000
expect_error "--max-evaluations 1e9" "$WORK/out.sbm" "--max-evaluations must be in [1, 1000000]" \
  "${fit_args[@]}" --max-evaluations 1000000000
expect_error "--search fast" "$WORK/out.sbm" "--search: search method 'fast' is not one of" \
  "${fit_args[@]}" --search fast
expect_error "--held-out 1" "$WORK/out.sbm" "--held-out must be in [2, 2147483647]" \
  "${fit_args[@]}" --held-out 1
expect_error "--warm-start x" "$WORK/out.sbm" "--warm-start" "${fit_args[@]}" --warm-start x
expect_error "--prior flat" "$WORK/out.sbm" "--prior: prior 'flat' is not one of: fixed, learned, adaptive" \
  "${fit_args[@]}" --prior flat
expect_error "--prior learned --precision" "$WORK/out.sbm" "leave out --precision" \
  "${fit_args[@]}" --prior learned --precision 1,1
expect_ok "fit --help" fit --help
grep -q "extra random starts of the search (from 0 to 1000)" "$OUT" || fail "fit --help does not state --restarts' bound"
grep -q -- "--max-input-bytes BYTES=4294967296" "$OUT" || fail "fit --help does not show the input limit"
grep -q "A symbolic link is written through" "$OUT" || fail "fit --help does not say how links are written"
expect_error "--alpha0 1e308" "$WORK/out.sbm" "--alpha0 must be at most 2^53" "${fit_args[@]}" --alpha0 1e308
expect_error "--max-evaluations 0" "$WORK/out.sbm" "--max-evaluations" "${fit_args[@]}" --max-evaluations 0
expect_error "same count column" "$WORK/out.sbm" "both name" "${fit_args[@]}" --successes u --failures u
expect_error "unknown option" "$WORK/out.sbm" "--bogus" "${fit_args[@]}" --bogus
expect_error "missing --data" "$WORK/out.sbm" "give either --data or --pixels" fit --model "$WORK/out.sbm"
expect_error "missing --model" "$WORK/out.sbm" "--model is required" fit --data "$TRAIN"
expect_error "no subcommand" "$WORK/out.sbm" "subcommand"
expect_error "unknown subcommand" "$WORK/out.sbm" "unknown subcommand 'train'" train --data "$TRAIN"
expect_error "an option before any subcommand" "$WORK/out.sbm" "'--bogus' comes before any subcommand" --bogus
expect_error "unknown session verb" "$WORK/out.sbm" "session: unknown subcommand 'frobnicate'" \
  session frobnicate --db "$WORK/x.db"
expect_error "model folder missing" "$WORK/no/such/out.sbm" "does not exist" \
  fit --data "$TRAIN" --model "$WORK/no/such/out.sbm"
expect_error "model is a folder" "$WORK/out.sbm" "is a folder" fit --data "$TRAIN" --model "$WORK"

# A failed fit leaves an existing model file as it was.
printf 'precious' >"$WORK/keep.sbm"
run fit --data "$WORK/ragged.csv" --model "$WORK/keep.sbm"
[ "$rc" -eq 2 ] && [ "$(cat "$WORK/keep.sbm")" = precious ] || fail "failed fit touched an existing model"

# --- bad prediction inputs -----------------------------------------------------------------------
printf 'u,id\n0,1\n' >"$WORK/query_no_v.csv"
printf 'u,v\n0,0\n1\n' >"$WORK/query_ragged.csv"
printf 'u,v\n0,0\n1,nan\n' >"$WORK/query_nan.csv"
cp "$MODEL" "$WORK/corrupt.sbm"
"$PY" -c 'import sys
p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[len(b) // 2] ^= 0x10; open(p, "wb").write(b)' "$WORK/corrupt.sbm"
head -c 60 "$MODEL" >"$WORK/truncated.sbm"

pred_args=(predict --model "$MODEL" --data "$QUERY" --out "$PRED")
expect_error "query lacks a feature" "$PRED" "no column named 'v'" \
  predict --model "$MODEL" --data "$WORK/query_no_v.csv" --out "$PRED"
expect_error "ragged query" "$PRED" "query_ragged.csv:3: expected 2 fields" \
  predict --model "$MODEL" --data "$WORK/query_ragged.csv" --out "$PRED"
expect_error "NaN in query" "$PRED" "query_nan.csv:3:2:" \
  predict --model "$MODEL" --data "$WORK/query_nan.csv" --out "$PRED"
expect_error "missing query" "$PRED" "cannot open" \
  predict --model "$MODEL" --data "$WORK/missing.csv" --out "$PRED"
expect_error "missing model" "$PRED" "missing.sbm: cannot open" \
  predict --model "$WORK/missing.sbm" --data "$QUERY" --out "$PRED"
expect_error "corrupt model" "$PRED" "checksum mismatch" \
  predict --model "$WORK/corrupt.sbm" --data "$QUERY" --out "$PRED"
expect_error "truncated model" "$PRED" "truncated" \
  predict --model "$WORK/truncated.sbm" --data "$QUERY" --out "$PRED"
expect_error "CSV as model" "$PRED" "not a smoothbeta model file" \
  predict --model "$TRAIN" --data "$QUERY" --out "$PRED"
for level in 0 1 1.5 -0.5 nan abc; do
  expect_error "--level $level" "$PRED" "--level" "${pred_args[@]}" --level="$level"
done
expect_error "missing --out" "$PRED" "--out is required" predict --model "$MODEL" --data "$QUERY"
expect_error "out folder missing" "$WORK/no/pred.csv" "does not exist" \
  predict --model "$MODEL" --data "$QUERY" --out "$WORK/no/pred.csv"

printf 'precious' >"$WORK/keep.csv"
run predict --model "$WORK/corrupt.sbm" --data "$QUERY" --out "$WORK/keep.csv"
[ "$rc" -eq 2 ] && [ "$(cat "$WORK/keep.csv")" = precious ] || fail "failed predict touched an existing output"

expect_error "info on a corrupt model" "$WORK/none" "checksum mismatch" info --model "$WORK/corrupt.sbm"
expect_error "info on a missing model" "$WORK/none" "cannot open" info --model "$WORK/missing.sbm"
expect_error "info on a folder" "$WORK/none" "$WORK" info --model "$WORK"

# --- outputs that are not regular files: never replaced (issue 11, item 1) ----------------------
# Device nodes are made here (as root; skipped otherwise), never the system's own.
kind() { stat -c %F "$1"; }
if mknod "$WORK/null" c 1 3 2>/dev/null && mknod "$WORK/full" c 1 7 2>/dev/null; then
  expect_ok "a model written to a null device" fit --data "$TRAIN" --model "$WORK/null" --precision 1,1
  [ "$(kind "$WORK/null")" = "character special file" ] || fail "fit replaced a null device"
  run predict --model "$MODEL" --data "$QUERY" --out "$WORK/full"
  [ "$rc" -eq 2 ] || fail "predict to a full device: exit $rc, expected 2"
  grep -q "cannot write" "$ERR" || fail "predict to a full device: $(cat "$ERR")"
  [ "$(kind "$WORK/full")" = "character special file" ] || fail "predict replaced a full device"
fi
if mknod "$WORK/block" b 7 0 2>/dev/null; then
  run fit --data "$TRAIN" --model "$WORK/block" --precision 1,1
  [ "$rc" -eq 2 ] && grep -q "block device" "$ERR" || fail "fit to a block device: exit $rc, $(cat "$ERR")"
  [ "$(kind "$WORK/block")" = "block special file" ] || fail "fit replaced a block device"
fi
# A symbolic link is written through: the file it names changes, the link stays a link.
printf 'old' >"$WORK/named.csv"
ln -s named.csv "$WORK/link.csv"
expect_ok "predict through a symbolic link" predict --model "$MODEL" --data "$QUERY" --out "$WORK/link.csv"
[ -L "$WORK/link.csv" ] || fail "predict replaced the symbolic link"
[ "$(head -c 3 "$WORK/named.csv")" != old ] || fail "predict did not write the link's file"
# /dev/stdout is the command's own standard output, appended to as the shell opened it.
{ echo "before"; "$BIN" predict --model "$MODEL" --data "$QUERY" --out /dev/stdout; } >"$WORK/stream.csv" 2>"$ERR" ||
  fail "predict --out /dev/stdout: $(cat "$ERR")"
checks=$((checks + 1))
[ "$(head -n 1 "$WORK/stream.csv")" = before ] && [ "$(wc -l <"$WORK/stream.csv")" -gt 2 ] ||
  fail "predict --out /dev/stdout did not append to the standard output"

# --- an output that is one of the inputs is refused, the input untouched (issue 11, item 3) ------
# same_file DESCRIPTION FILE FRAGMENT ARGS...: exit 2 naming the clash, FILE byte for byte as it was.
same_file() {
  local what=$1 file=$2 fragment=$3 before
  shift 3
  before=$(sha256sum "$file" | cut -d' ' -f1)
  run "$@"
  [ "$rc" -eq 2 ] || fail "$what: exit status $rc, expected 2"
  grep -qF -- "$fragment" "$ERR" || fail "$what: stderr lacks '$fragment': $(cat "$ERR")"
  [ "$(sha256sum "$file" | cut -d' ' -f1)" = "$before" ] || fail "$what: the input changed"
}
cp "$TRAIN" "$WORK/same.csv"
same_file "fit --model = --data" "$WORK/same.csv" "is the same file as --data" \
  fit --data "$WORK/same.csv" --model "$WORK/same.csv" --precision 1,1
ln -s same.csv "$WORK/same_link.csv"
same_file "fit --model = --data through a link" "$WORK/same.csv" "is the same file as --data" \
  fit --data "$WORK/same.csv" --model "$WORK/same_link.csv" --precision 1,1
same_file "fit --model = --data, another spelling" "$WORK/same.csv" "is the same file as --data" \
  fit --data "$WORK/same.csv" --model "$WORK/./same.csv" --precision 1,1
cp "$QUERY" "$WORK/q.csv"
same_file "predict --out = --data" "$WORK/q.csv" "is the same file as --data" \
  predict --model "$MODEL" --data "$WORK/q.csv" --out "$WORK/q.csv"
same_file "predict --out = --model" "$MODEL" "is the same file as --model" \
  predict --model "$MODEL" --data "$QUERY" --out "$MODEL"
same_file "score --out = --pool" "$WORK/q.csv" "is the same file as --pool" \
  score --model "$MODEL" --pool "$WORK/q.csv" --criterion ei --out "$WORK/q.csv"
same_file "select --out = --model" "$MODEL" "is the same file as --model" \
  select --model "$MODEL" --pool "$QUERY" --criterion ei --out "$MODEL"

if [ "$failed" -ne 0 ]; then
  echo "cli_test: $failed checks failed ($checks runs of smoothbeta)" >&2
  exit 1
fi
echo "cli_test: all checks passed ($checks runs of smoothbeta)"
