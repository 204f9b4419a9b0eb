"""The benchmark's per-suite measures, computed from per-scenario values.

The gap of a scenario is the oracle's weakest-user power minus the policy's at
the episode's end (dB; >= 0 up to the oracle's grid resolution). Per suite:
the share of scenarios within 3 dB of the oracle, the median and
90th-percentile gap, the share ending below hovering, the mean episode return
over the oracle flight's, and the decision times. Each share comes with its
count and a 95% Wilson score interval (Wilson 1927; it stays inside [0, 1]
and is not degenerate at 0 or n successes, unlike the normal approximation).
A mean over scenarios (the measures of moving users and of noisy positions)
comes with its 95% Student t interval over scenarios (``mean_interval``).
"""
from __future__ import annotations

import math

import numpy as np

WITHIN_DB = 3.0
Z95 = 1.959963984540054  # the standard normal's 97.5% quantile


def wilson_interval(successes, n, z=Z95):
    """The Wilson score interval (low, high) of ``successes`` out of ``n``."""
    if n < 1:
        raise ValueError(f"n: must be >= 1, got {n}")
    if not 0 <= successes <= n:
        raise ValueError(f"successes: must be in [0, {n}], got {successes}")
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def share(mask):
    """{"share", "count", "n", "ci95": [low, high]} of a boolean array."""
    mask = np.asarray(mask, dtype=bool)
    n, k = int(mask.size), int(mask.sum())
    low, high = wilson_interval(k, n)
    return {"share": k / n, "count": k, "n": n, "ci95": [low, high]}


def _finite(v):
    return float(v) if math.isfinite(v) else None


def mean_interval(values, low=None, high=None):
    """{"mean", "ci95": [low, high], "n", "interval": "student_t"} of per-scenario
    values: the 95% Student t interval of the mean over scenarios (bounds None
    with fewer than 2 values), clipped to [``low``, ``high``] when given (the
    range of the measure, e.g. [0, 1] for a share)."""
    from ..analysis.runs import t_interval

    v = np.asarray(values, dtype=float)
    mean, lo, hi = t_interval(v)
    if math.isfinite(lo):
        lo = lo if low is None else max(lo, low)
        hi = hi if high is None else min(hi, high)
    return {"mean": _finite(mean), "ci95": [_finite(lo), _finite(hi)], "n": int(v.size),
            "interval": "student_t"}


def _median(values):
    v = np.asarray(values, dtype=float)
    return float(np.median(v)) if v.size else None


def summarize(gaps_db, power_dbm, hover_power_dbm, returns, flight_returns,
              step_seconds=None, episode_seconds=None, oracle_seconds=None):
    """The summary of one policy on one suite (arrays, one value per scenario).

    ``gaps_db``: oracle minus policy weakest-user power; ``power_dbm`` and
    ``hover_power_dbm``: the policy's and hovering's final weakest-user
    power; ``returns`` and ``flight_returns``: episode returns of the policy
    and of the oracle flight; the times (seconds) are optional: per decision
    (all steps of all episodes), per episode, and the oracle's search per
    scenario.
    """
    gaps = np.asarray(gaps_db, dtype=float)
    if gaps.ndim != 1 or gaps.size < 1:
        raise ValueError(f"gaps_db: must be a non-empty 1-D array, got shape {gaps.shape}")
    for name, v in (("power_dbm", power_dbm), ("hover_power_dbm", hover_power_dbm),
                    ("returns", returns), ("flight_returns", flight_returns)):
        if np.shape(v) != gaps.shape:
            raise ValueError(f"{name}: must have one value per scenario ({gaps.size}), "
                             f"got shape {np.shape(v)}")
    flight = float(np.mean(flight_returns))
    out = {
        "scenarios": int(gaps.size),
        "within_3db": share(gaps <= WITHIN_DB),
        "median_gap_db": float(np.median(gaps)),
        "p90_gap_db": float(np.percentile(gaps, 90)),
        "worse_than_hovering": share(np.asarray(power_dbm) < np.asarray(hover_power_dbm)),
        "mean_return": float(np.mean(returns)),
        "oracle_flight_mean_return": flight,
        "return_over_oracle_flight": float(np.mean(returns)) / flight if flight > 0 else None,
    }
    if step_seconds is not None:
        step = _median(step_seconds)
        episode = _median(episode_seconds)
        oracle = _median(oracle_seconds)
        out["decision_seconds"] = {
            "median_per_step": step, "median_per_episode": episode,
            "oracle_median_per_scenario": oracle,
            "episode_over_oracle": episode / oracle if episode and oracle else None}
    return out
