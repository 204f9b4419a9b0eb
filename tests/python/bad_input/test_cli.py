"""Bad command-line arguments: the program exits non-zero with one line on
stderr naming the problem, no traceback, and writes nothing.

The errors are those of docs/usage.md, "Python API"."""
import os
import subprocess
import sys

import pytest

import uavrelay

from .common import billion_laughs, quick_yaml


def _cli():
    venv = os.path.join(os.path.dirname(quick_yaml()), "..", ".venv", "bin", "uavrelay")
    if os.path.exists(venv):
        return [os.path.abspath(venv)]
    return [sys.executable, "-m", "uavrelay"]


COV = ["coverage", "--terrain", "synthetic", "--cells", "8"]
OUT = ["--out", "{tmp}/a.npy"]
UAV = ["--uav", "100,100,50"]
TRAIN = ["train", "--config", "{quick}", "--algo", "etd3"]
EXP = ["experiment", "--config", "{quick}"]

# name: (arguments, exit status, words of the message)
CLI_CASES = {
    "coverage_negative_cells": (COV[:3] + ["--cells", "-4"] + UAV + OUT, 2, ["cells", "-4"]),
    "coverage_huge_cells": (COV[:3] + ["--cells", "99999999999"] + UAV + OUT, 2,
                            ["--cells", "99999999999"]),
    "coverage_word_cells": (COV[:3] + ["--cells", "many"] + UAV + OUT, 2, ["--cells", "many"]),
    "coverage_nan_uav": (COV + ["--uav", "nan,100,50"] + OUT, 2, ["uav", "nan"]),
    "coverage_short_uav": (COV + ["--uav", "100,50"] + OUT, 2, ["--uav", "100,50"]),
    "coverage_outside_uav": (COV + ["--uav", "1e30,100,50"] + OUT, 2, ["uav", "outside"]),
    "coverage_negative_size": (COV + ["--size-m", "-5"] + UAV + OUT, 2, ["size_m", "-5"]),
    "coverage_inf_power": (COV + ["--tx-power-dbm", "inf"] + UAV + OUT, 2, ["tx_power_dbm"]),
    "coverage_huge_threads": (COV + ["--threads", str(2 ** 40)] + UAV + OUT, 2, ["--threads"]),
    "coverage_bad_suffix": (COV + UAV + ["--out", "{tmp}/a.xyz"], 2, ["--out", ".xyz"]),
    "coverage_missing_terrain": (["coverage", "--terrain", "{tmp}/nope.tif", "--cells", "8"]
                                 + UAV + OUT, 1, ["nope.tif"]),
    "coverage_text_terrain": (["coverage", "--terrain", "{tmp}/text.tif", "--cells", "8"]
                              + UAV + OUT, 1, ["text.tif"]),
    "train_negative_episodes": (TRAIN + ["--episodes", "-3", "--out", "{tmp}/run"], 2,
                                ["episodes", "-3"]),
    "train_huge_episodes": (TRAIN + ["--episodes", str(2 ** 70), "--out", "{tmp}/run"], 2,
                            ["--episodes"]),
    "train_huge_seed": (TRAIN + ["--seed", str(2 ** 70), "--out", "{tmp}/run"], 2, ["--seed"]),
    "train_word_seed": (TRAIN + ["--seed", "x", "--out", "{tmp}/run"], 2, ["--seed", "'x'"]),
    "train_bad_set": (TRAIN + ["--set", "env.grid.cells=-1", "--out", "{tmp}/run"], 2,
                      ["env.grid.cells", "-1"]),
    "train_bad_set_syntax": (TRAIN + ["--set", "env.grid.cells", "--out", "{tmp}/run"], 2,
                             ["env.grid.cells", "KEY=VALUE"]),
    "train_bomb_config": (["train", "--config", "{tmp}/bomb.yaml", "--out", "{tmp}/run"], 2,
                          ["bomb.yaml"]),
    "train_directory_config": (["train", "--config", "{tmp}", "--out", "{tmp}/run"], 1,
                               ["a directory"]),
    "evaluate_negative_episodes": (["evaluate", "--run", "{tmp}", "--episodes", "-1"], 2,
                                   ["episodes", "-1"]),
    "evaluate_missing_run": (["evaluate", "--run", "{tmp}/nope"], 1, ["nope"]),
    "evaluate_corrupt_run": (["evaluate", "--run", "{tmp}/corrupt"], 1, ["checkpoint.bin"]),
    "experiment_negative_episodes": (EXP + ["--episodes", "-2", "--seeds", "0", "--out",
                                            "{tmp}/exp"], 2, ["episodes", "-2"]),
    "experiment_reversed_seeds": (EXP + ["--seeds", "9-0", "--out", "{tmp}/exp"], 2,
                                  ["seeds", "9-0"]),
    "experiment_huge_seeds": (EXP + ["--seeds", "0-999999999999", "--out", "{tmp}/exp"], 2,
                              ["seeds", "0-999999999999"]),
    "experiment_negative_workers": (EXP + ["--seeds", "0", "--workers", "-1", "--out",
                                           "{tmp}/exp"], 2, ["workers", "-1"]),
    "experiment_bad_algo": (EXP + ["--seeds", "0", "--algos", "nope", "--out", "{tmp}/exp"], 2,
                            ["nope"]),
    "config_deep_set": (["config", "--set", "env.grid.cells=" + "[" * 5000], 2,
                        ["env.grid.cells"]),
}


def _cli_files(tmp_path):
    (tmp_path / "bomb.yaml").write_text(billion_laughs())
    (tmp_path / "text.tif").write_text("not a raster\n")
    (tmp_path / "corrupt").mkdir()
    (tmp_path / "corrupt" / "checkpoint.bin").write_bytes(b"UAVRCKPT\x01\x00\x00\x00junk")


def _check_cli_result(tmp_path, name, status, stderr):
    _, expected, words = CLI_CASES[name]
    assert status == expected, (status, stderr)
    assert "Traceback" not in stderr, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    for word in words:
        assert word in lines[0], stderr
    assert not list(tmp_path.glob("a.*")), "output written despite the error"
    assert not (tmp_path / "exp").exists() or not list((tmp_path / "exp").rglob("*.bin"))


@pytest.mark.parametrize("name", sorted(CLI_CASES))
def test_cli_bad_arguments(tmp_path, capsys, name):
    """In-process (uavrelay.cli.main, what the program runs): fast."""
    from uavrelay import cli

    if name.startswith(("train", "evaluate", "experiment")) and not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    _cli_files(tmp_path)
    args = [a.format(tmp=tmp_path, quick=quick_yaml()) for a in CLI_CASES[name][0]]
    status = cli.main(args)
    _check_cli_result(tmp_path, name, status, capsys.readouterr().err)


@pytest.mark.parametrize("name", ["coverage_huge_cells", "experiment_huge_seeds",
                                  "evaluate_corrupt_run", "train_bomb_config"])
def test_cli_program_bad_arguments(tmp_path, name):
    """The installed program itself: exit status, one line, no traceback."""
    if name.startswith(("train", "evaluate", "experiment")) and not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    _cli_files(tmp_path)
    args = [a.format(tmp=tmp_path, quick=quick_yaml()) for a in CLI_CASES[name][0]]
    # The program runs the package under test (not a possibly older install).
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    r = subprocess.run(_cli() + args, capture_output=True, text=True, timeout=60, env=env)
    _check_cli_result(tmp_path, name, r.returncode, r.stderr)


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
@pytest.mark.parametrize("content, message", [
    (None, "no episodes.csv"),
    (b"", "not an episodes file"),
    (b"a,b\n1,2\n", "not an episodes file: columns"),
    (b"\xff\xfe\x00junk\n\x00\x01", "not an episodes file"),
])
def test_read_history_of_a_folder_that_is_not_a_run(tmp_path, content, message):
    if content is not None:
        (tmp_path / "episodes.csv").write_bytes(content)
    with pytest.raises(uavrelay.Error, match=message):
        uavrelay.read_history(tmp_path)
