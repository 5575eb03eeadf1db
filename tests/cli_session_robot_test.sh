#!/usr/bin/env bash
# The robot loops of examples/: robot_loop.sh (smoothbeta's commands only) and robot_loop (the
# C++ API), each killed at a fixed step (ROBOT_LOOP_DIE_AFTER) and run again: the resumed loop
# must end with exactly the trials asked for, nothing left reserved, a model file, and the
# best pixel of the view it never asked about.
#   usage: cli_session_robot_test.sh <smoothbeta> <robot_loop> <examples/robot_loop.sh>
set -u

if [ $# -ne 3 ]; then
  echo "usage: $0 <smoothbeta> <robot_loop> <robot_loop.sh>" >&2
  exit 2
fi
BIN=$1
LOOP=$2
SCRIPT=$3
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-robot.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# status_is DB TRIALS: the session holds TRIALS trials and no reservation.
status_is() {
  expect_ok "status of $1" session status --db "$1"
  grep -q "^  \"trials\": $2,$" "$OUT" || fail "$1: not $2 trials: $(grep '"trials"' "$OUT")"
  grep -q '^  "pending": 0,$' "$OUT" || fail "$1: reservations left: $(grep '"pending"' "$OUT")"
  grep -q '^  "standardized": true$' "$OUT" || fail "$1: no standardisation"
}

# --- the shell loop: killed after a try (outcome noted, not told), then after an ask ------------
D=$WORK/sh
ROBOT_LOOP_DIE_AFTER=try "$SCRIPT" "$BIN" "$D" 2 >"$WORK/sh1.out" 2>&1
rc=$?
[ "$rc" -eq 137 ] || fail "robot_loop.sh did not die after the try (status $rc): $(tail -3 "$WORK/sh1.out")"
[ -s "$D/holding.txt" ] || fail "robot_loop.sh died without holding a trial"
ROBOT_LOOP_DIE_AFTER=ask "$SCRIPT" "$BIN" "$D" 3 >"$WORK/sh2.out" 2>&1
rc=$?
[ "$rc" -eq 137 ] || fail "robot_loop.sh did not die after the ask (status $rc): $(tail -3 "$WORK/sh2.out")"
"$SCRIPT" "$BIN" "$D" 3 >"$WORK/sh3.out" 2>&1 || fail "robot_loop.sh resumed: $(tail -3 "$WORK/sh3.out")"
status_is "$D/grasps.db" 3
[ ! -e "$D/holding.txt" ] || fail "robot_loop.sh ended holding a trial"
[ -s "$D/model.sbm" ] || fail "robot_loop.sh saved no model"
[ -s "$D/predict/posterior.npy" ] || fail "robot_loop.sh predicted nothing on the unseen view"
tail -n 1 "$WORK/sh3.out" | grep -q '"row":' || fail "robot_loop.sh printed no best pixel: $(tail -n 1 "$WORK/sh3.out")"
# Run again at the goal: nothing more happens.
"$SCRIPT" "$BIN" "$D" 3 >"$WORK/sh4.out" 2>&1 || fail "robot_loop.sh rerun at its goal"
status_is "$D/grasps.db" 3

# --- the C++ loop on the same views: killed after its first ask, then resumed -------------------
C=$WORK/cpp.db
ROBOT_LOOP_DIE_AFTER=ask "$LOOP" "$D/views" "$C" 3 >"$WORK/c1.out" 2>&1
rc=$?
[ "$rc" -eq 137 ] || fail "robot_loop did not die after its ask (status $rc): $(tail -3 "$WORK/c1.out")"
status_check_pending=$("$BIN" session status --db "$C" | grep -c '"pending": 1,')
[ "$status_check_pending" -eq 1 ] || fail "robot_loop's killed ask left no reservation"
"$LOOP" "$D/views" "$C" 3 >"$WORK/c2.out" 2>&1 || fail "robot_loop resumed: $(cat "$WORK/c2.out")"
grep -q "^trials 3, .*pending 0" "$WORK/c2.out" || fail "robot_loop: $(cat "$WORK/c2.out")"
grep -q "^best pixel of view 2: row [0-9]*, col [0-9]*" "$WORK/c2.out" || fail "robot_loop: no best pixel: $(cat "$WORK/c2.out")"
status_is "$C" 3
expect_ok "robot_loop's model file" info --model "$C.sbm"

if [ "$failed" -ne 0 ]; then
  echo "cli_session_robot_test: $failed of $checks checks failed" >&2
  exit 1
fi
echo "cli_session_robot_test: all $checks checks passed"
