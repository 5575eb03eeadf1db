#!/usr/bin/python3
"""The grasping experiments with a learned or adaptive prior beside the paper's fixed Be(1, 1)
(issue 15, item 5; docs/RESULTS.md, "The grasping experiments with a learned prior").

    prior_comparison.py OUT [--fixed docs/results] [--write DIR]

OUT is experiments/prior_seeds.sh's folder: OUT/table2_<mode> (experiments/table2_seeds.sh with
PRIOR=<mode>, and its near_misses.csv from experiments/near_misses.py) and OUT/transfer_<mode>
(experiments/table3_seeds.sh with PRIOR=<mode>) for the
modes learned and adaptive. The fixed prior's rows are the committed ones (--fixed:
grasp-active/runs.csv and near_misses.csv, grasp-transfer/table3_seed<S>.csv, which
experiments/reproduce.sh
checks): the same seeds draw the same views, trials of the bootstrap and outcomes, so the rows
differ by the prior alone. The rules that learn nothing do not depend on the prior: they are
checked to be the same in every mode and shown once.

Writes to --write (default: print only) table2.csv, table3.csv, priors.csv and comparison.md,
and prints comparison.md.
"""
import argparse
import csv
import math
import os
import statistics
import sys

MODES = ("fixed", "learned", "adaptive")
CRITERIA = ("ei", "variance", "random")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def spread(values):
    """mean +- sd [min-max] of a list of numbers."""
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return statistics.mean(values), sd, min(values), max(values)


def table2_rows(args):
    """Per mode, object and criterion (baselines too): the seeds' rows of runs.csv."""
    runs = {"fixed": read_csv(os.path.join(args.fixed, "grasp-active", "runs.csv"))}
    near = {"fixed": read_csv(os.path.join(args.fixed, "grasp-active", "near_misses.csv"))}
    for mode in MODES[1:]:
        runs[mode] = read_csv(os.path.join(args.out, "table2_" + mode, "runs.csv"))
        near[mode] = read_csv(os.path.join(args.out, "table2_" + mode, "near_misses.csv"))
    objects = list(dict.fromkeys(r["object"] for r in runs["learned"]))
    seeds = sorted({int(r["seed"]) for r in runs["learned"]})
    out = []
    for obj in objects:
        # The baselines' rows must not depend on the prior: the same views in every mode.
        baselines = sorted({r["criterion"] for r in runs["fixed"]
                            if r["criterion"].startswith("baseline")})
        for b in baselines:
            got = {m: [(r["seed"], r["strict_correct"], r["graspable_total"]) for r in runs[m]
                       if r["object"] == obj and r["criterion"] == b and int(r["seed"]) in seeds]
                   for m in MODES}
            if not (got["fixed"] == got["learned"] == got["adaptive"]):
                sys.exit("prior_comparison: %s's %s differs between the modes: not the same "
                         "views" % (obj, b))
        # Every mode's criteria, then the rules that learn nothing (the fixed runs' rows).
        entries = [(m, c) for m in MODES for c in CRITERIA] + [("fixed", b) for b in baselines]
        for mode, c in entries:
            rs = [r for r in runs[mode] if r["object"] == obj and r["criterion"] == c
                  and int(r["seed"]) in seeds]
            if len(rs) != len(seeds):
                sys.exit("prior_comparison: %s, %s, %s: %d of %d seeds"
                         % (obj, mode, c, len(rs), len(seeds)))
            misses = [r for r in near[mode] if r["object"] == obj and r["criterion"] == c]
            if len(misses) != 1:
                sys.exit("prior_comparison: %s, %s, %s: not in near_misses.csv" % (obj, mode, c))
            out.append((obj, "-" if c.startswith("baseline") else mode, c, rs, misses[0]))
    return out, seeds


def fmt(values, digits=1):
    """mean ± sd [min-max]; the range of counts as integers, as docs/RESULTS.md's Table 2."""
    m, sd, lo, hi = spread(values)
    f = "%%.%df" % digits
    r = "%d" if all(v == int(v) for v in values) else f
    return (f + " ± " + f + " [" + r + "-" + r + "]") % (m, sd, lo, hi)


def table2_markdown(rows, seeds, write):
    header = ["object", "prior", "criterion", "strict, graspable", "within 2 px", "within 5 px",
              "non-graspable", "true p at the best point", "successes in 504 grasps"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    csv_rows = []
    for obj, mode, c, rs, near in rows:
        strict = [int(r["strict_correct"]) for r in rs]
        total = [int(r["graspable_total"]) for r in rs]
        non = [int(r["non_graspable_correct"]) for r in rs]
        non_total = [int(r["non_graspable_total"]) for r in rs]
        p = [float(r["true_at_best_mean"]) for r in rs]
        succ = [float(r["successes"]) for r in rs]
        share = sum(strict) / sum(total)
        views = int(near["graspable"])
        if views != sum(total) or int(near["strict"]) != sum(strict):
            sys.exit("prior_comparison: %s, %s, %s: near_misses.csv is not of these runs"
                     % (obj, mode, c))
        within = ["%s (%.0f%%)" % (near[k], 100 * int(near[k]) / views)
                  for k in ("within_2px", "within_5px")]
        lines.append("| %s | %s | %s | %s / %.1f (%.0f%%) | %s | %s | %s / %.1f | %s | %s |" % (
            obj.replace("_", " "), mode, c.replace("baseline:", "baseline: "), fmt(strict),
            statistics.mean(total), 100 * share, within[0], within[1], fmt(non),
            statistics.mean(non_total), fmt(p, 2),
            "-" if any(math.isnan(s) for s in succ) else fmt(succ)))
        csv_rows.append([obj, mode, c, sum(strict), sum(total), near["within_2px"],
                         near["within_5px"], sum(non), sum(non_total), statistics.mean(p),
                         statistics.mean(succ)])
    if write:
        with open(os.path.join(write, "table2.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["object", "prior", "criterion", "strict_correct", "graspable_total",
                        "within_2px", "within_5px", "non_graspable_correct",
                        "non_graspable_total", "true_at_best_mean",
                        "successes_mean"])
            w.writerows(csv_rows)
    return ("Table 2, %d seeds (%s), mean ± sd [min-max] per seed; after the totals, the share of "
            "all the seeds' graspable views; within 2 and 5 px: of all the seeds' graspable views, "
            "those whose best point lies that close to a true grasp point "
            "(experiments/near_misses.py).\n\n") % (
        len(seeds), ", ".join(map(str, seeds))) + "\n".join(lines) + "\n"


def table3(args, write):
    """Table 3 per mode over the seeds: the objects whose test view has a true grasp point,
    the chosen points that are true grasp points, successes, and predicted against observed
    success over every object's chosen points."""
    def path(mode, seed):  # the committed fixed rows, or a run of table3_seeds.sh
        if mode == "fixed":
            return os.path.join(args.fixed, "grasp-transfer", "table3_seed%d.csv" % seed)
        return os.path.join(args.out, "transfer_" + mode, "seed%d" % seed, "table3.csv")

    tables = {}
    for mode in MODES:
        tables[mode] = {}
        seed = 1
        while os.path.exists(path(mode, seed)):
            tables[mode][seed] = read_csv(path(mode, seed))
            seed += 1
    seeds = sorted(tables["learned"])
    if sorted(tables["adaptive"]) != seeds or not set(seeds) <= set(tables["fixed"]):
        sys.exit("prior_comparison: the transfer runs do not have the same seeds")
    lines, csv_rows = table3_rows(tables, seeds, "prior")
    if write:
        with open(os.path.join(write, "table3.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["prior", "point", "chosen_points", "true_grasp_points", "successes",
                        "trials"])
            w.writerows(csv_rows)
    objects = len({r["object"] for r in tables["fixed"][1]})
    return ("Table 3, seeds %s: over the novel objects whose test view has a true grasp point "
            "(view_max_true >= 0.5), the chosen points that are true grasp points and the "
            "successes of their grasps; then the mean predicted success at the chosen points "
            "(best and robust) against the share of their grasps that succeeded, over all %d "
            "objects and over those objects only.\n\n" % (", ".join(map(str, seeds)), objects)
            + "\n".join(lines) + "\n")


def table3_rows(tables, seeds, what):
    """The Markdown lines of Table 3's summary, one row per key of `tables` ({key: {seed:
    table3.csv rows}}, in order; `what` names the key's column), and its CSV rows."""
    header = [what, "best: true grasp points", "best: successes", "robust: true grasp points",
              "robust: successes", "predicted at the chosen points (all objects)",
              "observed (all objects)", "predicted, graspable views", "observed, graspable views"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    csv_rows = []
    for mode in tables:
        rows = [r for s in seeds for r in tables[mode][s]]
        graspable = [r for r in rows if float(r["view_max_true"]) >= 0.5]
        cells = []
        for point in ("best", "robust"):
            rs = [r for r in graspable if r["point"] == point]
            hits = sum(float(r["true"]) >= 0.5 for r in rs)
            succ = sum(int(r["successes"]) for r in rs)
            trials = sum(int(r["trials"]) for r in rs)
            cells += ["%d / %d" % (hits, len(rs)), "%d / %d" % (succ, trials)]
            csv_rows.append([mode, point, len(rs), hits, succ, trials])
        for rs in (rows, graspable):
            predicted = statistics.mean(float(r["predicted"]) for r in rs)
            observed = sum(int(r["successes"]) for r in rs) / sum(int(r["trials"]) for r in rs)
            cells += ["%.0f%%" % (100 * predicted), "%.0f%%" % (100 * observed)]
        lines.append("| %s | %s |" % (mode, " | ".join(cells)))
    return lines, csv_rows


PRIOR_COLUMNS = ("alpha0", "beta0", "count_weight", "strength", "regression_features", "penalty")


def describe(mode, rs):
    """One cell of the priors table: medians and ranges of what the searches chose."""
    def span(values, f):
        return (f + " [" + f + "-" + f + "]") % (statistics.median(values), min(values),
                                                 max(values))

    if mode == "learned":
        a = [float(r["alpha0"]) for r in rs]
        b = [float(r["beta0"]) for r in rs]
        mean = [x / (x + y) for x, y in zip(a, b)]
        return "alpha0 %s, beta0 %s; prior mean %s" % (span(a, "%.3g"), span(b, "%.3g"),
                                                       span(mean, "%.2f"))
    return "strength r %s; the regression on %s features" % (
        span([float(r["strength"]) for r in rs], "%.3g"),
        span([int(r["regression_features"]) for r in rs], "%d"))


def subfolders(folder, prefix=""):
    return sorted(d for d in os.listdir(folder)
                  if d.startswith(prefix) and os.path.isdir(os.path.join(folder, d)))


def priors(args, write):
    """What the searches chose: Table 2's last learning of each criterion, Table 3's best start."""
    lines = ["| experiment | prior | what was learned (median over the runs [min-max]) |",
             "|---|---|---|"]
    csv_rows = []
    for mode in MODES[1:]:
        folder = os.path.join(args.out, "table2_" + mode)
        for obj in subfolders(folder):
            for c in CRITERIA:
                last = []
                for seed in subfolders(os.path.join(folder, obj), "seed"):
                    path = os.path.join(folder, obj, seed, "prior.csv")
                    if os.path.exists(path):
                        last.append([r for r in read_csv(path) if r["criterion"] == c][-1])
                        csv_rows.append(["table2:" + obj, mode, c, seed] +
                                        [last[-1][k] for k in PRIOR_COLUMNS])
                lines.append("| Table 2, %s, %s, its last learning | %s | %s |" % (
                    obj.replace("_", " "), c, mode, describe(mode, last)))
        folder = os.path.join(args.out, "transfer_" + mode)
        best = []
        for seed in subfolders(folder, "seed"):
            starts = read_csv(os.path.join(folder, seed, "starts.csv"))
            ps = read_csv(os.path.join(folder, seed, "prior.csv"))
            best.append(ps[min(range(len(starts)), key=lambda s: float(starts[s]["loss"]))])
            csv_rows.append(["table3", mode, "best start", seed] +
                            [best[-1][k] for k in PRIOR_COLUMNS])
        lines.append("| Table 3, the best start | %s | %s |" % (mode, describe(mode, best)))
    if write:
        with open(os.path.join(write, "priors.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["experiment", "prior", "criterion", "seed"] + list(PRIOR_COLUMNS))
            w.writerows(csv_rows)
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("--fixed", default="docs/results")
    parser.add_argument("--write", default=None)
    args = parser.parse_args()
    if args.write:
        os.makedirs(args.write, exist_ok=True)
    rows, seeds = table2_rows(args)
    text = "\n".join([table2_markdown(rows, seeds, args.write), table3(args, args.write),
                      priors(args, args.write)])
    if args.write:
        with open(os.path.join(args.write, "comparison.md"), "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
