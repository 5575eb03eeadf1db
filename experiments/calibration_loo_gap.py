#!/usr/bin/python3
"""How far the leave-one-out loss that chooses a prior option lies from the test folds' Brier
score, on breast cancer (docs/RESULTS.md, "Calibration on real data": why the user's rule
misses there).

    /usr/bin/python3 experiments/calibration_loo_gap.py [--build build]

The folds, standardisation and model of experiments/calibration.py (SmoothedBeta with the
least-squares leave-one-out search, each prior option), one line per fold and option: the
search's leave-one-out loss on the training fold (a mean squared error of the held-out
predictions, the Brier score's own form), the Brier score on the test fold, and the features
kept; then logistic regression's (C = 1) exact leave-one-out squared error on each training
fold (refitted without each sample) beside its test Brier.
"""
import argparse
import os
import sys

import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default="build", help="the build folder (its python/)")
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    from sklearn import datasets
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import StratifiedKFold
    from sklearn.preprocessing import StandardScaler

    import smoothbeta as sb

    data = datasets.load_breast_cancer()
    x, y = data.data, data.target
    print("fold,method,loo_loss,test_brier,active")
    folds = StratifiedKFold(5, shuffle=True, random_state=0).split(x, y)
    for fold, (train, test) in enumerate(folds):
        scaler = StandardScaler().fit(x[train])
        xt, xs, yt, ys = scaler.transform(x[train]), scaler.transform(x[test]), y[train], y[test]
        for mode in ("fixed", "learned", "adaptive"):
            model = sb.SmoothedBeta(xt, yt.astype(float), 1.0 - yt,
                                    sb.default_precision(x.shape[1]))
            search = sb.learn_precision(model, prior=mode)
            brier = np.mean((ys - model.posterior(xs).mean()) ** 2)
            print("%d,smoothbeta %s,%.4f,%.4f,%d"
                  % (fold, mode, search.loss, brier, len(search.active)))
        loo = np.array([LogisticRegression(max_iter=5000)
                        .fit(np.delete(xt, i, 0), np.delete(yt, i))
                        .predict_proba(xt[i:i + 1])[0, 1] for i in range(yt.size)])
        lr = LogisticRegression(max_iter=5000).fit(xt, yt)
        brier = np.mean((ys - lr.predict_proba(xs)[:, 1]) ** 2)
        print("%d,logistic regression,%.4f,%.4f,%d"
              % (fold, np.mean((yt - loo) ** 2), brier, x.shape[1]))


if __name__ == "__main__":
    main()
