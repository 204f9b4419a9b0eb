"""uavrelay.train: history, run folder, resume, bad checkpoints, NaN, GIL."""
import json
import os
import platform
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pandas as pd
import pytest

import uavrelay
from training_config import TINY, quick_yaml

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


def tiny_train(repo_root, out=None, algo="etd3", episodes=3, seed=0, overrides=None, **kw):
    return uavrelay.train(quick_yaml(repo_root), algo=algo, seed=seed, episodes=episodes,
                          out=out, progress=kw.pop("progress", False),
                          overrides={**TINY, **(overrides or {})}, **kw)


@pytest.mark.parametrize("algo", ["td3", "td3_pca", "etd3"])
def test_each_algorithm_trains_and_writes_its_run_folder(tmp_path, repo_root, algo):
    out = tmp_path / algo
    df = tiny_train(repo_root, out, algo=algo, episodes=3)
    assert list(df.columns) == uavrelay.episode_columns()
    assert len(df) == 3
    assert df["episode"].tolist() == [1, 2, 3]
    assert df["steps"].tolist() == [10, 10, 10]
    assert df["total_steps"].tolist() == [10, 20, 30]
    assert df["episode"].dtype == np.int64
    # Updates start after the 20 warm-up steps: none in episodes 1-2.
    assert df["updates"].tolist() == [0, 0, 10]
    assert df["critic_loss"].iloc[:2].isna().all() and np.isfinite(df["critic_loss"].iloc[2])
    assert df["eval_return"].isna().tolist() == [True, False, True]
    assert np.isfinite(df["return"]).all()
    assert df.attrs["algorithm"] == algo and df.attrs["seed"] == 0
    if algo == "etd3":  # exploration noise decays per episode
        assert df["sigma"].iloc[2] < df["sigma"].iloc[0]
    else:
        assert df["sigma"].nunique() == 1

    files = {p.name for p in out.iterdir()}
    assert {"episodes.csv", "run.json", "checkpoint.bin"} <= files
    csv = pd.read_csv(out / "episodes.csv")
    assert list(csv.columns) == list(df.columns)
    pd.testing.assert_frame_equal(csv, df, check_exact=False, rtol=1e-8, check_dtype=False)  # %.9g
    run = json.loads((out / "run.json").read_text())
    assert run["algorithm"] == algo
    assert run["seed"] == 0
    assert run["library_version"] == uavrelay.__version__
    assert run["blas_core"] == uavrelay.blas_core() != ""
    assert run["config"]["env"]["grid"]["cells"] == 8
    assert run["config"]["env"]["observation"]["mode"] == {
        "td3": "raw", "td3_pca": "pca", "etd3": "pca_stack"}[algo]
    info = uavrelay.checkpoint_info(out)
    assert (info["algorithm"], info["seed"], info["episodes_done"]) == (algo, 0, 3)
    assert info["total_steps"] == 30


def test_blas_core_names_the_kernels_openblas_was_told_to_use(tmp_path):
    # OPENBLAS_CORETYPE picks the kernels at load time; Nehalem's (SSE4.2)
    # run on any x86-64 CPU this project builds for.
    if not uavrelay.blas_core() or platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("no OpenBLAS in this process, or not x86-64")
    code = "import uavrelay; print(uavrelay.blas_core())"
    env = {**os.environ, "OPENBLAS_CORETYPE": "Nehalem"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=tmp_path)
    assert out.stdout.strip() == "Nehalem"


def _fresh_python(code):
    """The last line a fresh interpreter prints running ``code`` (this process's
    allocators are tuned by the tests before, so the check needs its own)."""
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def _can_tune():
    """Whether TuneAllocator can tune this process: not with UAVRELAY_MALLOC=default, and
    not under AddressSanitizer's allocator (make test-asan-python preloads libasan), where
    mallopt fails and the library keeps the sanitizer's allocator (rl/runtime.hpp)."""
    return (os.environ.get("UAVRELAY_MALLOC") != "default"
            and "libasan" not in os.environ.get("LD_PRELOAD", ""))


@pytest.mark.parametrize("tune", [False, True])
def test_the_trainer_tunes_the_allocator_unless_train_options_say_not(repo_root, tune):
    overrides = {**TINY, "train.tune_allocator": tune}
    tuned = _fresh_python(f"""
        import uavrelay
        from uavrelay._rl_loader import rl
        uavrelay.train({quick_yaml(repo_root)!r}, algo="td3", episodes=1, progress=False,
                       overrides={overrides!r})
        print(rl().allocator_tuned())
    """)
    assert tuned == str(tune and _can_tune())


def test_tune_allocator_is_explicit_and_loads_the_agents_lazily():
    assert _fresh_python("""
        import sys
        import uavrelay
        before = "uavrelay._rl" in sys.modules
        from uavrelay._rl_loader import rl
        untouched = not rl().allocator_tuned()
        print(before, untouched, uavrelay.tune_allocator(), rl().allocator_tuned())
    """) == ("False True True True" if _can_tune() else "False True False False")


def test_without_out_nothing_is_written_and_seeds_differ(tmp_path, repo_root, monkeypatch):
    monkeypatch.chdir(tmp_path)
    a = tiny_train(repo_root, None, algo="td3", episodes=2, seed=1)
    b = tiny_train(repo_root, None, algo="td3", episodes=2, seed=1)
    c = tiny_train(repo_root, None, algo="td3", episodes=2, seed=2)
    assert not list(tmp_path.iterdir())
    assert a.attrs["out"] is None
    cols = [c for c in a.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(a[cols], b[cols])
    assert not np.allclose(a["return"], c["return"])


def test_config_forms_and_seed_none(repo_root):
    cfg = uavrelay.load_config(quick_yaml(repo_root), overrides={**TINY, "seed": 5})
    a = uavrelay.train(cfg, algo="td3", seed=None, episodes=1, progress=False)
    b = uavrelay.train(cfg.to_dict(), algo="td3", seed=5, episodes=1, progress=False)
    assert a.attrs["seed"] == 5
    assert a["return"].tolist() == b["return"].tolist()


def test_agent_defaults_and_options(repo_root):
    d = uavrelay.agent_defaults("etd3")
    assert set(d) == set(uavrelay._core.agent_option_keys()) | {"algorithm"}
    assert d["algorithm"] == "etd3" and d["observation"] == "pca_stack"
    assert d["per"] is True and d["huber"] is True and d["noise_decay"] == pytest.approx(0.99)
    assert d["actor_lr"] == pytest.approx(3e-4) and d["critic_lr"] == pytest.approx(3e-4)
    assert d["batch_size"] == 256 and d["preactivation_penalty"] == pytest.approx(0.1)
    assert d["warmup_hold_steps"] == 10
    assert (d["warmup_start"], d["reward_shaping"]) == ("random", "none")
    assert d["dense"] == [512, 256, 256]
    t = uavrelay.agent_defaults("td3")
    assert (t["observation"], t["per"], t["gamma"]) == ("raw", False, pytest.approx(0.99))
    o = uavrelay.agent_options(quick_yaml(repo_root), "td3_pca",
                               overrides={"agent.dense": [8], "agent.td3_pca.gamma": 0.5,
                                          "agent.etd3.gamma": 0.1})
    assert o["dense"] == [8] and o["gamma"] == 0.5 and o["algorithm"] == "td3_pca"
    assert uavrelay.train_options(overrides={"train.eval_every": 3})["eval_every"] == 3
    assert uavrelay.ALGORITHMS == ("td3", "td3_pca", "etd3")
    with pytest.raises(ValueError, match="ddpg"):
        uavrelay.agent_defaults("ddpg")
    with pytest.raises(ValueError, match=r"agent\.actr_lr: unknown key \(did you mean "
                                         r"agent\.actor_lr\?\)"):
        uavrelay.agent_options(overrides={"agent.actr_lr": 1e-3})
    with pytest.raises(ValueError, match="agent.batch_size"):
        uavrelay.agent_options(overrides={"agent.batch_size": 0})
    assert uavrelay.agent_options(overrides={"agent.warmup_hold_steps": 10}
                                  )["warmup_hold_steps"] == 10
    with pytest.raises(ValueError, match=r"agent\.warmup_hold_steps: must be >= 1, got 0"):
        uavrelay.agent_options(overrides={"agent.warmup_hold_steps": 0})
    assert uavrelay.agent_options(overrides={"agent.warmup_start": "random"}
                                  )["warmup_start"] == "random"
    with pytest.raises(ValueError, match=r"agent\.warmup_start: must be one of env, random, mixed, "
                                         r"got 'corner'"):
        uavrelay.agent_options(overrides={"agent.warmup_start": "corner"})
    assert uavrelay.agent_options(overrides={"agent.reward_shaping": "potential"}
                                  )["reward_shaping"] == "potential"
    with pytest.raises(ValueError, match=r"agent\.reward_shaping: potential needs "
                                         r"agent\.gamma < 1, got gamma 1"):
        uavrelay.agent_options(overrides={"agent.reward_shaping": "potential", "agent.gamma": 1.0})


@pytest.mark.parametrize("kwargs, error, message", [
    ({"algo": "ddpg"}, ValueError, "algo: must be one of td3, td3_pca, etd3, got 'ddpg'"),
    ({"episodes": 0}, ValueError, "episodes: must be an integer >= 1, got 0"),
    ({"episodes": 2.5}, ValueError, "episodes"),
    ({"seed": -1}, ValueError, "seed"),
    ({"resume": True}, ValueError, "resume: needs out"),
    ({"progress": "fancy"}, ValueError, "progress"),
    ({"overrides": {"train.eval_evry": 1}}, ValueError, "train.eval_evry"),
    ({"overrides": {"agent.critic_lr": -1}}, ValueError, "agent.critic_lr: must be > 0"),
    ({"config": 42}, TypeError, "config"),
])
def test_bad_arguments(repo_root, kwargs, error, message):
    args = {"config": quick_yaml(repo_root), "episodes": 1, "progress": False,
            "overrides": TINY}
    extra = dict(kwargs)
    if "overrides" in extra:
        extra["overrides"] = {**TINY, **extra["overrides"]}
    with pytest.raises(error, match=message.replace(".", r"\.").replace("(", r"\(")):
        uavrelay.train(**{**args, **extra})


def test_resume_equals_an_uninterrupted_run(tmp_path, repo_root):
    whole = tiny_train(repo_root, tmp_path / "whole", episodes=4)
    first = tiny_train(repo_root, tmp_path / "split", episodes=2)
    assert len(first) == 2
    resumed = tiny_train(repo_root, tmp_path / "split", episodes=4, resume=True)
    cols = [c for c in whole.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(resumed[cols], whole[cols], check_exact=True)
    assert resumed["wall_time_s"].is_monotonic_increasing
    pd.testing.assert_frame_equal(uavrelay.read_history(tmp_path / "split")[cols],
                                  uavrelay.read_history(tmp_path / "whole")[cols],
                                  check_exact=True)
    a = uavrelay.Agent.load(tmp_path / "whole")
    b = uavrelay.Agent.load(tmp_path / "split")
    obs, _ = a.make_env().reset(seed=9)
    np.testing.assert_array_equal(a.act(obs), b.act(obs))


def test_resume_needs_the_same_run(tmp_path, repo_root):
    out = tmp_path / "run"
    tiny_train(repo_root, out, algo="td3", episodes=1)
    with pytest.raises(uavrelay.Error, match="already holds"):
        tiny_train(repo_root, out, algo="td3", episodes=2)
    for change in ({"overrides": {"env.users.count": 4}}, {"algo": "td3_pca"}, {"seed": 1},
                   {"overrides": {"agent.critic_lr": 1e-4}}):
        kwargs = {"algo": "td3", "episodes": 2, **change}
        with pytest.raises(uavrelay.Error) as e:
            tiny_train(repo_root, out, resume=True, **kwargs)
        assert str(out) in str(e.value)
    with pytest.raises(uavrelay.Error, match="nothing to resume"):
        tiny_train(repo_root, tmp_path / "empty", algo="td3", episodes=2, resume=True)
    # The failed attempts left the run as it was.
    assert uavrelay.checkpoint_info(out)["episodes_done"] == 1
    assert len(tiny_train(repo_root, out, algo="td3", episodes=2, resume=True)) == 2


def test_corrupt_truncated_and_foreign_checkpoints(tmp_path, repo_root):
    out = tmp_path / "run"
    tiny_train(repo_root, out, algo="td3_pca", episodes=1)
    good = (out / "checkpoint.bin").read_bytes()
    corrupt = bytearray(good)
    corrupt[len(good) // 2] ^= 0xFF
    cases = {"corrupt.bin": bytes(corrupt), "truncated.bin": good[: len(good) // 3],
             "foreign.bin": (out / "run.json").read_bytes(), "empty.bin": b""}
    for name, data in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        for load in (uavrelay.Agent.load, uavrelay.checkpoint_info):
            with pytest.raises(uavrelay.Error) as e:
                load(path)
            assert str(path) in str(e.value), (name, str(e.value))
    with pytest.raises(uavrelay.Error, match="missing.bin"):
        uavrelay.Agent.load(tmp_path / "missing.bin")
    # A run folder with a damaged checkpoint cannot be resumed (and is not changed).
    (out / "checkpoint.bin").write_bytes(good[:-7])
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        tiny_train(repo_root, out, algo="td3_pca", episodes=2, resume=True)
    assert (out / "checkpoint.bin").read_bytes() == good[:-7]


def test_nan_loss_raises_training_error_and_keeps_the_last_checkpoint(tmp_path, repo_root):
    out = tmp_path / "nan"
    with pytest.raises(uavrelay.TrainingError) as e:
        tiny_train(repo_root, out, algo="td3", episodes=6,
                   overrides={"agent.critic_lr": 1e38, "agent.actor_lr": 1e38})
    message = str(e.value)
    assert isinstance(e.value, uavrelay.Error)
    assert "episode 3, step" in message, message  # updates start in episode 3
    assert "checkpoint" in message
    info = uavrelay.checkpoint_info(out)
    assert info["episodes_done"] == 2
    assert len(uavrelay.read_history(out)) == 2
    agent = uavrelay.Agent.load(out)
    assert np.isfinite(agent.act(agent.make_env().reset(seed=0)[0])).all()


def test_progress_goes_to_sys_stderr(repo_root, capsys):
    tiny_train(repo_root, None, algo="td3", episodes=2, progress="lines")
    err = capsys.readouterr().err
    assert "td3 seed 0" in err and "2/2 ep" in err
    tiny_train(repo_root, None, algo="td3", episodes=2, progress=False)
    assert capsys.readouterr().err == ""


def test_callback_sees_records_and_its_exception_stops_training(tmp_path, repo_root):
    seen = []
    tiny_train(repo_root, None, algo="td3", episodes=2, callback=seen.append)
    assert [r["episode"] for r in seen] == [1, 2]
    assert isinstance(seen[0]["steps"], int) and isinstance(seen[0]["return"], float)
    assert set(seen[0]) == set(uavrelay.episode_columns())

    def stop_at_2(record):
        if record["episode"] == 2:
            raise RuntimeError("enough")

    out = tmp_path / "cb"
    with pytest.raises(RuntimeError, match="enough"):
        tiny_train(repo_root, out, algo="td3", episodes=5, callback=stop_at_2)
    assert uavrelay.checkpoint_info(out)["episodes_done"] == 2


def test_run_releases_the_gil(repo_root):
    cfg = uavrelay.load_config(quick_yaml(repo_root), overrides={**TINY,
                                                                 "env.episode.steps": 100})
    trainer = uavrelay._rl.Trainer(cfg, algorithm="td3", episodes=3, progress="none",
                                   check_signals=False)
    worker = threading.Thread(target=trainer.run)
    count = 0
    worker.start()
    while trainer.total_steps == 0:  # wait until run() is under way
        pass
    if worker.is_alive():
        with pytest.raises(RuntimeError, match="already running"):
            trainer.run()
        with pytest.raises(RuntimeError, match="in progress"):
            trainer.history
    while worker.is_alive():
        count += 1
    worker.join()
    assert trainer.completed and trainer.episodes_done == 3
    assert trainer.signal_checks == 0
    # A held GIL would have blocked this thread for the whole run.
    assert count > 10000, count


def test_trainings_on_threads_equal_serial_runs(repo_root):
    """As a Dask worker with --nthreads 2 runs them: each gives its serial numbers.

    uavrelay.train releases the GIL while C++ trains, so the runs really
    overlap (tests/cpp/rl/concurrent_training_test.cpp is the C++ side, also
    run under ThreadSanitizer by make test-tsan).
    """
    jobs = [("etd3", 1), ("td3", 2)]
    serial = [tiny_train(repo_root, None, algo=a, episodes=3, seed=s) for a, s in jobs]
    parallel = [None] * len(jobs)
    errors = []

    def work(i):
        try:
            parallel[i] = tiny_train(repo_root, None, algo=jobs[i][0], episodes=3,
                                     seed=jobs[i][1])
        except BaseException as e:  # noqa: BLE001 - reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for a, b in zip(serial, parallel):
        cols = [c for c in a.columns if c != "wall_time_s"]
        pd.testing.assert_frame_equal(a[cols], b[cols])


def test_signal_check_once_per_step(repo_root):
    """run() checks for Ctrl-C (GIL + PyErr_CheckSignals) before every step, and only then.

    What the check costs is not timed here (timings belong in bench/): it is
    one GIL round trip per environment step.
    """
    cfg = uavrelay.load_config(quick_yaml(repo_root), overrides={**TINY,
                                                                 "env.episode.steps": 200})
    for check, expected in ((False, 0), (True, 200)):
        t = uavrelay._rl.Trainer(cfg, algorithm="td3", episodes=1, progress="none",
                                 check_signals=check)
        t.run()
        assert t.signal_checks == expected
        assert t.completed and t.episodes_done == 1
