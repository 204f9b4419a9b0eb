"""The benchmark's measures (uavrelay.benchmark.metrics) against hand-computed values."""
import math

import numpy as np
import pytest

from uavrelay.benchmark.metrics import summarize, wilson_interval


def test_wilson_interval_matches_the_formula_by_hand():
    # 0 of 10: centre z^2/2n / (1 + z^2/n), half-width the same -> [0, z^2/n / (1 + z^2/n)]
    z2 = 1.959963984540054 ** 2
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx((z2 / 10) / (1 + z2 / 10))
    assert high == pytest.approx(0.27753, abs=1e-5)
    low, high = wilson_interval(5, 10)  # symmetric about 0.5
    assert low == pytest.approx(0.23659, abs=1e-5) and high == pytest.approx(1 - low)
    low, high = wilson_interval(27, 30)
    assert (low, high) == (pytest.approx(0.7438, abs=1e-4), pytest.approx(0.9654, abs=1e-4))
    with pytest.raises(ValueError, match="successes: must be in \\[0, 3\\], got 4"):
        wilson_interval(4, 3)
    with pytest.raises(ValueError, match="n: must be >= 1, got 0"):
        wilson_interval(0, 0)


def test_summary_of_fake_gaps():
    gaps = np.array([0.0, 1.0, 2.5, 3.0, 3.5, 10.0, 20.0, 40.0])
    oracle = np.full(8, -80.0)
    power = oracle - gaps
    hover = np.array([-90.0, -90.0, -90.0, -90.0, -90.0, -85.0, -95.0, -100.0])
    returns = np.array([1.0, 2.0, 3.0, 4.0, 1.0, 1.0, 1.0, 1.0])
    flight = np.full(8, 5.0)
    s = summarize(gaps, power, hover, returns, flight, step_seconds=[1e-4, 2e-4, 3e-4],
                  episode_seconds=[1e-3, 3e-3, 2e-3], oracle_seconds=[4e-3, 4e-3, 8e-3])
    assert s["scenarios"] == 8
    # within 3 dB: 0, 1, 2.5 and 3.0 (<= 3): 4 of 8
    assert (s["within_3db"]["count"], s["within_3db"]["n"], s["within_3db"]["share"]) == \
        (4, 8, 0.5)
    assert s["within_3db"]["ci95"] == list(wilson_interval(4, 8))
    assert s["median_gap_db"] == pytest.approx((3.0 + 3.5) / 2)
    # 90th percentile, linear: rank 0.9 * 7 = 6.3 between 20 and 40 -> 26
    assert s["p90_gap_db"] == pytest.approx(26.0)
    # below hovering: -90 < -85 (scenario 5) and -100 < -95 (6); -120 < -100 (7)
    assert s["worse_than_hovering"]["count"] == 3
    assert s["mean_return"] == pytest.approx(14.0 / 8)
    assert s["return_over_oracle_flight"] == pytest.approx(14.0 / 8 / 5.0)
    t = s["decision_seconds"]
    assert t["median_per_step"] == pytest.approx(2e-4)
    assert t["median_per_episode"] == pytest.approx(2e-3)
    assert t["oracle_median_per_scenario"] == pytest.approx(4e-3)
    assert t["episode_over_oracle"] == pytest.approx(0.5)


def test_a_non_positive_flight_return_has_no_ratio_and_bad_shapes_name_the_field():
    s = summarize([1.0], [-81.0], [-90.0], [1.0], [-2.0])
    assert s["return_over_oracle_flight"] is None and "decision_seconds" not in s
    assert s["within_3db"]["ci95"][0] > 0 and not math.isnan(s["p90_gap_db"])
    with pytest.raises(ValueError, match=r"hover_power_dbm: must have one value per scenario"):
        summarize([1.0, 2.0], [-81.0, -82.0], [-90.0], [1.0, 1.0], [2.0, 2.0])
    with pytest.raises(ValueError, match="gaps_db: must be a non-empty 1-D array"):
        summarize([], [], [], [], [])


def test_across_runs_gives_the_mean_and_t_interval_over_runs():
    from uavrelay.benchmark import across_runs, format_seed_table

    def doc(seed, within, median):
        summary = {"within_3db": {"share": within}, "median_gap_db": median, "p90_gap_db": 2.0,
                   "worse_than_hovering": {"share": 0.0}, "return_over_oracle_flight": None}
        return {"agent": {"seed": seed},
                "suites": [{"name": "s", "scenarios": [{}] * 10,
                            "summary": {"policy": summary}}]}

    out = across_runs([doc(0, 0.8, 1.0), doc(1, 0.9, 2.0), doc(2, 1.0, 3.0)])
    m = out["suites"][0]["measures"]
    assert m["within_3db"]["values"] == [0.8, 0.9, 1.0]
    assert m["within_3db"]["mean"] == pytest.approx(0.9)
    # t(0.975, 2) = 4.3027; sd 0.1; half width 4.3027 * 0.1 / sqrt(3)
    half = 4.302652729911275 * 0.1 / np.sqrt(3)
    assert m["within_3db"]["ci95"] == pytest.approx([0.9 - half, 0.9 + half])
    assert m["return_over_oracle_flight"]["mean"] is None
    text = format_seed_table(out)
    assert "| s | 10 | 90.0% [" in text and "n/a" in text
    with pytest.raises(ValueError, match="same suites"):
        across_runs([doc(0, 0.8, 1.0), {"agent": {}, "suites": []}])
