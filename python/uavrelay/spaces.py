"""Observation and action spaces with Gymnasium's interface.

When ``gymnasium`` is importable its ``spaces.Box`` and ``spaces.Dict`` are
used; otherwise these minimal equivalents provide the same attributes
(``shape``, ``dtype``, ``low``, ``high``, ``sample()``, ``contains()``,
``seed()``; ``Dict.spaces`` and item access), so code written for Gymnasium
runs unchanged. Debian 12 does not package Gymnasium.
"""
from __future__ import annotations

from collections import OrderedDict

import numpy as np

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gymnasium
    from gymnasium.spaces import Box, Dict  # noqa: F401

    HAVE_GYMNASIUM = True
except ImportError:  # Debian 12: no python3-gymnasium
    _gymnasium = None
    HAVE_GYMNASIUM = False

    class Box:
        """A box in R^n: ``low <= x <= high`` elementwise (Gymnasium's Box)."""

        def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
            self.dtype = np.dtype(dtype)
            if shape is None:
                shape = np.shape(low)
            self.shape = tuple(int(s) for s in shape)
            self.low = np.broadcast_to(np.asarray(low, self.dtype), self.shape).copy()
            self.high = np.broadcast_to(np.asarray(high, self.dtype), self.shape).copy()
            self._rng = np.random.default_rng(seed)

        def seed(self, seed=None):
            self._rng = np.random.default_rng(seed)
            return [seed]

        def sample(self):
            low = np.where(np.isfinite(self.low), self.low, -1.0)
            high = np.where(np.isfinite(self.high), self.high, 1.0)
            # Unbounded sides: a standard normal around the finite side.
            x = self._rng.uniform(low, high, self.shape)
            lo_inf, hi_inf = ~np.isfinite(self.low), ~np.isfinite(self.high)
            normal = self._rng.standard_normal(self.shape)
            x = np.where(lo_inf & hi_inf, normal, x)
            x = np.where(lo_inf & ~hi_inf, self.high - np.abs(normal), x)
            x = np.where(~lo_inf & hi_inf, self.low + np.abs(normal), x)
            return x.astype(self.dtype)

        def contains(self, x):
            x = np.asarray(x)
            if x.shape != self.shape or not np.can_cast(x.dtype, self.dtype, "same_kind"):
                return False
            return bool(np.all(x >= self.low) and np.all(x <= self.high))

        __contains__ = contains

        def __repr__(self):
            return (f"Box({self.low.min()}, {self.high.max()}, {self.shape}, "
                    f"{self.dtype.name})")

        def __eq__(self, other):
            return (isinstance(other, Box) and self.shape == other.shape
                    and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                    and np.array_equal(self.high, other.high))

    class Dict:
        """A dictionary of spaces (Gymnasium's Dict)."""

        def __init__(self, spaces, seed=None):
            self.spaces = OrderedDict(spaces)
            self.seed(seed)

        def seed(self, seed=None):
            seeds = np.random.SeedSequence(seed).spawn(len(self.spaces))
            for s, sub in zip(seeds, self.spaces.values()):
                sub.seed(int(s.generate_state(1)[0]))
            return [seed]

        def sample(self):
            return OrderedDict((k, s.sample()) for k, s in self.spaces.items())

        def contains(self, x):
            return (isinstance(x, dict) and set(x) == set(self.spaces)
                    and all(self.spaces[k].contains(x[k]) for k in self.spaces))

        __contains__ = contains

        def __getitem__(self, key):
            return self.spaces[key]

        def keys(self):
            return self.spaces.keys()

        def __repr__(self):
            return "Dict(" + ", ".join(f"{k!r}: {v!r}" for k, v in self.spaces.items()) + ")"


def env_base():
    """gymnasium.Env when available, else object."""
    return _gymnasium.Env if HAVE_GYMNASIUM else object
