"""The simulated world's ceiling study as one Markdown table (experiments/grasp_ceiling.sh):
per rule, the strict hits over the graspable held-out views of each object (OUT/<object>/seed*/
ceiling.csv) and of Table 3's novel objects (OUT/table3/seed*/ceiling.csv), summed over the
seeds, with the rate. With --table2 RUNS (table2_seeds.sh's runs.csv), the rows of Table 2's own
protocol follow: each criterion's strict count under the paper's rule on the same objects and
seeds (so the same views), learned from its own trials on those views.
Usage: ceiling_table.py OUT [--table2 RUNS]"""
import csv
import os
import sys


def main(out, table2=None):
    columns = []  # (label, [ceiling.csv paths])
    for name in sorted(os.listdir(out)):
        folder = os.path.join(out, name)
        if not os.path.isdir(folder):
            continue
        runs = [os.path.join(folder, s, "ceiling.csv") for s in sorted(os.listdir(folder))
                if s.startswith("seed") and os.path.exists(os.path.join(folder, s, "ceiling.csv"))]
        if runs:
            label = "Table 3's novel objects" if name == "table3" else name
            columns.append((label, runs))
    # Table 3's column last, the objects in alphabetical order before it.
    columns.sort(key=lambda c: (c[0].startswith("Table 3"), c[0]))
    rules, cells = [], {}
    for label, runs in columns:
        for path in runs:
            for r in csv.DictReader(open(path)):
                if r["rule"] not in rules:
                    rules.append(r["rule"])
                hits, total = cells.get((r["rule"], label), (0.0, 0))
                cells[(r["rule"], label)] = (hits + float(r["strict"]), total + int(r["graspable"]))
    seeds = {label: len(runs) for label, runs in columns}
    print("| rule | " + " | ".join("%s (%d seed%s)" % (l, seeds[l], "" if seeds[l] == 1 else "s")
                                   for l, _ in columns) + " |")
    print("|---|" + "---|" * len(columns))
    for rule in rules:
        row = []
        for label, _ in columns:
            if (rule, label) not in cells:
                row.append("-")
                continue
            hits, total = cells[(rule, label)]
            shown = ("%d" % hits) if hits == int(hits) else ("%.1f" % hits)
            row.append("%s/%d (%.0f %%)" % (shown, total, 100.0 * hits / total) if total else "-")
        print("| %s | %s |" % (rule, " | ".join(row)))
    if table2 is None:
        return
    runs = list(csv.DictReader(open(table2)))
    seeds_of = {label: {os.path.basename(os.path.dirname(p))[len("seed"):] for p in paths}
                for label, paths in columns}
    for criterion in dict.fromkeys(r["criterion"] for r in runs
                                   if not r["criterion"].startswith("baseline")):
        row = []
        for label, _ in columns:
            mine = [r for r in runs if r["object"] == label and r["criterion"] == criterion
                    and r["seed"] in seeds_of[label]]
            if len(mine) != len(seeds_of[label]):  # Table 3's column, or seeds Table 2 lacks
                row.append("-")
                continue
            hits = sum(int(r["strict_correct"]) for r in mine)
            total = sum(int(r["graspable_total"]) for r in mine)
            row.append("%d/%d (%.0f %%)" % (hits, total, 100.0 * hits / total) if total else "-")
        print("| Table 2's protocol: %s, paper's rule | %s |" % (criterion, " | ".join(row)))


if __name__ == "__main__":
    if len(sys.argv) == 2:
        main(sys.argv[1])
    elif len(sys.argv) == 4 and sys.argv[2] == "--table2":
        main(sys.argv[1], sys.argv[3])
    else:
        sys.exit(__doc__)
