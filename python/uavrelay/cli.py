"""The ``uavrelay`` command line (also ``python -m uavrelay``).

Subcommands:
  coverage   render the coverage map of a UAV over terrain (.png, .npy, .tif)
  config     print the resolved configuration (YAML) after --set overrides
  rollout    run episodes of the environment with a simple policy
  oracle     the best relay position for a scenario (grid search)
  train      train TD3, TD3-PCA or E-TD3 into a run folder (Ctrl-C: exit 130)
  evaluate   evaluate a trained run against the scenario oracle
  experiment a sweep of (variant, seed) training runs on Dask (exit 1 if a run failed)
  scheduler  a Dask scheduler for sweeps on several machines (until Ctrl-C or SIGTERM)
  worker     Dask worker processes for a scheduler, in this interpreter (until Ctrl-C or SIGTERM)
  report     report.md and PNG figures of an experiment folder (docs/analysis.md)
  archive    pack an experiment folder into NAME.csv.gz + NAME.json.gz, or unpack one

A bad argument exits with status 2 and one line on stderr, never a traceback.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

OUTPUT_SUFFIXES = (".png", ".npy", ".tif", ".tiff")


class UsageError(Exception):
    """A bad command-line argument; reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message} (see --help)")


def _bounded_int(lo, hi):
    """An argparse type: an integer in [lo, hi], so that a huge value is a usage
    error instead of an overflow in the C++ call behind the command."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid int value: '{text}'") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is out of range [{lo}, {hi}]")
        return value
    parse.__name__ = "int"
    return parse


_INT = _bounded_int(-2 ** 31, 2 ** 31 - 1)      # counts and sizes: C++ int
_SEED = _bounded_int(-2 ** 63, 2 ** 63 - 1)     # seeds: C++ int64


def _floats(text: str, count: int, name: str):
    parts = text.split(",")
    if len(parts) != count:
        raise UsageError(f"{name}: expected {count} comma-separated numbers, got '{text}'")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"{name}: expected numbers, got '{text}'") from None
    return values


def _int_list(text: str, name: str):
    if text.strip() == "":
        return []
    try:
        return [int(p) for p in text.split(",")]
    except ValueError:
        raise UsageError(f"{name}: expected comma-separated integers, got '{text}'") from None


def _add_terrain_args(p):
    from . import _core

    d = _core.terrain_defaults()
    g = p.add_argument_group("terrain")
    g.add_argument("--terrain", default="synthetic",
                   help="'synthetic' (default) or the path of a DEM raster GDAL can open")
    g.add_argument("--forest", default=None, metavar="PATH",
                   help="forest raster (boolean, or classes; see --forest-classes)")
    g.add_argument("--forest-classes", default=None, metavar="C1,C2",
                   help="forest raster values meaning forest ('' = any non-zero; default "
                        f"{','.join(map(str, d['forest_classes']))})")
    g.add_argument("--forest-resampling", default=None, choices=("mode", "nearest"),
                   help=f"default {d['forest_resampling']}")
    g.add_argument("--cells", type=_INT, default=None,
                   help=f"cells per side (default {d['cells']})")
    g.add_argument("--size-m", type=float, default=None,
                   help=f"side of the square area in metres (default {d['size_m']:g})")
    g.add_argument("--center", default=None, metavar="A,B",
                   help="window centre for a DEM: lon,lat (default) or x,y with "
                        "--center-crs projected; default the raster's centre")
    g.add_argument("--center-crs", default="lonlat", choices=("lonlat", "projected"))
    g.add_argument("--seed", type=_SEED, default=0, help="synthetic terrain seed (default 0)")
    g.add_argument("--relief-m", type=float, default=None,
                   help=f"synthetic relief in metres (default {d['relief_m']:g})")
    g.add_argument("--forest-fraction", type=float, default=None,
                   help=f"synthetic forest fraction in [0, 1] (default {d['forest_fraction']:g})")


# Options the command line does not give stay None, so the library's
# default applies; the help texts show those defaults, read from the library.
def _given(args, names):
    return {n: getattr(args, n) for n in names if getattr(args, n) is not None}


RADIO_ARGS = ("carrier_hz", "diffraction", "earth_k", "forest_loss_db", "canopy_height_m")


def _add_radio_args(p):
    import uavrelay

    d = uavrelay.RadioModel()
    g = p.add_argument_group("radio model")
    g.add_argument("--carrier-hz", type=float, default=None,
                   help=f"carrier frequency (default {d.carrier_hz:g} Hz)")
    g.add_argument("--diffraction", default=None, choices=uavrelay.DIFFRACTION_METHODS,
                   help=f"terrain diffraction (default {d.diffraction})")
    g.add_argument("--earth-k", type=float, default=None,
                   help=f"effective Earth radius factor (default {d.earth_k:.4g})")
    g.add_argument("--forest-loss-db", type=float, default=None,
                   help=f"forest loss (default {d.forest_loss_db:g} dB)")
    g.add_argument("--canopy-height-m", type=float, default=None,
                   help="receivers below this height in forest see the forest loss "
                        f"(default {d.canopy_height_m:g} m)")


def load_terrain(args):
    """Terrain from parsed --terrain/--forest/... arguments."""
    import uavrelay

    if args.terrain == "synthetic":
        if args.forest:
            raise UsageError("--forest: only applies to a DEM given with --terrain PATH")
        return uavrelay.Terrain.synthetic(
            seed=args.seed, **_given(args, ("size_m", "cells", "relief_m", "forest_fraction")))
    center = _floats(args.center, 2, "--center") if args.center else None
    given = _given(args, ("size_m", "cells", "forest_resampling"))
    if args.forest_classes is not None:
        given["forest_classes"] = _int_list(args.forest_classes, "--forest-classes")
    return uavrelay.Terrain.from_file(
        args.terrain, forest_path=args.forest, center=center,
        center_is_lonlat=args.center_crs == "lonlat", **given)


def radio_from_args(args):
    import uavrelay

    return uavrelay.RadioModel(**_given(args, RADIO_ARGS))


def _atomic_path(out: Path):
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=out.suffix, dir=out.parent)
    os.close(fd)
    return Path(tmp)


def cmd_coverage(args) -> int:
    import uavrelay
    from . import plotting

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise UsageError(f"--out: unsupported file type '{out.suffix}' of '{out}'; "
                         f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    if not out.parent.exists():
        raise UsageError(f"--out: directory '{out.parent}' does not exist")
    uavs = np.array([_floats(u, 3, "--uav") for u in (args.uav or ["14000,14000,120"])])
    bs = _floats(args.bs, 2, "--bs") if args.bs else None
    terrain = load_terrain(args)
    radio = radio_from_args(args)
    cmap = uavrelay.coverage_map(terrain, radio, uavs if len(uavs) > 1 else uavs[0],
                                 num_threads=args.threads,
                                 **_given(args, ("tx_power_dbm", "rx_height_m")))
    summary = uavrelay.coverage_summary(cmap, threshold_dbm=args.threshold_dbm)
    tmp = _atomic_path(out)
    try:
        if suffix == ".png":
            plotting.save_coverage_png(
                tmp, terrain, cmap, uav_xyz=uavs, bs_xy=bs,
                title=f"Coverage, {radio.diffraction} diffraction, {terrain.cells}x{terrain.cells}")
        elif suffix == ".npy":
            with open(tmp, "wb") as f:
                np.save(f, cmap)
        else:
            uavrelay.write_geotiff(str(tmp), cmap, terrain, description="received power (dBm)")
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    print(f"wrote {out.resolve()}")
    print(f"coverage: mean {summary['mean_power_dbm']:.2f} dBm (linear average), "
          f"{100 * summary['covered_fraction']:.1f}% of cells >= {args.threshold_dbm:g} dBm, "
          f"range [{summary['min_dbm']:.1f}, {summary['max_dbm']:.1f}] dBm")
    return 0


def _add_config_args(p):
    p.add_argument("--config", default=None, metavar="YAML",
                   help="configuration file (default: the built-in defaults)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="KEY=VALUE",
                   help="override a key, e.g. --set env.grid.cells=64 (repeatable)")


def config_from_args(args):
    import uavrelay

    for o in args.overrides:
        if "=" not in o:
            raise UsageError(f"--set: expected KEY=VALUE, got '{o}'")
    if args.config:
        return uavrelay.load_config(args.config, overrides=args.overrides)
    return uavrelay.default_config(overrides=args.overrides)


def cmd_config(args) -> int:
    text = config_from_args(args).to_yaml()
    if args.out:
        Path(args.out).write_text(text)
        print(f"wrote {Path(args.out).resolve()}")
    else:
        sys.stdout.write(text)
    return 0


def _policy(name, env, rng):
    import uavrelay

    if name == "zero":
        return lambda obs: np.zeros(env.action_space.shape, np.float32)
    if name == "random":
        return lambda obs: rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
    if name == "oracle":  # fly straight towards the oracle's position
        target = uavrelay.best_position(env)["uav_xyz"]
        limits = np.array([env.config.get("env.movement.max_horizontal_m")] * 2 +
                          [env.config.get("env.movement.max_vertical_m")])

        def act(obs):
            uavs = np.asarray(env.scenario["uavs"])
            return np.clip((target - uavs) / limits, -1, 1).astype(np.float32).ravel()
        return act
    raise UsageError(f"--policy: must be zero, random or oracle, got '{name}'")


def cmd_rollout(args) -> int:
    import csv

    import uavrelay

    if args.episodes < 1:
        raise UsageError(f"--episodes: must be >= 1, got {args.episodes}")
    env = uavrelay.UavRelayEnv(config_from_args(args))
    rng = np.random.default_rng(args.seed)
    rows = []
    for episode in range(args.episodes):
        obs, info = env.reset(seed=args.seed + episode)
        act = _policy(args.policy, env, rng)
        total, steps, min_power = 0.0, 0, np.inf
        truncated = terminated = False
        while not (truncated or terminated):
            obs, reward, terminated, truncated, info = env.step(act(obs))
            total += reward
            steps += 1
            min_power = min(min_power, info["min_user_power_dbm"])
        rows.append({"episode": episode, "steps": steps, "return": total,
                     "mean_step_reward": total / steps, "r3_last": info["reward"]["r3"],
                     "min_user_power_dbm": min_power,
                     "final_min_user_power_dbm": info["min_user_power_dbm"]})
        print(f"episode {episode}: {steps} steps, return {total:.3f}, mean step reward "
              f"{total / steps:.4f}, final min user power {info['min_user_power_dbm']:.1f} dBm")
    if args.out:
        with open(args.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {Path(args.out).resolve()}")
    if args.render:
        from .plotting import _pyplot

        _pyplot().imsave(args.render, env.render())
        print(f"wrote {Path(args.render).resolve()}")
    return 0


def cmd_oracle(args) -> int:
    import uavrelay

    env = uavrelay.UavRelayEnv(config_from_args(args))
    env.reset(seed=args.seed)
    r = uavrelay.best_position(env, grid_xy=args.grid_xy, grid_z=args.grid_z,
                               refinements=args.refinements, objective=args.objective)
    for i, (x, y, z) in enumerate(r["uav_xyz"]):
        print(f"UAV {i}: x {x:.0f} m, y {y:.0f} m, {z:.0f} m above ground")
    print(f"{args.objective} = {r['objective']:.4f}; r3 {r['r3']:.4f}; min user power "
          f"{r['min_user_power_dbm']:.1f} dBm, mean {r['mean_user_power_dbm']:.1f} dBm; "
          f"hover reward {r['hover_reward']:.4f} per step ({r['evaluations']} evaluations)")
    return 0


def _resume_command(argv):
    """The command line that continues an interrupted `uavrelay train`."""
    import shlex

    argv = list(argv)
    if "--resume" not in argv:
        argv.append("--resume")
    return shlex.join(["uavrelay", *argv])


def cmd_train(args) -> int:
    from . import training

    out = Path(args.out)
    checkpoint = out / training.CHECKPOINT_FILE
    if out.is_dir():
        # Another writer first (FolderBusyError naming it), before the folder's content is
        # judged; the trainer takes the lock again for the run.
        from ._core import FolderLock

        with FolderLock(out, command="uavrelay train (checking the folder)") as probe:
            if probe.taken_over:
                warnings.warn(probe.taken_over_message, training.FolderLockWarning)
    if args.resume and not checkpoint.exists():
        raise UsageError(f"--resume: '{out}' holds no {training.CHECKPOINT_FILE} to continue; "
                         f"run without --resume to start a new run")
    if not args.resume and checkpoint.exists():
        raise UsageError(f"--out: '{out}' already holds a run ({training.CHECKPOINT_FILE}); "
                         f"add --resume to continue it, or choose another --out")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out: '{out}' exists and is not a directory")
    config = config_from_args(args)
    trainer = training.make_trainer(config, algo=args.algo, seed=args.seed,
                                    episodes=args.episodes, out=out, progress=args.progress,
                                    resume=args.resume)
    try:
        trainer.run()
    except KeyboardInterrupt:  # the trainer ended a progress bar's line
        info = training.interruption(trainer)
        message = training.interruption_message(info, _resume_command(args.argv))
        print(f"uavrelay train: {message}", file=sys.stderr)
        return 130
    history = training.history_frame(trainer.history)
    done = int(trainer.episodes_done)
    print(f"trained {args.algo} (seed {trainer.seed}) for {done} episodes in all, "
          f"{int(trainer.total_steps)} steps")
    if len(history):
        last = history.iloc[-1]
        print(f"last episode {int(last['episode'])}: return {last['return']:.3f}, "
              f"min user power {last['min_user_power_dbm']:.1f} dBm, "
              f"critic loss {last['critic_loss']:.4g}, sigma {last['sigma']:.3g}")
        evals = history.dropna(subset=["eval_return"])
        if len(evals):
            best = evals.loc[evals["eval_return"].idxmax()]
            print(f"evaluation: last {evals['eval_return'].iloc[-1]:.3f} (episode "
                  f"{int(evals['episode'].iloc[-1])}), best {best['eval_return']:.3f} "
                  f"(episode {int(best['episode'])})")
    print(f"wrote {out.resolve()} ({training.EPISODES_FILE}, {training.RUN_FILE}, "
          f"{training.CHECKPOINT_FILE}); evaluate with: uavrelay evaluate --run {out}")
    return 0


def _json_value(v):
    if isinstance(v, (np.floating, float)):
        return None if not np.isfinite(v) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _uav_list(row, prefix, n):
    return [[_json_value(row[f"{prefix}uav{i}_{a}"]) for a in "xyz"] for i in range(n)]


def cmd_evaluate(args) -> int:
    import json

    from .agent import Agent, EVALUATION_COLUMNS

    if args.episodes < 1:
        raise UsageError(f"--episodes: must be >= 1, got {args.episodes}")
    agent = Agent.load(args.run)
    df = agent.evaluate(episodes=args.episodes, oracle=not args.no_oracle,
                        baselines=not args.no_oracle)
    n_uavs = agent.num_uavs
    summary = {k: _json_value(df.attrs[k])
               for k in ("mean_return", "mean_oracle_fraction", "mean_min_power_gap_db",
                         "oracle_flight_fraction")}
    summary["baselines"] = {k: {kk: _json_value(vv) for kk, vv in v.items()}
                            for k, v in df.attrs["baselines"].items()}
    if args.json:
        episodes = []
        for _, row in df.iterrows():
            e = {k: _json_value(row[k]) for k in EVALUATION_COLUMNS}
            e["episode"] = int(row["episode"])
            e["seed"] = int(row["seed"])
            e["steps"] = int(row["steps"])
            e["final_uavs"] = _uav_list(row, "", n_uavs)
            e["oracle_uavs"] = None if args.no_oracle else _uav_list(row, "oracle_", n_uavs)
            episodes.append(e)
        doc = {"run": str(args.run), "checkpoint": agent.source, "algorithm": agent.algorithm,
               "seed": int(agent.seed), "episodes_trained": int(agent.episodes_trained),
               "oracle": not args.no_oracle, "summary": summary, "episodes": episodes}
        print(json.dumps(doc, indent=2, allow_nan=False))
        return 0
    print(f"{agent.algorithm} (seed {agent.seed}) after {agent.episodes_trained} episodes, "
          f"from {agent.source}")
    for _, row in df.iterrows():
        where = "; ".join(
            f"UAV {i} at ({row[f'uav{i}_x']:.0f}, {row[f'uav{i}_y']:.0f}, "
            f"{row[f'uav{i}_z']:.0f}) m" for i in range(n_uavs))
        line = (f"episode {int(row['episode'])} (seed {int(row['seed'])}): return "
                f"{row['return']:.3f}, {where}, min user power "
                f"{row['min_user_power_dbm']:.1f} dBm")
        if not args.no_oracle:
            if np.isfinite(row["oracle_fraction"]):
                line += f"; {100 * row['oracle_fraction']:.1f}% of the oracle's hover reward "
            else:  # the fraction is defined for a positive oracle value only
                line += "; no fraction of the oracle's hover reward (it is <= 0) "
            line += (f"({row['final_hover_reward']:.3f} / {row['oracle_hover_reward']:.3f}), "
                     f"min power gap {row['min_power_gap_db']:.1f} dB")
        print(line)
    line = f"mean return {df.attrs['mean_return']:.3f} over {len(df)} episodes"
    if not args.no_oracle:
        fraction = df.attrs["mean_oracle_fraction"]
        line += (f"; mean fraction of the oracle's value "
                 f"{fraction:.3f}" if np.isfinite(fraction) else
                 "; mean fraction of the oracle's value n/a (oracle hover reward <= 0)")
        line += f", mean min power gap {df.attrs['mean_min_power_gap_db']:.1f} dB"
    print(line)
    if not args.no_oracle:
        b = df.attrs["baselines"]
        flight = df.attrs["oracle_flight_fraction"]
        print(f"greedy return {df.attrs['mean_return']:.3f} against random "
              f"{b['random']['return']:.3f}, hover {b['hover']['return']:.3f}, oracle flight "
              f"{b['oracle_flight']['return']:.3f}: "
              + (f"{100 * flight:.1f}% of the oracle flight" if np.isfinite(flight)
                 else "no fraction of the oracle flight (its return is <= 0)"))
    return 0


def cmd_experiment(args) -> int:
    from . import experiments

    config = config_from_args(args)
    try:
        df = experiments.run(config, algos=args.algos, seeds=args.seeds, episodes=args.episodes,
                             out=args.out, workers=args.workers, scheduler=args.scheduler,
                             progress=args.progress, reuse=args.reuse)
    except KeyboardInterrupt:
        import shlex

        print(f"uavrelay experiment: interrupted; finished runs are kept, and the same command "
              f"skips them and resumes the others from their checkpoints:\n"
              f"{shlex.join(['uavrelay', *args.argv])}", file=sys.stderr)
        return 130
    counts = df["status"].value_counts()
    print(f"experiment {df.attrs['out']}: {len(df)} runs: {counts.get('done', 0)} done, "
          f"{counts.get('failed', 0)} failed, {counts.get('skipped', 0)} skipped "
          f"(finished before)"
          + (f", {counts['reused']} reused (copied from --reuse)" if counts.get("reused") else ""))
    for _, row in df[df["status"] == "failed"].iterrows():
        print(f"failed: {row['variant']} seed {row['seed']}: {row['error']}")
    print(f"wrote {df.attrs['out']} (experiment.json, runs/<variant>/seed-<k>/)"
          + ("; run the same command again to retry the failed runs" if df.attrs["failed"]
             else ""))
    return 1 if df.attrs["failed"] else 0


def cmd_scheduler(args) -> int:
    from .experiments import cluster

    return cluster.serve_scheduler(host=args.host, port=args.port,
                                   dashboard_address=args.dashboard_address,
                                   allowed_failures=args.allowed_failures)


def cmd_worker(args) -> int:
    from .experiments import cluster

    return cluster.serve_workers(args.scheduler, nworkers=args.nworkers,
                                 memory_limit=args.memory_limit,
                                 memory_terminate=args.memory_terminate,
                                 death_timeout=args.death_timeout,
                                 local_directory=args.local_directory, name=args.name,
                                 host=args.host)


def cmd_report(args) -> int:
    import shlex

    from . import report

    if args.oracle_episodes < 0:
        raise UsageError(f"--oracle-episodes: must be >= 0, got {args.oracle_episodes}")
    if args.pca_maps < 6:
        raise UsageError(f"--pca-maps: must be >= 6, got {args.pca_maps}")
    path = report.write_report(args.experiment, out=args.out,
                               oracle_episodes=args.oracle_episodes, pca_maps=args.pca_maps,
                               command=shlex.join(["uavrelay", *args.argv]))
    print(f"wrote {path.resolve()} and its figures in {path.parent.resolve()}")
    return 0


def cmd_archive(args) -> int:
    """``uavrelay archive SRC --out NAME.csv.gz`` packs; ``--unpack`` does the reverse."""
    from .experiments import archive

    if args.unpack:
        n = archive.unpack(args.source, args.out)
        print(f"unpacked {n} run folders of {args.source} into {args.out}")
        return 0
    if not args.out.endswith(archive.SUFFIX):
        raise UsageError(f"--out: the archive's name must end in {archive.SUFFIX}, "
                         f"got {args.out!r}")
    done = archive.pack(args.source, args.out, finished_only=args.finished_only)
    print(f"wrote {done['archive']} ({done['runs']} runs, {done['rows']} episode rows) and "
          f"{done['index']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    import uavrelay

    parser = _Parser(prog="uavrelay", description="Relay-UAV planning over terrain.")
    parser.add_argument("--version", action="version", version=f"uavrelay {uavrelay.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    cov = sub.add_parser("coverage", help="render a coverage map to .png, .npy or GeoTIFF",
                         description="Received power (dBm) at every cell from one or more UAVs "
                                     "(eqs. 1-2, 6 of the paper).")
    _add_terrain_args(cov)
    _add_radio_args(cov)
    g = cov.add_argument_group("scenario")
    g.add_argument("--uav", action="append", metavar="X,Y,Z",
                   help="UAV position in metres (grid frame; Z above ground); repeat for "
                        "several UAVs (best server). Default 14000,14000,120")
    g.add_argument("--bs", default=None, metavar="X,Y", help="base station, drawn as a marker")
    coverage = uavrelay.coverage_defaults()
    g.add_argument("--tx-power-dbm", type=float, default=None,
                   help=f"UAV transmit power (default {coverage['tx_power_dbm']:g} dBm)")
    g.add_argument("--rx-height-m", type=float, default=None,
                   help=f"receiver height above ground (default {coverage['rx_height_m']:g} m)")
    g.add_argument("--threshold-dbm", type=float, default=-90.0,
                   help="sensitivity for the covered fraction (default -90 dBm)")
    g.add_argument("--threads", type=_INT, default=0, help="0 = all cores")
    cov.add_argument("--out", required=True, metavar="FILE", help=".png, .npy, .tif or .tiff")
    cov.set_defaults(func=cmd_coverage)

    cfg = sub.add_parser("config", help="print the resolved configuration",
                         description="Load a configuration, apply --set overrides, validate, "
                                     "and print every key as YAML.")
    _add_config_args(cfg)
    cfg.add_argument("--out", default=None, metavar="FILE", help="write the YAML here")
    cfg.set_defaults(func=cmd_config)

    ro = sub.add_parser("rollout", help="run episodes with a zero, random or oracle policy",
                        description="Episodes of the relay environment with a simple policy; "
                                    "prints the return per episode.")
    _add_config_args(ro)
    ro.add_argument("--policy", default="random", choices=("zero", "random", "oracle"))
    ro.add_argument("--episodes", type=_INT, default=1)
    ro.add_argument("--seed", type=_SEED, default=0)
    ro.add_argument("--out", default=None, metavar="CSV", help="per-episode CSV")
    ro.add_argument("--render", default=None, metavar="PNG", help="picture of the last step")
    ro.set_defaults(func=cmd_rollout)

    orc = sub.add_parser("oracle", help="best relay position for a scenario",
                         description="Grid search (coarse, then refined) for the relay "
                                     "position that maximises the power objective.")
    _add_config_args(orc)
    orc.add_argument("--seed", type=_SEED, default=0, help="episode seed of the scenario")
    orc.add_argument("--grid-xy", type=_INT, default=9)
    orc.add_argument("--grid-z", type=_INT, default=5)
    orc.add_argument("--refinements", type=_INT, default=3)
    orc.add_argument("--objective", default="min_power", choices=("min_power", "r3", "mean_power"))
    orc.set_defaults(func=cmd_oracle)

    tr = sub.add_parser("train", help="train TD3, TD3-PCA or E-TD3 into a run folder",
                        description="Train an agent (the C++ loop) and write the run folder: "
                                    "episodes.csv, run.json, checkpoint.bin. Ctrl-C stops at a "
                                    "step boundary with the last checkpoint intact (exit 130); "
                                    "--resume continues.")
    _add_config_args(tr)
    tr.add_argument("--algo", default="etd3", choices=uavrelay.ALGORITHMS,
                    help="td3 (raw map), td3_pca (PCA map) or etd3 (default)")
    tr.add_argument("--seed", type=_SEED, default=0, help="run seed (default 0)")
    tr.add_argument("--episodes", type=_INT, default=None,
                    help="episodes in all, counting those before a resume "
                         "(default: train.episodes)")
    tr.add_argument("--out", required=True, metavar="DIR", help="the run folder")
    tr.add_argument("--resume", action="store_true",
                    help="continue the run in --out from its checkpoint")
    tr.add_argument("--progress", default="auto", choices=("auto", "bar", "lines", "none"),
                    help="auto: a bar on a terminal, else plain lines (default)")
    tr.set_defaults(func=cmd_train)

    ev = sub.add_parser("evaluate", help="evaluate a trained run against the scenario oracle",
                        description="Episodes of a trained policy without exploration noise: "
                                    "reward, final positions and the fraction of the scenario "
                                    "oracle's value.")
    ev.add_argument("--run", required=True, metavar="DIR|FILE",
                    help="a run folder or a checkpoint file")
    ev.add_argument("--episodes", type=_INT, default=10, help="default 10")
    ev.add_argument("--no-oracle", action="store_true", help="skip the oracle's grid search")
    ev.add_argument("--json", action="store_true", help="print JSON instead of text")
    ev.set_defaults(func=cmd_evaluate)

    from .experiments import layout

    ex = sub.add_parser("experiment", help="a sweep of training runs (variants x seeds) on Dask",
                        description="Train every (variant, seed) as a Dask task on a local "
                                    "cluster or an existing scheduler, into OUT/runs/<variant>/"
                                    "seed-<k>/. The same command again skips finished runs and "
                                    "resumes the others from their checkpoints. Exit status 1 "
                                    "if a run failed (docs/experiments.md).")
    _add_config_args(ex)
    ex.add_argument("--algos", default=",".join(uavrelay.ALGORITHMS), metavar="A,B",
                    help=f"of {', '.join(layout.VARIANTS)} or 'ablations' (the four "
                         f"etd3-no_*; default {','.join(uavrelay.ALGORITHMS)})")
    ex.add_argument("--seeds", default="0-4", metavar="SEEDS",
                    help="'0-99', '0,3,7' or '0-4,9' (default 0-4)")
    ex.add_argument("--episodes", type=_INT, default=None,
                    help="episodes per run (default: train.episodes)")
    ex.add_argument("--out", required=True, metavar="DIR", help="the experiment folder")
    ex.add_argument("--reuse", default=None, metavar="DIR,DIR",
                    help="other experiment folders: a run they hold finished and trained "
                         "identically (same algorithm, seed, episodes, resolved options and "
                         "environment) is copied instead of trained")
    where = ex.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_INT, default=None,
                       help="worker processes of a local cluster (default: the cores)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="a running Dask scheduler (uavrelay scheduler, or any Dask "
                            "scheduler) instead")
    ex.add_argument("--progress", default="auto", choices=("auto", "bar", "lines", "none"),
                    help="auto: a bar on a terminal, else a line per run (default)")
    ex.set_defaults(func=cmd_experiment)

    from .experiments import cluster

    sc = sub.add_parser("scheduler", help="a Dask scheduler for sweeps on several machines",
                        description="Dask's scheduler in this interpreter, for `uavrelay "
                                    "worker` processes and `uavrelay experiment --scheduler`. "
                                    "Prints its address, runs until Ctrl-C or SIGTERM "
                                    "(docs/experiments.md, Several machines).")
    sc.add_argument("--host", default=cluster.DEFAULT_HOST,
                    help=f"interface to listen on (default {cluster.DEFAULT_HOST}: this "
                         f"machine only; 0.0.0.0: every interface)")
    sc.add_argument("--port", type=_bounded_int(0, 65535), default=cluster.DEFAULT_PORT,
                    help=f"default {cluster.DEFAULT_PORT}; 0 picks a free port")
    sc.add_argument("--dashboard-address", default=None, metavar="[HOST]:PORT",
                    help="serve Dask's dashboard there, e.g. :8787 (needs bokeh; default off)")
    sc.add_argument("--allowed-failures", type=_bounded_int(0, 10 ** 6),
                    default=cluster.DEFAULT_ALLOWED_FAILURES,
                    help=f"worker deaths a run survives (each resumes it from its checkpoint) "
                         f"before it fails (default {cluster.DEFAULT_ALLOWED_FAILURES})")
    sc.set_defaults(func=cmd_scheduler)

    wk = sub.add_parser("worker", help="Dask worker processes for a scheduler, one thread each",
                        description="Dask worker processes, each under a nanny that restarts "
                                    "it if it dies, in this interpreter (so they import this "
                                    "uavrelay): one thread and OMP/OpenBLAS/MKL_NUM_THREADS=1 "
                                    "each, no memory spilling, pausing or terminating. Runs "
                                    "until Ctrl-C or SIGTERM (docs/experiments.md).")
    wk.add_argument("scheduler", metavar="tcp://HOST:PORT", help="the scheduler's address")
    wk.add_argument("--nworkers", type=_INT, default=None,
                    help="worker processes (default: the cores)")
    wk.add_argument("--memory-limit", default="auto", metavar="LIMIT",
                    help="per worker process: auto (the machine's memory / nworkers, default), "
                         "0 (none), a fraction of the memory, or a size like 4GB; reported "
                         "to the scheduler, enforced only with --memory-terminate")
    wk.add_argument("--memory-terminate", type=float, default=None, metavar="FRACTION",
                    help="restart a worker process above this fraction of its memory limit "
                         "(kills its run, which resumes from its checkpoint; default off)")
    wk.add_argument("--death-timeout", type=float, default=cluster.DEFAULT_DEATH_TIMEOUT_S,
                    metavar="SECONDS",
                    help=f"to reach the scheduler, and to wait for it when it is gone, before "
                         f"exiting (default {cluster.DEFAULT_DEATH_TIMEOUT_S:g})")
    wk.add_argument("--local-directory", default=None, metavar="DIR",
                    help="Dask's scratch folder (default: under the temporary folder)")
    wk.add_argument("--name", default=None, help="worker names NAME-0, NAME-1, ...")
    wk.add_argument("--host", default=None,
                    help="interface the workers listen on (default: the one that reaches the "
                         "scheduler)")
    wk.set_defaults(func=cmd_worker)

    rp = sub.add_parser("report", help="report.md and figures of an experiment folder",
                        description="Learning curves, episodes to convergence, final reward, "
                                    "oracle fraction, ablations, PCA figures and learned paths "
                                    "of the finished runs of an experiment, beside the paper's "
                                    "numbers (docs/analysis.md).")
    rp.add_argument("experiment", metavar="DIR", help="the experiment folder (results/NAME)")
    rp.add_argument("--out", default=None, metavar="DIR",
                    help="where report.md and the PNGs go (default DIR/report)")
    rp.add_argument("--oracle-episodes", type=_INT, default=5,
                    help="evaluation episodes per run against the scenario oracle "
                         "(default 5; 0 skips)")
    rp.add_argument("--pca-maps", type=_INT, default=300,
                    help="coverage maps for the Fig. 3 / Fig. 5 analogues (default 300)")
    rp.set_defaults(func=cmd_report)

    ar = sub.add_parser("archive", help="pack an experiment folder into one archive, or unpack",
                        description="Pack an experiment folder (or a folder of them) into "
                                    "NAME.csv.gz, every run's episodes, and NAME.json.gz, the "
                                    "other files, without checkpoints; `uavrelay report` and "
                                    "uavrelay.analysis read it as they read the folder "
                                    "(docs/reproduction.md, \"Archive format\").")
    ar.add_argument("source", metavar="SRC",
                    help="the experiment folder, or with --unpack the archive (NAME.csv.gz)")
    ar.add_argument("--out", required=True, metavar="DEST",
                    help="the archive to write (NAME.csv.gz), or with --unpack the folder")
    ar.add_argument("--unpack", action="store_true",
                    help="re-create the folders of archive SRC under DEST, byte for byte")
    ar.add_argument("--finished-only", action="store_true",
                    help="pack only the finished runs (default: every run folder)")
    ar.set_defaults(func=cmd_archive)
    return parser


def main(argv=None) -> int:
    """The program. Run as a command (argv None), the library's warnings (a
    folder lock taken over) print as one `uavrelay: warning: ...` line; called
    with an argv list (tests, scripts), warnings are left to Python."""
    if argv is not None:
        return _main(argv)
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        from .training import FolderLockWarning

        if issubclass(category, FolderLockWarning):
            print(f"uavrelay: warning: {message}", file=file or sys.stderr)
        else:
            previous(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        return _main(argv)
    finally:
        warnings.showwarning = previous


def _main(argv):
    try:
        import uavrelay
    except ImportError as e:  # pragma: no cover - broken install
        print(f"uavrelay: error: cannot import the library: {e}", file=sys.stderr)
        return 1
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        args.argv = list(sys.argv[1:] if argv is None else argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return args.func(args)
    except UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except (ValueError, IndexError) as e:
        print(f"uavrelay: error: {e}", file=sys.stderr)
        return 2
    except (uavrelay.Error, OSError) as e:
        print(f"uavrelay: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("uavrelay: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
