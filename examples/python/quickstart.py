#!/usr/bin/python3
"""smoothbeta's Python quick start: fit, predict with intervals, choose the next trial.

The same steps as the README's command-line quick start, on the same toy data
(examples/grasp_toy.csv: grasps of boxes of several widths and heights, with a feature that is
only noise):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/quickstart.py

It prints the learned precisions (the noise feature is switched off), the posterior at the
query points of examples/grasp_toy_query.csv with 90 % credible intervals, and the candidate
the expected-improvement criterion (Eq. 12) would try next.
"""

import csv
import pathlib

import numpy as np

import smoothbeta as sb

HERE = pathlib.Path(__file__).resolve().parent.parent  # examples/


def read_csv(path, columns):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[c]) for c in columns] for r in rows])


features = ["width", "height", "noise"]
trials = read_csv(HERE / "grasp_toy.csv", features + ["successes", "failures"])
x, successes, failures = trials[:, :3], trials[:, 3], trials[:, 4]

# 1. The model of Eq. 7 with a Be(1, 1) prior, and its precisions learned by leave-one-out
#    (Eq. 10); features whose best precision is 0 are switched off.
model = sb.SmoothedBeta(x, successes, failures, sb.default_precision(3))
model.feature_names = features
summary = sb.learn_precision(model, restarts=2, seed=1)
print(summary.full_report(model.feature_names), end="")

# 2. The posterior of the success probability at new points, with 90 % credible intervals.
queries = read_csv(HERE / "grasp_toy_query.csv", features)
posterior = model.posterior(queries)
lower, upper = posterior.interval(0.9)
print("\n width height  noise   mean  90% interval")
for q, m, lo, hi in zip(queries, posterior.mean(), lower, upper):
    print(f"{q[0]:6.2f} {q[1]:6.2f} {q[2]:6.2f}  {m:.3f}  [{lo:.3f}, {hi:.3f}]")

# 3. The next trial: of 2,000 random candidate boxes, the one of largest expected improvement
#    (Eq. 12), seeded so that the choice is the same every run.
rng = np.random.default_rng(0)
candidates = np.column_stack([rng.uniform(1, 10, 2000), rng.uniform(1, 20, 2000),
                              rng.uniform(0, 1, 2000)])
choice = sb.select(model, candidates, "ei", seed=1)
best = candidates[choice.indices[0]]
print(f"\nnext trial (ei): width {best[0]:.2f}, height {best[1]:.2f} "
      f"(score {choice.scores[0]:.4g}, predicted success "
      f"{model.posterior_at(best).mean():.3f})")
