#!/usr/bin/env bash
# End to end: images as pools and trials (predict, score, select and fit with --image or
# --pixels) against the route through files: `features` (.npy, standardised with the same
# statistics), the model's columns picked by numpy, then predict --data, score/select --pool
# and fit --data on those. Small images made here; bad input exits 2 and leaves nothing.
#   usage: cli_image_test.sh <path to smoothbeta> <tests/data folder>
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 <smoothbeta> <tests/data>" >&2
  exit 2
fi
BIN=$1
DATA=$2
PY=/usr/bin/python3  # Debian's interpreter, with Debian's numpy
if ! "$PY" -c 'import numpy' 2>/dev/null; then
  echo "cli_image_test: $PY cannot import numpy; run scripts/install-deps.sh" >&2
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-image.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# check DESCRIPTION PYTHON [ARGS...]: the Python snippet (numpy as np, sys.argv = ARGS) must
# exit 0.
check() {
  local what=$1 code=$2
  shift 2
  "$PY" -c "import sys, json, csv
import numpy as np
$code" "$@" || fail "$what"
}

# noise_png PATH W H SEED: seeded random colours, smoothed a little (so the filters see
# structure), written as an 8-bit RGB PNG by hand (zlib, no imaging library).
noise_png() {
  "$PY" - "$@" <<'EOF'
import struct, sys, zlib
import numpy as np
path, w, h, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
a = np.random.default_rng(seed).random((h + 2, w + 2, 3))
a = (a[:-2, :-2] + a[1:-1, 1:-1] + a[2:, 2:]) / 3  # a little smoothing
a = (a * 255).astype(np.uint8)
rows = b"".join(b"\x00" + a[y].tobytes() for y in range(h))
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
with open(path, "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
EOF
}

mkdir -p "$WORK/imgs"
noise_png "$WORK/imgs/a.png" 64 48 1 || { echo "cannot write a PNG" >&2; exit 2; }
noise_png "$WORK/imgs/b.png" 64 48 2
noise_png "$WORK/new.png" 64 48 3  # an image no model has seen
FEATURES=gauss_s2,log_s1,half_top_s3,agauss_s4_k1,sobel_a36,alog_s2_k4
expect_ok "names" features --names
cp "$OUT" "$WORK/names.txt"

# Trials as pixels of a.png and b.png (paths relative to the CSV's folder), seeded.
"$PY" - "$WORK/trials.csv" <<'EOF'
import sys
import numpy as np
rng = np.random.default_rng(5)
with open(sys.argv[1], "w") as f:
    f.write("image,row,col,successes,failures\n")
    for i in range(24):
        s = int(rng.integers(0, 3))
        f.write(f"imgs/{'ab'[i % 2]}.png,{rng.integers(0, 48)},{rng.integers(0, 64)},{s},{3 - s}\n")
EOF

# --- the standardisation: one image's statistics, given or fitted ----------------------------
expect_ok "fit-standardize on a" features --image "$WORK/imgs/a.png" --out "$WORK/fa.npy" \
  --fit-standardize "$WORK/scale_a.csv"
expect_ok "features of b, same statistics" features --image "$WORK/imgs/b.png" \
  --out "$WORK/fb.npy" --standardize "$WORK/scale_a.csv"

# --- fit --pixels against fit --data on the same features ------------------------------------
expect_ok "fit --pixels" fit --pixels "$WORK/trials.csv" --features "$FEATURES" \
  --standardize "$WORK/scale_a.csv" --max-evaluations 40 --model "$WORK/px.sbm"
# The equivalent feature CSV, from the .npy files.
check "feature CSV written" '
names = open(sys.argv[1]).read().split()
want = sys.argv[2].split(",")
cols = [names.index(n) for n in want]
f = {"imgs/a.png": np.load(sys.argv[3]), "imgs/b.png": np.load(sys.argv[4])}
rows = list(csv.reader(open(sys.argv[5])))[1:]
with open(sys.argv[6], "w") as out:
    out.write(",".join(want) + ",successes,failures\n")
    for img, r, c, s, u in rows:
        v = f[img][int(r), int(c), cols].astype(np.float64)
        out.write(",".join(repr(float(x)) for x in v) + f",{s},{u}\n")
' "$WORK/names.txt" "$FEATURES" "$WORK/fa.npy" "$WORK/fb.npy" "$WORK/trials.csv" "$WORK/feat.csv"
expect_ok "fit --data" fit --data "$WORK/feat.csv" --max-evaluations 40 --model "$WORK/csv.sbm"
expect_ok "info px" info --model "$WORK/px.sbm"
cp "$OUT" "$WORK/px.json"
expect_ok "info csv" info --model "$WORK/csv.sbm"
cp "$OUT" "$WORK/csv.json"
check "fit --pixels equals fit --data (precisions, loss, names), and keeps the statistics" '
p, c = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
for key in ("features", "precision", "loss", "trials", "alpha0", "beta0"):
    assert p[key] == c[key], (key, p[key], c[key])
assert p["format_version"] == 4 and c["standardization"] is None
rows = list(csv.reader(open(sys.argv[3])))
names = rows[0]
for k, n in enumerate(p["features"]):
    assert p["standardization"]["mean"][k] == float(rows[1][names.index(n)])
    assert p["standardization"]["sd"][k] == float(rows[2][names.index(n)])
' "$WORK/px.json" "$WORK/csv.json" "$WORK/scale_a.csv"
# Fitted on the file's images: with trials on a.png only, the statistics are a.png's.
grep -E '^(image|imgs/a)' "$WORK/trials.csv" >"$WORK/trials_a.csv"
expect_ok "fit --pixels, fitted statistics" fit --pixels "$WORK/trials_a.csv" \
  --features "$FEATURES" --precision 1,0,2,0.5,0,1 --model "$WORK/pxa.sbm"
expect_ok "info pxa" info --model "$WORK/pxa.sbm"
check "statistics fitted on every pixel of the file's image" '
p = json.load(open(sys.argv[1]))
rows = list(csv.reader(open(sys.argv[2])))
for k, n in enumerate(p["features"]):
    assert p["standardization"]["mean"][k] == float(rows[1][rows[0].index(n)]), n
    assert p["standardization"]["sd"][k] == float(rows[2][rows[0].index(n)]), n
' "$OUT" "$WORK/scale_a.csv"

# --- predict --image against features + predict --data on an .npy pool -----------------------
MODEL=$WORK/px.sbm
for layout in "1:" "2:5,3,50,40"; do
  stride=${layout%%:*}
  roi=${layout#*:}
  roi_args=()
  [ -n "$roi" ] && roi_args=(--roi "$roi")
  expect_ok "predict --image stride $stride" predict --model "$MODEL" --image "$WORK/new.png" \
    --stride "$stride" "${roi_args[@]}" --out "$WORK/maps$stride" --control-sigma 3 --best mean
  cp "$OUT" "$WORK/best$stride.json"
  # The default rule, and the lower bound over every candidate, against the maps it wrote.
  expect_ok "predict --image default rule" predict --model "$MODEL" --image "$WORK/new.png" \
    --stride "$stride" "${roi_args[@]}" --out "$WORK/maps_default$stride"
  cp "$OUT" "$WORK/default$stride.json"
  expect_ok "predict --image --best lower" predict --model "$MODEL" --image "$WORK/new.png" \
    --stride "$stride" "${roi_args[@]}" --out "$WORK/maps_lower$stride" --best lower
  check "the best point of each rule (stride $stride)" '
m = np.load(sys.argv[1])
d, l = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
lower = m[:, :, 4].ravel()
assert l["rule"] == "lower" and l["candidate"] == int(np.argmax(lower)), (l, np.argmax(lower))
assert l["score"] == lower[l["candidate"]] == l["lower"]
assert d["rule"] == "lower+object" and d["score"] == lower[d["candidate"]], d
assert d["on_object"] or d["candidate"] == l["candidate"], d
' "$WORK/maps_default$stride/posterior.npy" "$WORK/default$stride.json" "$OUT"
  expect_ok "features of new" features --image "$WORK/new.png" --stride "$stride" \
    "${roi_args[@]}" --standardize "$WORK/scale_a.csv" --out "$WORK/fn$stride.npy"
  check "model columns as a 2-D pool" '
names = open(sys.argv[1]).read().split()
cols = [names.index(n) for n in sys.argv[2].split(",")]
f = np.load(sys.argv[3])
np.save(sys.argv[4], np.ascontiguousarray(f[:, :, cols].reshape(-1, len(cols)), dtype=np.float64))
' "$WORK/names.txt" "$FEATURES" "$WORK/fn$stride.npy" "$WORK/pool$stride.npy"
  expect_ok "predict --data npy" predict --model "$MODEL" --data "$WORK/pool$stride.npy" \
    --out "$WORK/pred$stride.csv"
  check "predict --image equals predict --data (stride $stride)" '
m = np.load(sys.argv[1])
p = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1)
assert m.shape[2] == 6 and m.dtype == np.float64, m.shape
assert np.array_equal(m.reshape(-1, 6), p), np.abs(m.reshape(-1, 6) - p).max()
b = json.load(open(sys.argv[3]))
stride, x0, y0 = int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
i = int(np.argmax(m[:, :, 2]))
assert b["candidate"] == i
gy, gx = divmod(i, m.shape[1])
assert (b["row"], b["col"]) == (y0 + gy * stride, x0 + gx * stride), b
assert (b["mean"], b["lower"], b["upper"]) == tuple(m[gy, gx, [2, 4, 5]]), b
r = b["control_error_aware"]
assert r["expected"] <= b["mean"] and r["sigma"] == 3
png = open(sys.argv[7], "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n"
w, h = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
assert (w, h) == (2 * int(sys.argv[8]), int(sys.argv[9])), (w, h)
' "$WORK/maps$stride/posterior.npy" "$WORK/pred$stride.csv" "$WORK/best$stride.json" \
    "$stride" "$([ -n "$roi" ] && echo 5 || echo 0)" "$([ -n "$roi" ] && echo 3 || echo 0)" \
    "$WORK/maps$stride/grasp_map.png" "$([ -n "$roi" ] && echo 50 || echo 64)" \
    "$([ -n "$roi" ] && echo 40 || echo 48)"

  # --- score and select --image against --pool on the same pool ------------------------------
  expect_ok "score --image" score --model "$MODEL" --image "$WORK/new.png" --stride "$stride" \
    "${roi_args[@]}" --criterion ei --out "$WORK/si.csv"
  expect_ok "score --pool npy" score --model "$MODEL" --pool "$WORK/pool$stride.npy" \
    --criterion ei --out "$WORK/sp.csv"
  expect_ok "select --image" select --model "$MODEL" --image "$WORK/new.png" \
    --stride "$stride" "${roi_args[@]}" --criterion ei --count 4 --out "$WORK/ci.csv"
  cp "$OUT" "$WORK/ci.txt"
  expect_ok "select --pool npy" select --model "$MODEL" --pool "$WORK/pool$stride.npy" \
    --criterion ei --count 4 --out "$WORK/cp.csv"
  check "score/select --image agree with --pool (stride $stride)" '
si = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
sp = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1)
ci = np.loadtxt(sys.argv[3], delimiter=",", skiprows=1)
cp = np.loadtxt(sys.argv[4], delimiter=",", skiprows=1)
stride, x0, y0, cols = (int(a) for a in sys.argv[5:9])
assert np.array_equal(si[:, 2:], sp)
assert np.array_equal(ci[:, 0], cp[:, 0]) and np.array_equal(ci[:, 3], cp[:, 1])
for idx, row, col in ci[:, :3]:
    gy, gx = divmod(int(idx), cols)
    assert (row, col) == (y0 + gy * stride, x0 + gx * stride), (idx, row, col)
for i in range(len(si)):
    gy, gx = divmod(i, cols)
    assert tuple(si[i, :2]) == (y0 + gy * stride, x0 + gx * stride)
lines = open(sys.argv[9]).read().splitlines()[1:]
assert [l.split(":")[0] for l in lines] == ["pool row %d" % v for v in ci[:, 0]], lines
' "$WORK/si.csv" "$WORK/sp.csv" "$WORK/ci.csv" "$WORK/cp.csv" "$stride" \
    "$([ -n "$roi" ] && echo 5 || echo 0)" "$([ -n "$roi" ] && echo 3 || echo 0)" \
    "$("$PY" -c "import numpy as np; print(np.load('$WORK/maps$stride/posterior.npy').shape[1])")" \
    "$WORK/ci.txt"
done

# --standardize instead of the model file's statistics: the CSV-fitted model (the same trials
# and precisions, no statistics of its own) with a.png's scaler gives the same maps.
expect_ok "predict --standardize" predict --model "$WORK/csv.sbm" --image "$WORK/new.png" \
  --standardize "$WORK/scale_a.csv" --out "$WORK/maps_s"
check "--standardize gives the model file's maps" '
assert np.array_equal(np.load(sys.argv[1]), np.load(sys.argv[2]))
' "$WORK/maps_s/posterior.npy" "$WORK/maps1/posterior.npy"

# --- version 1 model files ---------------------------------------------------------------------
expect_ok "info v1" info --model "$DATA/model_v1.sbm"
check "a version 1 file says it carries no standardisation" '
j = json.load(open(sys.argv[1]))
assert j["format_version"] == 1 and j["standardization"] is None, j
' "$OUT"

# --- bad input: exit 2, one line, nothing left behind ---------------------------------------
expect_ok "a model on CSV features" fit --data "$DATA/cli_train.csv" --precision 1,2 \
  --model "$WORK/uv.sbm"
expect_error "features not the bank's" "$WORK/bad" "'u', 'v'" \
  predict --model "$WORK/uv.sbm" --image "$WORK/new.png" --out "$WORK/bad"
expect_error "missing image" "$WORK/bad" "cannot open" \
  predict --model "$MODEL" --image "$WORK/none.png" --out "$WORK/bad"
expect_error "roi outside" "$WORK/bad" "does not fit" \
  predict --model "$MODEL" --image "$WORK/new.png" --roi 10,10,60,10 --out "$WORK/bad"
expect_error "both sources" "$WORK/bad" "excludes" \
  predict --model "$MODEL" --image "$WORK/new.png" --data "$WORK/pool1.npy" --out "$WORK/bad"
expect_error "no source" "$WORK/bad.csv" "either --data or --image" \
  predict --model "$MODEL" --out "$WORK/bad.csv"
expect_error "--stride without --image" "$WORK/bad.csv" "need --image" \
  predict --model "$MODEL" --data "$WORK/pool1.npy" --stride 2 --out "$WORK/bad.csv"
expect_error "negative sigma" "$WORK/bad" "--control-sigma" \
  predict --model "$MODEL" --image "$WORK/new.png" --control-sigma -1 --out "$WORK/bad"
expect_error "predict --best unknown" "$WORK/bad" "--best: 'median' is not a best-point rule" \
  predict --model "$MODEL" --image "$WORK/new.png" --best median --out "$WORK/bad"
expect_error "predict --best robust without --control-sigma" "$WORK/bad" "give --control-sigma" \
  predict --model "$MODEL" --image "$WORK/new.png" --best robust --out "$WORK/bad"
expect_error "predict --best with --data" "$WORK/bad.csv" "--best needs --image" \
  predict --model "$MODEL" --data "$WORK/pool1.npy" --best mean --out "$WORK/bad.csv"
expect_error "npy of the wrong width" "$WORK/bad.csv" "has 6 columns, but the model" \
  predict --model "$WORK/uv.sbm" --data "$WORK/pool1.npy" --out "$WORK/bad.csv"
"$PY" -c "import numpy as np; np.save('$WORK/three.npy', np.zeros((2, 3, 6)))"
expect_error "npy of 3 dimensions" "$WORK/bad.csv" "is 2-D" \
  score --model "$MODEL" --pool "$WORK/three.npy" --criterion ei --out "$WORK/bad.csv"
expect_error "count above the pool" "$WORK/bad.csv" "more than the" \
  select --model "$MODEL" --image "$WORK/new.png" --stride 16 --criterion ei --count 13 \
  --out "$WORK/bad.csv"
expect_error "unknown bank feature" "$WORK/bad.sbm" "'nope'" \
  fit --pixels "$WORK/trials.csv" --features gauss_s0,nope --model "$WORK/bad.sbm"
printf 'image,row,col,successes,failures\nimgs/a.png,48,0,1,0\nimgs/a.png,1,1,0,1\n' \
  >"$WORK/outside.csv"
expect_error "pixel outside its image" "$WORK/bad.sbm" "lies outside imgs/a.png" \
  fit --pixels "$WORK/outside.csv" --features gauss_s0 --precision 1 --model "$WORK/bad.sbm"
printf 'image,row,successes,failures\nimgs/a.png,4,1,0\n' >"$WORK/nocol.csv"
expect_error "no col column" "$WORK/bad.sbm" "no column named 'col'" \
  fit --pixels "$WORK/nocol.csv" --model "$WORK/bad.sbm"
printf 'image,row,col,successes,failures\nimgs/c.png,4,4,1,0\n' >"$WORK/noimg.csv"
expect_error "missing trial image" "$WORK/bad.sbm" "imgs/c.png" \
  fit --pixels "$WORK/noimg.csv" --features gauss_s0 --precision 1 --model "$WORK/bad.sbm"

# The images a pixel file names are inputs: the model may not overwrite one (issue 11).
cp "$WORK/imgs/a.png" "$WORK/a_copy.png"
printf 'image,row,col,successes,failures\na_copy.png,4,4,1,0\na_copy.png,5,5,0,1\n' >"$WORK/self.csv"
before=$(sha256sum "$WORK/a_copy.png")
expect_error "model over a trial image" "$WORK/none" "an image of --pixels" \
  fit --pixels "$WORK/self.csv" --features gauss_s0 --precision 1 --model "$WORK/a_copy.png"
[ "$(sha256sum "$WORK/a_copy.png")" = "$before" ] || fail "model over a trial image: the image changed"
expect_error "empty --features" "$WORK/bad.sbm" "--features: an empty list" \
  fit --pixels "$WORK/trials.csv" --features '' --model "$WORK/bad.sbm"
printf 'gauss_s0,not_a_bank_feature\n0,0\n1,1\n' >"$WORK/foreign_scale.csv"
expect_error "scaler with a column not of the bank" "$WORK/bad.sbm" "'not_a_bank_feature' is not a feature" \
  fit --pixels "$WORK/trials.csv" --features gauss_s0 --standardize "$WORK/foreign_scale.csv" \
  --precision 1 --model "$WORK/bad.sbm"

echo "cli_image_test: $checks commands run, $failed checks failed"
[ "$failed" -eq 0 ]
