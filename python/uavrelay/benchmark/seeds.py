"""Benchmark results over several training seeds: a policy's measures per
run, then their mean and 95% t-interval over runs.

    docs = [uavrelay.benchmark(run, ["layouts", "terrain"]) for run in runs]
    print(uavrelay.benchmark.format_seed_table(uavrelay.benchmark.across_runs(docs)))

A run's share within 3 dB is one value per training seed; the interval is
over seeds (Student t, uavrelay.analysis.t_interval), so it says how much
the result depends on the training seed, which the per-scenario Wilson
interval of one run does not. The measures of a suite's setting (moving
users, several relays, noisy positions; SETTING_MEASURES) are summarised
the same way when every run's results hold them, in a second table.
"""
from __future__ import annotations

import numpy as np

MEASURES = (("within_3db", "within 3 dB", True), ("median_gap_db", "median gap dB", False),
            ("p90_gap_db", "p90 gap dB", False),
            ("worse_than_hovering", "worse than hovering", True),
            ("return_over_oracle_flight", "return / oracle flight", False))


# (path in the policy's summary, label, is a share): the setting's headline measures.
SETTING_MEASURES = (
    (("mobility", "within_3db", "mean"), "moving: steps within 3 dB", True),
    (("mobility", "mean_gap_db", "mean"), "moving: mean gap dB", False),
    (("mobility", "below_threshold_share", "mean"), "moving: share below threshold", True),
    (("mobility", "below_threshold_seconds", "mean"), "moving: time below threshold s", False),
    (("noise", "mean_gap_db", "mean"), "noise: mean gap dB", False),
    (("noise", "gap_minus_noisy_oracle_db", "mean"), "noise: gap minus noisy-input oracle's dB",
     False),
    (("separation", "final_too_close"), "relays: final pairs too close", False),
    (("separation", "blocked_steps"), "relays: held steps", False))


def _path_value(summary, path):
    v = summary
    for k in path:
        if not isinstance(v, dict) or k not in v:
            return None
        v = v[k]
    return None if v is None else float(v)


def _setting_measures(policies):
    """{label: measure} of the setting measures every run's policy summary holds."""
    from ..analysis.runs import t_interval

    out = {}
    for path, label, is_share in SETTING_MEASURES:
        values = [_path_value(p, path) for p in policies]
        if any(v is None for v in values):
            continue
        mean, low, high = t_interval(values)
        out[".".join(path[:2])] = {"label": label, "is_share": is_share,
                                   "values": [_json(v) for v in values], "mean": _json(mean),
                                   "ci95": [_json(low), _json(high)]}
    return out


def _value(summary, key, is_share):
    v = summary.get(key)
    if v is None:
        return np.nan
    return float(v["share"]) if is_share else float(v)


def _json(v):
    """A float as a JSON value: None when not finite."""
    return float(v) if np.isfinite(v) else None


def across_runs(docs):
    """Per suite, per measure of the policy: the values of each run and their
    mean with a 95% t-interval over runs (None where not defined: one run,
    or no value). ``docs``: benchmark documents of
    runs on the same suites (ValueError when the suites differ)."""
    from ..analysis.runs import t_interval

    if not docs:
        raise ValueError("docs: give at least one benchmark document")
    names = [s["name"] for s in docs[0]["suites"]]
    for d in docs[1:]:
        if [s["name"] for s in d["suites"]] != names:
            raise ValueError(f"docs: every run must fly the same suites, got {names} and "
                             f"{[s['name'] for s in d['suites']]}")
    out = {"runs": [d["agent"] for d in docs], "suites": []}
    for i, name in enumerate(names):
        measures = {}
        for key, _, is_share in MEASURES:
            values = [_value(d["suites"][i]["summary"]["policy"], key, is_share) for d in docs]
            mean, low, high = t_interval(values)
            measures[key] = {"values": [_json(v) for v in values], "mean": _json(mean),
                             "ci95": [_json(low), _json(high)]}
        entry = {"name": name, "scenarios": len(docs[0]["suites"][i]["scenarios"]),
                 "measures": measures}
        extra = _setting_measures([d["suites"][i]["summary"]["policy"] for d in docs])
        if extra:
            entry["setting_measures"] = extra
        out["suites"].append(entry)
    return out


def _cell(m, is_share):
    scale = 100.0 if is_share else 1.0
    unit = "%" if is_share else ""
    low, high = m["ci95"]
    if m["mean"] is None:
        return "n/a"
    if low is None:
        return f"{scale * m['mean']:.1f}{unit}"
    return f"{scale * m['mean']:.1f}{unit} [{scale * low:.1f}, {scale * high:.1f}]"


def format_seed_table(summary):
    """Markdown: a row per suite, each measure's mean [95% t-interval] over runs."""
    n = len(summary["runs"])
    head = " | ".join(label for _, label, _ in MEASURES)
    lines = [f"over {n} training run(s): mean [95% t-interval over runs]",
             f"| suite | scenarios | {head} |",
             "|---|---|" + "---|" * len(MEASURES)]
    for s in summary["suites"]:
        cells = " | ".join(_cell(s["measures"][k], sh) for k, _, sh in MEASURES)
        lines.append(f"| {s['name']} | {s['scenarios']} | {cells} |")
    extra = [(s["name"], m) for s in summary["suites"]
             for m in s.get("setting_measures", {}).values()]
    if extra:
        lines += ["", "the settings' measures over runs: mean [95% t-interval over runs]",
                  "| suite | measure | over runs |", "|---|---|---|"]
        lines += [f"| {name} | {m['label']} | {_cell(m, m['is_share'])} |" for name, m in extra]
    return "\n".join(lines) + "\n"
