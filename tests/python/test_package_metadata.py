"""pyproject.toml names every Python package the library imports.

The imports are read from the package's sources (every ``import`` and
``from ... import`` statement, at any depth, so the lazy ones count too);
the standard library and uavrelay itself are left out; what remains must be
a dependency or an optional dependency, and every listed dependency must be
imported somewhere (no stale entries). Run from a source checkout.
"""
import ast
import os
import sys
import tomllib

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKAGE = os.path.join(ROOT, "python", "uavrelay")
# Import name -> distribution name, where they differ.
DISTRIBUTION = {"yaml": "PyYAML", "osgeo": "GDAL"}


def _imports():
    found = {}
    for folder, _, files in os.walk(PACKAGE):
        for name in files:
            if not name.endswith(".py"):
                continue
            path = os.path.join(folder, name)
            for node in ast.walk(ast.parse(open(path).read(), path)):
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and not node.level:
                    names = [node.module]
                else:
                    continue
                for n in names:
                    found.setdefault(n.split(".")[0], os.path.relpath(path, ROOT))
    return found


def _third_party(imports):
    return {DISTRIBUTION.get(m, m).lower(): where for m, where in imports.items()
            if m not in sys.stdlib_module_names and m not in ("uavrelay", "__future__")}


def _declared():
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        project = tomllib.load(f)["project"]

    def name(requirement):
        for stop in "<>=!~[; ":
            requirement = requirement.split(stop)[0]
        return requirement.lower()

    required = {name(r) for r in project["dependencies"]}
    optional = {name(r) for extra in project.get("optional-dependencies", {}).values()
                for r in extra}
    return required, optional


@pytest.mark.skipif(not os.path.exists(os.path.join(ROOT, "pyproject.toml")),
                    reason="needs the source checkout")
def test_every_imported_package_is_declared_and_every_declared_one_imported():
    used = _third_party(_imports())
    assert {"numpy", "pandas", "matplotlib", "distributed"} <= set(used)  # the scan works
    required, optional = _declared()
    missing = {m: where for m, where in used.items() if m not in required | optional}
    assert not missing, f"imported but not in pyproject.toml: {missing}"
    # dask is distributed's own foundation and is declared for `uavrelay experiment`.
    stale = (required | optional) - set(used) - {"dask"}
    assert not stale, f"in pyproject.toml but never imported: {sorted(stale)}"
