"""bench/studies/learning_study.py's archive, table, convergence and tune-table on a tiny
experiment: an archived sweep (NAME.csv.gz, no checkpoints) tables exactly like
the original, and the sweep runner counts its unpacked runs as finished, so a
sweep unpacked from the archive trains only what is missing."""
import importlib.util
import json
import os
import shutil
from pathlib import Path

import pytest

import uavrelay
from uavrelay.experiments import archive, layout

# The tiny experiment plans a failed and an unfinished run on purpose.
pytestmark = [pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents"),
              pytest.mark.filterwarnings("ignore::uavrelay.analysis.ExperimentWarning")]


@pytest.fixture(scope="module")
def study(repo_root):
    path = os.path.join(repo_root, "bench", "studies", "learning_study.py")
    spec = importlib.util.spec_from_file_location("learning_study", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def experiment(tmp_path_factory, repo_root):
    from experiment_fixture import build_experiment

    src = tmp_path_factory.mktemp("study") / "tiny"
    return build_experiment(str(src), repo_root)


@pytest.fixture(scope="module")
def archived(study, experiment, tmp_path_factory):
    dest = tmp_path_factory.mktemp("archive") / "tiny.csv.gz"
    n = study.archive(experiment, dest)
    return n, dest


def test_archive_keeps_the_finished_runs_evidence_without_checkpoints(archived):
    n, dest = archived
    assert n == 4  # td3 and etd3 x seeds 0, 1; the failed and unfinished runs stay out
    exp = archive.open_experiment(dest)
    assert sorted(exp.files) == ["baselines.json", "evaluation.json", "experiment.json"]
    assert sorted(exp.run_keys()) == ["runs/etd3/seed-0", "runs/etd3/seed-1",
                                      "runs/td3/seed-0", "runs/td3/seed-1"]
    for key in exp.run_keys():
        assert sorted(exp.run(key)["files"]) == ["run.json", "status.json"]
        assert exp.run(key)["episodes"]["rows"] == 6


def test_an_archive_tables_and_converges_like_its_source(study, experiment, archived):
    _, dest = archived
    src_table = study.table([experiment])
    assert study.table([dest]) == src_table  # the cell is named "tiny" in both
    assert "| tiny | td3 | 2 |" in src_table and "| tiny | etd3 | 2 |" in src_table
    text = study.convergence(dest)
    assert text == study.convergence(experiment)
    assert "| td3 / etd3 | 2 |" in text


def _unpacked(dest, folder):
    archive.unpack(dest, folder)
    return folder


def test_a_run_trained_further_is_evaluated_again(study, archived, tmp_path):
    _, dest = archived
    copy = _unpacked(dest, tmp_path / "copy")
    csv = copy / "runs" / "td3" / "seed-0" / "episodes.csv"
    csv.write_text(csv.read_text() + "\n")  # changed history, and no checkpoint to evaluate
    rows = study.evaluate_cell(copy)
    assert sorted((r["variant"], r["seed"]) for r in rows) == [("etd3", 0), ("etd3", 1),
                                                               ("td3", 1)]


def test_the_sweep_runner_skips_unpacked_runs(archived, tmp_path):
    _, dest = archived
    restored = _unpacked(dest, tmp_path / "restored")
    spec = json.loads((restored / layout.EXPERIMENT_FILE).read_text())
    for variant in ("td3", "etd3"):
        for seed in (0, 1):
            assert layout.is_finished(layout.run_dir(str(restored), variant, seed),
                                      spec["episodes"])


def test_archive_refuses_a_folder_that_is_not_an_experiment(study, tmp_path):
    with pytest.raises(SystemExit, match="not an experiment folder"):
        study.archive(tmp_path, tmp_path / "out")


def test_the_report_of_an_archive_says_why_it_has_no_paths(archived, tmp_path):
    from uavrelay import report

    _, dest = archived
    text = report.write_report(dest, out=tmp_path / "r", oracle_episodes=1,
                               pca_maps=40).read_text()
    assert "Skipped (the run folders hold no checkpoint, an archive of the histories)" in text
    assert "No path for td3, etd3: the run folders hold no checkpoint" in text
    assert "## Learned paths" in text


def test_reused_runs_take_their_sources_evaluation(study, experiment, archived, tmp_path,
                                                   repo_root):
    from experiment_fixture import EPISODES, SEEDS, VARIANTS
    from training_config import TINY, quick_yaml

    from uavrelay import experiments

    copy = tmp_path / "copy"
    df = experiments.run(quick_yaml(repo_root), algos=list(VARIANTS), seeds=list(SEEDS),
                         episodes=EPISODES, out=copy, overrides=TINY, workers=1,
                         progress=False, reuse=[experiment])
    assert (df["status"] == "reused").all(), df
    source = {r["run"]: r for r in study.evaluate_cell(Path(experiment))}
    rows = study.evaluate_cell(copy)  # no checkpoints: the sources' evaluations
    assert sorted(r["run"] for r in rows) == sorted(k for k in source if "no_per" not in k)
    for r in rows:
        assert r == source[r["run"]]
    assert study.archive(copy, tmp_path / "archive.csv.gz") == len(rows)


def test_convergence_against_pairs_each_algorithm_across_folders(study, archived, tmp_path):
    _, dest = archived
    same = study.convergence_against(dest, dest)
    assert "| td3 | 2 | 1.00 [1.00, 1.00] |" in same and "| etd3 | 2 | 1.00 [1.00, 1.00] |" in same
    # A copy whose TD3 runs were evaluated after every episode, each time far
    # above the oracle flight: they converge as soon as the moving average
    # exists, before the originals' last episode.
    fast = _unpacked(dest, tmp_path / "fast")
    import pandas as pd
    for csv in (fast / "runs" / "td3").glob("seed-*/episodes.csv"):
        df = pd.read_csv(csv)
        df["eval_return"] = 1e6
        df.to_csv(csv, index=False)
    text = study.convergence_against(dest, fast)
    td3 = next(line for line in text.splitlines() if line.startswith("| td3 |"))
    assert float(td3.split("|")[3].split()[0]) < 1.0, text
    assert "| etd3 | 2 | 1.00 [1.00, 1.00] |" in text


def test_tune_table_reads_the_tune_folder_and_its_archive_alike(study, experiment, tmp_path):
    tune = tmp_path / "tune"
    for name in ("lr1e-3", "lr3e-4"):
        shutil.copytree(experiment, tune / name)
    text, sets = study.tune_summary(tune)
    lines = text.splitlines()
    assert lines[2].startswith("| etd3 | lr1e-3 (0.001, 0.001) | 0 of 2 |"), text
    assert lines[-1] == "overrides: " + sets and "--set agent.td3.actor_lr=" in sets
    assert study.archive(tune, tmp_path / "tune.csv.gz") == 8
    assert study.tune_summary(tmp_path / "tune.csv.gz") == (text, sets)
    assert study.tune_summary(tune, ["lr3e-4"])[0].count("| lr3e-4 (") == 2
