"""The printed table of a benchmark document: one block per suite, a row per policy,
then the tables of the suite's setting (benchmark/table_settings.py)."""
from __future__ import annotations

from .table_settings import setting_lines

ROWS = (("policy", "policy"), ("baseline", "baseline run"), ("tracking", "tracking"),
        ("noisy_oracle_flight", "noisy-input oracle flight"), ("oracle_flight", "oracle flight"),
        ("hover", "hovering"))


def _share(s):
    low, high = s["ci95"]
    return f"{100 * s['share']:.0f}% [{100 * low:.0f}-{100 * high:.0f}] ({s['count']}/{s['n']})"


def _ratio(v):
    return "n/a" if v is None else f"{v:.2f}"


def _times(s):
    t = s.get("decision_seconds")
    if not t:
        return "-"
    return (f"{1e3 * t['median_per_step']:.2f} ms/step, {1e3 * t['median_per_episode']:.1f} "
            f"ms/episode vs oracle {1e3 * t['oracle_median_per_scenario']:.1f} ms")


def format_table(doc):
    """The table as text (Markdown), every share with its 95% Wilson interval."""
    lines = []
    for suite in doc["suites"]:
        n = len(suite["scenarios"])
        lines.append(f"suite {suite['name']} ({n} scenarios)")
        lines.append("| policy | within 3 dB [95% CI] | median gap dB | p90 gap dB "
                     "| worse than hovering [95% CI] | return / oracle flight | decision time |")
        lines.append("|---|---|---|---|---|---|---|")
        for key, label in ROWS:
            s = suite["summary"].get(key)
            if s is None:
                continue
            worse = "-" if key == "hover" else _share(s["worse_than_hovering"])
            lines.append(f"| {label} | {_share(s['within_3db'])} | {s['median_gap_db']:.1f} | "
                         f"{s['p90_gap_db']:.1f} | {worse} | "
                         f"{_ratio(s['return_over_oracle_flight'])} | {_times(s)} |")
        lines.append("")
        lines += setting_lines(suite, ROWS)
    return "\n".join(lines).rstrip() + "\n"
