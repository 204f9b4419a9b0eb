"""Bad configuration text, files, overrides and dicts (the YAML reader) raise
ValueError or uavrelay.Error naming the problem, and a good configuration
still loads afterwards.

The errors are those of docs/usage.md, "Python API"."""

import numpy as np
import pytest

import uavrelay

from .common import assert_usable_config, billion_laughs


def _nested_lists(n):
    return "env:\n  grid:\n    cells: " + "[" * n + "]" * n + "\n"


def _nested_maps(n):
    return "env:\n  grid:\n    cells: " + "{a: " * n + "1" + "}" * n + "\n"


def _billion_laughs_extra():
    """The bomb inside an extra section (agent), which is kept as text."""
    lines = ["agent:", '  a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"  a{i}: &a{i} [{refs}]")
    return "\n".join(lines) + "\n"


# (yaml text, words the message must contain)
BAD_YAML = {
    "wrong_type_string": ("env:\n  grid:\n    cells: abc\n", ["env.grid.cells"]),
    "wrong_type_quoted_number": ("env:\n  grid:\n    cells: '8'\n", ["env.grid.cells"]),
    "wrong_type_sequence": ("env:\n  grid:\n    cells: [1, 2]\n", ["env.grid.cells"]),
    "wrong_type_mapping": ("env:\n  area_m: {x: 1}\n", ["env.area_m"]),
    "wrong_type_bool": ("env:\n  grid:\n    cells: true\n", ["env.grid.cells"]),
    "float_for_int": ("env:\n  grid:\n    cells: 8.5\n", ["env.grid.cells"]),
    "unknown_key": ("env:\n  grdi:\n    cells: 8\n", ["env.grdi", "unknown"]),
    "unknown_top_key": ("bogus: 1\n", ["bogus", "unknown"]),
    "huge_float": ("env:\n  area_m: 1e400\n", ["env.area_m"]),
    "huge_negative_float": ("env:\n  area_m: -1e400\n", ["env.area_m"]),
    "huge_int": ("env:\n  grid:\n    cells: %d\n" % 2 ** 70, ["env.grid.cells"]),
    "int64_overflow": ("seed: %d\n" % 2 ** 64, ["seed"]),
    "nan_float": ("env:\n  area_m: .nan\n", ["env.area_m"]),
    "inf_float": ("env:\n  area_m: .inf\n", ["env.area_m"]),
    "negative_cells": ("env:\n  grid:\n    cells: -8\n", ["env.grid.cells"]),
    "zero_cells": ("env:\n  grid:\n    cells: 0\n", ["env.grid.cells"]),
    "huge_cells": ("env:\n  grid:\n    cells: 2000000000\n", ["env.grid.cells"]),
    "deep_lists": (_nested_lists(10_000), ["deep"]),
    "deep_maps": (_nested_maps(10_000), ["deep"]),
    "deep_lists_top": ("[" * 10_000 + "]" * 10_000 + "\n", ["deep"]),
    "billion_laughs": (billion_laughs(), ["a0"]),
    "billion_laughs_extra": (_billion_laughs_extra(), ["agent"]),
    "self_merge": ("env: &e\n  <<: *e\n", ["env"]),
    "undefined_alias": ("env: *nope\n", ["line 1"]),
    "top_level_list": ("- 1\n- 2\n", ["top level"]),
    "top_level_scalar": ("hello\n", ["top level"]),
    "two_documents": ("seed: 1\n---\nseed: 2\n", ["document"]),
    "duplicate_key": ("seed: 1\nseed: 2\n", ["seed", "duplicate"]),
    "stray_comma": (",\n", ["line 1"]),
    "tab_indent": ("env:\n\tgrid: 1\n", ["line 2"]),
    "unclosed_flow": ("env: {grid: {cells: 8\n", ["line"]),
    "binary_junk": (bytes(range(256)).decode("latin-1") * 4, ["config"]),
    "nul_bytes": ("seed: 1\x00\x00\x00\n", ["config"]),
}


@pytest.mark.parametrize("name", sorted(BAD_YAML))
def test_bad_yaml_text(name):
    text, words = BAD_YAML[name]
    with pytest.raises(ValueError) as info:
        uavrelay.config_from_yaml(text)
    message = str(info.value)
    for word in words:
        assert word in message, message
    assert len(message) < 2000
    assert_usable_config()


@pytest.mark.parametrize("name", ["wrong_type_string", "huge_float", "huge_int", "deep_lists",
                                  "billion_laughs", "binary_junk", "unknown_key"])
def test_bad_yaml_file_names_the_file(tmp_path, name):
    text, words = BAD_YAML[name]
    path = tmp_path / f"{name}.yaml"
    path.write_bytes(text.encode("utf-8"))
    with pytest.raises(ValueError) as info:
        uavrelay.load_config(str(path))
    message = str(info.value)
    assert path.name in message, message
    for word in words if name != "binary_junk" else []:
        assert word in message, message
    assert_usable_config()


@pytest.mark.parametrize("data", [b"env:\n  na\xffme: 1\n", b"seed: \xfe\xff\n",
                                  b"\xff\xfe\x00\x00garbage"])
def test_invalid_utf8_file(tmp_path, data):
    path = tmp_path / "utf8.yaml"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="utf8.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


def test_binary_file(tmp_path):
    path = tmp_path / "junk.yaml"
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with pytest.raises(ValueError, match="junk.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


def test_empty_file_is_the_default_config(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_bytes(b"")
    assert uavrelay.load_config(str(path)).to_yaml() == uavrelay.default_config().to_yaml()


@pytest.mark.parametrize("kind", ["directory", "missing"])
def test_config_path_not_a_file(tmp_path, kind):
    path = tmp_path / "conf.yaml"
    if kind == "directory":
        path.mkdir()
    with pytest.raises(uavrelay.Error, match="conf.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


@pytest.mark.parametrize("override, words", [
    ({"env.grid.cells": "abc"}, ["env.grid.cells"]),
    ({"env.grid.cells": 2 ** 70}, ["env.grid.cells"]),
    ({"env.area_m": float("inf")}, ["env.area_m"]),
    ({"env.area_m": float("nan")}, ["env.area_m"]),
    ({"env.nope": 1}, ["env.nope"]),
    ({"env.grid.cells": "[" * 10_000}, ["env.grid.cells"]),
    ({"env.grid.cells": [[1, 2]] * 3}, ["env.grid.cells"]),
    ("env.grid.cells", ["KEY=VALUE"]),
    (["=5"], ["empty key"]),
])
def test_bad_overrides(override, words):
    with pytest.raises(ValueError) as info:
        uavrelay.default_config(overrides=override)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert_usable_config()


@pytest.mark.parametrize("value", [object(), 1 + 2j, {1, 2}, b"8"])
def test_unwritable_override_values(value):
    """A Python value YAML cannot hold is a TypeError naming the key (test_config.py)."""
    with pytest.raises(TypeError, match="env.grid.cells: cannot write a value"):
        uavrelay.default_config(overrides={"env.grid.cells": value})
    with pytest.raises(TypeError, match=r"env.users.count: cannot write"):
        uavrelay.config_from_dict({"env": {"users": {"count": value}}})
    with pytest.raises(TypeError, match=r"agent.dense\[1\]: cannot write"):
        uavrelay.config_from_dict({"agent": {"dense": [8, value]}})
    assert_usable_config()


@pytest.mark.parametrize("d, words", [
    ({"env": {"grid": {"cells": "x"}}}, ["env.grid.cells"]),
    ({"env": {"grid": {"cells": 2 ** 70}}}, ["env.grid.cells"]),
    ({"env": {"area_m": float("nan")}}, ["env.area_m"]),
    ({"env": {"grid": 5}}, ["env.grid"]),
    ({1: 2}, ["1"]),
])
def test_bad_config_dicts(d, words):
    with pytest.raises(ValueError) as info:
        uavrelay.config_from_dict(d)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert_usable_config()


def test_deeply_nested_dict():
    d = inner = {}
    for _ in range(10_000):
        inner["a"] = {}
        inner = inner["a"]
    with pytest.raises((ValueError, RecursionError)):
        uavrelay.config_from_dict({"agent": d})
    assert_usable_config()
