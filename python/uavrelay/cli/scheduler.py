"""``uavrelay scheduler``: a Dask scheduler for sweeps on several machines."""
from __future__ import annotations

from .common import bounded_int


def add_parser(sub):
    from ..experiments import cluster

    sc = sub.add_parser("scheduler", help="a Dask scheduler for sweeps on several machines",
                        description="Dask's scheduler in this interpreter, for `uavrelay "
                                    "worker` processes and `uavrelay experiment --scheduler`. "
                                    "Prints its address, runs until Ctrl-C or SIGTERM "
                                    "(docs/experiments.md, Several machines).")
    sc.add_argument("--host", default=cluster.DEFAULT_HOST,
                    help=f"interface to listen on (default {cluster.DEFAULT_HOST}: this "
                         f"machine only; 0.0.0.0: every interface)")
    sc.add_argument("--port", type=bounded_int(0, 65535), default=cluster.DEFAULT_PORT,
                    help=f"default {cluster.DEFAULT_PORT}; 0 picks a free port")
    sc.add_argument("--dashboard-address", default=None, metavar="[HOST]:PORT",
                    help="serve Dask's dashboard there, e.g. :8787 (needs bokeh; default off)")
    sc.add_argument("--allowed-failures", type=bounded_int(0, 10 ** 6),
                    default=cluster.DEFAULT_ALLOWED_FAILURES,
                    help=f"worker deaths a run survives (each resumes it from its checkpoint) "
                         f"before it fails (default {cluster.DEFAULT_ALLOWED_FAILURES})")
    sc.set_defaults(func=run)


def run(args) -> int:
    from ..experiments import cluster

    return cluster.serve_scheduler(host=args.host, port=args.port,
                                   dashboard_address=args.dashboard_address,
                                   allowed_failures=args.allowed_failures)
