"""Shared by the plotting scripts of `smoothbeta experiment`: CSV reading without pandas
(Debian's numpy and matplotlib only) and the figure conventions."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def out_dir():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        sys.exit("usage: %s <experiment output folder>" % sys.argv[0])
    return sys.argv[1]


def read(folder, name):
    """The CSV file as a dict of columns: numpy arrays of floats, or lists of text."""
    with open(os.path.join(folder, name), newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {}
    for j, key in enumerate(header):
        cells = [r[j] for r in body]
        try:
            columns[key] = np.array([float(c) for c in cells])
        except ValueError:
            columns[key] = cells
    return columns


def where(columns, key, value):
    """The rows of `columns` whose column `key` equals `value`."""
    keep = np.array([c == value for c in columns[key]])
    return {k: (np.asarray(v)[keep] if isinstance(v, np.ndarray) else [c for c, m in zip(v, keep) if m])
            for k, v in columns.items()}


def save(fig, folder, name):
    fig.tight_layout()
    fig.savefig(os.path.join(folder, name), dpi=110)
    plt.close(fig)


COLOURS = {"random": "tab:gray", "variance": "tab:blue", "entropy": "tab:green",
           "ei": "tab:orange", "ei-extreme": "tab:red", "thompson": "tab:purple"}
