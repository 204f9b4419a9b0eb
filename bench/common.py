"""What the benchmark parts share: the machine, the commit and the load every
measurement records, the log-log fits of growth measurements, the run of a
Google Benchmark program of bench/cpp/, and the bound of the E-TD3 update.

The machine is described by the library (``uavrelay.machine.describe``: cores
of this process, CPU model, coverage and BLAS kernels, platform, versions) so
that a benchmark's JSON, a report and docs/performance.md name it alike.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import uavrelay.machine as um

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
# Raw data of the parts (not committed).
RESULTS = BENCH / "results"
# The sources whose change makes a measurement "+dirty".
NATIVE_SOURCES = ("cpp", "bindings", "CMakeLists.txt")

cpu_model = um.cpu_model
nproc = um.nproc
loadavg = um.loadavg
utc_now = um.utc_now


def sources_modified(paths=NATIVE_SOURCES):
    """Whether the working tree differs from HEAD in ``paths`` (read-only git)."""
    try:
        return subprocess.run(["git", "diff", "--quiet", "HEAD", "--", *paths],
                              cwd=ROOT).returncode != 0
    except OSError:
        return False


def git_commit():
    """Short HEAD commit, '+dirty' when the native sources differ from it;
    "unknown" outside a git checkout."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+dirty" if sources_modified() else "")


def machine(**extra):
    """``uavrelay.machine.describe()`` with the date, the commit and the load
    at the start, plus ``extra`` (a benchmark's own fields)."""
    info = um.describe()
    info.update({"date": utc_now(), "commit": git_commit(), "loadavg_start": loadavg()})
    info.update(extra)
    return info


def run_google_benchmark(build_dir: Path, min_time: float,
                         program: str = "coverage_bench", env: dict | None = None,
                         benchmark_filter: str | None = None,
                         out_name: str | None = None) -> dict:
    """Runs BUILD/bench/PROGRAM (built from bench/cpp/PROGRAM.cpp) with JSON
    output; returns the parsed JSON. env: extra environment variables;
    benchmark_filter: --benchmark_filter; out_name: the JSON's name in
    bench/results/ (default PROGRAM.json)."""
    exe = build_dir / "bench" / program
    if not exe.exists():
        sys.exit(f"bench: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target {program}")
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / (out_name or f"{program}.json")
    cmd = [str(exe), "--benchmark_format=json", f"--benchmark_out={out}",
           "--benchmark_out_format=json", f"--benchmark_min_time={min_time}"]
    if benchmark_filter:
        cmd.append(f"--benchmark_filter={benchmark_filter}")
    full_env = dict(os.environ, **(env or {}))
    print("$ " + " ".join(f"{k}={v}" for k, v in (env or {}).items()) +
          (" " if env else "") + " ".join(cmd), flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          env=full_env)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        sys.exit(f"bench: {program} failed (exit {proc.returncode})")
    print(f"  {program}: {time.perf_counter() - t0:.1f} s -> {out}", flush=True)
    return json.loads(out.read_text())


def run_script(script: Path, *args: str, env: dict | None = None) -> None:
    """Runs a bench script in a fresh process of this interpreter; exits with
    the script's name when it fails."""
    cmd = [sys.executable, str(script), *args]
    print("$ " + " ".join(f"{k}={v}" for k, v in (env or {}).items()) +
          (" " if env else "") + " ".join(cmd), flush=True)
    if subprocess.run(cmd, env=None if env is None else {**os.environ, **env}).returncode:
        sys.exit(f"bench: {script.relative_to(ROOT)} failed (see above)")


def fit_exponent(cells, seconds):
    """Least-squares slope of log(seconds) against log(cells): the growth
    exponent of a time measured at several sizes."""
    xs = [math.log(c) for c in cells]
    ys = [math.log(t) for t in seconds]
    if len(xs) < 2:
        raise ValueError(f"fit_exponent: needs at least 2 sizes, got {len(xs)}")
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return (sum((x - mx) * (y - my) for x, y in zip(xs, ys)) /
            sum((x - mx) ** 2 for x in xs))


def etd3_bounds(run: dict) -> dict:
    """{shape name: bound} for the E-TD3 stack rows of one etd3 run: the
    fewest seconds any implementation of the same update could take on these
    cores, the counted GEMM work at the run's best sgemm rate plus the bytes
    the passes over the parameters must move (a fused Adam, Polyak) at the
    triad bandwidth; and the speed-up over each PyTorch variant that bound
    allows."""
    out = {}
    if not run.get("sgemm_gflops") or not run.get("triad_gb_per_s"):
        return out
    peak = max(run["sgemm_gflops"].values())
    for name, r in run["table"].items():
        if not name.startswith("stack") or "param_bytes" not in r:
            continue
        gemm = r["gflop_per_update"] / peak
        memory = r["param_bytes"] * 1e-9 / run["triad_gb_per_s"]
        bound = gemm + memory
        out[name] = {"map": f"{r['rows']} x {r['cols']}", "gemm_s": gemm, "memory_s": memory,
                     "bound_s": bound, "libtorch_over_bound": (1.0 / r["libtorch"]) / bound,
                     "allowed": {v: (1.0 / r[v]) / bound for v in run["variants"] if v in r}}
    return out


class CpuMeter:
    """CPU seconds used by the whole machine and by this process (with its
    finished children) between start() and stop(): the difference is what
    other jobs took from the cores while we measured (Linux /proc/stat)."""

    def __init__(self):
        self.hz = os.sysconf("SC_CLK_TCK")

    @staticmethod
    def _busy_ticks():
        try:
            with open("/proc/stat") as f:
                v = [int(x) for x in f.readline().split()[1:]]
        except (OSError, ValueError):
            return None
        return sum(v[:8]) - v[3] - v[4]  # all but idle and iowait (guest is in user)

    @staticmethod
    def _own_seconds():
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    def start(self):
        self.t0, self.b0, self.o0 = time.perf_counter(), self._busy_ticks(), self._own_seconds()
        return self

    def stop(self):
        wall = time.perf_counter() - self.t0
        own = self._own_seconds() - self.o0
        b1 = self._busy_ticks()
        other = None if b1 is None or self.b0 is None else \
            max(0.0, (b1 - self.b0) / self.hz - own)
        return {"wall_s": wall, "own_cpu_s": own, "other_cpu_s": other,
                "other_cores": None if other is None else other / wall}
