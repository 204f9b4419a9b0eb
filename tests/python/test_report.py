"""`uavrelay report`: report.md and figures of a tiny real experiment, end to end."""
import os
import re

import numpy as np
import pytest

import uavrelay
from uavrelay import cli

FIGURES = ("learning_curves.png", "pca_variance.png", "reconstruction_mae.png", "path_td3.png",
           "path_etd3.png")


@pytest.fixture(scope="module")
def experiment(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    from experiment_fixture import shared_experiment

    return shared_experiment(tmp_path_factory, repo_root)


@pytest.fixture(scope="module")
def report_dir(experiment, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    rc = cli.main(["report", str(experiment), "--out", str(out), "--oracle-episodes", "1",
                   "--pca-maps", "30"])
    assert rc == 0
    return out


def test_report_names_each_figure_and_the_figures_are_images(report_dir):
    import matplotlib.image

    text = (report_dir / "report.md").read_text()
    for name in FIGURES:
        assert f"]({name})" in text, name
        path = report_dir / name
        assert path.stat().st_size > 1000
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        image = matplotlib.image.imread(path)
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
        assert np.ptp(image[..., :3]) > 0  # not blank


def test_report_contents(report_dir, experiment):
    text = (report_dir / "report.md").read_text()
    for heading in ("Our numbers beside the paper's", "Commands", "Machine", "Configuration",
                    "Runs", "Learning curves (Fig. 4 analogue)", "Episodes to convergence",
                    "Final reward", "Against the scenario oracle", "Ablations",
                    "PCA of the coverage maps (Fig. 3 and Fig. 5 analogues)", "Learned paths"):
        assert f"## {heading}" in text, heading
    assert f"{os.cpu_count()} cores" in text
    assert f"uavrelay report {experiment} --out {report_dir}" in text
    # Six-episode runs cannot converge: the report says so instead of a number.
    assert "2 of 2 runs did not converge" in text
    assert "runs of 6 episodes cannot show convergence at 450" in text
    assert re.search(r"\| episodes to convergence, td3 / etd3 \(\[oracle-flight convergence\]"
                     r"\(\S+#convergence\)\) \| 3.75 \| .* \| not measured", text)
    assert "for 1 evaluation episode (" in text
    # Failed and unfinished runs are listed and skipped.
    assert "| etd3-no_per | etd3 | 0 | failed |" in text
    assert "skipping etd3-no_per seed 1 (unfinished)" in text
    # Paper values are all in the comparison table.
    for paper in ("| 120 |", "| 300 |", "| 450 |", "| 22% |", "| ~3 |"):
        assert paper in text, paper


def test_report_default_out_is_inside_the_experiment(experiment, tmp_path):
    from uavrelay import report

    path = report.write_report(experiment, out=tmp_path / "r", oracle_episodes=0, pca_maps=12)
    assert path.name == "report.md" and "Skipped (--oracle-episodes 0)." in path.read_text()


def test_bad_input(tmp_path, capsys, experiment):
    assert cli.main(["report", str(tmp_path / "nothing")]) == 1
    assert "not an experiment folder (no such directory)" in capsys.readouterr().err
    assert cli.main(["report", str(tmp_path)]) == 1
    assert "not an experiment folder (no experiment.json" in capsys.readouterr().err
    assert cli.main(["report", str(experiment), "--oracle-episodes", "-1"]) == 2
    assert "--oracle-episodes: must be >= 0, got -1" in capsys.readouterr().err

    from uavrelay.experiments import layout

    empty = tmp_path / "empty"
    empty.mkdir()
    layout.write_json_atomic(str(empty / "experiment.json"),
                             layout.new_experiment("seed: 0\n", 4, ["td3"], [0],
                                                   uavrelay.__version__))
    assert cli.main(["report", str(empty)]) == 1
    err = capsys.readouterr().err
    assert "no finished runs (1 missing" in err and err.count("\n") == 1


def test_each_ratio_is_set_beside_the_papers_own_ratio():
    import pandas as pd

    from uavrelay import report
    from uavrelay.report import text as report_text

    conv = pd.DataFrame(columns=["variant", "final_fraction", "final_return", "hover",
                                 "converged", "convergence_episode"])
    summary = pd.DataFrame(columns=["variant"])
    summary.attrs.update({"definition": "oracle_flight", "fraction": 0.9, "eval_window": 3})
    ratio = {"ratio": 1.0, "lower": 0.8, "upper": 1.2, "bound": "exact", "denominator": "etd3"}
    r = {"baseline_means": {"oracle_flight": 30.0, "hover": 14.0, "random": 10.0},
         "conv_runs": conv, "conv": summary, "variants": [], "definition_link": "a.md#convergence",
         "ratios": [{**ratio, "numerator": "td3"}, {**ratio, "numerator": "td3_pca"}]}
    text = "\n".join(report_text._against_baselines(r, report.PAPER_EPISODES))
    link = "([oracle-flight convergence](a.md#convergence))"
    assert (f"episodes to convergence, td3 / etd3 {link}: **1.00 [0.80, 1.20]** (95% bootstrap "
            f"over seeds; every run converged; paper: 3.75)") in text
    assert (f"td3_pca / etd3 {link}: **1.00 [0.80, 1.20]** (95% bootstrap over seeds; every run "
            f"converged; paper: 2.50)") in text
    assert "at or above 90% of its scenario's oracle-flight return" in text
    assert "[oracle-flight convergence](a.md#convergence)" in text


def test_report_flies_the_runs_on_a_suite_of_their_setting(experiment, tmp_path):
    """The benchmark section: a suite built for the experiment's own setting is
    flown by every finished run; without one the section says why."""
    import json

    from uavrelay import report
    from uavrelay.benchmark import build_suite

    from pathlib import Path

    doc = json.loads((Path(experiment) / "experiment.json").read_text())
    config = uavrelay.config_from_yaml(doc["config_yaml"])
    suite = build_suite("mine", config, count=3, first_seed=900,
                        overrides={"env.scenario.split": "heldout"}, out=tmp_path / "mine.json")
    path = report.write_report(experiment, out=tmp_path / "r", oracle_episodes=0, pca_maps=30,
                               suites=[suite["path"]])
    text = path.read_text()
    assert "## Benchmark on scenarios never trained on" in text
    assert "![benchmark CDF](benchmark_cdf.png)" in text
    rows = [line for line in text.splitlines() if line.startswith("| td3 | mine |")]
    assert len(rows) == 1 and "%" in rows[0]
    assert (tmp_path / "r" / "benchmark_cdf.png").read_bytes()[:4] == b"\x89PNG"
    # The shipped suites do not hold for the tiny setting: the section says so.
    text = report.write_report(experiment, out=tmp_path / "s", oracle_episodes=0,
                               pca_maps=30).read_text()
    assert "Not run: no shipped suite holds for this setting" in text


def test_the_definition_link_is_relative_only_inside_a_uavrelay_checkout(tmp_path):
    """Another project's docs/analysis.md is not the definition: the link is
    the path from a checkout's root there, and relative inside a checkout."""
    from uavrelay.report.writer import definition_link

    other = tmp_path / "other"
    (other / "docs").mkdir(parents=True)
    (other / "docs" / "analysis.md").write_text("# not ours\n")
    (other / "out").mkdir()
    assert definition_link(other / "out") == "docs/analysis.md#convergence"
    (other / "python" / "uavrelay").mkdir(parents=True)
    (other / "python" / "uavrelay" / "__init__.py").write_text("")
    assert definition_link(other / "out") == "../docs/analysis.md#convergence"
