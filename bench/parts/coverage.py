"""Part `coverage` of bench/run.py: one coverage map, against NumPy and in C++.

Runs BUILD/bench/coverage_bench (Google Benchmark, bench/cpp/coverage_bench.cpp;
skipped with --no-cpp) and bench/parts/coverage_vs_numpy.py (agreement with the
NumPy references of bench/references/numpy_coverage.py, the speed-up over them,
growth with the map size, the vectorised kernels against the scalar path), and
renders the `coverage` block of docs/performance.md.
"""
from __future__ import annotations

import json
import time

import common  # bench/common.py
from common import fit_exponent

TITLE = "## Measured"
NEEDS_CPP = False
METHOD_NAMES = ("none", "single", "bullington", "deygout")
FIT_CELLS = (64, 128, 256)
CELLS_LIST = (16, 32, 64, 128, 256)
SCRIPT = common.BENCH / "parts" / "coverage_vs_numpy.py"


def part(ctx) -> tuple[dict, str]:
    """Measures; returns (the coverage_vs_numpy.py JSON, the markdown block)."""
    t0 = time.perf_counter()
    bench_json = None if ctx.no_cpp else common.run_google_benchmark(ctx.build, ctx.min_time)
    out = common.RESULTS / "coverage_vs_numpy.json"
    common.run_script(SCRIPT, "--out", str(out))
    data = json.loads(out.read_text())
    return data, render(data, bench_json, time.perf_counter() - t0, str(ctx.build), ctx.command)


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
    """The `coverage` block: agreement, speed-up, growth, kernels, Google Benchmark."""
    m = numpy_json["machine"]
    L = [f"Measured {numpy_json['date']} on {m['nproc']} cores ({m['cpu_model']}), "
         f"commit `{numpy_json['commit']}`, Python {m['python']}, NumPy {m['numpy']}; "
         f"1-minute load average {numpy_json.get('loadavg_start')} at the start "
         f"(the machine is shared). Command: `{command}` (what `make bench` runs, "
         f"with BUILD={build_dir}), {total_s:.0f} s in all. "
         f"Raw data: `bench/results/coverage_vs_numpy.json`, "
         f"`bench/results/coverage_bench.json` (not committed).", ""]
    L += _agreement_lines(numpy_json)
    L += _speed_lines(numpy_json)
    L += _growth_lines(numpy_json)
    L += _simd_lines(numpy_json.get("simd"))
    if bench_json is not None:
        L += _google_benchmark_lines(bench_json)
    return "\n".join(L).rstrip() + "\n"


def _agreement_lines(numpy_json: dict) -> list[str]:
    """uavrelay.coverage_map against both NumPy references."""
    L = []
    a = numpy_json["agreement"]
    by_ref = a.get("max_abs_diff_db_by_reference", {})
    sizes = a.get("cells_by_reference", {})
    L.append(f"**Agreement** (`uavrelay.coverage_map` against both NumPy references of "
             f"`bench/references/`: the vectorised `coverage_map_numpy_vectorised` "
             f"(`numpy_coverage_vectorised.py`), the baseline, at "
             f"{', '.join(map(str, sizes.get('vectorised', [])))} cells, "
             f"and the per-cell loop `coverage_map_numpy` (`numpy_coverage.py`) at "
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
    return L


def _speed_lines(numpy_json: dict) -> list[str]:
    """The speed-up over the NumPy references, one map, diffraction `single`."""
    m = numpy_json["machine"]
    refs = numpy_json["agreement"].get("references", {})
    L = []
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
    return L


def _growth_lines(numpy_json: dict) -> list[str]:
    """Time against cells per side, every diffraction method, both thread counts."""
    nthreads = numpy_json["machine"].get("default_threads", numpy_json["machine"]["nproc"])
    L = []
    for label, title in (("threads_1", "1 thread"),
                         ("threads_default", f"default = {nthreads} threads")):
        g = numpy_json["growth"][label]
        times = {meth: {int(c): t * 1e3 for c, t in g[meth]["best_s"].items()} for meth in g}
        L.append(f"**Growth**, `uavrelay.coverage_map` from Python, {title}: "
                 f"time (ms, best of >= 5) against cells per side")
        L.append("")
        L += growth_table(times, CELLS_LIST,
                          "p: least-squares slope of log(time) against log(cells) over "
                          "64, 128, 256 cells.")
        L.append("")
    return L


def _simd_lines(simd: dict | None) -> list[str]:
    """The vectorised kernels against the scalar path."""
    L = []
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
    return L


def _google_benchmark_lines(bench_json: dict) -> list[str]:
    """coverage_bench: the C++ time per map, no Python."""
    L = []
    ctx = bench_json.get("context", {})
    gb = google_benchmark_times(bench_json)
    for threads in sorted(gb):
        L.append(f"**Google Benchmark** `coverage_bench` (C++, no Python), "
                 f"{threads} thread{'s' if threads > 1 else ''}: real time (ms) per map")
        L.append("")
        L += growth_table(gb[threads], CELLS_LIST,
                          "Same scenario; `--benchmark_min_time` kept short.")
        L.append("")
    if ctx.get("library_build_type") == "debug":
        L.append("(Google Benchmark prints \"Library was built as DEBUG\": that is the "
                 "distribution's libbenchmark package; uavrelay and coverage_bench "
                 "are built in Release.)")
        L.append("")
    return L
