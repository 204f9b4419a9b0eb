"""One E-TD3 update in plain PyTorch (Python), against bench/etd3_update_bench (LibTorch).

The reference a Python user would write: Fujimoto et al.'s TD3.py (actor, twin
critic, target copies, torch.optim.Adam, Polyak by a loop over parameters)
with the networks of Table 1 of the paper and the E-TD3 update of its
Algorithm 1: target policy smoothing (noise 0.2 clipped at 0.5), clipped
double-Q target, Huber critic loss (delta 1) weighted by PER importance
weights, |Q1 - y| returned for the priorities, actor and targets updated
every 2 critic updates. The batch (100 transitions) is drawn once; sampling
is not timed on either side. Shapes, as bench/etd3_update_bench.cpp:

    raw16      16 x 16 raw map              (TD3)
    pca16      16 x 4   compressed map, k = ceil(0.22 * 16) = 4   (TD3-PCA)
    stack16    16 x 16  stack of 4 compressed maps, 4k = 16       (E-TD3)
    raw32      32 x 32
    pca32      32 x 8   k = ceil(0.22 * 32) = 8
    stack32    32 x 32  4k = 32

(with k = ceil(0.22 G) the E-TD3 stack has the raw map's shape; both rows
are kept so the table reads like the C++ one). Vector: 3 x (1 BS + 1 UAV +
15 users) = 51; action 3.

Two Python variants are timed: "plain" (torch.optim.Adam defaults, which on
CPU in torch 1.13 is the per-parameter loop, and Fujimoto's Polyak loop
`tp.data.copy_(tau * p.data + (1 - tau) * tp.data)`), and "foreach"
(Adam(foreach=True) and torch._foreach_mul_/_foreach_add_ for Polyak), the
best a Python user gets without writing kernels.

    /usr/bin/python3 bench/etd3_update_torch.py [--threads 1] [--seconds 3]
        [--shapes raw16,stack32] [--cpp build-rl/bench/etd3_update_bench]
        [--json FILE]

With --cpp it also runs the LibTorch benchmark (same shapes and threads)
and prints both side by side with the ratio.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time


def _threads_argument() -> str:
    for i, a in enumerate(sys.argv):
        if a == "--threads" and i + 1 < len(sys.argv):
            return sys.argv[i + 1]
        if a.startswith("--threads="):
            return a.split("=", 1)[1]
    return "1"


# torch.set_num_threads does not reach OpenBLAS's own thread pool (the GEMMs):
# give it the same count before torch loads it, as SetComputeThreads does in C++.
os.environ["OPENBLAS_NUM_THREADS"] = _threads_argument()

import torch  # noqa: E402
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

VECTOR = 51
ACTION = 3
BATCH = 100


def shapes():
    out = {}
    for g in (16, 32):
        k = math.ceil(0.22 * g)
        out[f"raw{g}"] = (g, g)
        out[f"pca{g}"] = (g, k)
        out[f"stack{g}"] = (g, 4 * k)
    return out


# Table 1: Conv2d(1,32,k4,s2) - Conv2d(32,64,k2,s1) - Conv2d(64,64,k1,s1).
CONVS = ((1, 32, 4, 2), (32, 64, 2, 1), (64, 64, 1, 1))


def conv_stack(rows, cols):
    """The convolutions and the flattened size. As in cpp/src/rl/networks.cpp, a
    dimension smaller than a kernel is zero-padded by ceil((k - n) / 2) on each
    side, the least that leaves an output of at least 1 (16 x 4 maps)."""
    layers = []
    for cin, cout, k, s in CONVS:
        ph = max(0, -(-(k - rows) // 2))
        pw = max(0, -(-(k - cols) // 2))
        layers.append(nn.Conv2d(cin, cout, k, s, padding=(ph, pw)))
        rows = (rows + 2 * ph - k) // s + 1
        cols = (cols + 2 * pw - k) // s + 1
    return nn.ModuleList(layers), CONVS[-1][1] * rows * cols


class Net(nn.Module):
    """Conv stack - flatten - concat(vector [, action]) - 512 - 256 - 256 - out."""

    def __init__(self, rows, cols, extra, out, tanh):
        super().__init__()
        self.convs, flat = conv_stack(rows, cols)
        widths = [flat + extra, 512, 256, 256]
        self.dense = nn.ModuleList([nn.Linear(a, b) for a, b in zip(widths, widths[1:])])
        self.out = nn.Linear(256, out)
        self.tanh = tanh

    def forward(self, m, v, a=None):
        x = m.unsqueeze(1)
        for c in self.convs:
            x = F.leaky_relu(c(x), 0.01)
        parts = [x.flatten(1), v] + ([a] if a is not None else [])
        x = torch.cat(parts, 1)
        for d in self.dense:
            x = F.leaky_relu(d(x), 0.01)
        x = self.out(x)
        return torch.tanh(x) if self.tanh else x


class Critic(nn.Module):
    def __init__(self, rows, cols):
        super().__init__()
        self.q1 = Net(rows, cols, VECTOR + ACTION, 1, False)
        self.q2 = Net(rows, cols, VECTOR + ACTION, 1, False)

    def forward(self, m, v, a):
        return self.q1(m, v, a), self.q2(m, v, a)


class ETD3:
    def __init__(self, rows, cols, foreach):
        self.actor = Net(rows, cols, VECTOR, ACTION, True)
        self.actor_target = Net(rows, cols, VECTOR, ACTION, True)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic = Critic(rows, cols)
        self.critic_target = Critic(rows, cols)
        self.critic_target.load_state_dict(self.critic.state_dict())
        kw = {"foreach": True} if foreach else {}
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=1e-5, **kw)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=6.4e-4, **kw)
        self.foreach = foreach
        self.gamma, self.tau, self.delta = 0.95, 0.005, 1.0
        self.policy_noise, self.noise_clip, self.policy_delay = 0.2, 0.5, 2
        self.it = 0

    def polyak(self, net, target):
        if self.foreach:
            tp = [p.data for p in target.parameters()]
            sp = [p.data for p in net.parameters()]
            torch._foreach_mul_(tp, 1 - self.tau)
            torch._foreach_add_(tp, sp, alpha=self.tau)
        else:
            for p, t in zip(net.parameters(), target.parameters()):
                t.data.copy_(self.tau * p.data + (1 - self.tau) * t.data)

    def update(self, b):
        self.it += 1
        m, v, a, r, d, m2, v2, w = b
        with torch.no_grad():
            noise = (torch.randn_like(a) * self.policy_noise).clamp(-self.noise_clip,
                                                                   self.noise_clip)
            a2 = (self.actor_target(m2, v2) + noise).clamp(-1, 1)
            t1, t2 = self.critic_target(m2, v2, a2)
            y = r + self.gamma * (1 - d) * torch.min(t1, t2)
        q1, q2 = self.critic(m, v, a)
        loss = (w * F.huber_loss(q1, y, reduction="none", delta=self.delta)).mean() + \
               (w * F.huber_loss(q2, y, reduction="none", delta=self.delta)).mean()
        self.critic_opt.zero_grad()
        loss.backward()
        self.critic_opt.step()
        td = (q1 - y).detach().abs().squeeze(1).numpy()  # PER priorities
        if self.it % self.policy_delay == 0:
            actor_loss = -self.critic.q1(m, v, self.actor(m, v)).mean()
            self.actor_opt.zero_grad()
            actor_loss.backward()
            self.actor_opt.step()
            with torch.no_grad():
                self.polyak(self.critic, self.critic_target)
                self.polyak(self.actor, self.actor_target)
        return loss.item(), td


def batch(rows, cols, gen):
    def u(*s):
        return torch.rand(*s, generator=gen)
    return (u(BATCH, rows, cols), u(BATCH, VECTOR), u(BATCH, ACTION) * 2 - 1,
            u(BATCH, 1), torch.zeros(BATCH, 1), u(BATCH, rows, cols), u(BATCH, VECTOR),
            u(BATCH, 1) * 0.5 + 0.5)


def time_updates(agent, b, seconds):
    for _ in range(4):  # warm-up (allocator, first-call dispatch)
        agent.update(b)
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(2):  # whole actor/critic cycles
            agent.update(b)
        n += 2
        dt = time.perf_counter() - t0
        if dt >= seconds and n >= 6:
            return n / dt


def run_cpp(exe, names, threads, seconds):
    filt = "|".join(names)
    cmd = [exe, f"--benchmark_filter=BM_Etd3Update/({filt})/threads:{threads}$",
           "--benchmark_format=json", f"--benchmark_min_time={seconds}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    rates = {}
    for bm in json.loads(out)["benchmarks"]:
        if bm.get("run_type", "iteration") == "iteration":
            rates[bm["name"].split("/")[1]] = bm["updates_per_s"]
    return rates


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--shapes", default=",".join(shapes()))
    ap.add_argument("--variants", default="plain,foreach")
    ap.add_argument("--cpp", default=None, help="path of bench/etd3_update_bench")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    names = args.shapes.split(",")
    variants = args.variants.split(",")
    table = {}
    for name in names:
        rows, cols = shapes()[name]
        b = batch(rows, cols, gen)
        table[name] = {"rows": rows, "cols": cols}
        for var in variants:
            agent = ETD3(rows, cols, foreach=(var == "foreach"))
            table[name][var] = time_updates(agent, b, args.seconds)
            print(f"  {name:8s} {var:8s} {table[name][var]:8.2f} updates/s", flush=True)
    if args.cpp:
        cpp = run_cpp(args.cpp, names, args.threads, args.seconds)
        for name in names:
            table[name]["libtorch"] = cpp.get(name, float("nan"))
    print(f"\nE-TD3 update, batch {BATCH}, Table 1 network, {args.threads} thread(s), "
          f"torch {torch.__version__}:")
    head = f"{'shape':8s} {'map':>7s}"
    for var in variants:
        head += f" {'py ' + var:>12s}"
    if args.cpp:
        head += f" {'LibTorch':>10s}" + "".join(f" {'x ' + var:>10s}" for var in variants)
    print(head + "   (updates/s)")
    for name in names:
        r = table[name]
        line = f"{name:8s} {r['rows']:>3d}x{r['cols']:<3d}"
        for var in variants:
            line += f" {r[var]:12.2f}"
        if args.cpp:
            line += f" {r['libtorch']:10.2f}"
            line += "".join(f" {r['libtorch'] / r[var]:10.2f}" for var in variants)
        print(line)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"threads": args.threads, "torch": torch.__version__,
                       "nproc": os.cpu_count(), "table": table}, f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
