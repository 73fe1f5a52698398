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
    # labels only on INSIDE leaves; owners only on BOUNDARY leaves, the nearest component
    # through the outer one (an adjacent one when there is one)
    cls = tree.leaf_class(0)
    assert np.all((comps.labels >= 0) == (cls == INSIDE))
    assert np.all(comps.boundary_owner[cls != BOUNDARY] == -1)
    adj = tree.adjacency()
    for b in np.flatnonzero(comps.boundary_owner >= 0)[:50]:
        neigh = adj.indices[adj.indptr[b] : adj.indptr[b + 1]]
        touching = comps.labels[neigh][comps.labels[neigh] >= 0]
        if touching.size:
            assert comps.boundary_owner[b] in touching
        assert comps.outer_labels[b] == comps.outer_of[comps.boundary_owner[b]]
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
    assert tree.counts.shape == (tree.n_leaves, 1) and tree.samples == 8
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
    # the glued faces are evaluated each on its own side (periodic or not): the corners of the
    # cells below the upper face are points of the upper face
    assert np.any(np.concatenate(seen)[:, 0] == 1.0)
    comps = tree.components(0)
    assert comps.count == count
    assert comps.inner.sum() <= 0.2 * 0.6 <= comps.outer.sum()
    assert comps.estimate.sum() == pytest.approx(0.2 * 0.6, rel=0.05)


def test_a_glued_face_is_sampled_on_both_sides_so_mirror_regions_measure_alike():
    # channel 0: sin x > 0, channel 1: sin x < 0 on one turn [-pi, pi] (glued): mirror images
    # under x -> -x. At the glued face the floats pi and -pi have sines of opposite signs
    # (1.2e-16 and -1.2e-16); evaluating that face at -pi only gave channel 1 whole cells
    # there and channel 0 half cells.
    def halves(p):
        s = np.sin(p[:, 0])
        return np.where(s > 0, 1, 0) | np.where(s < 0, 2, 0)

    tree = RegionTree.build([[-np.pi, np.pi], [0.0, 1.0]], halves, min_depth=3, max_depth=6,
                            periodic=[True, False])
    upper, lower = tree.measure(0), tree.measure(1)
    np.testing.assert_allclose(upper, lower, rtol=1e-12)
    assert upper[1] == pytest.approx(np.pi * (1 - 2 / 64))  # every cell but the two at 0 and pi


def test_certified_cells_on_a_glued_face_cover_the_whole_turn():
    # [-pi, pi] in floats is 2.4e-16 short of a turn, so the glued faces are not one angle:
    # the cells on the lower face are asked about from a little below -pi, and the proven
    # cells cover every angle (checked in 50-digit arithmetic)
    import mpmath

    from moveplan.core import arith

    seen = []

    class Recorder(IntervalRegion):
        def classify(self, lower, upper, state, directions=None):
            seen.append(lower[:, 0].copy())
            return super().classify(lower, upper, state, directions)

    region = Recorder([[lambda x, y: arith.cos(x) + 0.25 * y]])
    tree = RegionTree.certify([[-np.pi, np.pi], [0.0, 1.0]], region, min_depth=2, max_depth=4,
                              periodic=[True, False])
    starts = np.concatenate(seen)
    lowest = float(starts.min())
    mpmath.mp.dps = 50
    assert mpmath.mpf(np.pi) - mpmath.mpf(lowest) >= 2 * mpmath.pi
    assert not np.any(starts == -np.pi)  # every lower-face cell, at every level
    assert np.all((starts == lowest) | (starts > -np.pi + 0.1))  # the others as they are
    assert tree.leaf_boxes()[:, 0, 0].min() == -np.pi  # the leaves keep the box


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


@pytest.mark.slow
@HYP
@given(data=st.data(), n=st.integers(1, 3))
def test_adjacency_matches_brute_force(data, n):
    periodic = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
    tree = random_tree(data, n, periodic=periodic, max_depth=4 if n == 3 else 6)
    adj = tree.adjacency()
    assert adj.dtype == bool and adj.shape == (tree.n_leaves,) * 2
    assert (adj != adj.T).nnz == 0
    np.testing.assert_array_equal(adj.toarray(), brute_adjacency(tree))


@HYP
@given(data=st.data(), n=st.integers(1, 3))
def test_locate_below_the_coarse_table_matches_brute_force(data, n):
    # a one-level table: every point deeper than level 1 goes through the per-level search
    import moveplan.regions.location as location_module

    tree = random_tree(data, n, max_depth=6 if n < 3 else 4)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**16)))
    pts = rng.uniform(-0.1, 1.1, (300, n))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(location_module, "_COARSE_BITS", n)
        np.testing.assert_array_equal(tree.locate(pts), brute_locate(tree, pts))


@pytest.mark.slow
@HYP
@given(data=st.data(), n=st.integers(1, 3))
def test_exit_faces_match_brute_force(data, n):
    periodic = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
    tree = random_tree(data, n, periodic=periodic, max_depth=4 if n == 3 else 6)
    adj = brute_adjacency(tree)
    side = 1 << tree.max_depth
    h = (1 << (tree.max_depth - tree.level.astype(np.int64)))[:, None]
    lo, hi = tree.coords * h, (tree.coords + 1) * h
    for axis in range(n):
        for sign in (1, -1):
            indptr, dst, box_face = tree.exit_faces(axis, sign)
            src = np.repeat(np.arange(tree.n_leaves), np.diff(indptr))
            got = np.zeros_like(adj)
            got[src, dst] = True
            assert len(src) == int(got.sum())  # each pair once
            # a neighbour across the face on side `sign`: it starts where the leaf ends
            face, other = (hi[:, axis], lo[:, axis]) if sign > 0 else (lo[:, axis], hi[:, axis])
            meets = face[:, None] == other[None, :]
            if periodic[axis]:  # glued faces: the box's upper face is its lower one
                meets |= (face[:, None] % side) == (other[None, :] % side)
            np.testing.assert_array_equal(got, adj & meets)
            assert np.array_equal(box_face, np.zeros(tree.n_leaves, bool) if periodic[axis]
                                  else (face == (side if sign > 0 else 0)))


def test_blocked_levels_build_the_same_tree(monkeypatch):
    import moveplan.regions.sampled as sampled_module

    def rings(X):
        r = np.sqrt((X ** 2).sum(axis=1))
        return ((r < 0.6).astype(np.int64) | ((np.abs(r - 0.8) < 0.05).astype(np.int64) << 1)
                | ((X[:, 0] > X[:, -1] ** 2).astype(np.int64) << 4))

    for n, periodic in ((2, [True, False]), (3, [False, False, True])):
        box = [[-1.0, 1.0]] * n
        whole = RegionTree.build(box, rings, min_depth=2, max_depth=6 if n == 2 else 5,
                                 periodic=periodic)
        monkeypatch.setattr(sampled_module, "_BUILD_CHUNK", 37)
        blocked = RegionTree.build(box, rings, min_depth=2, max_depth=6 if n == 2 else 5,
                                   periodic=periodic)
        monkeypatch.undo()
        a, b = whole.to_arrays(), blocked.to_arrays()
        assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
        assert whole.evaluations == blocked.evaluations  # each lattice point once still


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
    # every leaf's corner count agrees with the classifier
    corners = (np.arange(4)[:, None] >> np.arange(2)) & 1
    lower = tree.leaf_boxes()[:, :, 0]
    size = tree.leaf_boxes()[:, :, 1] - lower
    cpts = (lower[:, None, :] + corners * size[:, None, :]).reshape(-1, 2)
    np.testing.assert_array_equal(tree.counts[:, 0], f(cpts).reshape(-1, 4).sum(axis=1))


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
    # the tree keeps copies: the caller's arrays stay the caller's
    arrays = tree.to_arrays()
    copy = RegionTree.from_arrays(arrays)
    arrays["inside"][:] = 0
    arrays["coords"][:] = 0
    assert copy.measure(0) == tree.measure(0)
    np.testing.assert_array_equal(copy.coords, tree.coords)


def test_release_faces_drops_them_and_they_come_back():
    tree = RegionTree.build(UNIT2, disk([0.0, 0.5], 0.3), max_depth=6, periodic=[True, False])
    before = [tuple(a.copy() for a in tree.exit_faces(axis, sign))
              for axis in range(2) for sign in (1, -1)]
    adjacency = tree.adjacency().copy()
    fresh = RegionTree.from_arrays(tree.to_arrays())  # nothing built yet
    for t in (tree, fresh):
        t.release_faces()
        assert not t._exits  # (the exit faces are kept apart from the components)
        assert t._edges is None and (t.adjacency() != adjacency).nnz == 0
    again = [tree.exit_faces(axis, sign) for axis in range(2) for sign in (1, -1)]
    for old, new in zip(before, again):
        assert all(np.array_equal(a, b) for a, b in zip(old, new))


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
        ({"box": [[0.0, 1.0]] * 8}, "n <= 7"),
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


# ---------------------------------------------------------------------- certified trees
class IntervalRegion:
    """A BoxClassifier from functions written over the arithmetic protocol: channel c is the
    set where every function of ``channels[c]`` is > 0 (signs proven with centred forms)."""

    def __init__(self, channels):
        self.functions = channels
        self.channels = len(channels)
        self.calls = 0

    def _evaluate(self, lower, upper):
        from moveplan.core import arith

        duals = arith.Dual.variables(arith.box(lower, upper))
        out = []
        for funcs in self.functions:
            values = []
            for f in funcs:
                d = f(*duals)
                d = d._tight(d.value, d.center, d.grad)
                values.append((arith.sign3(d.value), d.grad))
            out.append(values)
        return out

    def classify(self, lower, upper, state, directions=None):
        from moveplan.core import arith

        self.calls += 1
        inside = np.zeros(len(lower), dtype=np.int64)
        outside = np.zeros(len(lower), dtype=np.int64)
        slides = np.zeros((len(lower), self.channels), dtype=np.int64)
        for c, values in enumerate(self._evaluate(lower, upper)):
            signs = np.stack([s for s, _ in values])
            status = signs.min(axis=0)
            inside[status == arith.POSITIVE] |= 1 << c
            outside[status == arith.NEGATIVE] |= 1 << c
            if directions is not None:
                ok = np.ones((len(lower), len(directions)), dtype=bool)
                for sign, grad in values:
                    open_ = sign == arith.UNKNOWN
                    low = np.zeros((len(lower), len(directions)))
                    for k, g in enumerate(grad):
                        v = directions[:, k][None, :]
                        glo = np.broadcast_to(arith.lower(g), (len(lower),))[:, None]
                        ghi = np.broadcast_to(arith.upper(g), (len(lower),))[:, None]
                        low += np.where(v > 0, v * glo, v * ghi)
                    ok &= ~open_[:, None] | (np.nan_to_num(low, nan=-1.0) > 0)
                weights = np.left_shift(np.int64(1), np.arange(len(directions)))
                slides[:, c] = (ok * weights).sum(axis=1)
        if directions is not None:
            return inside, outside, None, slides
        return inside, outside, None

    def sample(self, points):
        bits = np.zeros(len(points), dtype=np.int64)
        for c, funcs in enumerate(self.functions):
            ok = np.all([f(points[:, 0], points[:, 1]) > 0 for f in funcs], axis=0)
            bits |= np.where(ok, 1 << c, 0)
        return bits


def disk_function(cx, cy, r):
    from moveplan.core import arith

    return lambda x, y: r * r - arith.sqr(x - cx) - arith.sqr(y - cy)


def test_certified_disk_bounds_are_proven_and_the_count_exact():
    r = 0.6
    tree = RegionTree.certify(SQUARE, IntervalRegion([[disk_function(0.05, -0.02, r)]]),
                              min_depth=3, max_depth=8)
    assert tree.certified
    estimate, inner, outer = tree.measure(0)
    assert inner <= np.pi * r * r <= outer
    assert abs(estimate - np.pi * r * r) <= 0.005 * np.pi * r * r
    comps = tree.components(0)
    assert comps.count == 1 and comps.count_range() == (1, 1)
    assert comps.unattached().size == 0  # every undecided leaf slides into the disk


def test_certified_labels_hold_at_every_point_of_their_cell():
    rng = np.random.default_rng(0)
    f = disk_function(0.1, 0.0, 0.5)
    tree = RegionTree.certify(SQUARE, IntervalRegion([[f]]), min_depth=3, max_depth=6)
    boxes = tree.leaf_boxes()
    cls = tree.leaf_class(0)
    for _ in range(20):
        X = boxes[:, :, 0] + (boxes[:, :, 1] - boxes[:, :, 0]) * rng.random((len(boxes), 2))
        value = f(X[:, 0], X[:, 1])
        assert np.all(value[cls == INSIDE] > 0) and np.all(value[cls == OUTSIDE] <= 0)


def test_two_disks_that_touch_at_a_point_leave_the_count_open_there():
    """The union of two disks tangent at the origin: no resolution separates their outer
    cells, so the count is the range [1, 2], and the unproven cells are at the contact."""
    from moveplan.core import arith

    left, right = disk_function(-0.4, 0.0, 0.4), disk_function(0.4, 0.0, 0.4)

    def union(x, y):
        return arith.maximum(left(x, y), right(x, y))

    tree = RegionTree.certify(SQUARE, IntervalRegion([[union]]), min_depth=3, max_depth=8)
    comps = tree.components(0)
    assert comps.count == 2
    assert comps.count_range() == (1, 2)
    where = tree.leaf_boxes()[comps.unattached()].mean(axis=2)
    assert where.size and np.all(np.abs(where).max(axis=1) < 0.1)


def test_a_band_thinner_than_a_cell_is_not_stepped_over():
    """A disk cut by a band narrower than the finest cell: the corner-sampled tree never
    samples inside the band and reports one region; the certified one cannot prove the halves
    joined (range [1, 2]) and, once a cell is narrower than the band, proves two."""
    from moveplan.core import arith

    w = 0.004  # half width of the band; finest cell side 2 / 2^8 = 0.0078
    f = disk_function(0.0, 0.0, 0.7)

    def band(x, y):
        return arith.maximum(y - (0.3 + w), (0.3 - w) - y)

    def sampled(p):
        return ((f(p[:, 0], p[:, 1]) > 0) & (band(p[:, 0], p[:, 1]) > 0)).astype(np.int64)

    coarse = RegionTree.build(SQUARE, sampled, min_depth=4, max_depth=8)
    assert coarse.components(0).count == 1  # stepped over: wrong, and not flagged
    certified = RegionTree.certify(SQUARE, IntervalRegion([[f, band]]), min_depth=4,
                                   max_depth=8)
    lo, hi = certified.components(0).count_range()
    assert lo == 1 and hi == 2
    fine = RegionTree.certify(SQUARE, IntervalRegion([[f, band]]), min_depth=4, max_depth=10)
    assert fine.components(0).count_range() == (2, 2)


def test_certified_tree_round_trip():
    tree = RegionTree.certify(SQUARE, IntervalRegion([[disk_function(0.0, 0.0, 0.5)]]),
                              min_depth=3, max_depth=6)
    again = RegionTree.from_arrays(tree.to_arrays())
    assert again.certified and np.array_equal(again.directions, tree.directions)
    assert again.measure(0) == tree.measure(0)
    assert again.components(0).count_range() == tree.components(0).count_range()


def test_a_classifier_that_proves_both_is_refused():
    class Liar:
        channels = 1

        def classify(self, lower, upper, state, directions=None):
            ones = np.ones(len(lower), dtype=np.int64)
            return (ones, ones, None) if directions is None else (ones, ones, None,
                                                                  np.zeros((len(lower), 1)))

        def sample(self, points):
            return np.zeros(len(points), dtype=np.int64)

    with pytest.raises(InputError, match="both inside and outside"):
        RegionTree.certify(SQUARE, Liar(), min_depth=2, max_depth=3)
