"""``uavrelay worker``: Dask worker processes for a scheduler, in this interpreter."""
from __future__ import annotations

from .common import INT


def add_parser(sub):
    from ..experiments import cluster

    wk = sub.add_parser("worker", help="Dask worker processes for a scheduler, one thread each",
                        description="Dask worker processes, each under a nanny that restarts "
                                    "it if it dies, in this interpreter (so they import this "
                                    "uavrelay): one thread and OMP/OpenBLAS/MKL_NUM_THREADS=1 "
                                    "each, no memory spilling, pausing or terminating. Runs "
                                    "until Ctrl-C or SIGTERM (docs/experiments.md).")
    wk.add_argument("scheduler", metavar="tcp://HOST:PORT", help="the scheduler's address")
    wk.add_argument("--nworkers", type=INT, default=None,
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
    wk.set_defaults(func=run)


def run(args) -> int:
    from ..experiments import cluster

    return cluster.serve_workers(args.scheduler, nworkers=args.nworkers,
                                 memory_limit=args.memory_limit,
                                 memory_terminate=args.memory_terminate,
                                 death_timeout=args.death_timeout,
                                 local_directory=args.local_directory, name=args.name,
                                 host=args.host)
