"""Interrupted work is never lost: `uavrelay train` and `uavrelay
experiment` killed with SIGKILL at random moments, several times, then resumed.

After every kill: each result file is whole (run.json parses, every row of
episodes.csv is complete, checkpoint.bin loads), and the checkpoint holds every
episode episodes.csv shows, so at most the episode in progress is redone. The
final results equal an uninterrupted run's (wall times aside). Also: a run whose
replay memory cannot fit refuses to start, before allocating it.
"""
import json
import os
import random
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

import uavrelay
from training_config import TINY, quick_yaml, set_args

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

EPISODES = 30
KILLS = 3


def cli(*args):
    return [sys.executable, "-m", "uavrelay", *args]


def train_cmd(repo_root, out, *extra):
    return cli("train", "--config", quick_yaml(repo_root), *set_args(TINY), "--algo", "etd3",
               "--episodes", str(EPISODES), "--progress", "none", "--out", str(out), *extra)


def rows(csv_path):
    try:
        return len(pd.read_csv(csv_path))
    except (FileNotFoundError, pd.errors.EmptyDataError):
        return 0


def kill_after_rows(cmd, csv_path, target_rows, rng, timeout=90):
    """Starts cmd in its own process group; SIGKILLs the group once csv_path has
    target_rows rows, plus a random 0-30 ms; returns the exit status."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + timeout
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if rows(csv_path) >= target_rows:
                time.sleep(rng.uniform(0.0, 0.03))
                break
            time.sleep(0.005)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    return proc.returncode


def assert_whole(run_folder):
    """Every result file of a run folder is complete and consistent."""
    files = set(os.listdir(run_folder))
    if "run.json" in files:
        json.loads((run_folder / "run.json").read_text())
    if "checkpoint.bin" not in files:
        return 0
    info = uavrelay.checkpoint_info(run_folder)
    history = uavrelay.read_history(run_folder)
    # Losses are empty before the first update and evaluations between them;
    # these columns never are.
    core = ["episode", "steps", "return", "total_steps", "wall_time_s"]
    assert not history[core].isna().any().any(), history.tail()
    assert history["episode"].tolist() == list(range(1, len(history) + 1))
    # The checkpoint holds every episode the CSV shows (nothing shown is lost);
    # it is written first, so a kill between the two leaves the CSV one behind,
    # and the resume rewrites the CSV from the checkpoint.
    assert 0 <= info["episodes_done"] - len(history) <= 1, (info["episodes_done"], len(history))
    return info["episodes_done"]


def test_sigkilled_training_resumes_to_the_uninterrupted_result(tmp_path, repo_root):
    whole = tmp_path / "whole"
    r = subprocess.run(train_cmd(repo_root, whole), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    reference = uavrelay.read_history(whole)
    assert len(reference) == EPISODES

    out = tmp_path / "killed"
    rng = random.Random(8)
    done_before = 0
    for k in range(KILLS):
        resume = ["--resume"] if (out / "checkpoint.bin").exists() else []
        target = done_before + rng.randint(2, 6)
        status = kill_after_rows(train_cmd(repo_root, out, *resume), out / "episodes.csv",
                                 target, rng)
        assert status == -signal.SIGKILL, f"kill {k}: the run ended by itself ({status})"
        done = assert_whole(out)
        assert done >= done_before, (k, done, done_before)  # no finished episode lost
        done_before = done
    r = subprocess.run(train_cmd(repo_root, out, "--resume"), capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert assert_whole(out) == EPISODES
    cols = [c for c in reference.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(uavrelay.read_history(out)[cols], reference[cols],
                                  check_exact=True)


def experiment_cmd(repo_root, out):
    return cli("experiment", "--config", quick_yaml(repo_root), *set_args(TINY),
               "--algos", "td3,etd3", "--seeds", "0-1", "--episodes", "12", "--out", str(out),
               "--workers", "1", "--progress", "none")


def test_sigkilled_experiment_reruns_to_the_uninterrupted_result(tmp_path, repo_root):
    whole = tmp_path / "whole"
    r = subprocess.run(experiment_cmd(repo_root, whole), capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    runs = sorted(p.relative_to(whole / "runs") for p in (whole / "runs").glob("*/seed-*"))
    assert len(runs) == 4

    out = tmp_path / "killed"
    rng = random.Random(3)
    for k, run in enumerate(runs[:2]):  # kill inside the first and the second run
        status = kill_after_rows(experiment_cmd(repo_root, out),
                                 out / "runs" / run / "episodes.csv", rng.randint(2, 8), rng,
                                 timeout=120)
        assert status == -signal.SIGKILL, f"kill {k}: the sweep ended by itself ({status})"
        json.loads((out / "experiment.json").read_text())
        for folder in (out / "runs").glob("*/seed-*"):
            assert_whole(folder)
            if (folder / "status.json").exists():
                json.loads((folder / "status.json").read_text())
    r = subprocess.run(experiment_cmd(repo_root, out), capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    for run in runs:
        a = uavrelay.read_history(whole / "runs" / run)
        b = uavrelay.read_history(out / "runs" / run)
        cols = [c for c in a.columns if c != "wall_time_s"]
        pd.testing.assert_frame_equal(b[cols], a[cols], check_exact=True)
        assert json.loads((out / "runs" / run / "status.json").read_text())["status"] == "done"


def test_a_replay_that_cannot_fit_refuses_to_start(tmp_path, repo_root):
    # Raw 64 x 64 maps: about 16 KiB per transition, so 10^8 need about 1.5 TiB.
    overrides = {**TINY, "env.grid.cells": 64, "agent.replay_capacity": 10**8}
    t0 = time.monotonic()
    with pytest.raises(ValueError, match=r"agent\.replay_capacity: 100000000 transitions need "
                                         r"an estimated .* of memory available"):
        uavrelay.train(quick_yaml(repo_root), algo="td3", episodes=1, out=tmp_path / "big",
                       progress=False, overrides=overrides)
    assert time.monotonic() - t0 < 30  # refused before allocating anything large
    assert not (tmp_path / "big" / "checkpoint.bin").exists()
    # The same from the command line: one line, exit status 2.
    r = subprocess.run(cli("train", "--config", quick_yaml(repo_root), *set_args(overrides),
                           "--algo", "td3", "--episodes", "1", "--out", str(tmp_path / "big2")),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "agent.replay_capacity" in r.stderr and "Traceback" not in r.stderr
