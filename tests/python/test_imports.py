"""Every public module of the package imports first, in a fresh interpreter,
and the modules' top-level imports form no cycle."""
import ast
import os
import pkgutil
import subprocess
import sys

import pytest

import uavrelay

PACKAGE_DIR = os.path.dirname(uavrelay.__file__)


def _modules():
    """Dotted names of the package and every module and subpackage in it."""
    names = ["uavrelay"]
    for info in pkgutil.walk_packages([PACKAGE_DIR], prefix="uavrelay."):
        names.append(info.name)
    return sorted(names)


def _public(name):
    return not any(part.startswith("_") for part in name.split(".")[1:])


def _source(name):
    parts = name.split(".")[1:]
    path = os.path.join(PACKAGE_DIR, *parts)
    if os.path.isdir(path):
        return os.path.join(path, "__init__.py"), True
    return path + ".py", False


def test_walk_finds_the_subpackages():
    names = _modules()
    for expected in ("uavrelay.analysis.compare", "uavrelay.experiments.layout",
                     "uavrelay.report.text", "uavrelay.cli"):
        assert expected in names


@pytest.mark.parametrize("name", [n for n in _modules() if _public(n)])
def test_imports_first_in_a_fresh_interpreter(name):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(PACKAGE_DIR)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep)
                                          if p])
    proc = subprocess.run([sys.executable, "-c", f"import {name}"], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"import {name} failed:\n{proc.stderr}"


def _top_level_imports(name):
    """The package's modules that ``name`` imports when it is executed
    (imports inside functions are left out: they run later)."""
    path, is_package = _source(name)
    tree = ast.parse(open(path).read(), path)
    base = name.split(".") if is_package else name.split(".")[:-1]
    known = set(_modules())
    out = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in known}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[:len(base) - node.level + 1]
                module = ".".join(anchor + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for a in node.names:
                sub = f"{module}.{a.name}"
                if sub in known:
                    out.add(sub)
                elif module in known and module != name:
                    out.add(module)
    return out - {name}


def test_no_import_cycles():
    graph = {n: _top_level_imports(n) for n in _modules()
             if os.path.exists(_source(n)[0])}
    state = {}
    stack = []

    def visit(n):
        state[n] = "open"
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == "open":
                cycle = stack[stack.index(m):] + [m]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = "done"

    for n in sorted(graph):
        if n not in state:
            visit(n)


def test_cycle_check_sees_a_cycle(monkeypatch):
    """The check itself: a two-module cycle is reported."""
    graph = {"uavrelay.a": {"uavrelay.b"}, "uavrelay.b": {"uavrelay.a"}}
    monkeypatch.setattr(sys.modules[__name__], "_modules", lambda: sorted(graph))
    monkeypatch.setattr(sys.modules[__name__], "_top_level_imports", lambda n: graph[n])
    monkeypatch.setattr(os.path, "exists", lambda p: True)
    with pytest.raises(pytest.fail.Exception, match="import cycle: uavrelay.a -> uavrelay.b"):
        test_no_import_cycles()


@pytest.mark.parametrize("name", ["uavrelay", "uavrelay.analysis", "uavrelay.experiments",
                                  "uavrelay.report"])
def test_all_names_exist(name):
    module = __import__(name, fromlist=["__all__"])
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names what it does not define: {missing}"
