"""scripts/check_layers.py: the repository follows the module layering, and
the check reports each kind of violation with its file and line."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "check_layers.py")


def run(root):
    return subprocess.run([sys.executable, SCRIPT, "--root", str(root)], capture_output=True,
                          text=True, timeout=60)


def test_repository_follows_the_layers():
    r = run(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr


def write(root, rel, text):
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


@pytest.mark.parametrize("rel, text, words", [
    ("cpp/src/radio/radio.cpp", '#include "uavrelay/env/env.hpp"\n',
     ["cpp/src/radio/radio.cpp:1", "radio includes", "higher layer env"]),
    ("cpp/src/terrain/terrain.cpp", '#include "coverage/coverage_row.hpp"\n',
     ["terrain includes", "higher layer coverage"]),
    ("cpp/include/uavrelay/pca/pca.hpp", '#include "pca/pca_state.hpp"\n',
     ["installed header includes", "not installed"]),
    ("cpp/include/uavrelay/rl/td3.hpp", "#include <torch/torch.h>\n",
     ["LibTorch <torch/torch.h> outside cpp/src/rl"]),
    ("cpp/src/env/env.cpp", "#include <torch/torch.h>\n", ["LibTorch"]),
    ("cpp/src/error.cpp", '#include "uavrelay/terrain/terrain.hpp"\n',
     ["base includes", "higher layer terrain"]),
    ("bindings/radio/radio.cpp", '#include "uavrelay/rl/trainer.hpp"\n',
     ["bindings/radio/radio.cpp:1", "higher layer rl"]),
    ("tests/cpp/pca/pca_test.cpp", '#include "uavrelay/replay/replay.hpp"\n',
     ["higher layer replay"]),
])
def test_each_violation_is_reported(tmp_path, rel, text, words):
    write(tmp_path, "cpp/src/rl/td3.cpp", "#include <torch/torch.h>\n"
          '#include "uavrelay/env/env.hpp"\n')  # allowed: rl includes torch and env
    write(tmp_path, rel, text)
    r = run(tmp_path)
    assert r.returncode == 1, r.stdout
    assert len(r.stdout.splitlines()) == 1, r.stdout
    for w in words:
        assert w in r.stdout, r.stdout
