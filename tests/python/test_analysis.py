"""uavrelay.analysis: statistics on synthetic curves with known answers, and
load_experiment on a tiny real experiment folder."""
import json
import os

import numpy as np
import pandas as pd
import pytest

import uavrelay
import uavrelay.analysis as ua

N = 100


def step_curve(step_after, n=N, low=0.0, high=1.0):
    """Return `low` up to episode `step_after`, `high` after it: converges at step_after + 10."""
    episodes = np.arange(1, n + 1)
    return np.where(episodes > step_after, high, low)


def frame(curves):
    """A long DataFrame like load_experiment's from {(variant, seed): returns}."""
    rows = []
    for (variant, seed), y in curves.items():
        for i, v in enumerate(y):
            rows.append({"variant": variant, "algorithm": variant.split("-")[0], "seed": seed,
                         "episode": i + 1, "return": float(v), "min_user_power_dbm": -90.0,
                         "eval_return": float(v) if (i + 1) % 10 == 0 else np.nan,
                         "eval_min_user_power_dbm": -80.0 if (i + 1) % 10 == 0 else np.nan})
    return pd.DataFrame(rows)


@pytest.mark.parametrize("relative_to", ["range", "plateau"])
def test_a_step_curve_converges_at_episode_30(relative_to):
    y = step_curve(20)
    assert ua.convergence_episode(y, relative_to=relative_to) == 30
    # A constant offset moves the plateau, not the convergence episode (range mode).
    assert ua.convergence_episode(y + 50.0) == 30
    assert ua.convergence_episode(-3 * y) == 30  # falling curves too


def test_a_curve_that_never_settles_has_not_converged():
    ramp = np.linspace(0, 1, N)  # still rising at the end: only the plateau window is in band
    assert ua.convergence_episode(ramp) is None
    assert ua.convergence_episode(step_curve(95)) is None  # the step lands in the plateau window
    assert ua.convergence_episode(np.ones(11)) is None  # shorter than window 10 + plateau 2
    assert ua.convergence_episode(np.ones(30)) == 10  # flat from the start: the first full window
    df = frame({("td3", 0): ramp, ("td3", 1): step_curve(20)})
    runs = ua.episodes_to_convergence(df, definition="plateau")
    assert list(runs["converged"]) == [False, True]
    assert np.isnan(runs["convergence_episode"].iloc[0])
    assert runs["convergence_episode"].iloc[1] == 30
    v = ua.episodes_to_convergence(df, definition="plateau", per="variant").iloc[0]
    assert (v["runs"], v["converged"], v["mean"]) == (2, 1, 30)
    assert v["mean_censored"] == (N + 30) / 2  # the run that did not converge counts at N


def test_learning_curve_band_of_identical_seeds_has_zero_width():
    y = step_curve(20)
    curves = ua.learning_curves(frame({("etd3", s): y for s in range(3)}), smooth=5)
    assert len(curves) == N and (curves["n"] == 3).all()
    np.testing.assert_allclose(curves["lower"], curves["mean"])
    np.testing.assert_allclose(curves["upper"], curves["mean"])
    expected = pd.Series(y).rolling(5, min_periods=1).mean().to_numpy()
    np.testing.assert_allclose(curves["mean"], expected)


def test_learning_curve_band_is_the_t_interval():
    df = frame({("td3", 0): np.zeros(N), ("td3", 1): np.full(N, 2.0)})
    c = ua.learning_curves(df).iloc[0]
    # mean 1, s = sqrt(2), n = 2: half width t(0.975, 1) * s / sqrt(2) = 12.7062
    assert c["mean"] == 1.0
    assert c["upper"] - 1.0 == pytest.approx(12.7062047, rel=1e-6)
    assert ua.learning_curves(frame({("td3", 0): np.zeros(N)}))["lower"].isna().all()


def test_convergence_ratio_and_its_bootstrap_are_reproducible():
    df = frame({**{("td3", s): step_curve(a) for s, a in enumerate((40, 50, 60))},
                **{("etd3", s): step_curve(20) for s in range(3)}})
    r = ua.convergence_ratio(df, "td3", "etd3", definition="plateau", n_boot=2000, seed=7)
    assert r["ratio"] == pytest.approx(60 / 30)  # conv 50, 60, 70 over 30, 30, 30
    assert r["paired"] and r["bound"] == "exact"
    assert 50 / 30 <= r["lower"] < r["ratio"] < r["upper"] <= 70 / 30
    again = ua.convergence_ratio(df, "td3", "etd3", definition="plateau", n_boot=2000, seed=7)
    assert (again["lower"], again["upper"]) == (r["lower"], r["upper"])
    # Another bootstrap seed gives another interval (six distinct seeds' values).
    six = frame({**{("td3", s): step_curve(a) for s, a in enumerate((31, 40, 47, 52, 66, 70))},
                 **{("etd3", s): step_curve(a) for s, a in enumerate((20, 22, 25, 29, 33, 38))}})
    a = ua.convergence_ratio(six, definition="plateau", n_boot=2000, seed=7)
    b = ua.convergence_ratio(six, definition="plateau", n_boot=2000, seed=8)
    assert (a["lower"], a["upper"]) != (b["lower"], b["upper"])
    assert a["lower"] < a["ratio"] < a["upper"]
    # Identical seeds: a zero-width interval.
    same = frame({**{("td3", s): step_curve(50) for s in range(3)},
                  **{("etd3", s): step_curve(20) for s in range(3)}})
    r = ua.convergence_ratio(same, definition="plateau", n_boot=500)
    assert r["ratio"] == r["lower"] == r["upper"] == pytest.approx(2.0)
    # A numerator run that never converges: counted at its length, a lower bound.
    df = frame({("td3", 0): np.linspace(0, 1, N), ("etd3", 0): step_curve(20)})
    r = ua.convergence_ratio(df, definition="plateau", n_boot=200)
    assert r["bound"] == "lower" and r["ratio"] == pytest.approx(N / 30)
    assert np.isnan(ua.convergence_ratio(df, definition="plateau", n_boot=200,
                                         not_converged="drop")["ratio"])
    with pytest.raises(ValueError, match="variant 'td3_pca': not in"):
        ua.convergence_ratio(df, "td3_pca", "etd3", definition="plateau")


def test_final_reward_and_ablation_table():
    df = frame({**{("etd3", s): step_curve(20, high=2.0) for s in range(3)},
                **{("etd3-no_per", s): step_curve(50, high=1.0) for s in range(3)},
                **{("etd3-no_huber", s): step_curve(20, high=2.0) for s in range(3)}})
    final = ua.final_reward(df, last=10)
    assert (final["final"] == np.where(final["variant"] == "etd3-no_per", 1.0, 2.0)).all()
    assert (final["last_eval_episode"] == 100).all()
    v = ua.final_reward(df, per="variant").set_index("variant")
    assert v.loc["etd3", "mean"] == v.loc["etd3", "lower"] == 2.0
    t = ua.ablation_table(df, n_boot=500, definition="plateau").set_index("variant")
    assert t.loc["etd3-no_per", "delta_convergence"] == 30  # 60 against 30
    assert t.loc["etd3-no_per", "verdict"].startswith("buys speed-up")
    assert t.loc["etd3-no_per", "delta_final"] == -1.0
    assert t.loc["etd3-no_huber", "delta_convergence"] == 0
    assert t.loc["etd3-no_huber", "verdict"].startswith("no clear effect")
    assert "prioritized replay" in t.loc["etd3-no_per", "element"]
    assert ua.ablation_table(frame({("td3", 0): step_curve(20)}), definition="plateau").empty


def test_bad_arguments():
    df = frame({("td3", 0): step_curve(20)})
    with pytest.raises(ValueError, match=r"missing column\(s\) \['reward'\]"):
        ua.learning_curves(df, column="reward")
    with pytest.raises(ValueError, match="smooth: must be an integer >= 1, got 0"):
        ua.learning_curves(df, smooth=0)
    with pytest.raises(ValueError, match="per: must be 'run' or 'variant', got 'seed'"):
        ua.episodes_to_convergence(df, definition="plateau", per="seed")
    with pytest.raises(ValueError, match="relative_to"):
        ua.convergence_episode(step_curve(20), relative_to="max")


def baselines_of(df, flight=1.0, hover=0.0):
    """A run_baselines frame by hand: every run's oracle flight earns ``flight``."""
    keys = df[["variant", "seed"]].drop_duplicates()
    return keys.assign(random=-1.0, hover=hover, oracle_flight=flight, oracle_min_power_dbm=-80.0,
                       oracle_flight_min_power_dbm=-81.0).reset_index(drop=True)


def test_oracle_flight_is_the_default_definition_and_plateau_a_named_option():
    # Evaluations every 10 episodes (frame): 0 at 10 and 20, 1 from 30 on; the
    # moving average of 3 reaches 0.9 x 1 at episode 50 (30, 40, 50) and stays.
    df = frame({("td3", 0): step_curve(20), ("td3", 1): np.linspace(0, 0.5, N)})
    b = baselines_of(df)
    runs = ua.episodes_to_convergence(df, baselines=b)
    assert runs.attrs["definition"] == "oracle_flight"
    assert list(runs["converged"]) == [True, False]
    assert runs["convergence_episode"].iloc[0] == 50
    pd.testing.assert_frame_equal(runs, ua.oracle_convergence(df, b))
    plateau = ua.episodes_to_convergence(df, definition="plateau")
    assert plateau.attrs["definition"] == "plateau"
    assert plateau["convergence_episode"].iloc[0] == 30
    v = ua.episodes_to_convergence(df, baselines=b, per="variant").iloc[0]
    assert (v["runs"], v["converged"], v["mean"], v["mean_censored"]) == (2, 1, 50, (50 + N) / 2)
    with pytest.raises(ValueError, match=r"baselines: .*df.attrs\['path'\]"):
        ua.episodes_to_convergence(df)
    with pytest.raises(ValueError, match="definition: must be one of oracle_flight, plateau, "
                                         "got 'plateaux'"):
        ua.episodes_to_convergence(df, definition="plateaux")
    with pytest.raises(ValueError, match="tolerance: options of definition='plateau'"):
        ua.episodes_to_convergence(df, baselines=b, tolerance=0.1)


def test_ratio_and_ablations_under_the_oracle_flight_definition():
    df = frame({**{("etd3", s): step_curve(20) for s in range(3)},
                **{("td3", s): step_curve(40) for s in range(3)},
                **{("etd3-no_per", s): step_curve(60) for s in range(3)}})
    b = baselines_of(df)
    r = ua.convergence_ratio(df, "td3", "etd3", baselines=b, n_boot=500)
    assert r["definition"] == "oracle_flight" and r["bound"] == "exact"
    assert r["ratio"] == pytest.approx(70 / 50)  # evaluations at 1 from 50 and 30 on
    legacy = ua.oracle_convergence_ratio(df, b, "td3", "etd3", n_boot=500)
    assert (legacy["ratio"], legacy["lower"], legacy["upper"]) == (r["ratio"], r["lower"],
                                                                   r["upper"])
    t = ua.ablation_table(df, baselines=b, n_boot=500)
    assert t.attrs["definition"] == "oracle_flight"
    assert t.set_index("variant").loc["etd3-no_per", "delta_convergence"] == 90 - 50
    # A flight the runs never reach: nothing converges, every run at its length.
    assert not ua.episodes_to_convergence(df, baselines=baselines_of(df, 2.0))["converged"].any()


# -- a real experiment folder ------------------------------------------------------------
@pytest.fixture(scope="module")
def experiment(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    from experiment_fixture import shared_experiment

    return shared_experiment(tmp_path_factory, repo_root)


def test_load_experiment_reads_finished_runs_and_skips_the_others(experiment):
    from experiment_fixture import EPISODES, SEEDS, VARIANTS

    with pytest.warns(ua.ExperimentWarning) as caught:
        df = ua.load_experiment(experiment)
    messages = sorted(str(w.message) for w in caught)
    assert len(messages) == 2
    assert "etd3-no_per seed 0 (failed: TrainingError: critic loss is inf)" in messages[0]
    assert "etd3-no_per seed 1 (unfinished)" in messages[1]
    assert list(df.columns[:3]) == ["variant", "algorithm", "seed"]
    assert list(df.columns[3:]) == uavrelay.episode_columns()
    assert len(df) == len(VARIANTS) * len(SEEDS) * EPISODES
    assert set(df["variant"]) == set(VARIANTS)
    assert df.groupby(["variant", "seed"]).size().eq(EPISODES).all()
    runs = df.attrs["runs"]
    assert list(runs["status"]) == ["done"] * 4 + ["failed", "unfinished"]
    h = uavrelay.read_history(os.path.join(experiment, "runs", "etd3", "seed-1"))
    got = df[(df["variant"] == "etd3") & (df["seed"] == 1)].reset_index(drop=True)
    pd.testing.assert_frame_equal(got[h.columns], h)
    # The statistics run on it (6 episodes: too short to converge).
    assert not ua.episodes_to_convergence(df)["converged"].any()
    assert len(ua.learning_curves(df)) == len(VARIANTS) * EPISODES


def test_oracle_fraction_of_a_run(experiment):
    r = ua.oracle_fraction(experiment, "etd3", 0, episodes=1)
    assert r["fraction_defined"] and 0 < r["oracle_fraction"] <= 1  # TINY: normalised_min r3
    assert r["min_power_gap_db"] >= 0
    assert len(r["evaluation"]) == 1
    with pytest.raises(uavrelay.Error, match=r"seed-0: not a finished run \(failed\)"):
        ua.oracle_fraction(experiment, "etd3-no_per", 0)
    with pytest.raises(uavrelay.Error, match=r"seed-9: not a finished run \(missing\)"):
        ua.oracle_fraction(experiment, "etd3", 9)


def test_folders_that_are_not_experiments(tmp_path):
    with pytest.raises(uavrelay.Error, match="not an experiment folder .no such directory"):
        ua.load_experiment(tmp_path / "nothing")
    with pytest.raises(uavrelay.Error, match="not an experiment folder .no experiment.json"):
        ua.load_experiment(tmp_path)
    (tmp_path / "experiment.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(uavrelay.Error, match="not an uavrelay experiment"):
        ua.load_experiment(tmp_path)


def test_an_experiment_without_finished_runs(tmp_path):
    from uavrelay.experiments import layout

    doc = layout.new_experiment("seed: 0\n", 4, ["td3"], [0, 1], uavrelay.__version__)
    layout.write_json_atomic(str(tmp_path / "experiment.json"), doc)
    os.makedirs(layout.run_dir(tmp_path, "td3", 0))
    with pytest.warns(ua.ExperimentWarning):
        with pytest.raises(uavrelay.Error, match=r"no finished runs \(1 unfinished, 1 missing"):
            ua.load_experiment(tmp_path)


# -- baselines and convergence to the oracle flight ----------------------------------------

def test_oracle_convergence_episode_by_hand():
    episodes = [5, 10, 15, 20, 25, 30]
    # window 2: moving averages end at 10..30: 1.5, 5.5, 9, 9.5, 9.5 (target 9)
    assert ua.oracle_convergence_episode(episodes, [1, 2, 9, 9, 10, 9], 9, window=2) == 20
    assert ua.oracle_convergence_episode(episodes, [9, 9, 9, 9, 9, 9], 9, window=2) == 10
    # falls below at the end: never converged
    assert ua.oracle_convergence_episode(episodes, [9, 9, 9, 9, 9, 1], 9, window=2) is None
    assert ua.oracle_convergence_episode(episodes[:1], [9], 9, window=2) is None
    assert ua.oracle_convergence_episode(episodes, [9] * 6, float("nan"), window=2) is None


def test_run_baselines_and_oracle_convergence(experiment):
    with pytest.warns(ua.ExperimentWarning):
        df = ua.load_experiment(experiment)
    b = ua.run_baselines(experiment)
    assert os.path.exists(os.path.join(experiment, "baselines.json"))
    assert sorted(zip(b["variant"], b["seed"])) == [("etd3", 0), ("etd3", 1),
                                                    ("td3", 0), ("td3", 1)]
    # The baselines are those of each run's own scenario and evaluation seeds.
    run = os.path.join(experiment, "runs", "td3", "seed-1")
    agent = uavrelay.Agent.load(run)
    ref = uavrelay.baseline_returns(agent.make_env(), random_seed=1)
    row = b[(b["variant"] == "td3") & (b["seed"] == 1)].iloc[0]
    for policy in uavrelay.BASELINE_POLICIES:
        assert row[policy] == pytest.approx(ref[policy]["return"], rel=1e-9)
    # Same scenario (seed) for both variants: same baselines.
    assert b.groupby("seed")["oracle_flight"].nunique().eq(1).all()
    pd.testing.assert_frame_equal(ua.run_baselines(experiment), b)  # cached
    conv = ua.oracle_convergence(df, b)
    assert len(conv) == 4
    last = df.dropna(subset=["eval_return"]).groupby(["variant", "seed"])["eval_return"].last()
    for r in conv.itertuples():
        assert r.final_return == pytest.approx(last[(r.variant, r.seed)])
        assert r.final_fraction == pytest.approx(r.final_return / r.oracle_flight)
        assert r.converged == np.isfinite(r.convergence_episode)
    ratio = ua.oracle_convergence_ratio(df, b, "td3", "etd3", n_boot=200)
    assert ratio["paired"] and ratio["n_numerator"] == 2
    assert ratio["bound"] in ("exact", "lower", "upper", "none")
    with pytest.raises(ValueError, match="fraction: must be in"):
        ua.oracle_convergence(df, b, fraction=0)
    with pytest.raises(ValueError, match="variant 'ddpg'"):
        ua.oracle_convergence_ratio(df, b, "ddpg", "etd3")
