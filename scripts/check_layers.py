#!/usr/bin/env python3
"""Checks the module layering of the C++ sources from their #include lines.

The modules, lowest first (README, "Where things are"):

    io -> terrain -> radio -> coverage -> pca -> config -> env -> replay -> rl

below them the base files at the top of cpp/include/uavrelay/ and cpp/src/
(error, version, thread_limits, runtime), which every module may include
and which include no module. A file of a module (cpp/include/uavrelay/<m>/,
cpp/src/<m>/, bindings/<m>/, tests/cpp/<m>/) may include its own module and
lower ones, never a higher one. Besides:

* an installed header (cpp/include/uavrelay/...) includes only installed
  headers (``"uavrelay/..."``) and system headers, and never LibTorch;
* only cpp/src/rl/ (and the tests and benchmarks of the agents) include
  LibTorch.

Usage: check_layers.py [--root DIR]. Prints every violation with its file and
line and exits 1 when there is one.
"""
from __future__ import annotations

import argparse
import os
import re
import sys

LAYERS = ("io", "terrain", "radio", "coverage", "pca", "config", "env", "replay", "rl")
RANK = {m: i for i, m in enumerate(LAYERS)}
BASE = -1
# Where each tree's files name their module by their first folder.
TREES = ("cpp/include/uavrelay", "cpp/src", "bindings", "tests/cpp")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
TORCH = re.compile(r"^(torch|ATen|c10)/")


def module_of(tree, rel_parts):
    """The layer rank of a file given its tree and its path parts below it, or
    None for a file outside the layers: the top of bindings/ (the module's
    glue) and of tests/cpp/ (shared test helpers) include every layer."""
    if len(rel_parts) == 1:
        return BASE if tree in ("cpp/include/uavrelay", "cpp/src") else None
    return RANK.get(rel_parts[0])


def included_rank(spelling):
    """The layer rank a quoted include names: "uavrelay/<m>/x.hpp" (installed),
    "uavrelay/x.hpp" (base), or "<m>/x.hpp" (a module's internal header)."""
    parts = spelling.split("/")
    if parts[0] == "uavrelay":
        parts = parts[1:]
        if len(parts) == 1:
            return BASE
    if len(parts) >= 2 and parts[0] in RANK:
        return RANK[parts[0]]
    return None


def name(rank):
    return "base" if rank == BASE else LAYERS[rank]


def check_file(root, tree, path):
    rel = os.path.relpath(path, os.path.join(root, tree))
    parts = rel.split(os.sep)
    rank = module_of(tree, parts)
    installed = tree == "cpp/include/uavrelay"
    problems = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            kind, spelling = m.groups()
            where = f"{os.path.join(tree, rel)}:{lineno}"
            agents = parts[0] == "rl" and tree in ("cpp/src", "tests/cpp")
            if TORCH.match(spelling) and not agents:
                problems.append(f"{where}: includes LibTorch <{spelling}> outside cpp/src/rl")
                continue
            if kind == "<":
                continue
            if installed and not spelling.startswith("uavrelay/"):
                problems.append(f"{where}: installed header includes \"{spelling}\", which is "
                                f"not installed")
                continue
            target = included_rank(spelling)
            if rank is None or target is None:
                continue
            if target > rank:
                problems.append(f"{where}: {name(rank)} includes \"{spelling}\" of the higher "
                                f"layer {name(target)} (order: {' -> '.join(LAYERS)})")
    return problems


def check(root):
    problems = []
    for tree in TREES:
        top = os.path.join(root, tree)
        for dirpath, _, files in os.walk(top):
            for fn in sorted(files):
                if fn.endswith((".hpp", ".cpp", ".h", ".hpp.in")):
                    problems += check_file(root, tree, os.path.join(dirpath, fn))
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                    help="repository root (default: this script's)")
    args = ap.parse_args(argv)
    problems = check(args.root)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} violation(s)", file=sys.stderr)
        return 1
    print("check_layers: the includes follow " + " -> ".join(LAYERS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
