"""The cost of the Python boundary: UavRelayEnv.step, the binding's step and the C++ step.

    python bench/parts/api_overhead.py --build BUILD [--out bench/results/api_overhead.json]
        [--rounds 5] [--min-time 0.3]

For G = 16, 32, 64 cells per side (the sizes of env_bench's BM_EnvStep),
pca_stack observation, Bullington diffraction, one thread
(OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 in the environment of every
measuring process, so before uavrelay is imported), three ways to take the
same environment steps:

  cpp      uavrelay::Environment::Step as BUILD/bench/env_bench measures it
           (Google Benchmark, BM_EnvStep/cells:G/mode:2/method:2, real time
           per iteration);
  binding  uavrelay._core.Environment.step(action), what UavRelayEnv.step
           calls (bindings/env/env.cpp: the action to a float vector, the
           step with the GIL released, the observation arrays and the info
           dict);
  wrapper  uavrelay.UavRelayEnv.step(action) (python/uavrelay/env.py: the
           action's checks, then the binding's step, then the Gymnasium
           tuple).

The same steps on every side: the configuration is built from the very
override strings of env_bench's MakeConfig (`uavrelay.default_config`, the
C++ DefaultConfig), a new environment is built for every measurement and
reset with seed 0 (Google Benchmark builds one per run), the actions are
env_bench's (std::mt19937(1) and std::uniform_real_distribution<float>(-1, 1),
reproduced bit for bit below and checked against values printed by that C++
code), cycled over 1024 steps the same way, and each Python measurement takes
as many steps as Google Benchmark's run of the same round took iterations, so
both follow the same trajectory from the same start (the UAV's position
changes a map's cost). The two Python sides are checked to end in the same
state (UAV position and reward, bit for bit).

Rounds: env_bench for the three sizes, then one Python process for the two
Python sides (their order alternating from round to round); best and median
over the rounds. The boundary cost is binding - cpp and wrapper - binding,
in us and as a share of the C++ step. Because the C++ side is another process
measured seconds apart, its difference to the binding has the machine's drift
in it (a few % of a 64 x 64 step); the pieces of the boundary are also timed
on their own, without a step (in-process, best of several batches): the
action's check, the binding's info dict, a call of the binding (its dispatch
cost) and the wrapper's own lines.

From a driver: `run(build_dir) -> dict`, `render(dict) -> str`
(bench/run.py, part `api`); the targets table reads `target`.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
if str(BENCH) not in sys.path:
    sys.path.insert(0, str(BENCH))

CELLS = (16, 32, 64)
MODE, METHOD = "pca_stack", "bullington"
MODE_INDEX, METHOD_INDEX = 2, 2  # env_bench's kModes / kMethods
ROUNDS = 7
MIN_TIME = 0.3  # --benchmark_min_time of env_bench, seconds per size and round
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
TARGET_CELLS = 64
TARGET_SHARE = 0.10  # UavRelayEnv.step - C++ step <= 10 % of the C++ step
SIDES = ("cpp", "binding", "wrapper")
RAW = BENCH / "results" / "api_overhead.json"  # written by run()
CHUNKS = 100  # the two Python sides alternate in this many chunks of steps
PIECE_CALLS = 5000  # calls per batch when timing the pieces
PIECE_BATCHES = 7
# The first three actions of env_bench (float32 bit patterns), printed by
# std::mt19937 rng(1); std::uniform_real_distribution<float> u(-1.0f, 1.0f).
ACTION_CHECK = (0xbe29f060, 0x3f7e8f02, 0x3ee19cc0)


TITLE = "## Python API overhead"
NEEDS_CPP = True


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `api`: run(), then its block."""
    data = run(ctx.build)
    return data, render(data)


def overrides(cells: int) -> list[str]:
    """env_bench's MakeConfig(cells, pca_stack, bullington), string for string."""
    return [f"env.grid.cells={cells}", f"env.observation.mode={MODE}",
            f"env.radio.diffraction={METHOD}", "env.episode.steps=1000000",
            "env.users.count=15", "env.uavs.count=1"]


def benchmark_actions(n: int = 3 * 1024):
    """env_bench's RandomActions(3 * 1024, 1): std::mt19937(1) through libstdc++'s
    uniform_real_distribution<float>(-1, 1) (generate_canonical<float, 24>: one
    32-bit draw per value, u / 2^32 in float, below 1, then u (b - a) + a)."""
    import numpy as np

    bits = np.random.MT19937(0)
    bits._legacy_seeding(1)  # init_genrand(1): std::mt19937's seeding
    raw = bits.random_raw(n).astype(np.uint32)
    u = raw.astype(np.float32) / np.float32(2.0 ** 32)
    u = np.minimum(u, np.nextafter(np.float32(1.0), np.float32(0.0)))
    a = (u * np.float32(2.0) + np.float32(-1.0)).astype(np.float32)
    got = tuple(int(x) for x in a[:len(ACTION_CHECK)].view(np.uint32))
    if got != ACTION_CHECK:
        raise SystemExit(f"api_overhead.py: the actions differ from env_bench's: "
                         f"{[hex(x) for x in got]}")
    return a.reshape(-1, 3)


# ---- the Python side (a fresh process with THREAD_ENV) ----------------------------

def _best_us(fn, arg, calls=PIECE_CALLS, batches=PIECE_BATCHES):
    """Best per-call time (us) of fn(arg) over `batches` batches of `calls`."""
    best = float("inf")
    for _ in range(batches):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(arg)
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / calls


def _pieces(env, action):
    """The boundary's parts, each on its own, without a step (us per call)."""
    import uavrelay.env as uenv

    core = env.core
    size = core.action_size
    out = {"call": _best_us(lambda a: core.action_size, action),
           "info_dict": _best_us(lambda a: core.info, action)}
    check = getattr(uenv, "_check_action", None)
    if check is not None:
        out["check_action"] = _best_us(lambda a: check(a, size), action)
    return out


def worker(plan: list[dict]) -> dict:
    """Each item: a binding environment and a wrapper environment of the same
    config, both reset with seed 0, take the same `steps` steps in CHUNKS
    alternating chunks (the side that goes first alternating too), so that
    the machine's drift falls on both alike; the time of each side is the sum
    of its chunks."""
    import numpy as np
    import uavrelay

    actions = [np.ascontiguousarray(a) for a in benchmark_actions()]
    results = []
    for item in plan:
        cells, steps = item["cells"], item["steps"]
        config = uavrelay.default_config(overrides(cells))
        seq = [actions[k % len(actions)] for k in range(steps)]
        envs, fns = {}, {}
        for side in SIDES[1:]:
            envs[side] = uavrelay.UavRelayEnv(config)
            envs[side].reset(seed=0)
            fns[side] = envs[side].step if side == "wrapper" else envs[side].core.step
        seconds = dict.fromkeys(fns, 0.0)
        last = {}
        chunk = max(1, -(-steps // CHUNKS))
        for j, start in enumerate(range(0, steps, chunk)):
            part = seq[start:start + chunk]
            order = item["order"] if j % 2 == 0 else item["order"][::-1]
            for side in order:
                step = fns[side]
                t0 = time.perf_counter()
                for a in part:
                    out = step(a)
                seconds[side] += time.perf_counter() - t0
                last[side] = out
        row = {"cells": cells, "steps": steps, "chunk": chunk,
               "us": {side: 1e6 * t / steps for side, t in seconds.items()},
               "final": {side: {"uav_xyz": envs[side].core.scenario["uavs"].tolist(),
                                "reward": float(last[side][1 if side == "wrapper" else 2])}
                         for side in fns}}
        if item.get("pieces"):
            row["pieces_us"] = _pieces(envs["wrapper"], actions[0])
        results.append(row)
    return {"rows": results, "simd_kernel": uavrelay.simd_kernel(),
            "blas_core": uavrelay.blas_core(),
            "numpy": np.__version__,
            "thread_env": {k: os.environ.get(k) for k in THREAD_ENV}}


# ---- the driver ------------------------------------------------------------------

def core_matches_build(build_dir: Path):
    """Whether the uavrelay._core that imports is, byte for byte, the one in
    BUILD/python/uavrelay (else env_bench and the Python sides would run
    different builds of the library); None when BUILD has none."""
    import filecmp

    import uavrelay._core as core

    built = sorted((Path(build_dir) / "python" / "uavrelay").glob("_core*.so"))
    if not built:
        return None
    return filecmp.cmp(core.__file__, built[0], shallow=False)


def _cpp_rows(data: dict) -> dict:
    """{cells: (us per step, iterations)} from env_bench's JSON."""
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        fields = dict(p.split(":") for p in b["name"].split("/")[1:] if ":" in p)
        out[int(fields["cells"])] = (b["real_time"] * scale[b.get("time_unit", "ns")],
                                     int(b["iterations"]))
    return out


def _python(plan: list[dict]) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", json.dumps(plan)]
    proc = subprocess.run(cmd, capture_output=True, text=True,
                          env={**os.environ, **THREAD_ENV})
    if proc.returncode != 0:
        raise SystemExit(f"api_overhead.py: the Python worker failed "
                         f"(exit {proc.returncode}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _summary(values: list[float]) -> dict:
    return {"best": min(values), "median": statistics.median(values), "all": values}


def _round(build_dir: Path, min_time: float, pattern: str, cells_list, r: int, rounds: int):
    """Round r: env_bench, then the Python worker; (the round's record, the worker's output)."""
    import common  # bench/common.py

    load = {"loadavg": common.loadavg()}
    m = common.CpuMeter().start()
    cpp = _cpp_rows(common.run_google_benchmark(build_dir, min_time, "env_bench",
                                                env=THREAD_ENV, benchmark_filter=pattern,
                                                out_name="api_overhead_env_bench.json"))
    missing = [c for c in cells_list if c not in cpp]
    if missing:
        raise SystemExit(f"api_overhead.py: env_bench has no BM_EnvStep row for "
                         f"cells {missing} (pattern {pattern})")
    order = ["binding", "wrapper"] if r % 2 == 0 else ["wrapper", "binding"]
    plan = [{"cells": c, "steps": cpp[c][1], "order": order, "pieces": r == rounds - 1}
            for c in cells_list]
    py = _python(plan)
    load.update(m.stop())
    rows = {}
    for row in py["rows"]:
        c = row["cells"]
        fb, fw = row["final"]["binding"], row["final"]["wrapper"]
        if fb != fw:
            raise SystemExit(f"api_overhead.py: {c} x {c}: the binding's and the "
                             f"wrapper's steps ended in different states: {fb} / {fw}")
        rows[c] = {"cpp": cpp[c][0], "steps": row["steps"], **row["us"]}
        if "pieces_us" in row:
            rows[c]["pieces_us"] = row["pieces_us"]
    record = {"rows": rows, "load": load, "order": order}
    print(f"  round {r + 1}: " + "; ".join(
        f"{c}: " + " / ".join(f"{rows[c][s]:.1f}" for s in SIDES) for c in cells_list) +
        f" us (cpp / binding / wrapper); other processes {load['other_cores'] or 0:.2f} "
        f"cores", flush=True)
    return record, py


def _table(per_round: list[dict], cells_list) -> tuple[list[dict], dict | None]:
    """The rounds summarised per map size, and the target's verdict."""
    table = []
    for c in cells_list:
        s = {side: _summary([rd["rows"][c][side] for rd in per_round]) for side in SIDES}
        cpp_best = s["cpp"]["best"]
        # Per-round differences (the two Python sides: the same process, seconds
        # apart; the C++ side: the same round, another process).
        paired = {
            "binding_minus_cpp": statistics.median(
                rd["rows"][c]["binding"] - rd["rows"][c]["cpp"] for rd in per_round),
            "wrapper_minus_binding": statistics.median(
                rd["rows"][c]["wrapper"] - rd["rows"][c]["binding"] for rd in per_round),
            "wrapper_minus_cpp": statistics.median(
                rd["rows"][c]["wrapper"] - rd["rows"][c]["cpp"] for rd in per_round)}
        best = {"binding_minus_cpp": s["binding"]["best"] - cpp_best,
                "wrapper_minus_binding": s["wrapper"]["best"] - s["binding"]["best"],
                "wrapper_minus_cpp": s["wrapper"]["best"] - cpp_best}
        pieces = next((rd["rows"][c]["pieces_us"] for rd in reversed(per_round)
                       if "pieces_us" in rd["rows"][c]), {})
        table.append({"cells": c, "us": s, "overhead_best_us": best,
                      "overhead_paired_median_us": paired,
                      "share_of_cpp_best": {k: v / cpp_best for k, v in best.items()},
                      "pieces_us": pieces,
                      "steps": [rd["rows"][c]["steps"] for rd in per_round]})
    target_row = next((t for t in table if t["cells"] == TARGET_CELLS), None)
    target = None
    if target_row is not None:
        share = target_row["share_of_cpp_best"]["wrapper_minus_cpp"]
        median_share = (target_row["overhead_paired_median_us"]["wrapper_minus_cpp"] /
                        target_row["us"]["cpp"]["median"])
        target = {"cells": TARGET_CELLS, "share": share, "share_median": median_share,
                  "limit": TARGET_SHARE, "met": share <= TARGET_SHARE,
                  "wrapper_minus_cpp_us": target_row["overhead_best_us"]["wrapper_minus_cpp"],
                  "cpp_us": target_row["us"]["cpp"]["best"]}
    return table, target


def run(build_dir: Path, rounds: int = ROUNDS, min_time: float = MIN_TIME,
        cells_list=CELLS) -> dict:
    """`rounds` rounds of (env_bench, Python worker); a JSON-ready dict."""
    import common  # bench/common.py

    t_run = time.perf_counter()
    RAW.parent.mkdir(parents=True, exist_ok=True)  # run_google_benchmark writes there too
    benchmark_actions()  # the self-check, before anything is timed
    info = common.machine(thread_env=THREAD_ENV, core_matches_build=core_matches_build(build_dir))
    if not info["core_matches_build"]:
        print(f"  api_overhead.py: warning: the uavrelay._core imported here is not "
              f"{build_dir}'s (run make install): the C++ and the Python sides run "
              f"different builds", flush=True)
    pattern = (f"BM_EnvStep/cells:({'|'.join(str(c) for c in cells_list)})/"
               f"mode:{MODE_INDEX}/method:{METHOD_INDEX}$")
    meter = common.CpuMeter().start()
    per_round = []
    for r in range(rounds):
        record, py = _round(build_dir, min_time, pattern, cells_list, r, rounds)
        per_round.append(record)
    info["load"] = meter.stop()
    info["loadavg_end"] = common.loadavg()
    info["simd_kernel_worker"] = py["simd_kernel"]
    info["blas_core_worker"] = py["blas_core"]
    info["numpy"] = py["numpy"]
    table, target = _table(per_round, cells_list)
    command = f"python bench/parts/api_overhead.py --build {build_dir}" + \
        (f" --rounds {rounds}" if rounds != ROUNDS else "") + \
        (f" --min-time {min_time:g}" if min_time != MIN_TIME else "")
    data = {"benchmark": "api_overhead", "date": info["date"], "commit": info["commit"],
            "command": command, "machine": info, "mode": MODE, "diffraction": METHOD,
            "overrides": {str(c): overrides(c) for c in cells_list}, "seed": 0,
            "rounds": rounds, "min_time": min_time, "per_round": [
                {"rows": {str(c): v for c, v in rd["rows"].items()}, "load": rd["load"],
                 "order": rd["order"]} for rd in per_round],
            "table": table, "target": target, "total_s": time.perf_counter() - t_run}
    RAW.write_text(json.dumps(data, indent=1) + "\n")
    return data


def _fmt(us: float) -> str:
    return f"{us:.1f}" if abs(us) < 100 else f"{us:.0f}"


def render(data: dict) -> str:
    m = data["machine"]
    ld = m.get("load", {})
    loads = [rd["load"]["loadavg"] for rd in data["per_round"]
             if rd["load"].get("loadavg") is not None]
    other = [rd["load"]["other_cores"] for rd in data["per_round"]
             if rd["load"].get("other_cores") is not None]
    L = [f"Measured {data['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{data['commit']}`, Python {m['python']}, NumPy {m.get('numpy', '?')}, coverage "
         f"kernel `{m['simd_kernel']}`, OpenBLAS core `{m.get('blas_core') or '?'}`. Command: "
         f"`{data['command']}` (part `api` of `bench/run.py`), {data['total_s']:.0f} s in all; "
         f"{data['rounds']} rounds. Raw data: `bench/results/api_overhead.json` (not "
         f"committed).", ""]
    if m.get("core_matches_build") is False:
        L += ["**Warning**: the installed `uavrelay._core` was not the build tree's when this "
              "ran (the C++ and the Python sides ran different builds of the library); "
              "`make install` first.", ""]
    if loads:
        L += [f"Load: 1-minute load average {min(loads):.2f}-{max(loads):.2f} at the starts "
              f"of the rounds; other processes took " +
              (f"{min(other):.2f}-{max(other):.2f} cores per round and " if other else "") +
              (f"{ld['other_cores']:.2f} cores on average over the run "
               if ld.get("other_cores") is not None else "") +
              "(from /proc/stat).", ""]
    L += [f"us per step, {data['mode']} observation, {data['diffraction']} diffraction, one "
          "thread; best of the rounds (median in brackets). Boundary: the differences of "
          "the best times, and as a share of the C++ step:", "",
          "| cells | C++ `Environment::Step` (env_bench) | `_core.Environment.step` | "
          "`UavRelayEnv.step` | binding - C++ | wrapper - binding | wrapper - C++ | "
          "share of the C++ step |", "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for t in data["table"]:
        u, o, sh = t["us"], t["overhead_best_us"], t["share_of_cpp_best"]
        diffs = ("binding_minus_cpp", "wrapper_minus_binding", "wrapper_minus_cpp")
        L.append(f"| {t['cells']} | " + " | ".join(
            f"{_fmt(u[s]['best'])} ({_fmt(u[s]['median'])})" for s in SIDES) + " | " +
            " | ".join(_fmt(o[k]) for k in diffs) +
            f" | {100 * sh['wrapper_minus_cpp']:.1f} % |")
    L += ["", "Median over the rounds of the same differences taken round by round (us): " +
          "; ".join(f"{t['cells']}: binding - C++ "
                    f"{_fmt(t['overhead_paired_median_us']['binding_minus_cpp'])}, wrapper - "
                    f"binding {_fmt(t['overhead_paired_median_us']['wrapper_minus_binding'])}"
                    for t in data["table"]) + ".", ""]
    names = {"check_action": "the wrapper's full action check (`_check_action`; not run for "
                             "a float32 array of the action's shape)",
             "info_dict": "the binding's info dict (`core.info`, which builds the same dict "
                          "as a step)",
             "call": "a call of the binding (`core.action_size`, dispatch only)"}
    rows = [t for t in data["table"] if t.get("pieces_us")]
    if rows:
        keys = [k for k in names if any(k in t["pieces_us"] for t in rows)]
        L += ["The pieces on their own (us per call, in the worker, no step; best of "
              f"{PIECE_BATCHES} batches of {PIECE_CALLS:,}):", "",
              "| cells | " + " | ".join(names[k] for k in keys) + " |",
              "|---:|" + "---:|" * len(keys)]
        for t in rows:
            L.append(f"| {t['cells']} | " + " | ".join(
                f"{t['pieces_us'][k]:.2f}" if k in t["pieces_us"] else "-" for k in keys) + " |")
        L.append("")
    tg = data.get("target")
    if tg:
        verdict = "met" if tg["met"] else "not met"
        L.append(f"Target (UavRelayEnv.step over the C++ step at {tg['cells']} x {tg['cells']}, "
                 f"<= {100 * tg['limit']:.0f} % of the step): **{verdict}**"
                 f" ({_fmt(tg['wrapper_minus_cpp_us'])} us of {_fmt(tg['cpp_us'])} us, "
                 f"{100 * tg['share']:.1f} %; from the round-by-round medians "
                 f"{100 * tg['share_median']:.1f} %).")
    return "\n".join(L).rstrip() + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", type=Path, help="CMake build tree with bench/env_bench")
    ap.add_argument("--out", type=Path, default=RAW, help=f"a copy of {RAW.name} here")
    ap.add_argument("--rounds", type=int, default=ROUNDS)
    ap.add_argument("--min-time", type=float, default=MIN_TIME,
                    help="--benchmark_min_time of env_bench, seconds")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return 0
    if args.build is None:
        ap.error("--build is required")
    data = run(args.build, args.rounds, args.min_time)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print()
    print(render(data))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
