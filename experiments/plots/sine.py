"""Figures 1, 2, 5 and 6 of the paper (Sec. 6.1) from the CSV files of `smoothbeta experiment
sine`: fig1.png, fig2.png, fig5.png, fig6.png in the same folder."""
import numpy as np

from common import COLOURS, out_dir, plt, read, save, where


def density_image(ax, d, title):
    xs, ps = np.unique(d["x"]), np.unique(d["p"])
    image = d["density"].reshape(len(xs), len(ps)).T
    # Densities of well-known points are very peaked: a log scale keeps the rest visible.
    ax.imshow(np.log1p(image), origin="lower", aspect="auto", cmap="viridis",
              extent=[xs[0], xs[-1], 0, 1])
    ax.set_title(title)
    ax.set_xlabel("x")
    ax.set_ylabel("p")


def main():
    folder = out_dir()
    settings = read(folder, "settings.csv")
    value = dict(zip(settings["name"], settings["value"]))
    c = float(value["c"])
    x = np.linspace(-1, 1, 400)
    truth = (1 + np.sin(c * x)) / 2

    # Fig. 1: posterior from random observations.
    post, obs = read(folder, "fig1_posterior.csv"), read(folder, "fig1_observations.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    ax = axes[0]
    ax.fill_between(post["x"], post["lower"], post["upper"], color="tab:blue", alpha=0.2,
                    label="95% credible interval")
    ax.plot(post["x"], post["mean"], color="tab:blue", label="posterior mean")
    ax.plot(x, truth, "k--", label="true p(x)")
    ax.plot(obs["x"], obs["outcome"], "k|", markersize=12, label="observations")
    ax.set_xlabel("x")
    ax.set_ylabel("p")
    ax.set_title("%d random observations" % len(obs["x"]))
    ax.legend(fontsize=8, loc="lower left")
    density_image(axes[1], read(folder, "fig1_density.csv"), "posterior density of p at each x")
    axes[1].plot(x, truth, "w--", linewidth=1)
    save(fig, folder, "fig1.png")

    # Fig. 2: each criterion over (alpha, beta).
    crit = read(folder, "fig2_criteria.csv")
    names = [k for k in crit if k not in ("alpha", "beta")]
    a, b = np.unique(crit["alpha"]), np.unique(crit["beta"])
    fig, axes = plt.subplots(1, len(names), figsize=(3.8 * len(names), 3.2))
    for ax, name in zip(axes, names):
        image = crit[name].reshape(len(a), len(b)).T
        # The positive criteria span decades: their logarithm shows the whole grid.
        positive = np.all(image > 0)
        shown = np.log10(image) if positive else image
        im = ax.imshow(shown, origin="lower", cmap="gray", extent=[a[0], a[-1], b[0], b[-1]])
        fig.colorbar(im, ax=ax, shrink=0.8)
        ax.set_title(("log10 " if positive else "") + name)
        ax.set_xlabel("alpha")
        ax.set_ylabel("beta")
    save(fig, folder, "fig2.png")

    # Fig. 5: posterior density after the figure's number of queries, one panel per criterion.
    dens, queries = read(folder, "fig5_density.csv"), read(folder, "fig5_queries.csv")
    panels = list(dict.fromkeys(dens["criterion"]))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.4))
    for ax, name in zip(np.atleast_1d(axes), panels):
        q = where(queries, "criterion", name)
        density_image(ax, where(dens, "criterion", name), "%s, %d queries" % (name, len(q["x"])))
        ax.plot(x, truth, "w--", linewidth=1)
        ax.plot(q["x"], np.full(len(q["x"]), 0.02), "r|", markersize=8)
    save(fig, folder, "fig5.png")

    # Fig. 6: error of the mean and of the mode against the number of queries.
    err = read(folder, "fig6_error.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, key, label in ((axes[0], "sse_mean", "mean"), (axes[1], "sse_mode", "mode")):
        for name in dict.fromkeys(err["criterion"]):
            e = where(err, "criterion", name)
            colour = COLOURS.get(name, None)
            ax.plot(e["queries"], e[key], label=name, color=colour)
            ax.fill_between(e["queries"], e[key] - e[key + "_sd"], e[key] + e[key + "_sd"],
                            color=colour, alpha=0.12)
        ax.set_xlabel("queries")
        ax.set_ylabel("sum of squared errors of the %s" % label)
        ax.legend(fontsize=8)
        ax.set_title("%s over %d runs (mean and one standard deviation)" % (label, int(value["runs"])),
                     fontsize=9)
    save(fig, folder, "fig6.png")


if __name__ == "__main__":
    main()
