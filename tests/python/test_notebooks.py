"""The notebooks of examples/ run from top to bottom (nbclient, a python3 kernel).

Each notebook is executed in a fresh kernel of this interpreter, with the
environment of the test process (so the kernel imports the same uavrelay,
e.g. from PYTHONPATH=build-py/python) and the working directory examples/, as
Jupyter would run it. Executed copies and the run folders of notebook 03
(UAVRELAY_EXAMPLES_OUT) go to a temporary folder, never into the repository.
The notebooks are committed without outputs, which is checked too.
"""
import json
import os
import sys

import pytest

import uavrelay

try:
    import nbclient
    import nbformat
except ImportError:  # pragma: no cover - depends on the machine
    pytest.skip("nbclient/nbformat are not installed (Debian: python3-nbclient "
                "python3-nbformat python3-ipykernel; scripts/install-deps.sh installs them)",
                allow_module_level=True)

NOTEBOOKS = ["01_radio_and_coverage.ipynb", "02_pca_compression.ipynb",
             "03_train_and_compare.ipynb"]
KERNEL = "uavrelay-test-python3"


@pytest.fixture(scope="module")
def examples_dir(repo_root):
    return os.path.join(repo_root, "examples")


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory):
    """Environment for the kernel: a kernel spec of this interpreter, the
    uavrelay package's folder first on PYTHONPATH."""
    specs = tmp_path_factory.mktemp("jupyter")
    spec_dir = specs / "kernels" / KERNEL
    spec_dir.mkdir(parents=True)
    (spec_dir / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-Xfrozen_modules=off", "-m", "ipykernel_launcher",
                 "-f", "{connection_file}"],
        "display_name": "Python 3 (uavrelay tests)", "language": "python"}))
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    path = [package_parent] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    env = dict(os.environ)
    env.update({
        "PYTHONPATH": os.pathsep.join(path),
        "JUPYTER_PATH": os.pathsep.join([str(specs)] + [p for p in os.environ.get(
            "JUPYTER_PATH", "").split(os.pathsep) if p]),
        "PYDEVD_DISABLE_FILE_VALIDATION": "1",
    })
    env.pop("MPLBACKEND", None)  # the kernel's inline backend renders the figures
    return env


def execute(path, cwd, env, out_path, timeout=180):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, kernel_name=KERNEL, timeout=timeout,
                                     resources={"metadata": {"path": cwd}})
    # JUPYTER_PATH is read when the kernel spec is looked up, in this process.
    old = os.environ.get("JUPYTER_PATH")
    os.environ["JUPYTER_PATH"] = env["JUPYTER_PATH"]
    try:
        client.execute(env=env)
    finally:
        if old is None:
            os.environ.pop("JUPYTER_PATH", None)
        else:
            os.environ["JUPYTER_PATH"] = old
        nbformat.write(nb, out_path)  # the executed copy, also on failure
    return nb


def outputs_of(nb, kind):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
            if o.get("output_type") in kind]


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_committed_without_outputs(examples_dir, name):
    nb = nbformat.read(os.path.join(examples_dir, name), as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code), \
        f"{name}: clear the outputs before committing"
    assert nb.cells[0].cell_type == "markdown"
    assert nb.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_runs(examples_dir, kernel_env, tmp_path, name):
    if name.startswith("03") and not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    env = dict(kernel_env, UAVRELAY_EXAMPLES_OUT=str(tmp_path / "runs"))
    before = set(os.listdir(examples_dir))
    nb = execute(os.path.join(examples_dir, name), examples_dir, env, str(tmp_path / name))
    assert not outputs_of(nb, {"error"})
    figures = [o for o in outputs_of(nb, {"display_data"}) if "image/png" in o.get("data", {})]
    assert len(figures) >= 2, f"{name}: expected its figures, got {len(figures)}"
    assert set(os.listdir(examples_dir)) == before, "the notebook wrote into examples/"
    if name.startswith("03"):
        runs = sorted(os.listdir(tmp_path / "runs"))
        assert runs == ["etd3-seed0", "etd3-seed1", "td3-seed0", "td3-seed1"]
        for run in runs:
            assert os.path.exists(tmp_path / "runs" / run / "checkpoint.bin")
