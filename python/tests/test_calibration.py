"""smoothbeta.calibration (issue 15, item 4): the scores against scikit-learn's and a plain
loop, weights as repeated observations, and the command on a model file."""
import subprocess
import sys

import numpy as np
import pytest
from sklearn.metrics import brier_score_loss, log_loss

import smoothbeta as sb
from smoothbeta.calibration import reliability, scores


def test_scores_match_scikit_learn_and_a_plain_loop():
    rng = np.random.default_rng(2)
    p = rng.uniform(size=500)
    y = (rng.uniform(size=500) < p ** 1.5).astype(float)
    s = scores(y, p, bins=10)
    assert s["brier"] == pytest.approx(brier_score_loss(y, p), rel=1e-12)
    assert s["log_loss"] == pytest.approx(log_loss(y, p), rel=1e-12)
    ece = 0.0
    for b in range(10):
        mask = (p >= b / 10) & (p < (b + 1) / 10)
        if mask.any():
            ece += mask.mean() * abs(y[mask].mean() - p[mask].mean())
    assert s["ece"] == pytest.approx(ece, rel=1e-12)
    # A weight is that many copies of the observation.
    w = rng.integers(0, 4, size=500)
    rep = np.repeat(np.arange(500), w)
    weighted = scores(y, p, w)
    for key, value in scores(y[rep], p[rep]).items():
        assert weighted[key] == pytest.approx(value, rel=1e-12)
    mean, rate, total = reliability(y, p, w)
    assert total.sum() == w.sum() and np.all((mean >= 0) & (mean <= 1))
    with pytest.raises(ValueError, match="0 or 1"):
        scores([0.5], [0.5])
    with pytest.raises(ValueError, match="probabilities"):
        scores([1], [1.5])


def test_the_command_scores_a_model_file(tmp_path):
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, size=(120, 2))
    s = (rng.uniform(size=120) < 0.5 * (1 + np.tanh(3 * x[:, 0]))).astype(float)
    model = sb.SmoothedBeta(x, s, 1 - s, np.array([4.0, 0.0]))
    model.feature_names = ["a", "b"]
    sb.save_model(str(tmp_path / "m.sbm"), model)
    data = tmp_path / "d.csv"
    q = rng.uniform(-1, 1, size=(60, 2))
    k = rng.integers(1, 4, size=60)
    succ = np.array([rng.binomial(n, 0.5 * (1 + np.tanh(3 * v))) for n, v in zip(k, q[:, 0])])
    np.savetxt(data, np.column_stack([q[:, 1], q[:, 0], succ, k - succ]), delimiter=",",
               header="b,a,successes,failures", comments="")  # columns found by name
    run = subprocess.run([sys.executable, "-m", "smoothbeta.calibration", "--model",
                          str(tmp_path / "m.sbm"), "--data", str(data), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    got = dict(line.split() for line in run.stdout.splitlines()[1:])
    p = model.posterior(q).mean()
    want = scores(np.r_[np.ones(60), np.zeros(60)], np.r_[p, p], np.r_[succ, k - succ])
    for key in ("brier", "log_loss", "ece"):
        assert float(got[key]) == pytest.approx(want[key], rel=1e-5)
    assert (tmp_path / "out" / "reliability.png").stat().st_size > 0
    bad = subprocess.run([sys.executable, "-m", "smoothbeta.calibration", "--model",
                          str(tmp_path / "m.sbm"), "--data", str(tmp_path / "m.sbm"), "--out",
                          str(tmp_path / "o2")], capture_output=True, text=True)
    assert bad.returncode == 2 and "smoothbeta.calibration: error:" in bad.stderr
