"""Connected components of a channel of a :class:`RegionTree`, with what they prove.

Two leaves are adjacent when they share a piece of face of positive measure (periodic faces are
glued). For one channel:

- the *inner components* are the components of the INSIDE leaves: in a certified tree each lies
  in one connected component of the region (its leaves are proven to lie in the region and
  adjacent closed leaves overlap on a face);
- the *outer components* are the components of the INSIDE and UNDECIDED leaves together: each
  connected component of the region lies in one of them, since a path of the region can only
  pass from leaf to leaf through points that no OUTSIDE leaf (a closed set proven to miss the
  region) holds, and every leaf around such a point is then INSIDE or UNDECIDED;
- an UNDECIDED leaf is *attached* when every point of the region in it is proven connected,
  inside the region, to an INSIDE leaf: the classifier proved a direction along which the
  region only grows inside the leaf, and every leaf across the faces that direction leads to is
  INSIDE, OUTSIDE (where no point of the region can arrive) or attached itself. When every
  undecided leaf of an outer component is attached, each region component in it contains an
  INSIDE leaf, so it holds at least one and at most as many region components as inner ones.

So the number of region components is at least the number of outer components that hold an
inner one, and, when every undecided leaf is attached, at most the number of inner components:
equal ends prove the count. A corner-sampled tree gives the same structures, without proof.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

from moveplan.regions.tree import INSIDE, UNDECIDED, RegionTree, direction_vectors

__all__ = ["Components", "components"]


@dataclass(frozen=True, eq=False)
class Components:
    """Inner and outer components of one channel, and the attribution of undecided leaves.

    Attributes
    ----------
    labels : (L,) inner component per INSIDE leaf (ordered by decreasing ``inner``), else -1.
    count : number of inner components.
    inner : (count,) volume of each inner component (proven part of the region).
    outer : (count,) volume of the outer component holding it (the region component that holds
        an inner component lies in it).
    estimate : (count,) ``inner`` plus the estimated region volume of the undecided leaves
        attributed to it.
    owner : (L,) for UNDECIDED leaves, the inner component nearest through the outer component
        (the one its region volume is attributed to), -1 when the outer component has none.
    outer_labels : (L,) outer component of INSIDE and UNDECIDED leaves, else -1.
    outer_count : number of outer components.
    outer_of : (count,) the outer component of each inner component.
    attached : (L,) bool, UNDECIDED leaves whose region points are proven to connect to an
        INSIDE leaf (always False in a corner-sampled tree).
    """

    labels: np.ndarray
    count: int
    inner: np.ndarray
    outer: np.ndarray
    estimate: np.ndarray
    owner: np.ndarray
    outer_labels: np.ndarray
    outer_count: int
    outer_of: np.ndarray
    attached: np.ndarray

    @property
    def boundary_owner(self) -> np.ndarray:
        """Alias of :attr:`owner` (the corner-sampled name)."""
        return self.owner

    def count_range(self, proven: bool) -> tuple[int, int | None]:
        """Bounds [lo, hi] on the number of region components.

        lo: outer components that hold an inner one. hi: the inner components, or None when
        some undecided leaf of such an outer component is not attached (``proven`` trees), since
        a component thinner than a leaf could then hide in it."""
        holding = np.unique(self.outer_of) if self.count else np.zeros(0, dtype=np.int64)
        lo = int(holding.size)
        if not proven:
            return lo, self.count
        open_leaves = (self.outer_labels >= 0) & (self.labels < 0) & ~self.attached
        if np.any(np.isin(self.outer_labels[open_leaves], holding)):
            return lo, None
        return lo, self.count

    def unattached(self) -> np.ndarray:
        """Indices of the undecided leaves whose region points are not proven to connect to an
        INSIDE leaf."""
        return np.flatnonzero((self.outer_labels >= 0) & (self.labels < 0) & ~self.attached)


def _order_by_volume(raw: np.ndarray, count: int, nodes: np.ndarray, vol: np.ndarray
                     ) -> np.ndarray:
    """Relabel components so that ids run by decreasing volume (ties: first leaf)."""
    volume = np.bincount(raw, weights=vol[nodes], minlength=count)
    first = np.full(count, np.iinfo(np.int64).max, dtype=np.int64)
    np.minimum.at(first, raw, nodes)
    order = np.lexsort((first, -volume))
    rank = np.empty(count, dtype=np.int64)
    rank[order] = np.arange(count)
    return rank[raw]


def components(tree: RegionTree, channel: int, min_cells: int = 0) -> Components:
    """The :class:`Components` of ``channel`` (use :meth:`RegionTree.components`, cached).

    ``min_cells`` (corner-sampled trees only): inner components of fewer finest cells are below
    the tree's resolution; they are merged into the largest inner component of their outer
    component, or dropped when it has none large enough.
    """
    cls = tree.leaf_class(channel)
    vol = tree.leaf_volume()
    frac = tree.leaf_fraction(channel)
    L = tree.n_leaves
    adjacency = tree.adjacency()
    inside = np.flatnonzero(cls == INSIDE)
    region = np.flatnonzero(cls != 0)  # INSIDE or UNDECIDED
    labels = np.full(L, -1, dtype=np.int64)
    outer_labels = np.full(L, -1, dtype=np.int64)
    count = outer_count = 0
    if region.size:
        outer_count, raw = connected_components(adjacency[region][:, region], directed=False)
        outer_labels[region] = raw
    if inside.size:
        count, raw = connected_components(adjacency[inside][:, inside], directed=False)
        if min_cells > 0 and not tree.certified and count > 1:
            raw, count, keep = _merge_small(tree, inside, raw, count, outer_labels, vol,
                                            min_cells)
            inside, raw = inside[keep], raw[keep]
        labels[inside] = _order_by_volume(raw, count, inside, vol)
    outer_of = np.full(count, -1, dtype=np.int64)
    if count:
        outer_of[labels[inside]] = outer_labels[inside]
    inner = np.bincount(labels[inside], weights=vol[inside], minlength=count)
    outer_volume = np.bincount(outer_labels[region], weights=vol[region],
                               minlength=outer_count)
    outer = outer_volume[outer_of] if count else np.zeros(0)
    owner = _nearest_inner(adjacency, region, inside, labels, L)
    undecided = cls == UNDECIDED
    owned = undecided & (owner >= 0)
    estimate = inner + np.bincount(owner[owned], weights=frac[owned] * vol[owned],
                                   minlength=count)
    attached = _attached(tree, channel, cls) if tree.certified else np.zeros(L, dtype=bool)
    for array in (labels, inner, outer, estimate, owner, outer_labels, outer_of, attached):
        array.setflags(write=False)
    return Components(labels, int(count), inner, outer, estimate, owner, outer_labels,
                      int(outer_count), outer_of, attached)


def _nearest_inner(adjacency: sp.csr_matrix, region: np.ndarray, inside: np.ndarray,
                   labels: np.ndarray, L: int) -> np.ndarray:
    """For every UNDECIDED leaf, the inner component nearest to it in leaf hops through the
    outer component (-1 when none is reachable); -1 for the other leaves."""
    owner = np.full(L, -1, dtype=np.int64)
    if not inside.size or region.size == inside.size:
        return owner
    position = np.full(L, -1, dtype=np.int64)
    position[region] = np.arange(region.size)
    sub = adjacency[region][:, region]
    _, _, sources = dijkstra(sub, directed=False, indices=position[inside], unweighted=True,
                             min_only=True, return_predecessors=True)
    reached = sources >= 0
    nodes = region[reached]
    nearest = labels[region[sources[reached]]]
    undecided = labels[nodes] < 0
    owner[nodes[undecided]] = nearest[undecided]
    return owner


def _merge_small(tree: RegionTree, inside: np.ndarray, raw: np.ndarray, count: int,
                 outer_labels: np.ndarray, vol: np.ndarray, min_cells: int):
    """Corner-sampled trees: inner components under ``min_cells`` finest cells join the
    largest inner component of their outer component, or are dropped."""
    cell = float(np.prod(tree.box[:, 1] - tree.box[:, 0])) / 2.0 ** (tree.n * tree.max_depth)
    size = np.bincount(raw, weights=vol[inside], minlength=count)
    small = size < min_cells * cell * (1 - 1e-9)
    outer = np.full(count, -1, dtype=np.int64)
    outer[raw] = outer_labels[inside]
    # the largest component of each outer component
    order = np.lexsort((-size, outer))
    heads = order[np.r_[True, outer[order][1:] != outer[order][:-1]]]
    head_of = np.full(outer.max() + 1, -1, dtype=np.int64)
    head_of[outer[heads]] = heads
    target = np.arange(count)
    big_head = ~small[head_of[outer]]
    merge = small & big_head
    target[merge] = head_of[outer[merge]]
    keep_component = ~small | merge
    new_id = np.cumsum(keep_component) - 1
    final = np.where(keep_component[target], new_id[target], -1)
    keep = final[raw] >= 0
    return final[raw][keep], int(keep_component.sum()), keep


def _attached(tree: RegionTree, channel: int, cls: np.ndarray) -> np.ndarray:
    """(L,) bool: UNDECIDED leaves whose region points are proven to reach an INSIDE leaf.

    A leaf qualifies through a direction v of its ``directions`` bitmask (the region only grows
    along v inside the leaf): sliding along v, a region point stays in the region until it
    leaves through a face on the side sign(v_k) of an axis k with v_k != 0. If every leaf across
    those faces is INSIDE, OUTSIDE (whose closed cells no region point can reach) or attached,
    and no such face is the box's own unglued face, the point reaches an INSIDE leaf. Computed
    as a fixed point, starting from no attached leaf, so the chains that prove it are finite.
    """
    L = tree.n_leaves
    attached = np.zeros(L, dtype=bool)
    undecided = cls == UNDECIDED
    if tree.directions is None or not undecided.any():
        return attached
    vectors = direction_vectors(tree.n)
    masks = tree.directions[:, channel]
    candidates = np.flatnonzero(undecided & (masks != 0))
    if not candidates.size:
        return attached
    # per (axis, side): neighbours of the candidate leaves, and whether that face is the box's
    neighbours = {}
    box_face = {}
    h = np.left_shift(1, tree.max_depth - tree.level.astype(np.int64))
    a = tree.coords * h[:, None]
    side = 1 << tree.max_depth
    for axis in range(tree.n):
        for sign in (1, -1):
            src, dst = tree.face_neighbours(axis, sign)
            neighbours[axis, sign] = sp.csr_matrix(
                (np.ones(src.size, dtype=np.int64), (src, dst)), shape=(L, L))
            if tree.periodic[axis]:
                box_face[axis, sign] = np.zeros(L, dtype=bool)
            else:
                box_face[axis, sign] = (a[:, axis] + h == side) if sign > 0 else (
                    a[:, axis] == 0)
    settled = cls != UNDECIDED  # INSIDE or OUTSIDE
    for _ in range(L):  # each round attaches at least one leaf or stops
        good = settled | attached
        newly = np.zeros(L, dtype=bool)
        for d, v in enumerate(vectors):
            use = candidates[((masks[candidates] >> d) & 1).astype(bool) & ~attached[candidates]]
            if not use.size:
                continue
            ok = np.ones(use.size, dtype=bool)
            for axis in np.flatnonzero(v):
                sign = int(v[axis])
                ok &= ~box_face[axis, sign][use]
                matrix = neighbours[axis, sign][use]
                # a face is good when every neighbour across it is settled or attached
                counts = np.asarray(matrix.sum(axis=1)).ravel()
                good_counts = matrix @ good.astype(np.int64)
                ok &= (good_counts == counts) & (counts > 0)
            newly[use[ok]] = True
        if not newly.any():
            break
        attached |= newly
    return attached
