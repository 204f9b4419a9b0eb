"""``write_report``: report.md and the PNG figures for an experiment folder or archive.

Reads the finished runs (uavrelay.analysis), draws the Fig. 4 analogue
(learning curves), the Fig. 3 and Fig. 5 analogues (PCA on coverage maps of
the experiment's terrain and configuration), one coverage map per variant
with the learned path of its first seed, and writes report.md with the
convergence, final-reward, oracle and ablation tables and our numbers next
to the paper's. Definitions: docs/analysis.md.
"""
from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

import numpy as np

from .. import _core
from .. import analysis as ua
from ..analysis.sources import open_source
from ..experiments.archive_reader import SUFFIX, split_path
from ..experiments.layout import write_file_atomic
from ..machine import describe
from . import figures as figs
from .text import render_markdown

PAPER_EPISODES = {"etd3": 120, "td3_pca": 300, "td3": 450}
VARIANCE_TARGETS = (0.96, 0.98, 0.995)


def _compressor_kwargs(config):
    n, fraction, variance = (config.get(f"env.pca.{k}") for k in
                             ("n_components", "fraction", "variance"))
    if n:
        return {"n_components": int(n), "variance": None}
    if fraction:
        return {"fraction": float(fraction), "variance": None}
    return {"variance": 0.995 if variance is None else float(variance)}


def pca_study(config, maps=300, seed=0):
    """The Fig. 3 / Fig. 5 numbers on coverage maps of ``config``'s scenario.

    ``maps`` coverage maps from random relay positions (x, y uniform over
    the area, heights uniform in the UAV bounds; the experiment's terrain,
    radio and powers); two thirds fit, one third held out. Returns a dict:
    curve (pca_variance_curve of the fitted maps, rows or maps as
    env.pca.mode), fraction_at (feature fraction reaching each of 96%, 98%,
    99.5%), components and mae_mean / mae_std (held-out MAE per component
    count), chosen (the configured compressor's count) and mae_chosen,
    mae_22 (at 22% of the features, rows mode), grid, mode, maps.
    """
    from ..env import UavRelayEnv

    env = UavRelayEnv(config, overrides={"env.observation.mode": "raw"})
    terrain, radio = env.terrain, env.radio
    lo, hi = config.get("env.uavs.min_height_m"), config.get("env.uavs.max_height_m")
    power, rx = config.get("env.uavs.power_dbm"), config.get("env.users.height_m")
    rng = np.random.default_rng(seed)
    size = terrain.size_m
    stack = np.stack([_core.coverage_map(terrain, radio, (rng.uniform(0, size),
                                                          rng.uniform(0, size),
                                                          rng.uniform(lo, hi)),
                                         tx_power_dbm=power, rx_height_m=rx)
                      for _ in range(maps)])
    n_fit = max(2, 2 * maps // 3)
    train, test = stack[:n_fit], stack[n_fit:]
    mode = config.get("env.pca.mode")
    grid = terrain.cells
    curve = _core.pca_variance_curve(train, mode=mode)
    cum = np.asarray(curve["cumulative_variance"])
    fraction_at = {}
    for t in VARIANCE_TARGETS:
        i = int(np.searchsorted(cum, t - 1e-12))
        fraction_at[t] = float(curve["fraction"][i]) if i < len(cum) else math.nan
    n_features = grid if mode == "rows" else grid * grid
    top = grid if mode == "rows" else min(n_fit - 1, n_features)
    ks = np.unique(np.linspace(1, top, min(top, 32)).round().astype(int))

    def mae(**kwargs):
        c = _core.MapCompressor(grid, mode=mode, fit_batch_maps=len(train), **kwargs)
        c.fit_batch(train)
        e = _core.reconstruction_mae_db(c, test)
        return float(e.mean()), float(e.std()), c

    rows = [mae(n_components=int(k), variance=None) for k in ks]
    m_chosen, _, chosen = mae(**_compressor_kwargs(config))
    mae_22 = mae(fraction=0.22, variance=None)[0] if mode == "rows" else math.nan
    return {"curve": curve, "fraction_at": fraction_at, "components": ks,
            "mae_mean": np.array([r[0] for r in rows]), "mae_std": np.array([r[1] for r in rows]),
            "chosen": int(chosen.n_components), "mae_chosen": m_chosen, "mae_22": mae_22,
            "grid": grid, "mode": mode, "maps": maps, "n_fit": len(train),
            "n_features": n_features}


def rollout(run_folder):
    """One greedy episode of a run's agent on its first evaluation scenario.

    Returns path (steps + 1, uavs, 3), the final coverage map, bs, users,
    return, the evaluation row (with the oracle's position) and the agent.
    """
    from ..agent import Agent

    agent = Agent.load(run_folder)
    ev = agent.evaluate(episodes=1, oracle=True)
    env = agent.make_env()
    obs, info = env.reset(seed=int(ev["seed"].iloc[0]))
    path, total, done = [np.array(info["scenario"]["uavs"], dtype=float)], 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs))
        total += reward
        path.append(np.array(info["scenario"]["uavs"], dtype=float))
        done = terminated or truncated
    n = agent.num_uavs
    oracle = np.array([[ev[f"oracle_uav{i}_{a}"].iloc[0] for a in "xyz"] for i in range(n)])
    return {"path": np.stack(path), "map": np.asarray(env.coverage_map_dbm),
            "bs": np.asarray(info["scenario"]["bs"]),
            "users": np.asarray(info["scenario"]["users"]),
            "return": total, "evaluation": ev.iloc[0], "oracle": oracle, "terrain": env.terrain,
            "min_user_power_dbm": float(info["min_user_power_dbm"])}


def default_out(path):
    """Where write_report puts report.md without ``out``: PATH/report for a
    folder; beside an archive, NAME-report/ (NAME-SUB-report/ for NAME.csv.gz/SUB)."""
    parts = split_path(path)
    if parts is None:
        return Path(path) / "report"
    archive, sub = parts
    stem = archive[:-len(SUFFIX)]
    return Path(f"{stem}-{sub}-report" if sub else f"{stem}-report")


def write_report(path, out=None, oracle_episodes=5, pca_maps=300, smooth=10, command=None,
                 n_boot=10000, seed=0, benchmark=True, suites=None):
    """Write report.md and the PNG figures for the experiment in ``path``.

    path             an experiment folder, or an archived one (NAME.csv.gz, NAME.csv.gz/SUB)
    out              folder for report.md and the figures (default: default_out(path))
    oracle_episodes  evaluation episodes per run against the scenario oracle (0: skip)
    pca_maps         coverage maps for the Fig. 3 / Fig. 5 analogues
    smooth           moving-average window of the learning-curve figure
    command          the command line that made the report (for the report)
    n_boot, seed     bootstrap resamples and seed of the ratio intervals
    benchmark        fly every finished run on the shipped benchmark suites that
                     hold for its setting (benchmark_section.py)
    suites           the suites for that (names or files; default: the shipped ones)

    Returns the path of report.md. uavrelay.Error for a folder that is not an
    experiment or has no finished run; ValueError for a bad argument.
    """
    oracle_episodes = int(oracle_episodes)
    if oracle_episodes < 0:
        raise ValueError(f"oracle_episodes: must be >= 0, got {oracle_episodes}")
    if int(pca_maps) < 6:
        raise ValueError(f"pca_maps: must be >= 6, got {pca_maps}")
    root = Path(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ua.ExperimentWarning)
        df = ua.load_experiment(root)
    skipped = [str(w.message) for w in caught if issubclass(w.category, ua.ExperimentWarning)]
    out = Path(out) if out is not None else default_out(root)
    out.mkdir(parents=True, exist_ok=True)
    doc = df.attrs["experiment"]
    config = _core.config_from_yaml(doc["config_yaml"])
    variants = figs.variant_order(df["variant"].unique())
    r = {"path": root, "name": df.attrs["name"], "out": out, "doc": doc, "config": config,
         "variants": variants, "skipped": skipped, "runs": df.attrs["runs"], "machine": describe(),
         "command": command, "smooth": smooth, "figures": {}, "run_docs": _run_docs(root, df),
         "definition_link": definition_link(out)}

    _tables(r, df, n_boot, seed)
    _learning_figures(r)
    r["oracle"], r["oracle_skipped"] = _oracle(r, oracle_episodes)
    _benchmark(r, benchmark, suites)
    _pca_figures(r, int(pca_maps), seed)
    _path_figures(r)

    report = out / "report.md"
    write_file_atomic(report, render_markdown(r, PAPER_EPISODES))
    return report


def _run_docs(root, df):
    """{(variant, seed): run.json} of the finished runs: what they trained with."""
    source = open_source(root)
    docs = {}
    for variant, seed in df[["variant", "seed"]].drop_duplicates().itertuples(index=False):
        doc = source.run_json(variant, int(seed))
        if doc is None:
            raise _core.Error(f"{root}: {variant} seed {seed}: no readable run.json")
        docs[(variant, int(seed))] = doc
    return docs


def definition_link(out):
    """The link to the convergence definition (docs/analysis.md#convergence)
    from ``out``: relative to the uavrelay checkout ``out`` lies in when there
    is one (a folder with the docs page and python/uavrelay), else the path
    from a checkout's root."""
    doc, anchor = ua.DEFINITION_DOC.split("#")
    for parent in [Path(out).resolve(), *Path(out).resolve().parents]:
        if (parent / doc).is_file() and (parent / "python" / "uavrelay" / "__init__.py").is_file():
            return f"{os.path.relpath(parent / doc, Path(out).resolve())}#{anchor}"
    return ua.DEFINITION_DOC


def _save_figure(path, draw):
    """``draw(tmp)`` into a temporary file next to ``path``, then os.replace: a full
    disk leaves the previous figure and raises uavrelay.Error naming ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.urandom(6).hex()}.tmp{path.suffix}")
    try:
        draw(tmp)
        os.replace(tmp, path)
    except BaseException as e:
        tmp.unlink(missing_ok=True)
        if isinstance(e, OSError):
            raise _core.Error(f"{path}: cannot write: {e.strerror or e}") from None
        raise


def _tables(r, df, n_boot, seed):
    """Convergence (one definition: the oracle flight's), final reward,
    ratios, ablations and baselines into ``r``."""
    variants, root = r["variants"], r["path"]
    r["curves"] = ua.learning_curves(df, smooth=r["smooth"])
    r["baselines"] = b = ua.run_baselines(root)
    r["baseline_means"] = {k: float(b[k].mean()) for k in ("random", "hover", "oracle_flight")}
    r["conv_runs"] = ua.episodes_to_convergence(df, baselines=b)
    r["conv"] = ua.episodes_to_convergence(df, baselines=b, per="variant")
    r["final"] = ua.final_reward(df, per="variant")
    r["wall"] = df.groupby(["variant", "seed"])["wall_time_s"].max()
    r["ratios"] = [ua.convergence_ratio(df, num, "etd3", baselines=b, n_boot=n_boot, seed=seed)
                   for num in ("td3", "td3_pca") if num in variants and "etd3" in variants]
    r["ablation"] = ua.ablation_table(df, baselines=b, seed=seed)


def _learning_figures(r):
    """The Fig. 4 analogue, and the same for the ablations when there are any."""
    out, variants, lines = r["out"], r["variants"], r["baseline_means"]
    mean_conv = dict(zip(r["conv"]["variant"], r["conv"]["mean"]))  # oracle-flight definition
    main = [v for v in variants if not v.startswith("etd3-no_")]
    label = "mean episode of oracle-flight convergence"
    _save_figure(out / "learning_curves.png", lambda p: figs.plot_learning_curves(
        r["curves"], p, mean_conv, variants=main, baselines=lines, convergence_label=label))
    r["figures"]["learning_curves"] = "learning_curves.png"
    if len(r["ablation"]):
        abl = [v for v in variants if v == "etd3" or v.startswith("etd3-no_")]
        _save_figure(out / "ablation_curves.png", lambda p: figs.plot_learning_curves(
            r["curves"], p, mean_conv, variants=abl, baselines=lines, convergence_label=label,
            title="E-TD3 ablations: mean return per episode and 95% t-interval"))
        r["figures"]["ablation_curves"] = "ablation_curves.png"


def _oracle(r, oracle_episodes):
    """The oracle table of the finished runs that kept their checkpoint, and
    why there is none when there is none."""
    from ..training import CHECKPOINT_FILE

    done = r["runs"][r["runs"]["status"] == "done"]
    agents = [(v, int(k)) for v, k, folder in zip(done["variant"], done["seed"], done["folder"])
              if os.path.exists(os.path.join(folder, CHECKPOINT_FILE))]
    table = (ua.oracle_table(r["path"], episodes=oracle_episodes, runs=agents)
             if oracle_episodes and agents else None)
    skipped = ("--oracle-episodes 0" if not oracle_episodes else
               "the run folders hold no checkpoint, an archive of the histories"
               if not agents else None)
    return table, skipped


def _benchmark(r, enabled, suites):
    """The benchmark section's data and CDF figure (none without a matching suite)."""
    from ..training import CHECKPOINT_FILE
    from .benchmark_section import benchmark_runs, matching_suites, plot_cdf

    done = r["runs"][r["runs"]["status"] == "done"]
    agents = [(v, int(k), folder) for v, k, folder in
              zip(done["variant"], done["seed"], done["folder"])
              if os.path.exists(os.path.join(folder, CHECKPOINT_FILE))]
    r["benchmark"], r["benchmark_skipped"] = None, None
    if not enabled:
        r["benchmark_skipped"] = "--no-benchmark"
    elif not agents:
        r["benchmark_skipped"] = "the run folders hold no checkpoint"
    elif not matching_suites(r["config"], suites):
        r["benchmark_skipped"] = ("no shipped suite holds for this setting (area, grid, radio, "
                                  "episode, movement and counts must be a suite's)")
    else:
        r["benchmark"] = benchmark_runs(agents, r["config"], suites)
        _save_figure(r["out"] / "benchmark_cdf.png", lambda p: plot_cdf(r["benchmark"], p))
        r["figures"]["benchmark_cdf"] = "benchmark_cdf.png"


def _pca_figures(r, pca_maps, seed):
    """The Fig. 3 and Fig. 5 analogues on the experiment's own coverage maps."""
    out = r["out"]
    r["pca"] = pca_study(r["config"], maps=pca_maps, seed=seed)
    pca = r["pca"]
    _save_figure(out / "pca_variance.png", lambda p: figs.plot_pca_variance(pca["curve"], p))
    _save_figure(out / "reconstruction_mae.png", lambda p: figs.plot_reconstruction_mae(
        pca["components"], pca["mae_mean"], pca["mae_std"], p, chosen=pca["chosen"],
        n_features=pca["n_features"] if pca["mode"] == "rows" else None))
    r["figures"]["pca_variance"] = "pca_variance.png"
    r["figures"]["reconstruction_mae"] = "reconstruction_mae.png"


def _path_figures(r):
    """The learned path of each variant's first finished seed over its coverage map."""
    from ..training import CHECKPOINT_FILE

    runs = r["runs"]
    r["paths"] = {}
    r["paths_without_checkpoint"] = []
    for v in r["variants"]:
        done = runs[(runs["variant"] == v) & (runs["status"] == "done")].sort_values("seed")
        if done.empty:
            continue
        first = done.iloc[0]
        if not os.path.exists(os.path.join(first["folder"], CHECKPOINT_FILE)):
            r["paths_without_checkpoint"].append(v)  # an archive: histories only
            continue
        ro = rollout(first["folder"])
        name = f"path_{v}.png"
        title = (f"{v}, seed {int(first['seed'])}: learned path\nreturn {ro['return']:.2f}, "
                 f"weakest user {ro['min_user_power_dbm']:.1f} dBm")
        _save_figure(r["out"] / name, lambda p, ro=ro, title=title: figs.plot_learned_path(
            ro["terrain"], ro["map"], ro["path"], ro["bs"], ro["users"], p,
            oracle_xyz=ro["oracle"], title=title))
        ro["seed"] = int(first["seed"])
        r["paths"][v] = ro
        r["figures"][f"path_{v}"] = name
