"""Criteria, selection, the pool cache and controller parameters from Python (acquisition.hpp,
active.hpp, control.hpp; Table 1, Eq. 11-14), against closed forms and the command line."""

import csv

import numpy as np
import pytest

import smoothbeta as sb


@pytest.fixture
def model_and_pool():
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, size=(40, 2))
    s = (np.sin(3 * x[:, 0]) > 0).astype(float)
    return sb.SmoothedBeta(x, s, 1 - s, [20.0, 0.0]), rng.uniform(-1, 1, size=(500, 2))


def write_model_and_pool(folder, model, pool):
    """The model file and the pool CSV the command line reads (numbers as repr: exact)."""
    sb.save_model(str(folder / "m.sbm"), model)
    with open(folder / "pool.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(model.feature_names)
        w.writerows([[repr(v) for v in row] for row in pool])


def test_criteria_are_table_1():
    a, b = np.array([1.0, 2.5, 7.0]), np.array([3.0, 2.5, 0.5])
    mean = a / (a + b)
    var = a * b / ((a + b) ** 2 * (a + b + 1))
    np.testing.assert_allclose(sb.Criterion("mean").score(a, b), mean, rtol=1e-15)
    np.testing.assert_allclose(sb.Criterion("variance").score(a, b), var, rtol=1e-15)
    np.testing.assert_allclose(sb.Criterion("ei").score(a, b), mean * var, rtol=1e-15)
    np.testing.assert_allclose(sb.Criterion("ei-extreme").score(a, b),
                               np.abs(mean - 0.5) * var, rtol=1e-15)
    ent = [sb.BetaDist(p, q).entropy() for p, q in zip(a, b)]
    np.testing.assert_allclose(sb.Criterion.entropy().score(a, b), ent, rtol=1e-15)
    ucb = [sb.BetaDist(p, q).quantile(0.9) for p, q in zip(a, b)]
    np.testing.assert_allclose(sb.Criterion("ucb:0.9").score(a, b), ucb, rtol=1e-15)
    t = sb.Criterion.thompson()
    np.testing.assert_array_equal(t.score(a, b, seed=4), t.score(a, b, seed=4))
    assert t(a[1], b[1], 4, 1) == t.score(a, b, seed=4)[1]
    with pytest.raises(ValueError, match="random, mean"):
        sb.Criterion("bogus")


def test_a_custom_criterion_is_called_with_each_point(model_and_pool):
    model, pool = model_and_pool
    c = sb.Criterion.custom("lower", lambda a, b: -abs(a / (a + b) - 0.3))
    chosen = sb.select(model, pool, c, count=2, batch="top")
    p = model.posterior(pool)
    want = -np.abs(p.mean() - 0.3)
    np.testing.assert_array_equal(chosen.pool_scores, want)
    assert chosen.indices[0] == int(np.argmax(want))
    bad = sb.Criterion.custom("nan", lambda a, b: float("nan"))
    with pytest.raises(ValueError, match="NaN"):
        sb.select(model, pool, bad)


def test_cached_pool_follows_the_model(model_and_pool):
    model, pool = model_and_pool
    cache = sb.PoolCache(model, sb.Pool(pool))
    model.add(pool[3], 1, 0)
    model.add(pool[9], 0, 1)
    cache.sync(model)
    fresh = model.posterior(pool)
    np.testing.assert_allclose(cache.alpha, fresh.alpha, rtol=1e-12)
    np.testing.assert_allclose(cache.beta, fresh.beta, rtol=1e-12)
    assert cache.trials_seen == model.size
    a, b = cache.alpha.copy(), cache.beta.copy()
    cache.accumulate(pool[0], 1.0, 0.0, a, b)
    # (a - alpha recovers the kernel to the rounding of alpha, a few units in 1e-16.)
    np.testing.assert_allclose(a - cache.alpha, [sb.kernel(r, pool[0], model.precision)
                                                 for r in pool], rtol=1e-9, atol=1e-14)
    first = sb.select(cache, "ei", count=3, seed=2)
    again = sb.select(model, pool, "ei", count=3, seed=2)
    assert first.indices == again.indices
    assert len(set(first.indices)) == 3
    assert sb.select(cache, "ei", count=3, seed=2, exclude=first.indices[:1]).indices[0] != \
        first.indices[0]


def test_select_equals_the_cli(cli, tmp_path, model_and_pool):
    model, pool = model_and_pool
    write_model_and_pool(tmp_path, model, pool)
    cli("select", "--model", tmp_path / "m.sbm", "--pool", tmp_path / "pool.csv",
        "--criterion", "ei", "--count", 4, "--seed", 9, "--out", tmp_path / "chosen.csv")
    chosen = sb.select(model, pool, "ei", count=4, seed=9)
    with open(tmp_path / "chosen.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["index"]) for r in rows] == chosen.indices
    assert [float(r["score"]) for r in rows] == chosen.scores


def test_controller_parameters_eq14(model_and_pool):
    rng = np.random.default_rng(8)
    x = rng.uniform(0, 1, size=(200, 2))  # column 1 is the action
    s = (np.abs(x[:, 1] - x[:, 0]) < 0.2).astype(float)
    model = sb.SmoothedBeta(x, s, 1 - s, [30.0, 30.0])
    space = sb.ActionSpace([1], [0.0], [1.0], steps=21)
    choice = sb.choose_action(model, [0.6], space)
    grid = space.candidates()
    means = model.posterior(np.column_stack([np.full(21, 0.6), grid[:, 0]])).mean()
    assert choice.index == int(np.argmax(means))
    assert choice.action[0] == grid[choice.index, 0]
    many = sb.choose_actions(model, [[0.6], [0.2]], space, seed=3)
    assert many.indices[0] == choice.index
    point = sb.control_error_aware_point(np.outer(np.hanning(9), np.hanning(12)), 1.0)
    assert (point.plain.row, point.plain.col) == (4, 5) or point.plain.row == 4
    assert point.blurred.shape == (9, 12)


@pytest.mark.parametrize("criterion", ["mean", "variance", "entropy", "ei", "ei-extreme",
                                       "ucb:0.8", "thompson"])
def test_scores_equal_the_cli(cli, tmp_path, model_and_pool, criterion):
    model, pool = model_and_pool
    write_model_and_pool(tmp_path, model, pool)
    cli("score", "--model", tmp_path / "m.sbm", "--pool", tmp_path / "pool.csv",
        "--criterion", criterion, "--seed", 3, "--out", tmp_path / "scores.csv")
    with open(tmp_path / "scores.csv") as f:
        rows = list(csv.DictReader(f))
    p = model.posterior(pool)
    scores = sb.Criterion(criterion).score(p.alpha, p.beta, seed=3)
    assert [float(r["alpha"]) for r in rows] == p.alpha.tolist()
    assert [float(r["score"]) for r in rows] == scores.tolist()


def test_criteria_and_search_summaries_pickle():
    import pickle
    for c in ("ei", "ucb:0.7", "thompson"):
        assert pickle.loads(pickle.dumps(sb.Criterion(c))).name == sb.Criterion(c).name
    with pytest.raises(TypeError, match="custom criterion cannot be pickled"):
        pickle.dumps(sb.Criterion.custom("mine", lambda a, b: a))
    m = sb.SmoothedBeta([[0.0], [1.0], [2.0]], [1, 0, 1], [0, 1, 0], [1.0])
    summary = sb.learn_precision(m)
    back = pickle.loads(pickle.dumps(summary))
    assert back.brief_report() == summary.brief_report()
    np.testing.assert_array_equal(back.precision, summary.precision)
    assert not back.balanced
    balanced = sb.learn_precision(m, balance_classes=True)
    again = pickle.loads(pickle.dumps(balanced))
    assert again.balanced and again.brief_report().startswith("class-balanced least-squares loss")
    d = sb.BetaDist(2.0, 3.5)
    assert pickle.loads(pickle.dumps(d)).quantile(0.3) == d.quantile(0.3)
