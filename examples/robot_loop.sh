#!/usr/bin/env bash
# A robot's grasp-learning loop driven only through smoothbeta's commands, with the simulated
# hand as the robot (README, "On your robot"):
#
#   session ask --image  ->  the robot tries the pixel  ->  session tell --trial ID
#
# It renders a few small views of an object (smoothbeta render), begins a session over the
# descriptor bank's 151 features, and runs until the session holds ITERATIONS trials, asking
# about the views in turn except the last; then prints the session's status, saves its model
# and applies it to the last view, which the loop never asked about.
#
#   usage: robot_loop.sh [SMOOTHBETA] [FOLDER] [ITERATIONS]   (defaults: smoothbeta, robot_loop, 12)
#
# Everything lives in FOLDER: the views, the session (grasps.db, the only state that matters)
# and the robot's note of the trial it holds (holding.txt). Killed at any moment, the script
# goes on from there when run again: a trial asked and not tried is tried (a lease that ran out
# does not matter: a late tell is still recorded), a trial tried and not acknowledged is told
# again (a no-op if the first tell had landed).
#
# ROBOT_LOOP_DIE_AFTER=ask|try (for tests) makes the script kill itself right after that step
# of its first iteration, as a crash would.
set -euo pipefail

SB=${1:-smoothbeta}
DIR=${2:-robot_loop}
ITERATIONS=${3:-12}
OBJECT=${OBJECT:-box}
VIEWS=${VIEWS_COUNT:-3}
DB=$DIR/grasps.db
HOLD=$DIR/holding.txt
mkdir -p "$DIR"

die_after() {
  if [ "${ROBOT_LOOP_DIE_AFTER:-}" = "$1" ]; then
    ROBOT_LOOP_DIE_AFTER=
    kill -KILL $$
  fi
}

# 1. The views: small ones, so that the whole loop takes seconds.
if [ ! -f "$DIR/views/views.json" ]; then
  "$SB" render --object "$OBJECT" --views "$VIEWS" --hidden 0 --width 64 --height 48 \
    --trials 1 --spacing 0.04 --cache "$DIR/cache" --out "$DIR/views" >/dev/null
fi

# 2. The session, over every feature of the bank; its standardisation comes from the first
#    image it is asked about.
if [ ! -f "$DB" ]; then
  "$SB" session init --db "$DB" --features "$("$SB" features --names | paste -sd, -)" \
    --relearn 4 --seed 1
fi

trials() { "$SB" session status --db "$DB" | sed -n 's/^ *"trials": \([0-9]*\),$/\1/p'; }

# 3. The loop. holding.txt: "ID VIEW ROW COL" once asked, then " OUTCOME" once tried.
while :; do
  if [ ! -s "$HOLD" ]; then
    n=$(trials)
    [ "$n" -lt "$ITERATIONS" ] || break
    view=$((n % (VIEWS - 1)))  # the last view is kept for the end
    "$SB" session ask --db "$DB" --image "$DIR/views/view$view.png" --stride 2 \
      --out "$DIR/ask.csv"
    IFS=, read -r id row col _ < <(tail -n 1 "$DIR/ask.csv")
    echo "$id $view $row $col" >"$HOLD.new" && mv "$HOLD.new" "$HOLD"
    die_after ask
  fi
  read -r id view row col outcome <"$HOLD" || true
  if [ -z "${outcome:-}" ]; then
    # The robot's side: one grasp at the pixel (here simulated; the trial's id seeds it).
    if "$SB" try --views "$DIR/views" --view "$view" --pixel "$row,$col" --seed "$id" |
      grep -q '"success":true'; then
      outcome=--success
    else
      outcome=--failure
    fi
    echo "$id $view $row $col $outcome" >"$HOLD.new" && mv "$HOLD.new" "$HOLD"
    die_after try
  fi
  "$SB" session tell --db "$DB" --trial "$id" "$outcome"
  rm -f "$HOLD"
done

# 4. What was learned, and where the model would grasp in a view it never saw.
"$SB" session status --db "$DB"
"$SB" session model --db "$DB" --out "$DIR/model.sbm"
"$SB" predict --model "$DIR/model.sbm" --image "$DIR/views/view$((VIEWS - 1)).png" \
  --out "$DIR/predict"
