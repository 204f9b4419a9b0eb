"""A suite of several relays: the joint oracle as the reference for 2 relays with
the sweep's answer beside it, the sweep for 3, the minimum separation, and a
2-relay run scored with its separation record."""
import numpy as np
import pytest

import uavrelay
import uavrelay.benchmark as bench
from benchmark_setup import build_setting_suite, check_table_plot_and_json, raw_envs, train_tiny
from uavrelay.benchmark import relays

SEPARATION_M = 500.0
TWO = {"env.uavs.count": 2, "env.uavs.min_separation_m": SEPARATION_M}


@pytest.fixture(scope="module")
def suite(tmp_path_factory, repo_root):
    out = tmp_path_factory.mktemp("suites") / "two.json"
    return build_setting_suite(repo_root, TWO, "two", out=out)


@pytest.fixture(scope="module")
def run(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "two", overrides=TWO)


def test_the_joint_answer_is_never_worse_than_the_sweeps(suite):
    assert suite["setting"] == "relays" and suite["reference"] == "joint"
    assert suite["oracle"]["method"] == "joint"
    assert suite["relays"] == {"count": 2, "reference": "joint", "min_separation_m": SEPARATION_M}
    assert bench.load_suite(suite["path"])["scenarios"] == suite["scenarios"]  # round trip
    envs = raw_envs(suite)
    for s in suite["scenarios"]:
        joint, sweep = s["best_position"], s["sweep"]
        assert joint["min_user_power_dbm"] >= sweep["min_user_power_dbm"]
        for answer in (joint, sweep):
            assert np.shape(answer["uav_xyz"]) == (2, 3)
            assert relays.min_separation(answer["uav_xyz"]) >= SEPARATION_M - 1e-6
        env = envs.for_scenario(s)
        env.reset(seed=s["seed"])
        fresh = uavrelay.best_position(env, num_threads=1, method="sweep")
        assert fresh["min_user_power_dbm"] == sweep["min_user_power_dbm"]


def test_three_relays_are_referenced_to_the_sweep(repo_root):
    three = build_setting_suite(repo_root, {"env.uavs.count": 3}, "three", count=1)
    assert three["reference"] == "sweep" and three["oracle"]["method"] == "sweep"
    assert "sweep" not in three["scenarios"][0]
    assert np.shape(three["scenarios"][0]["best_position"]["uav_xyz"]) == (3, 3)


def test_moving_users_and_two_relays_combine(repo_root):
    both = build_setting_suite(repo_root, {**TWO, "env.users.mobility": "random_walk",
                                           "env.users.speed_m_per_step": 150.0}, "both", count=1)
    assert both["setting"] == "mobility+relays"
    (s,) = both["scenarios"]
    assert len(s["per_step_oracle"]) == len(s["trajectory"]) == 11
    assert all(np.shape(a["uav_xyz"]) == (2, 3) for a in s["per_step_oracle"])
    assert len(s["tracking"]["step_powers_dbm"]) == 10
    assert "separation_blocked_steps" in s["tracking"]


def test_a_two_relay_run_and_its_separation(suite, run, tmp_path):
    doc = uavrelay.benchmark(run, suite)
    (block,) = doc["suites"]
    assert block["setting"] == "relays" and block["reference"] == "joint"
    sweep = block["summary"]["sweep_vs_joint"]
    gaps = [s["best_position"]["min_user_power_dbm"] - s["sweep"]["min_user_power_dbm"]
            for s in suite["scenarios"]]
    assert sweep["max_gap_db"] == pytest.approx(max(gaps)) and sweep["max_gap_db"] >= 0.0
    assert sweep["within_3db"]["n"] == 3 and sweep["joint_median_seconds"] > 0
    for row in block["scenarios"]:
        assert row["sweep_min_user_power_dbm"] <= row["oracle_min_user_power_dbm"]
    for key in ("policy", "hover", "oracle_flight"):
        sep = block["summary"][key]["separation"]
        assert sep["final_too_close"] == 0 and sep["min_final_separation_m"] >= SEPARATION_M
        assert sep["min_separation_m"] == SEPARATION_M
    blocked = [r["policy"]["separation_blocked_steps"] for r in block["scenarios"]]
    assert block["summary"]["policy"]["separation"]["blocked_steps"] == sum(blocked)
    check_table_plot_and_json(doc, tmp_path, ["relays (reference oracle: joint)",
                                              "sweep vs joint oracle: within 0.5 dB"])
    runs = bench.across_runs([doc, doc])
    assert runs["suites"][0]["setting_measures"]["separation.final_too_close"]["mean"] == 0.0
    assert "relays: final pairs too close" in bench.format_seed_table(runs)
