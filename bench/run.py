"""`make bench` driver: Google Benchmark + the NumPy comparison -> docs/performance.md.

    python bench/run.py --build BUILD_DIR

1. runs BUILD_DIR/bench/coverage_bench (Google Benchmark; JSON to
   bench/results/coverage_bench.json), a short --benchmark_min_time so the
   whole sweep (cells 16..256 x 4 methods x 1, 2 threads) takes seconds;
2. runs bench/coverage_vs_numpy.py (agreement check against the NumPy
   reference, then the speed and growth tables; JSON to
   bench/results/coverage_vs_numpy.json); a failed agreement check aborts;
3. rewrites the measured tables of docs/performance.md between the markers
   <!-- coverage:begin --> and <!-- coverage:end -->.

The whole run takes well under a minute on 2 cores (budget: 5 minutes).
"""
from __future__ import annotations

import argparse
import json
import os
import math
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
DOC = ROOT / "docs" / "performance.md"
BEGIN = "<!-- coverage:begin -->"
END = "<!-- coverage:end -->"
METHOD_NAMES = ("none", "single", "bullington", "deygout")
FIT_CELLS = (64, 128, 256)


def fit_exponent(cells, seconds):
    """Least-squares slope of log(time) against log(cells)."""
    xs = [math.log(c) for c in cells]
    ys = [math.log(t) for t in seconds]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return (sum((x - mx) * (y - my) for x, y in zip(xs, ys)) /
            sum((x - mx) ** 2 for x in xs))


def run_google_benchmark(build_dir: Path, min_time: float,
                         program: str = "coverage_bench") -> dict:
    """Runs BUILD/bench/PROGRAM with JSON output; returns the parsed JSON."""
    exe = build_dir / "bench" / program
    if not exe.exists():
        sys.exit(f"run.py: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target {program}")
    out = RESULTS / f"{program}.json"
    cmd = [str(exe), "--benchmark_format=json", f"--benchmark_out={out}",
           "--benchmark_out_format=json", f"--benchmark_min_time={min_time}"]
    print("$ " + " ".join(cmd), flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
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
    L.append(f"**Agreement** (`uavrelay.coverage_map` against the NumPy reference, "
             f"{len(a['uav_positions'])} UAV positions per size, tolerance {a['tolerance_db']:g} dB, "
             f"float32 output): {'passed' if a['passed'] else 'FAILED'}, "
             f"max |difference| {a['max_abs_diff_db']:.3g} dB.")
    L.append("")
    L.append("| cells | diffraction | max abs difference (dB) | cells with diffraction loss > 0 |")
    L.append("|---:|---|---:|---:|")
    for r in a["rows"]:
        shadow = r["cells_with_diffraction_loss"]
        shadow_s = "-" if shadow is None else f"{shadow} of {r['uavs'] * r['cells'] ** 2}"
        L.append(f"| {r['cells']} | {r['method']} | {r['max_abs_diff_db']:.3g} | {shadow_s} |")
    L.append("")
    nthreads = m.get("default_threads", m["nproc"])
    L.append(f"**Speed-up over NumPy**, diffraction `single`, one coverage map "
             f"(best of the repeats; ratio of medians in brackets):")
    L.append("")
    L.append(f"| cells | NumPy (ms) | uavrelay, 1 thread (ms) | speed-up | "
             f"uavrelay, default = {nthreads} threads (ms) | speed-up |")
    L.append("|---:|---:|---:|---:|---:|---:|")
    for r in numpy_json["speed_single"]:
        t1, t2 = r["threads_1"], r["threads_default"]
        L.append(f"| {r['cells']} | {r['numpy']['best_s'] * 1e3:.1f} "
                 f"({r['numpy']['repeats']} runs) | {t1['best_s'] * 1e3:.3f} | "
                 f"**{t1['ratio_best']:.0f}x** ({t1['ratio_median']:.0f}x) | "
                 f"{t2['best_s'] * 1e3:.3f} | **{t2['ratio_best']:.0f}x** "
                 f"({t2['ratio_median']:.0f}x) |")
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


def run_env_benchmark(build_dir: Path, min_time: float) -> str:
    """env_bench (Google Benchmark) -> a markdown block."""
    data = run_google_benchmark(build_dir, min_time, "env_bench")
    step_rows, vec_rows = [], {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        fields = dict(part.split(":") for part in b["name"].split("/")[1:] if ":" in part)
        if b["name"].startswith("BM_EnvStep"):
            mode, method = b.get("label", "/").split("/")
            step_rows.append((int(fields["cells"]), mode, method, b["steps_per_s"],
                              b["real_time"]))
        else:
            vec_rows.setdefault(int(fields["cells"]), {})[int(fields["envs"])] = \
                b["env_steps_per_s"]
    lines = ["**Environment step** (`bench/env_bench.cpp`, one `Environment`, one thread, "
             "15 users, random actions; default config otherwise):", "",
             "| cells | observation | diffraction | steps/s | us/step |",
             "|---:|---|---|---:|---:|"]
    for cells, mode, method, rate, us in step_rows:
        lines.append(f"| {cells} | {mode} | {method} | {rate:,.0f} | {us:.0f} |")
    lines += ["", f"**VectorEnv** (pca_stack, Bullington; {os.cpu_count()} cores): "
              "environment steps per second, all environments together", "",
              "| cells | 1 env | 2 envs | 4 envs |", "|---:|---:|---:|---:|"]
    for cells, row in sorted(vec_rows.items()):
        lines.append(f"| {cells} | " + " | ".join(f"{row.get(n, float('nan')):,.0f}"
                                                 for n in (1, 2, 4)) + " |")
    return "\n".join(lines) + "\n"


def update_doc(block: str, begin: str = BEGIN, end: str = END,
               heading: str = "## Measured") -> None:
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Run the benchmarks (make bench).")
    parser.add_argument("--build", required=True, type=Path,
                        help="CMake build tree holding bench/coverage_bench")
    parser.add_argument("--min-time", type=float, default=0.05,
                        help="--benchmark_min_time of coverage_bench, seconds")
    parser.add_argument("--no-cpp", action="store_true",
                        help="skip the Google Benchmark program")
    parser.add_argument("--no-doc", action="store_true",
                        help="do not rewrite docs/performance.md")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    RESULTS.mkdir(parents=True, exist_ok=True)
    bench_json = None if args.no_cpp else run_google_benchmark(args.build, args.min_time)
    numpy_out = RESULTS / "coverage_vs_numpy.json"
    cmd = [sys.executable, str(HERE / "coverage_vs_numpy.py"), "--out", str(numpy_out)]
    print("$ " + " ".join(cmd), flush=True)
    if subprocess.run(cmd).returncode != 0:
        sys.exit("run.py: coverage_vs_numpy.py failed (see above); docs/performance.md "
                 "not updated")
    numpy_json = json.loads(numpy_out.read_text())
    total = time.perf_counter() - t0
    command = "python bench/run.py " + " ".join(argv if argv is not None else sys.argv[1:])
    if not args.no_doc:
        update_doc(render(numpy_json, bench_json, total, str(args.build), command))

    env_block = None if args.no_cpp else run_env_benchmark(args.build, args.min_time)

    # Incremental PCA against scikit-learn, and map compression.
    pca_out = RESULTS / "pca_vs_sklearn.json"
    cmd = [sys.executable, str(HERE / "pca_vs_sklearn.py"), "--out", str(pca_out)]
    print("$ " + " ".join(cmd), flush=True)
    if subprocess.run(cmd).returncode != 0:
        sys.exit("run.py: pca_vs_sklearn.py failed (see above)")
    if not args.no_doc:
        sys.path.insert(0, str(HERE))
        import pca_vs_sklearn  # noqa: E402

        m = numpy_json["machine"]
        header = (f"Measured {numpy_json['date']} on {m['nproc']} cores ({m['cpu_model']}), "
                  f"commit `{numpy_json['commit']}`, command `{command}`. Raw data: "
                  "`bench/results/pca_vs_sklearn.json`.\n\n")
        update_doc(header + pca_vs_sklearn.render(json.loads(pca_out.read_text())),
                   "<!-- pca:begin -->", "<!-- pca:end -->",
                   "## Incremental PCA and map compression")
        if env_block is not None:
            update_doc(header.replace("`bench/results/pca_vs_sklearn.json`",
                                      "`bench/results/env_bench.json`") + env_block,
                       "<!-- env:begin -->", "<!-- env:end -->", "## Environment steps")
    print(f"bench/run.py: done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
