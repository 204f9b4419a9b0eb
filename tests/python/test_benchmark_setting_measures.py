"""The measures of the benchmark's settings (moving users, several relays, noisy
positions) against hand-computed values on made-up suites."""
import math

import numpy as np
import pytest

import uavrelay
from uavrelay.benchmark import mobility, noise, relays, setting
from uavrelay.benchmark.metrics import mean_interval


def test_the_setting_follows_from_the_configuration():
    cfg = uavrelay.default_config()
    assert setting.name_of(setting.parts_of(cfg)) == "static"
    cfg = cfg.with_overrides({"env.uavs.count": 2, "env.users.mobility": "random_walk"})
    assert setting.name_of(setting.parts_of(cfg)) == "mobility+relays"
    assert setting.suite_parts({"setting": "relays+noise"}) == ["relays", "noise"]
    assert setting.suite_parts({}) == [] and not setting.has({}, "noise")


def test_the_settle_rule_is_the_oracle_flights_approach():
    scale = np.array([1000.0, 1000.0, 30.0])
    start = [[0.0, 0.0, 100.0]]
    assert mobility.settle_steps(start, [[0.0, 0.0, 100.0]], scale, 10) == 0
    assert mobility.settle_steps(start, [[1000.0, -1000.0, 100.0]], scale, 10) == 1
    assert mobility.settle_steps(start, [[2500.0, 10.0, 100.0]], scale, 10) == 3
    assert mobility.settle_steps(start, [[100.0, 0.0, 10.0]], scale, 10) == 3  # 90 m down
    assert mobility.settle_steps(start, [[9500.0, 0.0, 100.0]], scale, 5) == 5  # capped at T
    # The farthest UAV of several sets the count.
    assert mobility.settle_steps(start * 2, [[0, 0, 100], [4000, 0, 100]], scale, 10) == 4


def _moving_suite(settle, reference):
    return {"name": "m", "mobility": {"coverage_threshold_dbm": -90.0, "step_duration_s": 10.0},
            "scenarios": [{"index": 0, "settle_steps": settle,
                           "per_step_oracle": [{"min_user_power_dbm": p} for p in reference]}]}


def test_step_measures_score_from_the_settle_step():
    # Step j's power is scored against answer j (the users after j moves).
    reference = [-80.0, -81.0, -82.0, -83.0, -84.0]
    powers = [-100.0, -85.0, -84.0, -95.0]  # gaps 19, 3, 1, 11 at steps 1..4
    suite = _moving_suite(2, reference)
    m = mobility.step_measures(suite, suite["scenarios"][0], powers)
    assert m["scored_from_step"] == 2 and m["scored_steps"] == 3
    assert m["step_gaps_db"] == [3.0, 1.0, 11.0]
    assert m["within_3db"] == pytest.approx(2 / 3)
    assert m["mean_gap_db"] == pytest.approx(5.0)
    assert m["below_threshold_steps"] == 1 and m["below_threshold_seconds"] == 10.0
    assert m["below_threshold_share"] == pytest.approx(1 / 3)
    # Settle 0 scores from step 1; a settle past the end scores the last step.
    s0 = _moving_suite(0, reference)
    assert mobility.step_measures(s0, s0["scenarios"][0], powers)["scored_steps"] == 4
    s9 = _moving_suite(9, reference)
    assert mobility.step_measures(s9, s9["scenarios"][0], powers)["step_gaps_db"] == [11.0]
    with pytest.raises(ValueError, match="per_step_oracle has 5 entries for an episode of 3 "
                                         "steps \\(need 4\\)"):
        mobility.step_measures(suite, suite["scenarios"][0], powers[:3])


def test_the_mobility_summary_is_a_mean_over_scenarios_with_a_t_interval():
    per = [{"within_3db": w, "mean_gap_db": g, "below_threshold_seconds": 0.0,
            "below_threshold_share": 0.0, "scored_steps": 4} for w, g in ((1.0, 1.0), (0.5, 3.0))]
    s = mobility.summary(per)
    assert s["within_3db"]["mean"] == 0.75 and s["scored_steps"] == 8
    # t(0.975, 1) = 12.706; sd of (1, 3) is sqrt(2); half = 12.706 * sqrt(2) / sqrt(2)
    low, high = s["mean_gap_db"]["ci95"]
    assert low == pytest.approx(2 - 12.7062, abs=1e-3)
    assert high == pytest.approx(2 + 12.7062, abs=1e-3)
    # A share's interval is clipped to [0, 1]: 0.75 +- 12.706 * 0.3536.
    assert s["within_3db"]["ci95"] == [0.0, 1.0]
    clipped = mean_interval([1.0, 3.0], low=0.0)["ci95"]
    assert clipped == [0.0, pytest.approx(2 + 12.7062, abs=1e-3)]
    one = mean_interval([4.0])
    assert one == {"mean": 4.0, "ci95": [None, None], "n": 1, "interval": "student_t"}
    with pytest.raises(ValueError, match="settle_steps: must be an integer >= 0 or None, got -1"):
        mobility.suite_block(uavrelay.default_config(), -1)


def test_separation_and_the_sweeps_gap_to_the_joint_oracle():
    assert relays.min_separation([[0, 0, 0], [300, 400, 0], [0, 0, 1000]]) == 500.0
    assert math.isinf(relays.min_separation([[0, 0, 0]]))
    suite = {"relays": {"count": 2, "min_separation_m": 600.0}, "scenarios": []}
    entries = [{"separation_blocked_steps": 2, "final_uav_xyz": [[0, 0, 0], [300, 400, 0]]},
               {"separation_blocked_steps": 0, "final_uav_xyz": [[0, 0, 0], [0, 700, 0]]}]
    s = relays.separation(suite, entries)
    assert s == {"min_separation_m": 600.0, "blocked_steps": 2, "episodes_with_blocked_steps": 1,
                 "final_too_close": 1, "min_final_separation_m": 500.0}
    gaps = [0.0, 0.2, 1.0, 4.0]
    suite["scenarios"] = [{"best_position": {"min_user_power_dbm": -80.0, "seconds": 0.02,
                                             "evaluations": 900},
                           "sweep": {"min_user_power_dbm": -80.0 - g, "seconds": 0.01,
                                     "evaluations": 300}} for g in gaps]
    v = relays.sweep_vs_joint(suite)
    assert v["within_0_5db"]["count"] == 2 and v["within_3db"]["count"] == 3
    assert v["median_gap_db"] == pytest.approx(0.6) and v["max_gap_db"] == pytest.approx(4.0)
    assert v["joint_median_seconds"] == 0.02 and v["sweep_median_evaluations"] == 300
    suite["relays"]["count"] = 3
    assert relays.sweep_vs_joint(suite) is None


def test_the_noise_summary_is_paired_per_scenario():
    suite = {"noise": {"user_noise_m": 200.0},
             "scenarios": [{"best_position": {"min_user_power_dbm": -80.0},
                            "noisy_oracle": {"min_user_power_dbm": n}} for n in (-81.0, -83.0)]}
    entries = [{"min_user_power_dbm": p} for p in (-82.0, -83.0)]
    s = noise.summary(suite, entries)
    assert s["mean_gap_db"]["mean"] == 2.5
    assert s["noisy_oracle_mean_gap_db"]["mean"] == 2.0
    assert s["gap_minus_noisy_oracle_db"]["mean"] == 0.5  # (1 + 0) / 2
    assert s["user_noise_m"] == 200.0
