"""``uavrelay config``: the resolved configuration as YAML, after --set overrides."""
from __future__ import annotations

import sys
from pathlib import Path

from .common import add_config_args, config_from_args


def add_parser(sub):
    cfg = sub.add_parser("config", help="print the resolved configuration",
                         description="Load a configuration, apply --set overrides, validate, "
                                     "and print every key as YAML.")
    add_config_args(cfg)
    cfg.add_argument("--out", default=None, metavar="FILE", help="write the YAML here")
    cfg.set_defaults(func=run)


def run(args) -> int:
    text = config_from_args(args).to_yaml()
    if args.out:
        Path(args.out).write_text(text)
        print(f"wrote {Path(args.out).resolve()}")
    else:
        sys.stdout.write(text)
    return 0
