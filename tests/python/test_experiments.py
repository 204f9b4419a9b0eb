"""Experiment sweeps on Dask: LocalCluster, a real dask-scheduler and dask-worker, resume,
skip, failures, the CLI, and bad input rejected before any work with nothing touched."""
import json
import os
import shutil
import socket
import subprocess
import sys
import time

import pandas as pd
import pytest

import uavrelay
from uavrelay import cli, experiments
from uavrelay.experiments import layout
from training_config import TINY, quick_yaml, set_args

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

EPISODES = 3
VARIANTS = ["td3", "etd3-no_per"]


def sweep(repo_root, out, **kwargs):
    args = dict(algos=VARIANTS, seeds=[0, 1], episodes=EPISODES, out=out, overrides=TINY,
                progress=False)
    args.update(kwargs)
    return experiments.run(quick_yaml(repo_root), **args)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def snapshot(folder):
    """Every file under folder with its bytes and modification time."""
    result = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                result[path] = (f.read(), os.stat(path).st_mtime_ns)
    return result


def episodes_without_wall_time(folder):
    return pd.read_csv(os.path.join(folder, "episodes.csv")).drop(columns=["wall_time_s"])


def processes_in_sessions(sids):
    import psutil

    found = []
    for p in psutil.process_iter():
        try:
            if os.getsid(p.pid) in sids:
                found.append(p.pid)
        except (ProcessLookupError, PermissionError, psutil.Error):
            pass
    return found


def stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """A dask-scheduler and a dask-worker (2 processes, 1 thread each) on 127.0.0.1."""
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    env = dict(os.environ)
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root, os.path.dirname(os.path.abspath(__file__)), env.get("PYTHONPATH", "")])
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", str(port), "--no-dashboard"], env=env, start_new_session=True,
            stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT))
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2",
             "--nthreads", "1", "--no-dashboard", "--memory-limit", "0", "--local-directory",
             str(logs), "--death-timeout", "30"], env=env, start_new_session=True,
            stdout=open(logs / "worker.log", "w"), stderr=subprocess.STDOUT))
        client = Client(address, timeout=30, set_as_default=False)
        try:
            client.wait_for_workers(2, timeout=60)
        finally:
            client.close()
        yield address
    finally:
        for proc in reversed(procs):  # workers first, then the scheduler
            stop(proc)
        sids = {p.pid for p in procs}
        deadline = time.monotonic() + 20
        while processes_in_sessions(sids) and time.monotonic() < deadline:
            time.sleep(0.2)
        left = processes_in_sessions(sids)
        for pid in left:  # only processes of the sessions started above
            os.kill(pid, 9)
        assert not left, f"Dask processes left behind: {left}"


def test_local_cluster_sweep_then_skip(tmp_path, repo_root, capsys):
    import psutil

    out = tmp_path / "exp"
    df = sweep(repo_root, out, workers=2, progress="lines")
    err = capsys.readouterr().err
    assert list(df.columns) == list(experiments.SUMMARY_COLUMNS)
    assert df[["variant", "seed"]].values.tolist() == [["td3", 0], ["td3", 1],
                                                       ["etd3-no_per", 0], ["etd3-no_per", 1]]
    assert (df["status"] == "done").all(), df
    assert (df["episodes"] == EPISODES).all() and df["error"].isna().all()
    assert df.attrs["failed"] == 0
    assert "4 runs (2 variants x 2 seeds, 3 episodes), 0 finished already, 4 to run on a " \
           "local cluster of 2 worker processes" in err
    assert "run 4/4 done: " in err and "done: td3 seed 0 (" in err
    # The LocalCluster's worker processes are gone (multiprocessing's resource
    # tracker, started by the first spawned process, stays until this one exits).

    def children():
        return [p for p in psutil.Process().children(recursive=True)
                if "multiprocessing.resource_tracker" not in " ".join(p.cmdline())]

    deadline = time.monotonic() + 10
    while children() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert children() == []

    doc = json.loads((out / "experiment.json").read_text())
    assert doc["format"] == "uavrelay-experiment" and doc["format_version"] == 1
    assert doc["library_version"] == uavrelay.__version__ and doc["episodes"] == EPISODES
    assert doc["seeds"] == [0, 1]
    assert doc["variants"] == [
        {"name": "td3", "algorithm": "td3", "overrides": {}},
        {"name": "etd3-no_per", "algorithm": "etd3", "overrides": {"agent.etd3.per": False}}]
    assert doc["config_yaml"] == uavrelay.load_config(quick_yaml(repo_root),
                                                      overrides=TINY).to_yaml()
    assert doc["created"] and doc["updated"]
    for variant, algorithm in (("td3", "td3"), ("etd3-no_per", "etd3")):
        for seed in (0, 1):
            folder = out / "runs" / variant / f"seed-{seed}"
            assert {"run.json", "episodes.csv", "checkpoint.bin", "status.json"} <= set(
                os.listdir(folder))
            status = json.loads((folder / "status.json").read_text())
            assert {k: status[k] for k in ("status", "variant", "algorithm", "seed",
                                           "episodes", "error")} == {
                "status": "done", "variant": variant, "algorithm": algorithm, "seed": seed,
                "episodes": EPISODES, "error": None}
            assert status["wall_time_s"] > 0
            run = json.loads((folder / "run.json").read_text())
            assert run["algorithm"] == algorithm and run["seed"] == seed
            # The workers inherit the BLAS kernels of this process's environment.
            assert status["blas_core"] == run["blas_core"] == uavrelay.blas_core()
            assert run["agent"]["per"] is (variant == "etd3")
            assert len(uavrelay.read_history(folder)) == EPISODES
            # Two worker processes at once give what one run in this process gives.
            _, overrides = layout.VARIANTS[variant]
            serial = uavrelay.train(quick_yaml(repo_root), algo=algorithm, seed=seed,
                                    episodes=EPISODES, progress=False,
                                    overrides={**TINY, **(overrides or {})})
            pd.testing.assert_frame_equal(uavrelay.read_history(folder).drop(
                                              columns=["wall_time_s"]),
                                          serial.drop(columns=["wall_time_s"]),
                                          check_exact=True, check_dtype=False)
    from uavrelay import analysis
    assert analysis.list_runs(out)["blas_core"].tolist() == [uavrelay.blas_core()] * 4

    # Again: everything is skipped, no cluster is started and nothing is rewritten.
    before = snapshot(out)
    start = time.monotonic()
    again = sweep(repo_root, out, workers=2, progress="lines")
    assert time.monotonic() - start < 3
    assert (again["status"] == "skipped").all()
    assert again["episodes"].tolist() == [EPISODES] * 4
    assert "4 finished already" in capsys.readouterr().err
    assert snapshot(out) == before


def test_scheduler_sweep_resumes_and_extends(tmp_path, repo_root, scheduler):
    out = tmp_path / "exp"
    df = sweep(repo_root, out, scheduler=scheduler)
    assert (df["status"] == "done").all(), df
    reference = {(v, s): episodes_without_wall_time(layout.run_dir(out, v, s))
                 for v in VARIANTS for s in (0, 1)}

    # An interrupted run: a checkpoint after 2 of the 3 episodes, no status.json.
    interrupted = layout.run_dir(out, "etd3-no_per", 1)
    shutil.rmtree(interrupted)
    config = uavrelay.load_config(quick_yaml(repo_root), overrides=TINY)
    uavrelay.train(config, algo="etd3", seed=1, episodes=2, out=interrupted, progress=False,
                   overrides={"agent.etd3.per": False})
    assert not os.path.exists(os.path.join(interrupted, "status.json"))
    # A run without checkpoint or status (episodes.csv left over): starts fresh.
    fresh = layout.run_dir(out, "td3", 0)
    os.unlink(os.path.join(fresh, "checkpoint.bin"))
    os.unlink(os.path.join(fresh, "status.json"))
    # A done status but fewer episodes in episodes.csv than the experiment's: unfinished.
    short = layout.run_dir(out, "td3", 1)
    rows = open(os.path.join(short, "episodes.csv")).read().splitlines()
    with open(os.path.join(short, "episodes.csv"), "w") as f:
        f.write("\n".join(rows[:-1]) + "\n")
    untouched = snapshot(layout.run_dir(out, "etd3-no_per", 0))

    again = sweep(repo_root, out, scheduler=scheduler).set_index(["variant", "seed"])
    assert again.loc[("etd3-no_per", 0), "status"] == "skipped"
    assert snapshot(layout.run_dir(out, "etd3-no_per", 0)) == untouched
    for key in (("etd3-no_per", 1), ("td3", 0), ("td3", 1)):
        assert again.loc[key, "status"] == "done"
    assert again.loc[("etd3-no_per", 1), "resumed"]
    assert not again.loc[("td3", 0), "resumed"]
    assert json.loads(open(os.path.join(interrupted, "status.json")).read())["resumed_from"] == 2
    for key, expected in reference.items():
        pd.testing.assert_frame_equal(episodes_without_wall_time(layout.run_dir(out, *key)),
                                      expected, check_exact=True)

    # More seeds and another variant extend experiment.json; only the new runs train.
    created = json.loads((out / "experiment.json").read_text())["created"]
    more = sweep(repo_root, out, scheduler=scheduler, algos=["td3", "etd3-no_per", "etd3"],
                 seeds="0-2")
    assert sorted(more[more["status"] == "done"][["variant", "seed"]].values.tolist()) == [
        ["etd3", 0], ["etd3", 1], ["etd3", 2], ["etd3-no_per", 2], ["td3", 2]]
    doc = json.loads((out / "experiment.json").read_text())
    assert [v["name"] for v in doc["variants"]] == ["td3", "etd3-no_per", "etd3"]
    assert doc["seeds"] == [0, 1, 2] and doc["created"] == created


def test_cli_failure_reported_sweep_goes_on(tmp_path, repo_root, scheduler, capsys):
    out = tmp_path / "exp"
    args = ["experiment", "--config", quick_yaml(repo_root), *set_args(TINY), "--algos",
            "td3", "--seeds", "0-1", "--episodes", str(EPISODES), "--out", str(out),
            "--scheduler", scheduler, "--progress", "lines"]
    # A damaged checkpoint makes seed 1 fail; seed 0 trains.
    bad = layout.run_dir(out, "td3", 1)
    os.makedirs(out)
    layout.write_json_atomic(out / "experiment.json", layout.new_experiment(
        uavrelay.load_config(quick_yaml(repo_root), overrides=TINY).to_yaml(), EPISODES,
        ["td3"], [0, 1], uavrelay.__version__))
    os.makedirs(bad)
    with open(os.path.join(bad, "checkpoint.bin"), "wb") as f:
        f.write(b"not a checkpoint")
    assert cli.main(args) == 1
    captured = capsys.readouterr()
    assert "run 1/2 done: td3 seed 0" in captured.err or "run 2/2 done: td3 seed 0" in \
        captured.err
    assert "failed: td3 seed 1 (" in captured.err and "checkpoint.bin" in captured.err
    assert "2 runs: 1 done, 1 failed, 0 skipped" in captured.out
    assert "failed: td3 seed 1: Error: " in captured.out
    status = json.loads(open(os.path.join(bad, "status.json")).read())
    assert status["status"] == "failed" and "checkpoint.bin" in status["error"]
    assert len(uavrelay.read_history(layout.run_dir(out, "td3", 0))) == EPISODES

    # Repaired, the same command (in a process of its own) retries only the failed run.
    os.unlink(os.path.join(bad, "checkpoint.bin"))
    r = subprocess.run([sys.executable, "-m", "uavrelay", *args], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "2 runs: 1 done, 0 failed, 1 skipped" in r.stdout
    assert json.loads(open(os.path.join(bad, "status.json")).read())["status"] == "done"


def test_help(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["experiment", "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    for option in ("--algos", "--seeds", "--episodes", "--out", "--workers", "--scheduler",
                   "--set", "ablations", "0-4,9"):
        assert option in text, option


def test_worker_that_cannot_see_the_folder(tmp_path):
    status = experiments.run_task({"out": str(tmp_path / "elsewhere"), "run_dir": str(
        tmp_path / "elsewhere" / "runs" / "td3" / "seed-0"), "variant": "td3",
        "algorithm": "td3", "seed": 0, "episodes": 1, "config_yaml": "", "overrides": {}})
    assert status["status"] == "failed" and "cannot see" in status["error"]
    assert "experiment.json" in status["error"] and not (tmp_path / "elsewhere").exists()


@pytest.mark.parametrize("seeds, expected", [
    ("0-4", [0, 1, 2, 3, 4]), ("0,3,7", [0, 3, 7]), ("0-2,9", [0, 1, 2, 9]), ("5", [5]),
    (" 1 - 2 , 2", [1, 2]), (range(3), [0, 1, 2]), (4, [4]), ([2, 0], [2, 0])])
def test_seed_forms(seeds, expected):
    assert layout.parse_seeds(seeds) == expected


def test_variant_names():
    assert layout.parse_variants("td3, etd3") == ["td3", "etd3"]
    assert layout.parse_variants(["etd3", "ablations", "etd3-no_per"]) == [
        "etd3", "etd3-no_stack", "etd3-no_per", "etd3-no_huber", "etd3-no_decay"]
    assert layout.variant_spec("etd3-no_stack") == {
        "name": "etd3-no_stack", "algorithm": "etd3",
        "overrides": {"agent.etd3.observation": "pca"}}
    assert layout.VARIANTS["etd3-no_huber"][1] == {"agent.etd3.huber": False}
    assert layout.VARIANTS["etd3-no_decay"][1] == {"agent.etd3.noise_decay": 1.0}


def _planned_experiment(out, repo_root):
    """An experiment folder with seed 0 planned and no runs yet (no cluster needed)."""
    os.makedirs(out)
    yaml = uavrelay.load_config(quick_yaml(repo_root), overrides=TINY).to_yaml()
    layout.write_json_atomic(out / "experiment.json",
                             layout.new_experiment(yaml, EPISODES, VARIANTS, [0],
                                                   uavrelay.__version__))
    os.makedirs(out / "runs" / "td3" / "seed-0")
    (out / "runs" / "td3" / "seed-0" / "episodes.csv").write_text("episode\n1\n")


def _bad_sweep_cases(unreachable, not_empty, a_file):
    """(sweep keyword arguments, exception, part of its message) for bad input."""
    return [
        (dict(seeds="0-x"), ValueError, "seeds: cannot read '0-x'; expected '0-99'"),
        (dict(seeds="0-2,a"), ValueError, "cannot read 'a' in '0-2,a'"),
        (dict(seeds="5-2"), ValueError, "range '5-2' ends before it starts"),
        (dict(seeds="-1"), ValueError, "seeds >= 0"),
        (dict(seeds=[0, -1]), ValueError, "-1 in [0, -1] is negative"),
        (dict(seeds=[0.5]), ValueError, "0.5 in [0.5] is not an integer"),
        (dict(seeds=""), ValueError, "seeds: cannot read ''"),
        (dict(algos="td3,ddpg"), ValueError, "unknown algorithm or variant 'ddpg'"),
        (dict(algos="etd3-no-per"), ValueError, "(did you mean etd3-no_per?); valid names: "
                                                "td3, td3_pca, etd3, etd3-no_stack"),
        (dict(algos=[]), ValueError, "algos: no algorithm given"),
        (dict(episodes=0), ValueError, "episodes: must be an integer >= 1, got 0"),
        (dict(workers=0), ValueError, "workers: must be an integer >= 1, got 0"),
        (dict(workers=2, scheduler=unreachable), ValueError, "not both"),
        (dict(scheduler=unreachable), uavrelay.Error,
         f"cannot reach the Dask scheduler at {unreachable} within 1 s"),
        (dict(scheduler="nonsense"), ValueError, "'nonsense' is not a scheduler address"),
        (dict(overrides={**TINY, "agent.actr_lr": 1}), ValueError, "agent.actr_lr"),
        (dict(overrides={**TINY, "env.grid.cells": 9}), ValueError,
         "the resolved configuration differs from the one in experiment.json at line 6: "
         "'cells: 8' there, 'cells: 9' here"),
        (dict(episodes=4), ValueError, "episodes is 4 here and 3 in experiment.json"),
        (dict(out=not_empty), ValueError, "is not empty and holds no experiment.json"),
        (dict(out=a_file), ValueError, "exists and is not a directory"),
        (dict(out=None), ValueError, "out: the experiment folder is required"),
        (dict(progress="fancy"), ValueError, "progress: must be"),
    ]


def _check_cli_bad_input(repo_root, tmp_path, unreachable, capsys):
    """The CLI: one line on stderr, exit 2 for bad input, 1 for an unreachable scheduler."""
    base = ["experiment", "--config", quick_yaml(repo_root), *set_args(TINY), "--out",
            str(tmp_path / "new")]
    for extra, code, message in [
            (["--seeds", "0-4,x"], 2, "seeds: cannot read 'x' in '0-4,x'"),
            (["--algos", "td3,etd4"], 2, "did you mean etd3?"),
            (["--workers", "2", "--scheduler", unreachable], 2, "not allowed with"),
            (["--scheduler", unreachable], 1, f"cannot reach the Dask scheduler at "
                                              f"{unreachable}")]:
        assert cli.main(base + extra) == code, extra
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (extra, lines)
    assert not (tmp_path / "new").exists()


def test_bad_input_changes_nothing(tmp_path, repo_root, monkeypatch, capsys):
    # An existing experiment (no cluster needed: a planned seed without runs yet).
    out = tmp_path / "exp"
    _planned_experiment(out, repo_root)
    before = snapshot(out)
    not_empty = tmp_path / "other"
    os.makedirs(not_empty)
    (not_empty / "notes.txt").write_text("keep me")
    a_file = tmp_path / "file"
    a_file.write_text("x")
    monkeypatch.setattr(experiments.runner, "SCHEDULER_TIMEOUT_S", 1)
    unreachable = f"tcp://127.0.0.1:{free_port()}"

    for kwargs, error, message in _bad_sweep_cases(unreachable, not_empty, a_file):
        args = dict(out=out, seeds=[0, 1], workers=1, scheduler=None)
        if "scheduler" in kwargs and "workers" not in kwargs:
            args["workers"] = None
        args.update(kwargs)
        start = time.monotonic()
        with pytest.raises(error) as e:
            sweep(repo_root, **args)
        assert message in str(e.value), (kwargs, str(e.value))
        assert time.monotonic() - start < 5, kwargs
        assert snapshot(out) == before, kwargs
    assert os.listdir(not_empty) == ["notes.txt"] and a_file.read_text() == "x"

    # Another definition of a variant in experiment.json.
    doc = json.loads((out / "experiment.json").read_text())
    doc["variants"][1]["overrides"] = {"agent.etd3.per": True}
    layout.write_json_atomic(out / "experiment.json", doc)
    before = snapshot(out)
    with pytest.raises(ValueError, match="variant 'etd3-no_per' is etd3 with overrides "
                                         r"\{'agent.etd3.per': True\} in experiment.json"):
        sweep(repo_root, out, workers=1)
    assert snapshot(out) == before
    # An unreadable experiment.json: uavrelay.Error naming it, left as it is.
    (out / "experiment.json").write_text("{")
    with pytest.raises(uavrelay.Error, match="experiment.json: not a valid experiment.json"):
        sweep(repo_root, out, workers=1)
    assert (out / "experiment.json").read_text() == "{"

    _check_cli_bad_input(repo_root, tmp_path, unreachable, capsys)


def test_reuse_copies_only_identically_trained_runs(tmp_path, repo_root, capsys):
    first = tmp_path / "first"
    sweep(repo_root, first, algos=["td3", "etd3"], seeds=[0], workers=1)

    # Another E-TD3 actor rate: TD3's run reads none of it and is copied, E-TD3's trains.
    second = tmp_path / "second"
    other = {**TINY, "agent.etd3.actor_lr": 1e-3}
    args = ["experiment", "--config", quick_yaml(repo_root), *set_args(other), "--algos",
            "td3,etd3", "--seeds", "0", "--episodes", str(EPISODES), "--out", str(second),
            "--workers", "1", "--progress", "lines", "--reuse", str(first)]
    assert cli.main(args) == 0
    captured = capsys.readouterr()
    assert "0 finished already, 1 reused from " + str(first) in captured.err
    assert "2 runs: 1 done, 0 failed, 0 skipped (finished before), 1 reused" in captured.out
    copied, source = layout.run_dir(second, "td3", 0), layout.run_dir(first, "td3", 0)
    for name in ("episodes.csv", "run.json"):
        assert open(os.path.join(copied, name), "rb").read() == \
            open(os.path.join(source, name), "rb").read()
    assert not os.path.exists(os.path.join(copied, "checkpoint.bin"))
    status = layout.read_status(copied)
    assert status["status"] == "done" and status["reused_from"] == str(source)
    trained = layout.run_dir(second, "etd3", 0)
    assert "reused_from" not in layout.read_status(trained)
    assert json.loads(open(os.path.join(trained, "run.json")).read())["agent"]["actor_lr"] == 1e-3
    # The copy is what training it here would have given.
    fresh = uavrelay.train(quick_yaml(repo_root), algo="td3", seed=0, episodes=EPISODES,
                           progress=False, overrides=other)
    pd.testing.assert_frame_equal(uavrelay.read_history(copied).drop(columns=["wall_time_s"]),
                                  fresh.drop(columns=["wall_time_s"]), check_dtype=False)
    # Run again: both are finished now and skipped.
    again = experiments.run(quick_yaml(repo_root), algos=["td3", "etd3"], seeds=[0],
                            episodes=EPISODES, out=second, overrides=other, progress=False,
                            reuse=[first])
    assert (again["status"] == "skipped").all()

    # A key every run reads (the batch), another episode count or another seed: nothing fits.
    for overrides, episodes, seeds in [({**TINY, "agent.batch_size": 8}, EPISODES, [0]),
                                       (TINY, EPISODES + 1, [0]), (TINY, EPISODES, [1])]:
        out = tmp_path / f"none-{episodes}-{overrides['agent.batch_size']}-{seeds[0]}"
        df = experiments.run(quick_yaml(repo_root), algos=["td3"], seeds=seeds,
                             episodes=episodes, out=out, overrides=overrides, workers=1,
                             progress=False, reuse=str(first))
        assert df["status"].tolist() == ["done"], (overrides, episodes, seeds)

    # A run another library version trained is not taken over.
    older = tmp_path / "older"
    shutil.copytree(first, older)
    run_json = layout.run_dir(older, "td3", 0) + "/run.json"
    doc = json.loads(open(run_json).read())
    doc["library_version"] = "0.0.0"
    open(run_json, "w").write(json.dumps(doc))
    df = experiments.run(quick_yaml(repo_root), algos=["td3"], seeds=[0], episodes=EPISODES,
                         out=tmp_path / "from-older", overrides=TINY, workers=1,
                         progress=False, reuse=[older])
    assert df["status"].tolist() == ["done"]

    # Folders that are not experiments are refused before any work.
    for bad, message in [(tmp_path / "missing", "is not an experiment folder"),
                         (second, "is the experiment folder itself")]:
        with pytest.raises(ValueError, match=f"reuse: .*{message}"):
            experiments.run(quick_yaml(repo_root), algos=["td3"], seeds=[5], episodes=EPISODES,
                            out=second, overrides=other, progress=False, reuse=[bad])
    assert not os.path.exists(layout.run_dir(second, "td3", 5))
