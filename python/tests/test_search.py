"""The precision search and the leave-one-out loss from Python (bandwidth.hpp, loo_loss.hpp,
Eq. 10): the same bits as the command line's `fit`, analytic gradients, Ctrl-C within a second
with nothing changed, and the GIL released while the library works."""

import pickle
import signal
import threading
import time

import numpy as np
import pytest

import smoothbeta as sb


def toy_model(repo):
    import csv
    with open(repo / "examples/grasp_toy.csv") as f:
        rows = list(csv.DictReader(f))
    x = np.array([[float(r[c]) for c in ("width", "height", "noise")] for r in rows])
    s = np.array([float(r["successes"]) for r in rows])
    u = np.array([float(r["failures"]) for r in rows])
    return sb.SmoothedBeta(x, s, u, sb.default_precision(3))


@pytest.mark.parametrize("loss,restarts", [("least-squares", 0), ("pseudo-likelihood", 2)])
def test_learn_precision_equals_the_cli_fit(cli, repo, tmp_path, loss, restarts):
    out = tmp_path / "cli.sbm"
    cli("fit", "--data", repo / "examples/grasp_toy.csv", "--model", out, "--loss", loss,
        "--restarts", restarts, "--seed", 11)
    model = toy_model(repo)
    summary = sb.learn_precision(model, loss=loss, restarts=restarts, seed=11)
    from_cli = sb.load_model(str(out))
    np.testing.assert_array_equal(model.precision, from_cli.model.precision)
    assert summary.loss == from_cli.metadata.loss
    assert summary.loss_name == loss == from_cli.metadata.loss_name
    assert len(summary.start_losses) == restarts + 1
    assert summary.active == [k for k in range(3) if model.precision[k] > 0]
    assert loss in summary.brief_report()


def test_loss_and_gradient_match_finite_differences(repo):
    model = toy_model(repo)
    w = np.array([0.3, 0.05, 1.2])
    value = sb.loo_loss(model, w, gradient=True)
    for k in range(3):
        h = 1e-6 * w[k]
        up, down = w.copy(), w.copy()
        up[k] += h
        down[k] -= h
        fd = (sb.loo_loss(model, up).value - sb.loo_loss(model, down).value) / (2 * h)
        assert value.gradient[k] == pytest.approx(fd, rel=1e-5, abs=1e-9)
    assert sb.loo_loss(model, w).gradient.size == 0


def test_staged_search_and_held_out_rows():
    rng = np.random.default_rng(4)
    x = rng.uniform(-1, 1, size=(1500, 4))
    s = (x[:, 0] + 0.3 * rng.normal(size=1500) > 0).astype(float)
    data = sb.SmoothedBeta(x, s, 1 - s, sb.default_precision(4))
    staged = sb.SmoothedBeta(x, s, 1 - s, sb.default_precision(4))
    summary = sb.learn_precision(staged, method="staged", warm_start_trials=400, held_out=500)
    assert summary.method == "staged" and summary.held_out == 500
    assert summary.warm_start_trials == 400 and summary.loss_rows == 1500
    # The reported loss is the exact loss at the learned precisions, from every trial.
    assert summary.loss == pytest.approx(sb.loo_loss(data, staged.precision).value, rel=1e-12)
    assert "staged" in summary.brief_report()
    assert sb.learn_precision(sb.SmoothedBeta(x, s, 1 - s, sb.default_precision(4))).method == "exact"
    # held_out rows: the mean of those rows' losses, each predicted from all 1500 trials.
    rows = list(range(0, 1500, 3))
    every = [sb.loo_loss(data, staged.precision, held_out=[i]).value for i in rows[:5]]
    assert sb.loo_loss(data, staged.precision, held_out=rows[:5]).value == pytest.approx(
        np.mean(every), rel=1e-12)
    with pytest.raises(ValueError, match="strictly increasing"):
        sb.loo_loss(data, staged.precision, held_out=[3, 1])
    with pytest.raises(ValueError, match="search method"):
        sb.learn_precision(staged, method="fast")
    clone = pickle.loads(pickle.dumps(summary))
    assert clone.method == "staged" and clone.loss_rows == 1500 and clone.entered == summary.entered


def test_learned_prior_and_count_weight():
    """A learned prior (issue 15): set on the model, lower loss, gradients in the prior's
    parameters and the count weight against central differences of loo_loss itself."""
    rng = np.random.default_rng(8)
    x = rng.uniform(size=(200, 3))
    s = (rng.uniform(size=200) < np.where((x[:, 0] > 0.8) & (x[:, 1] > 0.8), 0.9, 0.1)).astype(float)
    fixed = sb.SmoothedBeta(x, s, 1 - s, np.ones(3))
    learned = sb.SmoothedBeta(x, s, 1 - s, np.ones(3))
    a = sb.learn_precision(fixed)
    b = sb.learn_precision(learned, prior="learned")
    assert b.loss < a.loss and b.prior_mode == "learned" and a.prior_mode == "fixed"
    assert (learned.alpha0, learned.beta0) == tuple(b.prior) and learned.count_weight == 1.0
    assert (fixed.alpha0, fixed.beta0) == (1.0, 1.0)
    clone = pickle.loads(pickle.dumps(b))
    assert clone.prior_mode == "learned" and list(clone.prior) == list(b.prior)
    # Several counts per trial: the weight has a gradient the pseudo-likelihood sees.
    counts = sb.SmoothedBeta(x, 3 * s + 1, 4 - 3 * s, np.ones(3))
    w, prior, weight = np.array([2.0, 1.0, 0.5]), np.array([0.6, 1.7]), 0.8
    got = sb.loo_loss(counts, w, loss="pseudo-likelihood", gradient=True, prior=prior,
                      count_weight=weight)

    def at(p, c):
        return sb.loo_loss(counts, w, loss="pseudo-likelihood", prior=p, count_weight=c).value

    def stencil(f, h=1e-2):  # five points: O(h^4), steps large beside the loss's rounding
        return (f(-2 * h) - 8 * f(-h) + 8 * f(h) - f(2 * h)) / (12 * h)

    for c in range(2):
        fd = stencil(lambda t: at(prior + np.eye(2)[c] * t, weight))
        assert got.prior_gradient[c] == pytest.approx(fd, rel=1e-6)
    assert got.weight_gradient == pytest.approx(stencil(lambda t: at(prior, weight + t)), rel=1e-6)
    counts.set_prior(0.6, 1.7, 0.8)
    assert sb.loo_loss(counts, w, loss="pseudo-likelihood").value == got.value
    with pytest.raises(ValueError, match="count weight"):
        counts.set_prior(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="prior 'flat'"):
        sb.learn_precision(fixed, prior="flat")


def test_adaptive_prior():
    """The adaptive prior: near its trials the prior mean follows the regression, far from
    every trial it is the base rate; the model file keeps it; the loss is below the fixed
    prior's."""
    rng = np.random.default_rng(9)
    x = rng.uniform(-2, 2, size=(150, 2))
    s = (rng.uniform(size=150) < 1 / (1 + np.exp(-2 * x[:, 0]))).astype(float)
    fixed = sb.SmoothedBeta(x, s, 1 - s, np.ones(2))
    adaptive = sb.SmoothedBeta(x, s, 1 - s, np.ones(2))
    a = sb.learn_precision(fixed)
    b = sb.learn_precision(adaptive, prior="adaptive")
    assert b.loss < a.loss and b.prior_mode == "adaptive" and b.prior_strength > 0
    prior = adaptive.adaptive_prior
    assert prior["strength"] == b.prior_strength and set(prior["features"]) <= {0, 1}
    np.testing.assert_allclose(prior["base"], [s.mean(), 1 - s.mean()], rtol=1e-12)
    assert prior["reach"] > 0 and prior["reference"].shape == (150, len(prior["features"]))
    # Queries near the trials, between them and far away: the regression, damped towards the
    # base rate by exp(-(d / reach)^2 / 2), d the distance to the nearest reference row.
    queries = np.array([[0.5, 0.5], [1.0, -1.5], [3.0, 0.0], [-4.0, 1.0], [40.0, -40.0]])
    z = (queries[:, prior["features"]] - prior["center"]) / prior["scale"]
    logit = prior["coefficients"][0, 0] + z @ prior["coefficients"][0, 1:]
    d2 = ((z[:, None, :] - prior["reference"][None, :, :]) ** 2).sum(2).min(1)
    g = np.exp(-0.5 * d2 / prior["reach"] ** 2)
    expected = s.mean() + g * (1 / (1 + np.exp(-logit)) - s.mean())
    at = adaptive.prior_at(queries)
    np.testing.assert_allclose(at[:, 0] / at.sum(1), expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(at.sum(1), prior["strength"], rtol=1e-12)
    assert g[0] > 0.3 and g[-1] == 0.0
    # Far away: the base rate, where the regression alone says nearly 1.
    far = queries[-1:]
    assert 1 / (1 + np.exp(-logit[-1])) > 0.99
    np.testing.assert_allclose(adaptive.posterior(far).mean(), s.mean(), rtol=1e-12)
    np.testing.assert_array_equal(fixed.prior_at(far), [[1.0, 1.0]])
    back = sb.SmoothedBeta.from_bytes(adaptive.to_bytes())
    assert back.adaptive_prior["strength"] == prior["strength"]
    np.testing.assert_array_equal(back.adaptive_prior["reference"], prior["reference"])
    np.testing.assert_array_equal(back.posterior(queries).mean(), adaptive.posterior(queries).mean())
    assert fixed.adaptive_prior is None


def test_search_options_are_checked():
    m = sb.SmoothedBeta(np.zeros((3, 2)), [1, 0, 1], [0, 1, 0], [1.0, 1.0])
    with pytest.raises(ValueError, match="unknown loss|least-squares"):
        sb.learn_precision(m, loss="bogus")
    with pytest.raises(ValueError, match="max_evaluations must be >= 1"):
        sb.learn_precision(m, max_evaluations=0)
    with pytest.raises(ValueError, match="at least 2 trials|2 trials"):
        sb.learn_precision(sb.SmoothedBeta([1.0]))


def large_problem():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(4000, 60))
    s = (x[:, 0] > 0).astype(float)
    return sb.SmoothedBeta(x, s, 1 - s, sb.default_precision(60))


def test_ctrl_c_stops_the_search_within_a_second():
    model = large_problem()
    start = model.precision.copy()
    sent = {}

    def interrupt():
        time.sleep(0.5)
        sent["at"] = time.monotonic()
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    threading.Thread(target=interrupt).start()
    with pytest.raises(KeyboardInterrupt):
        # The exact search: the staged one ("auto" above 3,000 trials) may end within the
        # half second before the signal, and the signal then lands in pytest itself.
        sb.learn_precision(model, method="exact", max_evaluations=10_000, relative_tolerance=0.0)
    stopped = time.monotonic() - sent["at"]
    assert stopped < 1.0, f"stopped {stopped:.2f} s after the signal"
    np.testing.assert_array_equal(model.precision, start)  # nothing half-changed
    # The next call is not disturbed by the last one's interruption.
    assert sb.loo_loss(model, start).value > 0


def test_other_python_threads_run_during_a_posterior():
    model = large_problem()
    queries = np.random.default_rng(4).normal(size=(20_000, 60))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.05)
    begin = time.monotonic()
    model.posterior(queries)
    end = time.monotonic()
    done.set()
    counter.join()
    during = [t for t in ticks if begin < t < end]
    # Had the call held the GIL, the counter could not have run between its start and end.
    assert end - begin > 0.05 and len(during) >= 5, (end - begin, len(during))
