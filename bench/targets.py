"""The speed targets of docs/performance.md, judged from one `make bench` run (bench/run.py).

evaluate(parts) reads the parts' results (the dicts bench/run.py collects in
bench/results.json) and returns one row per target: what, against, target,
measured (a number and a unit), met (True / False / None when the part did
not run). render(rows, header) gives the markdown table of
docs/performance.md's `targets` block.
"""
from __future__ import annotations

import common  # bench/common.py


def _coverage(parts, cells):
    cov = parts.get("coverage")
    if not cov:
        return None
    for r in cov["speed_single"]:
        if r["cells"] == cells:
            return r
    return None


COVERAGE_AGAINST = ("vectorised NumPy of the same model "
                    "(bench/references/numpy_coverage_vectorised.py)")


def _x(ratio):
    return f"{ratio:.1f}x" if ratio < 100 else f"{ratio:.0f}x"


def _coverage_rows(parts):
    """The coverage-map targets, against the vectorised NumPy baseline at the
    default threads (part `coverage`, bench/parts/coverage_vs_numpy.py)."""
    cov = parts.get("coverage")
    # Results written before the vectorised baseline timed the per-cell loop.
    stale = bool(cov) and cov.get("speed_baseline") != "vectorised"
    threads = (cov or {}).get("machine", {}).get("default_threads")
    label = f"default = {threads} threads" if threads else "default threads"
    rows = []
    for cells, goal in ((128, 200.0), (64, 50.0)):
        what = f"coverage map, `single` diffraction, {cells} x {cells} cells"
        r = None if stale else _coverage(parts, cells)
        if r is None or not r.get("numpy"):
            rows.append(_row(what, COVERAGE_AGAINST, f">= {goal:g}x", note=(
                "the recorded coverage results predate the vectorised baseline"
                if stale else "")))
            continue
        default, one = r["threads_default"], r["threads_1"]
        note = f"1 thread: {_x(one['ratio_best'])}"
        if default.get("ratio_best_loop") is not None:
            note += (f"; against the per-cell loop (coverage_map_numpy): "
                     f"{_x(default['ratio_best_loop'])}, 1 thread "
                     f"{_x(one['ratio_best_loop'])}")
        rows.append(_row(what, COVERAGE_AGAINST, f">= {goal:g}x", default["ratio_best"],
                         f"x ({label})", default["ratio_best"] >= goal, note))
    what = "coverage map, `single` diffraction, 128 x 128 cells, within 1 ms on 2 cores"
    against = "absolute, default threads, best of the repeats"
    ms = None if stale else (cov or {}).get("uavrelay_128_default_ms")
    r = None if stale else _coverage(parts, 128)
    if ms is None or r is None:
        rows.append(_row(what, against, "<= 1 ms", note=(
            "the recorded coverage results predate this target" if stale else "")))
    else:
        note = (f"median {r['threads_default']['median_s'] * 1e3:.3f} ms; "
                f"1 thread {r['threads_1']['best_s'] * 1e3:.3f} ms")
        if threads and threads != 2:
            note += f"; measured with {threads} threads, not 2"
        rows.append(_row(what, against, "<= 1 ms", ms, f"ms ({label})", ms <= 1.0, note))
    return rows


def _row(what, against, target, measured=None, unit="", met=None, note=""):
    return {"what": what, "against": against, "target": target, "measured": measured,
            "unit": unit, "met": met, "note": note}


def _api_row(api):
    """The Python boundary at 64 x 64 (part `api`, bench/parts/api_overhead.py)."""
    what = "Python boundary, UavRelayEnv.step over the C++ step, 64 x 64 pca_stack Bullington"
    against = "the C++ Environment::Step (env_bench), one thread"
    target = "<= 10 % of the step"
    t = (api or {}).get("target")
    if not t:
        return _row(what, against, target)
    row = next((r for r in api["table"] if r["cells"] == t["cells"]), None)
    note = f"{t['wrapper_minus_cpp_us']:.1f} us of {t['cpp_us']:.0f} us (best of the rounds)"
    if row:
        o = row["overhead_best_us"]
        note += (f"; binding - C++ {o['binding_minus_cpp']:.1f} us, wrapper - binding "
                 f"{o['wrapper_minus_binding']:.1f} us; round-by-round median "
                 f"{100 * t['share_median']:.1f} %")
    return _row(what, against, target, 100.0 * t["share"], "%", t["share"] <= t["limit"], note)


def _paper_rows(paper):
    """The update at the paper's scale (part `paper`, bench/parts/paper_scale.py)."""
    what = "E-TD3 update at the paper's scale (64 x 64 maps), FLOP/s"
    against = "the measured sgemm of its largest layer (critic dense-1, 1 thread)"
    if not paper:
        return [_row(what, against, ">= 70 %")]
    r = paper["update"]["rows"]["etd3"]
    what = f"E-TD3 update at the paper's scale (64 x 64 maps, stack {r['map']}), FLOP/s"
    others = ", ".join(f"{a}: {100 * x['fraction_of_peak']:.0f} %"
                       for a, x in paper["update"]["rows"].items() if a != "etd3")
    note = (f"{r['s_per_update']:.2f} s per update, {r['gflops']:.1f} of "
            f"{r['sgemm_dense1']:.1f} GFLOP/s; {others}; "
            f"{100 * r['gflops'] / paper['update']['sgemm_512']:.0f} % of a 512^3 sgemm")
    return [_row(what, against, ">= 70 %", 100 * r["fraction_of_peak"], "%",
                 r["fraction_of_peak"] >= 0.7, note)]


def _python_step_row(api):
    """UavRelayEnv.step's rate at 64 x 64 (part `api`), with the kernel in use."""
    what = "UavRelayEnv.step, 64 x 64, pca_stack, Bullington (Python)"
    against = "absolute, one thread"
    t = (api or {}).get("target")
    row = next((r for r in (api or {}).get("table", []) if r["cells"] == 64), None)
    if not t or not row:
        return _row(what, against, ">= 2,000 steps/s")
    kernel = api.get("machine", {}).get("simd_kernel", "?")
    rate = 1e6 / row["us"]["wrapper"]["best"]
    return _row(what, against, ">= 2,000 steps/s", rate, f"steps/s (`{kernel}` kernel)",
                rate >= 2000.0, f"median of the rounds {1e6 / row['us']['wrapper']['median']:,.0f}"
                " steps/s")


def _import_row(data):
    """`import uavrelay` in a fresh interpreter (part `import`, bench/parts/import_time.py)."""
    what = "`import uavrelay`, fresh interpreter, LibTorch and GDAL not loaded"
    against = "absolute, median of the rounds"
    t = (data or {}).get("target")
    if not t:
        return _row(what, against, "<= 0.15 s")
    numpy = data["cases"]["numpy"]["median_s"]
    agents = data["cases"]["agents"]["median_s"]
    return _row(what, against, "<= 0.15 s", t["median_s"], "s", t["met"],
                f"`import numpy` alone {numpy:.3f} s; with the agents (LibTorch) {agents:.3f} s")


def _env_row(env) -> dict:
    what = "environment step, 64 x 64, compressed-stack observation, Bullington"
    if env and env.get("target_rate") is not None:
        rate = env["target_rate"]
        median = env.get("target_rate_median", rate)
        return _row(what, "absolute, one thread", ">= 2,000 steps/s", rate,
                    "steps/s (best of 5)", rate >= 2000.0,
                    f"median of the 5: {median:,.0f} steps/s; "
                    f"{env.get('target_rate_scalar', float('nan')):,.0f} steps/s with "
                    "UAVRELAY_SIMD=off")
    return _row(what, "absolute, one thread", ">= 2,000 steps/s")


def _etd3_tuned_row(what: str, one: dict, table: dict) -> dict:
    """E-TD3 against PyTorch with foreach Adam and raised malloc thresholds."""
    tuned_what = what + ", against tuned PyTorch"
    tuned_against = ("the same PyTorch update with Adam(foreach=True) and glibc's malloc "
                     "thresholds raised (`tuned+malloc`)")
    malloc = [v for v in one["variants"] if "+malloc" in v]
    if not malloc:
        return _row(tuned_what, tuned_against, ">= 1.5x")
    rm = min(r["libtorch"] / r[malloc[0]] for r in table.values())
    bounds = common.etd3_bounds(one)
    note = ""
    if bounds:
        allowed = max(b["allowed"].get(malloc[0], 0.0) for b in bounds.values())
        note = (f"bounded: an update at the GEMM + memory bound would be at most "
                f"{allowed:.2f}x `{malloc[0]}` at either size (docs/performance.md, "
                "\"What bounds the update\")")
    return _row(tuned_what, tuned_against, ">= 1.5x", rm,
                "x (worse map size, 1 thread)", rm >= 1.5, note)


def _etd3_rows(etd3) -> list[dict]:
    """The E-TD3 update against PyTorch (default and tuned) and its FLOP/s."""
    what = "E-TD3 update, batch 100, Table 1 network, 16 x 16 and 32 x 32"
    against = "the same update in PyTorch from Python (bench/references/etd3_update_torch.py)"
    one = None
    if etd3:
        one = next((r for r in etd3 if r["threads"] == 1 and not r.get("policy")), None)
    if not one:
        return [_row(what, against, ">= 1.5x"),
                _row("update FLOP/s", "measured sgemm peak", "report; aim >= 50%")]
    table = {k: v for k, v in one["table"].items() if k.startswith("stack")}
    default = [v for v in one["variants"] if "+malloc" not in v]
    ratio = min(r["libtorch"] / max(r[v] for v in default) for r in table.values())
    rows = [_row(what, against + ", as run by default", ">= 1.5x", ratio,
                 "x (worse map size, 1 thread)", ratio >= 1.5),
            _etd3_tuned_row(what, one, table)]
    peak = max(one["sgemm_gflops"].values())
    frac = min(r["libtorch_gflops"] / peak for r in table.values())
    rows.append(_row("update FLOP/s", "measured sgemm peak on this machine (1 thread)",
                     "report; aim >= 50%", 100.0 * frac, "% (worse map size)",
                     frac >= 0.5))
    return rows


def _train_row(train) -> dict:
    what = "whole training loop (env step + replay + update), quick preset"
    against = "a Python loop driving uavrelay.UavRelayEnv with the PyTorch agent"
    if train and train.get("ratio"):
        r = train["ratio"]
        return _row(what, against, ">= 1.5x steps/s", r["python"], "x", r["python"] >= 1.5,
                    f"{r['python_malloc']:.2f}x against the same Python loop with "
                    "glibc's malloc thresholds raised")
    return _row(what, against, ">= 1.5x steps/s")


def _pca_row(pca) -> dict:
    what = "IncrementalPCA partial_fit, 100 maps of 64 x 64"
    if pca:
        ratio = pca["modes"]["maps"]["ratio_best"]
        return _row(what, "scikit-learn", ">= 3x", ratio, "x", ratio >= 3.0,
                    f"rows mode (6400 x 64): {pca['modes']['rows']['ratio_best']:.1f}x")
    return _row(what, "scikit-learn", ">= 3x")


def _replay_row(scaling) -> dict:
    what = "replay memory per transition, E-TD3"
    against = "naive (s, a, r, s', done) with full stacks"
    replay = (scaling or {}).get("replay_ratio")
    if replay is not None:
        return _row(what, against, "<= 30%", 100.0 * replay, "%", replay <= 0.30,
                    (scaling or {}).get("replay_note", ""))
    return _row(what, against, "<= 30%")


def evaluate(parts: dict) -> list[dict]:
    rows = []
    rows += _coverage_rows(parts)
    rows.append(_env_row(parts.get("env")))
    rows.append(_python_step_row(parts.get("api")))
    rows.append(_api_row(parts.get("api")))
    rows.append(_import_row(parts.get("import")))
    rows += _etd3_rows(parts.get("etd3"))
    rows += _paper_rows(parts.get("paper"))
    rows.append(_train_row(parts.get("train")))
    rows.append(_pca_row(parts.get("pca")))
    rows.append(_replay_row(parts.get("scaling")))
    return rows


def render(rows: list[dict], header: str) -> str:
    L = [header, "", "| what | against | target | measured | verdict | note |",
         "|---|---|---|---:|---|---|"]
    for r in rows:
        if r["measured"] is None:
            measured, verdict = "-", "not run"
        else:
            v = r["measured"]
            measured = (f"{v:,.0f}" if abs(v) >= 100 else f"{v:.2f}") + " " + r["unit"]
            verdict = "**met**" if r["met"] else "**not met**"
        L.append(f"| {r['what']} | {r['against']} | {r['target']} | {measured} | {verdict} | "
                 f"{r['note']} |")
    return "\n".join(L) + "\n"
