"""The printed tables of a setting's measures (moving users, several relays, noisy
positions), below a suite's main table: a row per policy, each mean over
scenarios with its 95% t-interval over scenarios."""
from __future__ import annotations


def mean_cell(m, scale=1.0, unit="", digits=1):
    """``mean [low, high]`` of a metrics.mean_interval block."""
    if m["mean"] is None:
        return "n/a"
    low, high = m["ci95"]
    text = f"{scale * m['mean']:.{digits}f}{unit}"
    if low is None:
        return text
    return f"{text} [{scale * low:.{digits}f}, {scale * high:.{digits}f}]"


def _mobility(summary, rows):
    lines = ["moving users, scored steps against the per-step oracle (mean over scenarios "
             "[95% t-interval]):",
             "| policy | steps within 3 dB | mean gap dB | time below threshold s "
             "| share below threshold |", "|---|---|---|---|---|"]
    for key, label in rows:
        m = summary.get(key, {}).get("mobility")
        if m is not None:
            lines.append(f"| {label} | {mean_cell(m['within_3db'], 100, '%')} | "
                         f"{mean_cell(m['mean_gap_db'])} | "
                         f"{mean_cell(m['below_threshold_seconds'], digits=0)} | "
                         f"{mean_cell(m['below_threshold_share'], 100, '%')} |")
    return lines


def _noise(summary, rows):
    first = next(summary[k]["noise"] for k, _ in rows if "noise" in summary.get(k, {}))
    lines = [f"noisy user positions ({first['user_noise_m']:g} m per axis), gaps to the true "
             "oracle (mean over scenarios [95% t-interval]); noisy-input oracle: "
             f"{mean_cell(first['noisy_oracle_mean_gap_db'])} dB",
             "| policy | mean gap dB | gap minus the noisy-input oracle's dB |", "|---|---|---|"]
    for key, label in rows:
        m = summary.get(key, {}).get("noise")
        if m is not None:
            lines.append(f"| {label} | {mean_cell(m['mean_gap_db'])} | "
                         f"{mean_cell(m['gap_minus_noisy_oracle_db'])} |")
    return lines


def _relays(summary, rows, reference):
    lines = [f"relays (reference oracle: {reference}), separation:",
             "| policy | held steps | episodes with holds | final pairs too close "
             "| smallest final separation m |", "|---|---|---|---|---|"]
    for key, label in rows:
        m = summary.get(key, {}).get("separation")
        if m is not None:
            lines.append(f"| {label} | {m['blocked_steps']} | {m['episodes_with_blocked_steps']}"
                         f" | {m['final_too_close']} | {m['min_final_separation_m']:.0f} |")
    sweep = summary.get("sweep_vs_joint")
    if sweep is not None:
        w05, w3 = sweep["within_0_5db"], sweep["within_3db"]
        lines.append(f"sweep vs joint oracle: within 0.5 dB {w05['count']}/{w05['n']}, within "
                     f"3 dB {w3['count']}/{w3['n']}, gap median {sweep['median_gap_db']:.2f} / "
                     f"p90 {sweep['p90_gap_db']:.2f} / max {sweep['max_gap_db']:.2f} dB; "
                     f"median time joint {1e3 * sweep['joint_median_seconds']:.1f} ms, sweep "
                     f"{1e3 * sweep['sweep_median_seconds']:.1f} ms")
    return lines


def setting_lines(suite_result, rows):
    """The lines of a suite result's setting tables (none for a static suite)."""
    parts = suite_result.get("setting", "static").split("+")
    summary, lines = suite_result["summary"], []
    if "mobility" in parts:
        lines += _mobility(summary, rows) + [""]
    if "relays" in parts:
        lines += _relays(summary, rows, suite_result.get("reference", "sweep")) + [""]
    if "noise" in parts:
        lines += _noise(summary, rows) + [""]
    return lines
