"""bench/studies/clairvoyant.py: the dynamic programme finds the path with
the most hits, as enumerating every path does on a tiny grid."""
import importlib.util
import itertools
from pathlib import Path

import numpy as np


def study(repo_root):
    path = Path(repo_root) / "bench" / "studies" / "clairvoyant.py"
    spec = importlib.util.spec_from_file_location("clairvoyant", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def brute_force(hits, r, start_mask):
    steps = hits.shape[0] - 1
    cells = list(itertools.product(*(range(n) for n in hits.shape[1:])))

    def near(a, b):
        return abs(a[0] - b[0]) <= 1 and abs(a[1] - b[1]) <= r and abs(a[2] - b[2]) <= r

    best = 0
    for path in itertools.product(cells, repeat=steps):
        if not start_mask[path[0]]:
            continue
        if all(near(path[i], path[i + 1]) for i in range(steps - 1)):
            best = max(best, sum(int(hits[j + 1][path[j]]) for j in range(steps)))
    return best


def random_cases(seed, steps):
    """Six (hits, reach, start mask) cases on a 2 x 3 x 3 grid."""
    rng = np.random.default_rng(seed)
    for trial in range(6):
        hits = (rng.random((steps + 1, 2, 3, 3)) < 0.35).astype(np.int32)
        hits[0] = 0
        start = np.zeros((2, 3, 3), bool)
        start[0, 0, :2] = True
        yield hits, trial % 2, start


def test_the_dynamic_programme_matches_enumeration(repo_root):
    dp = study(repo_root).best_path_hits
    for hits, r, start in random_cases(3, 3):
        assert dp(hits, r, start) == brute_force(hits, r, start)


def test_receding_foresight_of_the_whole_episode_is_the_clairvoyant_flight(repo_root):
    """Replanning with the whole remaining trajectory keeps what the best path
    does; a shorter foresight keeps at most that, and a foresight of one
    step takes, from each position, a reachable hit when there is one."""
    m = study(repo_root)
    for hits, r, start in random_cases(5, 4):
        best = m.best_path_hits(hits, r, start)

        def far(j):
            return np.zeros(hits.shape[1:])

        assert m.receding_path_hits(hits, r, start, hits.shape[0] - 1, far) == best
        for horizon in (1, 2, 3):
            assert m.receding_path_hits(hits, r, start, horizon, far) <= best
    # One step of foresight: a hit within reach is always taken.
    hits = np.zeros((3, 1, 3, 3), np.int32)
    hits[1, 0, 2, 2] = hits[2, 0, 0, 0] = 1
    start = np.zeros((1, 3, 3), bool)
    start[0, 1, 1] = True
    zero = lambda j: np.zeros((1, 3, 3))  # noqa: E731
    assert m.receding_path_hits(hits, 1, start, 1, zero) == 1  # (2, 2) cannot reach (0, 0)
    assert m.best_path_hits(hits, 1, start) == 1
