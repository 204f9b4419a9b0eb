"""The agents' module ``uavrelay._rl``, imported on first use.

``uavrelay._rl`` links LibTorch, whose loading costs about 0.5 s, so
``import uavrelay`` does not import it: the environment, coverage maps and
PCA never need it. ``rl()`` imports it when a trainer, a trained agent or a
checkpoint is first used (uavrelay.training, uavrelay.agent).

_rl carries its own copy of the core library (bindings/rl/module.cpp), so the
core's one process-wide switch that Python sets, the coverage kernels
(``set_simd``), is applied to both copies: at once to a loaded _rl, and on
import to one loaded later.
"""
from __future__ import annotations

import sys

from . import _core

_MODULE = "uavrelay._rl"
# The last set_simd(enabled) of this process, for an _rl imported after it.
_simd_setting = None


def require_rl():
    """Raise uavrelay.Error unless the module was built with the agents."""
    if not _core.has_rl:
        raise _core.Error("uavrelay was built without the agents (CMake option "
                          "UAVRELAY_BUILD_RL=OFF); rebuild with -DUAVRELAY_BUILD_RL=ON to "
                          "train or load agents")


def rl():
    """``uavrelay._rl``, imported (and LibTorch loaded) on the first call."""
    module = sys.modules.get(_MODULE)
    if module is None:
        require_rl()
        from . import _rl as module
        if _simd_setting is not None:
            module.set_simd(_simd_setting)
    return module


def loaded():
    """Whether ``uavrelay._rl`` (and so LibTorch) is loaded in this process."""
    return _MODULE in sys.modules


def set_simd(enabled):
    global _simd_setting
    before = _core.set_simd(enabled)
    _simd_setting = bool(enabled)
    if loaded():
        sys.modules[_MODULE].set_simd(_simd_setting)
    return before


set_simd.__doc__ = _core.set_simd.__doc__
