#!/usr/bin/env bash
# End to end: `smoothbeta session` on images (ask --image, tell --image --pixel) against the
# route through files. Checked: the asked pixels lie on the stride grid (and in the region);
# a session begun without a standardisation takes the one `features --fit-standardize`
# computes on the first image, and keeps it; a session begun from a model file keeps the
# model's; the trials hold the features that `features --standardize` gives at their pixels
# (every feature, also those the pool skipped for a zero precision); `session model` and
# `predict --image` give at the asked pixel the posterior the ask scored; tell --image --pixel
# equals tell --features of the same features; bad input exits 2 and leaves the database as it
# was. Small images (64 x 48) made here.
#   usage: cli_session_image_test.sh <path to smoothbeta>
set -u

if [ $# -ne 1 ]; then
  echo "usage: $0 <smoothbeta>" >&2
  exit 2
fi
BIN=$1
PY=/usr/bin/python3  # Debian's interpreter, with Debian's numpy
SQLITE=/usr/bin/sqlite3
if ! "$PY" -c 'import numpy' 2>/dev/null; then
  echo "cli_session_image_test: $PY cannot import numpy; run scripts/install-deps.sh" >&2
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-session-image.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# check DESCRIPTION PYTHON [ARGS...]: the snippet (numpy as np, sys.argv = ARGS) must exit 0.
check() {
  local what=$1 code=$2
  shift 2
  checks=$((checks + 1))
  "$PY" -c "import sys, json, csv
import numpy as np
$code" "$@" || fail "$what"
}

# Two 64 x 48 images of seeded, slightly smoothed colour noise, as binary PPM (which OpenCV
# reads without an imaging library here).
"$PY" - "$WORK" <<'EOF' || { echo "cannot write the images" >&2; exit 2; }
import sys
import numpy as np
for name, seed in (("a.ppm", 11), ("b.ppm", 12)):
    a = np.random.default_rng(seed).random((50, 66, 3))
    a = ((a[:-2, :-2] + a[1:-1, 1:-1] + a[2:, 2:]) / 3 * 255).astype(np.uint8)
    open(f"{sys.argv[1]}/{name}", "wb").write(b"P6\n64 48\n255\n" + a.tobytes())
EOF
A=$WORK/a.ppm
B=$WORK/b.ppm
expect_ok "names" features --names
NAMES=$(paste -sd, "$OUT")
# The route through files: the whole bank on image a, standardised with its own statistics.
expect_ok "features --fit-standardize" features --image "$A" --out "$WORK/a_z.npy" \
  --fit-standardize "$WORK/a_scaler.csv"
expect_ok "features raw" features --image "$A" --out "$WORK/a_raw.npy"

# stored_standardization DB FILE: the session's stored standardisation (name, mean, sd lines).
stored_standardization() {
  "$SQLITE" "$1" "SELECT value FROM settings WHERE key = 'session.standardization'" >"$2"
}

# --- a session over the whole bank, standardised from its first image --------------------------
DB=$WORK/s.db
expect_ok "init" session init --db "$DB" --features "$NAMES" --criterion variance --relearn 0
status_check_standardized() {
  expect_ok "status $1" session status --db "$1"
  check "status of $1: standardized is $2" 'j = json.load(open(sys.argv[1])); sys.exit(0 if j["standardized"] == (sys.argv[2] == "true") else 1)' "$OUT" "$2"
}
status_check_standardized "$DB" false
expect_ok "ask image a" session ask --db "$DB" --image "$A" --stride 4 --count 3
cp "$OUT" "$WORK/ask1.csv"
check "ask --image: 3 pixels on the stride-4 grid, inside the image" '
rows = list(csv.reader(open(sys.argv[1])))
assert rows[0] == ["trial", "row", "col", "score"], rows[0]
assert len(rows) == 4, rows
for t, r, c, s in rows[1:]:
    r, c = int(r), int(c)
    assert r % 4 == 0 and c % 4 == 0 and 0 <= r < 48 and 0 <= c < 64, (r, c)
    float(s)
assert len({(r, c) for _, r, c, _ in rows[1:]}) == 3' "$WORK/ask1.csv"
status_check_standardized "$DB" true
stored_standardization "$DB" "$WORK/stored1.txt"
check "the stored standardisation is features --fit-standardize on the first image" '
names = sys.argv[2].split(",")
lines = [l.split("\t") for l in open(sys.argv[1]).read().strip().split("\n")]
table = list(csv.reader(open(sys.argv[3])))
assert [l[0] for l in lines] == names and table[0] == names
for k, (name, mean, sd) in enumerate(lines):
    assert float(mean) == float(table[1][k]) and float(sd) == float(table[2][k]), (name, mean, sd, table[1][k], table[2][k])
' "$WORK/stored1.txt" "$NAMES" "$WORK/a_scaler.csv"
check "the reservations record the image and the pixel" '
rows = list(csv.reader(open(sys.argv[1])))[1:]
import subprocess
for t, r, c, _ in rows:
    where = subprocess.run([sys.argv[2], sys.argv[3], f"SELECT location FROM trials WHERE id = {t}"], capture_output=True, text=True).stdout
    j = json.loads(where)
    assert j == {"image": sys.argv[4], "row": int(r), "col": int(c)}, (where, r, c)
' "$WORK/ask1.csv" "$SQLITE" "$DB" "$A"
# A region: pixels on its own grid, (x + 3i, y + 3j) inside it.
expect_ok "ask image b with --roi" session ask --db "$DB" --image "$B" --stride 3 --roi 8,4,32,24 --count 2
cp "$OUT" "$WORK/ask2.csv"
check "ask --roi: pixels on the region's stride-3 grid" '
rows = list(csv.reader(open(sys.argv[1])))[1:]
assert len(rows) == 2
for t, r, c, s in rows:
    r, c = int(r), int(c)
    assert (r - 4) % 3 == 0 and (c - 8) % 3 == 0 and 4 <= r < 28 and 8 <= c < 40, (r, c)' "$WORK/ask2.csv"
stored_standardization "$DB" "$WORK/stored2.txt"
cmp -s "$WORK/stored1.txt" "$WORK/stored2.txt" || fail "a second image changed the standardisation"

# Tell the first ask's trials; the log holds, per trial, the standardised features of
# `features --standardize` (here: the fitted ones) at its pixel.
while IFS=, read -r id r c _; do
  if [ $(((r + c) % 8)) -eq 0 ]; then o=--success; else o=--failure; fi
  expect_ok "tell $id" session tell --db "$DB" --trial "$id" "$o"
done < <(tail -n +2 "$WORK/ask1.csv")
expect_ok "export" session export --db "$DB" --out "$WORK/trials.csv"
check "told trials hold the bank features of their pixels, standardised" '
asked = list(csv.reader(open(sys.argv[1])))[1:]
table = list(csv.reader(open(sys.argv[2])))
z = np.load(sys.argv[3])
assert table[0][:-2] == sys.argv[4].split(","), table[0][:3]
assert len(table) == 1 + len(asked)
for (t, r, c, _), row in zip(asked, table[1:]):
    x = np.array([float(v) for v in row[:-2]])
    want = z[int(r), int(c)].astype(np.float64)
    assert np.array_equal(x, want), (r, c, np.abs(x - want).max())
' "$WORK/ask1.csv" "$WORK/trials.csv" "$WORK/a_z.npy" "$NAMES"

# The posterior of the ask (criterion variance: the score is the posterior variance there)
# is what the session's model, saved and applied with predict --image, says at that pixel.
expect_ok "ask once more" session ask --db "$DB" --image "$A" --stride 2
cp "$OUT" "$WORK/ask3.csv"
expect_ok "session model" session model --db "$DB" --out "$WORK/s.sbm"
expect_ok "predict --image" predict --model "$WORK/s.sbm" --image "$A" --out "$WORK/pred"
check "predict --image at the asked pixel: the variance the ask scored" '
t, r, c, score = list(csv.reader(open(sys.argv[1])))[1]
maps = np.load(sys.argv[2])
assert maps.shape == (48, 64, 6), maps.shape
v = maps[int(r), int(c), 3]
assert abs(v - float(score)) <= 1e-12 * abs(v), (v, score)
' "$WORK/ask3.csv" "$WORK/pred/posterior.npy"
expect_ok "info of the session model" info --model "$WORK/s.sbm"
check "the session model carries the session standardisation" '
j = json.load(open(sys.argv[1]))
lines = [l.split("\t") for l in open(sys.argv[2]).read().strip().split("\n")]
assert j["standardization"]["mean"] == [float(l[1]) for l in lines]
assert j["standardization"]["sd"] == [float(l[2]) for l in lines]' "$OUT" "$WORK/stored1.txt"

# tell --image --pixel equals tell --features with the same standardised features.
cp "$DB" "$WORK/t1.db"
cp "$DB" "$WORK/t2.db"
[ ! -s "$DB-wal" ] || fail "the write-ahead log beside $DB is not empty after the commands"
[ ! -e "$DB-wait" ] || fail "the waiting file beside $DB is left after the commands"
expect_ok "tell --image --pixel" session tell --db "$WORK/t1.db" --image "$A" --pixel 17,42 --counts 2,1
x=$("$PY" -c 'import sys, numpy as np; print(",".join(repr(float(v)) for v in np.load(sys.argv[1])[17, 42]))' "$WORK/a_z.npy")
expect_ok "tell --features" session tell --db "$WORK/t2.db" --features "$x" --counts 2,1
expect_ok "export t1" session export --db "$WORK/t1.db" --out "$WORK/t1.csv"
expect_ok "export t2" session export --db "$WORK/t2.db" --out "$WORK/t2.csv"
cmp -s "$WORK/t1.csv" "$WORK/t2.csv" || fail "tell --image --pixel and tell --features told other trials"
where=$("$SQLITE" "$WORK/t1.db" "SELECT location FROM trials ORDER BY told_seq DESC LIMIT 1")
check "tell --pixel records the image and the pixel" 'assert json.loads(sys.argv[1]) == {"image": sys.argv[2], "row": 17, "col": 42}, sys.argv[1]' "$where" "$A"

# --- a session from a model file: its standardisation, and a pool of the active features only --
# A model of 6 bank features, 3 of them at precision 0, fitted from pixels of both images.
printf 'image,row,col,successes,failures\n%s,5,5,1,0\n%s,20,30,0,1\n%s,40,10,1,0\n%s,12,50,0,1\n' \
  "$A" "$A" "$B" "$B" >"$WORK/pixels.csv"
SUB=gauss_s2,log_s1,half_top_s3,agauss_s4_k1,sobel_a36,alog_s2_k4
expect_ok "fit --pixels" fit --pixels "$WORK/pixels.csv" --features "$SUB" --precision 0,2,0,1.5,0,0.5 \
  --model "$WORK/m.sbm"
expect_ok "info m" info --model "$WORK/m.sbm"
cp "$OUT" "$WORK/m.json"
MDB=$WORK/m.db
expect_ok "init --model" session init --db "$MDB" --model "$WORK/m.sbm" --criterion mean --relearn 0
status_check_standardized "$MDB" true
stored_standardization "$MDB" "$WORK/mstored.txt"
check "init --model keeps the model file standardisation" '
j = json.load(open(sys.argv[1]))
lines = [l.split("\t") for l in open(sys.argv[2]).read().strip().split("\n")]
assert [l[0] for l in lines] == sys.argv[3].split(",")
assert j["standardization"]["mean"] == [float(l[1]) for l in lines]
assert j["standardization"]["sd"] == [float(l[2]) for l in lines]' "$WORK/m.json" "$WORK/mstored.txt" "$SUB"
expect_ok "ask the model session" session ask --db "$MDB" --image "$B" --stride 2 --count 2
cp "$OUT" "$WORK/mask.csv"
expect_ok "model of the model session" session model --db "$MDB" --out "$WORK/m2.sbm"
expect_ok "predict with it" predict --model "$WORK/m2.sbm" --image "$B" --stride 2 --out "$WORK/mpred"
# (The first of a greedy batch only: the second is scored with the first as a fantasy trial.)
check "predict --image at the first asked pixel: the mean the ask scored" '
maps = np.load(sys.argv[2])
t, r, c, score = list(csv.reader(open(sys.argv[1])))[1]
m = maps[int(r) // 2, int(c) // 2, 2]
assert abs(m - float(score)) <= 1e-12 * abs(m), (r, c, m, score)
' "$WORK/mask.csv" "$WORK/mpred/posterior.npy"
while IFS=, read -r id _; do
  expect_ok "tell model session $id" session tell --db "$MDB" --trial "$id" --success
done < <(tail -n +2 "$WORK/mask.csv")
expect_ok "features raw b" features --image "$B" --out "$WORK/b_raw.npy"
expect_ok "export the model session" session export --db "$MDB" --out "$WORK/mtrials.csv"
# The features of precision 0 were not filtered for the pool, yet the trials hold them too:
# the bank's raw responses, scaled by the model's mean and sd (float32 arithmetic there, so
# compared to 1e-6).
check "trials of the model session hold all 6 features, standardised" '
asked = list(csv.reader(open(sys.argv[1])))[1:]
table = list(csv.reader(open(sys.argv[2])))
raw = np.load(sys.argv[3])
j = json.load(open(sys.argv[4]))
names = sys.argv[5].split(",")
cols = [names.index(n) for n in sys.argv[6].split(",")]
mean, sd = np.array(j["standardization"]["mean"]), np.array(j["standardization"]["sd"])
rows = table[1 + 4:]  # after the model file trials
assert len(rows) == len(asked), (len(rows), len(asked))
for (t, r, c, _), row in zip(asked, rows):
    x = np.array([float(v) for v in row[:-2]])
    want = (raw[int(r), int(c), cols].astype(np.float64) - mean) / sd
    assert np.allclose(x, want, rtol=1e-6, atol=1e-6), (x, want)
' "$WORK/mask.csv" "$WORK/mtrials.csv" "$WORK/b_raw.npy" "$WORK/m.json" "$NAMES" "$SUB"

# --- the three programs: PNG is read by smoothbeta-image, other images by smoothbeta-full -------
# The same pixels as a PNG (libpng, in smoothbeta-image) and as the PPM (OpenCV, handed over
# to smoothbeta-full), and as 8- and 16-bit grey PNGs (the 16-bit one is OpenCV's too): each
# pair gives the same answer to the same ask of identical sessions.
"$PY" - "$WORK" <<'EOF2' || fail "cannot write the PNG copies"
import sys
import numpy as np
from PIL import Image
w = sys.argv[1]
data = open(w + "/a.ppm", "rb").read()
rgb = np.frombuffer(data[len(b"P6\n64 48\n255\n"):], np.uint8).reshape(48, 64, 3)
Image.fromarray(rgb).save(w + "/a.png")
grey = rgb[:, :, 1]
Image.fromarray(grey).save(w + "/grey8.png")
Image.fromarray(grey.astype(np.uint16) * 257).save(w + "/grey16.png")  # v * 257 >> 8 == v
EOF2
same_ask() {  # same_ask IMAGE1 IMAGE2
  local one two
  for image in "$1" "$2"; do
    rm -f "$WORK/pair.db"*
    "$BIN" session init --db "$WORK/pair.db" --features "$NAMES" --criterion variance \
      --relearn 0 >/dev/null || fail "init for $image"
    expect_ok "ask $image" session ask --db "$WORK/pair.db" --image "$image" --stride 4 --count 3
    if [ -z "${one:-}" ]; then one=$(cat "$OUT"); else two=$(cat "$OUT"); fi
  done
  checks=$((checks + 1))
  [ "$one" = "$two" ] || fail "the asks on $1 and $2 differ: $one / $two"
}
same_ask "$WORK/a.png" "$A"
same_ask "$WORK/grey8.png" "$WORK/grey16.png"
# Without smoothbeta-full beside them, smoothbeta and smoothbeta-image still ask about a PNG,
# and say what is missing for any other image.
mkdir -p "$WORK/partial"
cp "$BIN" "$(dirname "$BIN")/smoothbeta-image" "$WORK/partial/"
rm -f "$WORK/pair.db"*
"$WORK/partial/smoothbeta" session init --db "$WORK/pair.db" --features "$NAMES" >/dev/null ||
  fail "init with the partial install"
"$WORK/partial/smoothbeta" session ask --db "$WORK/pair.db" --image "$WORK/a.png" >/dev/null ||
  fail "a PNG needs smoothbeta-full"
checks=$((checks + 1))
if "$WORK/partial/smoothbeta" session ask --db "$WORK/pair.db" --image "$A" >/dev/null 2>"$WORK/err"; then
  fail "a PPM was read without smoothbeta-full"
fi
grep -q "needs smoothbeta-full" "$WORK/err" || fail "the message does not name smoothbeta-full: $(cat "$WORK/err")"

# --- bad input: exit 2, one line, the database byte for byte as it was ---------------------------
# refused DESCRIPTION DB FRAGMENT ARGS...
refused() {
  local what=$1 db=$2 fragment=$3 before
  shift 3
  before=$(sha256sum "$db" | cut -d' ' -f1)
  expect_error "$what" "$WORK/no-output" "$fragment" "$@"
  [ "$(sha256sum "$db" | cut -d' ' -f1)" = "$before" ] || fail "$what: the database changed"
  [ ! -s "$db-wal" ] || fail "$what: left a write-ahead log"
  [ ! -e "$db-wait" ] || fail "$what: left the waiting file (store_sqlite.hpp) behind"
}
FRESH=$WORK/fresh.db
expect_ok "init fresh" session init --db "$FRESH" --features "$NAMES"
refused "tell --pixel without a standardisation" "$FRESH" "no standardisation yet" \
  session tell --db "$FRESH" --image "$A" --pixel 1,1 --success
refused "a first ask that fails stores no standardisation" "$FRESH" "more than the" \
  session ask --db "$FRESH" --image "$A" --stride 16 --count 13
status_check_standardized "$FRESH" false
refused "pixel below the image" "$DB" "outside" session tell --db "$DB" --image "$A" --pixel 48,0 --success
refused "pixel right of the image" "$DB" "outside" session tell --db "$DB" --image "$A" --pixel 0,64 --failure
refused "pixel not two numbers" "$DB" "ROW,COL" session tell --db "$DB" --image "$A" --pixel 3 --failure
refused "pixel without image" "$DB" "go together" session tell --db "$DB" --pixel 3,3 --failure
refused "missing image (ask)" "$DB" "cannot open" session ask --db "$DB" --image "$WORK/none.png"
refused "missing image (tell)" "$DB" "cannot open" session tell --db "$DB" --image "$WORK/none.png" --pixel 1,1 --success
printf 'not an image' >"$WORK/text.png"
refused "not an image" "$DB" "not an image format" session ask --db "$DB" --image "$WORK/text.png"
head -c 500 "$A" >"$WORK/cut.ppm"
refused "truncated image" "$DB" "cannot decode" session tell --db "$DB" --image "$WORK/cut.ppm" --pixel 1,1 --success
refused "roi outside the image" "$DB" "does not fit" session ask --db "$DB" --image "$A" --roi 40,0,30,10
refused "roi malformed" "$DB" "x,y,w,h" session ask --db "$DB" --image "$A" --roi 1,2,3
refused "stride 0" "$DB" "--stride" session ask --db "$DB" --image "$A" --stride 0
refused "stride without image" "$DB" "need --image" session ask --db "$DB" --pool "$WORK/trials.csv" --stride 2
refused "pool and image" "$DB" "excludes" session ask --db "$DB" --pool "$WORK/trials.csv" --image "$A"
refused "image and features" "$DB" "exactly one of" session tell --db "$DB" --image "$A" --pixel 1,1 --features 1 --success
"$BIN" session init --db "$WORK/uv.db" --features u,v >/dev/null || fail "init u,v"
refused "features not of the bank" "$WORK/uv.db" "not all descriptor-bank features" \
  session ask --db "$WORK/uv.db" --image "$A"

# A session of features that need depth (the height and value channels): asked and told with
# --depth, refused by name without it.
"$PY" -c '
import sys, numpy as np
h = int(sys.argv[2]); w = int(sys.argv[3])
d = 1.2 - 0.3 * np.arange(h)[:, None] / h + np.zeros((1, w))
d[h // 3:h // 2, w // 3:w // 2] -= 0.04
np.save(sys.argv[1], d.astype(np.float32))' "$WORK/depth.npy" 48 64 ||
  fail "writing the depth"
"$BIN" session init --db "$WORK/depth.db" --features "gauss_s0,height:gauss_s2,value:log_s1" \
  --criterion variance --relearn 0 >/dev/null || fail "init with depth features"
refused "ask without depth" "$WORK/depth.db" "needs a depth image" \
  session ask --db "$WORK/depth.db" --image "$A"
expect_ok "ask with depth" session ask --db "$WORK/depth.db" --image "$A" --depth "$WORK/depth.npy" \
  --count 2
expect_ok "tell with depth" session tell --db "$WORK/depth.db" --image "$A" --pixel 1,1 \
  --depth "$WORK/depth.npy" --success
refused "depth without image" "$WORK/depth.db" "--depth need" \
  session ask --db "$WORK/depth.db" --pool "$WORK/trials.csv" --depth "$WORK/depth.npy"

if [ "$failed" -ne 0 ]; then
  echo "cli_session_image_test: $failed of $checks checks failed" >&2
  exit 1
fi
echo "cli_session_image_test: all $checks checks passed"
