"""Tests of moveplan.regions: the adaptive 2^n-tree over a box."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from moveplan.errors import InputError, MoveplanError
from moveplan.regions import BOUNDARY, INSIDE, OUTSIDE, Components, RegionTree

SQUARE = [[-1.0, 1.0], [-1.0, 1.0]]
UNIT2 = [[0.0, 1.0], [0.0, 1.0]]
HYP = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def disk(center, radius, bit=0):
    """Classifier of a closed ball: (N, n) points -> (N,) int64 with ``bit`` set inside."""
    c = np.asarray(center, dtype=float)

    def classify(p):
        return np.where(np.sum((p - c) ** 2, axis=1) <= radius**2, np.int64(1) << bit, 0)

    return classify


def half_disk_above(r, w):
    """Exact area of {x^2 + y^2 <= r^2, y >= w} for 0 <= w <= r."""

    def f(y):
        return y * np.sqrt(r * r - y * y) + r * r * np.arcsin(y / r)

    return f(r) - f(w)


# ---------------------------------------------------------------------------- measures


def test_disk_measure_bounds_and_one_component():
    r = 0.6
    tree = RegionTree.build(SQUARE, disk([0.0, 0.0], r), min_depth=4, max_depth=9)
    true = np.pi * r * r
    estimate, inner, outer = tree.measure(0)
    assert abs(estimate - true) <= 0.005 * true
    assert inner <= true <= outer
    comps = tree.components(0)
    assert isinstance(comps, Components)
    assert comps.count == 1
    assert comps.inner[0] == pytest.approx(inner)
    assert abs(comps.estimate[0] - true) <= 0.005 * true
    assert comps.inner[0] <= true <= comps.outer[0]
    assert tree.channels_seen == 1
    np.testing.assert_allclose(tree.leaf_volume().sum(), 4.0, rtol=1e-12)


def test_annulus_is_one_component():
    r0, r1 = 0.3, 0.7

    def annulus(p):
        d2 = np.sum(p**2, axis=1)
        return ((d2 >= r0**2) & (d2 <= r1**2)).astype(np.int64)

    tree = RegionTree.build(SQUARE, annulus, min_depth=4, max_depth=9)
    true = np.pi * (r1**2 - r0**2)
    comps = tree.components(0)
    assert comps.count == 1
    assert abs(comps.estimate[0] - true) <= 0.005 * true
    assert comps.inner[0] <= true <= comps.outer[0]


def test_two_disks_two_components_ordered_by_measure():
    small, big = 0.25, 0.4

    def two(p):
        return disk([-0.5, 0.0], small)(p) | disk([0.5, 0.1], big)(p)

    tree = RegionTree.build(SQUARE, two, min_depth=4, max_depth=9)
    comps = tree.components(0)
    assert comps.count == 2
    for k, r in enumerate((big, small)):  # decreasing inner measure
        true = np.pi * r * r
        assert comps.inner[k] <= true <= comps.outer[k]
        assert abs(comps.estimate[k] - true) <= 0.01 * true
    # the big disk's leaves are on the right
    centers = tree.leaf_boxes().mean(axis=2)
    assert np.all(centers[comps.labels == 0, 0] > 0)
    assert np.all(centers[comps.labels == 1, 0] < 0)
    # labels only on INSIDE leaves; owners only on BOUNDARY leaves and truly adjacent
    cls = tree.leaf_class(0)
    assert np.all((comps.labels >= 0) == (cls == INSIDE))
    assert np.all(comps.boundary_owner[cls != BOUNDARY] == -1)
    adj = tree.adjacency()
    for b in np.flatnonzero(comps.boundary_owner >= 0)[:50]:
        neigh = adj.indices[adj.indptr[b] : adj.indptr[b + 1]]
        assert comps.boundary_owner[b] in comps.labels[neigh]
    assert comps.count == 2 and tree.components(0) is comps  # cached


def test_disk_split_by_band_is_two_components():
    r, w = 0.7, 0.08

    def split(p):
        return (disk([0.0, 0.0], r)(p) & (np.abs(p[:, 1]) >= w)).astype(np.int64)

    tree = RegionTree.build(SQUARE, split, min_depth=4, max_depth=9)
    comps = tree.components(0)
    assert comps.count == 2
    true = half_disk_above(r, w)
    for k in range(2):
        assert comps.inner[k] <= true <= comps.outer[k]
        assert abs(comps.estimate[k] - true) <= 0.01 * true


def test_ball_volume_octree():
    r = 0.6
    box = [[-1.0, 1.0]] * 3
    tree = RegionTree.build(box, disk([0.05, -0.02, 0.03], r), min_depth=3, max_depth=7)
    true = 4.0 / 3.0 * np.pi * r**3
    estimate, inner, outer = tree.measure(0)
    assert abs(estimate - true) <= 0.01 * true
    assert inner <= true <= outer
    assert tree.corner_labels.shape == (tree.n_leaves, 8)
    assert tree.components(0).count == 1


def test_interval_tree_1d():
    tree = RegionTree.build(
        [[0.0, 4.0]],
        lambda p: (np.abs(p[:, 0] - 1.3) <= 0.5).astype(int),
        min_depth=2,
        max_depth=12,
    )
    estimate, inner, outer = tree.measure(0)
    assert inner <= 1.0 <= outer
    assert abs(estimate - 1.0) < 1e-3
    assert tree.components(0).count == 1


# ---------------------------------------------------------------------------- periodic


@pytest.mark.parametrize(("periodic", "count"), [((True, False), 1), ((False, False), 2)])
def test_periodic_band_wraps(periodic, count):
    def band(p):
        y_ok = (p[:, 1] >= 0.4) & (p[:, 1] <= 0.6)
        x_ok = (p[:, 0] <= 0.3) | (p[:, 0] >= 0.7)
        return (y_ok & x_ok).astype(np.int64)

    seen = []
    tree = RegionTree.build(
        UNIT2,
        lambda p: seen.append(p.copy()) or band(p),
        min_depth=3,
        max_depth=7,
        periodic=periodic,
    )
    # the glued upper x face is the lower one: it is never evaluated on its own
    assert np.any(np.concatenate(seen)[:, 0] == 1.0) == (not periodic[0])
    comps = tree.components(0)
    assert comps.count == count
    assert comps.inner.sum() <= 0.2 * 0.6 <= comps.outer.sum()
    assert comps.estimate.sum() == pytest.approx(0.2 * 0.6, rel=0.05)


def test_periodic_locate_wraps():
    tree = RegionTree.build(UNIT2, disk([0.0, 0.5], 0.2), max_depth=6, periodic=[True, False])
    rng = np.random.default_rng(0)
    p = rng.random((500, 2))
    shifted = p + np.array([1.0, 0.0]) * rng.integers(-3, 4, size=(500, 1))
    np.testing.assert_array_equal(tree.locate(shifted), tree.locate(p))
    assert np.all(tree.locate(p + np.array([0.0, 1.5])) == -1)  # the y axis does not wrap


# ---------------------------------------------------------------------------- channels


def test_multi_channel_matches_separate_builds():
    a, b = disk([-0.2, 0.0], 0.5, bit=0), disk([0.25, 0.1], 0.4, bit=1)
    both = RegionTree.build(SQUARE, lambda p: a(p) | b(p), max_depth=8)
    assert both.channels_seen == 3
    for ch, f in ((0, a), (1, b)):
        alone = RegionTree.build(SQUARE, f, max_depth=8)
        e1, i1, o1 = both.measure(ch)
        e2, i2, o2 = alone.measure(ch)
        assert i2 <= e1 <= o2 and i1 <= e2 <= o1
        assert both.components(ch).count == alone.components(ch).count == 1
    assert both.n_leaves > RegionTree.build(SQUARE, a, max_depth=8).n_leaves


def test_leaf_class_and_fraction():
    tree = RegionTree.build(SQUARE, disk([0.0, 0.0], 0.5), max_depth=6)
    cls, frac = tree.leaf_class(0), tree.leaf_fraction(0)
    assert cls.dtype == np.int8 and frac.shape == (tree.n_leaves,)
    assert np.all(frac[cls == INSIDE] == 1.0) and np.all(frac[cls == OUTSIDE] == 0.0)
    assert np.all((frac[cls == BOUNDARY] > 0) & (frac[cls == BOUNDARY] < 1))
    assert np.all(tree.leaf_class(5) == OUTSIDE)
    assert tree.components(5).count == 0 and tree.measure(5) == (0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------- locate


def random_tree(data, n, periodic=None, max_depth=5):
    center = data.draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
    radius = data.draw(st.floats(0.05, 0.7))
    min_depth = data.draw(st.integers(1, min(3, max_depth - 1)))
    return RegionTree.build(
        [[0.0, 1.0]] * n,
        disk(center, radius),
        min_depth=min_depth,
        max_depth=max_depth,
        periodic=periodic,
    )


def brute_locate(tree, p):
    boxes = tree.leaf_boxes()  # (L, n, 2)
    lo, hi = boxes[None, :, :, 0], boxes[None, :, :, 1]
    top = tree.box[:, 1]
    q = p[:, None, :]
    inside = (lo <= q) & ((q < hi) | ((hi == top) & (q == top)))
    hit = inside.all(axis=2)  # (N, L)
    assert np.all(hit.sum(axis=1) <= 1)
    return np.where(hit.any(axis=1), hit.argmax(axis=1), -1)


@HYP
@given(data=st.data(), n=st.integers(1, 3))
def test_locate_matches_brute_force(data, n):
    tree = random_tree(data, n)
    side = 1 << tree.max_depth
    coord = st.one_of(st.floats(-0.25, 1.25), st.integers(-2, side + 2).map(lambda k: k / side))
    pts = np.array(
        data.draw(st.lists(st.lists(coord, min_size=n, max_size=n), min_size=1, max_size=60)),
        dtype=float,
    )
    got = tree.locate(pts)
    np.testing.assert_array_equal(got, brute_locate(tree, pts))
    outside = np.any((pts < 0) | (pts > 1), axis=1)
    assert np.all((got == -1) == outside)


def test_locate_general_box_and_bad_points():
    box = [[-3.0, 2.5], [1.0, 1.7]]
    tree = RegionTree.build(box, disk([0.0, 1.3], 0.2), max_depth=7, periodic=[False, True])
    rng = np.random.default_rng(1)
    p = rng.uniform([-3.0, 1.0], [2.5, 1.7], size=(2000, 2))
    idx = tree.locate(p)
    assert np.all(idx >= 0)
    b = tree.leaf_boxes()[idx]
    tol = 1e-12 * 5.5
    assert np.all((b[:, :, 0] - tol <= p) & (p <= b[:, :, 1] + tol))
    loc = tree.locate([[2.5, 1.3], [2.49999, 1.3], [0.0, 1.7], [0.0, 1.0]])
    assert loc[0] == loc[1]  # the non-periodic upper face belongs to the last cell
    assert loc[2] == loc[3]  # the periodic upper face wraps to the lower one
    assert np.all(tree.locate([[np.nan, 1.2], [-3.1, 1.2], [0.0, np.inf], [0.0, np.nan]]) == -1)
    with pytest.raises(InputError):
        tree.locate(np.zeros((3, 3)))


# ---------------------------------------------------------------------------- adjacency


def brute_adjacency(tree):
    side = 1 << tree.max_depth
    h = (1 << (tree.max_depth - tree.level.astype(np.int64)))[:, None]
    lo, hi = tree.coords * h, (tree.coords + 1) * h  # (L, n) finest-lattice bounds
    la, lb, ha, hb = lo[:, None], lo[None], hi[:, None], hi[None]
    touch = (ha == lb) | (hb == la)
    per = tree.periodic[None, None, :]
    touch |= per & (((ha == side) & (lb == 0)) | ((hb == side) & (la == 0)))
    overlap = np.minimum(ha, hb) - np.maximum(la, lb) > 0  # (L, L, n)
    adj = np.zeros(touch.shape[:2], dtype=bool)
    for i in range(tree.n):
        others = np.delete(overlap, i, axis=2).all(axis=2)
        adj |= touch[:, :, i] & others
    np.fill_diagonal(adj, False)
    return adj


@HYP
@given(data=st.data(), n=st.integers(1, 3))
def test_adjacency_matches_brute_force(data, n):
    periodic = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
    tree = random_tree(data, n, periodic=periodic, max_depth=4 if n == 3 else 6)
    adj = tree.adjacency()
    assert adj.dtype == bool and adj.shape == (tree.n_leaves,) * 2
    assert (adj != adj.T).nnz == 0
    np.testing.assert_array_equal(adj.toarray(), brute_adjacency(tree))


def test_adjacent_leaves_share_a_face():
    tree = RegionTree.build(SQUARE, disk([0.1, -0.2], 0.5), min_depth=2, max_depth=7)
    adj = tree.adjacency().tocoo()
    boxes = tree.leaf_boxes()
    a, b = boxes[adj.row], boxes[adj.col]
    touch = (a[:, :, 1] == b[:, :, 0]) | (b[:, :, 1] == a[:, :, 0])  # (E, n)
    overlap = np.minimum(a[:, :, 1], b[:, :, 1]) - np.maximum(a[:, :, 0], b[:, :, 0])
    assert np.all(touch.sum(axis=1) == 1)
    face = np.where(touch, 1.0, overlap).prod(axis=1)
    assert np.all(face > 0)
    assert tree.adjacency() is tree.adjacency()


# ---------------------------------------------------------------------------- evaluations


def test_evaluations_are_few_and_unique():
    calls = []
    f = disk([0.03, -0.01], 0.6)

    def recording(p):
        calls.append(p.copy())
        return f(p)

    d = 9
    progress = []
    tree = RegionTree.build(SQUARE, recording, min_depth=4, max_depth=d, progress=progress.append)
    pts = np.concatenate(calls)
    assert tree.evaluations == len(pts) == sum(progress)
    assert tree.evaluations <= (2**d + 1) ** 2 / 5
    assert len(calls) <= d - 4 + 1  # one classify call per refinement round
    lattice = np.rint((pts + 1.0) / 2.0 * 2**d).astype(np.int64)
    np.testing.assert_allclose(lattice / 2**d * 2.0 - 1.0, pts, atol=1e-12)
    assert len(np.unique(lattice, axis=0)) == len(lattice)
    # every leaf corner label agrees with the classifier
    corners = (np.arange(4)[:, None] >> np.arange(2)) & 1
    lower = tree.leaf_boxes()[:, :, 0]
    size = tree.leaf_boxes()[:, :, 1] - lower
    cpts = (lower[:, None, :] + corners * size[:, None, :]).reshape(-1, 2)
    np.testing.assert_array_equal(tree.corner_labels.ravel(), f(cpts))


def test_min_depth_catches_small_feature():
    center, r = np.array([13 / 128, 13 / 128]), 0.01
    coarse = RegionTree.build(UNIT2, disk(center, r), min_depth=4, max_depth=9)
    assert coarse.channels_seen == 0 and coarse.components(0).count == 0
    fine = RegionTree.build(UNIT2, disk(center, r), min_depth=7, max_depth=11)
    assert fine.components(0).count == 1
    estimate, inner, outer = fine.measure(0)
    assert inner <= np.pi * r * r <= outer
    assert estimate == pytest.approx(np.pi * r * r, rel=0.05)


# ---------------------------------------------------------------------------- persistence


def test_round_trip_arrays_and_npz():
    tree = RegionTree.build(UNIT2, disk([0.0, 0.5], 0.3), max_depth=6, periodic=[True, False])
    buf = io.BytesIO()
    np.savez(buf, **tree.to_arrays())
    buf.seek(0)
    with np.load(buf) as z:
        back = RegionTree.from_arrays(dict(z))
    for k, v in tree.to_arrays().items():
        np.testing.assert_array_equal(back.to_arrays()[k], v)
        assert back.to_arrays()[k].dtype == v.dtype
    assert (back.n, back.min_depth, back.max_depth) == (tree.n, tree.min_depth, tree.max_depth)
    assert back.evaluations == tree.evaluations and back.channels_seen == tree.channels_seen
    assert back.measure(0) == tree.measure(0)
    np.testing.assert_array_equal(back.components(0).labels, tree.components(0).labels)
    assert (back.adjacency() != tree.adjacency()).nnz == 0
    bad = tree.to_arrays()
    del bad["coords"]
    with pytest.raises(MoveplanError, match="coords"):
        RegionTree.from_arrays(bad)


# ---------------------------------------------------------------------------- bad inputs


def ok(p):
    return np.zeros(len(p), dtype=np.int64)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"box": [0.0, 1.0]}, "shape"),
        ({"box": [[0.0, 1.0, 2.0]]}, "shape"),
        ({"box": [[1.0, 0.0], [0.0, 1.0]]}, "lower < upper"),
        ({"box": [[0.0, np.nan]]}, "finite"),
        ({"box": "abc"}, "box"),
        ({"min_depth": 5, "max_depth": 3}, "min_depth <= max_depth"),
        ({"min_depth": -1}, "0 <= min_depth"),
        ({"max_depth": 2.5}, "integer"),
        ({"max_depth": 40}, "too deep"),
        ({"periodic": [True]}, "periodic"),
        ({"classify": lambda p: np.zeros((len(p), 1), dtype=np.int64)}, "shape"),
        ({"classify": lambda p: np.zeros(len(p) + 1, dtype=np.int64)}, "shape"),
        ({"classify": lambda p: np.zeros(len(p))}, "dtype"),
        ({"classify": lambda p: -np.ones(len(p), dtype=np.int64)}, "non-negative"),
        ({"classify": 3}, "callable"),
    ],
)
def test_bad_inputs_raise_input_error(kwargs, match):
    args = {"box": UNIT2, "classify": ok, "min_depth": 1, "max_depth": 3}
    args.update(kwargs)
    box, classify = args.pop("box"), args.pop("classify")
    with pytest.raises(InputError, match=match):
        RegionTree.build(box, classify, **args)


def test_bad_channel():
    tree = RegionTree.build(UNIT2, ok, max_depth=4)
    for channel in (-1, 63, 1.5):
        with pytest.raises(InputError, match="channel"):
            tree.leaf_class(channel)
