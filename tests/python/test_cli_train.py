"""`uavrelay train` and `uavrelay evaluate`: runs, errors, Ctrl-C (exit 130)."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

import uavrelay
from uavrelay import cli
from training_config import TINY, quick_yaml, set_args


def default_sigint():
    """Ctrl-C's default disposition in the child. A shell without job control
    starts background commands with SIGINT ignored, and Python then installs
    no KeyboardInterrupt handler; a user at a terminal has the default."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


def run(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "uavrelay", *args], capture_output=True,
                          text=True, timeout=timeout)


def train_args(repo_root, out, *extra, overrides=None):
    return ["train", "--config", quick_yaml(repo_root), *set_args({**TINY, **(overrides or {})}),
            "--out", str(out), *extra]


def one_line(r):
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


def test_help(capsys):
    for command in ("train", "evaluate"):
        with pytest.raises(SystemExit) as e:
            cli.main([command, "--help"])
        assert e.value.code == 0
        text = capsys.readouterr().out
        assert "usage" in text
    with pytest.raises(SystemExit):
        cli.main(["train", "--help"])
    text = capsys.readouterr().out
    assert "--resume" in text and "--progress" in text and "td3_pca" in text


def test_train_then_evaluate(tmp_path, repo_root, capsys):
    out = tmp_path / "runs" / "td3"
    r = run(*train_args(repo_root, out, "--algo", "td3", "--seed", "2", "--episodes", "2",
                        "--progress", "lines"))
    assert r.returncode == 0, r.stderr
    assert "trained td3 (seed 2) for 2 episodes" in r.stdout
    assert "evaluation: last" in r.stdout and str(out.resolve()) in r.stdout
    assert "td3 seed 2" in r.stderr and "2/2 ep" in r.stderr  # progress lines
    assert len(uavrelay.read_history(out)) == 2

    # evaluate in this process (the library is loaded already).
    assert cli.main(["evaluate", "--run", str(out), "--episodes", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("td3 (seed 2) after 2 episodes")
    assert lines[1].startswith("episode 0 (seed ") and "UAV 0 at (" in lines[1]
    assert "of the oracle's hover reward" in lines[1] and "min power gap" in lines[1]
    assert lines[-2].startswith("mean return") and "oracle's value" in lines[-2]
    assert lines[-1].startswith("greedy return") and "random" in lines[-1]
    assert "hover" in lines[-1] and "of the oracle flight" in lines[-1]

    assert cli.main(["evaluate", "--run", str(out / "checkpoint.bin"), "--episodes", "1",
                     "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["algorithm"] == "td3" and doc["seed"] == 2 and doc["episodes_trained"] == 2
    assert set(doc["summary"]) == {"mean_return", "mean_oracle_fraction",
                                   "mean_min_power_gap_db", "oracle_flight_fraction",
                                   "baselines"}
    assert set(doc["summary"]["baselines"]) == set(uavrelay.BASELINE_POLICIES)
    flight = doc["summary"]["baselines"]["oracle_flight"]["return"]
    assert doc["summary"]["oracle_flight_fraction"] == pytest.approx(
        doc["summary"]["mean_return"] / flight)
    (episode,) = doc["episodes"]
    assert len(episode["final_uavs"]) == 1 and len(episode["final_uavs"][0]) == 3
    assert 0 < episode["oracle_fraction"] <= 1.5
    assert cli.main(["evaluate", "--run", str(out), "--episodes", "1", "--json",
                     "--no-oracle"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["summary"]["mean_oracle_fraction"] is None
    assert doc["episodes"][0]["oracle_uavs"] is None


def test_errors_give_one_line(tmp_path, repo_root, capsys):
    out = tmp_path / "run"
    assert cli.main(train_args(repo_root, out, "--algo", "td3", "--episodes", "1", "--progress",
                               "none")) == 0
    capsys.readouterr()
    cases = [
        (train_args(repo_root, out, "--algo", "ddpg"), 2, "invalid choice"),
        (train_args(repo_root, tmp_path / "b", "--set", "agent.actr_lr=1"), 2,
         "did you mean agent.actor_lr"),
        (train_args(repo_root, tmp_path / "c", "--episodes", "0"), 2, "episodes"),
        (train_args(repo_root, tmp_path / "d", "--resume"), 2, "holds no checkpoint.bin"),
        (train_args(repo_root, out, "--algo", "td3"), 2, "already holds a run"),
        (train_args(repo_root, out, "--algo", "td3", "--resume", "--seed", "4"), 1, str(out)),
        (["evaluate", "--run", str(tmp_path / "nowhere")], 1, "nowhere"),
        (["evaluate", "--run", str(out), "--episodes", "0"], 2, "--episodes"),
        (["train", "--config", quick_yaml(repo_root)], 2, "--out"),
    ]
    for args, code, message in cases:
        assert cli.main(args) == code, (args, capsys.readouterr().err)
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (args, err)
    # The same from a process of its own: one line, no traceback.
    r = run(*train_args(repo_root, tmp_path / "b", "--set", "agent.actr_lr=1"))
    assert r.returncode == 2 and "did you mean agent.actor_lr" in one_line(r)


def test_ctrl_c_stops_with_the_checkpoint_intact_and_resumes(tmp_path, repo_root):
    out = tmp_path / "interrupted"
    args = train_args(repo_root, out, "--algo", "etd3", "--episodes", "500", "--progress",
                      "lines", overrides={"env.episode.steps": 40})
    proc = subprocess.Popen([sys.executable, "-m", "uavrelay", *args], stdout=subprocess.PIPE,
                            preexec_fn=default_sigint,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (out / "checkpoint.bin").exists() and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.02)
        time.sleep(0.3)  # a few more episodes, then Ctrl-C somewhere inside one
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    message = [line for line in stderr.splitlines() if line.startswith("uavrelay train:")]
    assert len(message) == 1, stderr
    assert "interrupted in episode" in message[0] and "of 500" in message[0]
    assert "the last checkpoint" in message[0] and "holds episode" in message[0]
    done = uavrelay.checkpoint_info(out)["episodes_done"]
    assert f"holds episode {done}." in message[0]
    assert 1 <= done < 500
    resume = [line for line in stderr.splitlines() if line.startswith("resume with: ")]
    assert len(resume) == 1 and resume[0].endswith("--resume")
    assert "uavrelay train --config" in resume[0]

    # The checkpoint loads, and the run continues from it.
    assert uavrelay.Agent.load(out).episodes_trained == done
    r = run(*train_args(repo_root, out, "--algo", "etd3", "--episodes", str(done + 1),
                        "--progress", "none", "--resume", overrides={"env.episode.steps": 40}))
    assert r.returncode == 0, r.stderr
    history = uavrelay.read_history(out)
    assert history["episode"].tolist() == list(range(1, done + 2))


def test_python_keyboard_interrupt_note(tmp_path, repo_root):
    """uavrelay.train re-raises KeyboardInterrupt with a note on how to resume."""
    code = f"""
import os, signal, sys
sys.path.insert(0, {os.path.dirname(__file__)!r})
import uavrelay
from uavrelay import cli
from training_config import TINY, quick_yaml

def interrupt(record):
    if record["episode"] == 2:
        os.kill(os.getpid(), signal.SIGINT)  # handled at the next step boundary

try:
    uavrelay.train(quick_yaml({repo_root!r}), algo="td3", episodes=50, out={str(tmp_path)!r},
                   progress=False, overrides=TINY, callback=interrupt)
except KeyboardInterrupt as e:
    print("\\n".join(getattr(e, "__notes__", [])))
    print(uavrelay.checkpoint_info({str(tmp_path)!r})["episodes_done"])
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                       preexec_fn=default_sigint)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[-1] == "2"
    assert "interrupted in episode 3 of 50 (after 0 of its steps)" in r.stdout
    assert "holds episode 2" in r.stdout and "resume=True" in r.stdout
