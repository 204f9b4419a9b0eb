"""Corrupt checkpoints, resumes with other settings, bad training arguments and
bad observations for a trained agent raise uavrelay.Error or ValueError
naming the problem.

The errors are those of docs/usage.md, "Python API"."""
import shutil

import numpy as np
import pytest

import uavrelay

from .common import corrupt, quick_yaml


TINY_TRAIN = {"env.grid.cells": 8, "env.episode.steps": 5, "train.episodes": 1,
              "agent.warmup_steps": 5, "env.users.count": 3, "env.pca.warmup_maps": 10,
              "env.pca.fit_batch_maps": 10, "agent.dense": [16, 16],
              "agent.conv_channels": [2, 2, 2], "agent.batch_size": 4,
              "agent.replay_capacity": 200, "train.eval_every": 1, "train.eval_episodes": 1,
              "train.checkpoint_every": 1}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    out = tmp_path_factory.mktemp("bad_input_runs") / "run"
    uavrelay.train(quick_yaml(), algo="etd3", seed=0, out=str(out), progress=False,
                   overrides=TINY_TRAIN)
    assert (out / "checkpoint.bin").is_file()
    return out


CKPT_CORRUPTIONS = ["empty", "truncated_header", "truncated", "truncated_last_byte",
                    "flipped_magic", "flipped_middle", "flipped_size", "version", "trailing",
                    "text"]


@pytest.mark.parametrize("how", CKPT_CORRUPTIONS)
def test_corrupt_checkpoint(tmp_path, tiny_run, how):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    ckpt = run / "checkpoint.bin"
    ckpt.write_bytes(corrupt(ckpt.read_bytes(), how))
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.checkpoint_info(str(run))
    assert "checkpoint.bin" in str(info.value), str(info.value)
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.Agent.load(str(run))
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.train(quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=dict(TINY_TRAIN, **{"train.episodes": 2}))
    # The good run still loads.
    assert uavrelay.checkpoint_info(str(tiny_run))["episodes_done"] == 1


@pytest.mark.parametrize("change, words", [
    ({"env.grid.cells": 16}, ["another configuration", "cells: 8", "cells: 16"]),
    ({"agent.dense": [8, 8]}, ["another configuration", "dense"]),
    ({"env.users.count": 4}, ["another configuration", "count"]),
])
def test_resume_with_other_settings(tmp_path, tiny_run, change, words):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    overrides = dict(TINY_TRAIN, **{"train.episodes": 2})
    overrides.update(change)
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.train(quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_resume_with_other_algorithm_and_seed(tmp_path, tiny_run):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    overrides = dict(TINY_TRAIN, **{"train.episodes": 2})
    with pytest.raises(uavrelay.Error, match="td3"):
        uavrelay.train(quick_yaml(), algo="td3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    with pytest.raises(uavrelay.Error, match="seed"):
        uavrelay.train(quick_yaml(), algo="etd3", seed=7, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    with pytest.raises(uavrelay.Error, match="checkpoint"):
        uavrelay.train(quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       overrides=overrides)


def test_checkpoint_of_a_directory_or_missing(tmp_path):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    (tmp_path / "empty_run").mkdir()
    with pytest.raises(uavrelay.Error, match="empty_run"):
        uavrelay.checkpoint_info(str(tmp_path / "empty_run"))
    (tmp_path / "dir_run" / "checkpoint.bin").mkdir(parents=True)
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.Agent.load(str(tmp_path / "dir_run"))


@pytest.mark.parametrize("kwargs, words", [
    ({"episodes": -1}, ["episodes"]),
    ({"episodes": 0}, ["episodes"]),
    ({"algo": "nope"}, ["algo"]),
    ({"overrides": {"train.episodes": 2 ** 70}}, ["train.episodes"]),
    ({"overrides": {"agent.actor_lr": float("nan")}}, ["agent.actor_lr"]),
    ({"overrides": {"agent.batch_size": -4}}, ["agent.batch_size"]),
])
def test_bad_train_arguments(tmp_path, kwargs, words):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    args = {"algo": "etd3", "seed": 0, "out": str(tmp_path / "r"), "progress": False,
            "overrides": TINY_TRAIN}
    if "overrides" in kwargs:
        kwargs = {"overrides": dict(TINY_TRAIN, **kwargs["overrides"])}
    args.update(kwargs)
    with pytest.raises(ValueError) as info:
        uavrelay.train(quick_yaml(), **args)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_agent_act_bad_observation(tiny_run):
    agent = uavrelay.Agent.load(str(tiny_run))
    env = agent.make_env()
    obs, _ = env.reset(seed=0)
    bad = {"map": np.full_like(obs["map"], np.nan), "vector": obs["vector"]}
    with pytest.raises(ValueError):
        agent.act(bad)
    with pytest.raises(ValueError):
        agent.act({"map": obs["map"][..., :-1], "vector": obs["vector"]})
    assert np.all(np.isfinite(agent.act(obs)))
