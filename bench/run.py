"""`make bench` driver: every benchmark part, side by side in one run.

    python bench/run.py --build BUILD_DIR [--parts coverage,env,pca,etd3,ab,train,scaling,api,paper]

Parts (each checks its fast path against its reference before timing, and
rewrites its block of docs/performance.md between <!-- PART:begin --> and
<!-- PART:end -->):
  coverage  BUILD/bench/coverage_bench (Google Benchmark) and
            bench/parts/coverage_vs_numpy.py (NumPy reference agreement, speed,
            growth, vectorised against scalar kernels);
  env       bench/parts/env_agreement.py, then BUILD/bench/env_bench at one thread,
            the target row in three settings, and VectorEnv;
  pca       bench/parts/pca_vs_sklearn.py;
  etd3      bench/references/etd3_update_torch.py --cpp BUILD/bench/etd3_update_bench
            at 1 thread, 2 threads and 2 threads with OMP_WAIT_POLICY=passive;
  ab        BUILD/bench/update_ab_bench: the agent's update against the same
            written with torch::nn, autograd and torch::optim::Adam, at 1
            thread and 2 threads (OMP_WAIT_POLICY=passive), tuned malloc;
  train     bench/train_loop_torch.py (C++ trainer against a Python loop);
  scaling   bench/parts/scaling.py (users, UAVs, map size, replay capacity);
  api       bench/parts/api_overhead.py (UavRelayEnv.step against the binding's
            step against BUILD/bench/env_bench's C++ step, 16-64 cells);
  paper     bench/parts/paper_scale.py (one update of each algorithm at 64 x 64
            against its bounds, short training runs of configs/paper.yaml,
            the cost of the paper's experiment).
Every block starts with the machine: CPU, cores, the coverage kernel in
use and the CPU's best, the OpenBLAS core. With UAVRELAY_SIMD forcing a
kernel other than the CPU's best (make bench runs coverage,env,api again
with UAVRELAY_SIMD=avx2 on an AVX-512 CPU) the run writes its own blocks
(<!-- env@avx2:begin -->) and its own entry of bench/results.json
(kernel_runs.avx2).
Then bench/results.json (every part's last result and the target verdicts
of bench/targets.py) and the `targets` block.

About 15 minutes in all on 2 idle cores: the paper part (about 6
minutes: three training episodes of 100 updates at 64 x 64) and the etd3
part (about 2.5 minutes) are the longest.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
import common  # noqa: E402  (bench/common.py)
from common import fit_exponent  # noqa: E402
RESULTS = HERE / "results"
DOC = ROOT / "docs" / "performance.md"
BEGIN = "<!-- coverage:begin -->"
END = "<!-- coverage:end -->"
METHOD_NAMES = ("none", "single", "bullington", "deygout")
FIT_CELLS = (64, 128, 256)


def run_google_benchmark(build_dir: Path, min_time: float,
                         program: str = "coverage_bench", env: dict | None = None,
                         benchmark_filter: str | None = None,
                         out_name: str | None = None) -> dict:
    """Runs BUILD/bench/PROGRAM with JSON output; returns the parsed JSON.
    env: extra environment variables; benchmark_filter: --benchmark_filter;
    out_name: the JSON's name in bench/results/ (default PROGRAM.json)."""
    exe = build_dir / "bench" / program
    if not exe.exists():
        sys.exit(f"run.py: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target {program}")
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
        sys.exit(f"run.py: {program} failed (exit {proc.returncode})")
    print(f"  {program}: {time.perf_counter() - t0:.1f} s -> {out}", flush=True)
    return json.loads(out.read_text())


def google_benchmark_times(data: dict) -> dict:
    """{threads: {method: {cells: real time in ms}}} from the benchmark JSON."""
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    table: dict = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        fields = dict(part.split(":") for part in b["name"].split("/")[1:])
        cells, method, threads = (int(fields[k]) for k in ("cells", "method", "threads"))
        name = b.get("label") or METHOD_NAMES[method]
        table.setdefault(threads, {}).setdefault(name, {})[cells] = (
            b["real_time"] * scale[b.get("time_unit", "ns")])
    return table


def growth_table(times: dict, cells_list, unit_note: str) -> list[str]:
    """Markdown rows: method, time per cells, fitted exponent."""
    head = "| method | " + " | ".join(f"{c}" for c in cells_list) + " | exponent p (64..256) |"
    rule = "|---|" + "---:|" * len(cells_list) + "---:|"
    lines = [head, rule]
    for method in METHOD_NAMES:
        if method not in times:
            continue
        row = times[method]
        fit = [c for c in FIT_CELLS if c in row]
        p = fit_exponent(fit, [row[c] for c in fit]) if len(fit) >= 2 else float("nan")
        lines.append(f"| {method} | " + " | ".join(
            f"{row[c]:.3g}" if c in row else "-" for c in cells_list) + f" | {p:.2f} |")
    lines.append("")
    lines.append(unit_note)
    return lines


def render(numpy_json: dict, bench_json: dict | None, total_s: float, build_dir: str,
           command: str) -> str:
    m = numpy_json["machine"]
    L = []
    L.append(f"Measured {numpy_json['date']} on {m['nproc']} cores ({m['cpu_model']}), "
             f"commit `{numpy_json['commit']}`, Python {m['python']}, NumPy {m['numpy']}; "
             f"1-minute load average {numpy_json.get('loadavg_start')} at the start "
             f"(the machine is shared). Command: `{command}` (what `make bench` runs, "
             f"with BUILD={build_dir}), {total_s:.0f} s in all. "
             f"Raw data: `bench/results/coverage_vs_numpy.json`, "
             f"`bench/results/coverage_bench.json` (not committed).")
    L.append("")
    a = numpy_json["agreement"]
    refs = a.get("references", {"loop": "bench/references/numpy_coverage.py coverage_map_numpy"})
    by_ref = a.get("max_abs_diff_db_by_reference", {})
    sizes = a.get("cells_by_reference", {})
    L.append(f"**Agreement** (`uavrelay.coverage_map` against both NumPy references of "
             f"`bench/references/numpy_coverage.py`: the vectorised `coverage_map_numpy_vectorised`, "
             f"the baseline, at {', '.join(map(str, sizes.get('vectorised', [])))} cells, "
             f"and the per-cell loop `coverage_map_numpy` at "
             f"{', '.join(map(str, sizes.get('loop', [])))}; "
             f"{len(a['uav_positions'])} UAV positions per size, "
             f"tolerance {a['tolerance_db']:g} dB, "
             f"float32 output): {'passed' if a['passed'] else 'FAILED'}, "
             f"max |difference| {a['max_abs_diff_db']:.3g} dB" +
             ("".join(f"; {ref} {d:.3g} dB" for ref, d in by_ref.items()) if by_ref else "") +
             ".")
    L.append("")
    agree: dict = {}
    for r in a["rows"]:
        key = (r["cells"], r["method"])
        agree.setdefault(key, {"row": r})[r.get("reference", "loop")] = r["max_abs_diff_db"]
    L.append("| cells | diffraction | max abs difference (dB), vectorised | "
             "max abs difference (dB), loop | cells with diffraction loss > 0 |")
    L.append("|---:|---|---:|---:|---:|")
    for (cells, method), e in agree.items():
        r = e["row"]
        shadow = r["cells_with_diffraction_loss"]
        shadow_s = "-" if shadow is None else f"{shadow} of {r['uavs'] * r['cells'] ** 2}"
        diffs = " | ".join(f"{e[ref]:.3g}" if ref in e else "-" for ref in ("vectorised", "loop"))
        L.append(f"| {cells} | {method} | {diffs} | {shadow_s} |")
    L.append("")
    nthreads = m.get("default_threads", m["nproc"])

    def ms(st, digits):
        return "-" if not st else f"{st['best_s'] * 1e3:.{digits}f}"

    def ratio(st, suffix, bold):
        if st.get("ratio_best" + suffix) is None:
            return "-"
        best = f"{st['ratio_best' + suffix]:.0f}x"
        return (f"**{best}**" if bold else best) + f" ({st['ratio_median' + suffix]:.0f}x)"

    L.append("**Speed-up over NumPy**, diffraction `single`, one coverage map: NumPy time / "
             "`uavrelay.coverage_map` time, best of the repeats (ratio of medians in "
             "brackets), against the baseline, the vectorised NumPy "
             f"(`{refs.get('vectorised', 'coverage_map_numpy_vectorised')}`), and against "
             "the per-cell loop (`coverage_map_numpy`). The baseline and uavrelay are timed "
             f"in interleaved rounds; the loop after them. Coverage kernel "
             f"`{numpy_json.get('simd_kernel', m.get('simd_kernel', '?'))}`.")
    L.append("")
    L.append(f"| cells | NumPy vectorised (ms) | NumPy loop (ms) | uavrelay, 1 thread (ms) | "
             f"vs vectorised | vs loop | uavrelay, default = {nthreads} threads (ms) | "
             f"vs vectorised | vs loop |")
    L.append("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in numpy_json["speed_single"]:
        t1, t2 = r["threads_1"], r["threads_default"]
        loop = r.get("numpy_loop")
        vec = r.get("numpy")
        L.append(f"| {r['cells']} | {ms(vec, 2)}" +
                 (f" ({vec['repeats']} runs)" if vec else "") + f" | {ms(loop, 1)}" +
                 (f" ({loop['repeats']} runs)" if loop else "") +
                 f" | {ms(t1, 3)} | {ratio(t1, '', True)} | {ratio(t1, '_loop', False)} | "
                 f"{ms(t2, 3)} | {ratio(t2, '', True)} | {ratio(t2, '_loop', False)} |")
    L.append("")
    cpu = [f"{r['cells']}: {r['numpy']['cpu_per_wall']:.2f}" for r in numpy_json["speed_single"]
           if r.get("numpy") and "cpu_per_wall" in r["numpy"]]
    if numpy_json.get("uavrelay_128_default_ms") is not None or cpu:
        L.append((f"uavrelay at 128 x 128 cells, default threads: "
                  f"**{numpy_json['uavrelay_128_default_ms']:.3f} ms** per map (best of the "
                  "repeats). " if numpy_json.get("uavrelay_128_default_ms") is not None
                  else "") +
                 ("The vectorised NumPy's process CPU time / wall time (above 1 would mean a "
                  "second thread; below 1, time descheduled by other processes): " +
                  ", ".join(cpu) + "." if cpu else ""))
        L.append("")
    cells_list = [16, 32, 64, 128, 256]
    for label, title in (("threads_1", "1 thread"),
                         ("threads_default", f"default = {nthreads} threads")):
        g = numpy_json["growth"][label]
        times = {meth: {int(c): t * 1e3 for c, t in g[meth]["best_s"].items()} for meth in g}
        L.append(f"**Growth**, `uavrelay.coverage_map` from Python, {title}: "
                 f"time (ms, best of >= 5) against cells per side")
        L.append("")
        L += growth_table(times, cells_list,
                          "p: least-squares slope of log(time) against log(cells) over "
                          "64, 128, 256 cells.")
        L.append("")
    simd = numpy_json.get("simd")
    if simd and simd.get("speed"):
        k = simd["kernel"]
        L.append(f"**Vectorised kernels** (`{k}`, chosen at run time; `uavrelay.set_simd(False)` "
                 "or `UAVRELAY_SIMD=off` gives the scalar path) against the scalar path, "
                 "one thread, from Python. Agreement checked first, with the four UAV "
                 "positions above at 16, 64 and 128 cells: " +
                 ", ".join(f"{r['method']} {r['cells_differing']} of {r['cells_compared']}"
                           for r in simd["agreement"] if r["cells"] == 128) +
                 " cells differ at 128 cells (at most "
                 f"{max(r['max_float32_steps'] for r in simd['agreement']):.0f} float32 step, "
                 f"{max(r['max_abs_diff_db'] for r in simd['agreement']):.2g} dB, over all "
                 "sizes).")
        L.append("")
        L.append(f"| cells | diffraction | scalar (ms) | {k} (ms) | speed-up |")
        L.append("|---:|---|---:|---:|---:|")
        for r in simd["speed"]:
            L.append(f"| {r['cells']} | {r['method']} | {r['scalar']['best_s'] * 1e3:.3f} | "
                     f"{r['simd']['best_s'] * 1e3:.3f} | **{r['ratio_best']:.2f}x** |")
        L.append("")
    if bench_json is not None:
        ctx = bench_json.get("context", {})
        gb = google_benchmark_times(bench_json)
        for threads in sorted(gb):
            L.append(f"**Google Benchmark** `coverage_bench` (C++, no Python), "
                     f"{threads} thread{'s' if threads > 1 else ''}: real time (ms) per map")
            L.append("")
            L += growth_table(gb[threads], cells_list,
                              "Same scenario; `--benchmark_min_time` kept short.")
            L.append("")
        if ctx.get("library_build_type") == "debug":
            L.append("(Google Benchmark prints \"Library was built as DEBUG\": that is the "
                     "distribution's libbenchmark package; uavrelay and coverage_bench "
                     "are built in Release.)")
            L.append("")
    return "\n".join(L).rstrip() + "\n"


# One thread for the target: OpenMP and OpenBLAS (the PCA's products) both.
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
ENV_TARGET_FILTER = "BM_EnvStep/cells:64/mode:2/method:2$"
ENV_TARGET = 2000.0


def _env_rows(data: dict):
    step_rows, vec_rows = [], {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        fields = dict(part.split(":") for part in b["name"].split("/")[1:] if ":" in part)
        if b["name"].startswith("BM_EnvStep/"):
            mode, method = b.get("label", "/").split("/")
            step_rows.append((int(fields["cells"]), mode, method, b["steps_per_s"],
                              b["real_time"]))
        elif b["name"].startswith("BM_VectorEnvStep"):
            vec_rows.setdefault(int(fields["cells"]), {})[int(fields["envs"])] = \
                b["env_steps_per_s"]
    return step_rows, vec_rows


def run_env_benchmark(build_dir: Path, min_time: float) -> tuple[str, dict]:
    """Agreement, then env_bench (Google Benchmark) -> (markdown block, results)."""
    sys.path.insert(0, str(HERE))
    import env_agreement  # noqa: E402

    agreement = env_agreement.run()
    print("  " + env_agreement.describe(agreement), flush=True)
    if not agreement["passed"]:
        sys.exit("run.py: the environment with SIMD differs from the scalar path; "
                 "nothing timed")
    data = run_google_benchmark(build_dir, min_time, "env_bench", env=ONE_THREAD,
                                benchmark_filter="BM_EnvStep/")
    step_rows = _env_rows(data)[0]
    # VectorEnv on all cores (it makes OpenBLAS single-threaded itself).
    vec_rows = _env_rows(run_google_benchmark(build_dir, min_time, "env_bench",
                                              benchmark_filter="BM_VectorEnvStep",
                                              out_name="env_bench_vector.json"))[1]
    # The target row on its own in three settings, 5 repetitions each (this
    # VM's speed drifts by up to 25 % within minutes): best and median.
    settings = (("one thread, vectorised kernels (the target)", ONE_THREAD),
                ("one thread, UAVRELAY_SIMD=off", dict(ONE_THREAD, UAVRELAY_SIMD="off")),
                ("OpenBLAS's default threads", {"OMP_NUM_THREADS": "1"}))
    target_rows = []
    for k, (label, env) in enumerate(settings):
        d = run_google_benchmark(build_dir, 0.5, "env_bench",
                                 env=dict(env, BENCHMARK_REPETITIONS="5"),
                                 benchmark_filter=ENV_TARGET_FILTER,
                                 out_name=f"env_bench_target{k}.json")
        rates = sorted(r[3] for r in _env_rows(d)[0])
        target_rows.append({"setting": label, "env": env, "steps_per_s": rates[-1],
                            "median_steps_per_s": rates[len(rates) // 2],
                            "repetitions": rates})
    results = {"agreement": agreement, "kernel": agreement["kernel"],
               "steps": [{"cells": c, "mode": m, "diffraction": d, "steps_per_s": r,
                          "us_per_step": us} for c, m, d, r, us in step_rows],
               "vector_env": {str(c): row for c, row in vec_rows.items()},
               "target_settings": target_rows,
               "target_rate": target_rows[0]["steps_per_s"],
               "target_rate_median": target_rows[0]["median_steps_per_s"],
               "target_rate_scalar": target_rows[1]["steps_per_s"]}
    kernel = agreement["kernel"]
    lines = [env_agreement.describe(agreement), "",
             "**Environment step** (`bench/cpp/env_bench.cpp`, one `Environment`, one thread: "
             "`OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`; 15 users, random actions; "
             f"default config otherwise; coverage kernel `{kernel}`):", "",
             "| cells | observation | diffraction | steps/s | us/step |",
             "|---:|---|---|---:|---:|"]
    for cells, mode, method, rate, us in step_rows:
        lines.append(f"| {cells} | {mode} | {method} | {rate:,.0f} | {us:.0f} |")
    lines += ["", "**The target row** (64 x 64, pca_stack, Bullington), run after the table, "
              "setting by setting, 5 repetitions of at least 0.5 s each "
              "(`BENCHMARK_REPETITIONS=5`):", "",
              "| setting | steps/s, best | median | all repetitions |", "|---|---:|---:|---|"]
    for r in target_rows:
        env_s = " ".join(f"{k}={v}" for k, v in r["env"].items())
        lines.append(f"| {r['setting']} (`{env_s}`) | {r['steps_per_s']:,.0f} | "
                     f"{r['median_steps_per_s']:,.0f} | " +
                     ", ".join(f"{x:,.0f}" for x in r["repetitions"]) + " |")
    rate = results["target_rate"]
    median = target_rows[0]["median_steps_per_s"]
    lines += ["", f"Target (>= {ENV_TARGET:,.0f} steps/s, one thread): "
              f"**{'met' if rate >= ENV_TARGET else 'not met'}** by the best repetition "
              f"({rate:,.0f} steps/s), **{'met' if median >= ENV_TARGET else 'not met'}** by "
              f"the median ({median:,.0f}); {results['target_rate_scalar']:,.0f} with the "
              "scalar path.", ""]
    lines += [f"**VectorEnv** (pca_stack, Bullington; {os.cpu_count()} cores): "
              "environment steps per second, all environments together", "",
              "| cells | 1 env | 2 envs | 4 envs |", "|---:|---:|---:|---:|"]
    for cells, row in sorted(vec_rows.items()):
        rates = " | ".join(f"{row.get(n, float('nan')):,.0f}" for n in (1, 2, 4))
        lines.append(f"| {cells} | {rates} |")
    return "\n".join(lines) + "\n", results


# The target's map sizes (raw16 and raw32 have the stack's shape, so make bench
# times the stack only; pca16,pca32 are the TD3-PCA observations).
ETD3_SHAPES = "stack16,stack32"
# Python variants (bench/references/etd3_update_torch.py --variants); with more than one
# thread the literal Fujimoto code (plain) is left out to keep make bench short.
ETD3_VARIANTS = "plain,tuned,tuned+malloc"
ETD3_VARIANTS_MULTI = "tuned,tuned+malloc"
# What each shape of bench/cpp/etd3_update_bench.cpp is.
ETD3_OBSERVATION = {"raw": "raw map (TD3)", "pca": "compressed map (TD3-PCA)",
                    "stack": "E-TD3 stack of 4 compressed maps (= raw map's shape)"}
ETD3_TARGET = 1.5  # LibTorch updates/s over PyTorch's, at 16 x 16 and 32 x 32


def run_etd3_benchmark(build_dir: Path, configs, seconds: float, repeats: int,
                       shapes: str = ETD3_SHAPES) -> list[dict]:
    """bench/references/etd3_update_torch.py --cpp for each configuration ("1", "2", or
    "2:passive": 2 threads with OMP_WAIT_POLICY=passive for both sides) -> its JSONs."""
    exe = build_dir / "bench" / "etd3_update_bench"
    if not exe.exists():
        sys.exit(f"run.py: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target etd3_update_bench")
    runs = []
    for config in configs:
        threads, _, policy = config.partition(":")
        threads = int(threads)
        env = dict(os.environ)
        env.pop("OMP_WAIT_POLICY", None)
        if policy:
            env["OMP_WAIT_POLICY"] = policy
        out = RESULTS / (f"etd3_update_threads{threads}" + (f"_{policy}" if policy else "") +
                         ".json")
        cmd = [sys.executable, str(HERE / "etd3_update_torch.py"), "--threads", str(threads),
               "--seconds", f"{seconds:g}", "--repeats", str(repeats), "--shapes", shapes,
               "--variants", ETD3_VARIANTS if threads == 1 else ETD3_VARIANTS_MULTI,
               "--cpp", str(exe),
               "--json", str(out)]
        print("$ " + (f"OMP_WAIT_POLICY={policy} " if policy else "") + " ".join(cmd),
              flush=True)
        t0 = time.perf_counter()
        if subprocess.run(cmd, env=env).returncode != 0:
            sys.exit("run.py: etd3_update_torch.py failed (see above)")
        print(f"  etd3 ({config}): {time.perf_counter() - t0:.1f} s -> {out}", flush=True)
        run = json.loads(out.read_text())
        run["policy"] = policy
        runs.append(run)
    return runs


ETD3_BUSY = 0.2  # cores taken by other processes above which a row is flagged


def _etd3_label(run: dict) -> str:
    t = run["threads"]
    label = f"{t} thread{'s' if t > 1 else ''}"
    return label + (f", OMP_WAIT_POLICY={run['policy']}" if run.get("policy") else "")


def render_etd3(runs: list[dict], command: str, total_s: float) -> str:
    """The `etd3` block: updates/s PyTorch against LibTorch, GFLOP/s against sgemm."""
    m = runs[0]["machine"]
    L = [f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{m['commit']}`" + (" (agent or benchmark sources differ from it)"
                               if m["agent_sources_modified"] else "") +
         f", Python {m['python']}, torch {m['torch']} (Debian's python3-torch; the C++ side "
         f"links the same libtorch). Command: `{command}`, {total_s:.0f} s for this part; "
         + (f"best of {runs[0]['repeats']} rounds, " if runs[0].get("repeats", 1) > 1
            else "one round, ") +
         f"at least {runs[0]['seconds']:g} s and 6 updates per side and shape. "
         "Raw data: `bench/results/etd3_update_threads*.json` (not committed).", ""]
    loads = []
    for run in runs:
        ld = run["machine"].get("load", {})
        if ld.get("other_cores") is not None:
            loads.append(f"{ld['other_cores']:.2f} cores on average during the "
                         f"{_etd3_label(run)} run ({ld['wall_s']:.0f} s)")
    if loads:
        L += ["Other processes took " + ", ".join(loads) +
              f" (from /proc/stat; 1-minute load average {m['loadavg']} at the start); "
              "the last column gives it per row.", ""]
    variants = []  # the union, in order
    for run in runs:
        variants += [v for v in run["variants"] if v not in variants]
    malloc = " ".join(f"{k}={v}" for k, v in m.get("malloc_env", {}).items())
    L += ["One update (batch 100, Table 1 networks, E-TD3 options): updates/s, higher is "
          "better. PyTorch `plain`: Fujimoto's TD3.py as written; `tuned`: Adam(foreach=True), "
          "foreach Polyak, Q1 frozen for the actor step; `+malloc`: the same in a process "
          f"with `{malloc}` (glibc keeps freed blocks; see below). Each Python measurement "
          "is a fresh process. Ratio: LibTorch over each PyTorch variant, measured seconds "
          "apart. GFLOP/s: LibTorch's GEMM work per second against the fastest sgemm of "
          "the same threads.", ""]
    head = ("| threads | map | observation | " +
            " | ".join(f"PyTorch {v}" for v in variants) + " | LibTorch | " +
            " | ".join(f"LibTorch / {v}" for v in variants) +
            " | GFLOP per update | LibTorch GFLOP/s | of sgemm peak | other processes "
            "(cores) |")
    L += [head, "|---|---|---|" + "---:|" * (2 * len(variants) + 5)]
    for run in runs:
        peak = max(run["sgemm_gflops"].values()) if run["sgemm_gflops"] else float("nan")
        for name, r in run["table"].items():
            kind = name.rstrip("0123456789")
            ratios = [r["libtorch"] / r[v] if v in r else None for v in variants]
            L.append(f"| {_etd3_label(run)} | {r['rows']} x {r['cols']} | "
                     f"{ETD3_OBSERVATION[kind]} | " +
                     " | ".join(f"{r[v]:.2f}" if v in r else "-" for v in variants) +
                     f" | **{r['libtorch']:.2f}** | " +
                     " | ".join(f"**{x:.2f}x**" if x is not None else "-" for x in ratios) +
                     f" | {r['gflop_per_update']:.2f} | {r['libtorch_gflops']:.1f} | "
                     f"{100 * r['libtorch_gflops'] / peak:.0f} % | "
                     f"{r.get('other_cores', float('nan')):.2f} |")
    L += ["", "sgemm (OpenBLAS `cblas_sgemm`, `BM_SgemmPeak`, M x K x N; the last two are "
          "the critic's first dense layer at 16 x 16 and 32 x 32; the best of the runs "
          "after each shape), GFLOP/s: " + "; ".join(
              f"{_etd3_label(run)}: " + ", ".join(
                  f"{k} {v:.1f}" for k, v in run["sgemm_gflops"].items()) for run in runs) +
          ".", ""]
    L += render_etd3_bound(runs)
    for run in runs:
        vs = run["variants"]
        default = [v for v in vs if "+malloc" not in v]
        groups = [("PyTorch as written and run by default (" +
                   ("the faster of " if len(default) > 1 else "") + ", ".join(default) + ")",
                   default),
                  ("PyTorch with the allocator setting (" +
                   ", ".join(v for v in vs if "+malloc" in v) + ")",
                   [v for v in vs if "+malloc" in v])]
        rows = {name: r for name, r in run["table"].items() if not name.startswith("pca")}
        if not rows:
            continue
        parts = []
        for title, group in groups:
            if not group:
                continue
            ratio = {f"{r['rows']}x{r['cols']}": min(r["libtorch"] / r[v] for v in group)
                     for r in rows.values()}
            ok = all(x >= ETD3_TARGET for x in ratio.values())
            parts.append(f"against {title}: **{'met' if ok else 'not met'}** (" +
                         ", ".join(f"{k}: {x:.2f}x" for k, x in ratio.items()) + ")")
        busy = max(r.get("other_cores", 0.0) for r in rows.values())
        line = (f"Target (LibTorch >= {ETD3_TARGET}x the updates/s of PyTorch at 16 x 16 "
                f"and 32 x 32), {_etd3_label(run)}: " + "; ".join(parts))
        if busy > ETD3_BUSY:
            line += (f". Other processes took up to {busy:.2f} of the {m['nproc']} cores "
                     "during these rows" +
                     (f", so the {run['threads']} threads did not have {run['threads']} "
                      "cores" if run["threads"] > 1 and busy > 0.5 else ""))
        L += [line + ".", ""]
    return "\n".join(L).rstrip() + "\n"


def render_etd3_bound(runs: list[dict]) -> list[str]:
    L = []
    for run in runs:
        bounds = common.etd3_bounds(run)
        if not bounds or run["threads"] != 1 or run.get("policy"):
            continue
        vs = [v for v in run["variants"] if "plain" not in v]
        L += [f"**What bounds the update** ({_etd3_label(run)}): the counted GEMM work at the "
              f"best sgemm rate of the run ({max(run['sgemm_gflops'].values()):.1f} GFLOP/s) "
              "plus the bytes a fused Adam and Polyak must move over the parameters at the "
              f"triad bandwidth (`BM_StreamTriad`, {run['triad_gb_per_s']:.1f} GB/s): no "
              "implementation of the same update on this core is faster. The last columns: "
              "the speed-up over each PyTorch variant that even an update at the bound would "
              "have.", "",
              "| map | GEMM at peak (ms) | parameter bytes at triad (ms) | bound (ms) | "
              "LibTorch time / bound | " +
              " | ".join(f"bound's speed-up over {v}" for v in vs) + " |",
              "|---|---:|---:|---:|---:|" + "---:|" * len(vs)]
        for b in bounds.values():
            L.append(f"| {b['map']} | {1e3 * b['gemm_s']:.1f} | {1e3 * b['memory_s']:.1f} | "
                     f"{1e3 * b['bound_s']:.1f} | {b['libtorch_over_bound']:.2f}x | " +
                     " | ".join(f"{b['allowed'][v]:.2f}x" for v in vs) + " |")
        L.append("")
    return L


# "" when the coverage kernel in use is the CPU's best; "@avx2" (say) when
# UAVRELAY_SIMD forced another: the run then writes its own blocks
# (<!-- env@avx2:begin -->) and its own entry of bench/results.json.
KERNEL_TAG = ""
# The machine of this run (bench/common.py machine()); every block that
# update_doc writes starts with machine_line(MACHINE).
MACHINE: dict = {}


def kernel_tag(machine: dict) -> str:
    """KERNEL_TAG for a run on `machine` (bench/common.py machine())."""
    if machine["simd_kernel"] == machine["best_simd_kernel"]:
        return ""
    return "@" + machine["simd_kernel"]


def machine_line(machine: dict) -> str:
    """The CPU and kernels every figure names."""
    return (f"{machine['nproc']} cores ({machine['cpu_model']}), coverage kernel "
            f"`{machine['simd_kernel']}` (best on this CPU: `{machine['best_simd_kernel']}`), "
            f"OpenBLAS core `{machine['blas_core'] or 'unknown'}`, {machine['platform']}")


def update_doc(block: str, begin: str = BEGIN, end: str = END,
               heading: str = "## Measured") -> None:
    if KERNEL_TAG:
        begin = begin.replace(":begin", KERNEL_TAG + ":begin")
        end = end.replace(":end", KERNEL_TAG + ":end")
        heading += f" ({KERNEL_TAG[1:]} kernel forced)"
    if MACHINE:
        block = f"Machine: {machine_line(MACHINE)}.\n\n" + block
    text = DOC.read_text() if DOC.exists() else "# Performance\n"
    new_block = f"{begin}\n{block}{end}"
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = head + new_block + tail
    else:
        text = text.rstrip() + f"\n\n{heading}\n\n" + new_block + "\n"
    DOC.parent.mkdir(parents=True, exist_ok=True)
    DOC.write_text(text)
    print(f"  updated {DOC}")


PARTS = ("coverage", "pca", "env", "etd3", "ab", "train", "scaling", "api", "paper", "import")
AB_SETTINGS = (("1 thread", 1, {"OMP_NUM_THREADS": "1"}),
               ("2 threads, OMP_WAIT_POLICY=passive", 2, {"OMP_WAIT_POLICY": "passive"}))


def run_ab_benchmark(build_dir: Path, seconds: float, repeats: int) -> dict:
    """bench/update_ab_bench at each AB_SETTINGS; {setting: its JSON}."""
    exe = build_dir / "bench" / "update_ab_bench"
    if not exe.exists():
        sys.exit(f"run.py: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target update_ab_bench")
    runs = {}
    for label, threads, extra in AB_SETTINGS:
        out = RESULTS / f"update_ab_{threads}.json"
        cmd = [str(exe), "--seconds", str(seconds), "--repeats", str(repeats),
               "--threads", str(threads), "--json", str(out)]
        print("$ " + " ".join(f"{k}={v}" for k, v in extra.items()) + " " + " ".join(cmd),
              flush=True)
        if subprocess.run(cmd, env={**os.environ, **extra}).returncode != 0:
            sys.exit("run.py: update_ab_bench failed (see above)")
        runs[label] = json.loads(out.read_text())
    return runs


def render_ab(runs: dict, header: str) -> str:
    L = [header, "| setting | map | agent (updates/s) | torch::nn reference | agent / reference |",
         "|---|---|---|---|---|"]
    for label, run in runs.items():
        for shape, r in run["shapes"].items():
            L.append(f"| {label} | {shape.replace('x', ' x ')} | {r['agent_updates_per_s']:.1f} | "
                     f"{r['torch_nn_updates_per_s']:.1f} | {r['ratio']:.2f}x |")
    return "\n".join(L) + "\n"


RESULTS_JSON = HERE / "results.json"
TARGETS_BEGIN, TARGETS_END = "<!-- targets:begin -->", "<!-- targets:end -->"


def _machine_header(command: str) -> dict:
    return common.machine(command=command)


def _helper_module(name: str):
    sys.path.insert(0, str(HERE))
    import importlib

    return importlib.import_module(name)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Run the benchmarks (make bench).")
    parser.add_argument("--build", required=True, type=Path,
                        help="CMake build tree holding bench/coverage_bench")
    parser.add_argument("--min-time", type=float, default=0.05,
                        help="--benchmark_min_time of coverage_bench, seconds")
    parser.add_argument("--no-cpp", action="store_true",
                        help="skip the Google Benchmark programs (and the etd3 part)")
    parser.add_argument("--no-doc", action="store_true",
                        help="do not rewrite docs/performance.md")
    parser.add_argument("--parts", default=",".join(PARTS),
                        help="comma-separated subset of " + ",".join(PARTS) +
                             "; none: only the target verdicts from bench/results.json")
    parser.add_argument("--etd3-seconds", type=float, default=1.5,
                        help="etd3: minimum measuring time per shape and side, seconds")
    parser.add_argument("--etd3-repeats", type=int, default=1,
                        help="etd3: rounds over the shapes (best round reported)")
    parser.add_argument("--etd3-threads", default="1,2,2:passive",
                        help="etd3: thread counts, comma-separated; N:passive runs both "
                             "sides with OMP_WAIT_POLICY=passive")
    parser.add_argument("--etd3-shapes", default=ETD3_SHAPES,
                        help="etd3: shapes of bench/cpp/etd3_update_bench.cpp "
                             "(raw16,pca16,stack16,raw32,pca32,stack32)")
    args = parser.parse_args(argv)
    parts = [p for p in args.parts.split(",") if p]
    if parts == ["none"]:  # only the verdicts, from bench/results.json
        parts = []
    elif not parts or any(p not in PARTS for p in parts):
        parser.error(f"--parts: choose from {','.join(PARTS)} (or none: only the targets "
                     f"from bench/results.json), got {args.parts!r}")
    t0 = time.perf_counter()
    RESULTS.mkdir(parents=True, exist_ok=True)
    command = "python bench/run.py " + " ".join(argv if argv is not None else sys.argv[1:])
    # bench/results.json keeps the last result of every part; this run replaces
    # the parts it runs. A run with a forced kernel (UAVRELAY_SIMD) keeps its
    # own record under "kernel_runs".
    global KERNEL_TAG, MACHINE
    MACHINE = _machine_header(command)
    KERNEL_TAG = kernel_tag(MACHINE)
    print("bench/run.py on " + machine_line(MACHINE), flush=True)
    everything = json.loads(RESULTS_JSON.read_text()) if RESULTS_JSON.exists() else {}
    record = everything
    if KERNEL_TAG:
        record = everything.setdefault("kernel_runs", {}).setdefault(KERNEL_TAG[1:], {})
    record.setdefault("parts", {})
    if parts or "last_run" not in record:
        record["last_run"] = MACHINE
    elapsed = record.setdefault("part_seconds", {})

    def finish(part: str, data, t_part: float) -> None:
        record["parts"][part] = data
        record["parts"][part + "_measured"] = record["last_run"]
        elapsed[part] = time.perf_counter() - t_part
        # Kept part by part, so that a later part's failure loses nothing.
        RESULTS_JSON.write_text(json.dumps(everything, indent=1) + "\n")

    numpy_json = None
    if "coverage" in parts:
        t_part = time.perf_counter()
        bench_json = None if args.no_cpp else run_google_benchmark(args.build, args.min_time)
        numpy_out = RESULTS / "coverage_vs_numpy.json"
        cmd = [sys.executable, str(HERE / "coverage_vs_numpy.py"), "--out", str(numpy_out)]
        print("$ " + " ".join(cmd), flush=True)
        if subprocess.run(cmd).returncode != 0:
            sys.exit("run.py: coverage_vs_numpy.py failed (see above); docs/performance.md "
                     "not updated")
        numpy_json = json.loads(numpy_out.read_text())
        finish("coverage", numpy_json, t_part)
        if not args.no_doc:
            update_doc(render(numpy_json, bench_json, time.perf_counter() - t_part,
                              str(args.build), command))

    m = record["last_run"]
    header = (f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), "
              f"commit `{m['commit']}`, command `{command}`. Raw data: RAW.\n\n")
    if "env" in parts and not args.no_cpp:
        t_part = time.perf_counter()
        env_block, env_results = run_env_benchmark(args.build, args.min_time)
        finish("env", env_results, t_part)
        if not args.no_doc:
            update_doc(header.replace("RAW", "`bench/results/env_bench*.json`") + env_block,
                       "<!-- env:begin -->", "<!-- env:end -->", "## Environment steps")

    # Incremental PCA against scikit-learn, and map compression.
    if "pca" in parts:
        t_part = time.perf_counter()
        pca_out = RESULTS / "pca_vs_sklearn.json"
        cmd = [sys.executable, str(HERE / "pca_vs_sklearn.py"), "--out", str(pca_out)]
        print("$ " + " ".join(cmd), flush=True)
        if subprocess.run(cmd).returncode != 0:
            sys.exit("run.py: pca_vs_sklearn.py failed (see above)")
        pca_json = json.loads(pca_out.read_text())
        finish("pca", pca_json, t_part)
        if not args.no_doc:
            pca_vs_sklearn = _helper_module("pca_vs_sklearn")
            update_doc(header.replace("RAW", "`bench/results/pca_vs_sklearn.json`") +
                       pca_vs_sklearn.render(pca_json),
                       "<!-- pca:begin -->", "<!-- pca:end -->",
                       "## Incremental PCA and map compression")

    # One E-TD3 update: LibTorch (C++) against PyTorch (Python), side by side.
    if "etd3" in parts and not args.no_cpp:
        t_part = time.perf_counter()
        configs = [c for c in args.etd3_threads.split(",") if c]
        runs = run_etd3_benchmark(args.build, configs, args.etd3_seconds, args.etd3_repeats,
                                  args.etd3_shapes)
        finish("etd3", runs, t_part)
        if not args.no_doc:
            update_doc(render_etd3(runs, command, time.perf_counter() - t_part),
                       "<!-- etd3:begin -->", "<!-- etd3:end -->",
                       "## E-TD3 update: LibTorch against PyTorch")

    # The agent's update against the torch::nn reference (A/B).
    if "ab" in parts and not args.no_cpp:
        t_part = time.perf_counter()
        runs = run_ab_benchmark(args.build, args.etd3_seconds, max(2, args.etd3_repeats))
        finish("ab", runs, t_part)
        if not args.no_doc:
            update_doc(render_ab(runs, header.replace("RAW", "`bench/results/update_ab_*.json`")),
                       "<!-- ab:begin -->", "<!-- ab:end -->",
                       "## E-TD3 update: hand-written backward passes against autograd (A/B)")

    # The whole training loop, and how the costs grow (their own modules).
    for part, module, title in (("train", "train_loop_torch",
                                 "## Whole training loop: C++ trainer against a Python loop"),
                                ("scaling", "scaling", "## How the costs grow"),
                                ("api", "api_overhead", "## Python API overhead"),
                                ("paper", "paper_scale", "## The paper's scale"),
                                ("import", "import_time", "## Import time")):
        if part not in parts or (args.no_cpp and part != "import"):
            continue
        t_part = time.perf_counter()
        mod = _helper_module(module)
        data = mod.run(args.build)
        finish(part, data, t_part)
        if not args.no_doc:
            update_doc(mod.render(data), f"<!-- {part}:begin -->", f"<!-- {part}:end -->",
                       title)

    targets = _helper_module("targets")
    record["targets"] = targets.evaluate(record["parts"])
    RESULTS_JSON.write_text(json.dumps(everything, indent=1) + "\n")
    print(f"  wrote {RESULTS_JSON}")
    if not args.no_doc:
        lr = record["last_run"]
        measured = sorted({record["parts"][p + "_measured"]["commit"] for p in PARTS
                           if p + "_measured" in record["parts"]})
        where = "bench/results.json" + (f", kernel_runs.{KERNEL_TAG[1:]}" if KERNEL_TAG else "")
        head = (f"From `{where}`, last written {lr['date']} by `{lr['command']}` "
                f"with the coverage kernel `{lr['simd_kernel']}`; parts measured at commit(s) "
                + ", ".join(f"`{c}`" for c in measured) + ". Each part's section below gives "
                "its own date, command and raw data.")
        rows = record["targets"]
        if KERNEL_TAG:  # only what this run measured
            rows = [r for r in rows if r["measured"] is not None]
        update_doc(targets.render(rows, head), TARGETS_BEGIN, TARGETS_END,
                   "## Targets")
    print(f"bench/run.py: done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
