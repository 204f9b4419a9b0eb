"""uavrelay.coverage_map against the NumPy references of bench/references/numpy_coverage.py.

Four parts, all in one run (part of `make bench`, not a timed test):

1. Agreement: uavrelay.coverage_map must equal both NumPy references of the
   same model (diffraction "none" and "single") to 1e-3 dB (float32 output)
   on synthetic terrain, for several UAV positions: the vectorised one
   (coverage_map_numpy_vectorised, the baseline) at 16, 32, 64 and 128 cells
   per side, the per-cell loop (coverage_map_numpy) at 16, 32 and 64. Any
   larger difference aborts the run (exit status 1).
2. Speed (diffraction "single"): the vectorised NumPy baseline, the per-cell
   loop and uavrelay with num_threads=1 and with the default (num_threads=0:
   OpenMP's default, one thread per core) at 32, 64 and 128 cells, and at
   256 without the loop (the vectorised map also only if it takes < 5 s).
   The baseline and uavrelay are timed in interleaved rounds; the loop
   (seconds per map) after them. ratio_* divide the vectorised time by
   uavrelay's, ratio_*_loop the loop's.
3. Growth: uavrelay time against cells per side 16..256 for every diffraction
   method, with the exponent p of time ~ cells^p fitted (log-log least
   squares) over 64..256.
4. SIMD: the vectorised kernels (uavrelay.simd_kernel()) against the
   library's own scalar path (uavrelay.set_simd(False)), every diffraction
   method: first agreement (at most one float32 step per cell, else exit 1),
   then the speed of both on one thread.

Writes bench/results/coverage_vs_numpy.json (machine, date, commit, kernel,
all timings) and prints the tables.

    .venv/bin/python bench/parts/coverage_vs_numpy.py [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import uavrelay

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
sys.path.insert(0, str(BENCH))
import common  # noqa: E402
from common import fit_exponent, loadavg  # noqa: E402
from references.numpy_coverage import coverage_map_numpy  # noqa: E402
from references.numpy_coverage_vectorised import coverage_map_numpy_vectorised  # noqa: E402

# The scenario of bench/cpp/coverage_bench.cpp: 28 km square, seed 1, 300 m relief,
# 30 % forest, one UAV 120 m above the ground at (9 km, 15 km).
SIZE_M = 28000.0
SEED = 1
RELIEF_M = 300.0
FOREST_FRACTION = 0.3
UAV = (9000.0, 15000.0, 120.0)
TOLERANCE_DB = 1e-3
# Sizes of the agreement check per reference.
CHECK_CELLS = {"vectorised": (16, 32, 64, 128), "loop": (16, 32, 64)}
REFERENCES = {"vectorised": "bench/references/numpy_coverage_vectorised.py",
              "loop": "bench/references/numpy_coverage.py coverage_map_numpy (per-cell loop)"}
CHECK_UAVS = (UAV, (14000.0, 14000.0, 300.0), (500.0, 27500.0, 10.0),
              (28000.0, 0.0, 50.0))
SPEED_CELLS = (32, 64, 128, 256)
LOOP_REPEATS = {32: 5, 64: 3, 128: 3}      # the loop is not timed at other sizes
VECTORISED_MAX_S = 5.0                     # the baseline is timed where a map takes less
SPEED_ROUNDS = 5                           # interleaved rounds of baseline and uavrelay
ROUND_MIN_S = 0.06                         # each side's share of a round, seconds
GROWTH_CELLS = (16, 32, 64, 128, 256)
FIT_CELLS = (64, 128, 256)
METHODS = ("none", "single", "bullington", "deygout")


def default_threads():
    """Threads of num_threads=0 (OpenMP's default: OMP_NUM_THREADS, else one per core)."""
    env = os.environ.get("OMP_NUM_THREADS", "").split(",")[0].strip()
    if env.isdigit() and int(env) > 0:
        return int(env)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


DEFAULT_LABEL = f"default ({default_threads()} threads)"


def terrain_for(cells, seed=SEED):
    return uavrelay.Terrain.synthetic(SIZE_M, cells, seed, RELIEF_M, FOREST_FRACTION)


def numpy_map(terrain, uav, diffraction, reference="vectorised"):
    fn = coverage_map_numpy_vectorised if reference == "vectorised" else coverage_map_numpy
    return fn(terrain.elevation, terrain.forest, terrain.cell_size_m, uav,
              diffraction=diffraction)


def time_calls(fn, min_repeats, min_total_s=0.0, max_repeats=200, warmup=1):
    """Seconds per call of fn(): list of samples (after `warmup` untimed calls)."""
    for _ in range(warmup):
        fn()
    samples = []
    total = 0.0
    while len(samples) < min_repeats or (total < min_total_s and len(samples) < max_repeats):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        samples.append(dt)
        total += dt
    return samples


def stats(samples):
    return {"best_s": min(samples), "median_s": statistics.median(samples),
            "repeats": len(samples)}


def check_agreement():
    """Max |C++ - NumPy| in dB per (reference, cells, method); exits 1 above
    TOLERANCE_DB."""
    rows = []
    worst = {ref: 0.0 for ref in CHECK_CELLS}
    failures = []
    all_cells = sorted({c for sizes in CHECK_CELLS.values() for c in sizes})
    for cells in all_cells:
        terrain = terrain_for(cells)
        refs = [ref for ref, sizes in CHECK_CELLS.items() if cells in sizes]
        for method in ("none", "single"):
            radio = uavrelay.RadioModel(diffraction=method)
            max_diff = {ref: 0.0 for ref in refs}
            shadowed = 0
            for uav in CHECK_UAVS:
                ours = uavrelay.coverage_map(terrain, radio, uav)
                if ours.dtype != np.float32 or ours.shape != (cells, cells):
                    failures.append(f"{cells} cells, {method}: dtype {ours.dtype} shape "
                                    f"{ours.shape}, expected float32 ({cells}, {cells})")
                    continue
                if not np.all(np.isfinite(ours)):
                    failures.append(f"{cells} cells, {method}, UAV {uav}: non-finite values")
                    continue
                for ref in refs:
                    theirs = numpy_map(terrain, uav, method, ref)
                    diff = np.abs(ours.astype(np.float64) - theirs.astype(np.float64))
                    d = float(diff.max())
                    if not d <= TOLERANCE_DB:
                        i, j = np.unravel_index(int(np.nanargmax(diff)), diff.shape)
                        failures.append(
                            f"{cells} cells, {method}, UAV {uav}, {ref} reference: max |diff| "
                            f"{d:.6g} dB at cell (row {i}, col {j}): uavrelay "
                            f"{ours[i, j]:.6f}, numpy {theirs[i, j]:.6f} dBm")
                    max_diff[ref] = max(max_diff[ref], d)
                if method == "single":
                    free = uavrelay.coverage_map(terrain, uavrelay.RadioModel(
                        diffraction="none"), uav)
                    shadowed += int(np.count_nonzero(ours < free - 1e-3))
            for ref in refs:
                worst[ref] = max(worst[ref], max_diff[ref])
                rows.append({"reference": ref, "cells": cells, "method": method,
                             "uavs": len(CHECK_UAVS), "max_abs_diff_db": max_diff[ref],
                             "cells_with_diffraction_loss":
                                 shadowed if method == "single" else None})
    print(f"Agreement with the NumPy references (tolerance {TOLERANCE_DB:g} dB, "
          f"{len(CHECK_UAVS)} UAV positions each):")
    for r in rows:
        extra = ""
        if r["cells_with_diffraction_loss"] is not None:
            extra = (f"  (diffraction loss > 0 in {r['cells_with_diffraction_loss']} of "
                     f"{r['uavs'] * r['cells'] ** 2} cells over the {r['uavs']} maps)")
        print(f"  {r['reference']:10s} {r['cells']:4d} cells  {r['method']:7s} max |diff| = "
              f"{r['max_abs_diff_db']:.3g} dB{extra}")
    if failures:
        print("\nAGREEMENT CHECK FAILED: uavrelay.coverage_map differs from a NumPy "
              "reference by more than %g dB:" % TOLERANCE_DB, file=sys.stderr)
        for f in failures:
            print("  " + f, file=sys.stderr)
        sys.exit(1)
    overall = max(worst.values())
    print(f"  passed: max |diff| = {overall:.3g} dB <= {TOLERANCE_DB:g} dB\n")
    return {"tolerance_db": TOLERANCE_DB, "passed": True, "max_abs_diff_db": overall,
            "max_abs_diff_db_by_reference": worst,
            "cells_by_reference": {ref: list(c) for ref, c in CHECK_CELLS.items()},
            "references": REFERENCES,
            "uav_positions": [list(u) for u in CHECK_UAVS], "rows": rows}


def time_interleaved(fns, rounds=SPEED_ROUNDS, round_min_s=ROUND_MIN_S):
    """{name: samples (s per call)}: `rounds` rounds, each running every fn for
    at least round_min_s (and once at least), after one untimed call of each.
    Interleaving keeps a drift of the machine's speed out of the ratios.
    Also {name: process CPU time / wall time} (1.0: one thread busy)."""
    for fn in fns.values():
        fn()
    samples = {name: [] for name in fns}
    cpu = {name: 0.0 for name in fns}
    wall = {name: 0.0 for name in fns}
    for _ in range(rounds):
        for name, fn in fns.items():
            t_end = time.perf_counter() + round_min_s
            c0 = time.process_time()
            w0 = time.perf_counter()
            while True:
                t0 = time.perf_counter()
                fn()
                t1 = time.perf_counter()
                samples[name].append(t1 - t0)
                if t1 >= t_end:
                    break
            cpu[name] += time.process_time() - c0
            wall[name] += time.perf_counter() - w0
    return samples, {name: cpu[name] / wall[name] for name in fns}


def speed():
    """The vectorised NumPy baseline, the per-cell loop and uavrelay (1 thread,
    default threads), diffraction 'single'."""
    radio = uavrelay.RadioModel(diffraction="single")
    rows = []
    for cells in SPEED_CELLS:
        terrain = terrain_for(cells)
        t0 = time.perf_counter()
        numpy_map(terrain, UAV, "single")
        first_s = time.perf_counter() - t0
        fns = {}
        if first_s < VECTORISED_MAX_S:
            fns["numpy"] = lambda: numpy_map(terrain, UAV, "single")
        for label, threads in (("threads_1", 1), ("threads_default", 0)):
            fns[label] = (lambda threads=threads: uavrelay.coverage_map(
                terrain, radio, UAV, num_threads=threads))
        samples, cpu_per_wall = time_interleaved(fns)
        row = {"cells": cells,
               "numpy": stats(samples["numpy"]) if "numpy" in samples else None,
               "numpy_loop": None}
        if row["numpy"] is not None:
            row["numpy"]["cpu_per_wall"] = cpu_per_wall["numpy"]
        else:
            row["numpy_skipped"] = f"first map took {first_s:.1f} s >= {VECTORISED_MAX_S:g} s"
        if cells in LOOP_REPEATS:
            row["numpy_loop"] = stats(time_calls(
                lambda: numpy_map(terrain, UAV, "single", "loop"), LOOP_REPEATS[cells],
                warmup=0))
        for label in ("threads_1", "threads_default"):
            st = stats(samples[label])
            st["cpu_per_wall"] = cpu_per_wall[label]
            for suffix, ref in (("", row["numpy"]), ("_loop", row["numpy_loop"])):
                st["ratio_median" + suffix] = (ref["median_s"] / st["median_s"]
                                               if ref else None)
                st["ratio_best" + suffix] = ref["best_s"] / st["best_s"] if ref else None
            row[label] = st
        rows.append(row)

    def ms(st):
        return f"{st['best_s'] * 1e3:9.3f}" if st else f"{'-':>9s}"

    def ratio(st, suffix):
        if st["ratio_best" + suffix] is None:
            return f"{'-':>14s}"
        return f"{st['ratio_best' + suffix]:6.0f}x ({st['ratio_median' + suffix]:4.0f}x)"

    print("Speed, diffraction 'single': NumPy time / uavrelay.coverage_map time (best of the\n"
          "repeats, ratio of medians in brackets), against the vectorised NumPy baseline\n"
          "and against the per-cell loop; times in ms:")
    print(f"  {'cells':>5}  {'vectorised':>10}  {'loop':>9}  {'1 thread':>9}  "
          f"{'vs vectorised':>14}  {'vs loop':>14}  {DEFAULT_LABEL:>20}  "
          f"{'vs vectorised':>14}  {'vs loop':>14}")
    for r in rows:
        a, b = r["threads_1"], r["threads_default"]
        print(f"  {r['cells']:5d}  {ms(r['numpy']):>10}  {ms(r['numpy_loop'])}  {ms(a)}  "
              f"{ratio(a, '')}  {ratio(a, '_loop')}  {ms(b):>20}  {ratio(b, '')}  "
              f"{ratio(b, '_loop')}")
    print()
    return rows


SIMD_CELLS = (16, 64, 128)


def check_simd():
    """Vectorised against scalar maps: agreement (one float32 step), then speed."""
    kernel = uavrelay.simd_kernel()
    out = {"kernel": kernel, "available": uavrelay.simd_available(), "agreement": [],
           "speed": []}
    if kernel == "scalar":
        print("SIMD: no vectorised kernel on this machine (uavrelay.simd_kernel() == "
              "'scalar'); skipped\n")
        return out
    failures = []
    try:
        for cells in SIMD_CELLS:
            terrain = terrain_for(cells)
            for method in METHODS:
                radio = uavrelay.RadioModel(diffraction=method)
                worst, worst_steps, differing = 0.0, 0.0, 0
                for uav in CHECK_UAVS:
                    uavrelay.set_simd(False)
                    ref = uavrelay.coverage_map(terrain, radio, uav, num_threads=1)
                    uavrelay.set_simd(True)
                    fast = uavrelay.coverage_map(terrain, radio, uav, num_threads=1)
                    diff = np.abs(fast.astype(np.float64) - ref.astype(np.float64))
                    steps = diff / np.spacing(np.abs(ref)).astype(np.float64)
                    worst = max(worst, float(diff.max()))
                    worst_steps = max(worst_steps, float(steps.max()))
                    differing += int(np.count_nonzero(diff))
                    if steps.max() > 1.0001:
                        failures.append(f"{cells} cells, {method}, UAV {uav}: "
                                        f"{steps.max():.2f} float32 steps ({diff.max():.3g} dB)")
                out["agreement"].append({"cells": cells, "method": method,
                                         "max_abs_diff_db": worst,
                                         "max_float32_steps": worst_steps,
                                         "cells_differing": differing,
                                         "cells_compared": len(CHECK_UAVS) * cells * cells})
        if failures:
            print("SIMD AGREEMENT CHECK FAILED (vectorised vs scalar maps):", file=sys.stderr)
            for f in failures:
                print("  " + f, file=sys.stderr)
            sys.exit(1)
        print(f"SIMD ({kernel}) against the scalar path, {len(CHECK_UAVS)} UAV positions: "
              "at most one float32 step per cell:")
        for r in out["agreement"]:
            print(f"  {r['cells']:4d} cells  {r['method']:10s} max |diff| "
                  f"{r['max_abs_diff_db']:.3g} dB, {r['cells_differing']} of "
                  f"{r['cells_compared']} cells differ")
        for cells in (64, 128, 256):
            terrain = terrain_for(cells)
            for method in METHODS:
                radio = uavrelay.RadioModel(diffraction=method)
                row = {"cells": cells, "method": method}
                for label, enabled in (("scalar", False), ("simd", True)):
                    uavrelay.set_simd(enabled)
                    row[label] = stats(time_calls(
                        lambda: uavrelay.coverage_map(terrain, radio, UAV, num_threads=1),
                        min_repeats=5, min_total_s=0.2))
                row["ratio_best"] = row["scalar"]["best_s"] / row["simd"]["best_s"]
                out["speed"].append(row)
    finally:
        uavrelay.set_simd(True)
    print(f"\nSpeed, one thread, scalar path / {kernel} (best of repeats):")
    for r in out["speed"]:
        print(f"  {r['cells']:4d} cells  {r['method']:10s} scalar "
              f"{r['scalar']['best_s'] * 1e3:8.3f} ms  {kernel} {r['simd']['best_s'] * 1e3:8.3f} ms"
              f"  {r['ratio_best']:5.2f}x")
    print()
    return out


def growth():
    out = {}
    for label, threads in (("threads_1", 1), ("threads_default", 0)):
        per_method = {}
        for method in METHODS:
            radio = uavrelay.RadioModel(diffraction=method)
            times, medians = {}, {}
            for cells in GROWTH_CELLS:
                terrain = terrain_for(cells)
                s = time_calls(lambda: uavrelay.coverage_map(terrain, radio, UAV,
                                                             num_threads=threads),
                               min_repeats=5, min_total_s=0.2)
                times[cells] = min(s)
                medians[cells] = statistics.median(s)
            per_method[method] = {
                "best_s": {str(c): t for c, t in times.items()},
                "median_s": {str(c): t for c, t in medians.items()},
                "exponent_64_256": fit_exponent(FIT_CELLS, [times[c] for c in FIT_CELLS]),
            }
        out[label] = per_method
    for label, title in (("threads_1", "1 thread"), ("threads_default", DEFAULT_LABEL)):
        print(f"Growth, uavrelay.coverage_map, {title} (best of repeats, ms; exponent p of "
              f"time ~ cells^p over {FIT_CELLS[0]}..{FIT_CELLS[-1]}):")
        print("  " + f"{'method':10s}" + "".join(f"{c:>10d}" for c in GROWTH_CELLS) + "         p")
        for method in METHODS:
            m = out[label][method]
            print("  " + f"{method:10s}" +
                  "".join(f"{m['best_s'][str(c)] * 1e3:10.3f}" for c in GROWTH_CELLS) +
                  f"{m['exponent_64_256']:10.2f}")
        print()
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=BENCH / "results" / "coverage_vs_numpy.json")
    args = parser.parse_args(argv)
    t_start = time.perf_counter()
    machine = common.machine(numpy=np.__version__,
                             uavrelay_module=str(Path(uavrelay.__file__).parent),
                             omp_num_threads=os.environ.get("OMP_NUM_THREADS"),
                             default_threads=default_threads())
    info = {"machine": machine, "date": machine["date"], "commit": machine["commit"],
            "command": "python bench/parts/coverage_vs_numpy.py",
            "simd_kernel": uavrelay.simd_kernel(),
            "scenario": {"size_m": SIZE_M, "seed": SEED, "relief_m": RELIEF_M,
                         "forest_fraction": FOREST_FRACTION, "uav_xyz": list(UAV),
                         "tx_power_dbm": 36.98, "rx_height_m": 1.5, "carrier_hz": 2e9}}
    m = info["machine"]
    print(f"machine: {m['nproc']} cores, {m['cpu_model']}; commit {info['commit']}; "
          f"{info['date']}; uavrelay from {m['uavrelay_module']}\n")
    info["loadavg_start"] = loadavg()
    info["agreement"] = check_agreement()
    info["speed_baseline"] = "vectorised"
    info["speed_baseline_function"] = REFERENCES["vectorised"]
    info["speed_single"] = speed()
    row128 = next((r for r in info["speed_single"] if r["cells"] == 128), None)
    info["uavrelay_128_default_ms"] = (row128["threads_default"]["best_s"] * 1e3
                                       if row128 else None)
    info["growth"] = growth()
    info["simd"] = check_simd()
    info["loadavg_end"] = loadavg()
    info["elapsed_s"] = time.perf_counter() - t_start
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(info, indent=2) + "\n")
    print(f"wrote {args.out} ({info['elapsed_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
