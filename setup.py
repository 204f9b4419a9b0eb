"""Builds uavrelay._core, _rl and their shared libraries with CMake
(pip install --no-build-isolation .).

The extension is configured and built by the project's CMakeLists.txt; set
UAVRELAY_BUILD_DIR to reuse an existing CMake build tree (the Makefile does),
otherwise a tree under build/pip is used. CMAKE_ARGS adds configure flags.
"""
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("UAVRELAY_BUILD_DIR", ROOT / "build" / "pip"))
        build_dir.mkdir(parents=True, exist_ok=True)
        if not (build_dir / "CMakeCache.txt").exists():
            args = [
                "cmake", "-S", str(ROOT), "-B", str(build_dir),
                "-DCMAKE_BUILD_TYPE=Release",
                f"-DPython_EXECUTABLE={sys.executable}",
                "-DUAVRELAY_BUILD_TESTS=OFF", "-DUAVRELAY_BUILD_BENCH=OFF",
            ]
            if shutil.which("ninja"):
                args += ["-G", "Ninja"]
            args += shlex.split(os.environ.get("CMAKE_ARGS", ""))
            subprocess.check_call(args)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 2))
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "uavrelay_python",
                               "-j", jobs])
        # The extension name is uavrelay._core; its sibling _rl (when the agents
        # are built) goes into the same folder, and the shared libraries they
        # load from $ORIGIN/lib (libuavrelay.so, libuavrelay_rl.so and the GDAL
        # plug-in libuavrelay_gdal.so) into its lib/ folder.
        target_dir = Path(self.get_ext_fullpath(ext.name)).parent
        target_dir.mkdir(parents=True, exist_ok=True)
        for pattern, required in (("_core*.so", True), ("lib/libuavrelay.so", True),
                                  ("lib/libuavrelay_gdal.so", True), ("_rl*.so", False),
                                  ("lib/libuavrelay_rl.so", False)):
            built = list((build_dir / "python" / "uavrelay").glob(pattern))
            if not built:
                if not required:
                    continue
                raise RuntimeError(
                    f"CMake did not produce {pattern} in {build_dir}/python/uavrelay")
            target = target_dir / Path(pattern).parent / built[0].name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(built[0], target)


setup(ext_modules=[CMakeExtension("uavrelay._core")], cmdclass={"build_ext": CMakeBuild})
