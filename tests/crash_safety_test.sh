#!/usr/bin/env bash
# Crash safety: commands killed with SIGKILL at random moments, 100 times each, leave every
# output absent, the old complete file or the new complete file, never a part of one; and the
# temporary files a killed writer leaves behind are removed by the next run that writes the
# same output (issue 11). The kills are spread over each command's measured duration, so that
# they land while it reads, computes and writes.
#   usage: crash_safety_test.sh <path to smoothbeta> <tests/data folder> [kills per command]
set -u
if [ $# -lt 2 ]; then
  echo "usage: $0 <smoothbeta> <tests/data folder> [kills]" >&2
  exit 2
fi
BIN=$1
DATA=$2
# SMOOTHBETA_CRASH_KILLS: fewer kills under the sanitizers (the Makefile says why).
KILLS=${3:-${SMOOTHBETA_CRASH_KILLS:-100}}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-crash.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"  # fail and its counter
RANDOM=11  # the kill moments are the same in every run of the test

# duration_ms COMMAND...: how long one complete run takes, in milliseconds (at least 20);
# nothing if it fails.
duration_ms() {
  local start end
  start=$(date +%s%N)
  "$@" >/dev/null 2>&1 || return 1
  end=$(date +%s%N)
  local ms=$(((end - start) / 1000000))
  echo $((ms < 20 ? 20 : ms))
}

# killed_runs NAME OLD_DIR NEW_DIR OUT_DIR COMMAND...: COMMAND writes into OUT_DIR. OLD_DIR holds
# what OUT_DIR holds before each run, NEW_DIR what a complete run writes. Each of KILLS runs
# starts from OLD_DIR's files and is killed after a random time within the complete run's
# duration; then every file of NEW_DIR must be absent, as in OLD_DIR or as in NEW_DIR.
killed_runs() {
  local name=$1 old=$2 new=$3 out=$4
  shift 4
  local total
  rm -rf "$out" && mkdir -p "$out" && cp -a "$old/." "$out/"
  if ! total=$(duration_ms "$@"); then
    fail "$name: the complete run failed: $*"
    return
  fi
  local outcomes_old=0 outcomes_new=0 outcomes_absent=0
  for _ in $(seq "$KILLS"); do
    rm -rf "$out" && mkdir -p "$out" && cp -a "$old/." "$out/"
    "$@" >/dev/null 2>&1 &
    local pid=$!
    local wait_ms=$((RANDOM % total))
    sleep "$((wait_ms / 1000)).$(printf '%03d' $((wait_ms % 1000)))"
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    for f in "$new"/*; do
      local base
      base=$(basename "$f")
      if [ ! -e "$out/$base" ]; then
        if [ -e "$old/$base" ]; then fail "$name: $base vanished"; fi
        outcomes_absent=$((outcomes_absent + 1))
      elif cmp -s "$out/$base" "$f"; then
        outcomes_new=$((outcomes_new + 1))
      elif [ -e "$old/$base" ] && cmp -s "$out/$base" "$old/$base"; then
        outcomes_old=$((outcomes_old + 1))
      else
        fail "$name: $base is neither the old nor the new file (killed after $wait_ms ms)"
      fi
    done
  done
  # One more run to its end: it removes what the killed ones left.
  "$@" >/dev/null 2>&1 || fail "$name: the run after the kills failed"
  local left
  left=$(find "$out" -name '.*.tmp-*' | head -3)
  [ -z "$left" ] || fail "$name: temporary files left after a complete run: $left"
  echo "crash_safety_test: $name: $KILLS kills over $total ms: files found old $outcomes_old," \
    "new $outcomes_new, absent $outcomes_absent"
}

# fit: the model file. Old: a model with given precisions; new: precisions learned.
mkdir -p "$WORK/fit_old" "$WORK/fit_new"
"$BIN" fit --data "$DATA/digits_3_8.csv" \
  --model "$WORK/fit_old/m.sbm" --precision "$(printf '0.1%.0s,' $(seq 63))0.1" >/dev/null ||
  fail "fit with --precision failed"
fit_new=(fit --data "$DATA/digits_3_8.csv")
"$BIN" "${fit_new[@]}" --model "$WORK/fit_new/m.sbm" >/dev/null || fail "fit failed"
killed_runs fit "$WORK/fit_old" "$WORK/fit_new" "$WORK/fit_out" \
  "$BIN" "${fit_new[@]}" --model "$WORK/fit_out/m.sbm"

# features: the .npy file and the scaler CSV, which change together.
/usr/bin/python3 - "$WORK/img.ppm" <<'PY' || fail "cannot write the image"
import sys
w, h = 96, 72
px = bytes((x * 255 // w) if c == 0 else (y * 255 // h) if c == 1 else (x * y) % 256
           for y in range(h) for x in range(w) for c in range(3))
open(sys.argv[1], "wb").write(b"P6\n%d %d\n255\n" % (w, h) + px)
PY
mkdir -p "$WORK/feat_old" "$WORK/feat_new"
"$BIN" features --image "$WORK/img.ppm" --stride 8 --out "$WORK/feat_old/f.npy" \
  --fit-standardize "$WORK/feat_old/s.csv" >/dev/null || fail "features (old) failed"
"$BIN" features --image "$WORK/img.ppm" --out "$WORK/feat_new/f.npy" \
  --fit-standardize "$WORK/feat_new/s.csv" >/dev/null || fail "features failed"
killed_runs features "$WORK/feat_old" "$WORK/feat_new" "$WORK/feat_out" \
  "$BIN" features --image "$WORK/img.ppm" --out "$WORK/feat_out/f.npy" \
  --fit-standardize "$WORK/feat_out/s.csv"

# An experiment writing its folder: the one-dimensional example, several files.
sine=(experiment sine --runs 1 --queries 15 --no-plots)
"$BIN" "${sine[@]}" --seed 2 --out "$WORK/sine_old" >/dev/null 2>&1 || fail "sine (old) failed"
"$BIN" "${sine[@]}" --out "$WORK/sine_new" >/dev/null 2>&1 || fail "sine failed"
killed_runs "experiment sine" "$WORK/sine_old" "$WORK/sine_new" "$WORK/sine_out" \
  "$BIN" "${sine[@]}" --out "$WORK/sine_out"

if [ "$failed" -ne 0 ]; then
  echo "crash_safety_test: $failed check(s) failed" >&2
  exit 1
fi
echo "crash_safety_test: all checks passed"
