"""smoothbeta.vision: the descriptor bank (paper Sec. 5.2, Fig. 4), feature scaling, image pools
and sessions asked about images, against the command line on shared fixtures (bit for bit), and
the conventions of the bindings: numpy images in without copies, responses out without copies,
clear errors for wrong arrays, Ctrl-C and the GIL.

Run with PYTHONPATH=<build>/python SMOOTHBETA_BUILD_DIR=<build> /usr/bin/python3 -m pytest
python/tests/test_vision.py.
"""
import csv
import os
import pickle
import signal
import struct
import threading
import time
import tracemalloc
import zlib

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import smoothbeta
import smoothbeta.vision as vision

H, W = 30, 40  # the fixture image of tests/cli_features_test.sh


def pattern_rgb(w, h):
    """The colours of tests/cli_features_test.sh's make_png: they vary both ways, so the
    saturation the bank filters is not flat."""
    x = np.arange(w)[None, :]
    y = np.arange(h)[:, None]
    r = np.broadcast_to(x * 255 // w, (h, w))
    g = np.broadcast_to(y * 255 // h, (h, w))
    b = (x * y) % 256
    return np.stack([r, g, b], axis=-1).astype(np.uint8)


def write_png(path, rgb):
    """An RGB PNG written with zlib and struct, as make_png does (no imaging library)."""
    h, w, _ = rgb.shape
    rows = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data)))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


@pytest.fixture(scope="module")
def fixture_png(tmp_path_factory):
    path = tmp_path_factory.mktemp("vision") / "x.png"
    write_png(path, pattern_rgb(W, H))
    return path


@pytest.fixture(scope="module")
def image():
    """The fixture's pixels as the bank takes them: B, G, R."""
    return np.ascontiguousarray(pattern_rgb(W, H)[..., ::-1])


@pytest.fixture(scope="module")
def bank():
    return vision.FilterBank()


def random_image(h, w, seed=1):
    return np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)


# --- the bank against the command line --------------------------------------------------------

def test_names_are_the_command_lines(cli, bank):
    names = cli("features", "--names").stdout.split()
    assert len(names) == 151 and len(set(names)) == 151
    assert bank.names == names
    assert vision.feature_names() == names
    assert len(bank) == bank.size == 151
    assert bank.all_names == names


def test_read_image_gives_the_pixels_in_bgr_order(fixture_png, image):
    got = vision.read_image(str(fixture_png))
    assert got.dtype == np.uint8 and got.shape == (H, W, 3)
    assert_array_equal(got, image)
    assert_array_equal(vision.read_png(str(fixture_png)), image)
    assert vision.is_png_file(str(fixture_png)) and vision.png_is_plain(str(fixture_png))
    assert vision.declared_size(str(fixture_png)) == (W, H)
    with pytest.raises(smoothbeta.FileError, match="missing.png: cannot open") as e:
        vision.read_image(str(fixture_png.parent / "missing.png"))
    assert isinstance(e.value, OSError) and e.value.path.endswith("missing.png")
    with pytest.raises(smoothbeta.FileError, match="is a folder"):
        vision.read_image(str(fixture_png.parent))


def test_read_image_holds_every_format_to_the_pixel_limit(tmp_path):
    # A PAM header (a format whose header the library does not read itself) declaring 20000 x
    # 20000 pixels: refused while OpenCV decodes it, not allocated (vision/image_read.hpp).
    bomb = tmp_path / "bomb.pam"
    bomb.write_bytes(b"P7\nWIDTH 20000\nHEIGHT 20000\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n")
    assert vision.declared_size(str(bomb)) is None
    with pytest.raises(smoothbeta.FileError, match="declares 20000 x 20000 pixels"):
        vision.read_image(str(bomb))
    # The same format at an ordinary size decodes (in the channel order OpenCV's PAM reader
    # gives, which is not this test's business: only that each pixel holds its own samples).
    small = tmp_path / "small.pam"
    small.write_bytes(b"P7\nWIDTH 2\nHEIGHT 1\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n"
                      + bytes([1, 2, 3, 4, 5, 6]))
    got = vision.read_image(str(small))
    assert got.shape == (1, 2, 3)
    assert sorted(got[0, 0]) == [1, 2, 3] and sorted(got[0, 1]) == [4, 5, 6]


@pytest.mark.parametrize("args", [[], ["--stride", "3"], ["--roi", "5,4,20,10", "--stride", "2"],
                                  ["--stride", "1000"]])
def test_responses_equal_the_command_line_bit_for_bit(cli, tmp_path, fixture_png, image, args):
    out = tmp_path / "f.npy"
    cli("features", "--image", fixture_png, "--out", out, *args)
    expected = np.load(out)
    stride = int(args[args.index("--stride") + 1]) if "--stride" in args else 1
    roi = tuple(map(int, args[args.index("--roi") + 1].split(","))) if "--roi" in args else None
    got = vision.FilterBank(stride=stride, roi=roi).compute(image)
    assert got.dtype == np.float32 and got.shape == expected.shape
    assert got.flags.c_contiguous
    assert_array_equal(got, expected)
    # The same from the file, and from the saturation image the bank filters.
    bank = vision.FilterBank(stride=stride, roi=roi)
    assert_array_equal(bank.compute(vision.read_image(str(fixture_png))), expected)
    assert_array_equal(bank.compute(vision.FilterBank.saturation(image)), expected)


def test_shape_and_dtype(bank, image):
    f = bank.compute(image)
    assert f.shape == (H, W, 151) and f.dtype == np.float32
    assert f.strides == (W * 151 * 4, 151 * 4, 4)
    assert np.isfinite(f).all()
    # ceil(H / stride) x ceil(W / stride), as the command line documents.
    assert vision.FilterBank(stride=7).compute(image).shape == (5, 6, 151)
    # A subset: its channels, in its order, each equal to the full bank's bit for bit.
    names = ["sobel_a36", "gauss_s0", "alog_s3_k2"]
    sub = vision.FilterBank(features=names).compute(image)
    assert sub.shape == (H, W, 3)
    for k, name in enumerate(names):
        assert_array_equal(sub[..., k], f[..., bank.names.index(name)])


def test_standardisation_equals_the_command_line(cli, tmp_path, fixture_png, image, bank):
    out, scale = tmp_path / "z.npy", tmp_path / "scaling.csv"
    cli("features", "--image", fixture_png, "--out", out, "--fit-standardize", scale)
    responses = bank.compute(image)
    scaler = vision.FeatureScaler.fit(responses, bank.names)
    assert scaler.csv() == scale.read_text()
    loaded = vision.FeatureScaler.load(str(scale))
    assert loaded.names == bank.names and loaded.mean == scaler.mean and loaded.sd == scaler.sd
    assert scaler.apply(responses) is responses  # in place
    assert_array_equal(responses, np.load(out))
    # Running sums of one image are the fit of it; N x n is the same pixels.
    stats = vision.FeatureStatistics()
    stats.add(bank.compute(image).reshape(-1, 151))
    assert stats.count == H * W
    assert stats.scaler(bank.names).mean == scaler.mean
    restored = pickle.loads(pickle.dumps(scaler))
    assert restored.mean == scaler.mean and restored.names == scaler.names
    # apply refuses what it cannot change in place.
    with pytest.raises(TypeError, match="float32"):
        scaler.apply(np.zeros((2, 2, 151)))
    frozen = np.zeros((2, 2, 151), np.float32)
    frozen.setflags(write=False)
    with pytest.raises(ValueError, match="read-only"):
        scaler.apply(frozen)
    with pytest.raises(ValueError, match="151 float channels, got 3"):
        scaler.apply(np.zeros((2, 2, 3), np.float32))


# --- numpy in and out --------------------------------------------------------------------------

def traced_peak(call):
    """The most memory numpy (and Python) allocated during call(): numpy reports its arrays'
    data to tracemalloc, OpenCV's allocations are not traced. Returns (peak bytes, result)."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        result = call()
        return tracemalloc.get_traced_memory()[1] - base, result
    finally:
        tracemalloc.stop()


def test_c_contiguous_uint8_input_is_not_copied():
    img = random_image(1000, 1000)  # 3 MB
    bank = vision.FilterBank(features=["gauss_s0"], stride=50)
    peak, small = traced_peak(lambda: bank.compute(img))
    assert small.shape == (20, 20, 1)
    assert peak < 100_000, peak
    # Read-only arrays and crops (each row contiguous, rows further apart) are read in place.
    frozen = img.copy()
    frozen.setflags(write=False)
    peak, _ = traced_peak(lambda: bank.compute(frozen))
    assert peak < 100_000, peak
    crop = img[100:900, 100:900]
    assert not crop.flags.c_contiguous
    peak, got = traced_peak(lambda: bank.compute(crop))
    assert peak < 100_000, peak
    assert_array_equal(got, bank.compute(np.ascontiguousarray(crop)))
    # A layout cv::Mat cannot take is copied once (1.5 MB here).
    columns = img[:, ::2]
    peak, _ = traced_peak(lambda: bank.compute(columns))
    assert 1_500_000 <= peak < 3_000_000, peak


def test_responses_are_not_copied_out():
    img = random_image(200, 200)
    bank = vision.FilterBank()
    peak, f = traced_peak(lambda: bank.compute(img))
    assert f.nbytes == 200 * 200 * 151 * 4  # 24 MB, none of it allocated by numpy
    assert peak < 1_000_000, peak
    assert not isinstance(f.base, np.ndarray)  # the capsule holding the cv::Mat
    f[0, 0, 0] = 42.0  # the caller's to change
    # out=: filled in place, returned; no allocation.
    buf = np.empty((200, 200, 151), np.float32)
    assert bank.compute(img, out=buf) is buf
    assert_array_equal(buf, bank.compute(img))
    with pytest.raises(ValueError, match=r"out must have shape \(200, 200, 151\)"):
        bank.compute(img, out=np.empty((10, 10, 151), np.float32))


def test_other_layouts_and_dtypes_are_converted(bank, image):
    expected = bank.compute(image)
    for other in (image[:, ::-1][:, ::-1], np.asfortranarray(image),
                  np.ascontiguousarray(image.transpose(1, 0, 2)).transpose(1, 0, 2)):
        assert_array_equal(bank.compute(other), expected)
    sat = vision.FilterBank.saturation(image)
    assert sat.dtype == np.float32 and sat.shape == (H, W)
    assert_array_equal(bank.compute(sat.astype(np.float64)), expected)  # converted once
    assert_array_equal(bank.compute(sat[::-1][::-1]), expected)
    assert_array_equal(bank.compute(sat.astype(">f4")), expected)  # byte-swapped: converted


@pytest.mark.parametrize("bad, error, message", [
    (np.zeros((4, 4, 3)), TypeError, "must be uint8"),
    (np.zeros((4, 4, 3), np.int32), TypeError, "must be uint8"),
    (np.zeros((4, 4, 4), np.uint8), ValueError, "4 channels .drop the alpha channel"),
    (np.zeros((4, 4, 1), np.uint8), ValueError, "1 channels"),
    (np.zeros((4, 4), np.uint8), TypeError, "saturation image of floats"),
    (np.zeros(16, np.float32), ValueError, "not 1-D"),
    (np.zeros((2, 4, 4, 3), np.uint8), ValueError, "not 4-D"),
    (np.zeros((0, 4, 3), np.uint8), ValueError, "is empty"),
    (np.zeros((4, 4), complex), TypeError, "saturation image of floats"),
    ([[1, 2], [3, 4]], TypeError, "dtype int64"),
    (None, TypeError, "not None"),
])
def test_wrong_images_are_refused_with_a_clear_message(bank, bad, error, message):
    with pytest.raises(error, match=message):
        bank.compute(bad)


def test_bad_options_and_regions(image):
    with pytest.raises(ValueError, match="no_such_filter"):
        vision.FilterBank(features=["gauss_s0", "no_such_filter"])
    with pytest.raises(ValueError, match="large_scale must be 'exact' or 'recursive'"):
        vision.FilterBank(large_scale="fast")
    with pytest.raises(ValueError, match="stride"):
        vision.FilterBank(stride=0)
    with pytest.raises(ValueError, match=r"roi must be \(x, y, width, height\)"):
        vision.FilterBank(roi=(1, 2, 3))
    with pytest.raises(ValueError):  # the region does not fit in the image
        vision.FilterBank(roi=(30, 0, 20, 10)).compute(image)
    opts = vision.FilterBankOptions(stride=2, roi=(1, 2, 3, 4), large_scale="recursive")
    assert opts.roi == (1, 2, 3, 4) and opts.large_scale == "recursive"
    assert vision.FilterBank(opts).options.stride == 2


def test_memory_limit_is_a_limit_error(image):
    bank = vision.FilterBank()
    old = smoothbeta.input_limits()
    limits = smoothbeta.input_limits()
    limits.max_image_bytes = bank.memory_for(H, W) - 1
    smoothbeta.set_input_limits(limits)
    try:
        with pytest.raises(smoothbeta.LimitError):
            bank.compute(image)
    finally:
        smoothbeta.set_input_limits(old)


def test_kernels_and_contact_sheet(bank):
    k = bank.kernel("gauss_s0")
    assert k.dtype == np.float64 and k.shape == (9, 9)  # radius ceil(4 * 1)
    assert abs(k.sum() - 1) < 1e-12
    assert_array_equal(bank.kernel(0), k)
    sheet = bank.contact_sheet(cell=24)
    assert sheet.dtype == np.uint8 and sheet.ndim == 3 and sheet.shape[2] == 3


# --- Ctrl-C and the GIL ------------------------------------------------------------------------

def slow_bank_and_image(n, truncation):
    """A bank whose kernels reach out `truncation` sigma: the work of each pass grows with it,
    its memory does not (2048 x 2048, truncation 24: ~7 s and 95 MB here)."""
    return vision.FilterBank(stride=16, truncation=truncation), random_image(n, n, seed=3)


def interrupt_after(seconds):
    """SIGINT to the main thread after `seconds`, from another thread; returns the thread and
    a list that receives the time the signal was sent."""
    sent = []

    def fire():
        time.sleep(seconds)
        sent.append(time.monotonic())
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    thread = threading.Thread(target=fire)
    thread.start()
    return thread, sent


@pytest.mark.parametrize("what", ["bank", "pool"])
def test_ctrl_c_interrupts_a_long_computation(what):
    bank, img = slow_bank_and_image(2048, 24.0)
    if what == "bank":
        call = lambda: bank.compute(img)  # noqa: E731
    else:
        model = smoothbeta.SmoothedBeta(np.ones(151))
        model.feature_names = bank.names
        pool = vision.ImagePool(model, stride=16, truncation=24.0)
        out = pool.compute(img[:64, :64])
        call = lambda: pool.compute(img, out=out)  # noqa: E731
    thread, sent = interrupt_after(0.2)
    with pytest.raises(KeyboardInterrupt):
        call()
    raised = time.monotonic()
    thread.join()
    assert sent, "the computation ended before the signal"
    assert raised - sent[0] < 1.0
    if what == "pool":
        assert len(out) == 0  # emptied rather than left half-written
    # Nothing is left in a bad state: the next call works.
    assert vision.FilterBank(features=["gauss_s0"]).compute(img[:8, :8]).shape == (8, 8, 1)


def test_the_gil_is_released_during_a_compute():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())

    thread = threading.Thread(target=count)
    thread.start()
    try:
        # Long enough to tell (about a second here), larger images on a faster machine.
        for n in (768, 1536, 3072):
            bank, img = slow_bank_and_image(n, 24.0)
            time.sleep(0.05)
            start = time.monotonic()
            bank.compute(img)
            end = time.monotonic()
            if end - start > 0.6:
                break
    finally:
        stop.set()
        thread.join()
    assert end - start > 0.6, "too quick to tell"
    # Python code ran in the other thread in the middle of the computation, not only at its
    # edges (with the GIL held it could run only before and after).
    inside = [t for t in ticks if start + 0.2 < t < end - 0.2]
    assert len(inside) > 1000, len(inside)


# --- image pools ---------------------------------------------------------------------------------

def test_image_pool_is_the_bank_plus_standardisation(bank, image):
    names = bank.names
    precision = np.zeros(151)
    active = [3, 17, 40, 88, 150]
    precision[active] = 0.5
    model = smoothbeta.SmoothedBeta(precision)
    model.feature_names = names
    scaler = vision.FeatureScaler.fit(bank.compute(image), names)
    standardization = scaler.standardization(names)
    for stride, roi in [(1, None), (2, None), (3, (5, 4, 20, 10))]:
        responses = vision.FilterBank(stride=stride, roi=roi).compute(image)
        scaler.apply(responses)
        expected = responses.reshape(-1, 151).astype(np.float64)
        for given in (scaler, standardization):
            ipool = vision.ImagePool(model, given, stride=stride, roi=roi)
            assert ipool.active == active
            pool = ipool.compute(image)
            assert pool.features.shape == (expected.shape[0], 151)
            assert pool.features.dtype == np.float64
            assert_array_equal(pool.features[:, active], expected[:, active])
            inactive = np.setdiff1d(np.arange(151), active)
            assert not pool.features[:, inactive].any()
            # Candidates map back to their pixels, and values to a grasp map.
            x0, y0 = (roi or (0, 0, W, H))[:2]
            assert (pool.grid_rows, pool.grid_cols) == responses.shape[:2]
            pixels = pool.pixels()
            assert pixels.shape == (pool.size, 2)
            i = pool.size - 1
            assert tuple(pixels[i]) == (y0 + (i // pool.grid_cols) * stride,
                                        x0 + (i % pool.grid_cols) * stride)
            assert pool.pixel(i) == tuple(pixels[i])
            assert pool.candidate(pool.pixel(i)) == i
            assert pool.candidate((y0 + 1, x0)) == (-1 if stride > 1 else pool.grid_cols)
            assert_array_equal(pool.grid(np.arange(pool.size)),
                               np.arange(pool.size).reshape(pool.grid_rows, pool.grid_cols))
    # The pool by names and precisions is the same; pixel_features is one row of it.
    by_names = vision.ImagePool(names, precision, standardization, stride=2).compute(image)
    full = vision.ImagePool(names, np.ones(151), standardization).compute(image)
    row = vision.pixel_features(image, names, standardization, (7, 11))
    assert_array_equal(row, full.features[full.candidate((7, 11))])
    assert_array_equal(by_names.features,
                       vision.ImagePool(model, scaler, stride=2).compute(image).features)
    # The posterior over the pool: the model's queries as they are.
    assert model.posterior(by_names.features).mean().shape == (by_names.size,)


def test_a_reused_pool_never_changes_a_view_of_it(bank):
    model = smoothbeta.SmoothedBeta(np.full(151, 0.1))
    model.feature_names = bank.names
    ipool = vision.ImagePool(model, stride=4)
    a, b = random_image(32, 40, 1), random_image(32, 40, 2)
    out = vision.PixelPool()
    assert ipool.compute(a, out=out) is out
    first = out.features
    kept = first.copy()
    assert not first.flags.writeable
    ipool.compute(b, out=out)  # a view lives: new memory
    assert_array_equal(first, kept)
    assert_array_equal(out.features, ipool.compute(b).features)
    del first
    ipool.compute(a, out=out)  # no view: written in place
    assert_array_equal(out.features, kept)


# --- sessions asked about images -----------------------------------------------------------------

def read_ask_csv(path):
    rows = list(csv.DictReader(open(path)))
    return [(int(r["trial"]), int(r["row"]), int(r["col"]), float(r["score"])) for r in rows]


def test_ask_image_equals_the_command_line(cli, tmp_path, fixture_png, image, bank):
    names = bank.names
    db_cli, db_py = tmp_path / "cli.db", tmp_path / "py.db"
    cli("session", "init", "--db", db_cli, "--features", ",".join(names), "--relearn", "4",
        "--seed", "1")
    session = smoothbeta.Session.create(str(db_py), names, relearn_every=4, seed=1)
    workspace = vision.PixelPool()
    for step in range(3):
        cli("session", "ask", "--db", db_cli, "--image", fixture_png, "--stride", "2",
            "--count", "2", "--out", tmp_path / "ask.csv")
        expected = read_ask_csv(tmp_path / "ask.csv")
        got = vision.ask_image(session, image, 2, stride=2, where=str(fixture_png),
                               workspace=workspace)
        assert [(c.trial, c.row, c.col) for c in got] == [e[:3] for e in expected]
        for c, e in zip(got, expected):
            assert c.score == pytest.approx(e[3], rel=1e-15, abs=0)
            assert c.pixel.row % 2 == 0 and c.pixel.col % 2 == 0
            outcome = ["--success", "--failure"][(c.row + c.col + step) % 2]
            cli("session", "tell", "--db", db_cli, "--trial", c.trial, outcome)
            session.tell(c.trial, *((1, 0) if outcome == "--success" else (0, 1)))
    # The standardisation came from the first image, as fit_standardization computes it.
    st = session.standardization()
    fitted = vision.fit_standardization(image, names)
    assert_array_equal(st.mean, fitted.mean)
    assert_array_equal(st.sd, fitted.sd)
    cli("session", "export", "--db", db_cli, "--out", tmp_path / "cli.csv")
    session.export_trials(str(tmp_path / "py.csv"))
    assert (tmp_path / "py.csv").read_text() == (tmp_path / "cli.csv").read_text()
    # A trial made without asking, at a pixel: its features are the pixel's.
    told = vision.tell_pixel(session, image, (3, 5), 1, 0, where="x.png")
    assert told.trial > 0
    with pytest.raises(ValueError, match="outside"):
        vision.tell_pixel(session, image, (H, 0), 1, 0)
    with pytest.raises(ValueError, match="pixels of an image pool of"):
        vision.ask_image(session, image, 10_000, stride=2)
    session.close()


def test_where_as_a_callable(tmp_path, image, bank):
    session = smoothbeta.Session.create(str(tmp_path / "w.db"), bank.names, seed=2)
    seen = []

    def where(pixel):
        seen.append(pixel)
        return '{"at": [%d, %d]}' % (pixel.row, pixel.col)

    (choice,) = vision.ask_image(session, image, stride=5, where=where)
    assert seen and seen[-1] == choice.pixel

    def broken(pixel):
        raise RuntimeError("no place")

    with pytest.raises(RuntimeError, match="no place"):
        vision.ask_image(session, image, stride=5, where=broken)
    assert session.status().pending == 1  # the failed ask reserved nothing
    session.close()


def test_classes_say_they_live_in_smoothbeta_vision():
    assert vision.FilterBank.__module__ == "smoothbeta.vision"
    assert pickle.loads(pickle.dumps(vision.Pixel(3, 4))) == (3, 4)
    assert "B, G, R" in vision.__doc__
    assert "stride" in vision.FilterBank.compute.__doc__
    assert os.path.basename(vision.__file__) == "vision.py"


# --- depth: the rgbd feature set, the table's height, the object's mask -----------------------

def table_scene(h=72, w=96, seed=5):
    """A synthetic RGB-D view: a tilted table of one grey (with a little noise) seen from above,
    and a box of the same colour standing 5 cm on it at rows 26..45, cols 36..59 (so only depth
    tells it from the table)."""
    rng = np.random.default_rng(seed)
    rows = np.arange(h)[:, None]
    cols = np.arange(w)[None, :]
    depth = 1.0 + 0.002 * rows + 0.0005 * cols + rng.normal(0, 0.0005, (h, w))
    box = (slice(26, 46), slice(36, 60))
    depth[box] -= 0.05
    image = np.clip(120 + rng.normal(0, 2, (h, w, 3)), 0, 255).astype(np.uint8)
    return image, depth.astype(np.float32), box


def test_feature_sets_and_their_names():
    assert vision.feature_set_names() == ["paper", "rgbd"]
    paper = vision.feature_names()
    assert paper == vision.feature_names("paper") and len(paper) == 151
    rgbd = vision.feature_names("rgbd")
    assert len(rgbd) == 453
    assert set(rgbd) == set(paper) | {c + n for c in ("value:", "height:") for n in paper}
    every = vision.every_feature_name()
    assert set(rgbd) < set(every) and "object:agauss_s4_k1" in every
    with pytest.raises(ValueError, match="feature_set"):
        vision.feature_names("rgb")
    with pytest.raises(ValueError, match="feature_set"):
        vision.FilterBank(feature_set="rgb")
    opts = vision.FilterBankOptions(feature_set="rgbd")
    assert opts.feature_set == "rgbd" and "feature_set='rgbd'" in repr(opts)
    bank = vision.FilterBank(opts)
    assert bank.size == 453 and bank.names == rgbd and bank.all_names == rgbd
    assert bank.needs_depth and not vision.FilterBank().needs_depth
    assert not vision.FilterBank(features=["value:log_s3", "sobel_a0"]).needs_depth
    assert vision.FilterBank(features=["object:gauss_s2"]).needs_depth
    # ImagePoolOptions and ask_image take it too (the shared bank keywords).
    assert vision.ImagePoolOptions(feature_set="rgbd").bank.feature_set == "rgbd"
    assert "feature_set" in vision.ask_image.__doc__


def test_value_channel():
    image = random_image(20, 30, 4)
    value = vision.FilterBank.value(image)
    assert value.dtype == np.float32 and value.shape == (20, 30)
    np.testing.assert_allclose(value, image.max(axis=2) / 255.0, rtol=1e-6)
    with pytest.raises(ValueError):
        vision.FilterBank.value(np.zeros((20, 30), np.float32))


def test_rgbd_bank_is_the_paper_bank_on_each_channels_plane():
    image, depth, _ = table_scene()
    bank = vision.FilterBank(feature_set="rgbd")
    responses = bank.compute(image, depth=depth)
    assert responses.shape == image.shape[:2] + (453,) and responses.dtype == np.float32
    paper = vision.FilterBank()
    planes = {"": image, "value:": vision.FilterBank.value(image),
              "height:": vision.table_height(depth)}
    for prefix, plane in planes.items():
        expected = paper.compute(plane)
        columns = [bank.names.index(prefix + n) for n in paper.names]
        assert_array_equal(responses[..., columns], expected)
    # A subset by prefixed names, the object channel included, equals those channels; `out`
    # is written in place.
    names = ["height:gauss_s2", "value:log_s3", "sobel_a0", "object:agauss_s4_k1"]
    subset = vision.FilterBank(features=names)
    out = np.empty(image.shape[:2] + (4,), np.float32)
    assert subset.compute(image, out=out, depth=depth) is out
    assert_array_equal(out[..., :3], responses[..., [bank.names.index(n) for n in names[:3]]])
    mask = vision.segment_object(image, depth).astype(np.float32)
    assert_array_equal(out[..., 3], vision.FilterBank(features=["agauss_s4_k1"]).compute(mask)[..., 0])
    # Other float dtypes and layouts of depth are converted.
    assert_array_equal(subset.compute(image, depth=depth.astype(np.float64)), out)
    assert_array_equal(subset.compute(image, depth=np.asfortranarray(depth)), out)


def test_a_missing_or_wrong_depth_is_refused_naming_it():
    image, depth, _ = table_scene(30, 40)
    bank = vision.FilterBank(features=["log_s3", "height:gauss_s2"])
    with pytest.raises(ValueError, match="'height:gauss_s2' needs a depth image"):
        bank.compute(image)
    with pytest.raises(ValueError, match=r"depth \(shape \(30, 39\).*\(30, 40\)"):
        bank.compute(image, depth=depth[:, :39])
    with pytest.raises(ValueError, match="depth .* must be H x W"):
        bank.compute(image, depth=depth[..., None])
    with pytest.raises(TypeError, match="depth .*must hold floats"):
        bank.compute(image, depth=(depth * 1000).astype(np.uint16))
    # A bank that needs no depth ignores one of the right shape.
    plain = vision.FilterBank(features=["log_s3"])
    assert_array_equal(plain.compute(image, depth=depth), plain.compute(image))


def test_image_pool_with_depth():
    image, depth, _ = table_scene(30, 40)
    names = ["height:gauss_s2", "log_s3", "value:sobel_a0"]
    ipool = vision.ImagePool(names, [1.0, 0.0, 0.5], stride=2)
    assert ipool.needs_depth
    assert not vision.ImagePool(names, [0.0, 1.0, 0.5]).needs_depth  # height is inactive
    with pytest.raises(ValueError, match="height:gauss_s2"):
        ipool.compute(image)
    with pytest.raises(ValueError, match="depth"):
        ipool.compute(image, depth=depth[1:])
    responses = vision.FilterBank(features=names, stride=2).compute(image, depth=depth)
    expected = responses.reshape(-1, 3).astype(np.float64)
    pool = ipool.compute(image, depth=depth)
    assert_array_equal(pool.features[:, [0, 2]], expected[:, [0, 2]])
    assert not pool.features[:, 1].any()
    reused = vision.PixelPool()
    assert ipool.compute(image, out=reused, depth=depth) is reused
    assert_array_equal(reused.features, pool.features)


def test_table_height_is_flat_on_the_table_and_the_box_stands_on_it():
    image, depth, box = table_scene()
    height = vision.table_height(depth)
    assert height.dtype == np.float32 and height.shape == depth.shape
    table = np.ones(depth.shape, bool)
    table[box] = False
    assert np.abs(height[table]).max() < 0.004
    np.testing.assert_allclose(np.median(height[box]), 0.05, atol=0.002)
    # Missing depth: height 0, and left out of the fit.
    holed = depth.copy()
    holed[5, 7] = np.nan
    holed[6, 8] = 0
    h2 = vision.table_height(holed, degree=1, iterations=3, min_band=0.02, step=4)
    assert h2[5, 7] == 0 and h2[6, 8] == 0 and np.isfinite(h2).all()
    with pytest.raises(ValueError, match="degree"):
        vision.table_height(depth, degree=7)
    with pytest.raises(TypeError, match="depth"):
        vision.table_height(np.zeros((4, 4), np.int32))


def test_segment_object_finds_the_box():
    image, depth, box = table_scene()
    mask = vision.segment_object(image, depth)
    assert mask.dtype == np.uint8 and mask.shape == depth.shape
    assert set(np.unique(mask)) <= {0, 1}
    inside = np.zeros(depth.shape, bool)
    inside[box] = True
    assert not mask[~inside].any()
    assert mask[inside].sum() >= inside.sum() - 8  # the opening may take the corners
    x, y = vision.mask_centroid(mask)
    assert abs(x - 47.5) < 0.5 and abs(y - 35.5) < 0.5
    assert vision.mask_centroid(mask.astype(bool)) == (x, y)
    # Nothing stands high enough: no object.
    assert not vision.segment_object(image, depth, min_height=0.1).any()
    assert vision.mask_centroid(np.zeros((4, 5), np.uint8)) is None
    with pytest.raises(ValueError, match="min_area"):
        vision.segment_object(image, depth, min_area=-1)
    with pytest.raises(TypeError, match="image"):
        vision.segment_object(depth, depth)
    with pytest.raises(ValueError, match="depth"):
        vision.segment_object(image, depth[:, 1:])
    with pytest.raises(TypeError, match="mask"):
        vision.mask_centroid(np.zeros((4, 5), np.int32))


def test_segment_object_without_depth_goes_by_colour():
    image, depth, box = table_scene()
    assert not vision.segment_object(image, None).any()  # the box is the table's colour
    coloured = image.copy()
    coloured[box] = (40, 60, 200)
    mask = vision.segment_object(coloured, None)
    inside = np.zeros(depth.shape, bool)
    inside[box] = True
    assert not mask[~inside].any() and mask[inside].sum() >= inside.sum() - 8
    # With depth, the colour finds it as well.
    assert_array_equal(vision.segment_object(coloured, depth), mask)


def test_read_depth_round_trip_through_npy(tmp_path):
    _, depth, _ = table_scene(12, 16)
    depth[1, 2] = np.nan
    depth[3, 4] = 0.0  # missing too: NaN
    depth[5, 6] = -1.0
    for dtype in (np.float32, np.float64):
        path = tmp_path / f"depth_{np.dtype(dtype).name}.npy"
        np.save(path, depth.astype(dtype))
        read = vision.read_depth(str(path))
        assert read.dtype == np.float32 and read.shape == depth.shape
        missing = np.zeros(depth.shape, bool)
        missing[1, 2] = missing[3, 4] = missing[5, 6] = True
        assert np.isnan(read[missing]).all()
        assert_array_equal(read[~missing], depth[~missing])
    np.save(tmp_path / "three.npy", np.zeros((2, 3, 4), np.float32))
    with pytest.raises(smoothbeta.FileError, match="three.npy"):
        vision.read_depth(str(tmp_path / "three.npy"))
    with pytest.raises(smoothbeta.FileError, match="nothing_here"):
        vision.read_depth(str(tmp_path / "nothing_here.npy"))


def test_feature_statistics_add_another():
    a, b = random_image(10, 12, 1), random_image(10, 12, 2)
    bank = vision.FilterBank(features=["log_s3", "value:gauss_s2"])
    fa, fb = bank.compute(a), bank.compute(b)
    one = vision.FeatureStatistics()
    one.add(fa)
    one.add(fb)
    other = vision.FeatureStatistics()
    other.add(fb)
    merged = vision.FeatureStatistics()
    merged.add(fa)
    merged.add(other)
    assert merged.count == one.count == 240
    names = bank.names
    np.testing.assert_allclose(merged.scaler(names).mean, one.scaler(names).mean, rtol=1e-12)
    np.testing.assert_allclose(merged.scaler(names).sd, one.scaler(names).sd, rtol=1e-12)
