"""The tiny setting of the benchmark tests: configs/quick.yaml on an 8 km area
with 8 x 8 cells (1 km), 10-step episodes and 5 users, so that the oracle
flight (1 km and 30 m per step) reaches the oracle's position within the
episode; a suite of 3 scenarios on 2 synthetic terrains."""
from training_config import TINY, quick_yaml

SETTING = {**TINY, "env.area_m": 8000.0, "env.users.max_spread_m": 4000.0}
ENV_SETTING = {k: v for k, v in SETTING.items() if k.startswith("env.")}
TERRAINS = [{"env.terrain.source": "synthetic", "env.terrain.seed": 1000003},
            {"env.terrain.source": "synthetic", "env.terrain.seed": 1000004}]


def build_tiny_suite(repo_root, out=None, name="tiny", count=3):
    import uavrelay.benchmark

    return uavrelay.benchmark.build_suite(name, quick_yaml(repo_root), overrides=ENV_SETTING,
                                          count=count, first_seed=500, terrains=TERRAINS,
                                          description="the tests' tiny suite", out=out)


def train_tiny(repo_root, out, seed=3, episodes=2, overrides=None):
    import uavrelay

    uavrelay.train(quick_yaml(repo_root), algo="etd3", seed=seed, episodes=episodes, out=out,
                   progress=False, overrides={**SETTING, **(overrides or {})})
    return out


def build_setting_suite(repo_root, overrides, name, out=None, count=3, **kwargs):
    """A tiny suite of another setting: the tiny setting with ``overrides`` on top."""
    import uavrelay.benchmark

    return uavrelay.benchmark.build_suite(name, quick_yaml(repo_root),
                                          overrides={**ENV_SETTING, **overrides}, count=count,
                                          first_seed=500, terrains=TERRAINS, out=out, **kwargs)


def raw_envs(suite):
    """The environments of a suite's scenarios on the defaults with raw maps."""
    import uavrelay
    from uavrelay.benchmark.scenarios import ScenarioEnvs

    return ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))


def check_table_plot_and_json(doc, tmp_path, labels):
    """The result document serialises, its table holds ``labels`` and its plot is a PNG."""
    import json

    import uavrelay.benchmark as bench

    back = json.loads(json.dumps(doc, allow_nan=False))
    assert back == doc
    table = bench.format_table(doc)
    for label in labels:
        assert label in table, label
    png = bench.cdf_plot(doc, tmp_path / "cdf.png")
    assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    return table
