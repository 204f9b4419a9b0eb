#!/usr/bin/env python3
"""The learning study of docs/learning.md: cells of (configuration
overrides) x algorithms x seeds, trained with uavrelay's sweep runner, then
every final agent evaluated greedily against the random, hover and
oracle-flight baselines.

    .venv/bin/python bench/studies/learning_study.py run --cells paper,c2_off \
        --algos td3 --seeds 100-104 --episodes 100 --out results/study
    .venv/bin/python bench/studies/learning_study.py table results/study
    .venv/bin/python bench/studies/learning_study.py convergence results/quick-compare
    .venv/bin/python bench/studies/learning_study.py archive results/quick-compare \
        docs/results/quick-compare.csv.gz
    .venv/bin/python bench/studies/learning_study.py seeds --seeds 100-139
    .venv/bin/python bench/studies/learning_study.py warmup --seeds 121,125 --holds 1,10
    .venv/bin/python bench/studies/learning_study.py drift --seeds 100-104
    .venv/bin/python bench/studies/learning_study.py tune --seeds 100-104 --episodes 150 \
        --out results/tune
    .venv/bin/python bench/studies/learning_study.py tune-table docs/results/tune.csv.gz

``run`` trains each cell into OUT/<cell>/ (an experiment folder: finished
runs are skipped, unfinished ones resumed), ``table`` evaluates every run
folder under the given folders (cached in OUT/<cell>/evaluation.json) and
prints one row per (cell, algorithm): greedy return over the oracle
flight's (mean, 95% t-interval, min), runs below hovering, and the weakest
user's power gap to the oracle in dB. Study seeds are 100 and up; the
seeds that docs/reproduction.md reports are 0-19, never used to tune.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent.parent  # bench/ (this file is in bench/studies/)
import uavrelay  # noqa: E402
from uavrelay import analysis  # noqa: E402
from uavrelay.experiments import archive as sweep_archive  # noqa: E402
from uavrelay.experiments import layout as experiment_layout  # noqa: E402


def _rates(actor, critic, batch):
    """The same learning rates and batch size for every algorithm (the
    per-algorithm keys of configs/paper-printed.yaml win over agent.*)."""
    out = [f"agent.batch_size={batch}"]
    for algo in ("td3", "td3_pca", "etd3"):
        out += [f"agent.{algo}.actor_lr={actor}", f"agent.{algo}.critic_lr={critic}"]
    return out


ENV_START = "agent.warmup_start=env"

# Each cell changes the previous formulation by one or two keys; the base is
# configs/paper-printed.yaml (the paper's readings on the quick scale).
CELLS = {
    "printed": [],
    "c2_off": ["env.reward.c2=0"],
    "c2_off_rates": ["env.reward.c2=0"] + _rates(3e-4, 3e-4, 256),
    "graded_r1": ["env.reward.c2=0", "env.reward.r1=graded"] + _rates(3e-4, 3e-4, 256),
    "graded_r1_pre": ["env.reward.c2=0", "env.reward.r1=graded", "agent.preactivation_penalty=0.1"]
    + _rates(3e-4, 3e-4, 256),
    "overshoot_pre": ["env.reward.c2=0", "env.reward.r1=overshoot",
                      "agent.preactivation_penalty=0.1"] + _rates(3e-4, 3e-4, 256),
    "overshoot_pre_g95": ["env.reward.c2=0", "env.reward.r1=overshoot",
                          "agent.preactivation_penalty=0.1", "agent.td3.gamma=0.95",
                          "agent.td3_pca.gamma=0.95", "agent.etd3.gamma=0.95"]
    + _rates(3e-4, 3e-4, 256),
    "overshoot_pre_b100": ["env.reward.c2=0", "env.reward.r1=overshoot",
                           "agent.preactivation_penalty=0.1"] + _rates(3e-4, 3e-4, 100),
    # On configs/quick.yaml. Rounds 2 and 3 ran before the warm-up's random
    # starts became the default, so their cells pin the start above the BS
    # (env); the first four pin the textbook warm-up (hold 1) too.
    "default_hold1": [ENV_START, "agent.warmup_hold_steps=1"],
    "explore_03": [ENV_START, "agent.warmup_hold_steps=1", "agent.exploration_noise=0.3"],
    "tau_05": [ENV_START, "agent.warmup_hold_steps=1", "agent.tau=0.05"],
    "g95_tau02": [ENV_START, "agent.warmup_hold_steps=1", "agent.gamma=0.95", "agent.tau=0.02"],
    "hold10": [ENV_START, "agent.warmup_hold_steps=10"],
    "hold10_decay995": [ENV_START, "agent.warmup_hold_steps=10", "agent.etd3.noise_decay=0.995"],
    # Round 3, on the far study seeds (oracle position 21-25 km from the start).
    "rstart": ["agent.warmup_start=random"],
    "mixed_start": ["agent.warmup_start=mixed"],
    "shaped": [ENV_START, "agent.reward_shaping=potential"],
    "shaped_rstart": ["agent.reward_shaping=potential", "agent.warmup_start=random"],
    "shaped_pre001": [ENV_START, "agent.reward_shaping=potential",
                      "agent.preactivation_penalty=0.01"],
    "graded_r1_c3": ["env.reward.c2=0", "env.reward.r1=graded", "env.reward.c3=4"]
    + _rates(3e-4, 3e-4, 256),
}


def t_interval(x):
    x = np.asarray(x, float)
    n = len(x)
    if n < 2:
        return float(x.mean()), float("nan"), float("nan")
    # two-sided 95% t quantiles for n - 1 degrees of freedom (1..30)
    q = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
    t = q[min(n - 2, len(q) - 1)]
    h = t * x.std(ddof=1) / math.sqrt(n)
    return float(x.mean()), float(x.mean() - h), float(x.mean() + h)


def evaluate_run(run_dir):
    agent = uavrelay.Agent.load(run_dir)
    df = agent.evaluate(episodes=1)
    b = df.attrs["baselines"]
    row = df.iloc[0]
    hist = uavrelay.read_history(run_dir)
    return {"run": str(run_dir), "algorithm": agent.algorithm, "seed": int(agent.seed),
            "episodes": int(agent.episodes_trained), "greedy_return": float(row["return"]),
            "random": b["random"]["return"], "hover": b["hover"]["return"],
            "oracle_flight": b["oracle_flight"]["return"],
            "oracle_flight_fraction": df.attrs["oracle_flight_fraction"],
            "min_power_gap_db": float(row["min_power_gap_db"]),
            "wall_time_s": float(hist["wall_time_s"].iloc[-1])}


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def evaluate_cell(cell_dir):
    """Greedy evaluation of every finished run of one experiment folder.

    Results are cached in CELL/evaluation.json, keyed by the run's folder and
    the SHA-256 of its episodes.csv, so an archive (no checkpoints, see
    ``archive``) still tables, and a run trained further is evaluated
    again. CELL may be an archived experiment (NAME.csv.gz, NAME.csv.gz/SUB)."""
    if sweep_archive.is_archive_path(cell_dir):
        return _archived_evaluations(sweep_archive.open_experiment(cell_dir))
    cell_dir = Path(cell_dir)
    cache = cell_dir / "evaluation.json"
    done = json.loads(cache.read_text()) if cache.exists() else {}
    for run_json in sorted(cell_dir.glob("runs/*/seed-*/run.json")):
        run_dir = run_json.parent
        key = str(run_dir.relative_to(cell_dir))
        csv = run_dir / "episodes.csv"
        digest = _digest(csv) if csv.exists() else ""
        if key in done and done[key].get("episodes_sha256") == digest:
            continue
        done.pop(key, None)  # trained further since: the cached evaluation is stale
        status = run_dir / "status.json"
        st = json.loads(status.read_text()) if status.exists() else {}
        if st.get("status") != "done":
            continue  # failed, or still training
        if not (run_dir / "checkpoint.bin").exists():
            r = _reused_evaluation(st, digest)
            if r is not None:
                r = dict(r, run=key, variant=run_dir.parent.name)
                done[key] = r
            continue
        r = evaluate_run(run_dir)
        r["run"] = key
        r["variant"] = run_dir.parent.name
        r["episodes_sha256"] = digest
        done[key] = r
    cache.write_text(json.dumps(done, indent=1, sort_keys=True) + "\n")
    return [r for k, r in done.items() if (cell_dir / k / "run.json").exists()]


def _archived_evaluations(exp):
    """evaluate_cell of an archive: evaluation.json's rows of its runs as archived."""
    done = exp.read_json("evaluation.json") or {}
    return [r for k, r in done.items() if exp.has_run(k) and "run.json" in exp.run(k)["files"]
            and r.get("episodes_sha256") == exp.episodes_sha256(k)]


def _reused_evaluation(status, digest):
    """The cached evaluation of the run a reused run was copied from
    (``uavrelay experiment --reuse``: no checkpoint, the same episodes.csv),
    or None."""
    source = status.get("reused_from")
    if not source:
        return None
    source = Path(source)
    cache = source.parent.parent.parent / "evaluation.json"
    if not cache.exists():
        return None
    r = json.loads(cache.read_text()).get(f"runs/{source.parent.name}/{source.name}")
    return r if r is not None and r.get("episodes_sha256") == digest else None


def archive(src, dest):
    """Evaluate every finished run of SRC (an experiment folder, or a folder of
    them: tune's) and its baselines, then pack its finished runs into DEST
    (NAME.csv.gz, uavrelay.experiments.archive.pack), checkpoints left out.
    Returns the runs packed; ``uavrelay archive --unpack`` gives the folders back."""
    src = Path(src)
    cells = [c for _, c in _cells(src)] if src.is_dir() else []
    if not cells:
        sys.exit(f"archive: {src} is not an experiment folder (no experiment.json)")
    for cell in cells:
        evaluate_cell(cell)
        analysis.run_baselines(cell)
    return sweep_archive.pack(src, dest, finished_only=True)["runs"]


def scan_seeds(config, seeds):
    """Per seed: the oracle's position, its distance from the start, and the
    oracle's and the start's weakest-user power (the far study seeds are
    those whose oracle lies 21 km or more from the start)."""
    lines = ["| seed | start (km) | oracle (km, km, m) | distance km | oracle dBm | start dBm |",
             "|---|---|---|---|---|---|"]
    for seed in seeds:
        env = uavrelay.UavRelayEnv(config, overrides={"seed": seed})
        env.reset(seed=seed)
        oracle = uavrelay.best_position(env)
        p = np.asarray(oracle["uav_xyz"])[0]
        start = env.scenario["uavs"][0]
        d = float(np.hypot(*(p[:2] - start[:2]))) / 1e3
        hover = env.evaluate_power(start)["min_user_power_dbm"]
        lines.append(f"| {seed} | ({start[0] / 1e3:.1f}, {start[1] / 1e3:.1f}) | "
                     f"({p[0] / 1e3:.1f}, {p[1] / 1e3:.1f}, {p[2]:.0f}) | {d:.1f} | "
                     f"{oracle['objective']:.1f} | {hover:.1f} |")
    return "\n".join(lines)


def warmup_reach(config, seeds, holds, trials=60, radius_m=3000.0):
    """How often the warm-up's random flights pass near the oracle: per seed
    and hold k, the share of `trials` simulated warm-ups (agent.warmup_steps
    uniform actions, a new draw every k steps of each episode, positions
    clipped to the area as the environment clips them, heights ignored)
    that come within radius_m of the oracle's position, and the mean number
    of steps they spend there; "random" rows start each warm-up episode at
    a uniform position (agent.warmup_start: random)."""
    cfg = uavrelay.load_config(config)
    area = cfg.get("env.area_m")
    step_m = cfg.get("env.movement.max_horizontal_m")
    steps = cfg.get("env.episode.steps")
    warmup = uavrelay.agent_defaults("td3")["warmup_steps"]
    episodes = -(-warmup // steps)
    rng = np.random.default_rng(0)
    lines = ["| seed | distance km | start | hold k | P(within 3 km) | steps within 3 km |",
             "|---|---|---|---|---|---|"]
    for seed in seeds:
        env = uavrelay.UavRelayEnv(config, overrides={"seed": seed})
        env.reset(seed=seed)
        target = np.asarray(uavrelay.best_position(env)["uav_xyz"])[0][:2]
        start = env.scenario["uavs"][0][:2]
        for starts in ("env", "random"):
            for k in holds:
                reached, near = 0, 0
                for _ in range(trials):
                    best = np.inf
                    for _ in range(episodes):
                        p = rng.uniform(0, area, 2) if starts == "random" else start.copy()
                        for t in range(steps):
                            if t % k == 0:
                                a = rng.uniform(-1, 1, 2)
                            p = np.clip(p + step_m * a, 0, area)
                            d = np.hypot(*(p - target))
                            best = min(best, d)
                            near += d < radius_m
                    reached += best < radius_m
                lines.append(f"| {seed} | {np.hypot(*(target - start)) / 1e3:.1f} | {starts} | {k} "
                             f"| {reached / trials:.2f} | {near / trials:.0f} |")
    return "\n".join(lines)


def _cells(folder):
    """[(name, experiment)] of an experiment folder or a folder of them, or of
    an archive (NAME.csv.gz: each experiment it holds; NAME.csv.gz/SUB: one)."""
    if sweep_archive.is_archive_path(folder):
        return [(e.name, e.path) for e in sweep_archive.experiments_at(folder)]
    folder = Path(folder)
    cells = [folder] if (folder / "experiment.json").exists() else sorted(
        p.parent for p in folder.glob("*/experiment.json"))
    return [(c.name, c) for c in cells]


def table(folders):
    lines = ["| cell | variant | runs | episodes | greedy / oracle flight: mean [95% CI] | min "
             "| below hover | min-power gap dB: mean [95% CI] | train s per run |",
             "|---|---|---|---|---|---|---|---|---|"]
    for folder in folders:
        for name, cell_dir in _cells(folder):
            rows = evaluate_cell(cell_dir)
            for variant in sorted({r["variant"] for r in rows}):
                rs = sorted((r for r in rows if r["variant"] == variant), key=lambda r: r["seed"])
                fr = [r["oracle_flight_fraction"] for r in rs]
                gap = [r["min_power_gap_db"] for r in rs]
                below = sum(r["greedy_return"] < r["hover"] for r in rs)
                m, lo, hi = t_interval(fr)
                gm, glo, ghi = t_interval(gap)
                eps = sorted({r["episodes"] for r in rs})
                wall = np.mean([r["wall_time_s"] for r in rs])
                lines.append(f"| {name} | {variant} | {len(rs)} | "
                             f"{','.join(map(str, eps))} | {m:.3f} [{lo:.3f}, {hi:.3f}] | "
                             f"{min(fr):.3f} | {below} | {gm:.1f} [{glo:.1f}, {ghi:.1f}] | "
                             f"{wall:.0f} |")
    return "\n".join(lines)


def convergence(folder, pairs=(("td3", "etd3"), ("td3_pca", "etd3"), ("td3", "td3_pca"))):
    """Episodes to 90% of the oracle flight (docs/analysis.md) per variant of
    one experiment folder, and the ratios of their means with a paired 95%
    bootstrap interval over the seeds both variants finished (not-converged
    runs counted at their length, so a ratio with such runs is a bound).
    Every E-TD3 ablation present (etd3-no_*) is compared with E-TD3 too."""
    df = analysis.load_experiment(folder)
    base = analysis.run_baselines(folder)
    conv = analysis.oracle_convergence(df, base)
    lines = ["| variant | runs | converged | episodes to 90%: mean [95% CI] (not converged "
             "at their length) | median | final greedy / oracle flight |",
             "|---|---|---|---|---|---|"]
    for variant, g in conv.groupby("variant"):
        ep = g["convergence_episode"].fillna(g["episodes"]).to_numpy(dtype=float)
        m, lo, hi = t_interval(ep)
        f, flo, fhi = t_interval(g["final_fraction"])
        lines.append(f"| {variant} | {len(g)} | {int(g['converged'].sum())} | "
                     f"{m:.0f} [{lo:.0f}, {hi:.0f}] | {np.median(ep):.0f} | "
                     f"{f:.3f} [{flo:.3f}, {fhi:.3f}] |")
    lines += ["", "| ratio | paired seeds | ratio of mean episodes [95% bootstrap] | bound |",
              "|---|---|---|---|"]
    present = set(conv["variant"])
    pairs = list(pairs) + [(v, "etd3") for v in sorted(present) if v.startswith("etd3-no_")]
    for num, den in pairs:
        if not {num, den} <= present:
            continue
        common = (set(conv.loc[conv["variant"] == num, "seed"]) &
                  set(conv.loc[conv["variant"] == den, "seed"]))
        sub = df[df["variant"].isin([num, den]) & df["seed"].isin(common)]
        r = analysis.oracle_convergence_ratio(sub, base[base["seed"].isin(common)], num, den)
        lines.append(f"| {num} / {den} | {len(common)} | "
                     f"{r['ratio']:.2f} [{r['lower']:.2f}, {r['upper']:.2f}] | {r['bound']} |")
    return "\n".join(lines)


def convergence_against(folder, other):
    """Per algorithm both folders hold: the ratio of ``other``'s mean episodes
    to 90% of the oracle flight over ``folder``'s, paired over the seeds both
    finished (for example the default's rates over the tuned ones: above 1,
    tuning made the algorithm faster). Variants are compared by name; both
    folders must train the same scenarios (same env configuration and seeds)."""
    import pandas as pd

    frames, bases = [], []
    for tag, path in (("here", folder), ("other", other)):
        df = analysis.load_experiment(path)
        base = analysis.run_baselines(path)
        df["variant"] = df["variant"] + "@" + tag
        base["variant"] = base["variant"] + "@" + tag
        df.attrs, base.attrs = {}, {}  # per-folder metadata; concat cannot merge it
        frames.append(df)
        bases.append(base)
    df, base = pd.concat(frames, ignore_index=True), pd.concat(bases, ignore_index=True)
    names = sorted({v[:-len("@here")] for v in df["variant"] if v.endswith("@here")} &
                   {v[:-len("@other")] for v in df["variant"] if v.endswith("@other")})
    lines = [f"| variant | paired seeds | {other} / {folder}, ratio of mean episodes "
             f"[95% bootstrap] | means | bound |", "|---|---|---|---|---|"]
    for name in names:
        num, den = name + "@other", name + "@here"
        common = (set(df.loc[df["variant"] == num, "seed"]) &
                  set(df.loc[df["variant"] == den, "seed"]))
        sub = df[df["variant"].isin([num, den]) & df["seed"].isin(common)]
        r = analysis.oracle_convergence_ratio(sub, base[base["seed"].isin(common)], num, den)
        lines.append(f"| {name} | {len(common)} | {r['ratio']:.2f} [{r['lower']:.2f}, "
                     f"{r['upper']:.2f}] | {r['mean_numerator']:.0f} / "
                     f"{r['mean_denominator']:.0f} | {r['bound']} |")
    return "\n".join(lines)


def basis_drift(config, seed, maps=5000, reference=50, report=(1, 2, 5, 10, 25, 50, 100, 250)):
    """How far partial fits while acting move the PCA image of fixed maps.

    Maps come from the env's own coverage at positions reached by random
    actions held for 10 steps (as in the warm-up); a MapCompressor with the
    env's PCA options is fitted on 20 maps from per-step random actions, then
    observes ``maps`` more, partial-fitting every fit_batch_maps. After the
    reported fits it prints the relative change of the ``reference`` maps'
    images (Frobenius norm) against the previous fit and the first, and the
    cosine of each component with the previous fit's and the first's.
    """
    cfg = uavrelay.load_config(config, overrides={"env.observation.mode": "raw", "seed": seed})
    env = uavrelay.UavRelayEnv(cfg)
    obs_cfg = cfg.to_dict()["env"]
    lo, hi = obs_cfg["observation"]["min_dbm"], obs_cfg["observation"]["max_dbm"]
    pca = obs_cfg["pca"]
    rng = np.random.default_rng(seed)

    def collect(n, hold):
        out = []
        env.reset(seed=int(rng.integers(1 << 30)))
        a = rng.uniform(-1, 1, 3)
        for t in range(n):
            if t % hold == 0:
                a = rng.uniform(-1, 1, 3)
            obs, _, terminated, truncated, _ = env.step(a)
            out.append(lo + obs["map"] * (hi - lo))  # clipped to [lo, hi] as the env's
            if terminated or truncated:
                env.reset()
        return np.array(out)

    warm, ref, run = collect(pca["warmup_maps"], 1), collect(reference, 10), collect(maps, 10)
    grid = obs_cfg["grid"]["cells"]
    mc = uavrelay.MapCompressor(grid, mode=pca["mode"], n_components=pca["n_components"],
                                fraction=pca["fraction"],
                                variance=None if pca["n_components"] or pca["fraction"]
                                else pca["variance"],
                                stack_depth=pca["stack_depth"],
                                fit_batch_maps=pca["fit_batch_maps"])
    mc.fit_batch(warm)
    mc.freeze()
    images = lambda: np.array([mc.compress(m) for m in ref])  # noqa: E731
    first_img = prev_img = images()
    first_c = prev_c = mc.pca.components_.copy()
    lines = [f"seed {seed}: {mc.n_components} components, image {mc.image_shape}, "
             f"fit every {pca['fit_batch_maps']} maps",
             "| fit | maps seen | image change vs previous fit | vs first | "
             "component cosine vs previous | vs first |", "|---|---|---|---|---|---|"]
    fits = 0
    for i, m in enumerate(run):
        if not mc.observe(m):
            continue
        fits += 1
        img, comp = images(), mc.pca.components_.copy()
        if fits in report:
            rel = np.linalg.norm(img - prev_img) / np.linalg.norm(prev_img)
            rel0 = np.linalg.norm(img - first_img) / np.linalg.norm(first_img)
            cos = np.sum(comp * prev_c, axis=1)
            cos0 = np.sum(comp * first_c, axis=1)
            fmt = lambda v: ", ".join(f"{x:.2f}" for x in v)  # noqa: E731
            lines.append(f"| {fits} | {len(warm) + i + 1} | {rel:.3f} | {rel0:.3f} | "
                         f"{fmt(cos)} | {fmt(cos0)} |")
        prev_img, prev_c = img, comp
    return "\n".join(lines)


# The tuning budget of docs/reproduction.md: the same grid of (actor, critic)
# Adam rates for every algorithm, on study seeds, batch 256 (the default).
TUNE_GRID = {"lr1e-4": (1e-4, 1e-4), "lr3e-4": (3e-4, 3e-4), "lr1e-3": (1e-3, 1e-3),
             "a1e-3_c3e-4": (1e-3, 3e-4)}


def tune(config, algos, seeds, episodes, out, workers, settings):
    """Trains each grid setting into OUT/<setting>/; returns tune_summary(out, settings)."""
    for name in settings:
        actor, critic = TUNE_GRID[name]
        start = time.time()
        uavrelay.experiments.run(config, algos=algos, seeds=seeds, episodes=episodes,
                                 out=Path(out) / name, workers=workers, progress=False,
                                 overrides=[f"agent.{a}.{k}={v}" for a in ("td3", "td3_pca", "etd3")
                                            for k, v in (("actor_lr", actor),
                                                         ("critic_lr", critic))])
        print(f"{name}: trained in {time.time() - start:.0f} s", flush=True)
    return tune_summary(out, settings)


def _tune_rows(folder, name):
    actor, critic = TUNE_GRID[name]
    df = analysis.load_experiment(folder)
    conv = analysis.oracle_convergence(df, analysis.run_baselines(folder))
    gaps = {(r["variant"], r["seed"]): r["min_power_gap_db"] for r in evaluate_cell(folder)}
    rows = []
    for algo, g in conv.groupby("variant"):
        ep = g["convergence_episode"].fillna(g["episodes"]).to_numpy()
        gap = [gaps.get((algo, int(k)), math.nan) for k in g["seed"]]
        rows.append({"algorithm": algo, "setting": name, "actor_lr": actor,
                     "critic_lr": critic, "converged": int(g["converged"].sum()),
                     "runs": len(g), "episodes": t_interval(ep),
                     "fraction": t_interval(g["final_fraction"]), "gap": t_interval(gap)})
    return rows


def tune_summary(out, settings=None):
    """(tune.md's text, chosen.txt's --set options) of OUT, tune's folder or archive:
    per (algorithm, setting of ``settings``, default all OUT holds) the runs converged to
    90% of the oracle flight (docs/analysis.md), mean episodes to it (not-converged at their
    length), final greedy fraction, min-power gap; chosen: fewest episodes, then smaller gap."""
    if settings is None:
        settings = [name for name, _ in _cells(out) if name in TUNE_GRID]
    rows = [r for name in settings for r in _tune_rows(Path(out) / name, name)]
    lines = ["| algorithm | setting (actor, critic) | converged | episodes to 90% of the "
             "oracle flight | final greedy / oracle flight | min-power gap dB |",
             "|---|---|---|---|---|---|"]
    chosen = {}
    for r in sorted(rows, key=lambda r: (r["algorithm"], r["setting"])):
        e, f, g = r["episodes"], r["fraction"], r["gap"]
        lines.append(f"| {r['algorithm']} | {r['setting']} ({r['actor_lr']:g}, "
                     f"{r['critic_lr']:g}) | {r['converged']} of {r['runs']} | "
                     f"{e[0]:.0f} [{e[1]:.0f}, {e[2]:.0f}] | {f[0]:.3f} [{f[1]:.3f}, {f[2]:.3f}] | "
                     f"{g[0]:.1f} [{g[1]:.1f}, {g[2]:.1f}] |")
        best = chosen.get(r["algorithm"])
        if best is None or (r["episodes"][0], r["gap"][0]) < (best["episodes"][0],
                                                              best["gap"][0]):
            chosen[r["algorithm"]] = r
    sets = " ".join(f"--set agent.{a}.actor_lr={r['actor_lr']:g} "
                    f"--set agent.{a}.critic_lr={r['critic_lr']:g}"
                    for a, r in sorted(chosen.items()))
    text = ("\n".join(lines) + "\n\nchosen: "
            + ", ".join(f"{a}: {r['setting']}" for a, r in sorted(chosen.items()))
            + "\noverrides: " + sets + "\n")
    return text, sets


def _parser():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--config", default=str(HERE.parent / "configs" / "paper-printed.yaml"))
    r.add_argument("--cells", required=True, help=f"comma-separated, of {', '.join(CELLS)}")
    r.add_argument("--algos", default="td3")
    r.add_argument("--seeds", default="100-104")
    r.add_argument("--episodes", type=int, default=100)
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="extra overrides for every cell")
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--out", default="results/study")
    sub.add_parser("table").add_argument("folders", nargs="+")
    cv = sub.add_parser("convergence", help="episodes to 90%% of the oracle flight, and ratios")
    cv.add_argument("folder")
    cv.add_argument("--against", metavar="OTHER",
                    help="also each algorithm's ratio of OTHER's mean episodes over FOLDER's")
    a = sub.add_parser("archive", help="evaluate a sweep, then pack it without its checkpoints")
    a.add_argument("src", help="an experiment folder, or a folder of them (tune's)")
    a.add_argument("dest", help="the archive to write, NAME.csv.gz")
    sc = sub.add_parser("seeds", help="oracle distance from the start, per seed")
    sc.add_argument("--config", default=str(HERE.parent / "configs" / "quick.yaml"))
    sc.add_argument("--seeds", default="100-139")
    w = sub.add_parser("warmup", help="how often the warm-up passes near the oracle")
    w.add_argument("--config", default=str(HERE.parent / "configs" / "quick.yaml"))
    w.add_argument("--seeds", default="121,125,135,137,138")
    w.add_argument("--holds", default="1,10,25")
    d = sub.add_parser("drift", help="how partial fits while acting move the PCA basis")
    d.add_argument("--config", default=str(HERE.parent / "configs" / "quick.yaml"))
    d.add_argument("--seeds", default="100")
    d.add_argument("--maps", type=int, default=5000)
    tu = sub.add_parser("tune", help="the same learning-rate grid for every algorithm")
    tu.add_argument("--config", default=str(HERE.parent / "configs" / "quick.yaml"))
    tu.add_argument("--algos", default="td3,td3_pca,etd3")
    tu.add_argument("--seeds", default="100-104")
    tu.add_argument("--episodes", type=int, default=150)
    tu.add_argument("--settings", default=",".join(TUNE_GRID),
                    help=f"comma-separated, of {', '.join(TUNE_GRID)}")
    tu.add_argument("--workers", type=int, default=2)
    tu.add_argument("--out", default="results/tune")
    sub.add_parser("tune-table", help="tune's table and chosen rates, from its folder or "
                   "archive").add_argument("out")
    return p


def main():
    args = _parser().parse_args()
    if args.cmd == "tune":
        settings = args.settings.split(",")
        unknown = [k for k in settings if k not in TUNE_GRID]
        if unknown:
            sys.exit(f"--settings: unknown {unknown[0]!r} (known: {', '.join(TUNE_GRID)})")
        summary, sets = tune(args.config, args.algos, experiment_layout.parse_seeds(args.seeds),
                             args.episodes, args.out, args.workers, settings)
        print(summary, end="")
        # The chosen rates as --set options, for `make reproduce PART=tuned`.
        Path(args.out, "tune.md").write_text(summary)
        Path(args.out, "chosen.txt").write_text(sets + "\n")
        return
    if args.cmd == "tune-table":
        return print(tune_summary(args.out)[0], end="")
    if args.cmd == "drift":
        for seed in experiment_layout.parse_seeds(args.seeds):
            print(basis_drift(args.config, seed, maps=args.maps))
        return
    if args.cmd == "warmup":
        return print(warmup_reach(args.config, experiment_layout.parse_seeds(args.seeds),
                                  [int(k) for k in args.holds.split(",")]))
    if args.cmd == "convergence":
        print(convergence(args.folder))
        if args.against:
            print("\n" + convergence_against(args.folder, args.against))
        return
    if args.cmd == "archive":
        return print(f"archive: {archive(args.src, args.dest)} finished runs of {args.src} "
                     f"in {args.dest}")
    if args.cmd == "table":
        return print(table(args.folders))
    if args.cmd == "seeds":
        return print(scan_seeds(args.config, experiment_layout.parse_seeds(args.seeds)))
    for cell in args.cells.split(","):
        if cell not in CELLS:
            sys.exit(f"--cells: unknown cell {cell!r} (known: {', '.join(CELLS)})")
        start = time.time()
        summary = uavrelay.experiments.run(
            args.config, algos=args.algos, seeds=experiment_layout.parse_seeds(args.seeds),
            episodes=args.episodes, out=os.path.join(args.out, cell), workers=args.workers,
            overrides=CELLS[cell] + args.set, progress=False)
        failed = summary[summary["status"] == "failed"]
        print(f"{cell}: {len(summary)} runs in {time.time() - start:.0f} s"
              + (f", {len(failed)} failed: {failed['error'].iloc[0]}" if len(failed) else ""),
              flush=True)


if __name__ == "__main__":
    main()
