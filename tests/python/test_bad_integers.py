"""Integers beyond the C++ types are ValueErrors naming the argument.

pybind11's own integer caster turns a Python int that does not fit the C++
type (``Terrain.synthetic(cells=2**40)``, ``reset(seed=2**70)``) into a
TypeError "incompatible function arguments" that names neither the argument
nor the range. Every integer parameter of ``uavrelay._core`` goes through
``bindings/int_arg.hpp`` instead. ``test_every_integer_parameter_is_covered``
reads the signatures of the whole module, so a new integer parameter without
a case here fails.
"""
import inspect
import re

import numpy as np
import pytest

import uavrelay
from uavrelay import _core

if uavrelay.HAS_RL:
    from uavrelay import _rl

SMALL_ENV = {"env.grid.cells": 8, "env.episode.steps": 5, "env.users.count": 3,
             "env.observation.mode": "raw"}

HUGE = [2 ** 70, 2 ** 64, -2 ** 70, np.uint64(2 ** 64 - 1)]


def _integer_parameters():
    """{"Qualname.parameter"} for every int, Optional[int] or List[int] parameter."""
    signature = re.compile(r"^(?:\d+\. )?(\w*)\((.*)\) ->", re.M)
    integer = re.compile(r"\s*(\w+): (int|Optional\[int\]|List\[int\])(?![\w\[])")
    found = set()

    def scan_doc(qualname, doc, setter=False):
        for match in signature.finditer(doc or ""):
            for part in re.split(r",\s*(?![^\[]*\])", match.group(2)):
                m = integer.match(part)
                if m:  # a property setter's value is its "arg1"
                    found.add(qualname if setter else f"{qualname}.{m.group(1)}")

    # _core and the agents' _rl.
    members = dict(vars(_core))
    if uavrelay.HAS_RL:
        members.update(vars(_rl))
    for name, obj in members.items():
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if isinstance(member, property):
                    if member.fset is not None:
                        scan_doc(f"{name}.{attr}", member.fset.__doc__, setter=True)
                elif attr == "__init__" or not attr.startswith("__"):
                    scan_doc(f"{name}.{attr}", getattr(member, "__doc__", None)
                             if not isinstance(member, staticmethod)
                             else member.__func__.__doc__)
        elif callable(obj):
            scan_doc(name, getattr(obj, "__doc__", None))
    return found


@pytest.fixture(scope="module")
def core_env():
    e = _core.Environment(uavrelay.Config(SMALL_ENV))
    e.reset(seed=1)
    return e


@pytest.fixture(scope="module")
def core_vec():
    v = _core.VectorEnvironment(uavrelay.Config(SMALL_ENV), 2)
    v.reset(seed=1)
    return v


@pytest.fixture(scope="module")
def core_agent(trained_run):
    out, _ = trained_run
    return _rl.TrainedAgent.load(str(out))


def _cases(request):
    """{"Qualname.parameter": callable(value)} for every integer parameter."""
    env = lambda: request.getfixturevalue("core_env")  # noqa: E731
    vec = lambda: request.getfixturevalue("core_vec")  # noqa: E731
    agent = lambda: request.getfixturevalue("core_agent")  # noqa: E731
    x = np.random.default_rng(0).normal(size=(20, 4))
    cases = {
        "Terrain.synthetic.cells": lambda v: _core.Terrain.synthetic(cells=v),
        "Terrain.synthetic.seed": lambda v: _core.Terrain.synthetic(cells=8, seed=v),
        "Terrain.from_file.cells": lambda v: _core.Terrain.from_file("none.tif", cells=v),
        "Terrain.from_file.band": lambda v: _core.Terrain.from_file("none.tif", band=v),
        "Terrain.from_file.forest_classes":
            lambda v: _core.Terrain.from_file("none.tif", forest_classes=[1, v]),
        "coverage_map.num_threads": lambda v: _core.coverage_map(
            _core.Terrain.synthetic(cells=8), _core.RadioModel(), [100.0, 100.0, 100.0],
            num_threads=v),
        "Config.seed": lambda v: setattr(uavrelay.Config(), "seed", v),
        "Environment.reset.seed": lambda v: env().reset(seed=v),
        "VectorEnvironment.__init__.num_envs":
            lambda v: _core.VectorEnvironment(uavrelay.Config(SMALL_ENV), v),
        "VectorEnvironment.__init__.num_threads":
            lambda v: _core.VectorEnvironment(uavrelay.Config(SMALL_ENV), 2, num_threads=v),
        "VectorEnvironment.reset.seed": lambda v: vec().reset(seed=v),
        "best_position.grid_xy": lambda v: _core.best_position(env(), grid_xy=v),
        "best_position.grid_z": lambda v: _core.best_position(env(), grid_z=v),
        "best_position.refinements": lambda v: _core.best_position(env(), refinements=v),
        "best_position.sweeps": lambda v: _core.best_position(env(), sweeps=v),
        "best_position.num_threads": lambda v: _core.best_position(env(), num_threads=v),
        "baseline_returns.episodes": lambda v: _core.baseline_returns(env(), episodes=v),
        "baseline_returns.seed_offset": lambda v: _core.baseline_returns(env(), seed_offset=v),
        "baseline_returns.random_seed": lambda v: _core.baseline_returns(env(), random_seed=v),
        "baseline_returns.grid_xy": lambda v: _core.baseline_returns(env(), grid_xy=v),
        "baseline_returns.grid_z": lambda v: _core.baseline_returns(env(), grid_z=v),
        "baseline_returns.refinements": lambda v: _core.baseline_returns(env(), refinements=v),
        "IncrementalPCA.__init__.n_components": lambda v: _core.IncrementalPCA(n_components=v),
        "IncrementalPCA.__init__.batch_size": lambda v: _core.IncrementalPCA(batch_size=v),
        "IncrementalPCA.fit.batch_size": lambda v: _core.IncrementalPCA().fit(x, batch_size=v),
        "IncrementalPCA.fit_transform.batch_size":
            lambda v: _core.IncrementalPCA().fit_transform(x, batch_size=v),
        "MapCompressor.__init__.grid": lambda v: _core.MapCompressor(v),
        "MapCompressor.__init__.n_components":
            lambda v: _core.MapCompressor(8, n_components=v),
        "MapCompressor.__init__.stack_depth": lambda v: _core.MapCompressor(8, stack_depth=v),
        "MapCompressor.__init__.fit_batch_maps":
            lambda v: _core.MapCompressor(8, fit_batch_maps=v),
    }
    if uavrelay.HAS_RL:
        cases.update({
            "Trainer.__init__.seed": lambda v: _rl.Trainer(uavrelay.Config(), seed=v),
            "Trainer.__init__.episodes": lambda v: _rl.Trainer(uavrelay.Config(), episodes=v),
            "TrainedAgent.load.noise_seed":
                lambda v: _rl.TrainedAgent.load("none", noise_seed=v),
            "TrainedAgent.reseed_noise.seed": lambda v: agent().reseed_noise(v),
            "TrainedAgent.evaluate.episodes": lambda v: agent().evaluate(episodes=v),
            "TrainedAgent.evaluate.seed_offset":
                lambda v: agent().evaluate(episodes=1, oracle=False, seed_offset=v),
            "evaluation_seed.run_seed": lambda v: _rl.evaluation_seed(v, 0),
            "evaluation_seed.episode_index": lambda v: _rl.evaluation_seed(0, v),
        })
    return cases


def test_every_integer_parameter_is_covered(request):
    found = _integer_parameters()
    assert "Terrain.synthetic.cells" in found, sorted(found)  # the scan itself works
    assert found == set(_cases(request)), (
        f"without a case: {sorted(found - set(_cases(request)))}; "
        f"stale cases: {sorted(set(_cases(request)) - found)}")


@pytest.mark.parametrize("value", HUGE, ids=["2**70", "2**64", "-2**70", "np.uint64_max"])
def test_huge_integers_are_value_errors_naming_the_argument(request, value):
    for key, call in sorted(_cases(request).items()):
        parameter = key.rsplit(".", 1)[1]
        if isinstance(value, np.uint64) and parameter in ("seed", "run_seed", "noise_seed",
                                                          "seed_offset", "random_seed"):
            continue  # 2**64 - 1 is a valid unsigned 64-bit seed
        with pytest.raises(ValueError) as info:
            call(value)
        message = str(info.value)
        assert message.startswith(parameter + ":") or f" {parameter}" in message, (key, message)


@pytest.mark.parametrize("key, call", [
    ("seed", lambda v: _core.Terrain.synthetic(cells=8, seed=v)),
    ("seed", lambda v: setattr(uavrelay.Config(), "seed", v)),
])
def test_negative_seeds_are_value_errors(key, call):
    with pytest.raises(ValueError, match=key):
        call(-1)


def test_the_message_names_the_range_and_the_value():
    with pytest.raises(ValueError) as info:
        uavrelay.Terrain.synthetic(cells=2 ** 40)
    assert str(info.value) == ("cells: must be an integer in [-2147483648, 2147483647], "
                               "got 1099511627776")
    with pytest.raises(ValueError) as info:
        _core.Terrain.synthetic(cells=8, seed=-3)
    assert str(info.value) == "seed: must be an integer in [0, 18446744073709551615], got -3"


def test_integer_like_values_are_still_accepted(core_env):
    assert uavrelay.Terrain.synthetic(cells=np.int64(8), seed=np.uint64(2 ** 64 - 1)).cells == 8
    assert uavrelay.Terrain.synthetic(cells=np.int32(8), seed=True).cells == 8
    core_env.reset(seed=np.uint64(2 ** 64 - 1))
    config = uavrelay.Config()
    config.seed = np.int64(2 ** 63 - 1)
    assert config.seed == 2 ** 63 - 1


@pytest.mark.parametrize("value", [2.5, "8", None, [8]])
def test_non_integers_stay_type_errors(value):
    with pytest.raises(TypeError):
        uavrelay.Terrain.synthetic(cells=value)


def test_public_wrappers_name_the_argument(core_env):
    env = uavrelay.UavRelayEnv(overrides=SMALL_ENV)
    env.reset(seed=5)
    twin = uavrelay.UavRelayEnv(overrides=SMALL_ENV)
    twin.reset(seed=5)
    with pytest.raises(ValueError, match="^seed: "):
        env.reset(seed=2 ** 70)
    # The rejected reset left the action space's generator alone.
    np.testing.assert_array_equal(env.action_space.sample(), twin.action_space.sample())
    obs, _ = env.reset(seed=1)  # still usable
    assert obs["map"].shape == (8, 8)
    vec = uavrelay.VectorUavRelayEnv(num_envs=2, overrides=SMALL_ENV)
    with pytest.raises(ValueError, match="^seed: "):
        vec.reset(seed=-2 ** 70)
    with pytest.raises(ValueError, match="grid_xy"):
        uavrelay.best_position(core_env, grid_xy=2 ** 70)
