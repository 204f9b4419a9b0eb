"""One E-TD3 update in plain PyTorch (Python), against bench/etd3_update_bench (LibTorch).

The reference a Python user would write: Fujimoto et al.'s TD3.py (actor, twin
critic, target copies, torch.optim.Adam, Polyak by a loop over parameters)
with the networks of Table 1 of the paper and the E-TD3 update of its
Algorithm 1: target policy smoothing (noise 0.2 clipped at 0.5), clipped
double-Q target, Huber critic loss (delta 1) weighted by PER importance
weights, |Q1 - y| returned for the priorities, actor and targets updated
every 2 critic updates. The batch (100 transitions) is drawn once; sampling
is not timed on either side. Shapes, as bench/cpp/etd3_update_bench.cpp:

    raw16      16 x 16 raw map              (TD3)
    pca16      16 x 4   compressed map, k = ceil(0.22 * 16) = 4   (TD3-PCA)
    stack16    16 x 16  stack of 4 compressed maps, 4k = 16       (E-TD3)
    raw32      32 x 32
    pca32      32 x 8   k = ceil(0.22 * 32) = 8
    stack32    32 x 32  4k = 32

(with k = ceil(0.22 G) the E-TD3 stack has the raw map's shape; both rows
are kept so the table reads like the C++ one). Vector: 3 x (1 BS + 1 UAV +
15 users) = 51; action 3.

Python variants (--variants):
  plain  Fujimoto's TD3.py as written: torch.optim.Adam defaults (on CPU in
         torch 1.13 the per-parameter loop), Polyak by
         `tp.data.copy_(tau * p.data + (1 - tau) * tp.data)`, and the actor
         loss back-propagated into Q1's weights too (discarded by the next
         zero_grad).
  tuned  the best idiomatic PyTorch we found: Adam(foreach=True),
         torch._foreach_mul_/_foreach_add_ for Polyak, and Q1 frozen
         (requires_grad_(False)) for the actor step, as Spinning Up's TD3 does
         (about 5 % faster than without the freeze). Same parameters as
         plain after the same updates (to 1e-8).
  +malloc  either, in a process whose glibc malloc keeps freed blocks
         (MALLOC_ENV below). Autograd allocates every activation, gradient and
         temporary afresh at each step; with glibc's default (dynamic)
         thresholds the multi-MB blocks go back to the kernel and are faulted
         in again at the next step, which costs PyTorch about half of its
         update time here. The same code; a process-level setting, so listed
         separately (the C++ agent's autograd allocates per step too; in
         C++ its rate moves little with the setting, docs/performance.md).
The C++ agent runs the same ATen ops and autograd over views of flat
parameter buffers, with torch::optim::Adam (cpp/src/rl/networks.hpp).

Each Python measurement runs in a fresh process (the allocator state a
shape leaves would change the next shape's rate by up to 2.5x).

Timing: 4 warm-up updates, then whole cycles of policy_delay = 2 updates
(one critic-only, one with the actor step) for at least --seconds and 6
updates; the rate is updates per second of wall time. With --repeats R,
R rounds over the shapes (a fresh agent each time), and the best rate of
each side.

    /usr/bin/python3 bench/references/etd3_update_torch.py [--threads 1] [--seconds 3]
        [--repeats 1] [--shapes raw16,stack32]
        [--cpp build/bench/etd3_update_bench] [--json FILE]

--threads sets both sides: torch.set_num_threads and OPENBLAS_NUM_THREADS
here (before torch loads OpenBLAS), SetComputeThreads in the C++ program.
With --cpp it runs the LibTorch benchmark too, shape by shape right after
the Python measurement of the same shape (same threads, --seconds as
--benchmark_min_time) and the sgemm benchmarks after each (the peak is the
best of them), and prints both side by side with the ratio and LibTorch's
GFLOP/s. The JSON also records the CPU time other processes took while
measuring (from /proc/stat), since the machine may be shared.
`python bench/run.py --build BUILD --parts etd3` (part of `make bench`) runs
it for 1 thread, 2 threads and 2 threads with OMP_WAIT_POLICY=passive (set
in the environment: libgomp reads it at load time) and writes the table of
docs/performance.md.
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

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # bench/
import common  # noqa: E402  (bench/common.py)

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
# Table 1: the dense layers after the concatenation.
DENSE = (512, 256, 256)


def convs_from(channels, kernels, strides):
    """CONVS-style (in, out, kernel, stride) layers from agent.conv_channels,
    conv_kernels and conv_strides (bench/references/train_loop_torch.py: other widths)."""
    ins = (1,) + tuple(channels[:-1])
    return tuple(zip(ins, channels, kernels, strides))


def conv_stack(rows, cols, convs=CONVS):
    """The convolutions and the flattened size. As in cpp/src/rl/networks.cpp, a
    dimension smaller than a kernel is zero-padded by ceil((k - n) / 2) on each
    side, the least that leaves an output of at least 1 (16 x 4 maps)."""
    layers = []
    for cin, cout, k, s in convs:
        ph = max(0, -(-(k - rows) // 2))
        pw = max(0, -(-(k - cols) // 2))
        layers.append(nn.Conv2d(cin, cout, k, s, padding=(ph, pw)))
        rows = (rows + 2 * ph - k) // s + 1
        cols = (cols + 2 * pw - k) // s + 1
    return nn.ModuleList(layers), convs[-1][1] * rows * cols


class Net(nn.Module):
    """Conv stack - flatten - concat(vector [, action]) - 512 - 256 - 256 - out
    (other widths with convs / dense)."""

    def __init__(self, rows, cols, extra, out, tanh, convs=CONVS, dense=DENSE):
        super().__init__()
        self.convs, flat = conv_stack(rows, cols, convs)
        widths = [flat + extra] + list(dense)
        self.dense = nn.ModuleList([nn.Linear(a, b) for a, b in zip(widths, widths[1:])])
        self.out = nn.Linear(widths[-1], out)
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
        if not self.tanh:
            return x
        self.pre_tanh = x  # for the saturation penalty
        return torch.tanh(x)


class Critic(nn.Module):
    def __init__(self, rows, cols, convs=CONVS, dense=DENSE):
        super().__init__()
        self.q1 = Net(rows, cols, VECTOR + ACTION, 1, False, convs, dense)
        self.q2 = Net(rows, cols, VECTOR + ACTION, 1, False, convs, dense)

    def forward(self, m, v, a):
        return self.q1(m, v, a), self.q2(m, v, a)


class ETD3:
    """tuned=False: Fujimoto's TD3.py as written; tuned=True: Adam(foreach=True),
    foreach Polyak, and Q1 frozen (requires_grad False) for the actor step, as
    Spinning Up's TD3 does, so autograd skips the critic's weight gradients.
    convs / dense: the networks' widths (default Table 1); the learning rates,
    gamma and the actor's saturation penalty default to the library's
    (AgentOptions, docs/learning.md)."""

    def __init__(self, rows, cols, tuned, convs=CONVS, dense=DENSE, actor_lr=3e-4,
                 critic_lr=3e-4, gamma=0.99, preactivation_penalty=0.1):
        self.actor = Net(rows, cols, VECTOR, ACTION, True, convs, dense)
        self.actor_target = Net(rows, cols, VECTOR, ACTION, True, convs, dense)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic = Critic(rows, cols, convs, dense)
        self.critic_target = Critic(rows, cols, convs, dense)
        self.critic_target.load_state_dict(self.critic.state_dict())
        kw = {"foreach": True} if tuned else {}
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=actor_lr, **kw)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=critic_lr, **kw)
        self.tuned = tuned
        self.gamma, self.tau, self.delta = gamma, 0.005, 1.0
        self.preactivation_penalty = preactivation_penalty
        self.policy_noise, self.noise_clip, self.policy_delay = 0.2, 0.5, 2
        self.it = 0

    def polyak(self, net, target):
        if self.tuned:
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
            noise = (torch.randn_like(a) * self.policy_noise).clamp(
                -self.noise_clip, self.noise_clip)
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
            if self.tuned:
                self.critic.q1.requires_grad_(False)
            actor_loss = -self.critic.q1(m, v, self.actor(m, v)).mean()
            if self.preactivation_penalty:
                actor_loss = actor_loss + self.preactivation_penalty * \
                    self.actor.pre_tanh.pow(2).mean()
            self.actor_opt.zero_grad()
            actor_loss.backward()
            self.actor_opt.step()
            if self.tuned:
                self.critic.q1.requires_grad_(True)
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
    """Updates per second over whole actor/critic cycles, after 4 warm-up updates."""
    for _ in range(4):  # warm-up (allocator, first-call dispatch)
        agent.update(b)
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(agent.policy_delay):  # whole actor/critic cycles
            agent.update(b)
        n += agent.policy_delay
        dt = time.perf_counter() - t0
        if dt >= seconds and n >= 6:
            return n / dt


def run_cpp(exe, pattern, seconds):
    """Runs the Google Benchmark program on the benchmarks matching `pattern`
    (a regex over names such as BM_Etd3Update/raw16/threads:1/real_time);
    returns {name: benchmark JSON record}."""
    cmd = [exe, f"--benchmark_filter={pattern}", "--benchmark_format=json",
           f"--benchmark_min_time={seconds}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    records = {}
    for bm in json.loads(proc.stdout)["benchmarks"]:
        if bm.get("run_type", "iteration") == "iteration":
            records[bm["name"]] = bm
    if not records:
        sys.exit(f"{' '.join(cmd)}: no benchmark matched")
    return records


CpuMeter = common.CpuMeter  # bench/common.py (bench/parts/train_loop.py uses it from here)


# The sources of the measured update: a change to them (or to anything
# native) makes the measurement's commit "+dirty".
AGENT_SOURCES = ("cpp/src/rl/td3.cpp", "cpp/src/rl/networks.cpp", "cpp/src/rl/networks.hpp",
                 "cpp/src/rl/flat_adam.cpp", "cpp/src/rl/caching_allocator.cpp",
                 "bench/cpp/etd3_update_bench.cpp")


def machine_info():
    """common.machine() with torch's version and whether the agent sources
    differ from HEAD; the load at the start is ``loadavg``."""
    info = common.machine(torch=torch.__version__,
                          agent_sources_modified=common.sources_modified(AGENT_SOURCES))
    info["loadavg"] = info.pop("loadavg_start")
    return info


# "+malloc" variants: glibc's malloc with fixed thresholds (which also stops
# their dynamic adjustment), so that freed blocks up to 32 MiB stay in the heap
# and are reused instead of being unmapped and faulted in again at the next
# step. Same code; a process-level setting (environment of the measuring
# process only).
MALLOC_ENV = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(1 << 30)}


def parse_variant(spec):
    """'tuned+malloc' -> (tuned: bool, environment additions)."""
    base, _, extra = spec.partition("+")
    if base not in ("plain", "tuned") or extra not in ("", "malloc"):
        sys.exit(f"--variants: unknown {spec!r}; plain or tuned, optionally +malloc")
    return base == "tuned", (MALLOC_ENV if extra else {})


def measure_python(name, variant, threads, seconds):
    """One Python measurement in a fresh process (so the allocator state left by
    other shapes or variants does not carry over): updates/s."""
    _, extra_env = parse_variant(variant)
    env = dict(os.environ)
    for k in MALLOC_ENV:
        env.pop(k, None)
    env.update(extra_env)
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", name, variant,
           "--threads", str(threads), "--seconds", f"{seconds:g}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])["updates_per_s"]


def worker(name, variant, seconds):
    tuned, _ = parse_variant(variant)
    torch.manual_seed(0)
    rows, cols = shapes()[name]
    b = batch(rows, cols, torch.Generator().manual_seed(0))
    rate = time_updates(ETD3(rows, cols, tuned=tuned), b, seconds)
    print(json.dumps({"updates_per_s": rate}))


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=1,
                    help="compute threads of both sides (torch.set_num_threads and "
                         "OPENBLAS_NUM_THREADS here, SetComputeThreads in C++)")
    ap.add_argument("--seconds", type=float, default=3.0,
                    help="minimum measuring time per shape and variant")
    ap.add_argument("--repeats", type=int, default=1,
                    help="rounds over all shapes; the tables give the best round")
    ap.add_argument("--shapes", default=",".join(shapes()))
    ap.add_argument("--variants", default="plain,tuned,tuned+malloc",
                    help="plain | tuned, each optionally +malloc")
    ap.add_argument("--cpp", default=None, help="path of bench/etd3_update_bench")
    ap.add_argument("--json", default=None)
    ap.add_argument("--worker", nargs=2, metavar=("SHAPE", "VARIANT"), help=argparse.SUPPRESS)
    return ap.parse_args()


def measure_shape(name, r, variants, args, sgemm_runs, triad_runs):
    """One round of shape `name`: each Python variant, then LibTorch with the
    sgemm peak and the triad bandwidth right after it, under the same load;
    appends to r["runs"], sgemm_runs and triad_runs."""
    m = CpuMeter().start()
    for var in variants:
        rate = measure_python(name, var, args.threads, args.seconds)
        r["runs"][var].append(rate)
        print(f"  {name:8s} {'py ' + var:18s} {rate:8.2f} updates/s", flush=True)
    if args.cpp:
        bm = run_cpp(args.cpp, f"^BM_Etd3Update/{name}/threads:{args.threads}/",
                     args.seconds)
        rec = next(iter(bm.values()))
        r["runs"]["libtorch"].append(rec["updates_per_s"])
        r["gflop_per_update"] = rec["GFLOP_per_s"] / rec["updates_per_s"]
        r["parameters"] = rec["parameters"]
        r["param_bytes"] = rec.get("adam_bytes", 0.0) + rec.get("polyak_bytes", 0.0)
        # The sgemm peak and the memory bandwidth under the same load, right after.
        bm = run_cpp(args.cpp, f"^BM_SgemmPeak/.*/threads:{args.threads}/", 0.3)
        for k, v in bm.items():
            sgemm_runs.setdefault(k.split("/")[1], []).append(v["GFLOP_per_s"])
        triad = run_cpp(args.cpp, "^BM_StreamTriad", 0.3)
        triad_runs.append(next(iter(triad.values()))["GB_per_s"])
        print(f"  {name:8s} {'LibTorch':18s} {rec['updates_per_s']:8.2f} updates/s, "
              f"{rec['GFLOP_per_s']:.1f} GFLOP/s; sgemm " +
              ", ".join(f"{k.split('/')[1]} {v['GFLOP_per_s']:.1f}"
                        for k, v in bm.items()), flush=True)
    load = m.stop()
    r["wall_s"] += load["wall_s"]
    r["other_cpu_s"] += load["other_cpu_s"] or 0.0


def print_table(table, names, variants, args, sgemm, info):
    """The best round of every shape, as text."""
    print(f"\nE-TD3 update, batch {BATCH}, Table 1 network, {args.threads} thread(s), "
          f"torch {torch.__version__}, best of {args.repeats}; updates/s:")
    w = max(14, max(len(v) for v in variants) + 3)
    head = f"{'shape':8s} {'map':>7s}" + "".join(f" {'py ' + v:>{w}s}" for v in variants)
    if args.cpp:
        head += f" {'LibTorch':>10s}" + "".join(f" {'x ' + v:>{w}s}" for v in variants)
        head += f" {'GFLOP/s':>8s}"
    print(head)
    for name in names:
        r = table[name]
        line = f"{name:8s} {r['rows']:>3d}x{r['cols']:<3d}"
        line += "".join(f" {r[v]:{w}.2f}" for v in variants)
        if args.cpp:
            line += f" {r['libtorch']:10.2f}"
            line += "".join(f" {r['libtorch'] / r[v]:{w}.2f}" for v in variants)
            line += f" {r['libtorch_gflops']:8.1f}"
        print(line + f"   (other processes: {r['other_cores']:.2f} cores)")
    if sgemm:
        print("sgemm (OpenBLAS, GFLOP/s): " +
              ", ".join(f"{k} {v:.1f}" for k, v in sgemm.items()))
    other = info["load"]["other_cores"]
    if other is not None:
        print(f"other processes used {other:.2f} cores on average while measuring")


def main():
    args = parse_args()
    torch.set_num_threads(args.threads)
    if args.worker:
        return worker(*args.worker, args.seconds)
    names = args.shapes.split(",")
    variants = args.variants.split(",")
    for v in variants:
        parse_variant(v)
    unknown = [n for n in names if n not in shapes()]
    if unknown:
        sys.exit(f"--shapes: unknown {unknown}; choose from {list(shapes())}")
    if len(set(names)) != len(names):
        sys.exit(f"--shapes: listed twice: {args.shapes}")
    info = machine_info()
    info["threads"] = args.threads
    info["omp_wait_policy"] = os.environ.get("OMP_WAIT_POLICY")
    info["malloc_env"] = MALLOC_ENV
    meter = CpuMeter().start()
    table = {name: {"rows": shapes()[name][0], "cols": shapes()[name][1],
                    "runs": {v: [] for v in variants + (["libtorch"] if args.cpp else [])},
                    "wall_s": 0.0, "other_cpu_s": 0.0} for name in names}
    sgemm_runs = {}
    triad_runs = []
    # Rounds of: shape by shape, Python then LibTorch, so that both sides of a
    # ratio are measured seconds apart under the same load; best of the rounds.
    for rnd in range(args.repeats):
        for name in names:
            measure_shape(name, table[name], variants, args, sgemm_runs, triad_runs)
    for name, r in table.items():
        for key, rates in r["runs"].items():
            r[key] = max(rates)
        if args.cpp:
            r["libtorch_gflops"] = r["libtorch"] * r["gflop_per_update"]
        r["other_cores"] = r["other_cpu_s"] / r["wall_s"]
    sgemm = {k: max(v) for k, v in sgemm_runs.items()}  # best of all the shapes' runs
    info["load"] = meter.stop()
    print_table(table, names, variants, args, sgemm, info)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": info, "threads": args.threads, "batch": BATCH,
                       "seconds": args.seconds, "repeats": args.repeats,
                       "variants": variants, "nproc": os.cpu_count(),
                       "torch": torch.__version__, "table": table, "sgemm_gflops": sgemm,
                       "triad_gb_per_s": max(triad_runs) if triad_runs else None},
                      f, indent=1)


if __name__ == "__main__":
    sys.exit(main())
