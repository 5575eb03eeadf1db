"""Figs. 9, 11 and 12 of the paper (Sec. 6.3.2) from the files of `smoothbeta experiment
grasp-transfer`: fig9.png, the first view of each training object; fig12.png, one row per novel
object (the left column is Fig. 11's objects): its image, and the predicted success
probability with the point of largest mean (triangle) and the point best under the robot's
positioning error (asterisk), each labelled with predicted and observed success."""
import json
import os

import matplotlib.image as mpimg
import numpy as np

from common import out_dir, plt, read, save, where


def main():
    folder = out_dir()
    settings = read(folder, "settings.csv")
    value = dict(zip(settings["name"], settings["value"]))
    stride = int(value["stride"])
    table = read(folder, "table3.csv")
    objects = list(dict.fromkeys(table["object"]))
    test_dirs = value["test"].split(";")
    fig, axes = plt.subplots(len(objects), 2, figsize=(7.5, 3.0 * len(objects)), squeeze=False)
    for row, (name, views_dir) in enumerate(zip(objects, test_dirs)):
        with open(os.path.join(views_dir, "views.json")) as f:
            first = json.load(f)["views"][0]
        axes[row][0].imshow(mpimg.imread(os.path.join(views_dir, first["image"])))
        axes[row][0].set_title(name)
        grid = np.load(os.path.join(folder, "maps", name + ".npy"))
        extent = [-0.5 * stride, (grid.shape[1] - 0.5) * stride, (grid.shape[0] - 0.5) * stride, -0.5 * stride]
        axes[row][1].imshow(grid, cmap="gray", vmin=0, vmax=1, extent=extent)
        t = where(table, "object", name)
        labels = []
        for point, marker, colour in (("best", "^", "tab:orange"), ("robust", "*", "tab:cyan")):
            r = where(t, "point", point)
            axes[row][1].plot(r["col"][0], r["row"][0], marker, color=colour, markersize=12,
                              markeredgecolor="k")
            labels.append("%s: predicted %.0f%%, observed %d/%d" % (
                point, 100 * r["predicted"][0], int(r["successes"][0]), int(r["trials"][0])))
        axes[row][1].set_title("\n".join(labels), fontsize=8)
        for ax in axes[row]:
            ax.set_xticks([])
            ax.set_yticks([])
    save(fig, folder, "fig12.png")
    training_objects(folder, value["training"].split(";"))


def training_objects(folder, train_dirs):
    """Fig. 9: the first view of every training object."""
    fig, axes = plt.subplots(1, len(train_dirs), figsize=(2.6 * len(train_dirs), 2.3), squeeze=False)
    for ax, views_dir in zip(axes[0], train_dirs):
        with open(os.path.join(views_dir, "views.json")) as f:
            views = json.load(f)
        ax.imshow(mpimg.imread(os.path.join(views_dir, views["views"][0]["image"])))
        ax.set_title(views.get("object", os.path.basename(views_dir)), fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    save(fig, folder, "fig9.png")


if __name__ == "__main__":
    main()
