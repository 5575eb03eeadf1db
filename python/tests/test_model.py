"""The smoothed Beta and Dirichlet models from Python (model.hpp, Eq. 4-9): the same numbers as
an independent numpy computation of Eq. 7 and as the command line, numpy in without copies,
model bytes, pickling, and the documented errors."""

import copy
import csv
import pickle
import resource

import numpy as np
import pytest

import smoothbeta as sb


def eq7(trials, counts, precision, prior, queries):
    """Eq. 7 / Eq. 9 written out: prior_j + sum_i exp(-1/2 sum_k w_k (x_k - x_ik)^2) c_ij."""
    d2 = (((queries[:, None, :] - trials[None, :, :]) ** 2) * precision).sum(axis=2)
    return prior + np.exp(-0.5 * d2) @ counts


@pytest.fixture
def data():
    rng = np.random.default_rng(7)
    x = rng.normal(size=(60, 4))
    s = (x[:, 0] + 0.3 * rng.normal(size=60) > 0).astype(float)
    return x, s, 1.0 - s, np.array([1.5, 0.7, 0.0, 2.0]), rng.normal(size=(25, 4))


def test_beta_posterior_is_eq7(data):
    x, s, f, w, q = data
    m = sb.SmoothedBeta(x, s, f, w, alpha0=0.5, beta0=2.0)
    p = m.posterior(q)
    want = eq7(x, np.column_stack([s, f]), w, np.array([0.5, 2.0]), q)
    np.testing.assert_allclose(p.alpha, want[:, 0], rtol=1e-13)
    np.testing.assert_allclose(p.beta, want[:, 1], rtol=1e-13)
    np.testing.assert_allclose(p.mean(), want[:, 0] / want.sum(axis=1), rtol=1e-13)
    a, b = want[:, 0], want[:, 1]
    np.testing.assert_allclose(p.variance(), a * b / ((a + b) ** 2 * (a + b + 1)), rtol=1e-12)
    lower, upper = p.interval(0.9)
    d = p.at(3)
    assert (lower[3], upper[3]) == d.credible_interval(0.9)
    assert d.cdf(lower[3]) == pytest.approx(0.05, abs=1e-12)
    assert d.cdf(upper[3]) == pytest.approx(0.95, abs=1e-12)
    assert m.posterior_at(q[3]).alpha == p.alpha[3]


def test_dirichlet_posterior_is_eq9(data):
    x, _, _, w, q = data
    labels = (np.floor(x[:, 1]) % 3).astype(int)
    counts = np.eye(3)[labels] * 0.5
    prior = np.array([1.0, 2.0, 0.5])
    m = sb.SmoothedDirichlet(x, counts, w, prior)
    np.testing.assert_allclose(m.posterior(q), eq7(x, counts, w, prior, q), rtol=1e-13)
    assert (m.dims, m.classes, m.size) == (4, 3, 60)


def test_adding_one_by_one_equals_building_at_once(data):
    x, s, f, w, q = data
    whole = sb.SmoothedBeta(x, s, f, w)
    grown = sb.SmoothedBeta(w)
    for i in range(10):
        grown.add(x[i], s[i], f[i])
    grown.add(x[10:], s[10:], f[10:])
    np.testing.assert_array_equal(grown.posterior(q).alpha, whole.posterior(q).alpha)
    np.testing.assert_array_equal(grown.trials, x)
    assert not grown.trials.flags.writeable


def test_layouts_and_dtypes_give_the_same_numbers(data):
    x, s, f, w, q = data
    m = sb.SmoothedBeta(x, s, f, w)
    want = m.posterior(q).alpha
    fortran = np.asfortranarray(q)
    strided = np.repeat(q, 2, axis=0)[::2]
    read_only = q.copy()
    read_only.setflags(write=False)
    as_list = q.tolist()
    for queries in (fortran, strided, read_only, as_list):
        np.testing.assert_array_equal(m.posterior(queries).alpha, want)
    ints = np.round(q * 3).astype(np.int32)
    np.testing.assert_array_equal(m.posterior(ints).alpha, m.posterior(ints.astype(float)).alpha)
    f32 = q.astype(np.float32)
    np.testing.assert_array_equal(m.posterior(f32).alpha, m.posterior(f32.astype(float)).alpha)


def test_no_copy_of_c_contiguous_float64_queries():
    # 400,000 x 50 doubles: 160 MB. A copy would raise the peak resident size by that much;
    # reading the caller's memory where it lies raises it by the outputs only (2 x 3.2 MB).
    rng = np.random.default_rng(1)
    m = sb.SmoothedBeta(rng.normal(size=(20, 50)), np.ones(20), np.ones(20),
                        np.r_[np.ones(2), np.zeros(48)])
    q = np.ones((400_000, 50))
    q[:, :2] = rng.normal(size=(400_000, 2))
    q.setflags(write=False)  # read-only arrays are read in place too
    m.posterior(q[:1000])  # first-use allocations out of the way
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    p = m.posterior(q)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert len(p) == 400_000
    assert grown_mb < 40, f"peak memory grew by {grown_mb:.0f} MB: the queries were copied"
    # The check can fail: a Fortran-ordered copy of the same queries is converted once.
    qf = np.asfortranarray(q)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    m.posterior(qf)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mb > 100


def test_posterior_arrays_are_views_of_the_result(data):
    x, s, f, w, q = data
    p = sb.SmoothedBeta(x, s, f, w).posterior(q)
    a = p.alpha
    assert not a.flags.owndata and not a.flags.writeable
    del p  # the array keeps its memory alive
    assert np.isfinite(a).all() and len(a) == 25


def test_bytes_pickle_and_copy_round_trip(data, tmp_path):
    x, s, f, w, q = data
    m = sb.SmoothedBeta(x, s, f, w, alpha0=0.25, beta0=3.0)
    m.feature_names = ["a", "b", "c", "d"]
    want = m.posterior(q).alpha
    for back in (pickle.loads(pickle.dumps(m)), copy.copy(m), copy.deepcopy(m),
                 sb.SmoothedBeta.from_bytes(m.to_bytes())):
        assert back is not m
        np.testing.assert_array_equal(back.posterior(q).alpha, want)
        assert back.feature_names == ["a", "b", "c", "d"]
        assert (back.alpha0, back.beta0) == (0.25, 3.0)
    # The bytes are a model file's: what save_model writes.
    sb.save_model(str(tmp_path / "m.sbm"), m)
    assert (tmp_path / "m.sbm").read_bytes() == m.to_bytes()
    loaded = sb.load_model(str(tmp_path / "m.sbm"))
    assert loaded.kind == "beta" and loaded.format_version == sb.MODEL_FORMAT_VERSION
    d = sb.SmoothedDirichlet(x, np.column_stack([s, f, s]), w, [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(d)).posterior(q), d.posterior(q))
    with pytest.raises(ValueError, match="Dirichlet model, not a beta model"):
        sb.SmoothedBeta.from_bytes(d.to_bytes())


def test_the_cli_predicts_the_same_numbers(cli, repo, tmp_path):
    """A model fitted by the command line, loaded in Python, predicts what `predict` prints."""
    model = tmp_path / "toy.sbm"
    cli("fit", "--data", repo / "examples/grasp_toy.csv", "--model", model)
    out = tmp_path / "pred.csv"
    cli("predict", "--model", model, "--data", repo / "examples/grasp_toy_query.csv",
        "--out", out)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    with open(repo / "examples/grasp_toy_query.csv") as f:
        reader = csv.DictReader(f)
        queries = np.array([[float(r[c]) for c in ("width", "height", "noise")] for r in reader])
    m = sb.load(str(model))
    assert m.feature_names == ["width", "height", "noise"]
    p = m.posterior(queries)
    # The command line writes the shortest text that reads back as the same double.
    assert [float(r["alpha"]) for r in rows] == p.alpha.tolist()
    assert [float(r["beta"]) for r in rows] == p.beta.tolist()
    assert [float(r["mean"]) for r in rows] == p.mean().tolist()


def test_bad_arguments_raise_documented_errors(data, tmp_path):
    x, s, f, w, q = data
    m = sb.SmoothedBeta(x, s, f, w)
    with pytest.raises(ValueError, match="queries have 3 features, the trials 4"):
        m.posterior(q[:, :3])
    with pytest.raises(ValueError, match="queries must be a 2-D array, not 1-D"):
        m.posterior(q[0])
    with pytest.raises(TypeError, match="queries must hold real numbers, not dtype <U1"):
        m.posterior([["a", "b", "c", "d"]])
    with pytest.raises(TypeError, match="complex"):
        m.posterior(q.astype(complex))
    with pytest.raises(ValueError, match="precision"):
        sb.SmoothedBeta([1.0, -1.0])
    before = m.size
    bad = x[:2].copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError):
        m.add(bad, [1, 1], [0, 0])
    assert m.size == before  # nothing half-added
    damaged = tmp_path / "damaged.sbm"
    damaged.write_bytes(m.to_bytes()[:-3])
    with pytest.raises(sb.FileError) as e:
        sb.load(str(damaged))
    assert isinstance(e.value, OSError) and e.value.path == str(damaged)
    assert str(damaged) in str(e.value)
    with pytest.raises(OSError, match="No such file"):
        sb.load(str(tmp_path / "missing.sbm"))
