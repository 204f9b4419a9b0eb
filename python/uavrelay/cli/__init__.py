"""The ``uavrelay`` command line (also ``python -m uavrelay``).

Subcommands, one module each in this package (its parser next to its handler):
  coverage   render the coverage map of a UAV over terrain (.png, .npy, .tif)
  config     print the resolved configuration (YAML) after --set overrides
  rollout    run episodes of the environment with a simple policy
  oracle     the best relay position for a scenario (grid search)
  train      train TD3, TD3-PCA or E-TD3 into a run folder (Ctrl-C: exit 130)
  evaluate   evaluate a trained run against the scenario oracle
  benchmark  a trained run on fixed suites of scenarios (or --build-suite one)
  experiment a sweep of (variant, seed) training runs on Dask, or a protocol file
             (exit 1 if a run failed)
  scheduler  a Dask scheduler for sweeps on several machines (until Ctrl-C or SIGTERM)
  worker     Dask worker processes for a scheduler, in this interpreter (until Ctrl-C or SIGTERM)
  report     report.md and PNG figures of an experiment folder or archive (docs/analysis.md)
  archive    pack an experiment folder into one archive (NAME.csv.gz), or unpack one

``common`` holds what they share (the parser class, argument types, the
terrain, radio and configuration arguments). A bad argument exits with
status 2 and one line on stderr, never a traceback.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from . import (
    archive,
    benchmark,
    config,
    coverage,
    evaluate,
    experiment,
    oracle,
    report,
    rollout,
    scheduler,
    train,
    worker,
)
from .common import (  # noqa: F401  (the helpers scripts and tests use)
    RADIO_ARGS,
    Parser,
    UsageError,
    config_from_args,
    load_terrain,
    radio_from_args,
)

# In the order of `uavrelay --help`.
COMMANDS = (coverage, config, rollout, oracle, train, evaluate, benchmark, experiment, scheduler,
            worker, report, archive)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; each command module adds its own subparser."""
    import uavrelay

    parser = Parser(prog="uavrelay", description="Relay-UAV planning over terrain.")
    parser.add_argument("--version", action="version", version=f"uavrelay {uavrelay.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv=None) -> int:
    """The program. Run as a command (argv None), the library's warnings (a
    folder lock taken over) print as one `uavrelay: warning: ...` line; called
    with an argv list (tests, scripts), warnings are left to Python."""
    if argv is not None:
        return _main(argv)
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        from ..training import FolderLockWarning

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
