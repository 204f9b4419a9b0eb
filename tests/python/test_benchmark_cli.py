"""`uavrelay benchmark`: --build-suite, then a tiny trained run on the suite with
--json, --plot and --baseline; bad arguments are one line with exit status 2."""
import json

import pytest

import uavrelay
from uavrelay import cli
from benchmark_setup import SETTING, TERRAINS, train_tiny
from training_config import quick_yaml, set_args

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

ENV_SETTING = {k: v for k, v in SETTING.items() if k.startswith("env.")}


def test_build_then_benchmark(tmp_path, repo_root, capsys):
    run = train_tiny(repo_root, tmp_path / "run")
    specialist = train_tiny(repo_root, tmp_path / "specialist", seed=4)
    suite = tmp_path / "mini.json.gz"
    seeds = [str(t["env.terrain.seed"]) for t in TERRAINS]
    assert cli.main(["benchmark", "--build-suite", "mini", "--config", quick_yaml(repo_root),
                     *set_args(ENV_SETTING), "--count", "3", "--first-seed", "77",
                     "--terrain-seed", seeds[0], "--terrain-seed", seeds[1],
                     "--description", "three scenarios", "--out", str(suite)]) == 0
    assert "suite mini: 3 scenarios written to" in capsys.readouterr().out
    doc = uavrelay.benchmark.load_suite(suite)
    assert doc["description"] == "three scenarios"
    assert [s["seed"] for s in doc["scenarios"]] == [77, 78, 79]
    assert [s["terrain"]["env.terrain.seed"] for s in doc["scenarios"]] == \
        [int(seeds[0]), int(seeds[1]), int(seeds[0])]

    out, plot = tmp_path / "bench.json", tmp_path / "cdf.png"
    assert cli.main(["benchmark", str(run), "--suite", str(suite), "--json", str(out),
                     "--plot", str(plot), "--baseline", str(specialist)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("suite mini (3 scenarios)")
    assert "| baseline run |" in text and "| hovering |" in text
    assert f"results: {out}" in text and f"CDF plot: {plot}" in text
    result = json.loads(out.read_text())
    assert result["agent"]["seed"] == 3 and result["baseline"]["seed"] == 4
    (s,) = result["suites"]
    assert set(s["summary"]) == {"policy", "baseline", "hover", "oracle_flight"}
    assert len(s["scenarios"]) == 3 and all("baseline" in e for e in s["scenarios"])
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # Several runs: each one's table, then the mean and interval over runs.
    assert cli.main(["benchmark", str(run), str(specialist), "--suite", str(suite),
                     "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"run {run}" in text and f"run {specialist}" in text
    assert "over 2 training run(s)" in text and "| mini | 3 |" in text
    result = json.loads(out.read_text())
    assert [d["agent"]["seed"] for d in result["runs"]] == [3, 4]
    within = result["across_runs"]["suites"][0]["measures"]["within_3db"]
    assert within["values"] == [d["suites"][0]["summary"]["policy"]["within_3db"]["share"]
                                for d in result["runs"]]


@pytest.mark.parametrize("args, message", [
    (["benchmark"], "give a RUN"),
    (["benchmark", "run"], "give at least one --suite"),
    (["benchmark", "run", "--suite", "x", "--count", "3", "--out", "x.json"],
     "apply to --build-suite only"),
    (["benchmark", "--build-suite", "x"], "--build-suite needs --out PATH"),
    (["benchmark", "--build-suite", "x", "--out", "x.json", "--count", "0"],
     "--count: must be >= 1, got 0"),
    (["benchmark", "--build-suite", "x", "--out", "x.json", "--dem-center", "1,2"],
     "need env.terrain.source: file"),
])
def test_bad_arguments_are_one_line(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not (tmp_path / "x.json").exists()


def test_an_unknown_suite_names_it(tmp_path, repo_root, capsys):
    run = train_tiny(repo_root, tmp_path / "run", episodes=1)
    assert cli.main(["benchmark", str(run), "--suite", "no-such-suite"]) == 2
    assert "no shipped suite named 'no-such-suite'" in capsys.readouterr().err
