#!/usr/bin/python3
"""Table 3 under several configurations side by side (docs/RESULTS.md, "The adaptive prior far
from every trial" and "The leave-one-out loss at 1 % successes").

Each argument is LABEL=FOLDER (split at its last "="): FOLDER holds seed<S>/table3.csv (experiments/table3_seeds.sh
writes it), or is "committed", the paper configuration's rows of docs/results/grasp-transfer/
(table3_seed<S>.csv). Every folder must have the same seeds. Prints prior_comparison.py's
Table 3 summary, one row per label.

    /usr/bin/python3 experiments/table3_compare.py "fixed, least squares=committed" \
        "pseudo-likelihood=out/loss_study/pseudo_likelihood" ...
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from prior_comparison import read_csv, table3_rows  # noqa: E402

COMMITTED = os.path.join("docs", "results", "grasp-transfer")


def seeds_of(folder):
    def path(seed):
        if folder == "committed":
            return os.path.join(COMMITTED, "table3_seed%d.csv" % seed)
        return os.path.join(folder, "seed%d" % seed, "table3.csv")

    tables, seed = {}, 1
    while os.path.exists(path(seed)):
        tables[seed] = read_csv(path(seed))
        seed += 1
    return tables


def main(arguments):
    tables = {}
    for argument in arguments:
        label, sep, folder = argument.rpartition("=")
        if not sep:
            sys.exit("table3_compare: %r is not LABEL=FOLDER" % argument)
        tables[label] = seeds_of(folder)
        if not tables[label]:
            sys.exit("table3_compare: %s holds no seed1/table3.csv" % folder)
    seeds = sorted(next(iter(tables.values())))
    if any(sorted(t) != seeds for t in tables.values()):
        sys.exit("table3_compare: the folders do not have the same seeds")
    lines, _ = table3_rows(tables, seeds, "configuration")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
