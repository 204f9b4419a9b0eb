"""A suite of users known only roughly: the oracle given the noisy positions beside
the oracle given the true ones, its flight as a baseline, and a run scored
by its gap minus the noisy-input oracle's."""
import numpy as np
import pytest

import uavrelay
import uavrelay.benchmark as bench
from benchmark_setup import build_setting_suite, check_table_plot_and_json, raw_envs, train_tiny
from uavrelay.benchmark import noise
from uavrelay.benchmark.build import ORACLE_DEFAULTS
from uavrelay.benchmark.episodes import oracle_flight_action, run_policy

NOISE_M = 300.0
NOISY = {"env.observation.user_noise_m": NOISE_M}


@pytest.fixture(scope="module")
def suite(tmp_path_factory, repo_root):
    out = tmp_path_factory.mktemp("suites") / "noisy.json"
    return build_setting_suite(repo_root, NOISY, "noisy", out=out)


@pytest.fixture(scope="module")
def run(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "true-positions")


def test_the_noisy_input_oracle_is_never_better_than_the_true_one(suite):
    assert suite["setting"] == "noise"
    assert suite["noise"] == {"user_noise_m": NOISE_M, "user_noise_redraw": "per_episode"}
    assert suite["overrides"]["env.observation.user_noise_m"] == NOISE_M
    assert suite["overrides"]["env.observation.user_noise_redraw"] == "per_episode"
    assert bench.load_suite(suite["path"])["scenarios"] == suite["scenarios"]  # round trip
    envs = raw_envs(suite)
    for s in suite["scenarios"]:
        noisy = s["noisy_oracle"]
        assert noisy["min_user_power_dbm"] <= s["best_position"]["min_user_power_dbm"]
        observed, true = np.array(noisy["observed_users"]), np.array(s["drawn"]["users"])
        assert observed.shape == true.shape and not np.allclose(observed[:, :2], true[:, :2])
        env = envs.for_scenario(s)
        env.reset(seed=s["seed"])
        power = env.evaluate_power(np.array(noisy["uav_xyz"]))["min_user_power_dbm"]
        assert power == noisy["min_user_power_dbm"]  # the TRUE power at its answer
        assert "min_user_power_dbm" in s["noisy_oracle_flight"]


def test_noise_with_moving_users_is_an_error_naming_the_key(repo_root):
    with pytest.raises(ValueError, match="env.observation.user_noise_m: a suite of moving users "
                                         "\\(env.users.mobility: random_walk\\) takes no "
                                         "observation noise, got 300.0"):
        build_setting_suite(repo_root, {**NOISY, "env.users.mobility": "random_walk",
                                        "env.users.speed_m_per_step": 100.0}, "x", count=1)


def test_zero_noise_gives_a_zero_difference(suite):
    doc = {"name": "zero", "oracle": dict(ORACLE_DEFAULTS), "setting": "noise",
           "noise": {"user_noise_m": 0.0, "user_noise_redraw": "per_episode"}, "scenarios": []}
    envs = raw_envs({"overrides": {**suite["overrides"], "env.observation.user_noise_m": 0.0}})
    for s in suite["scenarios"][:2]:
        env = envs.for_scenario(s)
        scenario = {"seed": s["seed"], "index": s["index"]}
        noise.build_scenario(doc, env, scenario)
        np.testing.assert_array_equal(scenario["noisy_oracle"]["observed_users"],
                                      s["drawn"]["users"])
        env.reset(seed=s["seed"])
        fresh = uavrelay.best_position(env, num_threads=1)
        assert scenario["noisy_oracle"]["min_user_power_dbm"] == fresh["min_user_power_dbm"]
        np.testing.assert_array_equal(scenario["noisy_oracle"]["uav_xyz"], fresh["uav_xyz"])
        flight = run_policy(env, s["seed"], oracle_flight_action(env, fresh["uav_xyz"]))
        assert scenario["noisy_oracle_flight"]["min_user_power_dbm"] == \
            flight["min_user_power_dbm"]
        scenario["best_position"] = {"min_user_power_dbm": fresh["min_user_power_dbm"]}
        doc["scenarios"].append(scenario)
    summary = noise.summary(doc, [sc["noisy_oracle_flight"] for sc in doc["scenarios"]])
    assert summary["noisy_oracle_mean_gap_db"]["mean"] == 0.0
    assert summary["gap_minus_noisy_oracle_db"]["mean"] == summary["mean_gap_db"]["mean"]


def test_a_run_on_the_noise_suite(suite, run, tmp_path):
    doc = uavrelay.benchmark(run, suite)
    (block,) = doc["suites"]
    assert block["setting"] == "noise"
    assert set(block["summary"]) == {"policy", "hover", "oracle_flight", "noisy_oracle_flight"}
    n = block["summary"]["policy"]["noise"]
    powers = [r["policy"]["min_user_power_dbm"] for r in block["scenarios"]]
    noisy = [r["noisy_oracle_min_user_power_dbm"] for r in block["scenarios"]]
    assert n["gap_minus_noisy_oracle_db"]["mean"] == pytest.approx(np.mean(np.subtract(noisy,
                                                                                       powers)))
    assert n["gap_minus_noisy_oracle_db"]["interval"] == "student_t"
    assert n["mean_gap_db"]["mean"] == pytest.approx(
        np.mean([r["policy"]["gap_db"] for r in block["scenarios"]]))
    check_table_plot_and_json(doc, tmp_path, ["noisy user positions (300 m per axis)",
                                              "| noisy-input oracle flight |"])
    runs = bench.across_runs([doc, doc])
    key = "noise.gap_minus_noisy_oracle_db"
    assert runs["suites"][0]["setting_measures"][key]["mean"] == pytest.approx(
        n["gap_minus_noisy_oracle_db"]["mean"])
    assert "noise: gap minus noisy-input oracle's dB" in bench.format_seed_table(runs)
