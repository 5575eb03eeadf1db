"""Panels of the Cornell benchmark: for the first test images, the photograph with its positive
(green) and negative (red) rectangles, the model's mean map, and the points of three rules."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rectangles(path):
    if not os.path.exists(path):
        return []
    rows = [line.split() for line in open(path) if line.strip()]
    out = []
    for i in range(0, len(rows) - 3, 4):
        corners = np.array([[float(v) for v in r[:2]] for r in rows[i:i + 4]])
        if not np.isnan(corners).any():
            out.append(corners)
    return out


def main(folder):
    settings = next(csv.DictReader(open(os.path.join(folder, "settings.csv"))))
    data, stride = settings["data"], int(settings["stride"])
    points = {}
    for row in csv.DictReader(open(os.path.join(folder, "hits.csv"))):
        points.setdefault(row["image"], {})[row["rule"]] = (int(row["col"]), int(row["row"]),
                                                            float(row["hit"]))
    images = sorted(points)[:8]
    rules = [("mean", "v", "red"), ("robust+object", "*", "magenta"),
             ("baseline:centroid", "o", "cyan")]
    fig, axes = plt.subplots(len(images), 2, figsize=(9, 3.2 * len(images)), squeeze=False)
    for (left, right), image in zip(axes, images):
        photo = plt.imread(os.path.join(data, f"pcd{int(image):04d}r.png"))
        mean = np.load(os.path.join(folder, "maps", f"pcd{image}_mean.npy"))
        left.imshow(photo)
        for kind, colour in (("cpos", "lime"), ("cneg", "red")):
            for r in rectangles(os.path.join(data, f"pcd{int(image):04d}{kind}.txt")):
                left.fill(r[:, 0], r[:, 1], fill=False, ec=colour, lw=0.8)
        extent = (0, mean.shape[1] * stride, mean.shape[0] * stride, 0)
        shown = right.imshow(mean, cmap="jet", extent=extent, vmin=0, vmax=1)
        for axis in (left, right):
            for rule, marker, colour in rules:
                if rule in points[image]:
                    x, y, hit = points[image][rule]
                    axis.plot(x, y, marker, ms=9, mfc=colour if hit else "none", mec=colour,
                              label=f"{rule} ({'hit' if hit else 'miss'})")
            axis.set_axis_off()
        left.set_title(f"pcd{int(image):04d}", fontsize=9)
        right.legend(fontsize=6, loc="lower right")
        fig.colorbar(shown, ax=right, fraction=0.03)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "panels.png"), dpi=70)


if __name__ == "__main__":
    main(sys.argv[1])
