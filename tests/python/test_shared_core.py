"""One copy of the core in a process: uavrelay._core, uavrelay._rl and the GDAL
raster plug-in all use the one libuavrelay.so (CMakeLists.txt, docs/usage.md).

A fresh interpreter loads all three (an agent's module, a DEM read through the
plug-in) and reads its memory map (/proc/self/maps): libuavrelay.so is mapped
from one file, and a core function has one address whichever module takes it.
The dynamic symbol tables of the modules and the plug-in define no core
function: they only refer to libuavrelay.so's.
"""
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import uavrelay
import uavrelay.sample_data

# Not resolved: make test-asan-python runs a tree of symbolic links to the sources
# beside the instrumented modules.
PACKAGE = Path(uavrelay.__file__).parent
# Functions of the core (not inline), as nm -C spells them.
CORE_FUNCTIONS = ("uavrelay::Terrain::FromFile(", "uavrelay::SimdEnabled()",
                  "uavrelay::Terrain::FromArray(", "uavrelay::SetRasterBackend(")


def _run(code):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(PACKAGE.parent)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


MAPPED = """
import os


def mapped(prefix):
    files = set()
    for line in open("/proc/self/maps"):
        parts = line.split()
        if len(parts) >= 6 and os.path.basename(parts[5]).startswith(prefix):
            files.add(os.path.realpath(parts[5]))
    return sorted(files)
"""


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="needs the agents (uavrelay._rl)")
def test_core_modules_and_plugin_share_one_libuavrelay(tmp_path):
    dem = str(uavrelay.sample_data.write_jacksboro_geotiff(tmp_path / "dem.tif"))
    seen = _run(MAPPED + textwrap.dedent(f"""
        import json
        import uavrelay
        from uavrelay import _core
        from uavrelay._rl_loader import rl
        rl_module = rl()
        uavrelay.Terrain.from_file({dem!r}, size_m=4000.0, cells=8)
        print(json.dumps({{
            "core": mapped("libuavrelay.so"), "rl": mapped("libuavrelay_rl.so"),
            "plugin": mapped("libuavrelay_gdal.so"),
            "plugin_loaded": _core.raster_plugin_loaded(),
            "plugin_path": os.path.realpath(_core.raster_plugin_path()),
            "address_core": _core._core_symbol_address(),
            "address_rl": rl_module._core_symbol_address()}}))
    """))
    assert len(seen["core"]) == 1, seen["core"]
    assert len(seen["rl"]) == 1, seen["rl"]
    assert seen["plugin_loaded"] and seen["plugin"] == [seen["plugin_path"]]
    # The plug-in sits beside the core library.
    assert Path(seen["plugin_path"]).parent == Path(seen["core"][0]).parent
    assert seen["address_core"] == seen["address_rl"] != 0


def test_import_uavrelay_does_not_load_the_raster_plugin():
    seen = _run("""
        import json
        from uavrelay import _core
        import uavrelay
        uavrelay.coverage_map(uavrelay.Terrain.synthetic(size_m=2000.0, cells=8),
                              uavrelay.RadioModel(), (1000.0, 1000.0, 100.0))
        print(json.dumps({"loaded": _core.raster_plugin_loaded(),
                          "gdal": "libgdal" in open("/proc/self/maps").read()}))
    """)
    assert seen == {"loaded": False, "gdal": False}


def _defined_symbols(path):
    out = subprocess.run(["nm", "-DC", "--defined-only", str(path)], capture_output=True,
                         text=True, check=True).stdout
    return out


@pytest.mark.skipif(shutil.which("nm") is None, reason="needs nm (binutils)")
def test_only_libuavrelay_defines_the_core_functions():
    lib = PACKAGE / "lib"
    core = _defined_symbols(lib / "libuavrelay.so")
    for name in CORE_FUNCTIONS:
        assert name in core, f"libuavrelay.so does not define {name}"
    users = [lib / "libuavrelay_gdal.so", *PACKAGE.glob("_core*.so")]
    if uavrelay.HAS_RL:
        users += [lib / "libuavrelay_rl.so", *PACKAGE.glob("_rl*.so")]
    for path in users:
        defined = _defined_symbols(path)
        for name in CORE_FUNCTIONS:
            assert name not in defined, f"{path.name} defines its own {name}"


def test_a_missing_raster_plugin_is_an_error_naming_the_file(tmp_path):
    missing = tmp_path / "no-such-plugin.so"
    env = dict(os.environ, UAVRELAY_RASTER_PLUGIN=str(missing))
    env["PYTHONPATH"] = os.pathsep.join(
        [str(PACKAGE.parent)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    code = textwrap.dedent("""
        import uavrelay
        try:
            uavrelay.Terrain.from_file("dem.tif")
        except uavrelay.Error as e:
            print(e)
    """)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert f"raster files need the plug-in {missing}" in proc.stdout
