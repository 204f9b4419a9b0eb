"""``uavrelay report``: report.md and PNG figures of an experiment folder or
its archive (docs/analysis.md)."""
from __future__ import annotations

from .common import INT, check_at_least, command_line


def add_parser(sub):
    rp = sub.add_parser("report", help="report.md and figures of an experiment folder or archive",
                        description="Learning curves, episodes to convergence, final reward, "
                                    "oracle fraction, ablations, PCA figures and learned paths "
                                    "of the finished runs of an experiment, beside the paper's "
                                    "numbers (docs/analysis.md).")
    rp.add_argument("experiment", metavar="DIR",
                    help="the experiment folder (results/NAME) or its archive (NAME.csv.gz)")
    rp.add_argument("--out", default=None, metavar="DIR",
                    help="where report.md and the PNGs go (default DIR/report; for an archive "
                         "NAME-report beside it)")
    rp.add_argument("--oracle-episodes", type=INT, default=5,
                    help="evaluation episodes per run against the scenario oracle "
                         "(default 5; 0 skips)")
    rp.add_argument("--pca-maps", type=INT, default=300,
                    help="coverage maps for the Fig. 3 / Fig. 5 analogues (default 300)")
    rp.add_argument("--no-benchmark", action="store_true",
                    help="skip flying the runs on the shipped benchmark suites")
    rp.set_defaults(func=run)


def write(experiment, out, oracle_episodes, pca_maps, command, benchmark=True):
    """report.write_report, then the line naming what it wrote."""
    from .. import report

    path = report.write_report(experiment, out=out, oracle_episodes=oracle_episodes,
                               pca_maps=pca_maps, command=command, benchmark=benchmark)
    print(f"wrote {path.resolve()} and its figures in {path.parent.resolve()}")
    return path


def run(args) -> int:
    check_at_least("--oracle-episodes", args.oracle_episodes, 0)
    check_at_least("--pca-maps", args.pca_maps, 6)
    write(args.experiment, args.out, args.oracle_episodes, args.pca_maps,
          command_line(args.argv), benchmark=not args.no_benchmark)
    return 0
