"""uavrelay.Config and load_config / default_config / config_from_yaml /
config_from_dict: Table 2 defaults, every key from YAML, dicts and
overrides, the messages of bad input, adversarial YAML, the YAML round trip
and the shipped configs/*.yaml."""
import copy
import math
import os
import pathlib
import pickle

import pytest
import yaml

import uavrelay

# A valid value other than the default for every key (with a companion key
# where the value needs one).
VALUES = {
    "seed": 42,
    "env.area_m": 10000.5,
    "env.grid.cells": 32,
    "env.terrain.source": "file",
    "env.terrain.relief_m": 120.0,
    "env.terrain.forest_fraction": 0.5,
    "env.terrain.seed": 7,
    "env.terrain.dem_path": "/data/srtm.tif",
    "env.terrain.forest_path": "forest 1.tif",
    "env.terrain.forest_classes": [1, 2, 5],
    "env.terrain.forest_resampling": "nearest",
    "env.terrain.center": [-97.5, 33.25],
    "env.terrain.center_is_lonlat": False,
    "env.terrain.pool_size": 4,
    "env.terrain.split": "heldout",
    "env.terrain.heldout_fraction": 0.25,
    "env.radio.carrier_hz": 3.5e9,
    "env.radio.diffraction": "deygout",
    "env.radio.earth_k": 1.0,
    "env.radio.forest_loss_db": 3.0,
    "env.radio.canopy_height_m": 15.0,
    "env.users.count": 3,
    "env.users.height_m": 2.0,
    "env.users.max_spread_m": 5000.0,
    "env.users.min_count": 5,
    "env.users.min_spread_m": 2500.0,
    "env.users.layout": "clustered",
    "env.users.clusters": 2,
    "env.users.cluster_radius_m": 300.0,
    "env.users.mobility": "random_walk",
    "env.users.speed_m_per_step": 12.5,
    "env.users.min_speed_m_s": 0.5,
    "env.users.max_speed_m_s": 15.0,
    "env.users.pause_s": 30.0,
    "env.users.gauss_markov_alpha": 0.5,
    "env.users.gauss_markov_speed_std_m_s": 2.0,
    "env.users.gauss_markov_direction_std_rad": 0.25,
    "env.bs.height_m": 25.0,
    "env.bs.power_dbm": 40.0,
    "env.bs.placement": "edge",
    "env.bs.edge_margin_m": 500.0,
    "env.uavs.count": 2,
    "env.uavs.power_dbm": 30.0,
    "env.uavs.min_height_m": 20.0,
    "env.uavs.max_height_m": 250.0,
    "env.uavs.start": "random",
    "env.uavs.start_height_m": 50.0,
    "env.uavs.min_separation_m": 250.0,
    "env.movement.max_horizontal_m": 800.0,
    "env.movement.max_vertical_m": 10.0,
    "env.action.base": "oracle_hint",
    "env.action.residual_scale": 0.25,
    "env.episode.steps": 50,
    "env.episode.step_duration_s": 25.0,
    "env.scenario.redraw": "per_episode",
    "env.scenario.split": "train",
    "env.reward.c1": 0.5,
    "env.reward.c2": -2.0,
    "env.reward.c3": 3.0,
    "env.reward.r2": "printed",
    "env.reward.r1": "step",
    "env.reward.r3": "within_oracle",
    "env.reward.oracle_margin_db": 2.0,
    "env.reward.backhaul_min_dbm": -80.0,
    "env.reward.backhaul_penalty": 4.0,
    "env.reward.separation_penalty": 3.0,
    "env.observation.mode": "raw",
    "env.observation.min_dbm": -120.0,
    "env.observation.max_dbm": -30.0,
    "env.observation.coverage_threshold_dbm": -95.0,
    "env.observation.channels": ["coverage", "users", "terrain"],
    "env.observation.centered": True,
    "env.observation.vector": "relative",
    "env.observation.vector_history": 2,
    "env.observation.user_noise_m": 200.0,
    "env.observation.user_noise_redraw": "per_step",
    "env.observation.oracle_hint": True,
    "env.observation.oracle_hint_lead": 1.0,
    "env.observation.oracle_hint_search": "reachable",
    "env.observation.oracle_hint_moves": 7,
    "env.observation.oracle_hint_samples": 4,
    "env.observation.oracle_hint_spread_m": 100.0,
    "env.observation.oracle_hint_margin_db": 2.0,
    "env.observation.oracle_hint_ties": "nearest",
    "env.observation.oracle_hint_tie_hits": 2,
    "env.pca.mode": "maps",
    "env.pca.n_components": 5,
    "env.pca.fraction": 0.25,
    "env.pca.variance": 0.9,
    "env.pca.stack_depth": 2,
    "env.pca.fit_batch_maps": 10,
    "env.pca.warmup_maps": 5,
    "env.pca.fit_while_acting": True,
}
COMPANIONS = {"env.terrain.source": {"env.terrain.dem_path": "dem.tif"},
              "env.observation.channels": {"env.observation.mode": "raw"},
              "env.observation.centered": {"env.observation.mode": "raw"},
              "env.action.base": {"env.observation.oracle_hint": True},
              "env.action.residual_scale": {"env.action.base": "oracle_hint",
                                            "env.observation.oracle_hint": True},
              "env.observation.oracle_hint_lead": {"env.observation.oracle_hint": True},
              "env.observation.oracle_hint_search": {"env.observation.oracle_hint": True}}


def nested(path, value):
    d = value
    for part in reversed(path.split(".")):
        d = {part: d}
    return d


def message(excinfo):
    return str(excinfo.value)


@pytest.fixture
def configs_dir(repo_root):
    return pathlib.Path(repo_root) / "configs"


def test_defaults_are_table_2():
    c = uavrelay.default_config()
    assert c.get("env.users.count") == 15
    assert c.get("env.users.height_m") == 1.5
    assert c.get("env.users.max_spread_m") == 10000.0
    assert c.get("env.bs.height_m") == 10.0
    assert c.get("env.bs.power_dbm") == 36.98
    assert c.get("env.uavs.power_dbm") == 36.98
    assert c.get("env.uavs.count") == 1
    assert (c.get("env.uavs.min_height_m"), c.get("env.uavs.max_height_m")) == (10.0, 300.0)
    assert c.get("env.area_m") == 28000.0
    assert c.get("env.pca.variance") == 0.995
    assert c.get("env.pca.n_components") is None
    assert c.seed == 0
    assert c == uavrelay.Config() == uavrelay.Config.from_any(None)
    assert c == uavrelay.config_from_yaml("") == uavrelay.config_from_dict({})
    assert c.extra_sections == {}


def test_every_key_is_settable_from_yaml_dicts_and_overrides():
    keys = uavrelay.config_keys()
    assert set(keys) == set(VALUES)
    default = uavrelay.default_config().to_dict()
    for key in keys:
        value = VALUES[key]
        extra = COMPANIONS.get(key, {})
        overrides = {key: value, **extra}
        by_override = uavrelay.default_config(overrides)
        assert by_override.get(key) == value, key
        assert by_override != uavrelay.default_config()
        by_list = uavrelay.default_config([f"{k}={yaml.safe_dump(v, default_flow_style=True)}"
                                           .replace("\n...\n", "").strip()
                                           for k, v in overrides.items()])
        assert by_list == by_override, key
        d = nested(key, value)
        for k, v in extra.items():
            *sections, leaf = k.split(".")
            node = d
            for part in sections:
                node = node.setdefault(part, {})
            node[leaf] = v
        assert uavrelay.config_from_dict(d) == by_override, key
        assert uavrelay.config_from_yaml(yaml.safe_dump(d)) == by_override, key
        # Only the key (and its companion, and the PCA selection) changed.
        resolved = by_override.to_dict()
        changed = {k for k in keys if _get(resolved, k) != _get(default, k)}
        assert changed - {"env.pca.variance"} == {key, *extra} - {"env.pca.variance"}, key


def _get(d, key):
    for part in key.split("."):
        d = d[part]
    return d


def test_key_paths_scripts_rely_on():
    c = uavrelay.default_config({"seed": 9, "env.grid.cells": 24, "env.users.count": 4,
                                 "env.uavs.count": 2, "env.episode.steps": 30,
                                 "env.observation.mode": "pca"})
    assert c.seed == 9 and c.get("seed") == 9
    assert c.get("env.grid.cells") == 24
    assert c.get("env.users.count") == 4
    assert c.get("env.uavs.count") == 2
    assert c.get("env.episode.steps") == 30
    assert c.get("env.observation.mode") == "pca"
    for mode in ("raw", "pca", "pca_stack"):
        assert uavrelay.default_config({"env.observation.mode": mode}).get(
            "env.observation.mode") == mode


def test_exact_message_names_the_key_path():
    with pytest.raises(ValueError) as e:
        uavrelay.default_config({"env.users.count": 0})
    assert message(e) == "env.users.count: must be >= 1, got 0"
    with pytest.raises(ValueError) as e:
        uavrelay.config_from_yaml("env:\n  users:\n    count: 0\n")
    assert message(e) == "env.users.count: must be >= 1, got 0"
    with pytest.raises(ValueError) as e:
        uavrelay.config_from_dict({"env": {"users": {"count": 0}}})
    assert message(e) == "env.users.count: must be >= 1, got 0"


def test_unknown_keys_name_the_full_path_and_suggest():
    with pytest.raises(ValueError, match=r"^env\.grid\.celss: unknown key \(did you mean "
                                         r"env\.grid\.cells\?\)"):
        uavrelay.config_from_yaml("env:\n  grid:\n    celss: 8\n", "x.yaml")
    with pytest.raises(ValueError, match=r"\(x\.yaml, line 3, column 5\)$"):
        uavrelay.config_from_yaml("env:\n  grid:\n    celss: 8\n", "x.yaml")
    with pytest.raises(ValueError, match=r"^env\.grid\.celss: unknown key \(did you mean "
                                         r"env\.grid\.cells\?\) \(in override"):
        uavrelay.default_config({"env.grid.celss": 8})
    with pytest.raises(ValueError, match=r"^env\.cells: unknown key \(did you mean "
                                         r"env\.grid\.cells\?\)"):
        uavrelay.config_from_dict({"env": {"cells": 8}})
    with pytest.raises(ValueError, match=r"^agnet: unknown key \(did you mean agent\?\)"):
        uavrelay.config_from_dict({"agnet": {}})
    with pytest.raises(ValueError, match=r"^foo\.bar: unknown key \(in override 'foo\.bar=1'\)$"):
        uavrelay.default_config(["foo.bar=1"])
    with pytest.raises(KeyError, match="env.grid.celss"):
        uavrelay.default_config().get("env.grid.celss")


@pytest.mark.parametrize("key,value,expected", [
    ("env.users.count", "abc", "env.users.count: expected an integer, got 'abc'"),
    ("env.users.count", 1.5, "env.users.count: expected an integer, got '1.5'"),
    ("env.users.count", 15.0, "env.users.count: expected an integer, got '15.0'"),
    ("env.users.count", [1, 2], "env.users.count: expected an integer, got a sequence"),
    ("env.users.count", "5", "env.users.count: expected an integer, got the string '5'"),
    ("env.users.count", True, "env.users.count: expected an integer, got 'true'"),
    ("env.users.count", None, "env.users.count: expected an integer, got null"),
    ("env.area_m", "big", "env.area_m: expected a number, got 'big'"),
    ("env.area_m", {"a": 1}, "env.area_m: expected a number, got a mapping"),
    ("env.radio.diffraction", ["x"], "env.radio.diffraction: expected a string, got a sequence"),
    ("env.pca.fit_while_acting", 1, "env.pca.fit_while_acting: expected true or false, got '1'"),
    ("env.terrain.center", [1.0], "env.terrain.center: expected null or a sequence of 2 numbers"),
    ("env.terrain.forest_classes", [1, 2.5],
     "env.terrain.forest_classes[1]: expected an integer, got '2.5'"),
    ("env.users", 3, "env.users: expected a mapping, got '3'"),
])
def test_wrong_types(key, value, expected):
    with pytest.raises(ValueError) as e:
        uavrelay.default_config({key: value})
    assert message(e).startswith(expected)
    with pytest.raises(ValueError) as e:
        uavrelay.config_from_dict(nested(key, value))
    assert message(e).startswith(expected)


@pytest.mark.parametrize("overrides,expected", [
    ({"env.reward.c1": float("nan")}, "env.reward.c1: must be finite, got nan"),
    ({"env.reward.c3": float("-inf")}, "env.reward.c3: must be finite, got -inf"),
    ({"env.area_m": float("1e400")}, "env.area_m: must be finite, got inf"),
    ({"env.uavs.min_height_m": 300, "env.uavs.max_height_m": 10},
     "env.uavs.min_height_m: must be <= env.uavs.max_height_m (10), got 300"),
    ({"env.observation.min_dbm": -40, "env.observation.max_dbm": -150},
     "env.observation.min_dbm: must be < env.observation.max_dbm (-150), got -40"),
    ({"env.uavs.start_height_m": 500}, "env.uavs.start_height_m: must be in "
                                       "[env.uavs.min_height_m, env.uavs.max_height_m] = "
                                       "[10, 300], got 500"),
    ({"env.users.height_m": -1}, "env.users.height_m: must be >= 0, got -1"),
    ({"env.uavs.count": -2}, "env.uavs.count: must be >= 1, got -2"),
    ({"env.users.count": 10001}, "env.users.count: must be <= 10000, got 10001"),
    ({"env.grid.cells": 0}, "env.grid.cells: must be >= 2, got 0"),
    ({"env.grid.cells": 5000}, "env.grid.cells: must be <= 4096, got 5000"),
    ({"env.area_m": 0}, "env.area_m: must be > 0, got 0"),
    ({"env.radio.carrier_hz": -1}, "env.radio.carrier_hz: must be > 0, got -1"),
    ({"env.terrain.forest_fraction": 1.5}, "env.terrain.forest_fraction: must be <= 1, got 1.5"),
    ({"env.episode.steps": 0}, "env.episode.steps: must be >= 1, got 0"),
    ({"env.terrain.source": "file"},
     "env.terrain.dem_path: required when env.terrain.source is 'file'"),
    ({"env.observation.mode": "image"},
     "env.observation.mode: must be one of raw, pca, pca_stack; got 'image'"),
    ({"env.reward.r2": "x"}, "env.reward.r2: must be one of signed, printed; got 'x'"),
    ({"env.users.mobility": "x"},
     "env.users.mobility: must be one of static, random_walk, random_waypoint, gauss_markov; "
     "got 'x'"),
    ({"env.uavs.start": "x"}, "env.uavs.start: must be one of above_bs, random; got 'x'"),
    ({"env.scenario.redraw": "x"},
     "env.scenario.redraw: must be one of per_episode, per_run; got 'x'"),
    ({"env.terrain.source": "x"}, "env.terrain.source: must be one of synthetic, file; got 'x'"),
    ({"env.radio.diffraction": "x"}, "env.radio.diffraction: must be one of none, single"),
    ({"env.pca.mode": "x"}, "env.pca.mode: must be"),
    ({"env.pca.n_components": 4, "env.pca.fraction": 0.1},
     "env.pca: set at most one of n_components, fraction, variance; got n_components=4, "
     "fraction=0.1"),
    ({"env.pca.n_components": 65}, "env.pca.n_components: must be in [1, 64]"),
    ({"env.pca.warmup_maps": 0},
     "env.pca.warmup_maps: must be >= 1 when env.observation.mode is 'pca_stack', got 0"),
    ({"env.users.count": 99999999999999999999},
     "env.users.count: integer out of range, got 99999999999999999999"),
    ({"seed": -1}, "seed: must be >= 0, got -1"),
])
def test_impossible_values(overrides, expected):
    with pytest.raises(ValueError) as e:
        uavrelay.default_config(overrides)
    assert message(e).startswith(expected)


def test_huge_numbers_in_yaml_text():
    with pytest.raises(ValueError, match=r"^env\.area_m: number out of range, got 1e400"):
        uavrelay.config_from_yaml("env: {area_m: 1e400}")
    with pytest.raises(ValueError, match=r"^env\.users\.count: integer out of range"):
        uavrelay.config_from_yaml("env: {users: {count: 99999999999999999999}}")
    with pytest.raises(ValueError, match=r"^env\.users\.count: expected an integer, got '1e400'"):
        uavrelay.config_from_yaml("env: {users: {count: 1e400}}")
    with pytest.raises(ValueError, match=r"^env\.reward\.c1: must be finite, got nan$"):
        uavrelay.config_from_yaml("env: {reward: {c1: .nan}}")


def test_pca_selection_rule():
    c = uavrelay.default_config({"env.pca.n_components": 8})
    assert c.get("env.pca.n_components") == 8 and c.get("env.pca.variance") is None
    c = c.with_overrides({"env.pca.fraction": 0.2})  # a later layer replaces the choice
    assert c.get("env.pca.fraction") == 0.2 and c.get("env.pca.n_components") is None
    c = uavrelay.default_config({"env.pca.variance": None})
    assert c.to_dict()["env"]["pca"]["variance"] is None
    with pytest.raises(ValueError, match="set at most one"):
        uavrelay.config_from_yaml("env: {pca: {n_components: 8, variance: 0.99}}")


def test_overrides_forms_and_errors():
    base = uavrelay.default_config()
    assert base.with_overrides({"env.grid.cells": 64}) == base.with_overrides(["env.grid.cells=64"])
    assert base.with_overrides("env.grid.cells=48").get("env.grid.cells") == 48
    assert base.with_overrides(("seed=3",)).seed == 3
    assert base.with_overrides({}) == base and base.with_overrides(None) == base
    assert base.get("env.grid.cells") == 64  # with_overrides returns a new Config
    assert base.with_overrides({"env.terrain.center": (1.0, 2.0),
                                "env.terrain.center_is_lonlat": True}).get(
        "env.terrain.center") == [1.0, 2.0]
    assert base.with_overrides({"env.terrain.dem_path": pathlib.Path("/d/x.tif")}).get(
        "env.terrain.dem_path") == "/d/x.tif"
    np = pytest.importorskip("numpy")
    assert base.with_overrides({"env.grid.cells": np.int64(20)}).get("env.grid.cells") == 20
    with pytest.raises(ValueError, match=r"^override 'abc': expected KEY=VALUE$"):
        base.with_overrides(["abc"])
    with pytest.raises(ValueError, match=r"^override 'env\.grid\.cells=\[1': cannot parse"):
        base.with_overrides(["env.grid.cells=[1"])
    with pytest.raises(TypeError, match="overrides"):
        base.with_overrides(5)
    with pytest.raises(TypeError, match="overrides"):
        base.with_overrides([1])
    with pytest.raises(TypeError, match="overrides"):
        base.with_overrides({1: 2})
    with pytest.raises(TypeError, match="cannot write a value of type object"):
        base.with_overrides({"seed": object()})


def test_extra_sections():
    c = uavrelay.config_from_dict({"agent": {"td3": {"actor_lr": 1e-3}, "observation": "raw"},
                                   "train": {"episodes": 500}})
    assert c.get("agent.td3.actor_lr") == 1e-3
    assert c.get("agent.observation") == "raw"
    assert c.get("train") == {"episodes": 500}
    assert c.extra_sections == {"agent": {"td3": {"actor_lr": 1e-3}, "observation": "raw"},
                                "train": {"episodes": 500}}
    c2 = c.with_overrides({"agent.td3.actor_lr": 5e-4, "train.eval_every": 3})
    assert c2.get("agent.td3.actor_lr") == 5e-4 and c2.get("train.eval_every") == 3
    assert c.get("agent.td3.actor_lr") == 1e-3
    assert uavrelay.default_config(["agent.gamma=5e-1"]).get("agent.gamma") == 0.5  # a float
    # The sections' keys and types are checked as env's are.
    with pytest.raises(ValueError, match=r"^agent\.observation\.x: unknown key"):
        c.with_overrides({"agent.observation.x": 1})
    with pytest.raises(ValueError, match=r"^agent\.lr: unknown key \(did you mean agent\.per\?\)"):
        uavrelay.default_config(["agent.lr=5e-4"])
    with pytest.raises(ValueError, match=r"^train\.episodes: expected an integer, got 'x' "
                                         r"\(a\.yaml, line 2, column 3\)"):
        uavrelay.config_from_yaml("train:\n  episodes: x\n", "a.yaml")
    with pytest.raises(ValueError, match=r"^experiment: unknown key"):
        uavrelay.config_from_dict({"experiment": {"runs": 3}})


def test_adversarial_yaml(tmp_path):
    with pytest.raises(ValueError, match="expected a mapping at the top level, got a sequence"):
        uavrelay.config_from_yaml("- 1\n- 2\n")
    with pytest.raises(ValueError, match=r"^bad\.yaml: YAML syntax error at line 1, column"):
        uavrelay.config_from_yaml("env: {grid: [1, 2}\n", "bad.yaml")
    with pytest.raises(ValueError, match="YAML syntax error"):
        uavrelay.config_from_yaml(",")  # yaml-cpp alone never returns on this
    # Binary junk, as text and as a file.
    junk = bytes(range(256)) * 4
    with pytest.raises(ValueError):
        uavrelay.config_from_yaml(junk.decode("latin-1"))
    path = tmp_path / "junk.yaml"
    path.write_bytes(junk)
    with pytest.raises(ValueError):
        uavrelay.load_config(path)
    path.write_bytes(b"env:\n  terrain:\n    dem_path: \xff\xfe\n")
    with pytest.raises(ValueError, match=r"dem_path: expected valid UTF-8, got '\\xff\\xfe'"):
        uavrelay.load_config(path)
    # Deep nesting, 1000 levels: block, flow, in an extra section, as a dict.
    block = "".join(" " * (2 * i) + "a:\n" for i in range(1000))
    with pytest.raises(ValueError):
        uavrelay.config_from_yaml(block)
    with pytest.raises(ValueError, match="nesting too deep"):
        uavrelay.config_from_yaml("agent: " + "[" * 1000 + "]" * 1000)
    with pytest.raises(ValueError, match="agent: nesting deeper than 64 levels"):
        uavrelay.config_from_yaml("agent: " + "{a: " * 100 + "1" + "}" * 100)
    deep = {}
    d = deep
    for _ in range(1000):
        d["a"] = {}
        d = d["a"]
    with pytest.raises((ValueError, RecursionError)):
        uavrelay.config_from_dict({"agent": deep})
    # Anchors and aliases resolve; a self-reference and an alias bomb are errors.
    c = uavrelay.config_from_yaml(
        "env:\n  movement: {max_horizontal_m: &h 700, max_vertical_m: *h}\n"
        "  users:\n    <<: {count: 4, height_m: 3}\n    height_m: 5\n")
    assert c.get("env.movement.max_vertical_m") == 700.0
    assert (c.get("env.users.count"), c.get("env.users.height_m")) == (4, 5.0)
    with pytest.raises(ValueError, match="agent: nesting deeper than 64 levels"):
        uavrelay.config_from_yaml("agent: &a [*a]\n")
    bomb = "agent:\n  l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"  l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]\n" for i in range(1, 9))
    with pytest.raises(ValueError, match="more than 100000 YAML nodes"):
        uavrelay.config_from_yaml(bomb)
    # Huge integers.
    with pytest.raises(ValueError, match="integer out of range"):
        uavrelay.config_from_yaml("seed: 99999999999999999999")


def test_round_trip():
    c = uavrelay.default_config({
        "seed": 123456789012, "env.area_m": 12345.678901234567, "env.terrain.center": [-97.1, 33],
        "env.terrain.dem_path": "123", "env.reward.backhaul_min_dbm": -95.5,
        "env.pca.fraction": 0.22, "agent": {"td3": {"actor_lr": 0.001}, "warmup_start": "env"}})
    text = c.to_yaml()
    assert uavrelay.config_from_yaml(text) == c
    assert uavrelay.config_from_dict(c.to_dict()) == c
    assert uavrelay.config_from_dict(yaml.safe_load(text)) == c
    assert c.to_dict()["env"]["terrain"]["dem_path"] == "123"
    assert uavrelay.config_from_yaml(uavrelay.default_config().to_yaml()) == uavrelay.Config()
    d = uavrelay.default_config().to_dict()
    assert d["env"]["pca"]["n_components"] is None
    assert isinstance(d["env"]["area_m"], float) and isinstance(d["env"]["grid"]["cells"], int)
    assert set(d) == {"seed", "env"}
    # Strings that look like numbers, bools or null stay strings both ways.
    for text in ("1e5", ".5", "y", "yes", "null", "~", "x: y", "-1", "true"):
        c = uavrelay.config_from_dict({"env": {"terrain": {"dem_path": text}}})
        assert c.get("env.terrain.dem_path") == text
        assert uavrelay.config_from_dict(c.to_dict()) == c
        assert uavrelay.config_from_yaml(c.to_yaml()) == c
    odd = {"agent": {"actor_lr": 1e5, "critic_lr": 1e-5, "dense": [2, 3], "etd3": {"per": True}}}
    c = uavrelay.config_from_dict(odd)
    assert c.get("agent") == odd["agent"]
    assert uavrelay.config_from_dict(c.to_dict()) == c
    assert uavrelay.config_from_yaml(c.to_yaml()) == c


def test_python_object_protocol():
    c = uavrelay.default_config({"seed": 4})
    assert repr(c).startswith("uavrelay.Config(seed=4, env.grid.cells=64, env.users.count=15")
    assert c == c.copy() and c.copy() is not c
    assert copy.copy(c) == c and copy.deepcopy(c) == c
    assert pickle.loads(pickle.dumps(c)) == c
    assert (c == 3) is False and c != uavrelay.Config()
    d = c.copy()
    d.seed = 11
    assert (c.seed, d.seed) == (4, 11)
    with pytest.raises(ValueError, match=r"^seed: must be >= 0, got -1$"):
        d.seed = -1
    assert d.seed == 11
    with pytest.raises(TypeError):
        hash(c)


def test_from_any(configs_dir):
    quick = configs_dir / "quick.yaml"
    c = uavrelay.load_config(quick)
    assert uavrelay.Config.from_any(str(quick)) == c
    assert uavrelay.Config.from_any(quick) == c
    assert uavrelay.Config.from_any(c) == c and uavrelay.Config.from_any(c) is not c
    assert uavrelay.Config.from_any(c.to_dict()) == c
    assert uavrelay.Config.from_any(None) == uavrelay.Config()
    assert uavrelay.Config.from_any(quick, overrides={"env.grid.cells": 24}).get(
        "env.grid.cells") == 24
    with pytest.raises(TypeError, match="expected None, a uavrelay.Config, a dict"):
        uavrelay.Config.from_any(3)


def test_files(tmp_path):
    with pytest.raises(uavrelay.Error, match="missing.yaml: cannot read$"):
        uavrelay.load_config(tmp_path / "missing.yaml")
    with pytest.raises(uavrelay.Error, match="cannot read"):
        uavrelay.load_config(tmp_path)
    path = tmp_path / "c.yaml"
    path.write_text("env:\n  grid:\n    cells: 20\n  users: {count: x}\n")
    with pytest.raises(ValueError) as e:
        uavrelay.load_config(path)
    assert message(e) == (f"env.users.count: expected an integer, got 'x' ({os.fspath(path)}, "
                          "line 4, column 11)")
    path.write_text("env:\n  grid:\n    cells: 20\n")
    assert uavrelay.load_config(path, overrides={"env.grid.cells": 22}).get("env.grid.cells") == 22
    assert uavrelay.load_config(str(path), overrides=["seed=2"]).seed == 2


def test_shipped_configs_load(configs_dir):
    quick = uavrelay.load_config(configs_dir / "quick.yaml")
    assert quick.get("env.grid.cells") <= 32
    assert quick.get("env.episode.steps") <= 100
    assert quick.get("env.pca.warmup_maps") <= 50
    # The paper's 22% of the features: the E-TD3 stack of 4 compressed maps
    # has the raw map's shape (16 x 4k, k = 4).
    stacked = uavrelay.UavRelayEnv(quick, overrides={"env.observation.mode": "pca_stack"})
    assert stacked.observation_space["map"].shape == (16, 16)
    if uavrelay.HAS_RL:
        assert uavrelay.train_options(quick)["episodes"] == 100
        assert uavrelay.agent_options(quick, "etd3")["dense"] == [256, 128, 128]
    medium = uavrelay.load_config(configs_dir / "medium.yaml")
    assert (medium.get("env.grid.cells"), medium.get("env.episode.steps")) == (32, 100)
    assert medium.get("env.pca.fit_while_acting") is False
    assert medium.get("agent.conv_strides") == [2, 2, 2]
    if uavrelay.HAS_RL:
        assert uavrelay.agent_options(medium, "etd3")["conv_strides"] == [2, 2, 2]
        assert uavrelay.train_options(medium)["episodes"] == 300
    paper = uavrelay.load_config(configs_dir / "paper.yaml")
    assert paper.get("env.grid.cells") == 64
    assert paper.get("env.users.count") == 15
    assert paper.get("env.bs.power_dbm") == paper.get("env.uavs.power_dbm") == 36.98
    assert paper.get("agent.td3") == {"actor_lr": 1e-3, "critic_lr": 4e-4, "gamma": 0.99}
    assert paper.get("agent.td3_pca") == {"actor_lr": 1e-3, "critic_lr": 5e-4, "gamma": 0.95}
    assert paper.get("agent.etd3") == {"actor_lr": 1e-5, "critic_lr": 6.4e-4, "gamma": 0.95}
    assert (paper.get("agent.batch_size"), paper.get("agent.tau")) == (100, 0.005)
    assert paper.get("agent.warmup_hold_steps") == 1  # the textbook warm-up
    assert quick.get("agent.warmup_hold_steps") == 10
    assert (paper.get("agent.warmup_start"), quick.get("agent.warmup_start")) == ("env", "random")
    assert (paper.get("agent.preactivation_penalty"), paper.get("env.reward.c2"),
            paper.get("env.reward.r1"), paper.get("env.reward.r3")) == (
        0.0, 1.0, "step", "printed")
    # paper.yaml writes every env key, and agrees with the defaults on them but
    # the reward readings and the PCA partial fits while acting (the defaults
    # are the formulation that learns).
    readings = {"c2": 0.0, "r1": "overshoot", "r3": "normalised_min"}
    env = paper.to_dict()["env"]
    env["reward"].update(readings)
    assert env["pca"]["fit_while_acting"] is True
    env["pca"]["fit_while_acting"] = False
    assert env == uavrelay.default_config().to_dict()["env"]
    printed = uavrelay.load_config(configs_dir / "paper-printed.yaml")
    assert printed.get("env.pca.fit_while_acting") is True
    assert quick.get("env.pca.fit_while_acting") is False
    for c in (quick, medium, paper):
        assert uavrelay.config_from_yaml(c.to_yaml()) == c
        assert uavrelay.config_from_dict(c.to_dict()) == c
    assert math.isclose(paper.get("env.radio.earth_k"), 4 / 3)


def test_every_key_is_documented_in_docs_config_md_in_order():
    import re

    doc = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "config.md").read_text()
    keys = uavrelay.config_keys()
    rows = [r for r in re.findall(r"^\| `([a-z0-9_.]+)` \|", doc, re.M) if r in keys]
    assert rows == list(keys)
