"""`uavrelay scheduler` and `uavrelay worker` as real processes on 127.0.0.1.

A sweep (`uavrelay experiment --scheduler`) on a scheduler and two worker
commands; one worker process SIGKILLed in the middle of a run (after a
checkpoint, with episodes.csv ahead of it): the run is given to a worker
again, resumes from that checkpoint, the sweep finishes, and every run's
episodes.csv equals an uninterrupted sweep's bit for bit (wall times aside).
Also: the worker processes' settings, a sweep and SIGTERM, and errors (an
unreachable scheduler, a port in use, bad addresses). Every wait has a
timeout and every process started here is killed at teardown.
"""
import copy
import os
import re
import signal
import socket
import subprocess
import sys
import time

import pandas as pd
import pytest

import uavrelay
from uavrelay.experiments import cluster
from training_config import TINY, quick_yaml, set_args

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

EPISODES = 40
CHECKPOINT_EVERY = 4
OVERRIDES = {**TINY, "train.checkpoint_every": CHECKPOINT_EVERY, "train.eval_every": 5}
ALGOS = "td3,etd3"
SEEDS = "0-1"
RUNS = [f"{a}/seed-{s}" for a in ("td3", "etd3") for s in (0, 1)]


def cli(*args):
    return [sys.executable, "-m", "uavrelay", *args]


def environment():
    """This interpreter's environment, with the package and this folder importable
    (client.run sends functions of this module to the workers)."""
    env = dict(os.environ)
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root, os.path.dirname(os.path.abspath(__file__)), env.get("PYTHONPATH", "")])
    return env


class Command:
    """A command in its own session, stdout and stderr into files."""

    def __init__(self, args, logs, name):
        self.name = name
        self.out_path = logs / f"{name}.out"
        self.err_path = logs / f"{name}.err"
        with open(self.out_path, "w") as out, open(self.err_path, "w") as err:
            self.proc = subprocess.Popen(args, stdout=out, stderr=err, env=environment(),
                                         start_new_session=True)

    def out(self):
        return self.out_path.read_text()

    def err(self):
        return self.err_path.read_text()

    def wait_for(self, pattern, timeout, count=1):
        """The matches of ``pattern`` in stdout once there are ``count``; fails on timeout
        or when the command exits first."""
        deadline = time.monotonic() + timeout
        while True:
            found = re.findall(pattern, self.out())
            if len(found) >= count:
                return found
            if self.proc.poll() is not None:
                pytest.fail(f"{self.name} exited ({self.proc.returncode}) before printing "
                            f"{pattern!r}:\n{self.out()}\n{self.err()[-3000:]}")
            if time.monotonic() > deadline:
                pytest.fail(f"{self.name} did not print {pattern!r} within {timeout} s:\n"
                            f"{self.out()}\n{self.err()[-3000:]}")
            time.sleep(0.05)

    def alive(self):
        return self.proc.poll() is None

    def kill_session(self):
        """SIGKILL every process of the command's session (its worker processes too)."""
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait(timeout=10)


def session_pids(sid, timeout=15.0):
    """The live processes of session ``sid`` once they are gone or ``timeout``
    seconds have passed: a command's worker processes and multiprocessing's
    helpers exit a moment after the command itself, so the check waits for
    them; whatever is left after the timeout is listed with its command line."""
    import psutil

    deadline = time.monotonic() + timeout
    while True:
        found = []
        for p in psutil.process_iter():
            try:
                if os.getsid(p.pid) == sid and p.status() != psutil.STATUS_ZOMBIE:
                    found.append((p.pid, " ".join(p.cmdline())[:200]))
            except (ProcessLookupError, PermissionError, psutil.Error):
                pass
        if not found or time.monotonic() > deadline:
            return found
        time.sleep(0.2)


@pytest.fixture
def commands(tmp_path):
    """start(args, name) -> Command; at teardown every command's session is killed."""
    started = []
    logs = tmp_path / "logs"
    logs.mkdir()

    def start(args, name):
        c = Command(args, logs, name)
        started.append(c)
        return c

    yield start
    for c in reversed(started):  # workers before the scheduler
        c.kill_session()


def start_scheduler(start):
    sched = start(cli("scheduler", "--host", "127.0.0.1", "--port", "0"), "scheduler")
    return sched, sched.wait_for(r"listening on (tcp://\S+)", timeout=30)[0]


def start_worker(start, address, nworkers, name, *extra):
    w = start(cli("worker", address, "--nworkers", str(nworkers), "--death-timeout", "20",
                  *extra), name)
    w.wait_for(r"connected to " + re.escape(address), timeout=60)
    w.wait_for(r"worker tcp://\S+ pid \d+", timeout=5, count=nworkers)
    return w


def client_of(address):
    from distributed import Client

    return Client(address, timeout=20, set_as_default=False)


def worker_report(dask_worker):
    """Runs in a worker process: its pid and the keys its threads execute."""
    return os.getpid(), [str(k) for k in dask_worker.active_threads.values()]


def worker_settings():
    """Runs in a worker process: what a sweep relies on."""
    import uavrelay as u

    return {"executable": sys.executable, "uavrelay": os.path.abspath(u.__file__),
            "env": {k: os.environ.get(k) for k in cluster.WORKER_ENVIRONMENT}}


def nanny_memory(dask_worker):
    """Runs in a nanny (the worker command): the limit and fraction it restarts its
    worker process at."""
    m = dask_worker.memory_manager
    return m.memory_limit, m.memory_terminate_fraction


def experiment_cmd(repo_root, out, address):
    return cli("experiment", "--config", quick_yaml(repo_root), *set_args(OVERRIDES),
               "--algos", ALGOS, "--seeds", SEEDS, "--episodes", str(EPISODES),
               "--out", str(out), "--scheduler", address, "--progress", "lines")


def csv_rows(folder):
    try:
        return len(pd.read_csv(folder / "episodes.csv"))
    except (FileNotFoundError, pd.errors.EmptyDataError):
        return 0


def checkpoint_episodes(folder):
    if not (folder / "checkpoint.bin").exists():
        return 0
    return int(uavrelay.checkpoint_info(folder)["episodes_done"])


def run_key_part(run):
    variant, seed = run.split("/seed-")
    return f"uavrelay-run-{variant}-seed-{seed}-"


def kill_worker_in_mid_run(client, out, sweep, timeout=60):
    """Waits for a run with a checkpoint of >= CHECKPOINT_EVERY episodes and
    episodes.csv ahead of it, then SIGKILLs the worker process running it.
    Returns (run, pid, csv rows, checkpoint episodes) at the kill."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert sweep.poll() is None, "the sweep ended before a worker was killed"
        executing = {}  # run -> pid of the worker process executing it
        for pid, keys in client.run(worker_report).values():
            for run in RUNS:
                if any(k.startswith(run_key_part(run)) for k in keys):
                    executing[run] = pid
        for run, pid in executing.items():
            folder = out / "runs" / run
            for _ in range(200):  # up to ~1 s of tight polling on this run
                rows, done = csv_rows(folder), checkpoint_episodes(folder)
                if CHECKPOINT_EVERY <= done < rows < EPISODES - CHECKPOINT_EVERY:
                    os.kill(pid, signal.SIGKILL)
                    return run, pid, csv_rows(folder), checkpoint_episodes(folder)
                if rows >= EPISODES - CHECKPOINT_EVERY:
                    break
                time.sleep(0.005)
        time.sleep(0.02)
    pytest.fail(f"no run reached a checkpoint with episodes.csv ahead of it within {timeout} s")


def histories(out):
    result = {}
    for run in RUNS:
        df = uavrelay.read_history(out / "runs" / run)
        result[run] = df[[c for c in df.columns if c != "wall_time_s"]]
    return result


def status(out, run):
    import json

    return json.loads((out / "runs" / run / "status.json").read_text())


def test_killed_worker_process_run_resumes_from_its_checkpoint(tmp_path, repo_root, commands):
    started = time.monotonic()
    sched, address = start_scheduler(commands)
    workers = [start_worker(commands, address, 1, f"worker{i}") for i in range(2)]
    client = client_of(address)
    try:
        client.wait_for_workers(2, timeout=30)
        # The uninterrupted sweep, on the same cluster.
        whole = tmp_path / "whole"
        r = subprocess.run(experiment_cmd(repo_root, whole, address), capture_output=True,
                           text=True, timeout=90, env=environment())
        assert r.returncode == 0, r.stderr
        assert "4 runs: 4 done, 0 failed" in r.stdout, r.stdout
        reference = histories(whole)
        assert all(len(h) == EPISODES for h in reference.values())

        out = tmp_path / "killed"
        log = open(tmp_path / "sweep.err", "w")
        sweep = subprocess.Popen(experiment_cmd(repo_root, out, address), env=environment(),
                                 stdout=subprocess.PIPE, stderr=log, text=True,
                                 start_new_session=True)
        try:
            run, pid, rows, done = kill_worker_in_mid_run(client, out, sweep)
            stdout, _ = sweep.communicate(timeout=90)
        finally:
            if sweep.poll() is None:
                os.killpg(sweep.pid, signal.SIGKILL)
                sweep.wait(timeout=10)
            log.close()
        err = (tmp_path / "sweep.err").read_text()
        print(f"killed worker process {pid} in {run} at {rows} rows, checkpoint {done}:\n{err}")
        assert sweep.returncode == 0, err
        assert "4 runs: 4 done, 0 failed" in stdout, stdout + err
        # The kill hit a worker process in the middle of the run, after a
        # checkpoint and with rows of episodes.csv after it.
        assert CHECKPOINT_EVERY <= done < rows < EPISODES, (run, rows, done)
        assert all(w.alive() for w in workers), "a worker command (the nanny) died"
        assert pid not in {p for p, _ in client.run(worker_report).values()}
        client.wait_for_workers(2, timeout=30)  # the nanny restarted its worker process
        # The run resumed from the checkpoint it had at the kill; the others ran once.
        s = status(out, run)
        assert s["status"] == "done" and s["resumed"] is True, s
        assert s["resumed_from"] == done, (s, done)
        variant, seed = run.split("/seed-")
        assert f"{variant} seed {seed} (" in err and f"resumed from episode {done})" in err, err
        for other in RUNS:
            if other != run:
                assert status(out, other)["resumed"] is False, other
        # Bit for bit the uninterrupted sweep's histories (wall time aside).
        got = histories(out)
        for name in RUNS:
            pd.testing.assert_frame_equal(got[name], reference[name], check_exact=True,
                                          obj=name)
    finally:
        client.close()
    # SIGTERM to the scheduler closes it, and with it the worker commands.
    sched.proc.send_signal(signal.SIGTERM)
    assert sched.proc.wait(timeout=30) == 0, sched.err()[-3000:]
    for w in workers:
        assert w.proc.wait(timeout=40) == 0, w.err()[-3000:]
        assert f"the scheduler at {address} closed the worker processes" in w.out()
        assert session_pids(w.proc.pid) == []
    assert time.monotonic() - started < 120


def test_worker_settings_sweep_and_sigterm(tmp_path, repo_root, commands):
    from uavrelay import experiments

    sched, address = start_scheduler(commands)
    worker = start_worker(commands, address, 2, "worker", "--memory-limit", "auto")
    pids = [int(p) for p in re.findall(r"worker tcp://\S+ pid (\d+)", worker.out())]
    client = client_of(address)
    try:
        client.wait_for_workers(2, timeout=30)
        info = client.scheduler_info()["workers"]
        assert len(info) == 2
        expected_limit = cluster.total_memory() // 2
        assert [(w["nthreads"], w["memory_limit"]) for w in info.values()] == \
            [(1, expected_limit)] * 2
        assert sorted(client.run(os.getpid).values()) == sorted(pids)
        for s in client.run(worker_settings).values():
            assert s["executable"] == sys.executable
            assert s["uavrelay"] == os.path.abspath(uavrelay.__file__)
            assert s["env"] == cluster.WORKER_ENVIRONMENT
        import dask

        memory = client.run(lambda: {k: dask.config.get(f"distributed.worker.memory.{k}")
                                     for k in ("target", "spill", "pause", "terminate")})
        assert all(m == dict.fromkeys(("target", "spill", "pause", "terminate"), False)
                   for m in memory.values()), memory
        assert client.run_on_scheduler(lambda dask_scheduler:
                                       dask_scheduler.WORKER_SATURATION) == 1.0
        assert list(client.run(nanny_memory, nanny=True).values()) == \
            [(expected_limit, False)] * 2
    finally:
        client.close()
    # A sweep through the Python API.
    df = experiments.run(quick_yaml(repo_root), algos="td3,etd3", seeds=[0], episodes=3,
                         out=tmp_path / "exp", scheduler=address, overrides=TINY,
                         progress=False)
    assert (df["status"] == "done").all(), df
    # SIGTERM: the worker command closes its worker processes and exits 0.
    worker.proc.send_signal(signal.SIGTERM)
    assert worker.proc.wait(timeout=30) == 0, worker.err()[-3000:]
    assert session_pids(worker.proc.pid) == []
    sched.proc.send_signal(signal.SIGTERM)
    assert sched.proc.wait(timeout=30) == 0, sched.err()[-3000:]
    assert session_pids(sched.proc.pid) == []


def test_scheduler_stopped_in_mid_run_stops_the_run(tmp_path, repo_root, commands):
    """The worker processes do not train on, orphaned, after the scheduler is gone."""
    sched, address = start_scheduler(commands)
    worker = start_worker(commands, address, 1, "worker", "--memory-limit", "4GiB",
                          "--memory-terminate", "0.95")
    client = client_of(address)
    try:  # the opt-in restart at a fraction of the limit
        assert list(client.run(nanny_memory, nanny=True).values()) == [(4 * 2 ** 30, 0.95)]
    finally:
        client.close()
    out = tmp_path / "exp"
    sweep = commands(cli("experiment", "--config", quick_yaml(repo_root), *set_args(OVERRIDES),
                         "--algos", "etd3", "--seeds", "0", "--episodes", "2000", "--out",
                         str(out), "--scheduler", address, "--progress", "lines"), "sweep")
    folder = out / "runs" / "etd3" / "seed-0"
    deadline = time.monotonic() + 60
    while csv_rows(folder) < 5:
        assert time.monotonic() < deadline and sweep.alive(), sweep.err()[-3000:]
        time.sleep(0.05)
    stopped = time.monotonic()
    sched.proc.send_signal(signal.SIGTERM)
    assert sched.proc.wait(timeout=30) == 0, sched.err()[-3000:]
    assert worker.proc.wait(timeout=30) == 0, worker.err()[-3000:]
    assert time.monotonic() - stopped < 25
    assert f"the scheduler at {address} closed the worker processes" in worker.out()
    assert session_pids(worker.proc.pid) == []  # the worker process is gone with its run
    assert sweep.proc.wait(timeout=30) == 1  # the sweep reports the run failed
    rows = csv_rows(folder)
    assert 5 <= rows < 2000
    time.sleep(1.0)
    assert csv_rows(folder) == rows  # nothing trains on


def test_worker_at_a_closed_port_fails_naming_the_address(commands):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"  # closed: nothing listens
    start = time.monotonic()
    w = commands(cli("worker", address, "--nworkers", "1", "--death-timeout", "3"), "worker")
    assert w.proc.wait(timeout=30) == 1, w.err()[-3000:]
    assert time.monotonic() - start < 20
    last = w.err().strip().splitlines()[-1]
    assert last.startswith(f"uavrelay: error: scheduler: cannot reach the Dask scheduler at "
                           f"{address} within 3 s"), last


def test_scheduler_on_a_port_in_use_fails_naming_the_port(commands):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        sched = commands(cli("scheduler", "--port", str(port)), "scheduler")
        assert sched.proc.wait(timeout=30) == 1, sched.err()[-3000:]
    last = sched.err().strip().splitlines()[-1]
    assert last == (f"uavrelay: error: port: {port} on 127.0.0.1 is in use (another "
                    f"scheduler?); give another with --port, or 0 for any free port"), last


@pytest.mark.parametrize("args, message", [
    (["worker", "nonsense"], "scheduler: 'nonsense' is not an address like tcp://HOST:PORT"),
    (["worker", "tls://h:1"], "scheduler: 'tls://h:1' is not a tcp:// address"),
    (["worker", "tcp://h:0"], "scheduler: 'tcp://h:0' is not an address like tcp://HOST:PORT"),
    (["worker", "tcp://h:1", "--nworkers", "0"], "nworkers: must be an integer >= 1, got 0"),
    (["worker", "tcp://h:1", "--memory-limit", "4XB"], "memory_limit: cannot read '4XB'"),
    (["worker", "tcp://h:1", "--memory-limit", "0", "--memory-terminate", "0.9"],
     "memory_terminate: 0.9 needs a memory limit"),
    (["worker", "tcp://h:1", "--memory-terminate", "1.5"],
     "memory_terminate: must be a fraction in (0, 1]"),
    (["worker", "tcp://h:1", "--death-timeout", "0"], "death_timeout: must be a number"),
    (["scheduler", "--port", "65536"], "argument --port: 65536 is out of range [0, 65535]"),
    (["scheduler", "--host", "10.255.255.254", "--port", "0"],
     "host: cannot listen on 10.255.255.254:0"),
    (["worker", "tcp://127.0.0.1:1", "--nworkers", "1", "--death-timeout", "5", "--host",
      "10.255.255.254"], "host: the workers cannot listen on 10.255.255.254"),
])
def test_bad_cluster_arguments(args, message, capsys):
    import dask
    import distributed  # noqa: F401 (its configuration)

    from uavrelay import cli as uavrelay_cli

    env = {k: os.environ.get(k) for k in cluster.WORKER_ENVIRONMENT}
    config = copy.deepcopy(dask.config.get("distributed"))
    status = uavrelay_cli.main(args)
    err = capsys.readouterr().err
    assert message in err, err
    assert status == (1 if "cannot listen" in message else 2), err
    # The settings of the cluster commands do not outlive them.
    assert {k: os.environ.get(k) for k in cluster.WORKER_ENVIRONMENT} == env
    assert dask.config.get("distributed") == config


def test_memory_limit_forms():
    total = 8 * 2 ** 30
    assert cluster.resolve_memory_limit(None, 2, total) == total // 2
    assert cluster.resolve_memory_limit("auto", 4, total) == total // 4
    assert cluster.resolve_memory_limit("0", 2, total) is None
    assert cluster.resolve_memory_limit("none", 2, total) is None
    assert cluster.resolve_memory_limit("0.25", 2, total) == total // 4
    assert cluster.resolve_memory_limit("3GiB", 2, total) == 3 * 2 ** 30
    assert cluster.resolve_memory_limit("1000000", 2, total) == 10 ** 6
    for bad in ("-1", "4XB", "", "1.5.2", "GB", "0.0"):
        with pytest.raises(ValueError, match="memory_limit: cannot read"):
            cluster.resolve_memory_limit(bad, 2, total)
    assert cluster.parse_address("127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert cluster.parse_address(" tcp://[::1]:9 ") == "tcp://[::1]:9"
