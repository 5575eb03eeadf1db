"""The best-point rules side by side in the simulated world, from the rules.csv files that
grasp-active (Table 2) and grasp-transfer (Table 3) write beside their other results.

    /usr/bin/python3 experiments/rules_table.py table2 OUT/table2_seeds [OBJECT ...]
    /usr/bin/python3 experiments/rules_table.py table3 OUT/transfer_seeds

table2: per criterion and rule, the strict count summed over the seeds' graspable views (and
the per-seed rates' mean and standard deviation). table3: per rule, how many of the graspable
novel test views get a true grasp point, per seed and summed."""
import csv
import glob
import os
import statistics
import sys


def table2(root, objects):
    rows = {}
    for obj in objects or sorted(os.listdir(root)):
        for path in sorted(glob.glob(os.path.join(root, obj, "seed*", "rules.csv"))):
            for r in csv.DictReader(open(path)):
                key = (obj, r["criterion"], r["rule"])
                rows.setdefault(key, []).append((int(r["graspable_strict"]),
                                                 int(r["graspable_total"])))
    print("| object | criterion | rule | strict, summed over seeds | per-seed rate, mean ± sd |")
    print("|---|---|---|---|---|")
    for (obj, criterion, rule), runs in rows.items():
        hits, total = sum(h for h, _ in runs), sum(t for _, t in runs)
        rates = [h / t for h, t in runs if t]
        sd = statistics.stdev(rates) if len(rates) > 1 else 0.0
        print(f"| {obj} | {criterion} | {rule} | {hits}/{total} ({100 * hits / total:.0f} %) | "
              f"{100 * statistics.mean(rates):.0f} % ± {100 * sd:.0f} ({len(runs)} seeds) |")


def table3(root):
    per_rule = {}
    for path in sorted(glob.glob(os.path.join(root, "seed*", "rules.csv"))):
        seed = os.path.basename(os.path.dirname(path))
        views = {}
        for r in csv.DictReader(open(path)):
            views.setdefault(r["rule"], []).append(int(r["strict"]))
        for rule, strict in views.items():
            per_rule.setdefault(rule, []).append((seed, sum(strict), len(strict)))
    # The graspable views: those the table3.csv of the same seed says have a true grasp point.
    graspable = {}
    for path in sorted(glob.glob(os.path.join(root, "seed*", "table3.csv"))):
        seed = os.path.basename(os.path.dirname(path))
        graspable[seed] = len({r["object"] for r in csv.DictReader(open(path))
                               if r["view_max_true"] != "nan" and float(r["view_max_true"]) >= 0.5})
    print("| rule | " + " | ".join(s for s in sorted(graspable)) + " | summed |")
    print("|---|" + "---|" * (len(graspable) + 1))
    for rule, seeds in per_rule.items():
        cells = [f"{h}/{graspable.get(s, n)}" for s, h, n in seeds]
        hits = sum(h for _, h, _ in seeds)
        total = sum(graspable.get(s, n) for s, _, n in seeds)
        print(f"| {rule} | " + " | ".join(cells) + f" | {hits}/{total} |")


if __name__ == "__main__":
    if sys.argv[1] == "table2":
        table2(sys.argv[2], sys.argv[3:])
    else:
        table3(sys.argv[2])
