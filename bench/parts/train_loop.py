"""Part `train` of bench/run.py: the whole E-TD3 training loop, the C++ trainer
against a Python loop with PyTorch.

The target: the whole training loop (environment step + replay +
update) of the quick preset (configs/quick.yaml) at >= 1.5x the environment
steps per second of a Python loop a typical user would write around
`uavrelay.UavRelayEnv` with a PyTorch agent, both on one compute thread,
measured in the same run.

C++ side: the real trainer, `uavrelay.train(configs/quick.yaml, algo="etd3")`
(uavrelay::rl::Trainer: it releases the GIL and runs the whole loop in C++;
its per-episode `wall_time_s` gives the timed window). Python side: the loop
of bench/references/train_loop_torch.py (the PyTorch E-TD3 agent of
bench/references/etd3_update_torch.py, `tuned`, at the quick preset's widths,
and a NumPy proportional prioritized replay that follows the C++ one). Both
sides run the same algorithm as the quick preset trains it (E-TD3: PCA stack,
PER, Huber loss, noise decay); storage differs (the C++ replay keeps one
frame per step and rebuilds stacks by index, the Python one stores
transitions, as a user would).

Schedule (both sides, from the trainer: cpp/include/uavrelay/rl/trainer.hpp):
agent.warmup_steps = 1000 uniform random actions first (20 episodes of 50
steps; environment + replay only, timed separately), then pi(s) + N(0, sigma)
clipped (sigma 0.1 x 0.99 per episode), after every step once past the
warm-up: updates_per_step = 1 update on a batch of 100 drawn from the replay
(actor and targets every policy_delay = 2 updates), priorities fed back. One
further episode with updates is not timed (steady state: allocator, first
dispatch), then `timed` episodes (2 x seconds_scale, at least 1) of 50 steps
are: env steps/s = timed steps / their wall time. Evaluation episodes are
switched off on the C++ side (train.eval_every = 0) because the Python loop
has none; nothing is written (out=None).

Each measurement runs in a fresh process (`--worker cpp|python`) with
OPENBLAS_NUM_THREADS=1 and OMP_NUM_THREADS=1 in its environment; the Python
worker calls torch.set_num_threads(1), the C++ one sets agent.threads = 1
(SetComputeThreads(1)). The Python side is measured twice: as started by
default, and with MALLOC_MMAP_THRESHOLD_=33554432
MALLOC_TRIM_THRESHOLD_=1073741824 (glibc keeps freed blocks;
docs/performance.md, "E-TD3 update"). With --repeats R, R rounds of the
three measurements, and the best of each.

Before timing: a same-work check. BUILD/bench/train_loop_bench reports what
the trainer builds (observation shape, trainable parameter count, batch
size, updates per step, policy delay, warm-up, prioritized replay), which is
compared with the Python environment's observation and the PyTorch networks
(asserted). After timing, both workers' update counts in the timed window
are asserted equal to steps x updates_per_step. The two sides cannot give the
same numbers (different random streams, initialisation and float summation
order), so only the work is compared, not the learning.

    python bench/parts/train_loop.py --build BUILD [--out bench/results/train_loop.json]
        [--seconds-scale 1] [--repeats 2]

needs BUILD/bench/train_loop_bench (cmake --build BUILD --target
train_loop_bench) and `uavrelay` importable with the agents (HAS_RL).
From a driver: `run(build_dir, seconds_scale) -> dict`, `render(dict) -> str`.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
if str(BENCH) not in sys.path:
    sys.path.insert(0, str(BENCH))
from references import train_loop_torch as loop  # noqa: E402
from references.train_loop_torch import CONFIG, ROOT, SEED, _etd3  # noqa: E402

TITLE = "## Whole training loop: C++ trainer against a Python loop"
NEEDS_CPP = True
ALGO = "etd3"
TARGET = 1.5  # C++ trainer env steps/s over the Python loop's
BASE_TIMED_EPISODES = 2
STEADY_EPISODES = 1  # with updates, after the warm-up, not timed
# The C++ trainer runs evaluation episodes every train.eval_every episodes;
# the Python loop has none, so they are off. One compute thread.
OVERRIDES = {"train.eval_every": 0, "agent.threads": 1}
THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
BUSY = 0.2  # cores taken by other processes above which render() flags the run


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `train`: run(), then its block."""
    data = run(ctx.build)
    return data, render(data)


def cpp_loop(warmup_episodes, steady_episodes, timed_episodes):
    """uavrelay.train: the C++ trainer; episode end times from its history."""
    import uavrelay

    episodes = warmup_episodes + steady_episodes + timed_episodes
    t0 = time.perf_counter()
    h = uavrelay.train(str(CONFIG), algo=ALGO, seed=SEED, episodes=episodes, progress=False,
                       overrides=OVERRIDES)
    call_s = time.perf_counter() - t0
    return {"episode_end_s": [float(x) for x in h["wall_time_s"]],
            "updates_by_episode": [int(x) for x in h["updates"]],
            "total_steps": int(h["total_steps"].iloc[-1]), "call_s": call_s,
            "steps_by_episode": [int(x) for x in h["steps"]]}


def worker(side, warmup_episodes, steady_episodes, timed_episodes):
    import uavrelay

    options = uavrelay.agent_options(str(CONFIG), ALGO, OVERRIDES)
    if side == "python":
        import torch

        torch.set_num_threads(1)
        out = loop.python_loop(options, warmup_episodes, steady_episodes, timed_episodes)
        out["torch_threads"] = torch.get_num_threads()
    else:
        out = cpp_loop(warmup_episodes, steady_episodes, timed_episodes)
    out["episode_steps"] = int(uavrelay.load_config(str(CONFIG)).get("env.episode.steps"))
    print(json.dumps(out))


# ---- the driver -------------------------------------------------------------------

def _summarise(raw, warmup_episodes, steady_episodes, timed_episodes, updates_per_step):
    """steps/s of the timed window and of the warm-up, from episode end times."""
    ends = raw["episode_end_s"]
    steps_per_episode = raw["episode_steps"]
    first = warmup_episodes + steady_episodes
    assert len(ends) == first + timed_episodes, (len(ends), first + timed_episodes)
    timed_s = ends[-1] - ends[first - 1]
    timed_steps = timed_episodes * steps_per_episode
    # Warm-up rate without the first episode (its reset follows construction).
    warm_s = ends[warmup_episodes - 1] - ends[0]
    out = {"timed_steps": timed_steps, "timed_s": timed_s,
           "timed_episode_s": [b - a for a, b in zip(ends[first - 1:], ends[first:])],
           "steps_per_s": timed_steps / timed_s, "ms_per_step": 1e3 * timed_s / timed_steps,
           "warmup_steps_per_s": (warmup_episodes - 1) * steps_per_episode / warm_s,
           "warmup_ms_per_step": 1e3 * warm_s / ((warmup_episodes - 1) * steps_per_episode)}
    if "updates_by_episode" in raw:  # C++: updates so far, per episode
        u = raw["updates_by_episode"]
        out["updates_timed"], out["updates"] = u[-1] - u[first - 1], u[-1]
    else:
        out["updates_timed"], out["updates"] = raw["updates_timed"], raw["updates"]
        out["phases_ms_per_step"] = {k: 1e3 * v / timed_steps
                                     for k, v in raw["phases_s"].items()}
        out["phases_ms_per_step"]["other"] = out["ms_per_step"] - sum(
            out["phases_ms_per_step"].values())
    # No update during the warm-up, one per step (x updates_per_step) after it.
    expected = (steady_episodes + timed_episodes) * steps_per_episode * updates_per_step
    assert out["updates"] == expected, f"updates: {out['updates']}, expected {expected}"
    assert out["updates_timed"] == timed_steps * updates_per_step, \
        f"updates in the timed window: {out['updates_timed']}, expected " \
        f"{timed_steps} x {updates_per_step}"
    # Environment + replay insert (+ the random action): the warm-up step.
    out["env_replay_share_estimate"] = out["warmup_ms_per_step"] / out["ms_per_step"]
    return out


def _measure(side, extra_env, warmup_episodes, steady_episodes, timed_episodes):
    e = _etd3()

    env = dict(os.environ)
    for k in e.MALLOC_ENV:
        env.pop(k, None)
    env.update(THREAD_ENV)
    env.update(extra_env)
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", side,
           "--episodes", str(warmup_episodes), str(steady_episodes), str(timed_episodes)]
    meter = e.CpuMeter().start()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    load = meter.stop()
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    raw = json.loads(proc.stdout.strip().splitlines()[-1])
    raw["process_wall_s"] = load["wall_s"]
    raw["other_cores"] = load["other_cores"]
    return raw


def same_work_check(build_dir: Path, options: dict) -> dict:
    """What the C++ trainer builds (train_loop_bench) against the Python side."""
    import uavrelay

    exe = Path(build_dir) / "bench" / "train_loop_bench"
    if not exe.exists():
        raise SystemExit(f"train_loop.py: {exe} not found; build it with "
                         f"cmake --build {build_dir} --target train_loop_bench")
    cmd = [str(exe), str(CONFIG)] + [f"{k}={v}" for k, v in OVERRIDES.items()]
    proc = subprocess.run(cmd, capture_output=True, text=True,
                          env={**os.environ, **THREAD_ENV})
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    cpp = json.loads(proc.stdout.strip().splitlines()[-1])
    env, agent, replay = loop.make_python_side(options)
    obs, _ = env.reset(seed=SEED)
    py = {"map_shape": list(obs["map"].shape), "vector_size": int(obs["vector"].shape[0]),
          "action_size": int(env.action_space.shape[0]), "parameters": loop.parameter_count(agent),
          "batch_size": options["batch_size"], "updates_per_step": options["updates_per_step"],
          "policy_delay": agent.policy_delay, "warmup_steps": options["warmup_steps"],
          "prioritized": True, "observation": env.config.get("env.observation.mode")}
    checked = []
    for key in ("map_shape", "vector_size", "action_size", "parameters", "batch_size",
                "updates_per_step", "policy_delay", "warmup_steps", "prioritized",
                "observation"):
        assert py[key] == cpp[key], f"same-work check: {key}: Python {py[key]}, C++ {cpp[key]}"
        checked.append(f"{key} {cpp[key]}")
    # The update's constants (etd3_update_torch.ETD3's) against the options.
    hyper = {"actor_lr": agent.actor_opt.param_groups[0]["lr"],
             "preactivation_penalty": agent.preactivation_penalty,
             "critic_lr": agent.critic_opt.param_groups[0]["lr"], "gamma": agent.gamma,
             "tau": agent.tau, "policy_noise": agent.policy_noise,
             "noise_clip": agent.noise_clip, "huber_delta": agent.delta, "huber": True,
             "per": True, "leaky_slope": 0.01}
    for key, value in hyper.items():
        assert value == options[key], f"same-work check: {key}: Python {value}, " \
                                      f"options {options[key]}"
    constants = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}"
                          for k, v in hyper.items())
    checked.append("update constants " + constants)
    assert (agent.actor.dense[0].in_features ==
            int(cpp["describe"].split("features ")[1].split(" ")[0]) + py["vector_size"])
    assert uavrelay.HAS_RL
    return {"cpp": cpp, "python": py, "checked": checked}


def run(build_dir: Path, seconds_scale: float = 1.0, repeats: int = 2) -> dict:
    """The whole benchmark: check, then `repeats` rounds of (C++, Python,
    Python + malloc setting), each in a fresh process; a JSON-ready dict."""
    import uavrelay
    e = _etd3()

    t_run = time.perf_counter()
    options = uavrelay.agent_options(str(CONFIG), ALGO, OVERRIDES)
    steps = int(uavrelay.load_config(str(CONFIG)).get("env.episode.steps"))
    if options["warmup_steps"] % steps:
        raise SystemExit("train_loop.py: agent.warmup_steps is not a whole number of "
                         "episodes; the episode windows would not line up")
    warmup_episodes = options["warmup_steps"] // steps
    timed_episodes = max(1, round(BASE_TIMED_EPISODES * seconds_scale))
    check = same_work_check(build_dir, options)
    print("same work: " + "; ".join(check["checked"]), flush=True)
    print("  (the two sides draw different random numbers: same work, not the same "
          "trajectories or losses)", flush=True)
    info = e.machine_info()
    info["loadavg_start"] = info.pop("loadavg")
    meter = e.CpuMeter().start()
    sides = {"cpp": ("cpp", {}), "python": ("python", {}),
             "python_malloc": ("python", e.MALLOC_ENV)}
    runs = {k: [] for k in sides}
    for rnd in range(repeats):
        for name, (side, extra) in sides.items():
            raw = _measure(side, extra, warmup_episodes, STEADY_EPISODES, timed_episodes)
            s = _summarise(raw, warmup_episodes, STEADY_EPISODES, timed_episodes,
                           options["updates_per_step"])
            s["other_cores"] = raw["other_cores"]
            s["process_wall_s"] = raw["process_wall_s"]
            runs[name].append(s)
            print(f"  round {rnd + 1} {name:14s} {s['steps_per_s']:7.2f} steps/s "
                  f"({s['ms_per_step']:.2f} ms/step; warm-up {s['warmup_steps_per_s']:,.0f} "
                  f"steps/s; process {raw['process_wall_s']:.1f} s; other processes "
                  f"{raw['other_cores'] or 0:.2f} cores)", flush=True)
    best = {k: max(v, key=lambda s: s["steps_per_s"]) for k, v in runs.items()}
    ratio = {"python": best["cpp"]["steps_per_s"] / best["python"]["steps_per_s"],
             "python_malloc": best["cpp"]["steps_per_s"] /
             best["python_malloc"]["steps_per_s"]}
    info["load"] = meter.stop()
    command = f"python bench/parts/train_loop.py --build {build_dir}" + \
        (f" --seconds-scale {seconds_scale:g}" if seconds_scale != 1.0 else "") + \
        (f" --repeats {repeats}" if repeats != 2 else "")
    return {
        "benchmark": "train_loop", "date": info["date"], "commit": info["commit"],
        "command": command,
        "machine": info, "config": str(CONFIG.relative_to(ROOT)), "algorithm": ALGO,
        "seed": SEED, "overrides": OVERRIDES, "thread_env": THREAD_ENV,
        "malloc_env": e.MALLOC_ENV, "python_agent": "etd3_update_torch.ETD3(tuned=True)",
        "replay_python": "proportional prioritized, NumPy sum tree (as the C++ PER)",
        "replay_cpp": "proportional prioritized (PrioritizedReplayMemory)",
        "schedule": {"episode_steps": steps, "warmup_steps": options["warmup_steps"],
                     "warmup_episodes": warmup_episodes, "steady_episodes": STEADY_EPISODES,
                     "timed_episodes": timed_episodes, "timed_steps": timed_episodes * steps,
                     "batch_size": options["batch_size"],
                     "updates_per_step": options["updates_per_step"],
                     "policy_delay": options["policy_delay"]},
        "repeats": repeats, "seconds_scale": seconds_scale, "check": check, "runs": runs,
        "best": best, "ratio": ratio, "target": TARGET,
        "met": ratio["python"] >= TARGET, "met_vs_malloc": ratio["python_malloc"] >= TARGET,
        "total_s": time.perf_counter() - t_run,
    }


def render(data: dict) -> str:
    m, sch, b, r = data["machine"], data["schedule"], data["best"], data["ratio"]
    malloc = " ".join(f"{k}={v}" for k, v in data["malloc_env"].items())
    L = [f"Measured {data['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{data['commit']}`, Python {m['python']}, torch {m['torch']}: the whole E-TD3 "
         f"training loop of `{data['config']}` (16 x 16 PCA stack, prioritized replay, batch "
         f"{sch['batch_size']}, {sch['updates_per_step']} update per step, actor every "
         f"{sch['policy_delay']}), the C++ trainer (`uavrelay.train`) against a Python loop "
         f"over `uavrelay.UavRelayEnv` with the PyTorch agent of "
         f"`bench/references/etd3_update_torch.py` (`tuned`) and a NumPy prioritized replay; one "
         f"compute thread each, each measurement a fresh process. After "
         f"{sch['warmup_steps']} warm-up steps (random actions, no updates) and "
         f"{sch['steady_episodes'] * sch['episode_steps']} untimed steps with updates, "
         f"{sch['timed_steps']} timed steps with updates; best of {data['repeats']} "
         f"round(s). Command: `{data['command']}`, {data['total_s']:.0f} s in all. Raw data: "
         f"`bench/results/train_loop.json` (not committed).", ""]
    ld = m.get("load", {})
    if ld.get("other_cores") is not None:
        L += [f"Other processes took {ld['other_cores']:.2f} cores on average while "
              f"measuring (from /proc/stat; 1-minute load average {m['loadavg_start']} at "
              f"the start).", ""]
    L += [f"Same work (asserted): {'; '.join(data['check']['checked'])}. Different random "
          f"streams on the two sides, so the trajectories and losses differ.", ""]
    rows = [("C++ trainer (`uavrelay.train`)", "cpp"),
            ("Python loop, PyTorch", "python"),
            (f"Python loop, PyTorch, `{malloc}`", "python_malloc")]
    L += ["| loop | env steps/s with updates | ms per step | warm-up steps/s (env + replay) "
          "| C++ / this | other processes (cores) |", "|---|---:|---:|---:|---:|---:|"]
    for label, key in rows:
        s = b[key]
        x = "-" if key == "cpp" else f"**{r[key]:.2f}x**"
        L.append(f"| {label} | **{s['steps_per_s']:.1f}** | {s['ms_per_step']:.2f} | "
                 f"{s['warmup_steps_per_s']:,.0f} | {x} | {s.get('other_cores') or 0:.2f} |")
    L += ["", "Time per timed step (ms) by phase, Python loop (act: policy forward and "
          "noise; env: `env.step`; replay: insert, draw, tensors, priorities; update: "
          "`ETD3.update`):", "",
          "| phase | default | " + f"`{malloc}` |", "|---|---:|---:|"]
    for phase in ("act", "env", "replay", "update", "other"):
        cells = []
        for key in ("python", "python_malloc"):
            s = b[key]
            v = s["phases_ms_per_step"][phase]
            cells.append(f"{v:.3f} ({100 * v / s['ms_per_step']:.0f} %)")
        L.append(f"| {phase} | " + " | ".join(cells) + " |")
    c = b["cpp"]
    L += ["", f"C++ trainer (no per-phase clock in it): a warm-up step (environment, replay "
          f"insert, random action) takes {c['warmup_ms_per_step']:.3f} ms, "
          f"{100 * c['env_replay_share_estimate']:.1f} % of a timed step; the rest "
          f"(policy, replay draw, update, priorities) is "
          f"{c['ms_per_step'] - c['warmup_ms_per_step']:.2f} ms.", ""]
    busy = max(s.get("other_cores") or 0.0 for s in b.values())
    if busy > BUSY:
        L += [f"**Busy machine**: other processes took up to {busy:.2f} of the "
              f"{m['nproc']} cores during the best runs; single-thread rates drop and "
              f"vary under load, so the ratios below are less reliable than on an idle "
              f"machine.", ""]
    verdict = "met" if data["met"] else "not met"
    L.append(f"Target (whole training loop, quick preset, C++ >= {data['target']}x the "
             f"env steps/s of a Python loop driving `uavrelay.UavRelayEnv` with the PyTorch "
             f"agent) **{verdict}** ({r['python']:.2f}x); against the same loop with the "
             f"allocator setting: **{'met' if data['met_vs_malloc'] else 'not met'}** "
             f"({r['python_malloc']:.2f}x).")
    return "\n".join(L).rstrip() + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", type=Path, help="CMake build tree with bench/train_loop_bench")
    ap.add_argument("--out", type=Path, default=BENCH / "results" / "train_loop.json")
    ap.add_argument("--seconds-scale", type=float, default=1.0,
                    help=f"timed episodes = {BASE_TIMED_EPISODES} x this (at least 1)")
    ap.add_argument("--repeats", type=int, default=2, help="rounds; the best of each side")
    ap.add_argument("--worker", choices=("cpp", "python"), help=argparse.SUPPRESS)
    ap.add_argument("--episodes", nargs=3, type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(args.worker, *args.episodes)
    if args.build is None:
        ap.error("--build is required")
    data = run(args.build, args.seconds_scale, args.repeats)
    data["command"] = "python bench/parts/train_loop.py " + " ".join(
        argv if argv is not None else sys.argv[1:])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1))
    print()
    print(render(data))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
