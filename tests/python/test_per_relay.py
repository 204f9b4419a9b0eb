"""PerRelayPolicy: a one-relay run flying every relay of a team from each
relay's view. With one relay its view is the environment's own vector, so
its actions are the run's; on a team suite it is benchmarked like a run."""
import numpy as np
import pytest

import uavrelay
from benchmark_setup import build_setting_suite, train_tiny
from uavrelay.per_relay import ViewParams, relay_vector

RELATIVE = {"env.observation.vector": "relative", "agent.conv_channels": [],
            "agent.conv_kernels": [], "agent.conv_strides": [], "env.observation.mode": "raw"}


@pytest.fixture(scope="module")
def run(tmp_path_factory, repo_root):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    return train_tiny(repo_root, tmp_path_factory.mktemp("runs") / "one", overrides=RELATIVE)


def test_with_one_relay_its_view_is_the_environments_vector(run):
    for view in ("team", "cell", "group"):
        policy = uavrelay.PerRelayPolicy(run, view=view)
        env = policy.agent.make_env()
        act = policy.bind(env)
        obs, info = env.reset(seed=4)
        for step in range(4):
            mine = relay_vector(ViewParams(env.config), env.core, env.core.scenario,
                                env.core.info, 0, view)
            np.testing.assert_allclose(mine, obs["vector"], rtol=0, atol=1e-6)
            np.testing.assert_allclose(act(obs), policy.agent.act(obs), rtol=0, atol=1e-6)
            obs, *_ = env.step(act(obs))


def test_a_team_suite_scores_it_like_a_run(run, repo_root):
    suite = build_setting_suite(repo_root, {"env.uavs.count": 3,
                                            "env.uavs.min_separation_m": 500.0,
                                            **{k: v for k, v in RELATIVE.items()
                                               if k.startswith("env.")}}, "three", count=2)
    doc = uavrelay.benchmark(uavrelay.PerRelayPolicy(run, view="cell"), suite)
    (block,) = doc["suites"]
    assert doc["agent"]["algorithm"].endswith("per relay (cell view)")
    assert block["summary"]["policy"]["separation"]["final_too_close"] == 0
    assert len(block["scenarios"]) == 2


def test_the_group_view_shows_each_relay_its_own_group(run):
    policy = uavrelay.PerRelayPolicy(run, view="group")
    env = uavrelay.UavRelayEnv(policy.agent.config.with_overrides(
        {"env.uavs.count": 2, "env.uavs.min_separation_m": 500.0}))
    obs, info = env.reset(seed=3)
    seen = np.asarray(env.scenario["observed_users"], float)
    labels, _ = uavrelay.partition.kmeans(seen[:, :2], 2)
    area = env.core.terrain.size_m
    shown = []
    for u in range(2):
        me = np.asarray(env.scenario["uavs"], float)[u]
        v = relay_vector(ViewParams(env.config), env.core, env.scenario, info, u, "group",
                         np.flatnonzero(labels == u))
        users = v.reshape(-1, 3)[2:, :2] * area + me[:2]
        shown.append({int(np.argmin(np.linalg.norm(seen[:, :2] - p, axis=1))) for p in users})
    assert shown[0] == set(np.flatnonzero(labels == 0).tolist())
    assert shown[1] == set(np.flatnonzero(labels == 1).tolist())
    assert policy.bind(env)(obs).shape == (6,)


def test_the_shield_keeps_a_team_from_being_held(run, repo_root):
    suite = build_setting_suite(repo_root, {"env.uavs.count": 3,
                                            "env.uavs.min_separation_m": 1500.0,
                                            **{k: v for k, v in RELATIVE.items()
                                               if k.startswith("env.")}}, "held", count=3)
    held = {}
    for shield in (False, True):
        doc = uavrelay.benchmark(uavrelay.PerRelayPolicy(run, view="team", shield=shield), suite)
        held[shield] = doc["suites"][0]["summary"]["policy"]["separation"]["blocked_steps"]
    assert held[True] == 0
    assert held[False] > 0   # without it, the team view's relays press together


def test_it_refuses_what_it_cannot_fly(run, tmp_path, repo_root):
    with pytest.raises(ValueError, match="view: must be one of team, cell, group, got 'all'"):
        uavrelay.PerRelayPolicy(run, view="all")
    two = train_tiny(repo_root, tmp_path / "two", overrides={"env.uavs.count": 2})
    with pytest.raises(ValueError, match=r"env.uavs.count is 2 \(need 1\).*vector is 'absolute'"):
        uavrelay.PerRelayPolicy(two)


def test_the_cli_flies_every_view_and_names_the_shield(run, repo_root, tmp_path, capsys):
    from uavrelay import cli

    path = tmp_path / "pair.json.gz"
    team = {"env.uavs.count": 2, "env.uavs.min_separation_m": 500.0,
            **{k: v for k, v in RELATIVE.items() if k.startswith("env.")}}
    build_setting_suite(repo_root, team, "pair", count=1, out=path)
    out = tmp_path / "b.json"
    assert cli.main(["benchmark", str(run), "--per-relay", "group", "--no-shield",
                     "--suite", str(path), "--json", str(out)]) == 0
    assert "per relay (group view, no shield)" in out.read_text()
    capsys.readouterr()
    assert cli.main(["benchmark", str(run), "--no-shield", "--suite", str(path)]) == 2
    assert "--no-shield needs --per-relay VIEW" in capsys.readouterr().err
