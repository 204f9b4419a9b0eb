"""uavrelay.benchmark: suites round trip, are checked against the environment's
draws and the oracle, and a trained run is scored on them beside the baselines."""
import copy
import json

import numpy as np
import pytest

import uavrelay
import uavrelay.benchmark as bench
from benchmark_setup import ENV_SETTING, build_tiny_suite, train_tiny
from uavrelay.benchmark.episodes import hover_action, run_policy
from uavrelay.benchmark.metrics import summarize
from uavrelay.benchmark.scenarios import ScenarioEnvs


@pytest.fixture(scope="module")
def suite(tmp_path_factory, repo_root):
    return build_tiny_suite(repo_root, out=tmp_path_factory.mktemp("suites") / "tiny.json")


@pytest.fixture(scope="module")
def run(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "etd3")


def test_a_suite_round_trips_plain_and_gzipped(suite, tmp_path):
    assert [s["seed"] for s in suite["scenarios"]] == [500, 501, 502]
    assert [s["terrain"]["env.terrain.seed"] for s in suite["scenarios"]] == \
        [1000003, 1000004, 1000003]
    assert suite["overrides"]["env.scenario.redraw"] == "per_episode"
    assert suite["overrides"]["env.grid.cells"] == 8
    assert not any(k.startswith(("env.observation.", "env.pca.")) for k in suite["overrides"])
    for name in ("again.json", "again.json.gz"):
        path = bench.write_suite(suite, tmp_path / name)
        back = bench.load_suite(path)
        assert back["path"] == str(path)
        assert {k: v for k, v in back.items() if k != "path"} == \
            {k: v for k, v in suite.items() if k != "path"}
    json.dumps(suite, allow_nan=False)


def test_stored_answers_match_a_fresh_oracle_and_hovering(suite):
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    for s in suite["scenarios"]:
        env = envs.for_scenario(s)
        env.reset(seed=s["seed"])
        fresh = uavrelay.best_position(env)
        assert fresh["min_user_power_dbm"] == s["best_position"]["min_user_power_dbm"]
        np.testing.assert_array_equal(fresh["uav_xyz"], s["best_position"]["uav_xyz"])
        hover = run_policy(env, s["seed"], hover_action(env))
        assert hover["min_user_power_dbm"] == s["hover"]["min_user_power_dbm"]
        assert hover["return"] == s["hover"]["return"]
        # The oracle flight reaches the oracle's position: its gap is ~0.
        gap = s["best_position"]["min_user_power_dbm"] - s["oracle_flight"]["min_user_power_dbm"]
        assert abs(gap) < 0.01
        # Hovering at the start is far from the oracle on these scenarios.
        assert s["best_position"]["min_user_power_dbm"] - s["hover"]["min_user_power_dbm"] > 3


def test_a_stale_suite_is_an_error_naming_the_scenario(suite, tmp_path, run):
    stale = copy.deepcopy(suite)
    stale["scenarios"][1]["drawn"]["users"][2][0] += 1.0
    path = bench.write_suite(stale, tmp_path / "stale.json")
    message = ("suite tiny scenario 1: the environment draws another scenario \\(users "
               "differs\\); rebuild the suite")
    with pytest.raises(ValueError, match=message):
        bench.load_suite(path)
    bench.load_suite(path, verify=False)  # reading alone does not draw
    with pytest.raises(ValueError, match=message):
        uavrelay.benchmark(run, path)
    other = copy.deepcopy(suite)
    other["scenarios"][2]["drawn"]["terrain_mean_m"] += 0.5
    with pytest.raises(ValueError, match="suite tiny scenario 2: the environment draws another "
                                         "scenario \\(terrain differs\\)"):
        bench.load_suite(bench.write_suite(other, tmp_path / "stale_terrain.json"))


def test_a_run_of_another_setting_is_an_error_naming_the_key(suite, run):
    for key, value in (("env.radio.carrier_hz", 2.4e9), ("env.episode.steps", 20),
                       ("env.movement.max_horizontal_m", 500.0), ("env.area_m", 28000.0)):
        other = copy.deepcopy(suite)
        other["overrides"][key] = value
        have = uavrelay.Agent.load(run).config.get(key)
        with pytest.raises(ValueError, match=f"suite tiny: {key}: the run has {have!r}, the "
                                             f"suite {value!r}"):
            uavrelay.benchmark(run, other)
    # Keys of the scenario distribution are the suite's to fix: no error.
    other = copy.deepcopy(suite)
    other["overrides"]["env.reward.c1"] = 0.5
    uavrelay.benchmark(run, other)


def test_a_trained_run_on_the_suite(suite, run, tmp_path):
    doc = uavrelay.benchmark(run, [suite["path"], suite], baseline=uavrelay.Agent.load(run))
    json.dumps(doc, allow_nan=False)
    assert doc["format"] == "uavrelay-benchmark" and doc["agent"]["episodes_trained"] == 2
    assert len(doc["suites"]) == 2
    a, b = doc["suites"]
    assert [e["policy"] for e in a["scenarios"]] != [] and len(a["scenarios"]) == 3
    for ea, eb in zip(a["scenarios"], b["scenarios"]):  # greedy: the same episodes
        assert ea["policy"]["min_user_power_dbm"] == eb["policy"]["min_user_power_dbm"]
        assert ea["baseline"]["return"] == ea["policy"]["return"]
    rows = a["scenarios"]
    gaps = [r["oracle_min_user_power_dbm"] - r["policy"]["min_user_power_dbm"] for r in rows]
    assert [r["policy"]["gap_db"] for r in rows] == gaps
    expected = summarize(gaps, [r["policy"]["min_user_power_dbm"] for r in rows],
                         [r["hover"]["min_user_power_dbm"] for r in rows],
                         [r["policy"]["return"] for r in rows],
                         [r["oracle_flight"]["return"] for r in rows])
    s = a["summary"]["policy"]
    for key in ("within_3db", "median_gap_db", "p90_gap_db", "worse_than_hovering",
                "return_over_oracle_flight"):
        assert s[key] == expected[key]
    assert s["decision_seconds"]["median_per_step"] > 0
    assert s["decision_seconds"]["oracle_median_per_scenario"] > 0
    flight = a["summary"]["oracle_flight"]
    assert flight["within_3db"]["count"] == 3 and flight["return_over_oracle_flight"] == 1.0
    assert a["summary"]["hover"]["worse_than_hovering"]["count"] == 0
    assert [r["hover"]["min_user_power_dbm"] for r in rows] == \
        [s["hover"]["min_user_power_dbm"] for s in suite["scenarios"]]
    table = bench.format_table(doc)
    assert table.startswith("suite tiny (3 scenarios)")
    for label in ("| policy |", "| baseline run |", "| oracle flight |", "| hovering |"):
        assert label in table
    png = bench.cdf_plot(doc, tmp_path / "cdf.png")
    assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_the_environment_of_a_scenario_is_the_run_with_the_suite_on_top(suite, run):
    agent = uavrelay.Agent.load(run)
    envs = ScenarioEnvs(suite, agent.config)
    env = envs.for_scenario(suite["scenarios"][1])
    assert env.config.get("env.terrain.seed") == 1000004
    assert env.config.get("env.scenario.redraw") == "per_episode"
    assert env.config.get("env.observation.mode") == agent.config.get("env.observation.mode")
    assert envs.for_scenario(suite["scenarios"][2]) is envs.for_scenario(suite["scenarios"][0])


def test_bad_suites_and_arguments(tmp_path, suite, run):
    with pytest.raises(ValueError, match="suite: no shipped suite named 'nowhere'"):
        bench.read_suite("nowhere")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something"}))
    with pytest.raises(ValueError, match="format: must be 'uavrelay-suite', got 'something'"):
        bench.read_suite(bad)
    with pytest.raises(ValueError, match="count: must be an integer >= 1, got 0"):
        bench.build_suite("x", overrides=ENV_SETTING, count=0)
    with pytest.raises(ValueError, match="suites: give at least one suite"):
        uavrelay.benchmark(run, [])
    with pytest.raises(TypeError, match="agent: expected a uavrelay.Agent, a PerRelayPolicy "
                                        "or a run folder"):
        uavrelay.benchmark(3, suite)


def test_shipped_suites_match_the_environment():
    names = bench.shipped_suites()
    assert {"layouts", "terrain", "dem"} <= set(names)
    for name in sorted(names, key=lambda n: n == "dem"):  # dem last: it may skip
        if name == "dem":  # its DEM is written as a GeoTIFF through GDAL's Python bindings
            pytest.importorskip("osgeo")
        s = bench.load_suite(name)  # every draw checked
        assert s["name"] == name and len(s["scenarios"]) >= 30
        # The stored answers are a fresh oracle call's.
        envs = ScenarioEnvs(s, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
        for sc in s["scenarios"]:
            env = envs.for_scenario(sc)
            env.reset(seed=sc["seed"])
            fresh = uavrelay.best_position(env, **{k: v for k, v in s["oracle"].items()})
            assert fresh["min_user_power_dbm"] == sc["best_position"]["min_user_power_dbm"]
            assert fresh["evaluations"] == sc["best_position"]["evaluations"]


def test_a_pooled_terrain_reference_does_not_depend_on_the_run_seed():
    """A DEM pool draws its tiles from env.terrain.seed or the run's seed: the
    reference writes the seed out; a synthetic split fixes its own seeds."""
    from uavrelay.benchmark.scenarios import split_config

    cfg = uavrelay.default_config(overrides=[
        "seed=7", "env.terrain.source=file", "env.terrain.dem_path=x.tif",
        "env.terrain.pool_size=4", "env.terrain.split=heldout"])
    _, ref = split_config(cfg)
    assert ref["env.terrain.seed"] == 7 and ref["env.terrain.pool_size"] == 4
    cfg = uavrelay.default_config(overrides=["seed=7", "env.terrain.pool_size=4",
                                             "env.terrain.split=train"])
    _, ref = split_config(cfg)
    assert ref["env.terrain.seed"] is None and ref["env.terrain.split"] == "train"
