#!/usr/bin/env bash
# Whole-command figures of docs/PERFORMANCE.md that a Google Benchmark cannot give: how long a
# command takes from exec to exit (start-up included) and its peak memory. A 640 x 480 image is
# made here (smooth random blobs, fixed seed); the model has 550 trials at its pixels and 12 of
# its 151 bank features active, as the grasping experiments' models have.
#   usage: bench/commands.sh [BUILD_DIR]   (default: build; run `make build` first)
set -euo pipefail
BUILD=${1:-build}
BIN=$BUILD/bin/smoothbeta
PY=/usr/bin/python3
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-commands.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
REPEAT=${REPEAT:-10}

"$PY" - "$WORK" <<'PYEOF'
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rng = np.random.default_rng(10)
h, w = 480, 640
yy, xx = np.mgrid[0:h, 0:w]
img = np.zeros((h, w, 3))
for _ in range(12):
    cy, cx, r = rng.uniform(0, h), rng.uniform(0, w), rng.uniform(20, 90)
    img += rng.uniform(0, 1, 3) * np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * r * r))[:, :, None]
plt.imsave(sys.argv[1] + "/image.png", np.clip(img / img.max(), 0, 1))
with open(sys.argv[1] + "/pixels.csv", "w") as f:
    f.write("image,row,col,successes,failures\n")
    for _ in range(550):
        r, c = rng.integers(0, h), rng.integers(0, w)
        s = int(rng.uniform() < 0.3)
        f.write(f"image.png,{r},{c},{s},{1 - s}\n")
PYEOF
names=$("$BIN" features --names)
d=$(echo "$names" | wc -l)
# Precisions: 12 features (every 12th of the bank) at 0.25, the rest switched off.
precision=$(seq 0 $((d - 1)) | awk '{ printf "%s%s", (NR > 1 ? "," : ""), ($1 % 12 == 0 && $1 < 144 ? "0.25" : "0") }')
"$BIN" fit --pixels "$WORK/pixels.csv" --precision "$precision" --model "$WORK/model.sbm" >/dev/null

# ms_of CMD...: the wall time of one run, in milliseconds.
ms_of() {
  local t0 t1
  t0=$(date +%s%N)
  "$@" >/dev/null
  t1=$(date +%s%N)
  echo $(((t1 - t0) / 1000000))
}
# median of the numbers on stdin
median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
# peak_mb CMD...: the peak resident memory of one run (GNU time), in MB.
peak_mb() {
  /usr/bin/time -f %M -o "$WORK/time" "$@" >/dev/null
  echo $(($(cat "$WORK/time") / 1024))
}

echo "| command | median wall time (ms) | peak memory (MB) |"
echo "|---|---|---|"
row() {
  local label=$1
  shift
  local times
  times=$(for _ in $(seq "$REPEAT"); do ms_of "$@"; done | median)
  echo "| $label | $times | $(peak_mb "$@") |"
}
row '`smoothbeta --version`' "$BIN" --version
row '`smoothbeta-image --version`' "$BUILD/bin/smoothbeta-image" --version
row '`smoothbeta-full --version`' "$BUILD/bin/smoothbeta-full" --version
"$BIN" session init --db "$WORK/s.db" --model "$WORK/model.sbm" --relearn 0 >/dev/null
row '`session ask --image` (640 x 480, stride 2, 550 trials)' \
  "$BIN" session ask --db "$WORK/s.db" --image "$WORK/image.png" --stride 2 --lease 0.001
"$BIN" session ask --db "$WORK/s.db" --image "$WORK/image.png" --stride 2 --count "$REPEAT" \
  --out "$WORK/asked.csv"
tell_times=$(tail -n +2 "$WORK/asked.csv" | cut -d, -f1 | while read -r id; do
  ms_of "$BIN" session tell --db "$WORK/s.db" --trial "$id" --success
done | median)
echo "| \`session tell\` (fsync) | $tell_times | $(peak_mb "$BIN" session tell --db "$WORK/s.db" --features "$(seq "$d" | awk '{ printf "%s0", (NR > 1 ? "," : "") }')" --failure) |"
REPEAT=3 row '`predict --image` (640 x 480, stride 1; 3 runs)' \
  "$BIN" predict --model "$WORK/model.sbm" --image "$WORK/image.png" --out "$WORK/maps"
echo
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $REPEAT runs each (one for the memory)"
