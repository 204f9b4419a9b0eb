"""Learning regression: E-TD3 with the library's default formulation must
beat hovering at the start within a few dozen episodes, on every one of
three seeds of a tiny preset (8 x 8 maps, 20-step episodes, small networks),
and close 40% of the way to the oracle flight on average over them.

The preset is configs/quick.yaml shrunk, so it exercises the same reward,
bounds handling and agent options; a change that breaks learning (a sign, a
saturated actor, a reward that rewards pushing into the bounds) drops the
greedy return to or below hovering's. The seeds are the first three whose
scenario has something to learn (hovering at the start earns less than 70%
of the oracle flight); the margins ask for 10% of the way from hovering to
the oracle flight on each, and 40% on average (one seed's share moves by
tens of points with the float rounding of its updates: docs/testing.md).
"""
import functools
import pytest

import uavrelay

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

TINY_LEARNING = {
    "env.grid.cells": 8,
    "env.episode.steps": 20,
    "env.pca.warmup_maps": 10,
    "env.pca.fit_batch_maps": 10,
    "agent.conv_channels": [4, 8, 8],
    "agent.dense": [64, 64, 64],
    "agent.warmup_steps": 200,
    "agent.warmup_hold_steps": 4,  # the quick preset's 10 of 50 steps, on 20-step episodes
    # Ten warm-up episodes from above the BS: the margins of docs/testing.md.
    "agent.warmup_start": "env",
    "agent.replay_capacity": 5000,
    "train.eval_every": 5,
    "train.checkpoint_every": 100,
}
EPISODES = 40


@functools.lru_cache(maxsize=None)
def learnable_seeds(config, count=3, setting=()):
    """The first ``count`` seeds whose scenario has something to learn
    (``setting``: (key, value) pairs on top of the tiny preset)."""
    seeds = []
    for seed in range(100):
        env = uavrelay.UavRelayEnv(config, overrides={**TINY_LEARNING, **dict(setting),
                                                      "seed": seed,
                                                      "env.observation.mode": "raw"})
        b = uavrelay.baseline_returns(env, policies=["hover", "oracle_flight"])
        if b["hover"]["return"] < 0.7 * b["oracle_flight"]["return"]:
            seeds.append(seed)
        if len(seeds) == count:
            return tuple(seeds)
    raise AssertionError("fewer than 3 of 100 seeds have something to learn")


def share_of_the_way(config, seed, tmp_path, setting=(), episodes=EPISODES):
    """(greedy - hover) / (oracle flight - hover) of E-TD3 after ``episodes``."""
    out = tmp_path / f"etd3-{seed}"
    uavrelay.train(config, algo="etd3", seed=seed, episodes=episodes, out=out, progress=False,
                   overrides={**TINY_LEARNING, **dict(setting)})
    ev = uavrelay.Agent.load(out).evaluate(episodes=1)
    b = ev.attrs["baselines"]
    hover, flight = b["hover"]["return"], b["oracle_flight"]["return"]
    assert flight > hover  # the scenario has something to learn
    return (ev.attrs["mean_return"] - hover) / (flight - hover)


def test_etd3_beats_hovering(tmp_path, repo_root):
    config = f"{repo_root}/configs/quick.yaml"
    shares = {seed: share_of_the_way(config, seed, tmp_path) for seed in learnable_seeds(config)}
    text = ", ".join(f"seed {k}: {100 * v:.0f}%" for k, v in shares.items())
    assert min(shares.values()) > 0.1, text
    assert sum(shares.values()) / len(shares) > 0.4, text
