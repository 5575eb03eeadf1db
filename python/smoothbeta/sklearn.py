"""A scikit-learn classifier over the smoothed beta model (paper Eq. 7, Eq. 9 and Eq. 10).

``SmoothedBetaClassifier`` turns labelled samples into the trials of the paper and predicts, at
every query, the posterior of the class probabilities: a Beta for two classes (Eq. 7) and a
Dirichlet for more (Eq. 9). The kernel precisions are learned by leave-one-out unless given.
"""

import numbers

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils import check_random_state
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import _check_sample_weight, check_is_fitted

from . import (
    LOSSES,
    SmoothedBeta,
    SmoothedDirichlet,
    active_precision_report,
    default_precision,
    learn_precision,
    loo_loss,
)

try:  # scikit-learn >= 1.6 made input validation a function ...
    from sklearn.utils.validation import validate_data as _validate_data
except ImportError:  # ... earlier ones (Debian bookworm's 1.2.1) a method.

    def _validate_data(estimator, **kwargs):
        return estimator._validate_data(**kwargs)


__all__ = ["SmoothedBetaClassifier"]

_LOSSES = LOSSES  # the library's names, as learn_precision takes them


class SmoothedBetaClassifier(ClassifierMixin, BaseEstimator):
    """Non-parametric smoothed Beta (two classes) or Dirichlet (more) classifier.

    The posterior at a query ``x`` is the prior plus the kernel-weighted class counts of all
    training samples (Montesano & Lopes 2012, Eq. 7 and Eq. 9)::

        alpha_j(x) = prior_j + sum_i K(x, x_i) count_ij
        K(x, y)    = exp(-1/2 sum_k precision_k (x_k - y_k)^2)

    ``predict_proba`` returns the posterior means ``alpha_j / sum_j alpha_j`` and
    ``predict_beta`` the parameters themselves. With ``precision=None`` the per-feature
    precisions are learned by minimising a leave-one-out loss under ``precision >= 0``
    (Sec. 3.3, Eq. 10), which switches irrelevant features off exactly (precision 0).

    Parameters
    ----------
    alpha0 : float, default=1.0
        Prior parameter (pseudo-count) of the positive class ``classes_[1]`` when there are
        two classes. With more than two classes and ``prior=None``, the prior parameter of
        every class (a symmetric Dirichlet prior). Must be > 0. Ignored when ``prior`` is given.
    beta0 : float, default=1.0
        Prior parameter of the negative class ``classes_[0]`` when there are two classes. Not
        used with more than two classes (give ``prior`` for an asymmetric Dirichlet prior).
        Must be > 0. Ignored when ``prior`` is given.
    prior : array-like of shape (n_classes,), default=None
        One prior parameter (> 0) per class, in the order of ``classes_``. Overrides
        ``alpha0`` and ``beta0``: for two classes ``prior=[b, a]`` is ``beta0=b, alpha0=a``.
    precision : float or array-like of shape (n_features,), default=None
        Kernel precisions (>= 0, ``1 / bandwidth**2``) in the units of the features as given
        to ``fit`` (standardise the features first, e.g. in a ``Pipeline``, if their scales
        differ). ``None``: learned by leave-one-out (``smoothbeta.learn_precision``). A
        number or an array: used as is (a number for every feature), nothing is learned.
    loss : {"least-squares", "pseudo-likelihood"}, default="least-squares"
        The leave-one-out loss that is minimised when learning the precisions, and reported
        as ``loss_``: the Brier score of the leave-one-out means (Eq. 10, divided by the
        number of trials) or the negative log leave-one-out beta-binomial (Dirichlet-
        multinomial) probability of each trial's counts.
    restarts : int, default=0
        Extra starts of the precision search after the default one, drawn at random from
        ``random_state``; the best start wins. Only used when ``precision=None``.
    max_evaluations : int, default=None
        Loss and gradient evaluations allowed per start of the search (``None``: the library's
        default, 500). Only used when ``precision=None``.
    search : {"auto", "exact", "staged"}, default="auto"
        How the precision search evaluates the loss: every trial held out in turn
        (``"exact"``), or for many trials in stages on random subsets (``"staged"``, see
        ``smoothbeta.learn_precision`` and docs/SCALING.md); ``"auto"`` is exact up to 3000
        trials. Only used when ``precision=None``.
    prior_mode : {"fixed", "learned", "adaptive"}, default="fixed"
        ``"fixed"``: the prior as given (``alpha0``, ``beta0`` or ``prior``), the paper's
        model. ``"learned"``: its parameters are learned with the precisions by the same
        leave-one-out loss, starting from the given ones (and, under the pseudo-likelihood of
        samples with several counts, the weight of every trial's counts;
        ``model_.count_weight``). ``"adaptive"``: the prior at x is its strength r times a
        (multinomial) logistic regression's probabilities m(x), so that far from the samples
        the model follows the regression's trend; r is learned with the precisions
        (``model_.adaptive_prior``). Needs ``precision=None``.
    random_state : int, RandomState instance or None, default=None
        Seeds the restarts of the precision search and the staged search's subsets (turned
        into the 64-bit ``seed`` of ``smoothbeta.learn_precision``). With ``restarts=0`` and an
        exact search the search is deterministic and this has no effect. Pass an int for
        reproducible fits.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        The class labels seen in ``fit`` (including classes whose samples all weigh zero).
    precision_ : ndarray of shape (n_features,)
        The kernel precisions used, learned or given.
    loss_ : float
        The leave-one-out loss (``loss``) of the training trials at ``precision_``; NaN when
        there are fewer than 2 trials. With given precisions it is computed when first read.
    n_features_in_ : int
        Number of features seen during ``fit``.
    feature_names_in_ : ndarray of shape (n_features_in_,)
        Names of the features seen during ``fit``; only defined when ``X`` has feature names
        that are all strings (a pandas DataFrame). They are also set on ``model_``.
    model_ : smoothbeta.SmoothedBeta or smoothbeta.SmoothedDirichlet
        The fitted model: ``SmoothedBeta`` for two classes (successes are ``classes_[1]``,
        failures ``classes_[0]``), ``SmoothedDirichlet`` for more (counts in the order of
        ``classes_``).
    search_ : smoothbeta.BandwidthSummary or None
        What the precision search did (``brief_report()``); None when the precisions were
        given or could not be learned. An estimator restored from a pickle (or copied) has a
        plain record here with the same attributes and reports, as the compiled summary does
        not pickle.

    Notes
    -----
    How samples become trials. A sample of class ``j`` with weight ``w`` adds ``w`` to the
    count of class ``j`` at its feature vector: weights are fractional counts, so an integer
    weight ``k`` is the same as ``k`` copies of the sample. Samples of weight 0 are dropped
    (exactly as if they were not there). Samples with identical feature vectors are one
    trial of the paper, ``(x_i, S_i, U_i)``, whose counts are the sums of their weights; the
    leave-one-out search therefore leaves out a whole point, never one copy of a point while
    its twin stays (which would reward an infinitely narrow kernel). The leave-one-out loss
    is a mean over these trials, each counting once whatever its weight (Eq. 10); weights act
    through the kernel sums. The trials are kept in the lexicographic order of their
    features, so a fit does not depend on the order of the samples.

    Learning needs at least 2 trials (distinct feature vectors with non-zero weight). With
    fewer, ``fit`` uses ``smoothbeta.default_precision(n_features)`` (3 / n_features per
    feature, meant for standardised features), ``loss_`` is NaN and ``search_`` is None.

    At least two classes are required in ``y``; all weights zero is an error.

    scikit-learn's ``check_estimator`` (1.2.1) passes in full: no check is skipped or
    expected to fail through tags (there are no ``_xfail_checks``). Only the checks that
    need pandas are skipped, by scikit-learn itself, where pandas is not installed.

    Examples
    --------
    >>> from sklearn.datasets import load_breast_cancer
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.preprocessing import StandardScaler
    >>> from smoothbeta.sklearn import SmoothedBetaClassifier
    >>> X, y = load_breast_cancer(return_X_y=True)
    >>> clf = make_pipeline(StandardScaler(), SmoothedBetaClassifier()).fit(X, y)
    >>> clf.predict_proba(X[:2]).shape
    (2, 2)
    """

    def __init__(
        self,
        alpha0=1.0,
        beta0=1.0,
        prior=None,
        precision=None,
        loss="least-squares",
        restarts=0,
        max_evaluations=None,
        search="auto",
        prior_mode="fixed",
        random_state=None,
    ):
        # scikit-learn's rule: store as given, validate in fit (so set_params and clone work).
        self.alpha0 = alpha0
        self.beta0 = beta0
        self.prior = prior
        self.precision = precision
        self.loss = loss
        self.restarts = restarts
        self.max_evaluations = max_evaluations
        self.search = search
        self.prior_mode = prior_mode
        self.random_state = random_state

    def fit(self, X, y, sample_weight=None):
        """Build the model from the samples and learn its precisions unless given.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training features (finite).
        y : array-like of shape (n_samples,)
            Class labels; at least two distinct classes.
        sample_weight : array-like of shape (n_samples,), default=None
            Non-negative fractional counts: a sample adds its weight to its class count.
            ``None``: every sample counts 1. Zero-weight samples are dropped.

        Returns
        -------
        self : SmoothedBetaClassifier
            The fitted estimator.
        """
        X, y = _validate_data(self, X=X, y=y, dtype=np.float64, order="C")
        check_classification_targets(y)
        n_features = X.shape[1]
        self._check_search_params()
        classes, y_index = np.unique(y, return_inverse=True)
        if classes.size < 2:
            raise ValueError(
                f"{type(self).__name__} needs samples of at least 2 classes; "
                f"y has {classes.size} class: {classes.tolist()}"
            )
        prior = self._prior(classes.size)
        fixed = self._fixed_precision(n_features)
        weight = _sample_weight(sample_weight, X)

        keep = weight > 0
        if not keep.any():
            raise ValueError("sample_weight is zero for every sample: there is nothing to fit")
        trials, counts = _merge_trials(X[keep], y_index[keep], weight[keep], classes.size)

        start = fixed if fixed is not None else default_precision(n_features)
        if classes.size == 2:
            # Successes are the positive class classes_[1], as scikit-learn's binary convention.
            model = SmoothedBeta(
                trials,
                np.ascontiguousarray(counts[:, 1]),
                np.ascontiguousarray(counts[:, 0]),
                start,
                alpha0=float(prior[1]),
                beta0=float(prior[0]),
            )
        else:
            model = SmoothedDirichlet(trials, counts, start, prior)
        if hasattr(self, "feature_names_in_"):
            names = [str(name) for name in self.feature_names_in_]
            # The C++ model refuses empty or repeated names, which a DataFrame may have;
            # the model then keeps its default names and the estimator its own.
            if all(names) and len(set(names)) == len(names):
                model.feature_names = names

        search = None
        loss_value = None  # with given precisions: computed when loss_ is first read
        if fixed is None and model.size >= 2:
            seed = int(check_random_state(self.random_state).randint(
                np.iinfo(np.uint64).max, dtype=np.uint64))
            options = {"loss": self.loss, "restarts": int(self.restarts), "seed": seed,
                       "method": self.search, "prior": self.prior_mode}
            if self.max_evaluations is not None:
                options["max_evaluations"] = int(self.max_evaluations)
            search = learn_precision(model, **options)  # sets the model's precision
            loss_value = float(search.loss)
        elif model.size < 2:
            loss_value = float("nan")

        self.classes_ = classes
        self.model_ = model
        self.search_ = search
        self.precision_ = np.array(model.precision, dtype=np.float64)
        self._loss_value = loss_value
        self._loss_name = self.loss  # loss_'s loss, whatever set_params does after fit
        return self

    @property
    def loss_(self):
        """The leave-one-out loss of the training trials at ``precision_`` (NaN for < 2)."""
        check_is_fitted(self)
        # Given precisions need no search, and the loss alone costs as much as predicting
        # every training sample (O(n^2 d)): a grid search over precisions should not pay
        # for a number it never reads, so it is computed on first use.
        if self._loss_value is None:
            value = loo_loss(self.model_, self.precision_, loss=self._loss_name, gradient=False)
            self._loss_value = float(value.value)
        return self._loss_value

    def predict_beta(self, X):
        """Posterior parameters at each row of ``X`` (Eq. 7 or Eq. 9).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query features.

        Returns
        -------
        params : ndarray of shape (n_samples, 2) or (n_samples, n_classes)
            Two classes: columns ``[alpha, beta]`` of the Beta posterior of the probability of
            the positive class ``classes_[1]`` (alpha counts ``classes_[1]``, beta
            ``classes_[0]``; note the order is the reverse of ``classes_``). More classes: the
            Dirichlet parameters, one column per class in the order of ``classes_``.
        """
        check_is_fitted(self)
        X = _validate_data(self, X=X, dtype=np.float64, order="C", reset=False)
        posterior = self.model_.posterior(X)
        if self.classes_.size == 2:
            return np.column_stack([posterior.alpha, posterior.beta])
        return np.asarray(posterior, dtype=np.float64)

    def predict_proba(self, X):
        """Posterior mean probability of each class at each row of ``X``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query features.

        Returns
        -------
        proba : ndarray of shape (n_samples, n_classes)
            Columns in the order of ``classes_``; rows sum to 1.
        """
        params = self.predict_beta(X)
        if self.classes_.size == 2:
            params = params[:, ::-1]  # [alpha, beta] -> classes_ order [beta, alpha]
        # Each column divided by the total (not 1 - the others) keeps small probabilities
        # accurate to the last bits.
        return params / params.sum(axis=1, keepdims=True)

    def predict(self, X):
        """Most probable class (largest posterior mean) at each row of ``X``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Query features.

        Returns
        -------
        y : ndarray of shape (n_samples,)
            Labels from ``classes_``; a tie goes to the class that comes first in ``classes_``.
        """
        proba = self.predict_proba(X)  # first: it raises NotFittedError before classes_ exists
        return self.classes_[np.argmax(proba, axis=1)]

    def __getstate__(self):
        state = super().__getstate__()
        search = state.get("search_")
        # The compiled BandwidthSummary cannot be pickled (pybind11 gives a class pickling only
        # through py::pickle, which it lacks): a fitted estimator would then not pickle, copy
        # or go through joblib. Until it can, a pickle keeps its fields in a plain record.
        if search is not None and not hasattr(search, "__setstate__"):
            state["search_"] = _SearchRecord(search)
        return state

    def _check_search_params(self):
        if not isinstance(self.loss, str) or self.loss not in _LOSSES:
            raise ValueError(
                f"loss must be 'least-squares' or 'pseudo-likelihood'; got {self.loss!r}"
            )
        if not _is_int(self.restarts) or self.restarts < 0:
            raise ValueError(f"restarts must be an integer >= 0; got {self.restarts!r}")
        if not isinstance(self.search, str) or self.search not in ("auto", "exact", "staged"):
            raise ValueError(f"search must be 'auto', 'exact' or 'staged'; got {self.search!r}")
        if not isinstance(self.prior_mode, str) or self.prior_mode not in (
                "fixed", "learned", "adaptive"):
            raise ValueError(
                f"prior_mode must be 'fixed', 'learned' or 'adaptive'; got {self.prior_mode!r}")
        if self.prior_mode != "fixed" and self.precision is not None:
            raise ValueError(
                f"prior_mode={self.prior_mode!r} learns the prior with the precisions: "
                "give precision=None"
            )
        if self.max_evaluations is not None and (
            not _is_int(self.max_evaluations) or self.max_evaluations < 1
        ):
            raise ValueError(
                f"max_evaluations must be None or an integer >= 1; got {self.max_evaluations!r}"
            )

    def _prior(self, n_classes):
        """The prior parameters in the order of classes_."""
        if self.prior is None:
            alpha0 = _positive("alpha0", self.alpha0)
            if n_classes > 2:
                return np.full(n_classes, alpha0)
            return np.array([_positive("beta0", self.beta0), alpha0])
        prior = _float_array("prior", self.prior)
        if prior.shape != (n_classes,):
            raise ValueError(
                f"prior must have one value per class ({n_classes}); got shape {prior.shape}"
            )
        bad = np.flatnonzero(~(np.isfinite(prior) & (prior > 0)))
        if bad.size:
            raise ValueError(f"prior must be finite and > 0; prior[{bad[0]}] = {prior[bad[0]]!r}")
        return prior

    def _fixed_precision(self, n_features):
        """The given precisions as a float64 array, or None when they are to be learned."""
        if self.precision is None:
            return None
        precision = _float_array("precision", self.precision)
        if precision.ndim == 0:
            precision = np.full(n_features, float(precision))
        if precision.shape != (n_features,):
            raise ValueError(
                f"precision must be a number or one value per feature ({n_features}); "
                f"got shape {precision.shape}"
            )
        bad = np.flatnonzero(~(np.isfinite(precision) & (precision >= 0)))
        if bad.size:
            raise ValueError(
                f"precision must be finite and >= 0; precision[{bad[0]}] = {precision[bad[0]]!r}"
            )
        return precision


class _SearchRecord:
    """A BandwidthSummary's fields and reports, as a picklable record (see __getstate__)."""

    _FIELDS = ("precision", "loss", "initial_loss", "evaluations", "iterations", "termination",
               "active", "start_losses", "loss_name", "prior_mode", "prior", "count_weight")

    def __init__(self, summary):
        for field in self._FIELDS:
            value = getattr(summary, field)
            setattr(self, field, value.copy() if isinstance(value, np.ndarray) else value)
        self._brief = summary.brief_report()

    def __setstate__(self, state):
        self.__dict__.update(state)

    def brief_report(self):
        return self._brief

    def full_report(self, feature_names):
        return self._brief + "\n" + active_precision_report(self.precision, feature_names)

    def __repr__(self):
        return f"<BandwidthSummary: {self._brief}>"


def _is_int(value):
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _positive(name, value):
    if (
        not isinstance(value, numbers.Real)
        or isinstance(value, bool)
        or not np.isfinite(value)
        or value <= 0
    ):
        raise ValueError(f"{name} must be a finite number > 0; got {value!r}")
    return float(value)


def _float_array(name, value):
    try:
        return np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be numbers; got {value!r}") from error


def _sample_weight(sample_weight, X):
    """Validated non-negative weights, one per row of X (ones when None)."""
    if sample_weight is None:
        return np.ones(X.shape[0])
    weight = _check_sample_weight(sample_weight, X, dtype=np.float64)
    negative = np.flatnonzero(weight < 0)
    if negative.size:
        i = negative[0]
        raise ValueError(
            "sample_weight must be >= 0 (weights are fractional counts); "
            f"sample_weight[{i}] = {weight[i]!r}"
        )
    return weight


def _merge_trials(X, y_index, weight, n_classes):
    """Distinct rows of X (lexicographic order) and their summed weights per class."""
    trials, row = np.unique(X, axis=0, return_inverse=True)
    row = row.reshape(-1)  # numpy 2.0.0 returned the inverse of an axis unique as 2-D
    counts = np.zeros((trials.shape[0], n_classes))
    np.add.at(counts, (row, y_index), weight)
    return np.ascontiguousarray(trials), counts
