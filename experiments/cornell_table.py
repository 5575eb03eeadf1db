"""The Cornell benchmark's table for docs/RESULTS.md: one column per run folder of
`smoothbeta experiment cornell` (each a feature set), one row per rule, hits of the images."""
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


if __name__ == "__main__":
    main(sys.argv[1:])
