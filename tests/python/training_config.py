"""Tiny training configurations shared by the training, agent and CLI tests.

configs/quick.yaml shrunk so that an episode takes milliseconds: 8 x 8 maps,
10-step episodes, 5 users, the normalised_min r3, networks of a few hundred parameters, updates
after 20 warm-up steps, an evaluation every 2 episodes and a checkpoint after
every episode.
"""
import os

TINY = {
    "env.grid.cells": 8,
    "env.episode.steps": 10,
    "env.users.count": 5,
    "env.pca.warmup_maps": 10,
    "env.pca.fit_batch_maps": 10,
    # A reward whose hover value is positive, so that the fraction of the
    # oracle's value is defined (with the printed r3 it is negative).
    "env.reward.r3": "normalised_min",
    "agent.dense": [32, 32],
    "agent.conv_channels": [4, 4, 4],
    "agent.warmup_steps": 20,
    "agent.batch_size": 16,
    "agent.replay_capacity": 2000,
    "train.eval_every": 2,
    "train.checkpoint_every": 1,
}


def quick_yaml(repo_root):
    return os.path.join(repo_root, "configs", "quick.yaml")


def set_args(overrides):
    """--set KEY=VALUE arguments for the command line."""
    args = []
    for key, value in overrides.items():
        if isinstance(value, list):
            value = "[" + ", ".join(str(v) for v in value) + "]"
        args += ["--set", f"{key}={value}"]
    return args
