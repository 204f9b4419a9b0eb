"""One writer per folder: a second `uavrelay train` / uavrelay.train(out=...) on a run
folder, or a second sweep on an experiment folder, is refused at once with the holder's
host and pid; a lock left by a SIGKILLed process is taken over, with a warning.

The holders are real processes: a training run that stops in its callback after
episode 1 (until told to go on, or killed), or a process holding the experiment
folder's lock as a sweep does (uavrelay._core.FolderLock, the sweep's own lock).
"""
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

import uavrelay
from uavrelay import experiments
from uavrelay.experiments import layout
from uavrelay.training import FolderLockWarning
from training_config import TINY, quick_yaml, set_args

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

TESTS = os.path.dirname(os.path.abspath(__file__))
HOST = socket.gethostname()
EPISODES = 4

# Trains into argv[1]; after episode 1 writes argv[3] and waits for argv[4] to exist.
TRAIN_AND_WAIT = textwrap.dedent("""
    import os, sys, time
    import uavrelay
    from training_config import TINY, quick_yaml
    out, repo, ready, go = sys.argv[1:5]

    def wait(record):
        if record["episode"] == 1:
            open(ready, "w").close()
            while not os.path.exists(go):
                time.sleep(0.02)

    uavrelay.train(quick_yaml(repo), algo="td3", seed=2, episodes=%d, out=out,
                   progress=False, overrides=TINY, callback=wait)
""" % EPISODES)

# Holds argv[1]'s lock as a sweep does; writes argv[2] once it holds it, then sleeps.
HOLD_LOCK = textwrap.dedent("""
    import sys, time
    from uavrelay import _core
    lock = _core.FolderLock(sys.argv[1], command="uavrelay experiment (test holder)")
    open(sys.argv[2], "w").close()
    time.sleep(600)
""")


def start(script, *args):
    # The tests' helpers and this uavrelay (the venv's, or make test-asan-python's tree).
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [TESTS, os.path.dirname(os.path.dirname(uavrelay.__file__))]
        + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])}
    return subprocess.Popen([sys.executable, "-c", script, *map(str, args)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def wait_for(path, proc, timeout=120):
    deadline = time.monotonic() + timeout
    while not os.path.exists(path):
        if proc.poll() is not None:
            pytest.fail(f"the holder ended early: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("the holder did not start in time")
        time.sleep(0.02)


def kill(proc):
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc.stderr.close()


def train(repo_root, out, **kw):
    return uavrelay.train(quick_yaml(repo_root), algo="td3", seed=2, episodes=EPISODES,
                          out=out, progress=False, overrides=TINY, **kw)


def busy_text(pid, folder):
    return f"{folder}: in use by another writer, pid {pid} on host {HOST}"


@pytest.fixture
def holder_run(tmp_path, repo_root):
    """A training process stopped after episode 1 of its run folder."""
    out, ready, go = tmp_path / "run", tmp_path / "ready", tmp_path / "go"
    proc = start(TRAIN_AND_WAIT, out, repo_root, ready, go)
    wait_for(ready, proc)
    yield proc, out, go
    if proc.poll() is None:
        kill(proc)


def test_a_second_train_is_refused_at_once_with_the_holders_host_and_pid(holder_run,
                                                                         repo_root):
    proc, out, go = holder_run
    before = {n: (out / n).read_bytes() for n in ("checkpoint.bin", "episodes.csv")}
    t = time.monotonic()
    with pytest.raises(uavrelay.FolderBusyError) as e:
        train(repo_root, out, resume=True)
    assert time.monotonic() - t < 5  # at once, not after the holder's end
    msg = str(e.value)
    assert msg.startswith(busy_text(proc.pid, out)), msg
    assert f"it holds {out}/.lock" in msg and "command: " in msg, msg
    assert isinstance(e.value, uavrelay.Error)
    # The command line too: exit status 1 and the same message.
    cli = subprocess.run([sys.executable, "-m", "uavrelay", "train", "--config",
                          quick_yaml(repo_root), *set_args(TINY), "--algo", "td3", "--seed",
                          "2", "--episodes", str(EPISODES), "--progress", "none", "--out",
                          str(out), "--resume"], capture_output=True, text=True)
    assert cli.returncode == 1, cli.stderr
    assert busy_text(proc.pid, out) in cli.stderr, cli.stderr
    # Without --resume, on a folder that already holds the holder's checkpoint: the
    # other writer is named first, not the folder's content.
    cli = subprocess.run([sys.executable, "-m", "uavrelay", "train", "--config",
                          quick_yaml(repo_root), *set_args(TINY), "--algo", "td3", "--out",
                          str(out), "--progress", "none"], capture_output=True, text=True)
    assert cli.returncode == 1, cli.stderr
    assert busy_text(proc.pid, out) in cli.stderr, cli.stderr
    assert {n: (out / n).read_bytes() for n in before} == before  # the refused wrote nothing
    # Told to go on, the holder finishes; its lock goes with it.
    go.touch()
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    assert not (out / ".lock").exists()
    assert len(uavrelay.read_history(out)) == EPISODES


def test_a_killed_trainers_lock_is_taken_over_and_the_run_resumed(holder_run, repo_root,
                                                                  tmp_path):
    proc, out, _ = holder_run
    dead = proc.pid
    kill(proc)
    assert f"pid: {dead}\n" in (out / ".lock").read_text()  # left behind, the lock freed
    with pytest.warns(FolderLockWarning) as caught:
        resumed = train(repo_root, out, resume=True)
    note = str(caught[0].message)
    assert note.startswith(f"{out}/.lock: took over the lock left by pid {dead} on host "
                           f"{HOST}"), note
    assert note.endswith("which is no longer running"), note
    assert not (out / ".lock").exists()
    full = train(repo_root, tmp_path / "full")
    cols = [c for c in full.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(resumed[cols], full[cols], check_exact=True)


def test_train_holds_its_folder_only_while_it_runs(tmp_path, repo_root):
    """train() releases the lock when it returns or raises (a kept traceback does not
    hold it); a Trainer object holds it until it completes or is closed."""
    out = tmp_path / "run"

    def stop(record):
        assert (out / ".lock").exists()
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError) as kept:
        train(repo_root, out, callback=stop)
    assert not (out / ".lock").exists() and kept.value is not None
    trainer = uavrelay.training.make_trainer(quick_yaml(repo_root), algo="td3", seed=2,
                                             episodes=EPISODES, out=out, resume=True,
                                             progress=False, overrides=TINY)
    with pytest.raises(uavrelay.FolderBusyError) as e:
        train(repo_root, out, resume=True)
    assert busy_text(os.getpid(), out) in str(e.value) and "this process" in str(e.value)
    trainer.close()
    with pytest.raises(uavrelay.Error, match="this Trainer was closed"):
        trainer.run()
    assert len(train(repo_root, out, resume=True)) == EPISODES


def sweep(repo_root, out, **kw):
    return experiments.run(config=quick_yaml(repo_root), algos="td3", seeds=[2],
                           episodes=EPISODES, out=out, workers=1, progress=False,
                           overrides=TINY, **kw)


def test_a_second_sweep_is_refused_and_a_killed_ones_lock_taken_over(tmp_path, repo_root):
    out, ready = tmp_path / "exp", tmp_path / "ready"
    out.mkdir()
    proc = start(HOLD_LOCK, out, ready)
    try:
        wait_for(ready, proc)
        t = time.monotonic()
        with pytest.raises(uavrelay.FolderBusyError) as e:
            sweep(repo_root, out)
        assert time.monotonic() - t < 5
        msg = str(e.value)
        assert msg.startswith(busy_text(proc.pid, out)), msg
        assert "command: uavrelay experiment (test holder)" in msg, msg
        assert os.listdir(out) == [".lock"]  # nothing written, no cluster started
        cli = subprocess.run([sys.executable, "-m", "uavrelay", "experiment", "--config",
                              quick_yaml(repo_root), *set_args(TINY), "--algos", "td3",
                              "--seeds", "2", "--episodes", str(EPISODES), "--out", str(out),
                              "--workers", "1", "--progress", "none"],
                             capture_output=True, text=True)
        assert cli.returncode == 1, cli.stderr
        assert busy_text(proc.pid, out) in cli.stderr, cli.stderr
    finally:
        dead = proc.pid
        kill(proc)
    with pytest.warns(FolderLockWarning, match=f"left by pid {dead} on host"):
        df = sweep(repo_root, out)
    assert df["status"].tolist() == ["done"]
    assert sorted(os.listdir(out)) == ["experiment.json", "runs"]


def test_a_rerun_task_takes_over_the_run_folder_of_a_killed_worker(tmp_path, repo_root):
    """As after a Dask worker's death: its run folder OUT/runs/td3/seed-2 holds a
    checkpoint and a lock file naming the dead process. The sweep's client holds OUT's
    lock, its task takes over the run folder's (status.json says so) and resumes."""
    out = tmp_path / "exp"
    folder = layout.run_dir(out, "td3", 2)
    proc = start(TRAIN_AND_WAIT, folder, repo_root, tmp_path / "ready", tmp_path / "go")
    wait_for(tmp_path / "ready", proc)
    dead = proc.pid
    kill(proc)
    config_yaml = uavrelay.Config.from_any(quick_yaml(repo_root), TINY).to_yaml()
    layout.write_json_atomic(out / layout.EXPERIMENT_FILE, layout.new_experiment(
        config_yaml, EPISODES, ["td3"], [2], uavrelay.__version__))
    df = sweep(repo_root, out)
    assert df["status"].tolist() == ["done"] and df["resumed"].tolist() == [True]
    status = layout.read_status(folder)
    assert len(status["warnings"]) == 1, status
    assert status["warnings"][0].startswith(
        f"{folder}/.lock: took over the lock left by pid {dead} on host {HOST}"), status
    assert not os.path.exists(os.path.join(folder, ".lock"))
    assert not os.path.exists(out / ".lock")
    train(repo_root, tmp_path / "full")
    full = uavrelay.read_history(tmp_path / "full")
    cols = [c for c in full.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(uavrelay.read_history(folder)[cols], full[cols],
                                  check_exact=True)


def test_the_command_reports_a_takeover_as_one_warning_line(tmp_path, repo_root):
    """`uavrelay experiment` run as a program prints the takeover as `uavrelay: warning:`."""
    out = tmp_path / "exp"
    out.mkdir()
    ready = tmp_path / "ready"
    proc = start(HOLD_LOCK, out, ready)
    wait_for(ready, proc)
    dead = proc.pid
    kill(proc)
    cli = subprocess.run([sys.executable, "-m", "uavrelay", "experiment", "--config",
                          quick_yaml(repo_root), *set_args(TINY), "--algos", "td3",
                          "--seeds", "2", "--episodes", "2", "--out", str(out),
                          "--workers", "1", "--progress", "none"],
                         capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr
    lines = [x for x in cli.stderr.splitlines() if f"left by pid {dead} on host" in x]
    assert len(lines) == 1 and lines[0].startswith("uavrelay: warning: "), cli.stderr
    assert "FolderLockWarning" not in cli.stderr, cli.stderr
