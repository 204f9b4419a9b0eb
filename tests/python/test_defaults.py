"""Defaults and names are defined once, in C++: the Python package, the
configuration and the command line read them from the library."""
import uavrelay
from uavrelay import _core, cli


def test_names_come_from_the_library():
    assert uavrelay.ALGORITHMS == tuple(_core.agent_algorithms()) == ("td3", "td3_pca", "etd3")
    assert uavrelay.DIFFRACTION_METHODS == tuple(_core.diffraction_methods())
    assert "bullington" in uavrelay.DIFFRACTION_METHODS
    assert uavrelay.OBSERVATION_MODES == ("raw", "pca", "pca_stack")
    for mode in uavrelay.OBSERVATION_MODES:
        assert uavrelay.default_config([f"env.observation.mode={mode}"])
        assert uavrelay.agent_options(overrides={"agent.observation": mode})["observation"] == mode


def test_the_configuration_defaults_are_the_radio_models():
    radio = uavrelay.RadioModel()
    config = uavrelay.default_config()
    for key in ("carrier_hz", "diffraction", "earth_k", "forest_loss_db", "canopy_height_m"):
        assert config.get(f"env.radio.{key}") == getattr(radio, key), key


def test_options_the_command_line_does_not_give_keep_the_library_defaults(tmp_path):
    parser = cli.build_parser()
    args = parser.parse_args(["coverage", "--out", str(tmp_path / "m.npy")])
    for name in (*cli.RADIO_ARGS, "tx_power_dbm", "rx_height_m"):
        assert getattr(args, name) is None, name
    assert repr(cli.radio_from_args(args)) == repr(uavrelay.RadioModel())
    given = parser.parse_args(["coverage", "--out", "m.npy", "--earth-k", "1.0",
                               "--diffraction", "deygout"])
    radio = cli.radio_from_args(given)
    assert (radio.earth_k, radio.diffraction) == (1.0, "deygout")
    assert radio.carrier_hz == uavrelay.RadioModel().carrier_hz
    # The help shows the library's values.
    text = parser._subparsers._group_actions[0].choices["coverage"].format_help()
    assert f"default {uavrelay.RadioModel().diffraction}" in text
    assert f"default {uavrelay.coverage_defaults()['tx_power_dbm']:g} dBm" in text


def test_coverage_defaults_are_the_coverage_maps():
    terrain = uavrelay.Terrain.synthetic(cells=16, seed=1)
    radio = uavrelay.RadioModel()
    d = uavrelay.coverage_defaults()
    a = uavrelay.coverage_map(terrain, radio, (14000, 14000, 120))
    b = uavrelay.coverage_map(terrain, radio, (14000, 14000, 120), tx_power_dbm=d["tx_power_dbm"],
                              rx_height_m=d["rx_height_m"], link=d["link"])
    assert (a == b).all()
    c = uavrelay.coverage_map(terrain, radio, (14000, 14000, 120),
                              tx_power_dbm=d["tx_power_dbm"] + 1.0)
    assert abs(float((c - a).mean()) - 1.0) < 1e-4


def test_terrain_defaults_are_the_terrains(tmp_path):
    d = uavrelay.terrain_defaults()
    t = uavrelay.Terrain.synthetic()
    assert (t.cells, t.size_m) == (d["cells"], d["size_m"])
    explicit = uavrelay.Terrain.synthetic(size_m=d["size_m"], cells=d["cells"],
                                          relief_m=d["relief_m"],
                                          forest_fraction=d["forest_fraction"])
    assert (t.elevation == explicit.elevation).all() and (t.forest == explicit.forest).all()
    args = cli.build_parser().parse_args(["coverage", "--out", str(tmp_path / "m.npy")])
    for name in ("cells", "size_m", "relief_m", "forest_fraction", "forest_classes",
                 "forest_resampling"):
        assert getattr(args, name) is None, name
    from_cli = cli.load_terrain(args)
    assert (from_cli.elevation == t.elevation).all()
