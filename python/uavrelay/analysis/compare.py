"""Comparisons between the variants of an experiment (part of ``uavrelay.analysis``).

The ratio of episodes to convergence with a bootstrap confidence interval,
final reward, the ablation table and the fraction of the scenario oracle's
value. Import them from ``uavrelay.analysis``; definitions in docs/analysis.md.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import _core
from .._validate import check_columns, check_confidence, check_int
from ..experiments import layout
from ..experiments.archive_reader import is_archive_path
from .convergence import check_definition, convergence_runs
from .runs import ABLATIONS, REFERENCE, RUNS_DIR, list_runs, t_interval


def _variant_values(runs, variant, not_converged):
    if variant not in set(runs["variant"]):
        raise ValueError(f"variant {variant!r}: not in the experiment's finished runs "
                         f"({', '.join(sorted(set(runs['variant'])))})")
    g = runs[runs["variant"] == variant].sort_values("seed")
    if not_converged == "length":
        values = np.where(g["converged"], g["convergence_episode"], g["episodes"])
        seeds = g["seed"].to_numpy()
    else:
        values = g.loc[g["converged"], "convergence_episode"].to_numpy()
        seeds = g.loc[g["converged"], "seed"].to_numpy()
    return np.asarray(values, dtype=float), seeds, int((~g["converged"]).sum())


def _bootstrap(a, b, stat, n_boot, seed, confidence, paired):
    """Percentile interval of stat(a*, b*) over resamples of a and b.

    Paired: one index resample for both (same seeds); otherwise each is
    resampled on its own. Deterministic for a given ``seed``.
    """
    rng = np.random.default_rng(seed)
    if paired:
        idx = rng.integers(0, len(a), size=(n_boot, len(a)))
        ia, ib = idx, idx
    else:
        ia = rng.integers(0, len(a), size=(n_boot, len(a)))
        ib = rng.integers(0, len(b), size=(n_boot, len(b)))
    with np.errstate(divide="ignore", invalid="ignore"):
        values = np.array([stat(a[i], b[j]) for i, j in zip(ia, ib)])
    values = values[np.isfinite(values)]
    if len(values) == 0:
        return math.nan, math.nan
    alpha = (1 - confidence) / 2
    return float(np.quantile(values, alpha)), float(np.quantile(values, 1 - alpha))


def bootstrap_ratio(a, b, n_boot=10000, seed=0, confidence=0.95, paired=False):
    """mean(a) / mean(b) with a percentile bootstrap interval: (ratio, lower, upper)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) == 0 or len(b) == 0:
        return math.nan, math.nan, math.nan
    if paired and len(a) != len(b):
        raise ValueError(f"paired: needs as many values in a as in b, got {len(a)} and {len(b)}")
    ratio = float(a.mean() / b.mean()) if b.mean() != 0 else math.nan
    lo, hi = _bootstrap(a, b, lambda x, y: x.mean() / y.mean(), n_boot, seed, confidence, paired)
    return ratio, lo, hi


def convergence_ratio(df, numerator="td3", denominator="etd3", n_boot=10000, seed=0,
                      confidence=0.95, not_converged="length", definition="oracle_flight",
                      baselines=None, **convergence):
    """Ratio of mean episodes to convergence, numerator over denominator variant.

    The per-run episodes come from convergence_runs(df, definition,
    baselines, **convergence) (convergence.py: "oracle_flight" by default,
    or "plateau"). A run that did not converge counts at its length with
    ``not_converged="length"`` (default: the ratio is then a lower bound when
    numerator runs did not converge, an upper bound when denominator runs
    did not) or is left out with ``"drop"``. The interval is the percentile
    bootstrap over seeds (``n_boot`` resamples from numpy's default_rng(seed),
    so the same seed gives the same interval), paired when both variants
    have the same seeds. Returns a dict: ratio, lower, upper, confidence,
    n_boot, seed, paired, numerator, denominator, n_numerator,
    n_denominator, not_converged_numerator, not_converged_denominator,
    mean_numerator, mean_denominator, method, definition, and bound:
    "exact" (every run counted converged, or "drop"), "lower" (only
    numerator runs did not converge: the true ratio is at least this),
    "upper" (only denominator runs did not), "none" (both: the number says
    nothing).
    """
    confidence = check_confidence(confidence)
    n_boot = check_int("n_boot", n_boot, 100)
    check_definition(definition)
    if not_converged not in ("length", "drop"):
        raise ValueError(f"not_converged: must be 'length' or 'drop', got {not_converged!r}")
    runs = convergence_runs(df, definition, baselines, **convergence)
    a, seeds_a, nc_a = _variant_values(runs, numerator, not_converged)
    b, seeds_b, nc_b = _variant_values(runs, denominator, not_converged)
    paired = len(a) > 0 and list(seeds_a) == list(seeds_b)
    ratio, lo, hi = bootstrap_ratio(a, b, n_boot, seed, confidence, paired)
    # What the ratio is when runs did not converge (and count at their length).
    bound = ("exact" if not (nc_a or nc_b) or not_converged == "drop" else
             "lower" if not nc_b else "upper" if not nc_a else "none")
    return {"ratio": ratio, "lower": lo, "upper": hi, "confidence": confidence, "bound": bound,
            "n_boot": n_boot, "seed": seed, "paired": paired, "numerator": numerator,
            "denominator": denominator, "n_numerator": len(a), "n_denominator": len(b),
            "not_converged_numerator": nc_a, "not_converged_denominator": nc_b,
            "mean_numerator": float(a.mean()) if len(a) else math.nan,
            "mean_denominator": float(b.mean()) if len(b) else math.nan,
            "not_converged": not_converged, "definition": definition,
            "method": "percentile bootstrap over seeds", **convergence}


def oracle_convergence_ratio(df, baselines, numerator="td3", denominator="etd3", n_boot=10000,
                             seed=0, confidence=0.95, fraction=0.9, window=3):
    """convergence_ratio under the oracle-flight definition with these
    baselines (``window``: evaluations in the moving average)."""
    r = convergence_ratio(df, numerator, denominator, n_boot=n_boot, seed=seed,
                          confidence=confidence, baselines=baselines, fraction=fraction,
                          eval_window=window)
    r["window"] = window
    return r


def final_reward(df, column="return", last=10, per="run", confidence=0.95):
    """Final reward per run or per variant.

    per="run": variant, algorithm, seed, final (mean of ``column`` over the
    last ``last`` episodes, fewer if the run is shorter),
    final_min_user_power_dbm (same window), last_eval_return,
    last_eval_min_user_power_dbm and last_eval_episode (the run's last
    evaluation without exploration noise; NaN without one).
    per="variant": runs, then mean, lower, upper (t interval over seeds) of
    final and of last_eval_return.
    """
    import pandas as pd

    check_columns(df, "variant", "seed", "episode", column)
    last = check_int("last", last)
    if per not in ("run", "variant"):
        raise ValueError(f"per: must be 'run' or 'variant', got {per!r}")
    rows = []
    for (variant, seed), g in df.sort_values("episode").groupby(["variant", "seed"], sort=True):
        tail = g.tail(last)
        evals = g.dropna(subset=["eval_return"]) if "eval_return" in g else g.iloc[:0]
        rows.append({
            "variant": variant,
            "algorithm": g["algorithm"].iloc[0] if "algorithm" in g else variant,
            "seed": int(seed), "episodes": len(g), "final": float(tail[column].mean()),
            "final_min_user_power_dbm": float(tail["min_user_power_dbm"].mean())
            if "min_user_power_dbm" in g else math.nan,
            "last_eval_return": float(evals["eval_return"].iloc[-1]) if len(evals) else math.nan,
            "last_eval_min_user_power_dbm": float(evals["eval_min_user_power_dbm"].iloc[-1])
            if len(evals) and "eval_min_user_power_dbm" in evals else math.nan,
            "last_eval_episode": float(evals["episode"].iloc[-1]) if len(evals) else math.nan})
    runs = pd.DataFrame(rows)
    runs.attrs.update({"column": column, "last": last})
    if per == "run":
        return runs
    confidence = check_confidence(confidence)
    out = []
    for variant, g in runs.groupby("variant", sort=True):
        m, lo, hi = t_interval(g["final"], confidence)
        em, elo, ehi = t_interval(g["last_eval_return"], confidence)
        out.append({"variant": variant, "algorithm": g["algorithm"].iloc[0], "runs": len(g),
                    "mean": m, "lower": lo, "upper": hi, "eval_mean": em, "eval_lower": elo,
                    "eval_upper": ehi,
                    "min_user_power_dbm": float(g["final_min_user_power_dbm"].mean())})
    res = pd.DataFrame(out)
    res.attrs.update(runs.attrs)
    return res


def ablation_table(df, reference=REFERENCE, n_boot=2000, seed=0, confidence=0.95, last=10,
                   definition="oracle_flight", baselines=None, **convergence):
    """E-TD3 with one element removed (variants etd3-no_*) against full E-TD3.

    Convergence under ``definition`` (convergence_runs: "oracle_flight" by
    default, with ``baselines``; or "plateau"). One row per ablation variant
    present: element (what it removes), runs,
    converged, convergence (mean episodes to convergence, not-converged runs
    counted at their length), delta_convergence (ablation minus reference:
    positive means removing the element slows convergence, i.e. the element
    buys speed-up) with a bootstrap interval (delta_lower, delta_upper;
    paired when the seeds match), final (mean final reward),
    delta_final, and verdict. Empty when the experiment has no ablation.
    """
    import pandas as pd

    confidence = check_confidence(confidence)
    check_definition(definition)
    variants = sorted(set(df["variant"]))
    columns = ["variant", "element", "runs", "converged", "convergence", "delta_convergence",
               "delta_lower", "delta_upper", "final", "delta_final", "verdict"]
    if not any(v.startswith(f"{reference}-no_") for v in variants):
        return pd.DataFrame(columns=columns)
    runs = convergence_runs(df, definition, baselines, **convergence)
    finals = final_reward(df, last=last)
    ablations = [v for v in variants if v.startswith(f"{reference}-no_")]
    ref, ref_seeds, _ = _variant_values(runs, reference, "length")
    ref_final = float(finals.loc[finals["variant"] == reference, "final"].mean())
    rows = []
    for i, v in enumerate(ablations):
        a, seeds, nc = _variant_values(runs, v, "length")
        paired = list(seeds) == list(ref_seeds)
        delta = float(a.mean() - ref.mean())
        lo, hi = _bootstrap(a, ref, lambda x, y: x.mean() - y.mean(), n_boot, seed + i,
                            confidence, paired)
        if lo > 0:
            verdict = f"buys speed-up: {delta:.0f} more episodes without it"
        elif hi < 0:
            verdict = f"slows convergence: {-delta:.0f} fewer episodes without it"
        else:
            verdict = "no clear effect on convergence (interval includes 0)"
        final = float(finals.loc[finals["variant"] == v, "final"].mean())
        rows.append({"variant": v, "element": ABLATIONS.get(v, v[len(reference) + 4:]),
                     "runs": len(a), "converged": len(a) - nc, "convergence": float(a.mean()),
                     "delta_convergence": delta, "delta_lower": lo, "delta_upper": hi,
                     "final": final, "delta_final": final - ref_final, "verdict": verdict})
    out = pd.DataFrame(rows, columns=columns)
    out.attrs.update({"reference": reference, "reference_convergence": float(ref.mean()),
                      "reference_final": ref_final, "confidence": confidence,
                      "definition": definition})
    return out


def oracle_fraction(path, variant, seed, episodes=10):
    """The final policy of one run against the scenario oracle.

    Loads runs/<variant>/seed-<seed> with uavrelay.Agent.load and runs
    ``evaluate(episodes, oracle=True)`` (greedy, the run's evaluation seeds).
    Returns a dict: variant, seed, episodes, oracle_fraction (mean of final
    over oracle hover reward; NaN when undefined, which it is when the
    oracle's hover reward is not positive, e.g. with the printed r3),
    fraction_defined, min_power_gap_db (oracle's best weakest-user power
    minus the policy's, always defined), min_user_power_dbm,
    oracle_min_user_power_dbm, mean_return, evaluation (the DataFrame).
    """
    from ..agent import Agent

    episodes = check_int("episodes", episodes)
    if is_archive_path(path):
        raise _core.Error(f"{path}: an archive keeps no checkpoints, so there is no agent to "
                          f"evaluate; train the run again, or evaluate the run folder")
    folder = Path(path) / RUNS_DIR / str(variant) / f"seed-{int(seed)}"
    status = layout.read_status(folder) if folder.is_dir() else None
    if not status or status.get("status") != "done":
        state = "missing" if not folder.is_dir() else (status or {}).get("status", "unfinished")
        raise _core.Error(f"{folder}: not a finished run ({state})")
    ev = Agent.load(folder).evaluate(episodes=episodes, oracle=True)
    fraction = float(ev.attrs["mean_oracle_fraction"])
    return {"variant": variant, "seed": int(seed), "episodes": episodes,
            "oracle_fraction": fraction, "fraction_defined": bool(np.isfinite(fraction)),
            "oracle_flight_fraction": float(ev.attrs["oracle_flight_fraction"]),
            "oracle_flight_return": float(ev.attrs["baselines"]["oracle_flight"]["return"]),
            "hover_return": float(ev.attrs["baselines"]["hover"]["return"]),
            "random_return": float(ev.attrs["baselines"]["random"]["return"]),
            "min_power_gap_db": float(ev.attrs["mean_min_power_gap_db"]),
            "min_user_power_dbm": float(ev["min_user_power_dbm"].mean()),
            "oracle_min_user_power_dbm": float(ev["oracle_min_user_power_dbm"].mean()),
            "mean_return": float(ev.attrs["mean_return"]), "evaluation": ev}


def oracle_table(path, episodes=5, runs=None):
    """oracle_fraction() for every finished run (or the (variant, seed) pairs
    in ``runs``); one row per run, without the evaluation frames."""
    import pandas as pd

    if runs is None:
        listed = list_runs(path)
        runs = listed.loc[listed["status"] == "done", ["variant", "seed"]].itertuples(
            index=False, name=None)
    rows = []
    for variant, seed in runs:
        r = oracle_fraction(path, variant, seed, episodes)
        r.pop("evaluation")
        rows.append(r)
    return pd.DataFrame(rows)
