"""A separation shield for team policies: the joint action changed as little
as it takes so that no two relays end a step closer than
``env.uavs.min_separation_m``.

The environment holds (reverts) every move that would break the separation
(docs/env.md). A deterministic team policy whose relays' paths come close
then repeats the held action and never arrives. The shield looks one step
ahead instead, as a safety layer between a learned policy and the vehicle
does (shielding, Alshiekh et al. 2018): relays in index order keep their
proposed move when it ends separated from the moves already kept and from
the positions of the relays still to decide (which may stay), else take
the nearest separated alternative: the horizontal move turned by 30, 60,
..., 180 degrees, at full then half length; else they stay, which is then
separated (unless two relays already stand too close, e.g. after exploring
starts that ignore the separation: the environment then holds them).

    shield = uavrelay.shield.Shield(env)      # per environment
    safe = shield(action)                     # or uavrelay.shield.separate(env, action)
"""
from __future__ import annotations

import numpy as np

TURNS_DEG = (0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180)
LENGTHS = (1.0, 0.5)


def _candidates(a):
    """Alternatives to the action ``a`` (3,), nearest first: turned, then shorter."""
    yield a
    for length in LENGTHS:
        for deg in TURNS_DEG:
            if length == 1.0 and deg == 0:
                continue
            t = np.radians(deg)
            c, s = np.cos(t), np.sin(t)
            b = np.array([length * (c * a[0] - s * a[1]), length * (s * a[0] + c * a[1]), a[2]])
            yield np.clip(b, -1.0, 1.0)


class Shield:
    """The shield of one environment (its limits read once); ``shield(action)``."""

    def __init__(self, env):
        cfg = env.config
        self._env = env
        self.limit = float(cfg.get("env.uavs.min_separation_m"))
        h, v = cfg.get("env.movement.max_horizontal_m"), cfg.get("env.movement.max_vertical_m")
        self._scale = np.array([h, h, v], float)
        area = env.core.terrain.size_m
        self._lo = np.array([0.0, 0.0, cfg.get("env.uavs.min_height_m")], float)
        self._hi = np.array([area, area, cfg.get("env.uavs.max_height_m")], float)

    def _asl(self, p):
        ground = self._env.core.terrain.ground_at(float(p[0]), float(p[1]))
        return np.array([p[0], p[1], p[2] + ground])

    def __call__(self, action):
        """``action`` ((3 * n,)) with every relay's move kept separated (see the module)."""
        a = np.clip(np.asarray(action, float).reshape(-1, 3), -1.0, 1.0)
        n = a.shape[0]
        if n < 2 or not self.limit > 0.0:
            return a.reshape(-1).astype(np.float32)
        now = np.asarray(self._env.scenario["uavs"], float)
        ends = [self._asl(p) for p in now]   # kept ends for u' < u, present positions after
        out = np.zeros_like(a)
        for u in range(n):
            others = [ends[v] for v in range(n) if v != u]
            for b in _candidates(a[u]):
                end = self._asl(np.clip(now[u] + b * self._scale, self._lo, self._hi))
                if all(np.linalg.norm(end - q) >= self.limit for q in others):
                    out[u], ends[u] = b, end
                    break
            else:
                # Stay: separated from every kept move (each was checked against
                # it), unless two relays already stand too close, which the
                # environment then holds as it does without the shield.
                out[u], ends[u] = 0.0, self._asl(now[u])
        return out.reshape(-1).astype(np.float32)


def separate(env, action):
    """``action`` ((3 * n,)) with every relay's move kept separated (see the module)."""
    return Shield(env)(action)
