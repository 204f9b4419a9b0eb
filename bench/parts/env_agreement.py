"""The environment with the vectorised coverage kernels against the scalar path.

Part of `make bench` (bench/run.py, `env` part): before the environment is
timed, the same episode is stepped twice, with uavrelay.set_simd(True) and
set_simd(False): 64 x 64 cells, Bullington diffraction, raw observation,
fixed random actions. Rewards, coverage maps and the whole observation must
agree (maps to one float32 step per cell, rewards and observations to
1e-9 relative); otherwise the run stops with exit status 1. The compressed
observations are not compared: their PCA basis is refitted from the maps,
which is a second, independent computation of the same numbers.

    .venv/bin/python bench/parts/env_agreement.py
"""
from __future__ import annotations

import json
import sys

import numpy as np

import uavrelay

STEPS = 100
CELLS = 64
REL_TOL = 1e-9


def _episode(enabled: bool):
    uavrelay.set_simd(enabled)
    env = uavrelay.UavRelayEnv(overrides={"env.grid.cells": CELLS,
                                          "env.observation.mode": "raw",
                                          "env.radio.diffraction": "bullington",
                                          "env.episode.steps": STEPS})
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(5)
    rewards, maps, vectors = [], [env.coverage_map_dbm.copy()], [obs["vector"].copy()]
    for _ in range(STEPS):
        obs, reward, terminated, truncated, _ = env.step(
            rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        rewards.append(reward)
        maps.append(env.coverage_map_dbm.copy())
        vectors.append(obs["vector"].copy())
        if terminated or truncated:
            break
    return np.array(rewards), np.array(maps), np.array(vectors)


def run() -> dict:
    kernel = uavrelay.simd_kernel()
    if kernel == "scalar":
        return {"kernel": kernel, "passed": True, "skipped": "no vectorised kernel"}
    try:
        ref = _episode(False)
        fast = _episode(True)
    finally:
        uavrelay.set_simd(True)
    r_ref, m_ref, v_ref = ref
    r_fast, m_fast, v_fast = fast
    steps = np.abs(m_fast.astype(np.float64) - m_ref) / np.spacing(np.abs(m_ref))

    def rel(a, b):
        return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-30)))

    out = {"kernel": kernel, "steps": int(len(r_ref)), "cells": CELLS,
           "diffraction": "bullington",
           "max_map_float32_steps": float(steps.max()),
           "map_cells_differing": int(np.count_nonzero(m_fast != m_ref)),
           "max_reward_rel_diff": rel(r_fast, r_ref),
           "max_vector_rel_diff": rel(v_fast, v_ref)}
    out["passed"] = (r_ref.shape == r_fast.shape and out["max_map_float32_steps"] <= 1.0001
                     and out["max_reward_rel_diff"] <= REL_TOL
                     and out["max_vector_rel_diff"] <= REL_TOL)
    return out


def describe(a: dict) -> str:
    if a.get("skipped"):
        return f"Agreement: skipped ({a['skipped']})."
    return (f"**Agreement** (`bench/parts/env_agreement.py`, checked before timing): one "
            f"episode of {a['steps']} steps at {a['cells']} x {a['cells']}, "
            f"{a['diffraction']}, with the "
            f"`{a['kernel']}` kernels and with the scalar path: "
            f"{'passed' if a['passed'] else 'FAILED'}; {a['map_cells_differing']} map cells "
            f"differ (at most {a['max_map_float32_steps']:.0f} float32 step), rewards differ by "
            f"{a['max_reward_rel_diff']:.2g} relative, observation vectors by "
            f"{a['max_vector_rel_diff']:.2g}.")


if __name__ == "__main__":
    result = run()
    print(json.dumps(result, indent=2))
    print(describe(result))
    sys.exit(0 if result["passed"] else 1)
