"""``uavrelay.experiments``: sweeps of (variant, seed) training runs.

    summary = uavrelay.experiments.run("configs/quick.yaml", algos=("td3", "etd3"),
                                       seeds=range(5), out="results/quick")

``layout`` is the experiment folder (variants, seeds, experiment.json, run
folders, status.json) and holds no Dask: the analysis reads it too.
``reuse`` takes over finished runs of other folders instead of training them
again. ``runner`` runs the sweep on Dask distributed. ``protocol`` reads a
protocol file (a sweep and its report stated in YAML, configs/protocols/)
and runs it. ``archive`` packs an experiment folder into one archive
(NAME.csv.gz + NAME.json.gz) and unpacks it; ``archive_reader`` reads one in
place. docs/experiments.md, docs/reproduction.md ("Archive format").
"""
from . import archive, layout, reuse  # noqa: F401
from .protocol import Protocol, load_protocol, run_protocol  # noqa: F401
from .runner import (  # noqa: F401
    PROGRESS_MODES,
    SUMMARY_COLUMNS,
    run,
    run_task,
)

__all__ = ["PROGRESS_MODES", "Protocol", "SUMMARY_COLUMNS", "archive", "layout", "load_protocol",
           "reuse", "run", "run_protocol", "run_task"]
