#!/usr/bin/env python3
"""An independent textbook TD3 in PyTorch, to tell environment problems from
agent problems (docs/learning.md). Not part of the library.

Fujimoto, van Hoof and Meger (ICML 2018) as in their reference code and
CleanRL's td3_continuous_action.py: MLP 256-256 actor and twin critics over
the flattened observation (map and position vector), Adam 3e-4, batch 256,
gamma 0.99, tau 0.005, target smoothing 0.2 clipped at 0.5, policy delay 2,
N(0, 0.1) exploration, 1000 uniform warm-up steps, time limits bootstrapped.
It talks to the environment only through ``uavrelay.UavRelayEnv``, so the
same configuration and overrides give the same task as the C++ agents.

    /usr/bin/python3 bench/references/reference_td3.py --config configs/quick.yaml \
        --seeds 0-4 --episodes 100 --set env.reward.c2=0 --out ref.json

Prints one line per run (greedy return, fraction of the oracle flight, and
the weakest user's power gap to the oracle) and, with --out, writes every
run's greedy evaluation curve as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

HERE = os.path.dirname(os.path.abspath(__file__))
import uavrelay  # noqa: E402


def flat(obs):
    return np.concatenate([obs["map"].ravel(), obs["vector"]]).astype(np.float32)


class Actor(nn.Module):
    def __init__(self, n_in, n_act, width):
        super().__init__()
        self.l1, self.l2 = nn.Linear(n_in, width), nn.Linear(width, width)
        self.l3 = nn.Linear(width, n_act)

    def forward(self, s):
        return torch.tanh(self.l3(F.relu(self.l2(F.relu(self.l1(s))))))


class Critic(nn.Module):
    def __init__(self, n_in, n_act, width):
        super().__init__()
        self.q1 = nn.Sequential(nn.Linear(n_in + n_act, width), nn.ReLU(), nn.Linear(width, width),
                                nn.ReLU(), nn.Linear(width, 1))
        self.q2 = nn.Sequential(nn.Linear(n_in + n_act, width), nn.ReLU(), nn.Linear(width, width),
                                nn.ReLU(), nn.Linear(width, 1))

    def forward(self, s, a):
        sa = torch.cat([s, a], 1)
        return self.q1(sa), self.q2(sa)


def greedy_episode(env, actor, seed):
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        with torch.no_grad():
            a = actor(torch.from_numpy(flat(obs))[None])[0].numpy()
        obs, r, term, trunc, info = env.step(a)
        total += r
        done = term or trunc
    return total, info


def run(config, overrides, seed, episodes, args):
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    ov = [f"seed={seed}", "env.observation.mode=raw"] + list(overrides)
    env = uavrelay.UavRelayEnv(config, overrides=ov)
    eval_env = uavrelay.UavRelayEnv(config, overrides=ov)
    obs, _ = env.reset(seed=seed)
    n_in, n_act = flat(obs).size, env.action_space.shape[0]
    actor, critic = Actor(n_in, n_act, args.width), Critic(n_in, n_act, args.width)
    actor_t, critic_t = Actor(n_in, n_act, args.width), Critic(n_in, n_act, args.width)
    actor_t.load_state_dict(actor.state_dict())
    critic_t.load_state_dict(critic.state_dict())
    opt_a = torch.optim.Adam(actor.parameters(), lr=args.lr)
    opt_c = torch.optim.Adam(critic.parameters(), lr=args.lr)
    cap = episodes * env.spec_steps if hasattr(env, "spec_steps") else 1_000_000
    S = np.zeros((cap, n_in), np.float32)
    A = np.zeros((cap, n_act), np.float32)
    R = np.zeros(cap, np.float32)
    S2 = np.zeros((cap, n_in), np.float32)
    size, total_steps, updates = 0, 0, 0
    curve = []
    baselines = uavrelay.baseline_returns(eval_env, episodes=1)
    eval_seed = baselines["hover"]["episodes"][0]["seed"]  # the trainer's evaluation seed
    start = time.time()
    for ep in range(1, episodes + 1):
        obs, _ = env.reset()
        s, done = flat(obs), False
        while not done:
            if total_steps < args.warmup:
                a = rng.uniform(-1, 1, n_act).astype(np.float32)
            else:
                with torch.no_grad():
                    a = actor(torch.from_numpy(s)[None])[0].numpy()
                a = np.clip(a + rng.normal(0, args.expl, n_act), -1, 1).astype(np.float32)
            obs, r, term, trunc, _ = env.step(a)
            s2 = flat(obs)
            i = size % cap
            S[i], A[i], R[i], S2[i] = s, a, r * args.reward_scale, s2
            size = min(size + 1, cap)
            s, total_steps, done = s2, total_steps + 1, term or trunc
            if total_steps >= args.warmup:
                idx = rng.integers(0, size, args.batch)
                bs, ba = torch.from_numpy(S[idx]), torch.from_numpy(A[idx])
                br, bs2 = torch.from_numpy(R[idx])[:, None], torch.from_numpy(S2[idx])
                with torch.no_grad():
                    noise = (torch.randn_like(ba) * 0.2).clamp(-0.5, 0.5)
                    a2 = (actor_t(bs2) + noise).clamp(-1, 1)
                    q1t, q2t = critic_t(bs2, a2)
                    y = br + args.gamma * torch.min(q1t, q2t)
                q1, q2 = critic(bs, ba)
                loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
                opt_c.zero_grad()
                loss.backward()
                opt_c.step()
                updates += 1
                if updates % 2 == 0:
                    la = -critic(bs, actor(bs))[0].mean()
                    opt_a.zero_grad()
                    la.backward()
                    opt_a.step()
                    with torch.no_grad():
                        for p, pt in zip(actor.parameters(), actor_t.parameters()):
                            pt.mul_(1 - args.tau).add_(args.tau * p)
                        for p, pt in zip(critic.parameters(), critic_t.parameters()):
                            pt.mul_(1 - args.tau).add_(args.tau * p)
        if ep % args.eval_every == 0 or ep == episodes:
            ret, info = greedy_episode(eval_env, actor, eval_seed)
            curve.append({"episode": ep, "return": ret,
                          "min_power_dbm": float(info["min_user_power_dbm"])})
    last = curve[-1]
    oracle = baselines["oracle_flight"]
    return {"seed": seed, "curve": curve, "greedy_return": last["return"],
            "oracle_fraction": last["return"] / oracle["return"],
            "min_power_gap_db": oracle["min_power_dbm"] - last["min_power_dbm"],
            "baselines": {k: v["return"] for k, v in baselines.items()
                          if k in uavrelay.BASELINE_POLICIES},
            "wall_s": time.time() - start}


def parse_seeds(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default=os.path.join(HERE, "..", "..", "configs", "quick.yaml"))
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--eval-every", type=int, default=10)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--tau", type=float, default=0.005)
    p.add_argument("--expl", type=float, default=0.1)
    p.add_argument("--width", type=int, default=256)
    p.add_argument("--warmup", type=int, default=1000)
    p.add_argument("--reward-scale", type=float, default=1.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    overrides = args.set
    results = []
    for seed in parse_seeds(args.seeds):
        r = run(args.config, overrides, seed, args.episodes, args)
        results.append(r)
        print(f"seed {seed}: greedy {r['greedy_return']:.1f}, oracle flight "
              f"{r['baselines']['oracle_flight']:.1f} ({r['oracle_fraction']:.3f}), hover "
              f"{r['baselines']['hover']:.1f}, random {r['baselines']['random']:.1f}, "
              f"min-power gap {r['min_power_gap_db']:.1f} dB, {r['wall_s']:.0f} s", flush=True)
    fr = np.array([r["oracle_fraction"] for r in results])
    gap = np.array([r["min_power_gap_db"] for r in results])
    print(f"mean oracle fraction {fr.mean():.3f} (min {fr.min():.3f}), "
          f"mean min-power gap {gap.mean():.1f} dB over {len(results)} seeds")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"args": vars(args), "runs": results}, f, indent=1)


if __name__ == "__main__":
    main()
