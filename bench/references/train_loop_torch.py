"""The training loop a typical user would write in Python: uavrelay.UavRelayEnv,
the PyTorch E-TD3 agent of bench/references/etd3_update_torch.py and a NumPy
prioritized replay; the Python side of part `train` (bench/parts/train_loop.py).

The agent is `tuned` (Adam(foreach=True), foreach Polyak, Q1 frozen for the
actor step; the same update code, built here at the quick preset's widths
agent.conv_channels [16, 32, 32] and agent.dense [256, 128, 128]). The replay
follows the C++ one (cpp/src/replay/prioritized_replay.cpp): a sum tree over
the slots, new transitions at the running maximum priority, stratified draws
(one uniform prefix per 1/batch of the total), importance weights
(N P(i))^-beta over the batch maximum, beta linear from 0.4 to 1 over 50,000
sampled batches, priorities (|Q1 - y| + 1e-6)^0.6 with the largest |delta| for
an index drawn twice. It stores (s, a, r, terminated, s') per transition, as a
user would (the C++ replay keeps one frame per step and rebuilds stacks by
index).

Schedule (from the trainer: cpp/include/uavrelay/rl/trainer.hpp):
agent.warmup_steps uniform random actions first, then pi(s) + N(0, sigma)
clipped (sigma decaying per episode), after every step once past the warm-up
updates_per_step updates on a batch drawn from the replay, priorities fed
back. python_loop returns the episode end times and, for the timed episodes,
the time of each phase (act, env, replay, update).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
CONFIG = ROOT / "configs" / "quick.yaml"
SEED = 0

if str(BENCH) not in sys.path:
    sys.path.insert(0, str(BENCH))


def _etd3():
    """bench/references/etd3_update_torch.py, imported without its side effect on this
    process's environment (it sets OPENBLAS_NUM_THREADS from --threads in
    sys.argv, which would leak into a driver such as bench/run.py; the
    measuring processes set their threads in their environment)."""
    saved = os.environ.get("OPENBLAS_NUM_THREADS")
    from references import etd3_update_torch

    if saved is None:
        os.environ.pop("OPENBLAS_NUM_THREADS", None)
    else:
        os.environ["OPENBLAS_NUM_THREADS"] = saved
    return etd3_update_torch


# ---- the Python side: a loop a user would write ------------------------------------

class SumTree:
    """Sums of priorities over a power-of-two leaf array (as
    cpp/src/replay/sum_tree.cpp); batch updates and searches NumPy-vectorised over
    the indices, one tree level per step."""

    def __init__(self, capacity):
        import numpy as np

        self.np = np
        self.depth = max(0, (capacity - 1).bit_length())
        self.leaves = 1 << self.depth
        self.tree = np.zeros(2 * self.leaves)

    def set_one(self, slot, priority):
        t = self.tree
        j = slot + self.leaves
        t[j] = priority
        j //= 2
        while j >= 1:
            t[j] = t[2 * j] + t[2 * j + 1]
            j //= 2

    def set(self, slots, priorities):
        """Repeated slots: the last value wins (NumPy assignment order)."""
        t = self.tree
        j = slots + self.leaves
        t[j] = priorities
        for _ in range(self.depth):  # a parent listed twice gets the same sum twice
            j = j // 2
            t[j] = t[2 * j] + t[2 * j + 1]

    def total(self):
        return self.tree[1]

    def get(self, slots):
        return self.tree[slots + self.leaves]

    def find(self, prefix):
        """The leaf of each prefix sum: left unless prefix >= the left sum and the
        right subtree is not empty (rounding), as SumTree::Find."""
        np = self.np
        t = self.tree
        u = np.array(prefix, dtype=np.float64)
        j = np.ones(len(u), dtype=np.int64)
        for _ in range(self.depth):
            j2 = 2 * j
            left = t[j2]
            right = (u >= left) & (t[j2 + 1] > 0.0)
            u -= left * right
            j = j2 + right
        return j - self.leaves


class PrioritizedReplay:
    """Proportional prioritized replay in NumPy, following
    cpp/src/replay/prioritized_replay.cpp (see the module docstring)."""

    def __init__(self, capacity, map_shape, vector_size, action_size, alpha, eps, beta0,
                 beta_steps, seed):
        import numpy as np

        self.np = np
        f = np.float32
        self.maps = np.zeros((capacity,) + tuple(map_shape), f)
        self.vectors = np.zeros((capacity, vector_size), f)
        self.actions = np.zeros((capacity, action_size), f)
        self.rewards = np.zeros((capacity, 1), f)
        self.dones = np.zeros((capacity, 1), f)
        self.next_maps = np.zeros((capacity,) + tuple(map_shape), f)
        self.next_vectors = np.zeros((capacity, vector_size), f)
        self.tree = SumTree(capacity)
        self.capacity, self.size, self.pos = capacity, 0, 0
        self.alpha, self.eps, self.beta0, self.beta_steps = alpha, eps, beta0, beta_steps
        self.max_priority, self.sample_calls = 1.0, 0
        self.rng = np.random.default_rng(seed)

    def __len__(self):
        return self.size

    def add(self, obs, action, reward, terminated, next_obs):
        i = self.pos
        self.maps[i] = obs["map"]
        self.vectors[i] = obs["vector"]
        self.actions[i] = action
        self.rewards[i] = reward
        self.dones[i] = float(terminated)
        self.next_maps[i] = next_obs["map"]
        self.next_vectors[i] = next_obs["vector"]
        self.tree.set_one(i, self.max_priority)
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch):
        """(tensors m, v, a, r, d, m2, v2, w as etd3_update_torch.ETD3.update takes
        them, indices)."""
        import torch

        np = self.np
        total = self.tree.total()
        segment = total / batch
        prefix = np.minimum((np.arange(batch) + self.rng.random(batch)) * segment, total)
        idx = self.tree.find(prefix)
        t = min(1.0, self.sample_calls / self.beta_steps) if self.beta_steps > 0 else 1.0
        beta = self.beta0 + (1.0 - self.beta0) * t
        w = (self.size * (self.tree.get(idx) / total)) ** -beta
        w = (w / w.max()).astype(np.float32)[:, None]
        self.sample_calls += 1
        b = tuple(torch.from_numpy(x[idx]) for x in (
            self.maps, self.vectors, self.actions, self.rewards, self.dones,
            self.next_maps, self.next_vectors)) + (torch.from_numpy(w),)
        return b, idx

    def update_priorities(self, idx, td_errors):
        np = self.np
        p = np.clip((np.abs(td_errors).astype(np.float64) + self.eps) ** self.alpha,
                    np.finfo(np.float64).tiny, 1e250)
        order = np.argsort(p, kind="stable")  # an index drawn twice: the largest last
        self.tree.set(idx[order], p[order])
        self.max_priority = max(self.max_priority, float(p.max()))


def agent_widths(options):
    e = _etd3()

    convs = e.convs_from(options["conv_channels"], options["conv_kernels"],
                         options["conv_strides"])
    return convs, tuple(options["dense"])


def make_python_side(options, seed=SEED):
    """The environment, the PyTorch E-TD3 agent and the replay, as the loop uses them."""
    import uavrelay
    e = _etd3()

    env = uavrelay.UavRelayEnv(str(CONFIG), overrides={
        "seed": seed, "env.observation.mode": options["observation"]})
    rows, cols = env.observation_space["map"].shape
    convs, dense = agent_widths(options)
    agent = e.ETD3(rows, cols, tuned=True, convs=convs, dense=dense,
                   actor_lr=options["actor_lr"], critic_lr=options["critic_lr"],
                   gamma=options["gamma"], preactivation_penalty=options["preactivation_penalty"])
    replay = PrioritizedReplay(options["replay_capacity"], (rows, cols),
                               env.observation_space["vector"].shape[0],
                               env.action_space.shape[0], options["per_alpha"],
                               options["per_eps"], options["per_beta0"],
                               options["per_beta_steps"], seed + 103)
    return env, agent, replay


def parameter_count(agent):
    return sum(p.numel() for m in (agent.actor, agent.critic) for p in m.parameters())


def python_loop(options, warmup_episodes, steady_episodes, timed_episodes):
    """The loop; returns the episode end times and the timed window's phases."""
    import numpy as np
    import torch

    torch.manual_seed(SEED)
    env, agent, replay = make_python_side(options)
    rng = np.random.default_rng(SEED + 102)
    warmup, batch = options["warmup_steps"], options["batch_size"]
    sigma0, decay, floor = (options["exploration_noise"], options["noise_decay"],
                            options["noise_min"])
    n_act = env.action_space.shape[0]
    first_timed = warmup_episodes + steady_episodes
    phases = dict.fromkeys(("act", "env", "replay", "update"), 0.0)
    clock = time.perf_counter
    total_steps, updates, updates_timed = 0, 0, 0
    ends = []
    t_start = clock()
    for episode in range(first_timed + timed_episodes):
        timed = episode >= first_timed
        obs, _ = env.reset()
        sigma = max(min(floor, sigma0), sigma0 * decay ** episode)
        while True:
            t0 = clock()
            if total_steps < warmup:
                action = rng.uniform(-1.0, 1.0, n_act).astype(np.float32)
            else:
                with torch.no_grad():
                    a = agent.actor(torch.from_numpy(obs["map"])[None],
                                    torch.from_numpy(obs["vector"])[None])[0].numpy()
                action = np.clip(a + rng.normal(0.0, sigma, n_act), -1.0, 1.0).astype(
                    np.float32)
            t1 = clock()
            next_obs, reward, terminated, truncated, _ = env.step(action)
            t2 = clock()
            replay.add(obs, action, reward, terminated, next_obs)
            obs = next_obs
            total_steps += 1
            t3 = clock()
            t_replay, t_update = t3 - t2, 0.0
            if total_steps > warmup and len(replay) >= batch:
                for _ in range(int(options["updates_per_step"])):  # integers only here
                    u0 = clock()
                    b, idx = replay.sample(batch)
                    u1 = clock()
                    _, td = agent.update(b)
                    u2 = clock()
                    replay.update_priorities(idx, td)
                    t_replay += clock() - u2 + (u1 - u0)
                    t_update += u2 - u1
                    updates += 1
                    updates_timed += timed
            if timed:
                phases["act"] += t1 - t0
                phases["env"] += t2 - t1
                phases["replay"] += t_replay
                phases["update"] += t_update
            if terminated or truncated:
                break
        ends.append(clock() - t_start)
    return {"episode_end_s": ends, "phases_s": phases, "total_steps": total_steps,
            "updates": updates, "updates_timed": updates_timed,
            "parameters": parameter_count(agent),
            "map_shape": list(env.observation_space["map"].shape),
            "vector_size": int(env.observation_space["vector"].shape[0]),
            "batch_size": batch, "updates_per_step": int(options["updates_per_step"]),
            "replay": "prioritized (proportional, NumPy sum tree)"}
