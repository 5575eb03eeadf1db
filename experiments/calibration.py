#!/usr/bin/python3
"""Calibration on real data (issue 15, item 4; docs/RESULTS.md, "Calibration").

Four of scikit-learn's bundled data sets, each a binary problem: breast cancer (30 features),
wine class 0 against the rest (13), iris versicolor against the rest (4), digits 3 against 8
(64). 5-fold stratified cross-validation (shuffled, seed 0); in each fold the features are
standardised by the training fold's mean and sd. Every method predicts the test fold's
probability of the positive class; the Brier score and log loss are over all test samples of
the five folds, the expected calibration error over 10 equal-width bins.

Methods:
  - smoothbeta with each prior option (SmoothedBetaClassifier, precisions learned with the
    default least-squares loss): fixed Be(1, 1) (the paper's), learned, adaptive;
  - smoothbeta "chosen": per training fold, the option with the lowest leave-one-out loss on
    that training fold (the user's rule: nothing of the test fold is used);
  - learning nothing: the training fold's rate of the positive class, everywhere;
  - k-NN (k = 15, distance weights), logistic regression (scikit-learn's defaults, C = 1),
  - scikit-learn's GaussianProcessClassifier with its defaults (1.0 * RBF(1.0), the kernel's
    hyperparameters fitted by its optimiser), and the same started at a length scale of sqrt(d)
    (the typical distance between standardised samples is about sqrt(2 d)).

    /usr/bin/python3 experiments/calibration.py [--out docs/results] [--build build]

writes calibration.csv and reliability diagrams (calibration_<set>.png for breast cancer and
digits) to --out, and prints the table of docs/RESULTS.md.
"""
import argparse
import os
import sys

import numpy as np


def datasets():
    from sklearn import datasets as ds

    cancer = ds.load_breast_cancer()
    wine = ds.load_wine()
    iris = ds.load_iris()
    digits = ds.load_digits()
    keep = np.isin(digits.target, (3, 8))
    return [
        ("breast cancer", cancer.data, cancer.target),
        ("wine, class 0 vs rest", wine.data, (wine.target == 0).astype(int)),
        ("iris, versicolor vs rest", iris.data, (iris.target == 1).astype(int)),
        ("digits, 3 vs 8", digits.data[keep], (digits.target[keep] == 8).astype(int)),
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--build", default="build", help="the build folder (its python/)")
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    from sklearn.gaussian_process import GaussianProcessClassifier
    from sklearn.gaussian_process.kernels import RBF
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import StratifiedKFold
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.preprocessing import StandardScaler

    from smoothbeta.calibration import reliability_diagram, scores
    from smoothbeta.sklearn import SmoothedBetaClassifier

    options = ("fixed", "learned", "adaptive")
    methods = [f"smoothbeta {o}" for o in options] + [
        "smoothbeta chosen", "learning nothing (the rate)", "k-NN (k = 15, distance)",
        "logistic regression", "Gaussian process", "Gaussian process, length scale sqrt(d)"]
    rows = []
    os.makedirs(args.out, exist_ok=True)
    for name, x, y in datasets():
        predicted = {m: np.zeros(y.size) for m in methods}
        chosen = []
        for train, test in StratifiedKFold(5, shuffle=True, random_state=0).split(x, y):
            scaler = StandardScaler().fit(x[train])
            xt, xs = scaler.transform(x[train]), scaler.transform(x[test])
            losses = {}
            for option in options:
                clf = SmoothedBetaClassifier(prior_mode=option).fit(xt, y[train])
                predicted[f"smoothbeta {option}"][test] = clf.predict_proba(xs)[:, 1]
                losses[option] = clf.loss_
            best = min(options, key=lambda o: losses[o])
            chosen.append(best)
            predicted["smoothbeta chosen"][test] = predicted[f"smoothbeta {best}"][test]
            predicted["learning nothing (the rate)"][test] = y[train].mean()
            for method, make in (
                    ("k-NN (k = 15, distance)",
                     lambda: KNeighborsClassifier(15, weights="distance")),
                    ("logistic regression", lambda: LogisticRegression(max_iter=5000)),
                    ("Gaussian process", lambda: GaussianProcessClassifier(random_state=0)),
                    ("Gaussian process, length scale sqrt(d)",
                     lambda: GaussianProcessClassifier(
                         1.0 * RBF(np.sqrt(x.shape[1])), random_state=0))):
                model = make().fit(xt, y[train])
                predicted[method][test] = model.predict_proba(xs)[:, 1]
        for method in methods:
            s = scores(y, predicted[method])
            rows.append({"data set": name, "method": method, **s,
                         "chosen": ",".join(chosen) if method == "smoothbeta chosen" else ""})
        if name.startswith(("breast", "digits")):
            tag = name.split(",")[0].replace(" ", "_")
            curves = {m.replace("smoothbeta ", "sb "): (y, predicted[m]) for m in methods
                      if m not in ("smoothbeta chosen", "learning nothing (the rate)",
                                   "Gaussian process")}
            reliability_diagram(curves, os.path.join(args.out, f"calibration_{tag}.png"),
                                title=f"{name}: 5-fold test predictions")

    with open(os.path.join(args.out, "calibration.csv"), "w") as f:
        f.write("data_set,method,brier,log_loss,ece,chosen\n")
        for r in rows:
            f.write(f"\"{r['data set']}\",\"{r['method']}\",{r['brier']:.6f},{r['log_loss']:.6f},"
                    f"{r['ece']:.6f},\"{r['chosen']}\"\n")
    print("| data set | method | Brier | log loss | ECE |")
    print("|---|---|---|---|---|")
    for r in rows:
        extra = f" (folds: {r['chosen']})" if r["chosen"] else ""
        print(f"| {r['data set']} | {r['method']}{extra} | {r['brier']:.4f} | "
              f"{r['log_loss']:.3f} | {r['ece']:.3f} |")


if __name__ == "__main__":
    main()
