"""uavrelay.partition: the users' split into one group per relay."""
import numpy as np
import pytest

from uavrelay.partition import kmeans, match


def blobs(rng, centres, per=6, spread=100.0):
    return np.concatenate([c + spread * rng.standard_normal((per, 2)) for c in centres])


def test_it_finds_well_separated_groups_and_is_deterministic():
    rng = np.random.default_rng(1)
    centres = np.array([[1000.0, 1000.0], [8000.0, 2000.0], [4000.0, 9000.0]])
    p = blobs(rng, centres)
    labels, found = kmeans(p, 3)
    for j in range(3):   # each blob is one group
        assert len(set(labels[6 * j:6 * j + 6])) == 1
    assert len(set(labels)) == 3
    assert np.min(np.linalg.norm(found[:, None] - centres[None], axis=-1), axis=1).max() < 150
    again, _ = kmeans(p, 3)
    np.testing.assert_array_equal(labels, again)


def test_fewer_points_than_groups_gives_one_group_per_point():
    labels, centres = kmeans([[0.0, 0.0], [10.0, 5.0]], 3)
    np.testing.assert_array_equal(labels, [0, 1])
    assert centres.shape == (3, 2)


def test_match_pairs_groups_with_the_nearest_anchors():
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    anchors = np.array([[19.0, 1.0], [1.0, 1.0], [11.0, -1.0]])
    np.testing.assert_array_equal(match(centres, anchors), [1, 2, 0])
    rng = np.random.default_rng(0)   # the greedy match beyond 7 is a permutation
    owner = match(rng.random((9, 2)), rng.random((9, 2)))
    assert sorted(owner) == list(range(9))


def test_it_names_bad_arguments():
    with pytest.raises(ValueError, match="k: must be at least 1, got 0"):
        kmeans([[0.0, 0.0]], 0)
    with pytest.raises(ValueError, match="points_xy: no points"):
        kmeans(np.zeros((0, 2)), 2)
    with pytest.raises(ValueError, match="match: 2 groups for 3 anchors"):
        match(np.zeros((2, 2)), np.zeros((3, 2)))
