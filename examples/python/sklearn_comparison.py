#!/usr/bin/python3
"""How well SmoothedBetaClassifier's probabilities are calibrated beside scikit-learn's own
classifiers, on scikit-learn's bundled breast cancer data set (569 tumours, 30 features,
malignant or benign).

Every model is a Pipeline of a StandardScaler (fitted on the training fold only) and the
classifier, scored by stratified 5-fold cross-validation with a fixed seed:

  smoothbeta           SmoothedBetaClassifier, precisions learned by leave-one-out (Eq. 10)
  gaussian_process     GaussianProcessClassifier, 1.0 * RBF(1.0), hyper-parameters optimised
  knn_15_distance      KNeighborsClassifier, k = 15, distance weights
  logistic_regression  LogisticRegression (C = 1)
  dummy_prior          DummyClassifier(strategy="prior"): the training fold's base rate, a rule
                       that learns nothing from the features; any model must beat it

It prints one row per model: the Brier score (mean squared error of the predicted probability
of malignancy; lower is better) and its standard deviation over the folds, the log loss, the
accuracy and the mean fit time in seconds. A model's row is whitespace-separated, so the table
can be read back by a program (python/tests/test_example_sklearn.py does).

Run from the repository's root after `make build`:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sklearn_comparison.py

It takes about 35 s of CPU on one core of a 2-core AMD EPYC, nearly all of it the Gaussian
process's hyper-parameter search. --quick uses a stratified subsample of 200 tumours and 3 folds
(about 3 s); --seed changes the folds (and the subsample).
"""
import argparse
import sys
import time

import numpy as np
from sklearn.datasets import load_breast_cancer
from sklearn.dummy import DummyClassifier
from sklearn.gaussian_process import GaussianProcessClassifier
from sklearn.gaussian_process.kernels import RBF, ConstantKernel
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import accuracy_score, brier_score_loss, log_loss
from sklearn.model_selection import StratifiedKFold, train_test_split
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from smoothbeta.sklearn import SmoothedBetaClassifier


def models(seed):
    return {
        "smoothbeta": SmoothedBetaClassifier(),
        "gaussian_process": GaussianProcessClassifier(
            ConstantKernel(1.0) * RBF(1.0), random_state=seed),
        "knn_15_distance": KNeighborsClassifier(n_neighbors=15, weights="distance"),
        "logistic_regression": LogisticRegression(max_iter=1000),
        "dummy_prior": DummyClassifier(strategy="prior"),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="200 tumours, 3 folds: a smoke test in a few seconds")
    parser.add_argument("--seed", type=int, default=0, help="folds' (and subsample's) seed")
    args = parser.parse_args(argv)

    X, y = load_breast_cancer(return_X_y=True)
    # The data set codes malignant as 0; the probability scored is that of malignancy, the
    # outcome that matters, so it is made the positive class.
    y = 1 - y
    folds = 5
    if args.quick:
        X, _, y, _ = train_test_split(X, y, train_size=200, stratify=y, random_state=args.seed)
        folds = 3
    cv = StratifiedKFold(folds, shuffle=True, random_state=args.seed)

    print(f"breast cancer: {len(y)} tumours, {X.shape[1]} standardised features, "
          f"{y.mean():.3f} malignant; stratified {folds}-fold CV, seed {args.seed}")
    print(f"{'model':<20} {'brier':>8} {'brier_sd':>8} {'log_loss':>8} {'accuracy':>8} "
          f"{'fit_s':>7}")
    for name, classifier in models(args.seed).items():
        brier, logloss, accuracy, seconds = [], [], [], []
        for train, test in cv.split(X, y):
            pipe = make_pipeline(StandardScaler(), classifier)
            start = time.perf_counter()
            pipe.fit(X[train], y[train])
            seconds.append(time.perf_counter() - start)
            # Column of the positive class, found by label rather than assumed.
            p = pipe.predict_proba(X[test])[:, list(pipe.classes_).index(1)]
            brier.append(brier_score_loss(y[test], p))
            logloss.append(log_loss(y[test], p, labels=[0, 1]))
            accuracy.append(accuracy_score(y[test], pipe.predict(X[test])))
        print(f"{name:<20} {np.mean(brier):8.4f} {np.std(brier):8.4f} {np.mean(logloss):8.4f} "
              f"{np.mean(accuracy):8.4f} {np.mean(seconds):7.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
