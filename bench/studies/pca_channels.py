#!/usr/bin/env python3
"""docs/generalisation.md, "Observation": PCA in rows mode (4 of 16
components, configs/quick.yaml's 22%) of each map channel, fitted on the
channel's maps of 200 training scenarios (3 random positions each): the
share of the maps' energy (about the training mean) that the 4 components
keep, on those maps and on 200 held-out scenarios' maps.

    .venv/bin/python bench/studies/pca_channels.py
"""
from pathlib import Path

import numpy as np
import uavrelay

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "generalist.yaml"
CH = ["coverage", "users", "terrain", "user_power"]


def maps(split, n, first):
    env = uavrelay.UavRelayEnv(str(CONFIG), overrides={
        "env.observation.channels": CH, "env.scenario.split": split,
        "env.terrain.split": split, "env.terrain.pool_size": 200})
    out = []
    rng = np.random.default_rng(first)
    for s in range(first, first + n):
        obs, _ = env.reset(seed=s)
        for _ in range(3):  # a few random positions per scenario
            obs, *_ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        out.append(obs["map"].reshape(len(CH), 16, 16))
    return np.array(out)


train, held = maps("train", 200, 0), maps("heldout", 200, 0)
print("| channel | share of the map's energy kept, training maps | held-out maps |")
print("|---|---|---|")
for c, name in enumerate(CH):
    x = train[:, c].reshape(-1, 16)  # rows mode: every row a sample
    mean = x.mean(0)
    _, _, vt = np.linalg.svd(x - mean, full_matrices=False)
    basis = vt[:4]

    def kept(m):
        y = m[:, c].reshape(-1, 16) - mean
        r = y - (y @ basis.T) @ basis
        return 1 - np.sum(r ** 2) / np.sum(y ** 2)
    print(f"| {name} | {100 * kept(train):.1f}% | {100 * kept(held):.1f}% |")
