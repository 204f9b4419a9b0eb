"""report.md tells one story: every ratio it prints under one name is the
same number (the oracle-flight definition's, not the plateau one's), and its
configuration tables are the runs' run.json.

The experiment is the tiny shared one with its histories rewritten to 40
episodes whose greedy evaluations reach 90% of each run's own oracle flight
at known episodes, and whose training returns settle at other episodes, so
the two definitions of convergence give different ratios.
"""
import json
import re
import shutil

import numpy as np
import pandas as pd
import pytest

import uavrelay
import uavrelay.analysis as ua

pytestmark = pytest.mark.filterwarnings("ignore::uavrelay.analysis.ExperimentWarning")

EPISODES = 40
# The first evaluation episode (every 2) at the oracle flight's return, per run.
FLIGHT_FROM = {("td3", 0): 20, ("td3", 1): 26, ("etd3", 0): 8, ("etd3", 1): 12}
# The episode after which the training return steps to its plateau, per run.
PLATEAU_FROM = {("td3", 0): 6, ("td3", 1): 8, ("etd3", 0): 10, ("etd3", 1): 14}


@pytest.fixture(scope="module")
def doctored(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    from experiment_fixture import shared_experiment
    from uavrelay.experiments import layout

    root = tmp_path_factory.mktemp("doctored") / "tiny"
    shutil.copytree(shared_experiment(tmp_path_factory, repo_root), root)
    flights = ua.run_baselines(root).set_index(["variant", "seed"])["oracle_flight"]
    doc = json.loads((root / "experiment.json").read_text())
    doc["episodes"] = EPISODES
    layout.write_json_atomic(str(root / "experiment.json"), doc)
    for (variant, seed), start in FLIGHT_FROM.items():
        folder = root / "runs" / variant / f"seed-{seed}"
        h = uavrelay.read_history(folder)
        rows = pd.DataFrame([h.iloc[-1]] * EPISODES).reset_index(drop=True)
        e = np.arange(1, EPISODES + 1)
        rows["episode"] = e
        rows["wall_time_s"] = 0.1 * e
        rows["return"] = np.where(e > PLATEAU_FROM[(variant, seed)], 2.0, 0.0)
        flight = flights[(variant, seed)]
        rows["eval_return"] = np.where(e % 2 == 0, np.where(e >= start, flight, 0.5 * flight),
                                       np.nan)
        rows.to_csv(folder / "episodes.csv", index=False)
        status = json.loads((folder / "status.json").read_text())
        status["episodes"] = EPISODES
        layout.write_json_atomic(str(folder / "status.json"), status)
        run = json.loads((folder / "run.json").read_text())
        run["episodes"] = run["train"]["episodes"] = EPISODES
        layout.write_json_atomic(str(folder / "run.json"), run)
    return root


@pytest.fixture(scope="module")
def report_text(doctored, tmp_path_factory):
    from uavrelay import report

    out = tmp_path_factory.mktemp("doctored-report")
    return report.write_report(doctored, out=out, oracle_episodes=0, pca_maps=12,
                               benchmark=False, n_boot=500).read_text()


def test_the_definitions_differ_on_this_experiment(doctored):
    df = ua.load_experiment(doctored)
    oracle = ua.convergence_ratio(df, "td3", "etd3", n_boot=500)
    plateau = ua.convergence_ratio(df, "td3", "etd3", definition="plateau", n_boot=500)
    # Evaluations at the flight from 20, 26 and 8, 12: a moving average of 3
    # stays at 90% from 24, 30 and 12, 16.
    assert oracle["bound"] == "exact" and oracle["ratio"] == pytest.approx(54 / 28)
    assert plateau["bound"] == "exact" and plateau["ratio"] != pytest.approx(oracle["ratio"])


def test_every_ratio_under_one_name_agrees_with_the_oracle_flight_definition(
        doctored, report_text):
    df = ua.load_experiment(doctored)
    want = ua.convergence_ratio(df, "td3", "etd3", n_boot=500)
    printed = re.findall(r"episodes to convergence, td3 / etd3\b[^\n]*?"
                         r"(\d+\.\d\d) \[(\d+\.\d\d), (\d+\.\d\d)\]", report_text)
    # The first lines, the paper table and the convergence section.
    assert len(printed) == 3, printed
    assert set(printed) == {tuple(f"{want[k]:.2f}" for k in ("ratio", "lower", "upper"))}
    # No other name for it, and no plateau-defined number.
    assert "TD3 / E-TD3" not in report_text and "plateau" not in report_text
    # The per-variant episodes agree between the paper table and the convergence table.
    conv = ua.episodes_to_convergence(df, per="variant").set_index("variant")
    for variant in ("td3", "etd3"):
        mean = f"{conv.loc[variant, 'mean']:.1f}"
        assert re.search(rf"\| {variant}: episodes to convergence .*\| {mean} \[", report_text)
        assert re.search(rf"\| {variant} \| 2 \| 2 \| {mean} \[", report_text)


def _table_rows(text, header):
    lines = text.splitlines()
    start = lines.index(header) + 2
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_the_configuration_tables_are_the_runs_run_json(doctored, report_text):
    from uavrelay.report.config_table import env_value, fmt, paper_config

    runs = {(v, s): json.loads((doctored / "runs" / v / f"seed-{s}" / "run.json").read_text())
            for v, s in FLIGHT_FROM}
    config = uavrelay.config_from_yaml(runs[("td3", 0)]["config_yaml"])
    rows = {r[0]: r[1:] for r in _table_rows(report_text, "| key | as run | paper |")}
    assert rows["seed (finished runs)"][0] == "0, 1"
    assert rows["`train.episodes`"][0] == str(EPISODES)  # as run, not experiment.json's 100
    assert "Episodes per run" not in report_text
    for key in ("env.grid.cells", "env.episode.steps", "env.users.count", "env.reward.c1",
                "env.reward.c3", "env.reward.r1", "env.reward.r3"):
        assert rows[f"`{key}`"][0] == fmt(config.get(key)), key
    # The tiny runs train with c2 = 0: r2 is off, and the paper's r2 is on.
    assert config.get("env.reward.c2") == 0
    assert rows["`env.reward.c2`"] == ["0 (r2 off)", "1"]
    assert rows["`env.reward.r2`"] == ["off (c2 = 0)", env_value(paper_config(), "env.reward.r2")]
    agents = {(r[0], r[1]): r[2:] for r in
              _table_rows(report_text, "| variant | key | as run | paper |")}
    for (variant, seed), run in runs.items():
        reference = uavrelay.agent_options(paper_config(), run["algorithm"])
        for key in ("actor_lr", "critic_lr", "gamma", "batch_size"):
            want = [fmt(run["agent"][key]), fmt(reference[key])]
            assert agents[(variant, f"`agent.{key}`")] == want
        for key, value in run["agent"].items():
            shown = (variant, f"`agent.{key}`")
            if key in ("seed", "threads"):
                assert shown not in agents
            elif fmt(value) != fmt(reference[key]):
                assert agents[shown][0] == fmt(value), key
