"""A full disk never costs a run: the previous files stay whole, the error names the file
and the cause, and resuming once there is space gives the uninterrupted run's numbers.

For real: a small tmpfs is mounted for each test (``mount -t tmpfs``; needs root or
CAP_SYS_ADMIN, as in CI) and filled with a filler file from the training callback,
so that the next checkpoint.bin (or episodes.csv, run.json, status.json) write fails
with ENOSPC. Without the right to mount, those tests are skipped with the reason;
the RLIMIT_FSIZE test (SIGXFSZ ignored: EFBIG) provokes the same failure without
privileges and always runs.
"""
import errno
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import textwrap

import pandas as pd
import pytest

import uavrelay
from uavrelay import experiments
from uavrelay.experiments import layout, runner
from training_config import TINY, quick_yaml

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

EPISODES = 6
# A checkpoint every 2 episodes: the writes after episode 4 are checkpoint.bin
# then episodes.csv, those after episode 5 episodes.csv alone.
OVERRIDES = {**TINY, "train.checkpoint_every": 2}
ENOSPC_TEXT = os.strerror(errno.ENOSPC)  # "No space left on device"
RUN_FILES = ["checkpoint.bin", "episodes.csv", "run.json"]


def train(repo_root, out, **kw):
    return uavrelay.train(quick_yaml(repo_root), algo=kw.pop("algo", "etd3"), seed=1,
                          episodes=EPISODES, out=out, progress=False, overrides=OVERRIDES,
                          **kw)


def without_wall_time(df):
    return df.drop(columns=["wall_time_s"]).reset_index(drop=True)


def assert_same_history(a, b):
    pd.testing.assert_frame_equal(without_wall_time(a), without_wall_time(b), check_exact=True)


@pytest.fixture(scope="module")
def reference(repo_root, tmp_path_factory):
    """The uninterrupted run (history, and its episodes.csv read back)."""
    out = tmp_path_factory.mktemp("reference") / "run"
    return train(repo_root, out), out


@pytest.fixture
def tmpfs():
    """A 16 MiB tmpfs of its own, unmounted afterwards; skips where mounting is not allowed."""
    where = tempfile.mkdtemp(prefix="uavrelay_tmpfs_")
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", where],
                              capture_output=True, text=True)
    except FileNotFoundError:
        done = None
    if done is None or done.returncode != 0:
        os.rmdir(where)
        reason = done.stderr.strip() if done is not None else "no mount command"
        pytest.skip(f"cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN): {reason}; "
                    f"test_file_size_limit_stops_training_like_a_full_disk covers the "
                    f"same failure without privileges")
    try:
        yield where
    finally:
        if subprocess.run(["umount", where]).returncode != 0:
            subprocess.run(["umount", "-l", where])
        os.rmdir(where)


def fill(folder, leave):
    """A filler file that leaves ``leave`` bytes free on folder's filesystem (0: full)."""
    path = os.path.join(folder, "filler")
    st = os.statvfs(folder)
    size = st.f_bavail * st.f_frsize - leave
    block = b"\0" * (1 << 20)
    with open(path, "wb", buffering=0) as f:
        try:
            while size > 0:
                size -= f.write(block[:min(size, len(block))])
            if leave == 0:
                while True:  # what statvfs did not count
                    f.write(block[:4096])
        except OSError as e:
            assert e.errno == errno.ENOSPC, e
    return path


def snapshot(folder):
    return {name: open(os.path.join(folder, name), "rb").read()
            for name in RUN_FILES if os.path.exists(os.path.join(folder, name))}


def test_full_disk_at_a_checkpoint_keeps_the_previous_files_and_resume_is_exact(
        repo_root, tmpfs, reference):
    out = os.path.join(tmpfs, "run")
    seen = {}

    def fill_after_episode_3(record):
        if record["episode"] == 3:
            seen["before"] = snapshot(out)
            # Room for episodes.csv, not for the checkpoint after episode 4.
            assert len(seen["before"]["checkpoint.bin"]) > 4 * 32768
            seen["filler"] = fill(tmpfs, leave=32768)

    with pytest.raises(uavrelay.Error) as e:
        train(repo_root, out, callback=fill_after_episode_3)
    msg = str(e.value)
    assert (f"training stopped after episode 4: {out}/checkpoint.bin: cannot write: "
            f"{ENOSPC_TEXT}; the previous files are intact; resume from "
            f"{out}/checkpoint.bin") in msg, msg
    # Byte for byte as after episode 3 (checkpoint of episode 2, 3 rows); no
    # temporary file, and the lock is gone with the call.
    assert snapshot(out) == seen["before"]
    assert sorted(os.listdir(out)) == RUN_FILES
    assert uavrelay.checkpoint_info(out)["episodes_done"] == 2
    assert len(uavrelay.read_history(out)) == 3

    os.remove(seen["filler"])
    resumed = train(repo_root, out, resume=True)
    history, ref_out = reference
    assert_same_history(resumed, history)
    assert_same_history(uavrelay.read_history(out), uavrelay.read_history(ref_out))


def test_full_disk_at_episodes_csv_and_at_resume_keeps_every_file(repo_root, tmpfs, reference):
    out = os.path.join(tmpfs, "run")
    seen = {}

    def fill_after_episode_4(record):
        if record["episode"] == 4:
            seen["before"] = snapshot(out)
            seen["filler"] = fill(tmpfs, leave=0)

    with pytest.raises(uavrelay.Error) as e:
        train(repo_root, out, callback=fill_after_episode_4)
    msg = str(e.value)
    assert (f"training stopped after episode 5: {out}/episodes.csv: cannot write: "
            f"{ENOSPC_TEXT}") in msg, msg
    assert snapshot(out) == seen["before"]
    assert sorted(os.listdir(out)) == RUN_FILES

    # Resuming on the still-full disk: refused at run.json, nothing changed
    # (the run folder's lock reuses the block the failed run's lock freed).
    with pytest.raises(uavrelay.Error) as e:
        train(repo_root, out, resume=True)
    msg = str(e.value)
    assert msg.endswith(f": cannot write: {ENOSPC_TEXT}"), msg
    assert msg == f"{out}/run.json: cannot write: {ENOSPC_TEXT}", msg
    assert snapshot(out) == seen["before"]
    assert sorted(os.listdir(out)) == RUN_FILES

    os.remove(seen["filler"])
    resumed = train(repo_root, out, resume=True)
    assert_same_history(resumed, reference[0])


def test_json_writes_on_a_full_disk_name_the_file_and_keep_the_old_one(tmpfs):
    path = os.path.join(tmpfs, "status.json")
    layout.write_json_atomic(path, {"status": "failed"})
    before = open(path, "rb").read()
    fill(tmpfs, leave=0)
    with pytest.raises(uavrelay.Error) as e:
        layout.write_json_atomic(path, {"status": "done", "pad": "x" * 10000})
    assert str(e.value) == f"{path}: cannot write: {ENOSPC_TEXT}"
    assert open(path, "rb").read() == before
    assert sorted(os.listdir(tmpfs)) == ["filler", "status.json"]


def test_report_figures_on_a_full_disk_name_the_file_and_keep_the_old_one(tmpfs):
    """The report writer's figures (and report.md, through write_file_atomic)."""
    import matplotlib.pyplot as plt
    from pathlib import Path
    from uavrelay.report.writer import _save_figure

    def draw(path):
        fig, ax = plt.subplots()
        try:
            ax.plot(range(1000), [i * i for i in range(1000)])
            fig.savefig(path, dpi=110)
        finally:
            plt.close(fig)

    path = Path(tmpfs) / "learning_curves.png"
    _save_figure(path, draw)
    before = path.read_bytes()
    fill(tmpfs, leave=0)
    with pytest.raises(uavrelay.Error) as e:
        _save_figure(path, draw)
    assert str(e.value) == f"{path}: cannot write: {ENOSPC_TEXT}"
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmpfs)) == ["filler", "learning_curves.png"]
    with pytest.raises(uavrelay.Error, match=f"report.md: cannot write: {ENOSPC_TEXT}"):
        layout.write_file_atomic(Path(tmpfs) / "report.md", "# report\n" * 2000)


def test_a_sweep_task_on_a_full_disk_reports_both_failures(repo_root, tmpfs):
    """run_task (a sweep's Dask task, called here directly): training cannot start
    and status.json cannot be written; the task returns both reasons instead of raising."""
    out = os.path.join(tmpfs, "exp")
    os.makedirs(out)
    cfg = uavrelay.Config.from_any(quick_yaml(repo_root), OVERRIDES)
    layout.write_json_atomic(os.path.join(out, layout.EXPERIMENT_FILE), {"format": "test"})
    folder = layout.run_dir(out, "etd3", 0)
    os.makedirs(folder)
    fill(tmpfs, leave=0)
    status = runner.run_task({"out": out, "run_dir": folder, "variant": "etd3",
                              "algorithm": "etd3", "seed": 0, "episodes": 2,
                              "config_yaml": cfg.to_yaml(), "overrides": {}})
    assert status["status"] == "failed"
    assert f": cannot write: {ENOSPC_TEXT}" in status["error"].split(";")[0], status["error"]
    assert (f"status.json not written: Error: {folder}/status.json: cannot write: "
            f"{ENOSPC_TEXT}") in status["error"], status["error"]
    assert os.listdir(folder) == []


def test_a_sweep_on_a_full_disk_fails_the_run_and_the_same_call_finishes_it(repo_root, tmpfs,
                                                                            tmp_path):
    kw = dict(algos="etd3", seeds=[0], episodes=4, workers=1, progress=False,
              config=quick_yaml(repo_root), overrides=OVERRIDES)
    # What the sweep's task trains (runner.run_task), uninterrupted.
    cfg = uavrelay.config_from_yaml(
        uavrelay.Config.from_any(quick_yaml(repo_root), OVERRIDES).to_yaml())
    uavrelay.train(cfg, algo="etd3", seed=0, episodes=4, out=tmp_path / "ref", progress=False)

    out = os.path.join(tmpfs, "exp")
    os.makedirs(out)
    # experiment.json, run.json and episodes.csv fit, the checkpoint (150 kB) does not.
    filler = fill(tmpfs, leave=98304)
    df = experiments.run(out=out, **kw)
    folder = layout.run_dir(out, "etd3", 0)
    assert df["status"].tolist() == ["failed"]
    error = df["error"].iloc[0]
    assert f"{folder}/checkpoint.bin: cannot write: {ENOSPC_TEXT}" in error, error
    assert not os.path.exists(os.path.join(out, ".lock"))
    status = json.load(open(os.path.join(folder, layout.STATUS_FILE)))
    assert status["status"] == "failed" and ENOSPC_TEXT in status["error"]

    os.remove(filler)
    again = experiments.run(out=out, **kw)
    assert again["status"].tolist() == ["done"]
    assert_same_history(uavrelay.read_history(folder), uavrelay.read_history(tmp_path / "ref"))


CHILD_TRAIN = textwrap.dedent("""
    import sys
    import uavrelay
    from training_config import TINY, quick_yaml
    out, repo = sys.argv[1:3]
    uavrelay.train(quick_yaml(repo), algo="etd3", seed=1, episodes=6, out=out,
                   progress=False, overrides={**TINY, "train.checkpoint_every": 2})
""")


def test_file_size_limit_stops_training_like_a_full_disk(repo_root, reference, tmp_path):
    """RLIMIT_FSIZE with SIGXFSZ ignored: the checkpoint write fails with EFBIG in a
    child process; no privileges needed. The same checks as on a full tmpfs."""
    out = tmp_path / "run"
    ckpt_size = os.path.getsize(reference[1] / "checkpoint.bin")
    limit = ckpt_size // 2  # run.json and episodes.csv fit, a checkpoint does not

    def limit_file_size():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    # The tests' helpers and this uavrelay (the venv's, or make test-asan-python's tree).
    path = [os.path.dirname(os.path.abspath(__file__)),
            os.path.dirname(os.path.dirname(uavrelay.__file__))]
    path += [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path), "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run([sys.executable, "-c", CHILD_TRAIN, str(out), repo_root],
                          preexec_fn=limit_file_size, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode != 0
    efbig = os.strerror(errno.EFBIG)  # "File too large"
    assert (f"training stopped after episode 2: {out}/checkpoint.bin: cannot write: {efbig}; "
            f"no checkpoint was written yet") in done.stderr, done.stderr
    assert sorted(os.listdir(out)) == ["episodes.csv", "run.json"]
    assert len(uavrelay.read_history(out)) == 1
    # No checkpoint to resume from: training the same folder again starts over
    # and gives the uninterrupted numbers.
    assert_same_history(train(repo_root, out), reference[0])
