"""Fig. 7 of the paper (Sec. 6.2) from the CSV files of `smoothbeta experiment controller`:
fig7.png in the same folder. Left: successes when acting with the learned model (Eq. 14) on
fresh objects; right: prediction error of the success probability; both against epochs."""
from common import COLOURS, out_dir, plt, read, save, where


def main():
    folder = out_dir()
    data = read(folder, "fig7.csv")
    settings = read(folder, "settings.csv")
    value = dict(zip(settings["name"], settings["value"]))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    panels = ((axes[0], "successes", "successes on %d fresh objects (Eq. 14)" % int(value["test_objects"])),
              (axes[1], "mse", "mean squared error of the predicted probability"))
    for ax, key, label in panels:
        for name in dict.fromkeys(data["criterion"]):
            d = where(data, "criterion", name)
            colour = COLOURS.get(name, None)
            ax.plot(d["epoch"], d[key], marker="o", markersize=3, label=name, color=colour)
            ax.fill_between(d["epoch"], d[key] - d[key + "_sd"], d[key] + d[key + "_sd"],
                            color=colour, alpha=0.12)
        ax.set_xlabel("epoch (%d trials each, after %d initial)" % (int(value["epoch"]), int(value["initial"])))
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
        ax.set_title("mean and one standard deviation over %d runs" % int(value["runs"]), fontsize=9)
    save(fig, folder, "fig7.png")


if __name__ == "__main__":
    main()
