"""uavrelay.Agent: load, act, make_env, evaluate, bad input."""
import numpy as np
import pytest

import uavrelay

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")


@pytest.fixture(scope="module")
def agent(trained_run):
    return uavrelay.Agent.load(trained_run[0])


def test_attributes(agent, trained_run):
    out, history = trained_run
    assert agent.algorithm == "etd3" and agent.seed == 3 and agent.episodes_trained == 4
    assert agent.source == str(out / "checkpoint.bin")
    assert isinstance(agent.config, uavrelay.Config)
    assert agent.config.get("env.grid.cells") == 8
    assert agent.config.get("env.observation.mode") == "pca_stack"
    assert agent.config.seed == 3
    assert agent.agent_options["dense"] == [32, 32] and agent.agent_options["per"] is True
    assert agent.action_size == 3 and agent.num_uavs == 1
    assert agent.map_shape[0] == 8 and agent.vector_size == 3 * (1 + 1 + 5)
    assert "etd3" in repr(agent)
    # A checkpoint file loads the same as its folder.
    same = uavrelay.Agent.load(out / "checkpoint.bin")
    assert same.episodes_trained == 4


def test_act_is_deterministic_and_equal_across_loads(agent, trained_run):
    env = agent.make_env()
    obs, _ = env.reset(seed=1)
    a1, a2 = agent.act(obs), agent.act(obs)
    assert a1.dtype == np.float32 and a1.shape == (3,)
    assert np.all(np.abs(a1) <= 1)
    np.testing.assert_array_equal(a1, a2)
    np.testing.assert_array_equal(agent.act((obs["map"], obs["vector"])), a1)
    np.testing.assert_array_equal(agent(obs), a1)
    other = uavrelay.Agent.load(trained_run[0])
    np.testing.assert_array_equal(other.act(obs), a1)
    # float64 input is converted at the boundary.
    np.testing.assert_array_equal(
        agent.act({"map": obs["map"].astype(np.float64), "vector": list(obs["vector"])}), a1)


def test_explore_adds_seeded_noise(trained_run):
    a = uavrelay.Agent.load(trained_run[0], noise_seed=7)
    b = uavrelay.Agent.load(trained_run[0], noise_seed=7)
    obs, _ = a.make_env().reset(seed=2)
    na, nb = a.act(obs, explore=True), b.act(obs, explore=True)
    np.testing.assert_array_equal(na, nb)
    assert not np.array_equal(na, a.act(obs))
    a.reseed_noise(7)
    b.reseed_noise(7)
    np.testing.assert_array_equal(a.act(obs, explore=True), b.act(obs, explore=True))


def test_batch_of_observations(agent):
    env = agent.make_env()
    obs = [env.reset(seed=s)[0] for s in (1, 2, 3)]
    batch = {"map": np.stack([o["map"] for o in obs]),
             "vector": np.stack([o["vector"] for o in obs])}
    actions = agent.act(batch)
    assert actions.shape == (3, 3) and actions.dtype == np.float32
    for i, o in enumerate(obs):
        np.testing.assert_array_equal(actions[i], agent.act(o))


def test_make_env_runs_an_episode(agent):
    env = agent.make_env()
    assert isinstance(env, uavrelay.UavRelayEnv)
    assert env.observation_space["map"].shape == agent.map_shape
    obs, info = env.reset(seed=0)
    steps, total = 0, 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs))
        assert env.observation_space.contains(obs)
        steps += 1
        total += reward
        if terminated or truncated:
            break
    assert steps == 10 and np.isfinite(total)
    # Two environments of the same checkpoint see the same observations.
    a, _ = agent.make_env().reset(seed=4)
    b, _ = agent.make_env().reset(seed=4)
    np.testing.assert_array_equal(a["map"], b["map"])


def test_bad_observations(agent):
    env = agent.make_env()
    obs, _ = env.reset(seed=0)
    rows, cols = agent.map_shape
    with pytest.raises(ValueError, match=rf"must have shape \({rows}, {cols}\).*got \(4, 4\)"):
        agent.act({"map": np.zeros((4, 4), np.float32), "vector": obs["vector"]})
    with pytest.raises(ValueError, match="vector"):
        agent.act({"map": obs["map"], "vector": obs["vector"][:-1]})
    with pytest.raises(ValueError, match=r"obs\['map'\]\[0, 1\]: must be finite, got nan"):
        bad = obs["map"].copy()
        bad[0, 1] = np.nan
        agent.act({"map": bad, "vector": obs["vector"]})
    with pytest.raises(ValueError, match="missing"):
        agent.act({"map": obs["map"]})
    with pytest.raises(TypeError, match="obs"):
        agent.act(obs["map"])
    with pytest.raises(ValueError, match="shape"):
        agent.act({"map": np.zeros(5), "vector": obs["vector"]})
    with pytest.raises(TypeError):
        uavrelay.Agent(object())


def test_evaluate_against_the_oracle(agent, trained_run):
    _, history = trained_run
    df = agent.evaluate(episodes=2)
    assert len(df) == 2 and df["episode"].tolist() == [0, 1]
    for col in ("seed", "steps", "return", "min_user_power_dbm", "oracle_fraction",
                "min_power_gap_db", "uav0_x", "uav0_y", "uav0_z", "oracle_uav0_x"):
        assert col in df.columns, col
    assert (df["steps"] == 10).all()
    assert np.isfinite(df["oracle_fraction"]).all()
    assert df.attrs["mean_return"] == pytest.approx(df["return"].mean())
    assert df.attrs["mean_oracle_fraction"] == pytest.approx(df["oracle_fraction"].mean())
    assert df.attrs["episodes_trained"] == 4
    # The first evaluation episode is the one the trainer ran after episode 4.
    assert df["seed"].iloc[0] == uavrelay._rl.evaluation_seed(3, 0)
    assert df["return"].iloc[0] == pytest.approx(history["eval_return"].iloc[-1], rel=1e-9)
    no_oracle = agent.evaluate(episodes=1, oracle=False)
    assert np.isnan(no_oracle["oracle_fraction"]).all()
    assert np.isnan(no_oracle.attrs["mean_oracle_fraction"])
    assert no_oracle["return"].iloc[0] == df["return"].iloc[0]
    with pytest.raises(ValueError, match="episodes"):
        agent.evaluate(episodes=0)
