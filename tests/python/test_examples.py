"""The example scripts of examples/python run from the command line with tiny arguments.

One subprocess per script checks that it runs as a program; error paths and
the existing PCA study call the scripts' main() in this process, which is
cheaper than starting Python (and loading LibTorch) again.
"""
import importlib.util
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import uavrelay
from training_config import TINY, set_args


def run_script(repo_root, cwd, name, *args, timeout=120):
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=os.pathsep.join(
        [package_parent] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    return subprocess.run([sys.executable, os.path.join(repo_root, "examples", "python", name),
                           *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)


def load_script(repo_root, name):
    path = os.path.join(repo_root, "examples", "python", name)
    spec = importlib.util.spec_from_file_location(name[:-3], path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_coverage_map_png_and_npy(repo_root, tmp_path, monkeypatch):
    r = run_script(repo_root, tmp_path, "coverage_map.py", "--cells", "16",
                   "--uav", "9000,14000,200", "--out", "map.png")
    assert r.returncode == 0, r.stderr
    assert "of the area >= -90 dBm" in r.stdout
    assert (tmp_path / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    monkeypatch.chdir(tmp_path)
    assert load_script(repo_root, "coverage_map.py").main(
        ["--cells", "16", "--uav", "9000,14000,200", "--diffraction", "deygout",
         "--out", "map.npy"]) == 0
    cmap = np.load(tmp_path / "map.npy")
    assert cmap.shape == (16, 16) and cmap.dtype == np.float32
    terrain = uavrelay.Terrain.synthetic(size_m=28000, cells=16, seed=0)
    expected = uavrelay.coverage_map(terrain, uavrelay.RadioModel(diffraction="deygout"),
                                     (9000, 14000, 200))
    np.testing.assert_array_equal(cmap, expected)


def test_coverage_map_bad_arguments(repo_root, tmp_path, capsys, monkeypatch):
    script = load_script(repo_root, "coverage_map.py")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        script.main(["--uav", "1,2", "--out", "x.png"])
    assert e.value.code == 2 and "X,Y,Z" in capsys.readouterr().err
    assert script.main(["--cells", "8", "--uav", "1000,1000,-5", "--out", "x.png"]) == 2
    err = capsys.readouterr().err
    assert "uav" in err and "-5" in err, err
    assert script.main(["--cells", "8", "--dem", str(tmp_path / "missing.tif"),
                        "--out", "x.png"]) == 1
    assert "missing.tif" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()
    with pytest.raises(SystemExit) as e:
        script.main(["--out", "x.jpg"])
    assert e.value.code == 2


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
def test_train_etd3(repo_root, tmp_path):
    r = run_script(repo_root, tmp_path, "train_etd3.py", "--episodes", "4", "--out", "run",
                   "--eval-episodes", "1", *set_args(TINY))
    assert r.returncode == 0, r.stderr
    assert "trained etd3 (seed 0) for 4 episodes" in r.stdout
    assert "of the oracle's hover reward" in r.stdout
    history = pd.read_csv(tmp_path / "run" / "episodes.csv")
    assert list(history["episode"]) == [1, 2, 3, 4]
    assert (tmp_path / "run" / "learning_curve.png").stat().st_size > 0
    assert uavrelay.Agent.load(tmp_path / "run").algorithm == "etd3"


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
def test_train_etd3_refuses_a_used_folder_and_bad_keys(repo_root, trained_run, tmp_path, capsys):
    script = load_script(repo_root, "train_etd3.py")
    run, _ = trained_run
    args = ["--episodes", "4", "--out", str(run), *set_args(TINY)]
    assert script.main(args) == 1
    assert str(run) in capsys.readouterr().err
    assert uavrelay.checkpoint_info(run)["episodes_done"] == 4  # kept as it was

    out = tmp_path / "new"
    assert script.main(["--out", str(out), "--set", "agent.actr_lr=0.1"]) == 2
    assert "agent.actr_lr" in capsys.readouterr().err
    assert not out.exists()


def test_pca_variance_study(repo_root, capsys):
    load_script(repo_root, "pca_variance_study.py").main(["--cells", "8", "--maps", "15"])
    out = capsys.readouterr().out
    assert "| synthetic seed 0 | rows |" in out and "| Jacksboro DEM (real) | maps |" in out
