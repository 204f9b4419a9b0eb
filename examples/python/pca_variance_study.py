"""How much of a coverage map PCA keeps: our analogue of Fig. 3 and Fig. 5.

    .venv/bin/python examples/python/pca_variance_study.py [--cells 64] [--maps 300]

For synthetic terrains (three seeds) and a real DEM (matplotlib's Jacksboro
sample, warped to UTM), draws coverage maps from random UAV positions
(x, y uniform over the 28 km area, 10-300 m above ground), then reports
  - the share of features needed for 96%, 98% and 99.5% of the variance
    (Fig. 3 b-d: 7%, 11%, 22% in the paper), in rows and maps mode;
  - the reconstruction MAE (dB) on held-out maps for a compressor fitted on
    the other maps, at 99.5% variance and (rows mode) at 22% of the features
    (Fig. 5: about 3 dB). In maps mode the feature shares are of G^2 and the
    basis can hold at most as many components as maps fitted.
Prints a markdown table (docs/model.md quotes it).
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import uavrelay
from uavrelay import sample_data

TARGETS = (0.96, 0.98, 0.995)


def maps_for(terrain, n, seed):
    rng = np.random.default_rng(seed)
    radio = uavrelay.RadioModel()
    s = terrain.size_m
    return np.stack([uavrelay.coverage_map(
        terrain, radio, (rng.uniform(0, s), rng.uniform(0, s), rng.uniform(10, 300)))
        for _ in range(n)])


def fraction_for(curve, target):
    cum = curve["cumulative_variance"]
    idx = int(np.searchsorted(cum, target - 1e-12))
    return float(curve["fraction"][min(idx, len(cum) - 1)])


def study(name, terrain, n_maps, seed):
    maps = maps_for(terrain, n_maps, seed)
    train, test = maps[: 2 * n_maps // 3], maps[2 * n_maps // 3:]
    rows = []
    for mode in ("rows", "maps"):
        curve = uavrelay.pca_variance_curve(train, mode=mode)
        fractions = [fraction_for(curve, t) for t in TARGETS]
        mae = {}
        options = [("99.5%", dict(variance=0.995))]
        if mode == "rows":  # in maps mode 22% of G^2 components exceed the maps fitted
            options.append(("22%", dict(fraction=0.22)))
        for label, kwargs in options:
            comp = uavrelay.MapCompressor(terrain.cells, mode=mode,
                                          fit_batch_maps=len(train), **kwargs)
            comp.fit_batch(train)
            mae[label] = (float(np.mean(uavrelay.reconstruction_mae_db(comp, test))),
                          comp.image_shape)
        rows.append((name, mode, fractions, mae))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=64)
    parser.add_argument("--maps", type=int, default=300)
    args = parser.parse_args(argv)
    results = []
    for seed in (0, 1, 2):
        t = uavrelay.Terrain.synthetic(size_m=28000, cells=args.cells, seed=seed)
        results += study(f"synthetic seed {seed}", t, args.maps, seed)
    with tempfile.TemporaryDirectory() as tmp:
        dem = sample_data.write_jacksboro_geotiff(Path(tmp) / "jacksboro.tif")
        t = uavrelay.Terrain.from_file(str(dem), size_m=28000, cells=args.cells)
        results += study("Jacksboro DEM (real)", t, args.maps, 7)
    print(f"{args.cells} x {args.cells} maps, {args.maps} per terrain "
          f"({2 * args.maps // 3} fit, {args.maps - 2 * args.maps // 3} held out)\n")
    print("| terrain | mode | features for 96% | 98% | 99.5% | MAE at 99.5% (dB) [image] "
          "| MAE at 22% of features (dB) [image] |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for name, mode, fr, mae in results:
        a = mae["99.5%"]
        b = f"{mae['22%'][0]:.2f} {tuple(mae['22%'][1])}" if "22%" in mae else "n/a"
        print(f"| {name} | {mode} | {fr[0]:.1%} | {fr[1]:.1%} | {fr[2]:.1%} | "
              f"{a[0]:.2f} {tuple(a[1])} | {b} |")
    print("\nPaper (Fig. 3, 5): 96% at 7%, 98% at 11%, 99.5% at 22% of features; MAE ~3 dB.")


if __name__ == "__main__":
    main()
