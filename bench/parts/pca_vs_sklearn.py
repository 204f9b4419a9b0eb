"""IncrementalPCA.partial_fit against scikit-learn, and map compression speed.

    python bench/parts/pca_vs_sklearn.py --out bench/results/pca_vs_sklearn.json

Data: 200 coverage maps (64 x 64, dBm) from random UAV positions over
synthetic terrain. After a first partial_fit on 100 maps, each timed call is
a further partial_fit of a batch of 100 maps on the fitted basis (the steady
state of Algorithm 1; batches alternate), the same sequence for both
libraries in the same process:
  rows mode: a batch of 6400 samples x 64 features;
  maps mode: a batch of 100 samples x 4096 features.
Both keep n_components=None (scikit-learn) / no selection (uavrelay), so the
work is the same. The results are first checked to agree (explained
variances to 1e-6 relative, components to 1e-6 up to sign). Then the time to
compress one 64 x 64 map and push it onto the E-TD3 history
(MapCompressor.push, rows mode, 99.5% variance basis) is measured by timing
many pushes in a loop from Python (the Python call overhead is included, so
the C++ cost is lower).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import uavrelay

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # bench/
import common  # noqa: E402  (bench/common.py)

TITLE = "## Incremental PCA and map compression"
NEEDS_CPP = False


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `pca`: this file in a fresh process (scikit-learn stays
    out of the runner), then its block."""
    out = common.RESULTS / "pca_vs_sklearn.json"
    common.run_script(Path(__file__), "--out", str(out))
    data = json.loads(out.read_text())
    return data, ctx.measured("`bench/results/pca_vs_sklearn.json`") + render(data)


def coverage_maps(n=200, cells=64, seed=0):
    rng = np.random.default_rng(seed)
    terrain = uavrelay.Terrain.synthetic(size_m=28000, cells=cells, seed=seed)
    radio = uavrelay.RadioModel()
    return np.stack([uavrelay.coverage_map(
        terrain, radio, (rng.uniform(0, 28000), rng.uniform(0, 28000), rng.uniform(10, 300)))
        for _ in range(n)])


def time_partial_fits(make, first, second, repeats):
    """Fits `first`, then times `repeats` further partial fits alternating
    second, first, second, ... on the same model (Algorithm 1's steady state:
    a fitted basis updated by a batch of 100 maps)."""
    model = make()
    model.partial_fit(first)
    times = []
    for r in range(repeats):
        batch = second if r % 2 == 0 else first
        t0 = time.perf_counter()
        model.partial_fit(batch)
        times.append(time.perf_counter() - t0)
    return model, times


def check_agreement(ours, theirs):
    k = ours.n_components_
    ev = np.max(np.abs(ours.explained_variance_ - theirs.explained_variance_[:k])
                / np.abs(theirs.explained_variance_[:k]))
    # Only directions with a meaningful variance are defined up to sign.
    keep = theirs.explained_variance_ratio_[:k] > 1e-9
    a, b = ours.components_[keep], theirs.components_[:k][keep]
    signs = np.sign(np.sum(a * b, axis=1))
    comp = float(np.max(np.abs(a * signs[:, None] - b)))
    return float(ev), comp


def time_push(maps, repeats=5, pushes=2000):
    comp = uavrelay.MapCompressor(maps.shape[1], mode="rows", variance=0.995)
    comp.fit_batch(maps[:100])
    comp.freeze()
    comp.reset_history()
    per_call = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(pushes):
            comp.push(maps[i % len(maps)])
        per_call.append((time.perf_counter() - t0) / pushes)
    return comp, per_call


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    from sklearn import __version__ as sk_version
    from sklearn.decomposition import IncrementalPCA as SkIncrementalPCA

    maps = coverage_maps().astype(np.float64)
    g = maps.shape[1]
    data = {
        "rows": (maps[:100].reshape(-1, g), maps[100:].reshape(-1, g)),
        "maps": (maps[:100].reshape(100, -1), maps[100:].reshape(100, -1)),
    }
    result = {"sklearn": sk_version, "cells": g, "modes": {}}
    for mode, (first, second) in data.items():
        ours, t_ours = time_partial_fits(uavrelay.IncrementalPCA, first, second, args.repeats)
        theirs, t_sk = time_partial_fits(SkIncrementalPCA, first, second, args.repeats)
        ev, comp = check_agreement(ours, theirs)
        passed = ev < 1e-6 and comp < 1e-6
        if not passed:
            print(f"{mode}: AGREEMENT FAILED (explained variance rel {ev:.3g}, "
                  f"components {comp:.3g})", file=sys.stderr)
            return 1
        row = {
            "batch_shape": list(second.shape),
            "components": int(ours.n_components_),
            "uavrelay_best_s": min(t_ours), "uavrelay_median_s": statistics.median(t_ours),
            "sklearn_best_s": min(t_sk), "sklearn_median_s": statistics.median(t_sk),
            "agreement": {"explained_variance_rel": ev, "components_abs": comp},
        }
        row["ratio_best"] = row["sklearn_best_s"] / row["uavrelay_best_s"]
        row["ratio_median"] = row["sklearn_median_s"] / row["uavrelay_median_s"]
        result["modes"][mode] = row
        print(f"partial_fit, {mode} mode, batch {second.shape[0]} x {second.shape[1]}: "
              f"uavrelay {row['uavrelay_best_s'] * 1e3:.2f} ms, scikit-learn "
              f"{row['sklearn_best_s'] * 1e3:.2f} ms -> {row['ratio_best']:.1f}x "
              f"(medians {row['ratio_median']:.1f}x); agreement ev {ev:.1e}, comp {comp:.1e}")
    if hasattr(uavrelay, "MapCompressor"):
        comp, per_call = time_push(maps.astype(np.float32))
        result["push"] = {"best_us": min(per_call) * 1e6,
                          "median_us": statistics.median(per_call) * 1e6,
                          "image_shape": list(comp.image_shape),
                          "stack_shape": list(comp.stack_shape)}
        print(f"MapCompressor.push (compress one 64 x 64 map + history, from Python): "
              f"{result['push']['best_us']:.1f} us best, {result['push']['median_us']:.1f} us "
              f"median; image {comp.image_shape}, stack {comp.stack_shape}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    return 0


def render(result: dict) -> str:
    """The markdown block of docs/performance.md's PCA section."""
    lines = [f"scikit-learn {result['sklearn']}, {result['cells']} x {result['cells']} maps; "
             "time of one `partial_fit` of a batch of 100 maps on a fitted basis "
             "(best of the repeats):", "",
             "| mode | batch (samples x features) | components | uavrelay (ms) | "
             "scikit-learn (ms) | speed-up (best) | speed-up (median) |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for mode, r in result["modes"].items():
        lines.append(f"| {mode} | {r['batch_shape'][0]} x {r['batch_shape'][1]} | "
                     f"{r['components']} | {r['uavrelay_best_s'] * 1e3:.2f} | "
                     f"{r['sklearn_best_s'] * 1e3:.2f} | **{r['ratio_best']:.1f}x** | "
                     f"{r['ratio_median']:.1f}x |")
    lines.append("")
    lines.append("Agreement checked first: " + "; ".join(
        f"{m}: explained variances {r['agreement']['explained_variance_rel']:.1e} relative, "
        f"components {r['agreement']['components_abs']:.1e}" for m, r in result["modes"].items())
        + ".")
    if "push" in result:
        p = result["push"]
        lines += ["", f"`MapCompressor.push` (compress one 64 x 64 map and update the "
                  f"4-deep history, rows mode, 99.5% variance, image {tuple(p['image_shape'])}, "
                  f"stack {tuple(p['stack_shape'])}): **{p['best_us']:.1f} us** per call "
                  f"(median {p['median_us']:.1f} us), timed from Python so the call overhead "
                  "is included."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
