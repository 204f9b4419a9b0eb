"""``import uavrelay`` loads neither LibTorch nor GDAL (bindings/module.cpp).

Each case runs in a fresh interpreter and reads the process's own memory
map (/proc/self/maps) for the shared libraries it loaded: the environment and
coverage maps leave LibTorch and GDAL out, a raster file brings in GDAL only,
and the agents' module (uavrelay._rl) LibTorch. A VectorEnvironment whose
configuration names a DEM reads it on OpenMP threads (libuavrelay_gdal.so,
loaded without Python).
"""
import json
import os
import subprocess
import sys
import textwrap

import pytest

import uavrelay
import uavrelay.sample_data

PACKAGE_PARENT = os.path.dirname(os.path.dirname(uavrelay.__file__))

PROBE = textwrap.dedent("""
    import json, sys
    maps = open("/proc/self/maps").read()
    print(json.dumps({"torch": "libtorch_cpu" in maps or "libc10" in maps,
                      "gdal": "libgdal" in maps,
                      "modules": sorted(m for m in sys.modules if m.startswith("uavrelay._"))}))
""")


def _run(code):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [PACKAGE_PARENT] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code) + PROBE], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_environment_and_coverage_maps_load_neither_libtorch_nor_gdal():
    loaded = _run("""
        import uavrelay
        terrain = uavrelay.Terrain.synthetic(cells=16, seed=1)
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (500.0, 500.0, 120.0))
        env = uavrelay.UavRelayEnv({"env.grid.cells": 8, "env.episode.steps": 3})
        obs, info = env.reset(seed=0)
        env.step(env.action_space.sample())
        uavrelay.agent_options(algo="etd3")
        assert issubclass(uavrelay.TrainingError, uavrelay.Error)
    """)
    assert loaded == {"torch": False, "gdal": False,
                      "modules": ["uavrelay._core", "uavrelay._rl_loader", "uavrelay._validate"]}


def test_a_raster_file_loads_gdal_and_not_libtorch(tmp_path):
    dem = str(uavrelay.sample_data.write_jacksboro_geotiff(tmp_path / "dem.tif"))
    out = str(tmp_path / "map.tif")
    loaded = _run(f"""
        import numpy as np, uavrelay
        terrain = uavrelay.Terrain.from_file({dem!r}, size_m=4000.0, cells=16)
        assert terrain.cells == 16 and terrain.crs_wkt
        cmap = uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (2000.0, 2000.0, 120.0))
        uavrelay.write_geotiff({out!r}, cmap, terrain, "received power")
        back = uavrelay.Terrain.from_file({out!r}, size_m=4000.0, cells=16)
        assert np.allclose(np.asarray(back.elevation), cmap, atol=1e-3)
    """)
    assert loaded["gdal"] and not loaded["torch"]
    assert "uavrelay._rl" not in loaded["modules"]


def test_a_raster_error_keeps_its_type_and_message():
    with pytest.raises(uavrelay.Error, match="no-such-dem.tif"):
        uavrelay.Terrain.from_file("/nonexistent/no-such-dem.tif")
    with pytest.raises(ValueError, match="size_m"):
        uavrelay.Terrain.from_file("/nonexistent/no-such-dem.tif", size_m=-1.0)


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
def test_a_checkpoint_loads_libtorch():
    loaded = _run("""
        import uavrelay
        try:
            uavrelay.checkpoint_info("/nonexistent/run")
        except uavrelay.Error:
            pass
    """)
    assert loaded["torch"] and "uavrelay._rl" in loaded["modules"]


def test_environments_built_on_threads_read_their_dem(tmp_path):
    """A VectorUavRelayEnv builds its environments on OpenMP threads, each reading the
    configuration's DEM through the GDAL plug-in libuavrelay_gdal.so; no thread waits on the GIL (a
    deadlock would end this test at its timeout)."""
    dem = str(uavrelay.sample_data.write_jacksboro_geotiff(tmp_path / "dem.tif"))
    loaded = _run(f"""
        import numpy as np, uavrelay
        config = {{"env.terrain.source": "file", "env.terrain.dem_path": {dem!r},
                  "env.area_m": 4000.0, "env.grid.cells": 8, "env.episode.steps": 3,
                  "env.users.max_spread_m": 2000.0}}
        venv = uavrelay.VectorUavRelayEnv(config, num_envs=4, num_threads=2)
        obs, info = venv.reset(seed=0)
        venv.step(np.zeros((4, venv.single_action_space.shape[0]), dtype=np.float32))
        one = uavrelay.UavRelayEnv(config)
        assert np.array_equal(np.asarray(one.terrain.elevation),
                              np.asarray(uavrelay.Terrain.from_file({dem!r}, size_m=4000.0,
                                                                    cells=8).elevation))
    """)
    assert loaded["gdal"] and not loaded["torch"]
