"""What the bad-input tests of several modules share: a good configuration to
check that the library is still usable, non-finite values, the quick preset,
the YAML "billion laughs" bomb and damaged binary files."""
import os
import struct

import uavrelay

GOOD_YAML = "env:\n  grid:\n    cells: 8\n"
NAN, INF = float("nan"), float("inf")
# A small environment for the action and thread-count cases.
ENV_OVERRIDES = {"env.grid.cells": 8, "env.episode.steps": 50, "env.users.count": 3,
                 "env.observation.mode": "raw"}
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def assert_usable_config():
    """A good configuration still loads after a failed one."""
    assert uavrelay.config_from_yaml(GOOD_YAML).get("env.grid.cells") == 8


def quick_yaml():
    """configs/quick.yaml of the repository."""
    return os.path.join(ROOT, "configs", "quick.yaml")


def billion_laughs():
    """Ten levels of ten aliases each: 10^10 strings once expanded."""
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"a{i}: &a{i} [{refs}]")
    lines.append("env: {grid: {cells: *a9}}")
    return "\n".join(lines) + "\n"


def corrupt(data, how):
    """A state file or checkpoint damaged in the named way (the magic, version and
    size fields are those of every binary file of the library)."""
    data = bytearray(data)
    if how == "empty":
        return b""
    if how == "truncated_header":
        return bytes(data[:6])
    if how == "truncated":
        return bytes(data[: len(data) // 2])
    if how == "truncated_last_byte":
        return bytes(data[:-1])
    if how == "flipped_magic":
        data[0] ^= 0xFF
    elif how == "flipped_middle":
        data[len(data) // 2] ^= 0x55
    elif how == "flipped_size":
        data[12:20] = struct.pack("<q", 2 ** 62)
    elif how == "version":
        data[8:12] = struct.pack("<I", 999)
    elif how == "trailing":
        data += b"junk"
    elif how == "text":
        return b"hello, I am not a state file\n"
    return bytes(data)
