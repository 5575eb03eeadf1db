"""best_point: the rules of `predict --image --best`, against numpy's own argmax."""
import numpy as np
import pytest

import smoothbeta as sb


def grid_model(seed=3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, size=(60, 2))
    s = (x[:, 0] > 0.5).astype(float)
    model = sb.SmoothedBeta(x, s, 1.0 - s, np.array([20.0, 20.0]))
    u, v = np.meshgrid(np.linspace(0, 1, 12), np.linspace(-0.5, 1.5, 9))
    return model.posterior(np.stack([u.ravel(), v.ravel()], axis=1))


def test_each_rule_is_numpys_argmax_of_its_score():
    posterior = grid_model()
    mean = posterior.mean()
    lower, _ = posterior.interval(0.95)
    assert sb.best_point(posterior, 9, 12, rule="mean").candidate == int(np.argmax(mean))
    chosen = sb.best_point(posterior, 9, 12, rule="lower", level=0.95)
    assert chosen.candidate == int(np.argmax(lower))
    assert chosen.score == pytest.approx(lower[chosen.candidate], rel=1e-12)
    assert not chosen.on_object


def test_the_object_restricts_the_choice():
    posterior = grid_model()
    lower, _ = posterior.interval(0.95)
    flags = np.zeros(9 * 12, dtype=np.uint8)
    flags[:40] = 1
    chosen = sb.best_point(posterior, 9, 12, flags)  # the default: lower+object
    assert chosen.candidate == int(np.argmax(np.where(flags == 1, lower, -np.inf)))
    assert chosen.on_object
    assert sb.best_rule_names()[0] == "lower+object"
    with pytest.raises(ValueError, match="not a best-point rule"):
        sb.best_point(posterior, 9, 12, rule="median")
    with pytest.raises(ValueError):
        sb.best_point(posterior, 9, 11)
