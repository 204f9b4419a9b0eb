"""The figures of ``uavrelay report`` (matplotlib, Agg backend), one function each.

Fig. 4 analogue (learning curves with confidence bands), Fig. 3 analogue
(cumulative explained variance against the fraction of features), Fig. 5
analogue (reconstruction MAE against the number of components) and the
coverage map with the relay's learned path. Each writes one PNG.
"""
from __future__ import annotations

import numpy as np

from ..plotting import plot_coverage, pyplot

# The paper's Fig. 3 marks: (fraction of features, cumulative explained variance).
PAPER_VARIANCE_MARKS = ((0.07, 0.96), (0.11, 0.98), (0.22, 0.995))
PAPER_MAE_DB = 3.0
ORDER = ("td3", "td3_pca", "etd3", "etd3-no_stack", "etd3-no_per", "etd3-no_huber",
         "etd3-no_decay")


def variant_order(names):
    names = list(dict.fromkeys(names))
    return sorted(names, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))


BASELINE_STYLES = {"random": ("random policy", "0.55", ":"),
                   "hover": ("hover at the start", "0.3", "--"),
                   "oracle_flight": ("oracle flight", "black", "-.")}


def plot_learning_curves(curves, path, convergence=None, title=None, variants=None,
                         baselines=None, convergence_label="mean episode of convergence"):
    """Mean return per episode and its band per variant (learning_curves output).

    ``convergence``: optional {variant: mean episodes to convergence}, drawn
    as dotted vertical lines in the variant's colour, named in the legend by
    ``convergence_label`` (the definition used). ``baselines``: optional
    {"random" | "hover" | "oracle_flight": mean return}, drawn as labelled
    horizontal lines.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    try:
        names = variant_order(variants or curves["variant"].unique())
        for i, name in enumerate(names):
            c = curves[curves["variant"] == name]
            if c.empty:
                continue
            color = f"C{i}"
            ax.plot(c["episode"], c["mean"], color=color, label=f"{name} (n={c['n'].max()})")
            band = c.dropna(subset=["lower", "upper"])
            if len(band):
                ax.fill_between(band["episode"], band["lower"], band["upper"], color=color,
                                alpha=0.2, linewidth=0)
            if convergence and np.isfinite(convergence.get(name, np.nan)):
                ax.axvline(convergence[name], color=color, linestyle=":", linewidth=1)
        if convergence and any(np.isfinite(v) for v in convergence.values()):
            ax.plot([], [], color="0.3", linestyle=":", linewidth=1,
                    label=f"dotted: {convergence_label}")
        for key, value in (baselines or {}).items():
            if not np.isfinite(value):
                continue
            label, color, style = BASELINE_STYLES.get(key, (key, "0.5", ":"))
            ax.axhline(value, color=color, linestyle=style, linewidth=1.2,
                       label=f"{label} ({value:.1f})")
        attrs = curves.attrs
        ax.set_xlabel("episode")
        ax.set_ylabel(f"{attrs.get('column', 'return')} (moving average of "
                      f"{attrs.get('smooth', 1)})")
        ax.set_title(title or f"Learning curves: mean and {100 * attrs.get('confidence', 0.95):g}% "
                              f"t-interval over seeds (Fig. 4 analogue)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)


def plot_pca_variance(curve, path, title=None):
    """Cumulative explained variance against the fraction of features (Fig. 3)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    try:
        f, v = np.asarray(curve["fraction"]), np.asarray(curve["cumulative_variance"])
        ax.plot(100 * f, 100 * v, "o-", markersize=3, label="ours (rows mode)")
        for i, (pf, pv) in enumerate(PAPER_VARIANCE_MARKS):
            ax.plot(100 * pf, 100 * pv, "r*", markersize=11,
                    label="paper (Fig. 3)" if i == 0 else None)
            ax.annotate(f"{100 * pv:g}% at {100 * pf:g}%", (100 * pf, 100 * pv),
                        textcoords="offset points", xytext=(6, -12), fontsize=8, color="red")
            idx = int(np.searchsorted(v, pv - 1e-12))
            if idx < len(v):
                ax.plot(100 * f[idx], 100 * v[idx], "kx", markersize=8,
                        label="ours at the paper's targets" if i == 0 else None)
        ax.set_xlabel("features kept (%)")
        ax.set_ylabel("cumulative explained variance (%)")
        ax.set_ylim(max(0.0, 100 * v.min() - 5), 100.5)
        ax.set_title(title or "PCA explained variance (Fig. 3 analogue)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)


def plot_reconstruction_mae(components, mae_mean, mae_std, path, chosen=None, n_features=None,
                            title=None):
    """Held-out reconstruction MAE (dB) against the number of components (Fig. 5)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    try:
        k = np.asarray(components)
        m, s = np.asarray(mae_mean), np.asarray(mae_std)
        ax.plot(k, m, "o-", markersize=3, label="ours, held-out maps (mean)")
        ax.fill_between(k, np.maximum(m - s, 0), m + s, alpha=0.2, linewidth=0, label="+- 1 sd")
        ax.axhline(PAPER_MAE_DB, color="red", linestyle="--", label="paper (Fig. 5): ~3 dB")
        if chosen is not None:
            ax.axvline(chosen, color="black", linestyle=":",
                       label=f"the experiment's compressor: {chosen} components")
        if n_features:
            ax.axvline(0.22 * n_features, color="gray", linestyle="-.", linewidth=1,
                       label="22% of the features")
        ax.set_xlabel("components kept")
        ax.set_ylabel("reconstruction MAE (dB)")
        ax.set_title(title or "Reconstruction error of the compressed map (Fig. 5 analogue)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)


def plot_learned_path(terrain, map_dbm, path_xyz, bs_xyz, users_xyz, out, oracle_xyz=None,
                      title=None):
    """Coverage map over terrain with BS, users, the relay's path (start o, end ^)
    and, when given, the oracle's position (*)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 6.0))
    try:
        p = np.asarray(path_xyz, dtype=float)  # (steps + 1, uavs, 3)
        image = plot_coverage(ax, terrain, map_dbm, uav_xyz=p[-1], bs_xy=np.asarray(bs_xyz)[:2],
                              users_xy=np.asarray(users_xyz)[:, :2], title=title)
        for u in range(p.shape[1]):
            ax.plot(p[:, u, 0] / 1000, p[:, u, 1] / 1000, "-", color="red", linewidth=1.2,
                    zorder=4)
            ax.plot(p[0, u, 0] / 1000, p[0, u, 1] / 1000, "o", color="red", markersize=6,
                    markerfacecolor="none", zorder=5)
        if oracle_xyz is not None and np.isfinite(np.asarray(oracle_xyz, dtype=float)).all():
            o = np.atleast_2d(np.asarray(oracle_xyz, dtype=float))
            ax.scatter(o[:, 0] / 1000, o[:, 1] / 1000, marker="*", s=160, c="gold",
                       edgecolors="black", label="oracle", zorder=6)
        ax.legend(loc="upper right", fontsize=8)
        fig.colorbar(image, ax=ax).set_label("received power (dBm)")
        fig.tight_layout()
        fig.savefig(out, dpi=110)
    finally:
        plt.close(fig)
