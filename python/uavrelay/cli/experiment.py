"""``uavrelay experiment``: a sweep of (variant, seed) training runs on Dask,
given by options or by a protocol file (exit 1 if a run failed)."""
from __future__ import annotations

import shlex
import sys

from .common import INT, PROGRESS_CHOICES, UsageError, add_config_args, command_line

# The sweep's options, which a protocol file states instead.
SWEEP_OPTIONS = (("config", "--config"), ("overrides", "--set"), ("algos", "--algos"),
                 ("seeds", "--seeds"), ("episodes", "--episodes"), ("out", "--out"),
                 ("reuse", "--reuse"))


def add_parser(sub):
    import uavrelay
    from ..experiments import layout

    ex = sub.add_parser("experiment", help="a sweep of training runs (variants x seeds) on Dask",
                        description="Train every (variant, seed) as a Dask task on a local "
                                    "cluster or an existing scheduler, into OUT/runs/<variant>/"
                                    "seed-<k>/. The same command again skips finished runs and "
                                    "resumes the others from their checkpoints. Exit status 1 "
                                    "if a run failed (docs/experiments.md). With --protocol, "
                                    "the sweep and its report come from a protocol file.")
    add_config_args(ex)
    ex.add_argument("--algos", default=None, metavar="A,B",
                    help=f"of {', '.join(layout.VARIANTS)} or 'ablations' (the four "
                         f"etd3-no_*; default {','.join(uavrelay.ALGORITHMS)})")
    ex.add_argument("--seeds", default=None, metavar="SEEDS",
                    help="'0-99', '0,3,7' or '0-4,9' (default 0-4)")
    ex.add_argument("--episodes", type=INT, default=None,
                    help="episodes per run (default: train.episodes)")
    ex.add_argument("--out", default=None, metavar="DIR",
                    help="the experiment folder (required without --protocol)")
    ex.add_argument("--reuse", default=None, metavar="DIR,DIR",
                    help="other experiment folders: a run they hold finished and trained "
                         "identically (same algorithm, seed, episodes, resolved options and "
                         "environment) is copied instead of trained")
    ex.add_argument("--protocol", default=None, metavar="YAML",
                    help="a protocol file (configs/protocols/) stating the sweep, its "
                         "folder and its report, instead of the options above")
    ex.add_argument("--out-root", default=None, metavar="DIR",
                    help="with --protocol: the results root its folders are under "
                         "(default results)")
    where = ex.add_mutually_exclusive_group()
    where.add_argument("--workers", type=INT, default=None,
                       help="worker processes of a local cluster (default: the cores)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="a running Dask scheduler (uavrelay scheduler, or any Dask "
                            "scheduler) instead")
    ex.add_argument("--progress", default="auto", choices=PROGRESS_CHOICES,
                    help="auto: a bar on a terminal, else a line per run (default)")
    ex.set_defaults(func=run)


def print_summary(df):
    """The lines a sweep ends with: the counts, each failed run, the folder."""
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


def _interrupted(args):
    print(f"uavrelay experiment: interrupted; finished runs are kept, and the same command "
          f"skips them and resumes the others from their checkpoints:\n"
          f"{command_line(args.argv)}", file=sys.stderr)
    return 130


def _sweep(args):
    import uavrelay
    from .. import experiments
    from .common import config_from_args

    if args.out is None:
        raise UsageError("uavrelay experiment: error: the following arguments are required: "
                         "--out (see --help)")
    if args.out_root is not None:
        raise UsageError("--out-root: only with --protocol")
    config = config_from_args(args)
    algos = ",".join(uavrelay.ALGORITHMS) if args.algos is None else args.algos
    seeds = "0-4" if args.seeds is None else args.seeds
    return experiments.run(config, algos=algos, seeds=seeds, episodes=args.episodes,
                           out=args.out, workers=args.workers, scheduler=args.scheduler,
                           progress=args.progress, reuse=args.reuse)


def _protocol(args):
    from ..experiments import protocol as protocols

    given = [flag for name, flag in SWEEP_OPTIONS if getattr(args, name) not in (None, [])]
    if given:
        raise UsageError(f"{given[0]}: not with --protocol (the protocol file states the "
                         f"sweep; change it there)")
    protocol = protocols.load_protocol(args.protocol)
    out_root = "results" if args.out_root is None else args.out_root
    for argv in protocol.commands(out_root, args.workers):  # what it amounts to
        print(f"protocol {protocol.name}: {shlex.join(argv)}", flush=True)
    df = protocols.run_protocol(protocol, out_root=out_root, workers=args.workers,
                                scheduler=args.scheduler, progress=args.progress,
                                on_summary=print_summary)
    if df is not None and df.attrs["report"] is not None:
        path = df.attrs["report"]
        print(f"wrote {path.resolve()} and its figures in {path.parent.resolve()}")
    return df


def run(args) -> int:
    try:
        if args.protocol is not None:
            df = _protocol(args)
            return 0 if df is None else (1 if df.attrs["failed"] else 0)
        df = _sweep(args)
    except KeyboardInterrupt:
        return _interrupted(args)
    print_summary(df)
    return 1 if df.attrs["failed"] else 0
