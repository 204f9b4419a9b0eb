"""The agents' module ``uavrelay._rl``, imported on first use.

``uavrelay._rl`` links LibTorch, whose loading costs about 0.5 s, so
``import uavrelay`` does not import it: the environment, coverage maps and
PCA never need it. ``rl()`` imports it when a trainer, a trained agent or a
checkpoint is first used (uavrelay.training, uavrelay.agent). It shares
libuavrelay.so with ``uavrelay._core``, so the core's process-wide switches
(``set_simd``) are set once, through ``_core``, for both.
"""
from __future__ import annotations

import sys

from . import _core

_MODULE = "uavrelay._rl"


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
    return module


def loaded():
    """Whether ``uavrelay._rl`` (and so LibTorch) is loaded in this process."""
    return _MODULE in sys.modules
