"""Users split into one group per relay: k-means on the users' horizontal
positions, each group matched to a relay.

    labels, centres = uavrelay.partition.kmeans(users_xy, k)
    relay_of_group = uavrelay.partition.match(centres, relays_xy)

The split is deterministic (k-means++ seeding from a fixed stream, the best
of several restarts by within-group sum of squares), so the same users give
the same groups on every call. ``match`` pairs groups with relays (or with
the previous step's centres) at the least total horizontal distance, by
enumerating the permutations up to 7 relays and greedily beyond.
"""
from __future__ import annotations

import itertools

import numpy as np

RESTARTS = 8
ITERATIONS = 30
EXACT_MATCH_UP_TO = 7


def _seed_centres(p, k, rng):
    """k-means++: each further centre drawn in proportion to the squared distance."""
    centres = [p[rng.integers(len(p))]]
    for _ in range(1, k):
        d2 = np.min(((p[:, None, :] - np.array(centres)[None]) ** 2).sum(-1), axis=1)
        total = d2.sum()
        pick = rng.integers(len(p)) if total <= 0 else rng.choice(len(p), p=d2 / total)
        centres.append(p[pick])
    return np.array(centres, dtype=float)


def _lloyd(p, centres):
    for _ in range(ITERATIONS):
        labels = np.argmin(((p[:, None, :] - centres[None]) ** 2).sum(-1), axis=1)
        moved = np.array([p[labels == j].mean(axis=0) if np.any(labels == j) else centres[j]
                          for j in range(len(centres))])
        if np.allclose(moved, centres):
            break
        centres = moved
    labels = np.argmin(((p[:, None, :] - centres[None]) ** 2).sum(-1), axis=1)
    return labels, centres, float(((p - centres[labels]) ** 2).sum())


def kmeans(points_xy, k, seed=0):
    """``(labels, centres)``: ``k`` groups of ``points_xy`` ((m, 2)), labels in
    0..k-1; with fewer points than groups, each point is its own group and
    the remaining groups share the first point's centre."""
    p = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    if k < 1:
        raise ValueError(f"k: must be at least 1, got {k}")
    if len(p) == 0:
        raise ValueError("points_xy: no points to split")
    if len(p) <= k:
        centres = np.array([p[min(j, len(p) - 1)] if j < len(p) else p[0] for j in range(k)])
        return np.arange(len(p)), centres
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(RESTARTS):
        labels, centres, cost = _lloyd(p, _seed_centres(p, k, rng))
        if best is None or cost < best[2] - 1e-9:
            best = (labels, centres, cost)
    return best[0], best[1]


def match(centres_xy, anchors_xy):
    """``owner``: ``owner[j]`` is the anchor (relay) of group j, a permutation
    minimising the summed horizontal distance between each group's centre
    and its anchor."""
    c = np.asarray(centres_xy, dtype=float).reshape(-1, 2)
    a = np.asarray(anchors_xy, dtype=float).reshape(-1, 2)
    if len(c) != len(a):
        raise ValueError(f"match: {len(c)} groups for {len(a)} anchors")
    d = np.linalg.norm(c[:, None, :] - a[None], axis=-1)
    k = len(c)
    if k <= EXACT_MATCH_UP_TO:
        best = min(itertools.permutations(range(k)), key=lambda perm: d[range(k), perm].sum())
        return np.array(best, dtype=int)
    owner = np.full(k, -1)
    free = set(range(k))
    for j, u in sorted(((j, u) for j in range(k) for u in range(k)), key=lambda ju: d[ju]):
        if owner[j] < 0 and u in free:
            owner[j] = u
            free.discard(u)
    return owner
