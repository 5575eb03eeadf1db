#!/usr/bin/env bash
# Regenerates the committed seed corpora of fuzz/corpus/ (fuzz/README.md): small valid inputs of
# every kind each reader takes, from which libFuzzer's mutations start. Needs a built `smoothbeta`
# (first argument, default build/bin/smoothbeta) and Debian's python3 with numpy and PIL.
set -euo pipefail
cd "$(dirname "$0")"
sb=$(realpath "${1:-../build/bin/smoothbeta}")
py=/usr/bin/python3
data=../tests/data
out=corpus
tmp=$(mktemp -d) && trap 'rm -rf "$tmp"' EXIT
# Inputs that once failed a run (regress_*, kept as regression seeds) are not made here: they
# are carried over.
mkdir -p "$tmp/regress"
find "$out" -name 'regress_*' -exec cp --parents {} "$tmp/regress" \; 2>/dev/null || true
rm -rf "$out" && mkdir -p "$out"/{csv,npy,model,views,image,session}
(cd "$tmp/regress" && find . -type f -exec cp --parents {} "$OLDPWD" \;)

# CSV: the tests' training and query files, and the syntax's corners.
cp $data/cli_train.csv $data/cli_query.csv "$out/csv/"
printf 'a,b,successes,failures\r\n1,2,1,0\r\n\r\n-3e-2,+4.5,0,1\r\n' > "$out/csv/crlf.csv"
printf '"x, quoted",y\n1,nan\ninf,-inf\n' > "$out/csv/quoted_nonfinite.csv"
printf 'only_header\n' > "$out/csv/header_only.csv"

# .npy: both dtypes, 1 to 3 dimensions, a scalar, format 2.0 and a Fortran-order array.
$py - "$out/npy" <<'PY'
import sys, numpy as np
d = sys.argv[1]
np.save(d + "/f4_2d.npy", np.arange(12, dtype="<f4").reshape(3, 4))
np.save(d + "/f8_1d.npy", np.linspace(-1, 1, 5))
np.save(d + "/f4_3d.npy", np.ones((2, 2, 3), dtype="<f4"))
np.save(d + "/f8_scalar.npy", np.float64(3.5))
np.save(d + "/fortran.npy", np.asfortranarray(np.eye(3)))
np.save(d + "/big_endian.npy", np.arange(4, dtype=">f8"))
np.lib.format.write_array(open(d + "/v2.npy", "wb"), np.zeros((2, 2)), version=(2, 0))
PY

# Model payloads (fuzz_model frames them itself): the frame is 20 bytes before, 4 after.
payload() { $py -c 'import sys; b = open(sys.argv[1], "rb").read(); open(sys.argv[2], "wb").write(b[20:-4])' "$1" "$2"; }
payload $data/model_v1.sbm "$out/model/v1_payload"
"$sb" fit --data $data/cli_train.csv --model "$tmp/fit.sbm" >/dev/null
payload "$tmp/fit.sbm" "$out/model/fitted_payload"
"$sb" fit --data $data/cli_train.csv --precision 0.5,2 --model "$tmp/fixed.sbm" >/dev/null
payload "$tmp/fixed.sbm" "$out/model/fixed_payload"
# An adaptive prior with its regression's reference (format version 4).
"$sb" fit --data $data/cli_train.csv --prior adaptive --model "$tmp/adaptive.sbm" >/dev/null
payload "$tmp/adaptive.sbm" "$out/model/adaptive_payload"

# views.json: with and without cameras and optional files.
cat > "$out/views/plain.json" <<'JSON'
{"object": "synthetic", "views": [
 {"index": 0, "image": "views.json", "mask": "views.json", "graspable": true},
 {"index": 1, "image": "views.json", "mask": "views.json", "probability": "views.json",
  "graspable": false}]}
JSON
cat > "$out/views/camera.json" <<'JSON'
{"object": "mug", "views": [{"index": 3, "image": "views.json", "mask": "views.json",
 "depth": "views.json", "segmentation": "views.json", "graspable": true,
 "camera": {"intrinsics": [579.4, 0, 320, 0, 579.4, 240, 0, 0, 1],
  "rotation": [0, -0.5, 0.866, -1, 0, 0, 0, -0.866, -0.5], "position": [0.5, 0, 0.35],
  "azimuth": 180, "elevation": 30, "distance": 0.6, "lookat": [0, 0, 0.05], "fovy": 45,
  "object": "mug", "object_body": 2, "ground_truth": "abc", "lights": [1, 2]}}]}
JSON

# Images: PNG of every colour type, JPEG (baseline and progressive), BMP, PPM, PGM, TIFF.
$py - "$out/image" <<'PY'
import sys, numpy as np
from PIL import Image
d = sys.argv[1]
rgb = Image.fromarray((np.arange(8 * 6 * 3) * 7 % 256).astype(np.uint8).reshape(6, 8, 3))
rgb.save(d + "/rgb.png"); rgb.convert("L").save(d + "/gray.png")
rgb.convert("RGBA").save(d + "/rgba.png"); rgb.convert("P").save(d + "/palette.png")
rgb.save(d + "/interlaced.png", interlace=1)
Image.fromarray((np.arange(48, dtype=np.uint16).reshape(6, 8) * 1000)).save(d + "/gray16.png")
rgb.save(d + "/baseline.jpg", quality=90); rgb.save(d + "/progressive.jpg", progressive=True)
rgb.save(d + "/image.bmp"); rgb.save(d + "/image.ppm"); rgb.convert("L").save(d + "/image.pgm")
rgb.save(d + "/image.tiff")
PY

# Session databases: a new one, and one with asked and told trials.
"$sb" session init --db "$tmp/new.db" --features a,b >/dev/null
"$sb" session init --db "$tmp/used.db" --features a,b --relearn 0 >/dev/null
printf 'a,b\n0,0\n1,1\n2,0.5\n' > "$tmp/pool.csv"
"$sb" session ask --db "$tmp/used.db" --pool "$tmp/pool.csv" --count 2 >/dev/null
"$sb" session tell --db "$tmp/used.db" --trial 1 --success >/dev/null
for db in new used; do
  sqlite3 "$tmp/$db.db" 'PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode=DELETE;' >/dev/null
  cp "$tmp/$db.db" "$out/session/$db.db"
done
echo "fuzz corpora written to $(pwd)/$out"
