"""Fig. 10 of the paper (Sec. 6.3.2) from the files of `smoothbeta experiment grasp-single`:
fig10.png. Left: the first view, the batch reference map and each criterion's map after the
active grasps (run 0). Right: successful grasps accumulated during learning, mean and one
standard deviation over the runs."""
import json
import os

import matplotlib.image as mpimg
import numpy as np

from common import COLOURS, out_dir, plt, read, save, where


def main():
    folder = out_dir()
    settings = read(folder, "settings.csv")
    value = dict(zip(settings["name"], settings["value"]))
    with open(os.path.join(value["views"], "views.json")) as f:
        first = json.load(f)["views"][0]
    acc = read(folder, "accumulated_mean.csv")
    criteria = list(dict.fromkeys(acc["criterion"]))
    fig, axes = plt.subplots(1, 3 + len(criteria), figsize=(3.3 * (3 + len(criteria)), 3.2),
                             gridspec_kw={"width_ratios": [1] * (2 + len(criteria)) + [1.4]})
    axes[0].imshow(mpimg.imread(os.path.join(value["views"], first["image"])))
    axes[0].set_title("view 0")
    panels = [("reference", "batch reference (%d trials)" % int(value["reference_trials"]))]
    panels += [(c, "%s after %d grasps" % (c, int(value["trials"]))) for c in criteria]
    for ax, (name, title) in zip(axes[1:], panels):
        ax.imshow(np.load(os.path.join(folder, "maps", name + ".npy")), cmap="gray", vmin=0, vmax=1)
        ax.set_title(title, fontsize=9)
    for ax in axes[:-1]:
        ax.set_xticks([])
        ax.set_yticks([])
    ax = axes[-1]
    for name in criteria:
        d = where(acc, "criterion", name)
        colour = COLOURS.get(name, None)
        ax.plot(d["trial"], d["successes"], marker="o", markersize=3, label=name, color=colour)
        ax.fill_between(d["trial"], d["successes"] - d["successes_sd"], d["successes"] + d["successes_sd"],
                        color=colour, alpha=0.15)
    ax.set_xlabel("grasps")
    ax.set_ylabel("successful grasps so far")
    ax.set_title("mean over %d runs" % int(value["runs"]), fontsize=9)
    ax.legend(fontsize=8)
    save(fig, folder, "fig10.png")


if __name__ == "__main__":
    main()
