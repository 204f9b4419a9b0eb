"""A suite of moving users: the per-step oracle over the users' trajectory (which
does not depend on the actions), the settle steps, the tracking baseline, and
a policy trained with static users scored step by step."""
import copy

import numpy as np
import pytest

import uavrelay
import uavrelay.benchmark as bench
from benchmark_setup import build_setting_suite, check_table_plot_and_json, raw_envs, train_tiny
from uavrelay import cli
from uavrelay.benchmark import mobility
from uavrelay.benchmark.episodes import run_policy
from training_config import quick_yaml, set_args

# Vehicles: 10-20 m/s for 10 s steps, 100-200 m a step on the tiny 8 km area.
MOVING = {"env.users.mobility": "random_waypoint", "env.users.min_speed_m_s": 10.0,
          "env.users.max_speed_m_s": 20.0, "env.users.pause_s": 0.0,
          "env.episode.step_duration_s": 10.0}
STEPS = 10


@pytest.fixture(scope="module")
def suite(tmp_path_factory, repo_root):
    out = tmp_path_factory.mktemp("suites") / "moving.json.gz"
    return build_setting_suite(repo_root, MOVING, "moving", out=out)


@pytest.fixture(scope="module")
def run(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "static-users")


def test_the_suite_stores_a_per_step_oracle_of_t_plus_1_answers(suite):
    assert suite["setting"] == "mobility"
    assert suite["mobility"] == {"model": "random_waypoint", "step_duration_s": 10.0,
                                 "coverage_threshold_dbm": -100.0, "settle_steps": None}
    assert bench.load_suite(suite["path"])["scenarios"] == suite["scenarios"]  # round trip
    envs = raw_envs(suite)
    for s in suite["scenarios"]:
        assert len(s["trajectory"]) == len(s["per_step_oracle"]) == STEPS + 1
        assert s["trajectory"][0] == s["drawn"]["users"]
        moved = np.linalg.norm(np.subtract(s["trajectory"][-1], s["trajectory"][0])[:, :2], axis=1)
        assert np.all(moved > 0) and np.all(moved <= STEPS * 20.0 * 10.0 + 1e-6)
        assert s["per_step_oracle"][0]["min_user_power_dbm"] == \
            s["best_position"]["min_user_power_dbm"]
        env = envs.for_scenario(s)
        env.reset(seed=s["seed"])
        last = uavrelay.best_position(env, num_threads=1, users=np.array(s["trajectory"][-1]))
        assert last["min_user_power_dbm"] == s["per_step_oracle"][-1]["min_user_power_dbm"]
        np.testing.assert_array_equal(last["uav_xyz"], s["per_step_oracle"][-1]["uav_xyz"])
        for key in ("hover", "oracle_flight", "tracking"):
            assert len(s[key]["step_powers_dbm"]) == STEPS
            assert s[key]["step_powers_dbm"][-1] == s[key]["min_user_power_dbm"]


def test_the_trajectory_does_not_depend_on_the_actions(suite):
    envs = raw_envs(suite)
    rng = np.random.default_rng(0)
    for s in suite["scenarios"]:
        env = envs.for_scenario(s)
        shape = env.action_space.shape
        r = run_policy(env, s["seed"],
                       lambda obs: rng.uniform(-1.0, 1.0, shape).astype(np.float32))
        assert not np.allclose(r["final_uav_xyz"], s["drawn"]["uavs"])  # it flew
        np.testing.assert_allclose(r["users"], s["trajectory"], rtol=0.0, atol=1e-6)
        mobility.check_trajectory(suite, s, r["users"])


@pytest.mark.parametrize("model", [
    {"env.users.mobility": "gauss_markov", "env.users.min_speed_m_s": 1.0,
     "env.users.max_speed_m_s": 2.0},
    {"env.users.mobility": "random_walk", "env.users.speed_m_per_step": 150.0}])
def test_every_mobility_model_makes_an_action_independent_suite(model, repo_root):
    one = build_setting_suite(repo_root, model, "model", count=1)
    (s,) = one["scenarios"]
    assert one["mobility"]["model"] == model["env.users.mobility"]
    env = raw_envs(one).for_scenario(s)
    r = run_policy(env, s["seed"], lambda obs: np.ones(env.action_space.shape, np.float32))
    mobility.check_trajectory(one, s, r["users"])
    assert not np.allclose(s["trajectory"][0], s["trajectory"][-1])


def test_the_settle_steps_are_the_oracle_flights_approach(suite, repo_root):
    envs = raw_envs(suite)
    for s in suite["scenarios"]:
        scale = mobility.move_scale(envs.for_scenario(s))
        expected = mobility.settle_steps(s["drawn"]["uavs"], s["per_step_oracle"][0]["uav_xyz"],
                                         scale, STEPS)
        assert s["settle_steps"] == expected and 1 <= expected < STEPS
    fixed = build_setting_suite(repo_root, MOVING, "fixed", count=1, settle_steps=0)
    assert fixed["mobility"]["settle_steps"] == 0 and fixed["scenarios"][0]["settle_steps"] == 0
    with pytest.raises(ValueError, match="settle_steps: applies to moving users only"):
        build_setting_suite(repo_root, {}, "static", count=1, settle_steps=2)


def test_tracking_beats_hovering_on_average(suite):
    def mean_gap(key):
        return np.mean([mobility.step_measures(suite, s, s[key]["step_powers_dbm"])
                        ["mean_gap_db"] for s in suite["scenarios"]])
    assert mean_gap("tracking") < mean_gap("hover") - 3.0


def test_a_static_users_run_scored_step_by_step(suite, run, tmp_path):
    doc = uavrelay.benchmark(run, suite, baseline=run)
    (block,) = doc["suites"]
    assert block["setting"] == "mobility"
    assert set(block["summary"]) == {"policy", "baseline", "hover", "oracle_flight", "tracking"}
    for row, s in zip(block["scenarios"], suite["scenarios"]):
        m = row["policy"]["mobility"]
        assert m == mobility.step_measures(suite, s, row["policy"]["step_powers_dbm"])
        assert m["scored_steps"] == STEPS - s["settle_steps"] + 1
        assert row["settle_steps"] == s["settle_steps"]
        assert row["baseline"]["mobility"] == m  # the same greedy episode
        # The final gap is against the answer for the users' last positions.
        assert row["policy"]["gap_db"] == pytest.approx(
            s["per_step_oracle"][-1]["min_user_power_dbm"] - row["policy"]["min_user_power_dbm"])
    m = block["summary"]["policy"]["mobility"]
    shares = [r["policy"]["mobility"]["within_3db"] for r in block["scenarios"]]
    assert m["within_3db"]["mean"] == pytest.approx(np.mean(shares)) and m["within_3db"]["n"] == 3
    check_table_plot_and_json(doc, tmp_path, ["moving users, scored steps", "| tracking |",
                                              "share below threshold"])
    runs = bench.across_runs([doc, doc])
    assert runs["suites"][0]["setting_measures"]["mobility.within_3db"]["values"] == \
        [m["within_3db"]["mean"]] * 2
    assert "moving: steps within 3 dB" in bench.format_seed_table(runs)
    stale = copy.deepcopy(suite)
    stale["scenarios"][2]["trajectory"][5][0][0] += 1.0
    with pytest.raises(ValueError, match="suite moving scenario 2: the users move otherwise "
                                         "than the stored trajectory; rebuild the suite"):
        uavrelay.benchmark(run, stale)


def test_the_command_line_builds_a_moving_suite(tmp_path, repo_root, capsys):
    from benchmark_setup import ENV_SETTING

    out = tmp_path / "moving.json"
    assert cli.main(["benchmark", "--build-suite", "moving", "--config", quick_yaml(repo_root),
                     *set_args({**ENV_SETTING, **MOVING}), "--count", "1",
                     "--out", str(out)]) == 0
    assert "setting mobility" in capsys.readouterr().out
    assert bench.read_suite(out)["setting"] == "mobility"


def test_a_residual_policys_configuration_builds_the_same_suite(suite, repo_root):
    """The stored flights (hovering, the oracle flight, tracking) are moves:
    a configuration whose action corrects the oracle hint's move builds the
    suite a plain one does, and a residual run is flown on it as it trained."""
    residual = {**MOVING, "env.observation.vector": "relative",
                "env.observation.oracle_hint": True, "env.action.base": "oracle_hint",
                "env.observation.oracle_hint_lead": 1.0,
                "env.observation.oracle_hint_search": "reachable",
                "env.observation.oracle_hint_ties": "nearest", "env.action.residual_scale": 0.25}
    other = build_setting_suite(repo_root, residual, "moving")
    assert "env.action.base" not in other["overrides"]
    for a, b in zip(suite["scenarios"], other["scenarios"]):
        for key in ("hover", "oracle_flight", "tracking"):
            assert a[key] == b[key], key


def test_a_hinted_policys_decision_time_holds_the_hints_search(suite):
    """A hinted observation reports its search's seconds, and a decision's
    time counts them: the residual policy pays the lookahead every step."""
    from uavrelay.benchmark.scenarios import ScenarioEnvs

    hinted = ["env.observation.mode=raw", "env.observation.oracle_hint=true",
              "env.observation.oracle_hint_search=reachable", "env.action.base=oracle_hint"]
    s = suite["scenarios"][0]
    plain = raw_envs(suite).for_scenario(s)
    env = ScenarioEnvs(suite, uavrelay.default_config(overrides=hinted)).for_scenario(s)
    assert plain.reset(seed=int(s["seed"]))[1]["hint_seconds"] == 0.0
    assert env.reset(seed=int(s["seed"]))[1]["hint_seconds"] > 0.0
    zero = np.zeros(3, np.float32)
    fast = run_policy(plain, s["seed"], lambda obs: zero)
    searched = run_policy(env, s["seed"], lambda obs: zero)
    assert min(searched["step_seconds"]) > 0.0
    # The reachable search (16 futures x 75 moves, then the global search)
    # costs far more than returning a constant.
    assert np.median(searched["step_seconds"]) > 10 * np.median(fast["step_seconds"])
