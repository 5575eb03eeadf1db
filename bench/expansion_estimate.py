#!/usr/bin/python3
"""What a fast Gauss transform could save on the posterior benchmark's data (docs/SCALING.md).

The posterior against 10^6 rendered trials (bench/posterior_scale.sh) misses its 2 s target: the
learned kernels are wide, so the tree can leave nothing out at the default bound (1e-9 of each
sum). This script estimates, without building it, the work of the usual remedy for wide kernels,
a Taylor-series fast Gauss transform (the "improved" FGT: trials grouped into clusters, each
cluster's kernel sum a polynomial of the query around the cluster's centre), with the same bound.

In units where K(x, y) = exp(-|x - y|^2) (the library's z / sqrt(2), z = sqrt(w) (x - mean)),
for a cluster with centre c and radius r, a query at u = |x - c| and t = 2 u r:
  - the cluster's contribution is at most W exp(-max(u - r, 0)^2) (W: its weight), and at least
    W exp(-(u + r)^2);
  - its Taylor series of total degree p (C(p + a, a) terms in a dimensions) is off by at most
    exp(-u^2) M0 t^(p+1) e^t / (p+1)!, with M0 = sum of w_j exp(-|y_j - c|^2) (a rigorous bound:
    Lagrange's remainder of exp(2 (x - c).(y - c)) for every trial).
Each query gets an error budget of tol/2 of the least possible sum, shared among the clusters half
equally and half in proportion to their largest contributions. A cluster is left out if its
largest contribution fits its budget, expanded at the least order that fits (if that has fewer
terms than the cluster has trials), else summed exactly. Clusters: a k-d tree with splits at
the midpoint of the widest side, down to nodes of radius r0 or at most `--min` trials.

    /usr/bin/python3 bench/expansion_estimate.py [DATA_DIR]   (bench/posterior_scale.sh's data)

Prints, per setting, the mean over sampled pool pixels of the kernels summed exactly and of the
series terms, both as a share of the exact path's n kernels, and the moments' one-off cost.
"""
import argparse
import math
import os

import numpy as np


def clusters(z, r0, min_size):
    """Index arrays of the clusters (midpoint splits of the widest side; deterministic)."""
    out, stack = [], [np.arange(z.shape[0])]
    while stack:
        idx = stack.pop()
        pts = z[idx]
        centre = pts.mean(axis=0)
        radius = math.sqrt(((pts - centre) ** 2).sum(axis=1).max())
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        k = int(np.argmax(hi - lo))
        if radius <= r0 or idx.size <= min_size or hi[k] == lo[k]:
            out.append(idx)
            continue
        left = pts[:, k] < 0.5 * (lo[k] + hi[k])
        stack += [idx[left], idx[~left]]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("data", nargs="?",
                        default=os.path.expanduser("~/.cache/smoothbeta/posterior-scale"))
    parser.add_argument("--queries", type=int, default=300, help="pool pixels sampled (seed 1)")
    parser.add_argument("--tolerance", type=float, default=1e-9)
    parser.add_argument("--min", type=int, default=64, help="trials below which a node stays whole")
    args = parser.parse_args()

    w = np.array([float(t) for t in open(os.path.join(args.data, "precision.csv")).read().split(",")])
    active = np.nonzero(w > 0)[0]
    raw = np.load(os.path.join(args.data, "trials.npy"), mmap_mode="r")
    trials = np.empty((raw.shape[0], active.size))
    for i in range(0, raw.shape[0], 100000):
        trials[i:i + 100000] = raw[i:i + 100000][:, active]
    mean = trials.mean(axis=0)
    scale = np.sqrt(w[active] / 2.0)
    trials = (trials - mean) * scale
    outcome = np.load(os.path.join(args.data, "outcomes.npy")).astype(float)
    weights = np.stack([outcome, 1.0 - outcome], axis=1)  # successes, failures
    pool = np.load(os.path.join(args.data, "pool.npy"), mmap_mode="r").reshape(-1, w.size)
    pick = np.random.default_rng(1).choice(pool.shape[0], args.queries, replace=False)
    queries = (np.asarray(pool[np.sort(pick)][:, active]) - mean) * scale
    n, a = trials.shape
    print("trials %d, active features %d, sampled queries %d, tolerance %g"
          % (n, a, args.queries, args.tolerance))
    print("| r0 | max order | clusters | kernels summed exactly (share of n) | series terms "
          "(share of n) | left out (share of clusters) | moments (terms x trials) |")
    print("|---|---|---|---|---|---|---|")
    for r0 in (0.1, 0.2, 0.3, 0.5, 0.8):
        groups = clusters(trials, r0, args.min)
        centre = np.array([trials[g].mean(axis=0) for g in groups])
        radius = np.array([math.sqrt(((trials[g] - c) ** 2).sum(axis=1).max())
                           for g, c in zip(groups, centre)])
        size = np.array([g.size for g in groups], dtype=float)
        wsum = np.array([weights[g].sum(axis=0) for g in groups])
        m0 = np.array([(weights[g] * np.exp(-((trials[g] - c) ** 2).sum(axis=1))[:, None]).sum(axis=0)
                       for g, c in zip(groups, centre)])
        for pmax in (4, 6, 8, 10):
            terms = np.array([math.comb(p + a, a) for p in range(pmax + 1)], dtype=float)
            inv_fact = np.array([1.0 / math.factorial(p + 1) for p in range(pmax + 1)])
            exact = series = left_out = 0.0
            for x in queries:
                u = np.sqrt(((centre - x) ** 2).sum(axis=1))
                largest = wsum * np.exp(-np.maximum(u - radius, 0.0) ** 2)[:, None]
                least = (wsum * np.exp(-(u + radius) ** 2)[:, None]).sum(axis=0)
                budget = 0.5 * args.tolerance * least * (
                    0.5 * largest / np.maximum(largest.sum(axis=0), 1e-300) + 0.5 / len(groups))
                skip = np.all(largest <= budget, axis=1)
                t = 2.0 * u * radius
                # bound[c, p, j] for every order p at once.
                bound = (np.exp(-u ** 2 + t)[:, None, None] * m0[:, None, :]
                         * (t[:, None] ** (np.arange(pmax + 1) + 1) * inv_fact)[:, :, None])
                fits = np.all(bound <= budget[:, None, :], axis=2)
                order = np.where(fits.any(axis=1), fits.argmax(axis=1), -1)
                expand = ~skip & (order >= 0) & (terms[np.maximum(order, 0)] < size)
                rest = ~skip & ~expand
                exact += size[rest].sum() / n
                series += terms[order[expand]].sum() / n
                left_out += skip.mean()
            q = float(args.queries)
            print("| %.1f | %d | %d | %.3f | %.3f | %.3f | %.2g |"
                  % (r0, pmax, len(groups), exact / q, series / q, left_out / q, terms[-1] * n))


if __name__ == "__main__":
    main()
