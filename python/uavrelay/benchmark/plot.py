"""The CDF of the gaps (oracle minus policy weakest-user power, dB), one panel per
suite: the policy, the baseline run if any, hovering and the oracle flight."""
from __future__ import annotations

import numpy as np

# Drawn in this order, the policy last (on top), with its line width.
LINES = (("hover", "hovering", "C7", ":", 1.2), ("oracle_flight", "oracle flight", "C2", "--", 1.2),
         ("baseline", "baseline run", "C1", "-", 1.2), ("policy", "policy", "C0", "-", 2.0))


def step_cdf(ax, gaps, **style):
    """The empirical CDF of ``gaps`` (dB) as a step line on ``ax``."""
    x = np.sort(np.asarray(gaps, dtype=float))
    y = np.arange(1, x.size + 1) / x.size
    ax.step(np.concatenate([[min(0.0, x[0])], x]), np.concatenate([[0.0], y]), where="post",
            **style)


def style_panel(ax, title):
    """The 3 dB line, title, axes and grid of one suite's panel."""
    ax.axvline(3.0, color="k", linewidth=0.6, alpha=0.5, label="3 dB")
    ax.set_title(title)
    ax.set_xlabel("gap to the oracle (dB)")
    ax.set_ylabel("share of scenarios")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)


def cdf_plot(doc, path):
    """Write the CDF figure of a benchmark document to ``path`` (PNG); returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    suites = doc["suites"]
    fig, axes = plt.subplots(1, len(suites), figsize=(4.5 * len(suites), 3.6), squeeze=False)
    for ax, suite in zip(axes[0], suites):
        for key, label, colour, style, width in LINES:
            gaps = [s[key]["gap_db"] for s in suite["scenarios"] if key in s]
            if not gaps:
                continue
            step_cdf(ax, gaps, color=colour, linestyle=style, linewidth=width, label=label)
        style_panel(ax, f"{suite['name']} ({len(suite['scenarios'])} scenarios)")
    axes[0][0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
