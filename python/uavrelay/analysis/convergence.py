"""Episodes to convergence under one named definition (part of ``uavrelay.analysis``).

    ua.episodes_to_convergence(df)                        # the oracle-flight definition
    ua.episodes_to_convergence(df, per="variant")         # mean, median, converged count
    ua.episodes_to_convergence(df, definition="plateau")  # the plateau definition

``"oracle_flight"`` (the default, and the one the report and docs use): a
run converges at the first evaluation after which the moving average of
``eval_window`` greedy evaluations stays at or above ``fraction`` x its
scenario's oracle-flight return (baselines.oracle_convergence).
``"plateau"``: the first episode after which the training return's moving
average stays within a band around its final plateau (runs.plateau_convergence).
Both are in docs/analysis.md, "Convergence".
"""
from __future__ import annotations

import numpy as np

from .._validate import check_confidence
from .baselines import oracle_convergence, run_baselines
from .runs import plateau_convergence, t_interval

DEFINITIONS = ("oracle_flight", "plateau")
# Where the definitions are stated (the report links it beside every number).
DEFINITION_DOC = "docs/analysis.md#convergence"


def check_definition(definition):
    if definition not in DEFINITIONS:
        raise ValueError(f"definition: must be one of {', '.join(DEFINITIONS)}, "
                         f"got {definition!r}")
    return definition


def resolve_baselines(df, baselines):
    """The baselines the oracle-flight definition needs: ``baselines`` when
    given, else run_baselines of the experiment ``df`` was loaded from."""
    if baselines is not None:
        return baselines
    path = df.attrs.get("path")
    if not path:
        raise ValueError("baselines: the oracle-flight definition needs the runs' baselines "
                         "(ua.run_baselines(path)), and this DataFrame names no experiment "
                         "(df.attrs['path']); pass baselines=, or definition='plateau'")
    return run_baselines(path)


def convergence_runs(df, definition="oracle_flight", baselines=None, fraction=0.9,
                     eval_window=3, **plateau):
    """One row per run under ``definition``: variant, algorithm, seed,
    episodes, converged, convergence_episode, and the definition's own
    columns. ``plateau``: column, window, tolerance, plateau_fraction,
    relative_to of the plateau definition."""
    check_definition(definition)
    if definition == "plateau":
        return plateau_convergence(df, **plateau)
    if plateau:
        raise ValueError(f"{', '.join(sorted(plateau))}: options of definition='plateau', "
                         f"not of 'oracle_flight'")
    runs = oracle_convergence(df, resolve_baselines(df, baselines), fraction=fraction,
                              window=eval_window)
    runs.attrs.update({"definition": "oracle_flight", "fraction": fraction,
                       "eval_window": eval_window})
    return runs


def episodes_to_convergence(df, definition="oracle_flight", baselines=None, per="run",
                            confidence=0.95, fraction=0.9, eval_window=3, **plateau):
    """Episodes to convergence per run or per variant, under one definition.

    definition  "oracle_flight" (default; needs ``baselines``, run_baselines of
                the experiment, computed from df.attrs["path"] when not
                given; ``fraction``, ``eval_window``) or "plateau" (options
                column, window, tolerance, plateau_fraction, relative_to).
    per="run": one row per run (convergence_runs). per="variant": one row per
    variant: runs, converged (count), mean, median, std, lower, upper (t
    interval of the mean) of the converged runs' episodes, and mean_censored
    (not-converged runs counted at their length: a lower bound of the mean).
    ``attrs["definition"]`` names the definition.
    """
    import pandas as pd

    if per not in ("run", "variant"):
        raise ValueError(f"per: must be 'run' or 'variant', got {per!r}")
    confidence = check_confidence(confidence)
    runs = convergence_runs(df, definition, baselines, fraction, eval_window, **plateau)
    if per == "run":
        return runs
    out = []
    for variant, g in runs.groupby("variant", sort=True):
        conv = g.loc[g["converged"], "convergence_episode"].to_numpy()
        mean, lo, hi = t_interval(conv, confidence)
        censored = np.where(g["converged"], g["convergence_episode"], g["episodes"])
        out.append({"variant": variant, "algorithm": g["algorithm"].iloc[0], "runs": len(g),
                    "converged": int(g["converged"].sum()), "mean": mean,
                    "median": float(np.median(conv)) if len(conv) else float("nan"),
                    "std": float(np.std(conv, ddof=1)) if len(conv) > 1 else float("nan"),
                    "lower": lo, "upper": hi, "mean_censored": float(np.mean(censored))})
    res = pd.DataFrame(out, columns=["variant", "algorithm", "runs", "converged", "mean",
                                     "median", "std", "lower", "upper", "mean_censored"])
    res.attrs.update(runs.attrs)
    return res
