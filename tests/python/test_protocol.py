"""Protocol files (uavrelay.experiments.protocol, configs/protocols/): the
shipped ones say what the Makefile's `reproduce` ran before they existed, bad
keys are ValueErrors naming the file and the key, and a protocol runs a tiny
sweep and its report through `uavrelay experiment --protocol`."""
import json
import os
import re
import shlex
import sys
import textwrap

import pytest

import uavrelay
from uavrelay import cli
from uavrelay.experiments import load_protocol, run_protocol
from training_config import TINY, quick_yaml, set_args

TABLE3 = ("--set agent.batch_size=100 --set agent.td3.actor_lr=1e-3 --set agent.td3.critic_lr=4e-4 "
          "--set agent.td3.gamma=0.99 --set agent.td3_pca.actor_lr=1e-3 "
          "--set agent.td3_pca.critic_lr=5e-4 --set agent.td3_pca.gamma=0.95 "
          "--set agent.etd3.actor_lr=1e-5 --set agent.etd3.critic_lr=6.4e-4 "
          "--set agent.etd3.gamma=0.95")
CHOSEN = "--set agent.td3.actor_lr=0.0003 --set agent.td3.critic_lr=0.0003"
THREE = "--algos td3,td3_pca,etd3"

# What `make reproduce PART=...` ran (REPRO_OUT=results, JOBS=2) while the
# sweeps were a shell `case` in the Makefile, with results/tune/chosen.txt = CHOSEN.
MAKEFILE = {
    "accept": [f"uavrelay experiment --config configs/quick.yaml {THREE} --seeds 0-9 "
               f"--episodes 300 --out results/quick-compare --workers 2",
               "uavrelay report results/quick-compare --oracle-episodes 1"],
    "compare": [f"uavrelay experiment --config configs/quick.yaml {THREE} --seeds 0-19 "
                f"--episodes 300 --out results/quick-compare --workers 2",
                "uavrelay report results/quick-compare --oracle-episodes 1"],
    "table3": [f"uavrelay experiment --config configs/quick.yaml {TABLE3} {THREE} "
               f"--seeds 0-19 --episodes 300 --out results/quick-table3 --workers 2",
               "uavrelay report results/quick-table3 --oracle-episodes 1"],
    "printed": [f"uavrelay experiment --config configs/paper-printed.yaml {THREE} --seeds 0-9 "
                f"--episodes 300 --out results/quick-printed --workers 2",
                "uavrelay report results/quick-printed --oracle-episodes 1"],
    "ablate": ["uavrelay experiment --config configs/quick.yaml --algos ablations --seeds 0-9 "
               "--episodes 300 --out results/quick-compare --workers 2",
               "uavrelay report results/quick-compare --oracle-episodes 1"],
    "tune": ["PYTHON bench/studies/learning_study.py tune --config configs/quick.yaml "
             f"{THREE} --seeds 100-104 --episodes 150 --out results/tune --workers 2"],
    "tuned": [f"uavrelay experiment --config configs/quick.yaml {CHOSEN} {THREE} "
              "--seeds 0-19 --episodes 300 --out results/quick-tuned "
              "--reuse results/quick-compare --workers 2",
              "uavrelay report results/quick-tuned --oracle-episodes 1"],
    "medium": [f"uavrelay experiment --config configs/medium.yaml {THREE} --seeds 0-9 "
               "--episodes 300 --out results/medium --workers 2",
               "uavrelay report results/medium --oracle-episodes 1"],
}


@pytest.fixture
def in_repo(repo_root, monkeypatch, tmp_path):
    """cwd = the repository (paths as the Makefile gives them), results/tune/chosen.txt
    in a results root of its own."""
    monkeypatch.chdir(repo_root)
    root = tmp_path / "results"
    (root / "tune").mkdir(parents=True)
    (root / "tune" / "chosen.txt").write_text(CHOSEN + "\n")
    return root


def test_the_shipped_protocols_are_what_the_makefile_ran(in_repo):
    names = sorted(f[:-5] for f in os.listdir("configs/protocols") if f.endswith(".yaml"))
    assert names == sorted(MAKEFILE)
    for name, expected in MAKEFILE.items():
        p = load_protocol(f"configs/protocols/{name}.yaml")
        got = [shlex.join(c).replace(str(in_repo), "results")
               for c in p.commands(in_repo, workers=2)]
        if p.kind == "study":
            assert p.commands(in_repo, 2)[0][0] == sys.executable
            got = [g.replace(shlex.quote(sys.executable), "PYTHON", 1) for g in got]
        assert got == expected, name
        assert p.description, name


def test_the_makefile_runs_every_part_through_its_protocol(repo_root):
    text = open(os.path.join(repo_root, "Makefile")).read()
    parts = re.search(r"^REPRO_PARTS = (.*)$", text, re.M).group(1).split()
    assert set(parts) == set(MAKEFILE) - {"accept"}  # compare includes accept
    assert parts.index("tune") < parts.index("tuned")  # tuned reads what tune chose
    assert "uavrelay experiment --protocol configs/protocols/$(PART).yaml" in \
        text.replace("\\\n\t  ", "")
    assert "case \"$(PART)\"" not in text


def _write(tmp_path, text, name="p.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("text, message", [
    ("out: x\nsede: 0-4\n", "unknown key 'sede' (did you mean seeds?)"),
    ("seeds: 0-4\n", "out: required"),
    ("out: /abs\n", "out: expected a path inside the results root"),
    ("out: ../x\n", "out: expected a path inside the results root"),
    ("out: x\nseeds: 4-1\n", "seeds: range '4-1' ends before it starts"),
    ("out: x\nalgos: [td4]\n", "algos: unknown algorithm or variant 'td4'"),
    ("out: x\nepisodes: 0\n", "episodes: must be an integer >= 1, got 0"),
    ("out: x\nset: [agent.batch_size]\n", "set: expected KEY=VALUE"),
    ("out: x\nreport: {oracle_episode: 1}\n", "report.oracle_episode: unknown key"),
    ("out: x\nreport: {oracle_episodes: -1}\n", "report.oracle_episodes: must be an integer"),
    ("out: x\nkind: sweeps\n", "kind: must be one of sweep, study"),
    ("out: x\nstudy: {script: s.py, command: tune}\n", "study: only with kind: study"),
    ("out: x\nkind: study\n", "study: required with kind: study"),
    ("out: x\nkind: study\nstudy: {script: s.py}\n", "study.command: expected a non-empty"),
    ("out: x\nkind: study\nstudy: {script: s.py, command: t}\nreport: {}\n",
     "report: only with kind: sweep"),
    ("- out\n", "expected a mapping of protocol keys"),
    ("out: [x\n", "not YAML"),
])
def test_bad_keys_are_errors_naming_the_file_and_the_key(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError) as e:
        load_protocol(path)
    assert str(e.value).startswith(f"{path}: "), e.value
    assert message in str(e.value)


def test_set_from_reads_the_overrides_another_protocol_wrote(tmp_path):
    p = load_protocol(_write(tmp_path, "out: x\nset: [a.b=1]\nset_from: t/c.txt\nafter: tune\n"))
    root = tmp_path / "root"
    with pytest.raises(ValueError, match=r"set_from: .*t/c.txt is missing or empty; run "
                                         r"`uavrelay experiment --protocol .*tune.yaml"):
        p.all_overrides(root)
    (root / "t").mkdir(parents=True)
    (root / "t" / "c.txt").write_text("--set agent.x=2 agent.y=3\n")
    with pytest.raises(ValueError, match="expected '--set KEY=VALUE' pairs"):
        p.all_overrides(root)
    (root / "t" / "c.txt").write_text("--set agent.x=2 --set agent.y=3\n")
    assert p.all_overrides(root) == ["a.b=1", "agent.x=2", "agent.y=3"]
    assert p.sweep_arguments(root)["overrides"] == ["a.b=1", "agent.x=2", "agent.y=3"]


def test_a_study_runs_its_script_with_the_protocols_arguments(tmp_path):
    script = _write(tmp_path, """\
        import json, sys
        out = sys.argv[sys.argv.index("--out") + 1]
        open(out + ".json", "w").write(json.dumps(sys.argv[1:]))
        sys.exit(3 if "fail" in sys.argv else 0)
        """, name="study.py")
    p = load_protocol(_write(tmp_path, """\
        kind: study
        study: {script: study.py, command: tune}
        algos: td3
        seeds: 7
        episodes: 5
        out: s
        """))
    assert p.study["script"] == str(script)
    assert run_protocol(p, out_root=tmp_path, workers=3) is None
    argv = json.loads((tmp_path / "s.json").read_text())
    assert argv == ["tune", "--algos", "td3", "--seeds", "7", "--episodes", "5",
                    "--out", str(tmp_path / "s"), "--workers", "3"]
    failing = load_protocol(_write(tmp_path, "kind: study\nstudy: {script: study.py, "
                                             "command: fail}\nout: s\n", name="f.yaml"))
    with pytest.raises(uavrelay.Error, match="exited with status 3"):
        run_protocol(failing, out_root=tmp_path, workers=1)


def test_the_command_refuses_sweep_options_with_a_protocol(tmp_path, capsys):
    path = _write(tmp_path, "out: x\n")
    assert cli.main(["experiment", "--protocol", str(path), "--out", "y"]) == 2
    assert "--out: not with --protocol" in capsys.readouterr().err
    assert cli.main(["experiment", "--protocol", str(path), "--set", "a=1"]) == 2
    assert "--set: not with --protocol" in capsys.readouterr().err
    assert cli.main(["experiment", "--out-root", str(tmp_path), "--out", "y"]) == 2
    assert "--out-root: only with --protocol" in capsys.readouterr().err
    assert cli.main(["experiment", "--algos", "td3"]) == 2
    assert "the following arguments are required: --out" in capsys.readouterr().err
    bad = _write(tmp_path, "out: x\nsedes: 1\n", name="bad.yaml")
    assert cli.main(["experiment", "--protocol", str(bad)]) == 2
    assert f"{bad}: unknown key 'sedes'" in capsys.readouterr().err


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
def test_a_protocol_runs_a_tiny_sweep_and_its_report(tmp_path, repo_root, capsys):
    overrides = set_args(TINY)[1::2]
    path = _write(tmp_path, json.dumps({  # JSON is YAML
        "description": "tiny", "config": quick_yaml(repo_root), "set": overrides,
        "algos": ["td3"], "seeds": "0-1", "episodes": 2, "out": "tiny",
        "report": {"oracle_episodes": 0, "pca_maps": 6}}) + "\n")
    root = tmp_path / "results"
    args = ["experiment", "--protocol", str(path), "--out-root", str(root), "--workers", "1",
            "--progress", "none"]
    assert cli.main(args) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "protocol p: " + shlex.join(
        ["uavrelay", "experiment", "--config", quick_yaml(repo_root),
         *[a for o in overrides for a in ("--set", o)], "--algos", "td3", "--seeds", "0-1",
         "--episodes", "2", "--out", str(root / "tiny"), "--workers", "1"])
    assert out[1] == (f"protocol p: uavrelay report {root / 'tiny'} --oracle-episodes 0 "
                      f"--pca-maps 6")
    assert f"experiment {root / 'tiny'}: 2 runs: 2 done, 0 failed, 0 skipped" in out[2]
    assert out[-1].startswith(f"wrote {root / 'tiny' / 'report' / 'report.md'}")
    assert len(uavrelay.read_history(root / "tiny" / "runs" / "td3" / "seed-1")) == 2
    report = (root / "tiny" / "report" / "report.md").read_text()
    assert f"uavrelay report {root / 'tiny'} --oracle-episodes 0 --pca-maps 6" in report
    # The same protocol again: every run skipped, the report written again.
    summary = run_protocol(path, out_root=root, workers=1, progress=False)
    assert list(summary["status"]) == ["skipped", "skipped"]
    assert summary.attrs["report"] == root / "tiny" / "report" / "report.md"
