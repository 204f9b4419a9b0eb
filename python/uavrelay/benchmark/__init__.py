"""``uavrelay.benchmark``: one policy on fixed suites of scenarios, against the oracle.

    doc = uavrelay.benchmark("runs/generalist", "layouts")      # run the suite
    uavrelay.benchmark.build_suite("mine", "configs/quick.yaml", count=30,
                                   first_seed=10_000_000, out="mine.json")
    uavrelay.benchmark.load_suite("mine.json")                   # checked against the env

The module is callable: ``uavrelay.benchmark(agent, suites, baseline=None)``
is ``uavrelay.benchmark.run.benchmark``. Suites (``suite``), their building
(``build``), the scenarios' configuration (``scenarios``), the episodes
(``episodes``), the measures (``metrics``), the table (``table``) and the CDF
plot (``plot``) are one module each, and ``seeds`` summarises several
training runs (``across_runs``, ``format_seed_table``). Suites of moving
users, several relays or noisy user positions (``setting``) add their answers,
baselines and measures (``mobility``, ``relays``, ``noise``,
``setting_measures``, ``table_settings``); docs/generalisation.md describes them.
"""
from __future__ import annotations

import sys
import types

from .build import build_suite
from .run import benchmark, benchmark_suite
from .scenarios import load_suite
from .seeds import across_runs, format_seed_table
from .suite import read_suite, shipped_suites, write_suite

__all__ = ["benchmark", "benchmark_suite", "build_suite", "load_suite", "read_suite",
           "shipped_suites", "write_suite", "cdf_plot", "format_table", "across_runs",
           "format_seed_table"]


def cdf_plot(doc, path):
    """The CDF plot of the gaps of a benchmark document (see plot.cdf_plot)."""
    from .plot import cdf_plot as plot

    return plot(doc, path)


def format_table(doc):
    """The text table of a benchmark document (see table.format_table)."""
    from .table import format_table as table

    return table(doc)


class _CallableModule(types.ModuleType):
    def __call__(self, agent, suites, baseline=None):
        return benchmark(agent, suites, baseline=baseline)


sys.modules[__name__].__class__ = _CallableModule
