"""uavrelay.evaluate: the evaluation summary of a trained run (what
`uavrelay evaluate --json` prints), from Python."""
import json
import math

import pytest

import uavrelay
from uavrelay.agent import EVALUATION_COLUMNS

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


def test_the_summary_is_the_agents_evaluation(trained_run):
    out, _ = trained_run
    doc = uavrelay.evaluate(out, episodes=2)
    json.dumps(doc, allow_nan=False)  # plain values, no NaN
    assert (doc["run"], doc["algorithm"], doc["seed"], doc["episodes_trained"]) == \
        (str(out), "etd3", 3, 4)
    assert doc["checkpoint"].endswith("checkpoint.bin") and doc["oracle"] is True
    frame = uavrelay.Agent.load(out).evaluate(episodes=2)
    s = doc["summary"]
    assert s["mean_return"] == pytest.approx(frame.attrs["mean_return"])
    assert s["mean_oracle_fraction"] == pytest.approx(frame.attrs["mean_oracle_fraction"])
    assert set(s["baselines"]) == set(uavrelay.BASELINE_POLICIES)
    assert s["oracle_flight_fraction"] == pytest.approx(
        s["mean_return"] / s["baselines"]["oracle_flight"]["return"])
    assert len(doc["episodes"]) == 2
    for e, (_, row) in zip(doc["episodes"], frame.iterrows()):
        assert set(EVALUATION_COLUMNS) <= set(e)
        assert e["return"] == pytest.approx(row["return"])
        assert e["final_uavs"] == [[pytest.approx(row[f"uav0_{a}"]) for a in "xyz"]]
        assert len(e["oracle_uavs"]) == 1 and len(e["oracle_uavs"][0]) == 3
    assert math.isclose(sum(e["return"] for e in doc["episodes"]) / 2, s["mean_return"])


def test_without_the_oracle_its_values_are_none(trained_run):
    out, _ = trained_run
    doc = uavrelay.evaluate(out / "checkpoint.bin", episodes=1, oracle=False)
    assert doc["oracle"] is False and doc["summary"]["mean_oracle_fraction"] is None
    assert doc["summary"]["baselines"] == {}
    assert doc["episodes"][0]["oracle_uavs"] is None
    assert doc["episodes"][0]["oracle_fraction"] is None


def test_bad_arguments_name_the_field(trained_run, tmp_path):
    out, _ = trained_run
    with pytest.raises(ValueError, match="episodes: must be an integer >= 1, got 0"):
        uavrelay.evaluate(out, episodes=0)
    with pytest.raises(uavrelay.Error, match="nowhere"):
        uavrelay.evaluate(tmp_path / "nowhere")
