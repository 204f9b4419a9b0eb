"""A tiny experiment folder in the layout of ``uavrelay experiment``
(python/uavrelay/experiments/layout.py), built with uavrelay.train directly:
2 variants x 2 seeds of TINY training, plus a failed and an unfinished run."""
import os

import uavrelay
from uavrelay.experiments import layout

from training_config import TINY, quick_yaml

VARIANTS = ("td3", "etd3")
SEEDS = (0, 1)
EPISODES = 6


def build_experiment(out, repo_root, variants=VARIANTS, seeds=SEEDS, episodes=EPISODES,
                     extra=True):
    """Write OUT/experiment.json and OUT/runs/<variant>/seed-<k>/; returns OUT.

    With ``extra``, the experiment also plans etd3-no_per with seeds 0 and 1:
    seed 0 failed (status.json "failed"), seed 1 unfinished (no status.json).
    """
    config = uavrelay.load_config(quick_yaml(repo_root), overrides=TINY)
    names = list(variants) + (["etd3-no_per"] if extra else [])
    os.makedirs(out, exist_ok=True)
    doc = layout.new_experiment(config.to_yaml(), episodes, names, list(seeds),
                                uavrelay.__version__)
    layout.write_json_atomic(os.path.join(out, layout.EXPERIMENT_FILE), doc)
    for name in variants:
        algorithm, overrides = layout.VARIANTS[name]
        for seed in seeds:
            folder = layout.run_dir(out, name, seed)
            history = uavrelay.train(config, algo=algorithm, seed=seed, episodes=episodes,
                                     out=folder, progress=False, overrides=overrides or None)
            layout.write_json_atomic(os.path.join(folder, layout.STATUS_FILE), {
                "status": "done", "variant": name, "algorithm": algorithm, "seed": seed,
                "episodes": len(history), "wall_time_s": float(history["wall_time_s"].iloc[-1]),
                "error": None})
    if extra:
        failed = layout.run_dir(out, "etd3-no_per", 0)
        os.makedirs(failed)
        layout.write_json_atomic(os.path.join(failed, layout.STATUS_FILE), {
            "status": "failed", "variant": "etd3-no_per", "algorithm": "etd3", "seed": 0,
            "episodes": 0, "wall_time_s": 0.1, "error": "TrainingError: critic loss is inf"})
        os.makedirs(layout.run_dir(out, "etd3-no_per", 1))
    return out


_SHARED = {}


def shared_experiment(tmp_path_factory, repo_root):
    """build_experiment() once per test session (test_analysis and test_report share it)."""
    if "path" not in _SHARED:
        out = tmp_path_factory.mktemp("experiment") / "tiny"
        _SHARED["path"] = build_experiment(str(out), repo_root)
    return _SHARED["path"]
