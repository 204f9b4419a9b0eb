"""What `import uavrelay` costs, in fresh interpreters.

    python bench/parts/import_time.py [--rounds 15] [--out bench/results/import_time.json]

Each round starts one new interpreter (this one's, so the installed package)
per case and times the import statement alone with time.perf_counter (the
interpreter's own start-up is not counted):

  numpy     `import numpy`, which uavrelay needs and which is the floor;
  uavrelay  `import uavrelay` (uavrelay._core: no LibTorch, no GDAL);
  agents    `import uavrelay` and then uavrelay._rl, the agents (LibTorch),
            as the first uavrelay.train or uavrelay.Agent.load imports it;
  gdal      `import uavrelay` and then an 8 x 8 GeoTIFF written
            (libuavrelay_gdal.so, GDAL).

The cases alternate within every round; the median and the best over the
rounds are reported, and each `uavrelay` process also reports whether
LibTorch or GDAL are mapped (they must not be). The target: `import uavrelay`
within 0.15 s (median of the rounds).

From a driver: `run(build_dir) -> dict`, `render(dict) -> str`
(bench/run.py, part `import`); the targets table reads `target`.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
sys.path.insert(0, str(BENCH))
import common  # noqa: E402  (bench/common.py)

ROUNDS = 15
LIMIT_S = 0.15
PROBE = ("maps = open('/proc/self/maps').read(); "
         "print(dt, 'libtorch_cpu' in maps, 'libgdal' in maps)")
CASES = {
    "numpy": "import numpy",
    "uavrelay": "import uavrelay",
    "agents": "import uavrelay; uavrelay._rl_loader.rl()",
    "gdal": ("import uavrelay, numpy, tempfile; terrain = uavrelay.Terrain.synthetic(cells=8); "
             "uavrelay.write_geotiff(tempfile.mkdtemp() + '/m.tif', numpy.zeros((8, 8)), terrain)"),
}


TITLE = "## Import time"
NEEDS_CPP = False


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `import`: run(), then its block."""
    data = run(ctx.build)
    return data, render(data)


def _time_once(statement: str) -> tuple[float, bool, bool]:
    code = (f"import time; t = time.perf_counter(); {statement}; "
            f"dt = time.perf_counter() - t; {PROBE}")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, timeout=120).stdout.split()
    return float(out[0]), out[1] == "True", out[2] == "True"


def run(build_dir=None, rounds: int = ROUNDS) -> dict:
    times = {name: [] for name in CASES}
    loaded = {}
    for r in range(rounds):
        names = list(CASES) if r % 2 == 0 else list(reversed(CASES))
        for name in names:
            dt, torch, gdal = _time_once(CASES[name])
            times[name].append(dt)
            loaded[name] = {"libtorch": torch, "gdal": gdal}
    stats = {name: {"median_s": statistics.median(v), "best_s": min(v), "all_s": v}
             for name, v in times.items()}
    median = stats["uavrelay"]["median_s"]
    return {"machine": common.machine(), "rounds": rounds, "cases": stats, "loaded": loaded,
            "target": {"median_s": median, "limit_s": LIMIT_S,
                       "met": median <= LIMIT_S and not loaded["uavrelay"]["libtorch"]
                       and not loaded["uavrelay"]["gdal"]}}


def render(data: dict) -> str:
    m = data["machine"]
    head = (f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
            f"`{m['commit']}`, Python {m['python']}; `python bench/parts/import_time.py` "
            f"(bench/run.py part `import`), {data['rounds']} rounds of fresh interpreters. "
            "Raw data: "
            "`bench/results/import_time.json` (not committed).\n\n")
    rows = ["| import | median (s) | best (s) | LibTorch mapped | GDAL mapped |",
            "|---|---:|---:|---|---|"]
    labels = {"numpy": "`import numpy` (the floor)", "uavrelay": "`import uavrelay`",
              "agents": "`import uavrelay`, then the agents (`uavrelay._rl`)",
              "gdal": "`import uavrelay`, then an 8 x 8 GeoTIFF written (GDAL)"}
    for name, s in data["cases"].items():
        lo = data["loaded"][name]
        rows.append(f"| {labels[name]} | {s['median_s']:.3f} | {s['best_s']:.3f} | "
                    f"{'yes' if lo['libtorch'] else 'no'} | {'yes' if lo['gdal'] else 'no'} |")
    t = data["target"]
    own = data["cases"]["uavrelay"]["median_s"] - data["cases"]["numpy"]["median_s"]
    tail = (f"\n`import uavrelay`: {t['median_s']:.3f} s (median; target <= {t['limit_s']} s: "
            f"{'met' if t['met'] else 'not met'}), of which about {own:.3f} s beyond numpy's.\n")
    return head + "\n".join(rows) + "\n" + tail


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=ROUNDS)
    parser.add_argument("--out", type=Path, default=BENCH / "results" / "import_time.json")
    args = parser.parse_args(argv)
    data = run(rounds=args.rounds)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(render(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
