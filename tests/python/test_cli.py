"""The uavrelay command line: `uavrelay coverage` and its errors."""
import subprocess
import sys

import numpy as np
import pytest

import uavrelay
from uavrelay import cli


def run(*args):
    return subprocess.run([sys.executable, "-m", "uavrelay", *args], capture_output=True,
                          text=True, timeout=120)


def test_help_on_every_command():
    for args in ([], ["coverage"]):
        r = run(*args, "--help")
        assert r.returncode == 0
        assert "usage" in r.stdout


def test_coverage_npy_matches_library(tmp_path):
    out = tmp_path / "map.npy"
    r = run("coverage", "--terrain", "synthetic", "--cells", "24", "--size-m", "6000",
            "--seed", "4", "--uav", "3000,3000,90", "--diffraction", "single", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert str(out) in r.stdout and "coverage: mean" in r.stdout
    m = np.load(out)
    t = uavrelay.Terrain.synthetic(size_m=6000, cells=24, seed=4)
    np.testing.assert_array_equal(
        m, uavrelay.coverage_map(t, uavrelay.RadioModel(diffraction="single"), (3000, 3000, 90)))


def test_coverage_png_and_geotiff(tmp_path):
    png, tif = tmp_path / "map.png", tmp_path / "map.tif"
    assert cli.main(["coverage", "--cells", "16", "--size-m", "4000", "--uav", "2000,2000,50",
                     "--uav", "500,500,80", "--bs", "100,3900", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert cli.main(["coverage", "--cells", "16", "--size-m", "4000", "--uav", "2000,2000,50",
                     "--out", str(tif)]) == 0
    gdal = pytest.importorskip("osgeo.gdal")
    ds = gdal.Open(str(tif))
    assert (ds.RasterXSize, ds.RasterYSize) == (16, 16)
    assert ds.GetGeoTransform()[1] == pytest.approx(250.0)
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


@pytest.mark.parametrize("args, message", [
    (["--cells", "1"], "cells: must be >= 2, got 1"),
    (["--uav", "1,2"], "--uav: expected 3"),
    (["--uav", "a,b,c"], "--uav: expected numbers"),
    (["--uav", "1e9,10,10"], "outside the area"),
    (["--uav", "10,10,-3"], "below ground"),
    (["--diffraction", "egli"], "invalid choice"),
    (["--carrier-hz", "0"], "carrier_hz"),
    (["--size-m", "-5"], "size_m"),
    (["--terrain", "/nonexistent/dem.tif"], "/nonexistent/dem.tif"),
])
def test_bad_arguments_give_one_line(tmp_path, args, message):
    r = run("coverage", *args, "--out", str(tmp_path / "m.npy"))
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert message in lines[0]
    assert "Traceback" not in r.stderr


def test_bad_output_suffix_and_directory(tmp_path):
    r = run("coverage", "--cells", "8", "--out", str(tmp_path / "m.jpg"))
    assert r.returncode == 2 and "unsupported file type" in r.stderr
    r = run("coverage", "--cells", "8", "--out", str(tmp_path / "missing" / "m.npy"))
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_console_script_exists(repo_root):
    import shutil
    exe = shutil.which("uavrelay", path=str(__import__("pathlib").Path(sys.executable).parent))
    assert exe, "the uavrelay console script is not installed next to the interpreter"
    r = subprocess.run([exe, "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and uavrelay.__version__ in r.stdout


QUICK_SMALL = ["--set", "env.grid.cells=12", "--set", "env.episode.steps=5",
               "--set", "env.pca.warmup_maps=10", "--set", "env.users.count=4"]


def test_config_prints_resolved_yaml(tmp_path, repo_root):
    import yaml

    r = run("config", "--config", f"{repo_root}/configs/quick.yaml", "--set", "env.grid.cells=32")
    assert r.returncode == 0, r.stderr
    d = yaml.safe_load(r.stdout)
    assert d["env"]["grid"]["cells"] == 32
    out = tmp_path / "resolved.yaml"
    assert cli.main(["config", "--set", "seed=7", "--out", str(out)]) == 0
    assert uavrelay.load_config(str(out)).seed == 7


def test_rollout_and_oracle(tmp_path):
    csv_path, png = tmp_path / "episodes.csv", tmp_path / "last.png"
    r = run("rollout", *QUICK_SMALL, "--policy", "random", "--episodes", "2", "--out",
            str(csv_path), "--render", str(png))
    assert r.returncode == 0, r.stderr
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("episode,steps,return") and len(lines) == 3
    assert png.read_bytes()[:4] == b"\x89PNG"
    r = run("rollout", *QUICK_SMALL, "--policy", "oracle")
    assert r.returncode == 0, r.stderr
    r = run("oracle", *QUICK_SMALL, "--grid-xy", "4", "--grid-z", "2", "--refinements", "1")
    assert r.returncode == 0, r.stderr
    assert "UAV 0:" in r.stdout and "min_power =" in r.stdout
    r = run("oracle", *QUICK_SMALL, "--grid-xy", "4", "--grid-z", "2", "--refinements", "0",
            "--set", "env.uavs.count=2", "--method", "joint")
    assert r.returncode == 0, r.stderr
    # the start, then each UAV's 4 x 4 x 2 grid and its own start: 1 + 2 x 33
    assert "UAV 1:" in r.stdout and "(67 evaluations)" in r.stdout
    r = run("oracle", *QUICK_SMALL, "--set", "env.observation.user_noise_m=300",
            "--observed-users", "--refinements", "0")
    assert r.returncode == 0, r.stderr
    assert "min_power for the observed users =" in r.stdout


@pytest.mark.parametrize("args, message", [
    (["config", "--set", "env.users.count=0"], "env.users.count: must be >= 1, got 0"),
    (["config", "--set", "env.grid.celss=8"], "env.grid.celss"),
    (["config", "--set", "novalue"], "expected KEY=VALUE"),
    (["config", "--config", "/nonexistent.yaml"], "/nonexistent.yaml"),
    (["rollout", "--episodes", "0"], "--episodes"),
    (["oracle", "--objective", "best"], "invalid choice"),
])
def test_config_commands_bad_arguments(args, message):
    r = run(*args)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], r.stderr
