"""How well predicted success probabilities match what happened (issue 15, item 4).

Scores of probabilities p against binary outcomes, each outcome an observation of weight w
(a trial with S successes and U failures is S observations of 1 and U of 0):

- Brier score: the weighted mean of (y - p)^2;
- log loss: the weighted mean of -(y log p + (1 - y) log(1 - p)), p clipped to [1e-15, 1 - 1e-15]
  (scikit-learn's log_loss, as Debian ships it, clips at 2.2e-16 instead: the two differ only
  where a prediction is within 1e-15 of 0 or 1);
- expected calibration error (ECE): predictions in ``bins`` equal-width bins of [0, 1]; the
  weighted mean over bins of |observed rate - mean prediction|, each bin weighted by its share of
  the observations.

A reliability diagram draws, per bin, the observed rate against the mean prediction: a
calibrated model lies on the diagonal.

From the command line, for a model file and labelled data (a CSV with the model's feature
columns and ``successes``, ``failures`` columns, as ``smoothbeta fit`` reads it)::

    /usr/bin/python3 -m smoothbeta.calibration --model M.sbm --data D.csv --out DIR

prints the three scores and writes ``DIR/reliability.png`` and ``DIR/reliability.csv``.
"""

import argparse
import csv
import os
import sys

import numpy as np

__all__ = ["scores", "reliability", "reliability_diagram", "main"]

_EPS = 1e-15


def _arrays(y, p, weight):
    y = np.asarray(y, dtype=np.float64).ravel()
    p = np.asarray(p, dtype=np.float64).ravel()
    w = np.ones_like(y) if weight is None else np.asarray(weight, dtype=np.float64).ravel()
    if not (y.shape == p.shape == w.shape):
        raise ValueError(f"y, p and weight need one value each per observation; got "
                         f"{y.size}, {p.size} and {w.size}")
    if y.size == 0:
        raise ValueError("no observations")
    if not np.all((y == 0) | (y == 1)):
        raise ValueError("y must hold 0 or 1 only")
    if not np.all(np.isfinite(p) & (p >= 0) & (p <= 1)):
        raise ValueError("p must hold probabilities in [0, 1]")
    if not np.all(np.isfinite(w) & (w >= 0)) or w.sum() <= 0:
        raise ValueError("weights must be finite, >= 0 and not all 0")
    return y, p, w


def reliability(y, p, weight=None, bins=10):
    """Per bin of equal width in [0, 1]: (mean prediction, observed rate, weight); bins with
    no observation are left out. Returns three arrays."""
    y, p, w = _arrays(y, p, weight)
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins must be an integer >= 1; got {bins!r}")
    index = np.minimum((p * bins).astype(int), int(bins) - 1)  # p = 1 falls in the last bin
    mean, rate, total = [], [], []
    for b in range(int(bins)):
        mask = index == b
        wb = w[mask].sum()
        if wb <= 0:
            continue
        mean.append(np.dot(w[mask], p[mask]) / wb)
        rate.append(np.dot(w[mask], y[mask]) / wb)
        total.append(wb)
    return np.array(mean), np.array(rate), np.array(total)


def scores(y, p, weight=None, bins=10):
    """{"brier", "log_loss", "ece"} of probabilities p against outcomes y (0 or 1)."""
    y, p, w = _arrays(y, p, weight)
    q = np.clip(p, _EPS, 1 - _EPS)
    total = w.sum()
    brier = float(np.dot(w, (y - p) ** 2) / total)
    log_loss = float(-np.dot(w, y * np.log(q) + (1 - y) * np.log(1 - q)) / total)
    mean, rate, weight_b = reliability(y, p, w, bins)
    ece = float(np.dot(weight_b, np.abs(rate - mean)) / total)
    return {"brier": brier, "log_loss": log_loss, "ece": ece}


def reliability_diagram(curves, path, title="", bins=10):
    """Draws the reliability curves {name: (y, p) or (y, p, weight)} into a PNG at `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.6, 4.6), dpi=110)
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="calibrated")
    for name, data in curves.items():  # (y, p) or (y, p, weight)
        mean, rate, _ = reliability(*data, bins=bins)
        ece = scores(*data, bins=bins)["ece"]
        ax.plot(mean, rate, marker="o", ms=3, lw=1.2, label=f"{name} (ECE {ece:.3f})")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("predicted probability (bin mean)")
    ax.set_ylabel("observed rate")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _read_trials(path, names, successes, failures):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file")
    header = rows[0]
    missing = [n for n in list(names) + [successes, failures] if n not in header]
    if missing:
        raise ValueError(f"{path}: no column named {', '.join(repr(m) for m in missing)}")
    cols = [header.index(n) for n in names]
    s_col, f_col = header.index(successes), header.index(failures)
    x, s, u = [], [], []
    for line, row in enumerate(rows[1:], start=2):
        try:
            x.append([float(row[c]) for c in cols])
            s.append(float(row[s_col]))
            u.append(float(row[f_col]))
        except (ValueError, IndexError):
            raise ValueError(f"{path}, line {line}: not a row of numbers") from None
    x, s, u = np.array(x).reshape(-1, len(cols)), np.array(s), np.array(u)
    if not (np.all(np.isfinite(x)) and np.all(s >= 0) and np.all(u >= 0)):
        raise ValueError(f"{path}: features must be finite and counts >= 0")
    return x, s, u


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m smoothbeta.calibration",
        description="Brier score, log loss, expected calibration error and a reliability "
                    "diagram of a model file's posterior means on labelled trials.")
    parser.add_argument("--model", required=True, help="model file (.sbm) of a beta model")
    parser.add_argument("--data", required=True,
                        help="CSV with the model's feature columns and the count columns")
    parser.add_argument("--out", required=True, help="folder for reliability.png and .csv")
    parser.add_argument("--successes", default="successes")
    parser.add_argument("--failures", default="failures")
    parser.add_argument("--bins", type=int, default=10)
    args = parser.parse_args(argv)
    from . import load_model

    try:
        loaded = load_model(args.model)
        if loaded.kind != "beta":
            raise ValueError(f"{args.model}: a {loaded.kind} model; calibration scores a beta model")
        model = loaded.model
        x, s, u = _read_trials(args.data, model.feature_names, args.successes, args.failures)
        z = loaded.metadata.standardization
        if not z.empty():  # scaled as the model's trials were
            sd = np.where(np.asarray(z.sd) > 0, z.sd, 1.0)
            x = (x - np.asarray(z.mean)) / sd
        p = model.posterior(x).mean()
        y = np.concatenate([np.ones_like(p), np.zeros_like(p)])
        pp = np.concatenate([p, p])
        w = np.concatenate([s, u])
        result = scores(y, pp, w, args.bins)
        os.makedirs(args.out, exist_ok=True)
        mean, rate, weight = reliability(y, pp, w, args.bins)
        with open(os.path.join(args.out, "reliability.csv"), "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(["mean_prediction", "observed_rate", "observations"])
            for row in zip(mean, rate, weight):
                out.writerow([repr(float(v)) for v in row])
        reliability_diagram({os.path.basename(args.model): (y, pp, w)},
                            os.path.join(args.out, "reliability.png"),
                            title=os.path.basename(args.data), bins=args.bins)
    except (ValueError, OSError) as e:
        print(f"smoothbeta.calibration: error: {e}", file=sys.stderr)
        return 2
    print(f"observations {w.sum():g} in {p.size} trials")
    for key in ("brier", "log_loss", "ece"):
        print(f"{key} {result[key]:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
