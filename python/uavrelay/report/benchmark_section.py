"""The report's benchmark section: every finished run flown on the shipped
suites that hold for its setting (docs/generalisation.md), one CDF of the
gaps per suite with a line per variant beside hovering and the oracle
flight, and each variant's measures over its seeds.

A suite holds for a run when the run shares its answer keys (geometry, radio
model, episode, movement, counts; benchmark/scenarios.py); the tuning suite
``validation`` is never reported. Runs trained on one scenario score here on
scenarios they never saw, which is what such a policy serves.
"""
from __future__ import annotations

from ..benchmark import across_runs, benchmark, read_suite, shipped_suites
from ..benchmark.plot import step_cdf, style_panel
from ..benchmark.scenarios import check_run_matches

TUNING_SUITES = ("validation",)
# The variants' lines; hovering and the oracle flight are C7 and C2.
VARIANT_COLOURS = ("C0", "C1", "C3", "C4", "C5", "C6", "C8", "C9")


def matching_suites(config, suites=None):
    """The suites (loaded) whose answers hold for ``config``: of ``suites``
    (names or paths), or of the shipped ones but the tuning suite."""
    out = []
    names = [n for n in shipped_suites() if n not in TUNING_SUITES] if suites is None else suites
    for name in names:
        suite = read_suite(name)
        try:
            check_run_matches(suite, config)
        except ValueError:
            continue
        out.append(suite)
    return out


def benchmark_runs(agents, config, suites=None):
    """{"suites": [names], "variants": {variant: {"docs": [...], "summary": ...}}},
    or None when no shipped suite holds for the runs' setting.

    ``agents``: (variant, seed, run folder) of the finished runs with a
    checkpoint; ``config``: the experiment's resolved configuration;
    ``suites``: as matching_suites."""
    suites = matching_suites(config, suites)
    if not suites or not agents:
        return None
    variants = {}
    for variant, _seed, folder in agents:
        variants.setdefault(variant, {"docs": []})["docs"].append(benchmark(folder, suites))
    for v in variants.values():
        v["summary"] = across_runs(v["docs"])
    return {"suites": [s["name"] for s in suites], "variants": variants}


def plot_cdf(bench, path):
    """One panel per suite: each variant's gaps over all its runs' scenarios,
    with hovering and the oracle flight."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = bench["suites"]
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 3.6), squeeze=False)
    first = next(iter(bench["variants"].values()))["docs"][0]
    for i, (ax, name) in enumerate(zip(axes[0], names)):
        lines = [("hovering", first["suites"][i], "hover", "C7", ":"),
                 ("oracle flight", first["suites"][i], "oracle_flight", "C2", "--")]
        for k, (variant, v) in enumerate(bench["variants"].items()):
            lines.append((f"{variant} ({len(v['docs'])} runs)",
                          [d["suites"][i] for d in v["docs"]], "policy",
                          VARIANT_COLOURS[k % len(VARIANT_COLOURS)], "-"))
        for label, blocks, key, colour, style in lines:
            blocks = blocks if isinstance(blocks, list) else [blocks]
            gaps = [s[key]["gap_db"] for b in blocks for s in b["scenarios"]]
            step_cdf(ax, gaps, color=colour, linestyle=style, label=label)
        style_panel(ax, f"{name} ({len(first['suites'][i]['scenarios'])} scenarios)")
    axes[0][0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(bench, skipped):
    """The section's lines."""
    lines = ["## Benchmark on scenarios never trained on", ""]
    if bench is None:
        return lines + [f"Not run: {skipped}.", ""]
    lines += ["Each run's greedy policy flown on the shipped suites "
              f"{', '.join(f'`{n}`' for n in bench['suites'])} (docs/generalisation.md): the "
              "share of scenarios within 3 dB of the oracle's weakest-user power at the "
              "episode's end, the median gap, and the share worse than hovering; mean and 95% "
              "t-interval over the variant's runs.", "",
              "![benchmark CDF](benchmark_cdf.png)", "",
              "| variant | suite | runs | within 3 dB | median gap dB | worse than hovering |",
              "|---|---|---|---|---|---|"]
    for variant, v in bench["variants"].items():
        for s in v["summary"]["suites"]:
            m = s["measures"]
            lines.append(f"| {variant} | {s['name']} | {len(v['docs'])} | "
                         f"{_cell(m['within_3db'], 100, '%')} | "
                         f"{_cell(m['median_gap_db'], 1, '')} | "
                         f"{_cell(m['worse_than_hovering'], 100, '%')} |")
    return lines + [""]


def _cell(m, scale, unit):
    if m["mean"] is None:
        return "n/a"
    low, high = m["ci95"]
    if low is None:
        return f"{scale * m['mean']:.1f}{unit}"
    return f"{scale * m['mean']:.1f}{unit} [{scale * low:.1f}, {scale * high:.1f}]"
