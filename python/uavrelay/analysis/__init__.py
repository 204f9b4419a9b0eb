"""``uavrelay.analysis``: learning curves, convergence and final reward of an experiment.

    import uavrelay.analysis as ua
    df = ua.load_experiment("results/quick")          # long: one row per (run, episode)
    curves = ua.learning_curves(df, smooth=10)         # mean and 95% t-band per variant
    conv = ua.episodes_to_convergence(df)              # one row per run (oracle flight)
    ua.episodes_to_convergence(df, per="variant")      # mean, median, converged count
    ua.episodes_to_convergence(df, definition="plateau")  # the named alternative
    ua.convergence_ratio(df, "td3", "etd3")           # ratio of means, bootstrap CI
    ua.final_reward(df), ua.ablation_table(df)
    ua.oracle_fraction("results/quick", "etd3", seed=0, episodes=5)

An experiment folder (``uavrelay experiment``, docs/experiments.md) holds
``experiment.json`` and one Trainer run folder per (variant, seed) under
``runs/<variant>/seed-<k>/`` with a ``status.json``; every function that
takes a path takes an archive of one too (``docs/results/NAME.csv.gz``,
``sources.py``; uavrelay.experiments.archive). The definitions used
here (convergence, confidence intervals, the bootstrap) are in
docs/analysis.md; every function applies them identically to every variant.
"""
from .runs import (  # noqa: F401  (reading runs, learning curves, convergence)
    ABLATIONS,
    EXPERIMENT_FILE,
    REFERENCE,
    RUN_KEYS,
    RUNS_DIR,
    STATUS_FILE,
    ExperimentWarning,
    convergence_episode,
    learning_curves,
    list_runs,
    load_experiment,
    moving_average,
    plateau_convergence,
    read_experiment,
    t_interval,
)
from .convergence import (  # noqa: F401  (one named definition of convergence)
    DEFINITION_DOC,
    DEFINITIONS,
    convergence_runs,
    episodes_to_convergence,
)
from .compare import (  # noqa: F401  (ratio, final reward, ablations, oracle)
    ablation_table,
    bootstrap_ratio,
    convergence_ratio,
    final_reward,
    oracle_convergence_ratio,
    oracle_fraction,
    oracle_table,
)
from .baselines import (  # noqa: F401  (baselines, convergence to the oracle flight)
    BASELINES_FILE,
    oracle_convergence,
    oracle_convergence_episode,
    run_baselines,
)

__all__ = [
    "ABLATIONS", "BASELINES_FILE", "DEFINITIONS", "DEFINITION_DOC", "EXPERIMENT_FILE",
    "REFERENCE", "RUN_KEYS", "RUNS_DIR", "STATUS_FILE", "ExperimentWarning", "ablation_table",
    "bootstrap_ratio", "convergence_episode", "convergence_runs", "convergence_ratio",
    "episodes_to_convergence", "final_reward", "learning_curves", "list_runs", "load_experiment",
    "moving_average", "oracle_convergence", "oracle_convergence_episode",
    "oracle_convergence_ratio", "oracle_fraction", "oracle_table", "plateau_convergence",
    "read_experiment", "run_baselines", "t_interval",
]
