"""Fine-tuning (train(init=RUN), uavrelay train --init) and many environments
(train.num_envs) from Python and the command line."""
import json
import subprocess
import sys

import numpy as np
import pytest

import uavrelay
from training_config import TINY, quick_yaml

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


def tiny(repo_root, out, seed=0, episodes=2, overrides=None, **kw):
    return uavrelay.train(quick_yaml(repo_root), algo="etd3", seed=seed, episodes=episodes,
                          out=out, progress=False, overrides={**TINY, **(overrides or {})}, **kw)


def greedy(run, obs):
    return uavrelay.Agent.load(run).act(obs)


def test_a_run_initialised_from_another_acts_as_it_at_the_start(tmp_path, repo_root):
    source, tuned = tmp_path / "source", tmp_path / "tuned"
    tiny(repo_root, source, episodes=3)
    # One episode inside the warm-up (20 steps): no update, the networks as loaded.
    tiny(repo_root, tuned, seed=7, episodes=1, init=source)
    env = uavrelay.Agent.load(source).make_env()
    obs, _ = env.reset(seed=5)
    assert np.array_equal(greedy(source, obs), greedy(tuned, obs))
    run = json.loads((tuned / "run.json").read_text())
    assert run["init_from"] == str((source / "checkpoint.bin").resolve())
    assert "init_from" not in json.loads((source / "run.json").read_text())
    # Without init the other seed gives other networks.
    plain = tmp_path / "plain"
    tiny(repo_root, plain, seed=7, episodes=1)
    assert not np.array_equal(greedy(source, obs), greedy(plain, obs))


def test_the_cli_takes_init(tmp_path, repo_root):
    source, tuned = tmp_path / "source", tmp_path / "tuned"
    tiny(repo_root, source, episodes=1)
    sets = [a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]
    cmd = [sys.executable, "-m", "uavrelay", "train", "--config", str(quick_yaml(repo_root)),
           "--episodes", "1", "--seed", "4", "--out", str(tuned), "--init", str(source),
           "--progress", "none", *sets]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    assert json.loads((tuned / "run.json").read_text())["init_from"].endswith("checkpoint.bin")


def test_many_environments_record_one_row_per_episode(repo_root):
    df = tiny(repo_root, None, episodes=4, overrides={"train.num_envs": 2})
    assert df["episode"].tolist() == [1, 2, 3, 4]
    assert df["total_steps"].tolist() == [20, 20, 40, 40]
    with pytest.raises(ValueError, match=r"train.episodes: must be a multiple of "
                                         r"train.num_envs \(2\), got 3"):
        tiny(repo_root, None, episodes=3, overrides={"train.num_envs": 2})
