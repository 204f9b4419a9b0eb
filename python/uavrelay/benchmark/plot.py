"""The CDF of the gaps (oracle minus policy weakest-user power, dB), one panel per
suite: the policy, the baseline run if any, hovering, the oracle flight and
the setting's baselines (tracking, the noisy-input oracle's flight). For
moving users the CDF is of the per-step gaps (every scored step of every
scenario against the per-step oracle)."""
from __future__ import annotations

import numpy as np

# Drawn in this order, the policy last (on top), with its line width.
LINES = (("hover", "hovering", "C7", ":", 1.2), ("oracle_flight", "oracle flight", "C2", "--", 1.2),
         ("noisy_oracle_flight", "noisy-input oracle flight", "C4", "-.", 1.2),
         ("tracking", "tracking", "C3", "--", 1.2),
         ("baseline", "baseline run", "C1", "-", 1.2), ("policy", "policy", "C0", "-", 2.0))


def step_cdf(ax, gaps, **style):
    """The empirical CDF of ``gaps`` (dB) as a step line on ``ax``."""
    x = np.sort(np.asarray(gaps, dtype=float))
    y = np.arange(1, x.size + 1) / x.size
    ax.step(np.concatenate([[min(0.0, x[0])], x]), np.concatenate([[0.0], y]), where="post",
            **style)


def style_panel(ax, title, xlabel="gap to the oracle (dB)", ylabel="share of scenarios"):
    """The 3 dB line, title, axes and grid of one suite's panel."""
    ax.axvline(3.0, color="k", linewidth=0.6, alpha=0.5, label="3 dB")
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)


def _gaps(suite, key, moving):
    """The gaps of one policy row: final per scenario, or per scored step when moving."""
    rows = [s[key] for s in suite["scenarios"] if key in s]
    if moving:
        return [g for r in rows for g in r["mobility"]["step_gaps_db"]]
    return [r["gap_db"] for r in rows]


def cdf_plot(doc, path):
    """Write the CDF figure of a benchmark document to ``path`` (PNG); returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = doc["suites"]
    fig, axes = plt.subplots(1, len(suites), figsize=(4.5 * len(suites), 3.6), squeeze=False)
    for ax, suite in zip(axes[0], suites):
        moving = "mobility" in suite.get("setting", "static").split("+")
        for key, label, colour, style, width in LINES:
            gaps = _gaps(suite, key, moving)
            if not gaps:
                continue
            step_cdf(ax, gaps, color=colour, linestyle=style, linewidth=width, label=label)
        title = f"{suite['name']} ({len(suite['scenarios'])} scenarios)"
        if moving:
            style_panel(ax, title, "gap to the per-step oracle (dB)", "share of scored steps")
        else:
            style_panel(ax, title)
    # A legend on the first panel, and on any other that draws a line it lacks.
    shown = set()
    for i, ax in enumerate(axes[0]):
        labels = set(ax.get_legend_handles_labels()[1])
        if i == 0 or labels - shown:
            ax.legend(loc="lower right", fontsize=8)
        shown |= labels
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
