"""How a configuration crosses to Python: Config.to_dict / get, agent_defaults,
agent_options and train_options are plain data built in C++ from the field
lists (no YAML text on the way), equal in value and type to what PyYAML reads
from to_yaml(); dicts and dict overrides of every Python type read as the same
data in YAML would; and none of it imports PyYAML."""
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

import uavrelay

CONFIGS = sorted((pathlib.Path(__file__).resolve().parents[2] / "configs").glob("*.yaml"))


def typed(x):
    """x with every scalar paired with its type, so 1 != 1.0 != True (and nan == nan)."""
    if isinstance(x, dict):
        return ("dict", [(k, typed(v)) for k, v in x.items()])
    if isinstance(x, list):
        return ("list", [typed(v) for v in x])
    if isinstance(x, float) and math.isnan(x):
        return ("float", "nan")
    return (type(x).__name__, x)


def key_paths(d, prefix=""):
    """Every dotted path of a nested dict, sections and leaves."""
    for k, v in d.items():
        path = prefix + k
        yield path
        if isinstance(v, dict):
            yield from key_paths(v, path + ".")


def odd_config():
    """Every kind of value: sections, big and tiny floats, strings that read as
    numbers, bools or null, unicode, an unsigned 64-bit seed."""
    return uavrelay.config_from_dict({
        "seed": 2 ** 62, "env": {"area_m": 12345.678901234567, "terrain": {
            "dem_path": "1e5", "forest_path": "caf\u00e9 / x: y", "center": [-97.1, 33]}},
        "env.reward.c2": 1e-300, "env.reward.backhaul_min_dbm": -95.5,
        "agent": {"actor_lr": 1e-5, "critic_lr": 1e5, "dense": (8, 4), "observation": "raw",
                  "etd3": {"per": False, "seed": 2 ** 64 - 1, "warmup_start": "env"}},
        "train": {"episodes": 7}})


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_to_dict_is_what_pyyaml_reads_from_to_yaml(path):
    c = uavrelay.load_config(path)
    assert typed(c.to_dict()) == typed(yaml.safe_load(c.to_yaml()))
    assert list(c.to_dict()) == list(yaml.safe_load(c.to_yaml()))  # the same order
    assert uavrelay.config_from_dict(c.to_dict()) == c


def test_to_dict_and_get_of_every_kind_of_value():
    assert len(CONFIGS) >= 4
    c = odd_config()
    expected = yaml.safe_load(c.to_yaml())
    assert typed(c.to_dict()) == typed(expected)
    assert set(expected) == {"seed", "env", "agent", "train"}
    paths = list(key_paths(expected))
    assert set(uavrelay.config_keys()) < set(paths) and "agent.etd3.seed" in paths
    for path in paths:
        want = expected
        for part in path.split("."):
            want = want[part]
        assert typed(c.get(path)) == typed(want), path
    # Doubles keep their bits, ints stay ints.
    assert c.get("agent.actor_lr") == 1e-05 and type(c.get("agent.actor_lr")) is float
    assert c.get("env.area_m") == 12345.678901234567
    assert c.get("env.reward.c2") == 1e-300
    assert c.get("agent.etd3.seed") == 2 ** 64 - 1 and c.get("seed") == 2 ** 62
    assert type(c.get("env.grid.cells")) is int and type(c.get("env.terrain.relief_m")) is float
    assert c.get("env.terrain.dem_path") == "1e5"
    assert c.get("agent.dense") == [8, 4]
    assert uavrelay.config_from_dict(c.to_dict()) == c
    with pytest.raises(KeyError, match="env.grid.cells.x: no such key"):
        c.get("env.grid.cells.x")
    with pytest.raises(KeyError, match="agent.etd3.tau"):
        c.get("agent.etd3.tau")


@pytest.mark.parametrize("key,value,text", [
    ("seed", 7, "7"),
    ("seed", np.int64(7), "7"),
    ("env.area_m", 1e-5, "1.0e-05"),
    ("env.area_m", np.float32(0.5), "0.5"),
    ("env.area_m", 30000, "30000"),
    ("env.pca.fit_while_acting", True, "true"),
    ("env.pca.fit_while_acting", np.bool_(True), "true"),
    ("env.pca.variance", None, "null"),
    ("env.terrain.dem_path", "123", "'123'"),
    ("env.terrain.dem_path", "yes", "'yes'"),
    ("env.terrain.dem_path", pathlib.Path("/d/x.tif"), "/d/x.tif"),
    ("env.terrain.forest_classes", [3, 4], "[3, 4]"),
    ("env.terrain.forest_classes", (3, 4), "[3, 4]"),
    ("env.terrain.forest_classes", np.array([3, 4]), "[3, 4]"),
    ("env.terrain.forest_classes", [], "[]"),
    ("env.terrain.center", np.array([1.5, -2.0]), "[1.5, -2.0]"),
    ("env.users", {"count": 3, "height_m": 2}, "{count: 3, height_m: 2}"),
    ("agent.td3.actor_lr", 5e-4, "5e-4"),
    ("agent", {"etd3": {"per": False}, "dense": [8]}, "{etd3: {per: false}, dense: [8]}"),
    ("train.episodes", 3, "3"),
])
def test_dict_overrides_of_each_type_read_as_the_yaml_text(key, value, text):
    by_dict = uavrelay.default_config({key: value})
    assert by_dict == uavrelay.default_config([f"{key}={text}"])
    assert by_dict == uavrelay.Config({key: value})
    assert by_dict == uavrelay.Config().with_overrides({key: value})
    assert by_dict == uavrelay.config_from_dict({}, overrides={key: value})
    assert by_dict == uavrelay.config_from_dict({key: value})
    assert by_dict == uavrelay.config_from_yaml("", overrides={key: value})


def test_options_dicts_come_from_the_field_lists():
    for algorithm in uavrelay._core.agent_algorithms():
        d = uavrelay.agent_defaults(algorithm)
        assert list(d) == ["algorithm", *uavrelay._core.agent_option_keys()]
        assert d["algorithm"] == algorithm
    c = odd_config()
    etd3 = uavrelay.agent_options(c, "etd3")
    assert typed(etd3["actor_lr"]) == ("float", 1e-5) and etd3["seed"] == 2 ** 64 - 1
    assert etd3["dense"] == [8, 4] and etd3["per"] is False
    assert uavrelay.agent_options(c, "td3")["seed"] == 0
    train = uavrelay.train_options(c)
    assert train["episodes"] == 7 and type(train["eval_every"]) is int


def test_messages_of_dicts_name_the_key():
    with pytest.raises(ValueError, match=r"^env\.users\.count: expected an integer, got 'abc'$"):
        uavrelay.config_from_dict({"env": {"users": {"count": "abc"}}})
    with pytest.raises(ValueError, match=r"^env\.users\.count: expected an integer, got the "
                                         r"string '5' \(in override 'env\.users\.count=\"5\"'\)$"):
        uavrelay.default_config({"env.users.count": "5"})
    with pytest.raises(ValueError, match=f"^seed: integer out of range, got {2 ** 71}$"):
        uavrelay.config_from_dict({"seed": 2 ** 71})
    with pytest.raises(ValueError, match=r"^agent\.etd3\.seed: integer out of range"):
        uavrelay.config_from_dict({"agent": {"etd3": {"seed": 2 ** 64}}})
    with pytest.raises(TypeError, match=r"^agent\.dense\[1\]: cannot write a value of type "
                                        r"complex into a configuration$"):
        uavrelay.config_from_dict({"agent": {"dense": [8, 1j]}})
    deep = {}
    inner = deep
    for _ in range(200):
        inner["a"] = {}
        inner = inner["a"]
    with pytest.raises(ValueError, match="data nested deeper than 100 levels"):
        uavrelay.default_config({"agent": deep})


def test_crossing_to_python_does_not_import_pyyaml():
    code = """if True:
        import sys
        import uavrelay
        c = uavrelay.default_config({"env.grid.cells": 32, "agent.td3.actor_lr": 1e-4})
        c = uavrelay.config_from_dict(c.to_dict(), overrides=["seed=3"])
        assert c.get("env.grid.cells") == 32 and c.get("agent") == {"td3": {"actor_lr": 1e-4}}
        uavrelay.Config.get(c, "env.pca")
        c.with_overrides({"train.episodes": 5})
        uavrelay.agent_options(c, "etd3"), uavrelay.agent_defaults("td3")
        uavrelay.train_options(c)
        uavrelay.config_from_yaml(c.to_yaml())
        assert "yaml" not in sys.modules, "PyYAML was imported"
        print("ok")
    """
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ))
    assert r.returncode == 0 and r.stdout == "ok\n", r.stderr
