"""smoothbeta.sklearn.SmoothedBetaClassifier: scikit-learn's estimator checks, pipelines and
grid search, and its posterior against Eq. 7 / Eq. 9 computed here independently in numpy.

Run with PYTHONPATH=<build>/python /usr/bin/python3 -m pytest python/tests/test_sklearn.py.
"""
import pickle

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from sklearn.datasets import load_iris, make_classification
from sklearn.model_selection import GridSearchCV, StratifiedKFold
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.estimator_checks import check_estimator

import smoothbeta
from smoothbeta.sklearn import SmoothedBetaClassifier

RTOL = 1e-12


def eq7_alpha(trials, counts, prior, precision, queries):
    """Eq. 7 / Eq. 9 by brute force: alpha_j(x) = prior_j + sum_i K(x, x_i) counts_ij with
    K(x, y) = exp(-1/2 sum_k w_k (x_k - y_k)^2). counts: one column per class, in the
    order of classes_; repeated feature vectors are simply separate rows here."""
    diff = queries[:, None, :] - trials[None, :, :]
    kernel = np.exp(-0.5 * np.einsum("qik,k->qi", diff**2, np.asarray(precision, float)))
    return np.asarray(prior, float)[None, :] + kernel @ counts


def one_hot(y, classes, weight=None):
    counts = (np.asarray(y)[:, None] == np.asarray(classes)[None, :]).astype(float)
    return counts if weight is None else counts * np.asarray(weight, float)[:, None]


@pytest.fixture(scope="module")
def binary_data():
    rng = np.random.RandomState(12)
    X = rng.normal(size=(60, 3))
    p = 1.0 / (1.0 + np.exp(-2.0 * X[:, 0] + X[:, 1]))  # feature 2 is noise
    y = np.where(rng.uniform(size=60) < p, "yes", "no")
    queries = rng.normal(size=(25, 3))
    return X, y, queries


def test_check_estimator_passes():
    # Every check of scikit-learn 1.2.1, with the default (learned) precisions; none is
    # skipped through tags.
    check_estimator(SmoothedBetaClassifier())


def test_check_estimator_with_given_precision_and_pseudo_likelihood():
    # The other two paths through fit: precisions used as given, and the other loss.
    check_estimator(SmoothedBetaClassifier(precision=2.0, alpha0=0.5, beta0=2.0))
    check_estimator(SmoothedBetaClassifier(loss="pseudo-likelihood", restarts=1, random_state=0))


def test_pipeline_with_scaler_and_grid_search():
    X, y = make_classification(n_samples=150, n_features=4, n_informative=2, random_state=3)
    X = X * [1.0, 100.0, 0.01, 10.0]  # scales a kernel would trip over without the scaler
    pipe = Pipeline([("scale", StandardScaler()), ("clf", SmoothedBetaClassifier())])
    grid = GridSearchCV(
        pipe,
        {"clf__loss": ["least-squares", "pseudo-likelihood"], "clf__alpha0": [0.5, 2.0]},
        cv=StratifiedKFold(3, shuffle=True, random_state=0),
        scoring="neg_brier_score",
    ).fit(X, y)
    assert len(grid.cv_results_["params"]) == 4
    assert grid.best_params_["clf__loss"] in ("least-squares", "pseudo-likelihood")
    assert grid.best_score_ > -0.2  # Brier 0.25 is a coin flip
    assert grid.score(X, y) > -0.15
    # The refitted pipeline is the scaler and then the classifier on the scaled features.
    best = grid.best_estimator_
    clf = SmoothedBetaClassifier(**best.named_steps["clf"].get_params())
    clf.fit(StandardScaler().fit_transform(X), y)
    scaled = best.named_steps["scale"].transform(X)
    assert_allclose(best.predict_proba(X), clf.predict_proba(scaled), rtol=RTOL)
    assert pipe.fit(X, y).score(X, y) > 0.8  # accuracy, from ClassifierMixin


def test_predict_proba_is_eq7_at_given_precision(binary_data):
    X, y, queries = binary_data
    precision = np.array([0.7, 1.3, 0.0])
    clf = SmoothedBetaClassifier(precision=precision, alpha0=2.0, beta0=0.5).fit(X, y)
    assert_array_equal(clf.classes_, ["no", "yes"])
    assert isinstance(clf.model_, smoothbeta.SmoothedBeta)
    assert_array_equal(clf.precision_, precision)
    assert clf.search_ is None
    # prior in classes_ order: beta0 for "no", alpha0 for the positive class "yes".
    alpha = eq7_alpha(X, one_hot(y, clf.classes_), [0.5, 2.0], precision, queries)
    assert_allclose(clf.predict_proba(queries), alpha / alpha.sum(axis=1, keepdims=True),
                    rtol=RTOL)
    assert_array_equal(clf.predict(queries), clf.classes_[np.argmax(alpha, axis=1)])
    # A number as precision is that number for every feature.
    same = SmoothedBetaClassifier(precision=0.9).fit(X, y)
    assert_array_equal(same.precision_, [0.9, 0.9, 0.9])


def test_prior_overrides_alpha0_beta0(binary_data):
    X, y, queries = binary_data
    a = SmoothedBetaClassifier(precision=1.0, prior=[3.0, 0.25], alpha0=9.0).fit(X, y)
    b = SmoothedBetaClassifier(precision=1.0, alpha0=0.25, beta0=3.0).fit(X, y)
    assert_array_equal(a.predict_beta(queries), b.predict_beta(queries))
    assert (a.model_.alpha0, a.model_.beta0) == (0.25, 3.0)


def test_sample_weight_is_a_fractional_count(binary_data):
    X, y, queries = binary_data
    rng = np.random.RandomState(5)
    weight = rng.uniform(0.0, 3.0, size=len(y))
    weight[::7] = 0.0
    precision = [0.4, 2.0, 0.1]
    clf = SmoothedBetaClassifier(precision=precision).fit(X, y, sample_weight=weight)
    alpha = eq7_alpha(X, one_hot(y, clf.classes_, weight), [1.0, 1.0], precision, queries)
    assert_allclose(clf.predict_proba(queries), alpha / alpha.sum(axis=1, keepdims=True),
                    rtol=RTOL)
    assert clf.model_.size == np.count_nonzero(weight)  # zero weights dropped
    # Zero weight is the same as leaving the sample out, learned precisions included.
    kept = weight > 0
    learned = SmoothedBetaClassifier().fit(X, y, sample_weight=weight)
    removed = SmoothedBetaClassifier().fit(X[kept], y[kept], sample_weight=weight[kept])
    assert_array_equal(learned.precision_, removed.precision_)
    assert_array_equal(learned.predict_proba(queries), removed.predict_proba(queries))


def test_integer_weights_equal_repeated_rows(binary_data):
    # Repeated rows are one trial with summed counts, so this holds for learned precisions
    # too (the leave-one-out search sees the same trials either way).
    X, y, queries = binary_data
    weight = np.arange(len(y)) % 4  # 0, 1, 2, 3
    repeated = SmoothedBetaClassifier().fit(np.repeat(X, weight, axis=0), np.repeat(y, weight))
    weighted = SmoothedBetaClassifier().fit(X, y, sample_weight=weight)
    assert_allclose(weighted.precision_, repeated.precision_, rtol=RTOL)
    assert_allclose(weighted.predict_proba(queries), repeated.predict_proba(queries), rtol=RTOL)
    assert weighted.loss_ == pytest.approx(repeated.loss_, rel=RTOL)
    alpha = eq7_alpha(X, one_hot(y, weighted.classes_, weight), [1.0, 1.0],
                      weighted.precision_, queries)
    assert_allclose(weighted.predict_proba(queries), alpha / alpha.sum(axis=1, keepdims=True),
                    rtol=RTOL)


def test_fit_does_not_depend_on_sample_order(binary_data):
    X, y, queries = binary_data
    order = np.random.RandomState(1).permutation(len(y))
    a = SmoothedBetaClassifier().fit(X, y)
    b = SmoothedBetaClassifier().fit(X[order], y[order])
    assert_array_equal(a.precision_, b.precision_)
    assert_array_equal(a.predict_proba(queries), b.predict_proba(queries))


def test_learned_precision_and_loss(binary_data):
    X, y, queries = binary_data
    clf = SmoothedBetaClassifier().fit(X, y)
    assert clf.search_ is not None
    assert_array_equal(clf.precision_, clf.search_.precision)
    assert_array_equal(clf.precision_, clf.model_.precision)
    assert clf.loss_ == clf.search_.loss <= clf.search_.initial_loss
    assert clf.loss_ == pytest.approx(
        smoothbeta.loo_loss(clf.model_, clf.precision_, loss="least-squares").value, rel=1e-12)
    assert clf.precision_[0] > 0.0  # the feature that drives y stays on
    alpha = eq7_alpha(X, one_hot(y, clf.classes_), [1.0, 1.0], clf.precision_, queries)
    assert_allclose(clf.predict_proba(queries), alpha / alpha.sum(axis=1, keepdims=True),
                    rtol=RTOL)
    # With given precisions loss_ is the leave-one-out loss there, for the chosen loss.
    fixed = SmoothedBetaClassifier(precision=[1.0, 1.0, 1.0], loss="pseudo-likelihood")
    fixed.fit(X, y)
    assert fixed.loss_ == smoothbeta.loo_loss(fixed.model_, [1.0, 1.0, 1.0],
                                              loss="pseudo-likelihood").value
    # The search's budget is passed on.
    short = SmoothedBetaClassifier(max_evaluations=3).fit(X, y)
    assert short.search_.evaluations <= 3


def test_fewer_than_two_trials_fall_back_to_default_precision():
    # Two samples at one point are one trial: nothing to leave out.
    X = np.array([[0.5, -1.0], [0.5, -1.0]])
    clf = SmoothedBetaClassifier().fit(X, [0, 1])
    assert clf.model_.size == 1
    assert_array_equal(clf.precision_, smoothbeta.default_precision(2))
    assert np.isnan(clf.loss_)
    assert clf.search_ is None
    assert_allclose(clf.predict_beta([[0.5, -1.0]]), [[2.0, 2.0]], rtol=RTOL)


def test_multiclass_iris_is_the_dirichlet_of_eq9():
    X, y = load_iris(return_X_y=True)
    X = StandardScaler().fit_transform(X)
    clf = SmoothedBetaClassifier().fit(X, y)
    assert isinstance(clf.model_, smoothbeta.SmoothedDirichlet)
    assert clf.model_.classes == 3
    assert clf.score(X, y) > 0.9
    queries = X[::10] + 0.1
    alpha = eq7_alpha(X, one_hot(y, clf.classes_), [1.0, 1.0, 1.0], clf.precision_, queries)
    assert_allclose(clf.predict_beta(queries), alpha, rtol=RTOL)
    assert_allclose(clf.predict_proba(queries), alpha / alpha.sum(axis=1, keepdims=True),
                    rtol=RTOL)
    # An asymmetric prior, and alpha0 for every class when no prior is given.
    prior = [0.5, 1.0, 4.0]
    given = SmoothedBetaClassifier(precision=clf.precision_, prior=prior).fit(X, y)
    assert_array_equal(given.model_.prior, prior)
    alpha = eq7_alpha(X, one_hot(y, given.classes_), prior, clf.precision_, queries)
    assert_allclose(given.predict_beta(queries), alpha, rtol=RTOL)
    symmetric = SmoothedBetaClassifier(precision=1.0, alpha0=3.0, beta0=7.0).fit(X, y)
    assert_array_equal(symmetric.model_.prior, [3.0, 3.0, 3.0])


def test_random_state_makes_restarts_reproducible(binary_data):
    X, y, _ = binary_data
    fits = [
        SmoothedBetaClassifier(restarts=3, random_state=seed).fit(X, y)
        for seed in (7, 7, np.random.RandomState(7))
    ]
    for other in fits[1:]:
        assert_array_equal(fits[0].precision_, other.precision_)
        assert fits[0].search_.start_losses == other.search_.start_losses
    assert len(fits[0].search_.start_losses) == 4


def test_predict_beta_shapes_and_values(binary_data):
    X, y, queries = binary_data
    clf = SmoothedBetaClassifier(precision=[1.0, 0.5, 0.0], alpha0=2.0, beta0=3.0).fit(X, y)
    params = clf.predict_beta(queries)
    assert params.shape == (len(queries), 2)
    # Column 0 is alpha, the positive class classes_[1] ("yes"); column 1 is beta.
    alpha = eq7_alpha(X, one_hot(y, clf.classes_), [3.0, 2.0], [1.0, 0.5, 0.0], queries)
    assert_allclose(params, alpha[:, ::-1], rtol=RTOL)
    assert np.all(params[:, 0] >= 2.0) and np.all(params[:, 1] >= 3.0)
    assert_allclose(clf.predict_proba(queries)[:, 1], params[:, 0] / params.sum(axis=1),
                    rtol=RTOL)
    posterior = clf.model_.posterior(queries)
    assert_allclose(params[:, 0], posterior.alpha, rtol=RTOL)
    assert clf.predict_beta(queries[:1]).shape == (1, 2)


def test_ties_go_to_the_first_class():
    X = np.array([[0.0], [1.0]])
    clf = SmoothedBetaClassifier(precision=0.0).fit(X, ["b", "a"])  # flat: 2 vs 2 everywhere
    assert_array_equal(clf.predict([[5.0], [-3.0]]), ["a", "a"])


def test_pickle_round_trip(binary_data):
    X, y, queries = binary_data
    clf = SmoothedBetaClassifier().fit(X, y)
    back = pickle.loads(pickle.dumps(clf))
    assert_array_equal(back.predict_proba(queries), clf.predict_proba(queries))
    assert_array_equal(back.precision_, clf.precision_)
    assert back.loss_ == clf.loss_


@pytest.mark.parametrize(
    "params, match",
    [
        ({"loss": "hinge"}, "loss must be 'least-squares' or 'pseudo-likelihood'; got 'hinge'"),
        ({"alpha0": 0.0}, "alpha0 must be a finite number > 0"),
        ({"beta0": -1.0}, "beta0 must be a finite number > 0"),
        ({"prior": [1.0, 1.0, 1.0]}, r"prior must have one value per class \(2\)"),
        ({"prior": [1.0, np.nan]}, r"prior must be finite and > 0; prior\[1\]"),
        ({"precision": [1.0, 2.0]}, r"one value per feature \(3\)"),
        ({"precision": [1.0, -2.0, 0.0]}, r"precision must be finite and >= 0; precision\[1\]"),
        ({"restarts": -1}, "restarts must be an integer >= 0"),
        ({"max_evaluations": 0}, "max_evaluations must be None or an integer >= 1"),
    ],
)
def test_bad_parameters_raise_value_error_at_fit(binary_data, params, match):
    X, y, _ = binary_data
    clf = SmoothedBetaClassifier(**params)  # stored as given: no error yet
    with pytest.raises(ValueError, match=match):
        clf.fit(X, y)


def test_bad_data_raises_value_error(binary_data):
    X, y, queries = binary_data
    clf = SmoothedBetaClassifier(precision=1.0).fit(X, y)
    with pytest.raises(ValueError, match="X has 2 features, but SmoothedBetaClassifier is "
                                         "expecting 3 features"):
        clf.predict(queries[:, :2])
    with pytest.raises(ValueError, match="X has 2 features"):
        clf.predict_beta(queries[:, :2])
    weight = np.ones(len(y))
    weight[4] = -0.5
    with pytest.raises(ValueError, match=r"sample_weight must be >= 0 .*sample_weight\[4\] = -0.5"):
        SmoothedBetaClassifier().fit(X, y, sample_weight=weight)
    with pytest.raises(ValueError, match="sample_weight is zero for every sample"):
        SmoothedBetaClassifier().fit(X, y, sample_weight=np.zeros(len(y)))
    with pytest.raises(ValueError, match="at least 2 classes; y has 1 class"):
        SmoothedBetaClassifier().fit(X, np.full(len(y), "yes"))
    with pytest.raises(ValueError, match="Unknown label type"):
        SmoothedBetaClassifier().fit(X, X[:, 0])


def test_feature_names_from_a_dataframe(binary_data):
    pd = pytest.importorskip("pandas")
    X, y, queries = binary_data
    frame = pd.DataFrame(X, columns=["width", "height", "noise"])
    clf = SmoothedBetaClassifier().fit(frame, y)
    assert_array_equal(clf.feature_names_in_, ["width", "height", "noise"])
    assert clf.model_.feature_names == ["width", "height", "noise"]
    assert_allclose(clf.predict_proba(pd.DataFrame(queries, columns=frame.columns)),
                    SmoothedBetaClassifier().fit(X, y).predict_proba(queries), rtol=RTOL)
    assert not hasattr(SmoothedBetaClassifier().fit(X, y), "feature_names_in_")


class _Frame:
    """The two things scikit-learn takes feature names from (a `columns` attribute) and data
    from (`__array__`), so that the names are tested where pandas is not installed."""

    def __init__(self, data, columns):
        self.data, self.columns = np.asarray(data), list(columns)

    def __array__(self, dtype=None):
        return self.data if dtype is None else self.data.astype(dtype)


def test_feature_names_from_columns(binary_data):
    X, y, queries = binary_data
    clf = SmoothedBetaClassifier(precision=1.0).fit(_Frame(X, ["width", "height", "noise"]), y)
    assert_array_equal(clf.feature_names_in_, ["width", "height", "noise"])
    assert clf.model_.feature_names == ["width", "height", "noise"]
    clf.predict(_Frame(queries, ["width", "height", "noise"]))
    with pytest.raises(ValueError, match="feature names"):
        clf.predict(_Frame(queries, ["height", "width", "noise"]))
    # Names the C++ model refuses (repeated) stay on the estimator only.
    twice = SmoothedBetaClassifier(precision=1.0).fit(_Frame(X, ["a", "a", "b"]), y)
    assert_array_equal(twice.feature_names_in_, ["a", "a", "b"])
    assert twice.model_.feature_names == ["x0", "x1", "x2"]
    # A refit on a plain array forgets them.
    assert not hasattr(clf.fit(X, y), "feature_names_in_")


def test_loss_of_given_precision_is_computed_when_read(binary_data):
    X, y, _ = binary_data
    clf = SmoothedBetaClassifier(precision=0.5, loss="pseudo-likelihood").fit(X, y)
    clf.set_params(loss="least-squares")  # after fit: loss_ stays the fit's loss
    expected = smoothbeta.loo_loss(clf.model_, clf.precision_, loss="pseudo-likelihood").value
    assert clf.loss_ == expected
    assert clf.loss_ == expected  # cached
    assert not hasattr(SmoothedBetaClassifier(), "loss_")  # NotFittedError is an AttributeError


def test_learned_prior_mode(binary_data):
    X, y, queries = binary_data
    fixed = SmoothedBetaClassifier().fit(X, y)
    learned = SmoothedBetaClassifier(prior_mode="learned").fit(X, y)
    assert learned.loss_ <= fixed.loss_
    assert learned.search_.prior_mode == "learned"
    assert (learned.model_.alpha0, learned.model_.beta0) == tuple(learned.search_.prior)
    again = pickle.loads(pickle.dumps(learned))
    assert_array_equal(again.predict_proba(queries), learned.predict_proba(queries))
    assert again.search_.prior_mode == "learned"
    adaptive = SmoothedBetaClassifier(prior_mode="adaptive").fit(X, y)
    assert adaptive.search_.prior_mode == "adaptive" and adaptive.model_.adaptive_prior
    assert_array_equal(pickle.loads(pickle.dumps(adaptive)).predict_proba(queries),
                       adaptive.predict_proba(queries))
    with pytest.raises(ValueError, match="prior_mode must be"):
        SmoothedBetaClassifier(prior_mode="adaptive?").fit(X, y)
    with pytest.raises(ValueError, match="precision=None"):
        SmoothedBetaClassifier(prior_mode="learned", precision=1.0).fit(X, y)
