#!/usr/bin/python3
"""The adaptive prior's least strength on the calibration data sets (docs/RESULTS.md,
"Calibration on real data").

The folds, standardisation and scores of experiments/calibration.py; the model is fitted with
the library directly (learn_precision(prior="adaptive", strength_lower=R)) for each floor R, so
that only the floor differs. Prints, per data set and floor, the Brier score over the five test
folds and the strength each fold's search chose.

    /usr/bin/python3 experiments/adaptive_strength_floor.py [--build build]
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibration import datasets  # noqa: E402  (the same four data sets)

FLOORS = (1e-3, 1.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default="build", help="the build folder (its python/)")
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    import smoothbeta as sb
    from sklearn.model_selection import StratifiedKFold
    from sklearn.preprocessing import StandardScaler

    print("data set,floor,brier,strengths")
    for name, x, y in datasets():
        folds = list(StratifiedKFold(5, shuffle=True, random_state=0).split(x, y))
        for floor in FLOORS:
            errors, strengths = [], []
            for train, test in folds:
                scaler = StandardScaler().fit(x[train])
                xt, xe = scaler.transform(x[train]), scaler.transform(x[test])
                yt = y[train].astype(float)
                model = sb.SmoothedBeta(xt, yt, 1 - yt, np.full(x.shape[1], 3.0 / x.shape[1]))
                summary = sb.learn_precision(model, prior="adaptive", strength_lower=floor)
                errors.append((model.posterior(xe).mean() - y[test]) ** 2)
                strengths.append("%.3g" % summary.prior_strength)
            print('"%s",%g,%.4f,%s' % (name, floor, np.concatenate(errors).mean(), " ".join(strengths)))


if __name__ == "__main__":
    main()
