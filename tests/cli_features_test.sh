#!/usr/bin/env bash
# End-to-end checks of `smoothbeta features`: an image in, an .npy file numpy reads out.
#   usage: cli_features_test.sh <path to smoothbeta>
# Prints every check that failed and exits non-zero if any did.
set -u

if [ $# -ne 1 ]; then
  echo "usage: $0 <smoothbeta>" >&2
  exit 2
fi
BIN=$1
PY=/usr/bin/python3  # Debian's interpreter, with Debian's numpy (scripts/install-deps.sh)
if ! "$PY" -c 'import numpy' 2>/dev/null; then
  echo "cli_features_test: $PY cannot import numpy; run scripts/install-deps.sh" >&2
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/smoothbeta-features.XXXXXX") || exit 2
trap 'rm -rf "$WORK"' EXIT
# shellcheck source=tests/cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"

# npy_check FILE PYTHON-EXPRESSION: true over the array `a` that numpy.load reads from FILE.
npy_check() {
  "$PY" -c 'import sys
import numpy as np
a = np.load(sys.argv[1])
sys.exit(0 if eval(sys.argv[2]) else 1)' "$1" "$2" || fail "$1: not true: $2"
}

# make_png PATH W H [BYTES]: a W x H RGB PNG written by hand (zlib + struct: no imaging
# library needed). Colours vary in both directions so that the saturation, which the bank
# filters, is not flat. With BYTES, the pixel data are only that many zeros: a header that
# claims W x H without the pixels.
make_png() {
  "$PY" - "$@" <<'EOF'
import struct, sys, zlib
path, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
if len(sys.argv) > 4:
    rows = b"\0" * int(sys.argv[4])
else:
    rows = b"".join(
        b"\x00" + b"".join(bytes((x * 255 // w, y * 255 // h, (x * y) % 256)) for x in range(w))
        for y in range(h))
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
with open(path, "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
EOF
}

IMG=$WORK/x.png
FEATS=$WORK/f.npy
make_png "$IMG" 40 30 || { echo "cli_features_test: cannot write a PNG" >&2; exit 2; }

# --- help --------------------------------------------------------------------------------------
expect_ok "features --help" features --help
grep -q "Usage:" "$OUT" || fail "features --help prints no usage"
expect_ok "--help" --help
grep -q "features" "$OUT" || fail "--help does not list the features subcommand"

# --- the features and their shape ---------------------------------------------------------------
expect_ok "features, stride 2" features --image "$IMG" --out "$FEATS" --stride 2
[ "$(cat "$OUT")" = "wrote 15 x 20 x 151 features of $IMG to $FEATS" ] ||
  fail "summary line: $(cat "$OUT")"
npy_check "$FEATS" 'a.shape == (15, 20, 151) and a.dtype == np.float32'
npy_check "$FEATS" 'np.isfinite(a).all()'
npy_check "$FEATS" '(a.std(axis=(0, 1)) > 0).sum() > 100'  # most filters respond to the pattern
# numpy can memory-map it: the data start on a 64-byte boundary, as numpy.save writes them.
npy_check "$FEATS" 'np.load(sys.argv[1], mmap_mode="r").offset % 64 == 0'

# H' = ceil(H / K), W' = ceil(W / K) (the image is 30 rows by 40 columns).
for case in "1 30 40" "3 10 14" "7 5 6" "40 1 1" "1000 1 1"; do
  read -r stride rows cols <<<"$case"
  expect_ok "stride $stride" features --image "$IMG" --out "$WORK/s$stride.npy" --stride "$stride"
  npy_check "$WORK/s$stride.npy" "a.shape == ($rows, $cols, 151)"
done
# A stride keeps every K-th pixel of the full-resolution responses.
"$PY" -c 'import sys
import numpy as np
full, step = np.load(sys.argv[1]), np.load(sys.argv[2])
sys.exit(0 if np.allclose(full[::3, ::3], step, rtol=1e-5, atol=1e-6) else 1)' \
  "$WORK/s1.npy" "$WORK/s3.npy" || fail "stride 3 is not every third pixel of stride 1"

expect_ok "roi" features --image "$IMG" --out "$WORK/roi.npy" --roi 5,4,20,10 --stride 3
npy_check "$WORK/roi.npy" 'a.shape == (4, 7, 151)'
expect_ok "roi, stride 1" features --image "$IMG" --out "$WORK/roi1.npy" --roi 5,4,20,10
# The filters see the image around the region: its responses are those of the whole image.
"$PY" -c 'import sys
import numpy as np
full, roi = np.load(sys.argv[1]), np.load(sys.argv[2])
sys.exit(0 if np.allclose(full[4:14, 5:25], roi, rtol=1e-5, atol=1e-6) else 1)' \
  "$WORK/s1.npy" "$WORK/roi1.npy" || fail "the roi's responses differ from the whole image's"
expect_ok "roi, the whole image" features --image "$IMG" --out "$WORK/roi_all.npy" --roi 0,0,40,30
npy_check "$WORK/roi_all.npy" 'a.shape == (30, 40, 151)'

# --- names --------------------------------------------------------------------------------------
expect_ok "--names" features --names
[ "$(wc -l <"$OUT")" -eq 151 ] || fail "--names printed $(wc -l <"$OUT") lines, expected 151"
[ "$(sort -u "$OUT" | wc -l)" -eq 151 ] || fail "--names printed duplicate names"
! grep -qvE '^[a-z0-9_]+$' "$OUT" || fail "--names printed an odd name: $(grep -vE '^[a-z0-9_]+$' "$OUT")"
cp "$OUT" "$WORK/names"
expect_ok "--names with an image" features --names --image "$IMG" --out "$WORK/both.npy" --stride 5
[ "$(head -n 151 "$OUT")" = "$(cat "$WORK/names")" ] || fail "--names with an image: other names"
[ "$(sed -n 152p "$OUT")" = "wrote 6 x 8 x 151 features of $IMG to $WORK/both.npy" ] ||
  fail "--names with an image: no summary line: $(tail -n 1 "$OUT")"
npy_check "$WORK/both.npy" 'a.shape == (6, 8, 151)'

# --- bad images ---------------------------------------------------------------------------------
printf 'not an image\n' >"$WORK/text.png"
head -c 60 "$IMG" >"$WORK/truncated.png"
: >"$WORK/empty.png"
expect_error "missing image" "$FEATS" "missing.png: cannot open" \
  features --image "$WORK/missing.png" --out "$FEATS"
expect_error "text file named .png" "$FEATS" "text.png: not an image format" \
  features --image "$WORK/text.png" --out "$FEATS"
expect_error "empty file" "$FEATS" "empty.png: not an image format" \
  features --image "$WORK/empty.png" --out "$FEATS"
expect_error "truncated PNG" "$FEATS" "truncated.png: cannot decode" \
  features --image "$WORK/truncated.png" --out "$FEATS"
expect_error "folder as image" "$FEATS" "is a folder" features --image "$WORK" --out "$FEATS"
# Decompression bombs: headers that declare far more pixels than the file holds. They are
# refused from the header, before decoding, by the pixel limit (100 megapixels by default); a
# 30000 x 30000 one grew features to 9.5 GB and ran for 145 s with --stride 1000.
make_png "$WORK/huge.png" 100000 100000 100
expect_error "image too large" "$FEATS" "huge.png: the image declares 100000 x 100000 pixels" \
  features --image "$WORK/huge.png" --out "$FEATS"
make_png "$WORK/bomb.png" 30000 30000 1000
expect_error "decompression bomb, --stride 1000" "$FEATS" "more than the limit of 100000000 pixels" \
  features --image "$WORK/bomb.png" --out "$FEATS" --stride 1000
"$PY" - "$WORK" <<'EOF' || fail "cannot write the JPEG files"
import sys
from PIL import Image
w = sys.argv[1]
import numpy as np
# Large enough (with noise, which compresses poorly) that half the file is well into the scan.
rgb = np.random.default_rng(1).integers(0, 256, (120, 160, 3), dtype=np.uint8)
Image.fromarray(rgb).save(w + "/x.jpg", quality=90)
data = open(w + "/x.jpg", "rb").read()
open(w + "/half.jpg", "wb").write(data[: len(data) // 2])
# A JPEG bomb: the frame header (SOF0) made to declare 65500 x 65500 pixels.
i = data.index(b"\xff\xc0")
open(w + "/bomb.jpg", "wb").write(data[: i + 5] + bytes([0xff, 0xdc, 0xff, 0xdc]) + data[i + 9:])
EOF
expect_ok "a whole JPEG" features --image "$WORK/x.jpg" --out "$FEATS"
# libjpeg only warns about a file that ends early and fills the rest with grey.
# A TIFF whose decoder throws instead of returning no image (found by fuzz/fuzz_image.cpp).
expect_error "a TIFF its decoder throws on" "$FEATS" "damaged.tiff: cannot decode the image" \
  features --image "$(dirname "$0")/data/damaged.tiff" --out "$FEATS"
# A damaged DICOM file on which GDCM, beneath OpenCV, aborts the process (found by fuzz_image):
# refused before it is decoded.
expect_error "a DICOM file" "$FEATS" "damaged.dcm: a DICOM file, which is not read" \
  features --image "$(dirname "$0")/data/damaged.dcm" --out "$FEATS"
expect_error "truncated JPEG" "$FEATS" "half.jpg: the image is damaged or truncated" \
  features --image "$WORK/half.jpg" --out "$FEATS"
expect_error "JPEG bomb" "$FEATS" "bomb.jpg: the image declares 65500 x 65500 pixels" \
  features --image "$WORK/bomb.jpg" --out "$FEATS"
# Formats whose headers the command does not read itself are held to the limit while OpenCV
# decodes them (vision/image_read.hpp): a PAM header declaring 20000 x 20000 pixels, and the
# 19-byte PPM of fuzz_image that OpenCV reads as 9999 x 99999 pixels (3 GB before this).
printf 'P7\nWIDTH 20000\nHEIGHT 20000\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n' >"$WORK/bomb.pam"
expect_error "PAM bomb" "$FEATS" "bomb.pam: the image declares 20000 x 20000 pixels" \
  features --image "$WORK/bomb.pam" --out "$FEATS"
printf 'P6\n9999@99999\0316)\0316)' >"$WORK/odd.ppm"
expect_error "PPM bomb with odd separators" "$FEATS" "odd.ppm: the image declares 9999 x 99999 pixels" \
  features --image "$WORK/odd.ppm" --out "$FEATS"
# The limits are options: 40 x 30 is 1200 pixels.
expect_ok "--max-pixels at the size" features --image "$IMG" --out "$FEATS" --max-pixels 1200
expect_error "--max-pixels below the size" "$FEATS" "more than the limit of 1199 pixels" \
  features --image "$IMG" --out "$FEATS" --max-pixels 1199
expect_error "--max-image-memory" "$FEATS" "40 x 30 image (stride 1, 151 features) needs" \
  features --image "$IMG" --out "$FEATS" --max-image-memory 100000
expect_error "--max-pixels 0" "$FEATS" "--max-pixels must be > 0" \
  features --image "$IMG" --out "$FEATS" --max-pixels 0

# --- bad options --------------------------------------------------------------------------------
for stride in 0 -1 abc 1.5 "" 2x 99999999999; do
  expect_error "--stride '$stride'" "$FEATS" "--stride" \
    features --image "$IMG" --out "$FEATS" --stride="$stride"
done
for roi in "" 1,2,3 1,2,3,4,5 a,b,c,d 0,0,0,5 0,0,5,0 -1,0,5,5 1,,3,4 " 1,2,3,4"; do
  expect_error "--roi '$roi'" "$FEATS" "--roi" features --image "$IMG" --out "$FEATS" --roi="$roi"
done
expect_error "--roi too wide" "$FEATS" "x + w = 50 > width 40" \
  features --image "$IMG" --out "$FEATS" --roi 30,0,20,10
expect_error "--roi too high" "$FEATS" "y + h = 35 > height 30" \
  features --image "$IMG" --out "$FEATS" --roi 0,25,10,10
expect_error "--roi past the end of int" "$FEATS" "does not fit" \
  features --image "$IMG" --out "$FEATS" --roi 2147483647,0,2147483647,1
expect_error "nothing to do" "$FEATS" "--image and --out are required" features
expect_error "no --out" "$FEATS" "--out is required" features --image "$IMG"
expect_error "no --image" "$FEATS" "--image is required" features --out "$FEATS"
expect_error "out folder missing" "$WORK/no/f.npy" "does not exist" \
  features --image "$IMG" --out "$WORK/no/f.npy"
expect_error "out is a folder" "$FEATS" "is a folder" features --image "$IMG" --out "$WORK"
expect_error "unknown option" "$FEATS" "features:" features --image "$IMG" --out "$FEATS" --bogus

# Standardisation: learned on one image, saved, applied to another.
make_png "$WORK/other.png" 36 28 || fail "cannot write a second PNG"  # another size: other features
SCALE=$WORK/scaling.csv
expect_ok "--fit-standardize" features --image "$IMG" --out "$WORK/z.npy" --fit-standardize "$SCALE"
npy_check "$WORK/z.npy" 'abs(a.reshape(-1, 151).mean(0)).max() < 1e-4'
npy_check "$WORK/z.npy" 'abs(a.reshape(-1, 151).std(0) - 1).max() < 1e-4'
expect_ok "raw features of another image" features --image "$WORK/other.png" --out "$WORK/raw.npy"
expect_ok "--standardize" features --image "$WORK/other.png" --out "$WORK/std.npy" \
  --standardize "$SCALE"
"$PY" -c 'import csv, sys, numpy as np
rows = list(csv.reader(open(sys.argv[1])))
mean, sd = (np.array([float(v) for v in r]) for r in rows[1:3])
expected = (np.load(sys.argv[2]) - mean) / np.where(sd > 0, sd, 1)
sys.exit(0 if abs(np.load(sys.argv[3]) - expected).max() < 1e-4 * max(1, abs(expected).max()) else 1)' \
  "$SCALE" "$WORK/raw.npy" "$WORK/std.npy" || fail "--standardize: not (raw - mean) / sd of the file"
expect_error "both standardisations" "$FEATS" "exclude each other" \
  features --image "$IMG" --out "$FEATS" --standardize "$SCALE" --fit-standardize "$WORK/t.csv"
expect_error "missing scaling file" "$FEATS" "missing.csv" \
  features --image "$IMG" --out "$FEATS" --standardize "$WORK/missing.csv"
printf 'a,b\n1,2\n1,1\n' >"$WORK/foreign.csv"
expect_error "scaling file of other features" "$FEATS" "not those of the bank" \
  features --image "$IMG" --out "$FEATS" --standardize "$WORK/foreign.csv"

printf 'precious' >"$WORK/keep.npy"
run features --image "$WORK/text.png" --out "$WORK/keep.npy"
if [ "$rc" -ne 2 ] || [ "$(cat "$WORK/keep.npy")" != precious ]; then
  fail "a failed run touched an existing output"
fi
# A failed write of the features changes no existing file: the standardisation written with
# them stays as it was (issue 11, item 2). The features go to a full device, made here (root
# only), or, for other users, into a folder they cannot write.
printf 'precious\n' >"$WORK/keep_scale.csv"
blocked=
if mknod "$WORK/full" c 1 7 2>/dev/null; then
  blocked=$WORK/full
elif [ "$(id -u)" -ne 0 ]; then
  mkdir -p "$WORK/ro" && chmod a-w "$WORK/ro" && blocked=$WORK/ro/f.npy
fi
if [ -n "$blocked" ]; then
  run features --image "$IMG" --out "$blocked" --fit-standardize "$WORK/keep_scale.csv"
  [ "$rc" -eq 2 ] || fail "features into $blocked: exit $rc, expected 2"
  [ "$(cat "$WORK/keep_scale.csv")" = precious ] ||
    fail "a failed features command changed the existing --fit-standardize file"
fi

# An output that is the input image is refused, the image untouched (issue 11, item 3).
cp "$IMG" "$WORK/self.png"
before=$(sha256sum "$WORK/self.png" | cut -d' ' -f1)
run features --image "$WORK/self.png" --out "$WORK/self.png"
[ "$rc" -eq 2 ] && grep -q "is the same file as --image" "$ERR" ||
  fail "features --out = --image: exit $rc, $(cat "$ERR")"
[ "$(sha256sum "$WORK/self.png" | cut -d' ' -f1)" = "$before" ] || fail "features overwrote its image"

[ -z "$(find "$WORK" -name '.*.tmp-*')" ] || fail "left a temporary file behind"

# The two outputs of one command must be two files (issue 11: the scaler replaced the features).
expect_error "--out equal to --fit-standardize" "$WORK/same.npy" "are the same file" \
  features --image "$IMG" --out "$WORK/same.npy" --fit-standardize "$WORK/same.npy"

if [ "$failed" -ne 0 ]; then
  echo "cli_features_test: $failed checks failed ($checks runs of smoothbeta)" >&2
  exit 1
fi
echo "cli_features_test: all checks passed ($checks runs of smoothbeta)"
