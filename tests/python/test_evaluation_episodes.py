"""`uavrelay evaluate --episodes N`: N distinct evaluation seeds, a note when the
run has one scenario, and --redraw for N different scenarios."""
import json

import numpy as np
import pytest

import uavrelay
from uavrelay import cli
from uavrelay.evaluation_redraw import evaluate_redrawn
from benchmark_setup import train_tiny

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


@pytest.fixture(scope="module")
def per_run(tmp_path_factory, repo_root):
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "per_run")


def test_n_episodes_have_n_distinct_exact_seeds(per_run):
    doc = uavrelay.evaluate(per_run, episodes=3, oracle=False)
    frame = uavrelay.Agent.load(per_run).evaluate(episodes=3, oracle=False, baselines=False)
    seeds = [e["seed"] for e in doc["episodes"]]
    assert seeds == [int(s) for s in frame["seed"]]  # 64-bit seeds, not rounded through float
    assert seeds == [seeds[0], seeds[0] + 1, seeds[0] + 2]
    assert doc["scenario_redraw"] == "per_run" and doc["redraw"] is False


def test_a_per_run_scenario_is_said_and_redraw_gives_other_scenarios(per_run, capsys):
    assert cli.main(["evaluate", "--run", str(per_run), "--episodes", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("the 3 seeds give the same episode; --redraw evaluates 3 "
                             "different scenarios")
    assert lines[1].startswith("episode 0 (seed ")
    assert cli.main(["evaluate", "--run", str(per_run), "--episodes", "3", "--redraw"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "; 3 scenarios redrawn per episode" in lines[0]
    assert cli.main(["evaluate", "--run", str(per_run), "--episodes", "3", "--redraw",
                     "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["redraw"] is True
    oracle = [e["oracle_min_user_power_dbm"] for e in doc["episodes"]]
    assert len(set(oracle)) == 3  # three scenarios, three oracle answers
    same = uavrelay.evaluate(per_run, episodes=3)
    assert len({e["oracle_min_user_power_dbm"] for e in same["episodes"]}) == 1
    assert [e["seed"] for e in doc["episodes"]] == [e["seed"] for e in same["episodes"]]
    assert set(doc["summary"]["baselines"]) == set(uavrelay.BASELINE_POLICIES)


def test_redraw_of_a_per_episode_run_is_its_own_evaluation(tmp_path, repo_root):
    # On a run that already redraws per episode, the Python episodes of
    # --redraw must be the C++ evaluation's, column for column.
    run = train_tiny(repo_root, tmp_path / "per_episode",
                     overrides={"env.scenario.redraw": "per_episode"})
    agent = uavrelay.Agent.load(run)
    frame = agent.evaluate(episodes=3)
    rows, summary = evaluate_redrawn(agent, 3)
    for e, (_, row) in zip(rows, frame.iterrows()):
        for key in ("return", "min_user_power_dbm", "mean_user_power_dbm", "coverage",
                    "final_hover_reward", "oracle_hover_reward", "oracle_fraction",
                    "oracle_min_user_power_dbm", "min_power_gap_db"):
            assert e[key] == pytest.approx(row[key], rel=1e-9, abs=1e-9), key
        np.testing.assert_allclose(e["final_uavs"][0], [row[f"uav0_{a}"] for a in "xyz"])
    assert summary["mean_return"] == pytest.approx(frame.attrs["mean_return"])
    assert summary["oracle_flight_fraction"] == pytest.approx(
        frame.attrs["oracle_flight_fraction"])
    for k, v in frame.attrs["baselines"].items():
        assert summary["baselines"][k] == pytest.approx(v)
