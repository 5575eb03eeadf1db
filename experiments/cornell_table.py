"""The Cornell benchmark's tables for docs/RESULTS.md: one column per run folder of
`smoothbeta experiment cornell` (each a feature set), one row per rule, hits of the images;
with --active DIR, the active protocol's table of that run instead."""
import csv
import os
import sys


def main(folders):
    runs = []
    for folder in folders:
        rows = {r["rule"]: r for r in csv.DictReader(open(os.path.join(folder, "summary.csv")))}
        runs.append((os.path.basename(os.path.normpath(folder)), rows))
    rules = list(runs[0][1])
    print("| rule | " + " | ".join(f"{name}: hits (rate ± s.e.)" for name, _ in runs) + " |")
    print("|---|" + "---|" * len(runs))
    for rule in rules:
        cells = []
        for _, rows in runs:
            r = rows.get(rule)
            cells.append("-" if r is None else
                         f"{float(r['hits']):.1f} of {r['images']} "
                         f"({100 * float(r['rate']):.0f} % ± {100 * float(r['standard_error']):.0f})")
        print(f"| {rule} | " + " | ".join(cells) + " |")


def active(folder):
    by = {}
    for r in csv.DictReader(open(os.path.join(folder, "active_summary.csv"))):
        by.setdefault(r["criterion"], {})[r["set"]] = r
    print("| criterion | best point on the training images | on the test images | "
          "successes during learning |")
    print("|---|---|---|---|")

    def cell(r):
        return (f"{float(r['hits']):.0f} of {r['images']} ({100 * float(r['rate']):.0f} % "
                f"± {100 * float(r['standard_error']):.0f})")
    for criterion, sets in by.items():
        print(f"| {criterion} | {cell(sets['train'])} | {cell(sets['test'])} | "
              f"{100 * float(sets['train']['successes_during_learning']):.1f} % |")


if __name__ == "__main__":
    if sys.argv[1] == "--active":
        active(sys.argv[2])
    else:
        main(sys.argv[1:])
