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

from moveplan.regions.labels import INSIDE, UNDECIDED, direction_vectors

# The functions take the tree (a moveplan.regions.tree.RegionTree) as their first argument;
# the tree module imports this one, not the other way round.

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
    destination : (L,) for attached leaves, the one inner component all their region points
        are proven to connect to (-1 when not proven unique); -1 for every other leaf.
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
    destination: np.ndarray

    @property
    def boundary_owner(self) -> np.ndarray:
        """Alias of :attr:`owner` (the corner-sampled name)."""
        return self.owner

    def count_range(self) -> tuple[int, int]:
        """Bounds [lo, hi] on the number of region components.

        lo: outer components that hold an inner one (each holds a region component of its
        own, proven). hi: the inner components (groups not proven to be one region component):
        it bounds the region components that hold an INSIDE leaf, which is all of them when
        :meth:`unattached` is empty."""
        holding = np.unique(self.outer_of) if self.count else np.zeros(0, dtype=np.int64)
        return int(holding.size), int(self.count)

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


def components(tree, channel: int, min_cells: int = 0, links=()) -> Components:
    """The :class:`Components` of ``channel`` (use :meth:`RegionTree.components`, cached).

    ``min_cells`` (corner-sampled trees only): inner components of fewer finest cells are below
    the tree's resolution; they are merged into the largest inner component of their outer
    component, or dropped when it has none large enough. ``links``: pairs of INSIDE leaves
    proven (elsewhere, e.g. by a certified path) to lie in one region component; their inner
    components are merged.
    """
    if links:
        return _relinked(tree.components(channel, min_cells), links)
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
    among_region = adjacency[region][:, region]
    if region.size:
        outer_count, raw = connected_components(among_region, directed=False)
        outer_labels[region] = raw
    attached = np.zeros(L, dtype=bool)
    destination = np.full(L, -1, dtype=np.int64)
    if inside.size:
        count, raw = connected_components(adjacency[inside][:, inside], directed=False)
        if min_cells > 0 and not tree.certified and count > 1:
            raw, count, keep = _merge_small(tree, inside, raw, count, outer_labels, vol,
                                            min_cells)
            inside = inside[keep]
        if tree.certified:
            slides = _slides(tree, channel, cls)
            attached = slides[0]
            raw, count, destination = _connect(adjacency, cls, inside, raw, count, *slides)
        labels[inside] = _order_by_volume(raw, count, inside, vol)
        if tree.certified:  # destinations in the final numbering
            final = np.full(count, -1, dtype=np.int64)
            final[raw] = labels[inside]
            known = destination >= 0
            destination[known] = final[destination[known]]
    outer_of = np.full(count, -1, dtype=np.int64)
    if count:
        outer_of[labels[inside]] = outer_labels[inside]
    inner = np.bincount(labels[inside], weights=vol[inside], minlength=count)
    outer_volume = np.bincount(outer_labels[region], weights=vol[region],
                               minlength=outer_count)
    outer = outer_volume[outer_of] if count else np.zeros(0)
    owner = _nearest_inner(among_region, region, inside, labels, L, outer_labels, outer_of,
                           outer_count)
    undecided = cls == UNDECIDED
    # an attached leaf's region volume goes where its points are proven to go
    owner = np.where(undecided & (destination >= 0), destination, owner)
    owned = undecided & (owner >= 0)
    estimate = inner + np.bincount(owner[owned], weights=frac[owned] * vol[owned],
                                   minlength=count)
    for array in (labels, inner, outer, estimate, owner, outer_labels, outer_of, attached,
                  destination):
        array.setflags(write=False)
    return Components(labels, int(count), inner, outer, estimate, owner, outer_labels,
                      int(outer_count), outer_of, attached, destination)


def _relinked(base: Components, links) -> Components:
    """``base`` with the inner components of every linked pair of INSIDE leaves merged (the
    measures are sums over the merged components; the outer components do not change)."""
    pairs = np.asarray(links, dtype=np.int64).reshape(-1, 2)
    a, b = base.labels[pairs[:, 0]], base.labels[pairs[:, 1]]
    if np.any(a < 0) or np.any(b < 0):
        raise ValueError("links must join INSIDE leaves of the channel")
    graph = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(base.count, base.count))
    count, group_of = connected_components(graph, directed=False)
    inner = np.bincount(group_of, weights=base.inner, minlength=count)
    first = np.full(count, np.iinfo(np.int64).max, dtype=np.int64)
    np.minimum.at(first, group_of, np.arange(base.count))
    order = np.lexsort((first, -inner))
    rank = np.empty(count, dtype=np.int64)
    rank[order] = np.arange(count)
    new_of_old = rank[group_of]

    def renumber(values):
        return np.where(values >= 0, new_of_old[np.maximum(values, 0)], -1)

    inner = np.bincount(new_of_old, weights=base.inner, minlength=count)
    estimate = np.bincount(new_of_old, weights=base.estimate, minlength=count)
    outer = np.zeros(count)
    outer[new_of_old] = base.outer
    outer_of = np.full(count, -1, dtype=np.int64)
    outer_of[new_of_old] = base.outer_of
    arrays = (renumber(base.labels), inner, outer, estimate, renumber(base.owner),
              base.outer_labels, outer_of, base.attached, renumber(base.destination))
    for array in arrays:
        array.setflags(write=False)
    labels, inner, outer, estimate, owner, outer_labels, outer_of, attached, destination = \
        arrays
    return Components(labels, int(count), inner, outer, estimate, owner, outer_labels,
                      base.outer_count, outer_of, attached, destination)


def _nearest_inner(sub: sp.csr_matrix, region: np.ndarray, inside: np.ndarray,
                   labels: np.ndarray, L: int, outer_labels: np.ndarray, outer_of: np.ndarray,
                   outer_count: int) -> np.ndarray:
    """For every UNDECIDED leaf, the inner component nearest to it in leaf hops through the
    outer component (-1 when none is reachable); -1 for the other leaves. ``sub``: the
    adjacency among the ``region`` leaves; ``outer_labels``, ``outer_of``, ``outer_count``:
    the outer components (where none holds two inner ones, each gives its own to its leaves,
    and no search is needed)."""
    owner = np.full(L, -1, dtype=np.int64)
    if not inside.size or region.size == inside.size:
        return owner
    held = np.bincount(outer_of, minlength=outer_count)
    if held.max() <= 1:  # one inner component per outer one at most: it is the nearest
        sole = np.full(outer_count, -1, dtype=np.int64)
        sole[outer_of] = np.arange(outer_of.size)
        open_ = region[labels[region] < 0]
        owner[open_] = sole[outer_labels[open_]]
        return owner
    position = np.full(L, -1, dtype=np.int64)
    position[region] = np.arange(region.size)
    _, _, sources = dijkstra(sub, directed=False, indices=position[inside], unweighted=True,
                             min_only=True, return_predecessors=True)
    reached = sources >= 0
    nodes = region[reached]
    nearest = labels[region[sources[reached]]]
    undecided = labels[nodes] < 0
    owner[nodes[undecided]] = nearest[undecided]
    return owner


def _merge_small(tree, inside: np.ndarray, raw: np.ndarray, count: int,
                 outer_labels: np.ndarray, vol: np.ndarray, min_cells: int):
    """Corner-sampled trees: inner components under ``min_cells`` finest cells join their
    largest neighbour across an undecided leaf, or are dropped when they touch none and their
    group stays under the threshold. Returns (labels of the kept INSIDE leaves, count, keep)."""
    cell = float(np.prod(tree.box[:, 1] - tree.box[:, 0])) / 2.0 ** (tree.n * tree.max_depth)
    inner_raw = np.bincount(raw, weights=vol[inside], minlength=count)
    small = inner_raw < min_cells * cell * (1 - 1e-9)
    label_of = np.full(tree.n_leaves, -1, dtype=np.int64)
    label_of[inside] = raw
    lo, hi, _ = tree.face_edges()
    b = np.concatenate([lo, hi])
    c = label_of[np.concatenate([hi, lo])]
    sel = (outer_labels[b] >= 0) & (label_of[b] < 0) & (c >= 0)  # an undecided leaf
    pair = np.unique(b[sel] * count + c[sel])
    pb, pc = pair // count, pair % count
    # components meeting at one undecided leaf: link each to the largest one there
    order = np.lexsort((-inner_raw[pc], pb))
    pb, pc = pb[order], pc[order]
    starts = np.r_[True, pb[1:] != pb[:-1]] if pb.size else pb.astype(bool)
    head = pc[np.maximum.accumulate(np.where(starts, np.arange(pb.size), 0))] if pb.size \
        else pc
    # each small component points at its largest neighbour (a small one may point at a larger
    # small one); the pointer graph is a forest with at most one large root per tree
    linked = (head != pc) & small[pc]
    member, target = pc[linked], head[linked]
    order = np.lexsort((-inner_raw[target], member))
    member, target = member[order], target[order]
    first = np.r_[True, member[1:] != member[:-1]] if member.size else member.astype(bool)
    best = np.arange(count)
    best[member[first]] = target[first]
    edges = np.flatnonzero(best != np.arange(count))
    graph = sp.coo_matrix((np.ones(edges.size), (edges, best[edges])), shape=(count, count))
    groups, group_of = connected_components(graph, directed=False)
    group_size = np.bincount(group_of, weights=inner_raw, minlength=groups)
    has_large = np.bincount(group_of, weights=~small, minlength=groups) > 0
    keep_group = has_large | (group_size >= min_cells * cell)
    new_id = np.cumsum(keep_group) - 1
    labels = np.where(keep_group[group_of], new_id[group_of], -1)[raw]
    keep = labels >= 0
    return labels[keep], int(keep_group.sum()), keep


def _slides(tree, channel: int, cls: np.ndarray):
    """UNDECIDED leaves whose region points are proven to reach an INSIDE leaf.

    A leaf qualifies through a direction v of its ``directions`` bitmask (the region only grows
    along v inside the leaf): sliding along v, a region point stays in the region until it
    leaves through a face on the side sign(v_k) of an axis k with v_k != 0. If every leaf across
    those faces is INSIDE, OUTSIDE (whose closed cells no region point can reach) or attached,
    and no such face is the box's own unglued face, the point reaches an INSIDE leaf. Computed
    as a fixed point, starting from no attached leaf, so the chains that prove it are finite.

    Returns (attached (L,) bool, round (L,) int: the round a leaf was attached in, -1 if not,
    pair_leaf (P,): the leaf of every (leaf, direction) pair that attaches it, and the CSR of
    the leaves across each pair's exit faces: pair_index (E,) sorted, neighbour (E,)).
    """
    L = tree.n_leaves
    attached = np.zeros(L, dtype=bool)
    round_of = np.full(L, -1, dtype=np.int64)
    nothing = (attached, round_of, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64),
               np.zeros(0, dtype=np.int64))
    undecided = cls == UNDECIDED
    if tree.directions is None or not undecided.any():
        return nothing
    vectors = direction_vectors(tree.n)
    masks = tree.directions[:, channel]
    candidates = np.flatnonzero(undecided & (masks != 0))
    if not candidates.size:
        return nothing
    # every (leaf, direction) to try, and the leaves across its exit faces (CSR layout)
    pair_leaf, pair_dir = np.nonzero(((masks[candidates, None] >> np.arange(len(vectors)))
                                      & 1).astype(bool))
    pair_leaf = candidates[pair_leaf]
    blocked = np.zeros(pair_leaf.size, dtype=bool)
    pieces_pair, pieces_leaf = [], []
    for axis in range(tree.n):
        for sign in (1, -1):
            uses = vectors[pair_dir, axis] == sign
            if not uses.any():
                continue
            indptr, indices, box_face = tree.exit_faces(axis, sign)
            rows = np.flatnonzero(uses)
            leaves = pair_leaf[rows]
            blocked[rows] |= box_face[leaves]
            counts = indptr[leaves + 1] - indptr[leaves]
            blocked[rows[counts == 0]] = True
            starts = np.repeat(indptr[leaves], counts)
            offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
            pieces_pair.append(np.repeat(rows, counts))
            pieces_leaf.append(indices[starts + offsets])
    keep = ~blocked
    if not keep.any():
        return nothing
    pair_index = np.concatenate(pieces_pair)
    neighbour = np.concatenate(pieces_leaf)
    alive = keep[pair_index]
    new_id = np.cumsum(keep) - 1
    pair_index, neighbour = new_id[pair_index[alive]], neighbour[alive]
    pair_leaf = pair_leaf[keep]
    order = np.argsort(pair_index, kind="stable")
    pair_index, neighbour = pair_index[order], neighbour[order]
    P = pair_leaf.size
    settled = cls != UNDECIDED  # INSIDE or OUTSIDE
    for step in range(L):  # each round attaches at least one leaf or stops
        good = settled | attached
        bad = np.bincount(pair_index, weights=~good[neighbour], minlength=P)
        ok = (bad == 0) & ~attached[pair_leaf]
        if not ok.any():
            break
        newly = np.unique(pair_leaf[ok])
        attached[newly] = True
        round_of[newly] = step
    return attached, round_of, pair_leaf, pair_index, neighbour


def _ranges(start: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The concatenated index ranges [start[i], start[i] + counts[i])."""
    total = int(counts.sum())
    return np.repeat(start - np.cumsum(counts) + counts, counts) + np.arange(total)


def _connect(adjacency, cls, inside, raw, count, attached, round_of, pair_leaf, pair_index,
             neighbour):
    """Merge inner components proven to lie in one region component, and give every attached
    leaf the component its region points reach when that is proven unique.

    A (leaf, direction) pair leads to the components of the leaves across its exit faces
    (INSIDE leaves: theirs; attached leaves: their destination; OUTSIDE leaves: none); when
    they are one component k, every region point of the leaf reaches k. A leaf that touches an
    INSIDE leaf across a face holds region points (that face's, which belong to the INSIDE
    leaf's closed cell), so all the components its pairs lead to, and those of the INSIDE
    leaves it touches, are one region component. Repeated until nothing merges.
    Returns (raw labels of the INSIDE leaves after merging, count, destination (L,)).
    """
    L = len(cls)
    destination = np.full(L, -1, dtype=np.int64)
    if count < 1 or not pair_leaf.size:
        return raw, count, destination
    group = np.arange(count)
    comp = np.full(L, -1, dtype=np.int64)
    comp[inside] = raw
    P = pair_leaf.size
    pair_round = round_of[pair_leaf]
    # a pair counts only with exit neighbours that were settled before its leaf's round
    neighbour_round = round_of[neighbour]
    valid_entry = (cls[neighbour] != UNDECIDED) | (
        (neighbour_round >= 0) & (neighbour_round < pair_round[pair_index]))
    valid_pair = np.bincount(pair_index, weights=~valid_entry, minlength=P) == 0
    # INSIDE neighbours of every attached leaf (any face)
    touching = adjacency[np.flatnonzero(attached)].tocoo()
    touch_leaf = np.flatnonzero(attached)[touching.row]
    touch_comp = comp[touching.col]
    has_inside = touch_comp >= 0
    touch_leaf, touch_comp = touch_leaf[has_inside], touch_comp[has_inside]
    # the valid pairs round by round (ascending pair index within a round), and the exit
    # entries of each (pair_index is sorted: the entries of a pair are one range)
    valid = np.flatnonzero(valid_pair)
    by_round = valid[np.argsort(pair_round[valid], kind="stable")]
    cuts = np.flatnonzero(np.diff(pair_round[by_round])) + 1
    first_entry = np.searchsorted(pair_index, np.arange(P), "left")
    entry_count = np.searchsorted(pair_index, np.arange(P), "right") - first_entry
    groups = []
    for pairs in np.split(by_round, cuts):
        counts = entry_count[pairs]
        groups.append((pairs, np.repeat(np.arange(pairs.size), counts),
                       neighbour[_ranges(first_entry[pairs], counts)]))
    big = np.int64(np.iinfo(np.int64).max // 4)
    for _ in range(8):  # merging can make more destinations unique; a few passes suffice
        code = np.where(cls == INSIDE, np.where(comp >= 0, group[np.maximum(comp, 0)], -1), -1)
        destination[:] = -1
        for pairs, index, across in groups:  # one round at a time
            if not pairs.size:
                continue
            values = np.where(attached[across],
                              np.where(destination[across] >= 0, destination[across], -2),
                              code[across])
            many = np.bincount(index, weights=values == -2, minlength=pairs.size) > 0
            low = np.full(pairs.size, big)
            high = np.full(pairs.size, -1, dtype=np.int64)
            real = values >= 0
            np.minimum.at(low, index[real], values[real])
            np.maximum.at(high, index[real], values[real])
            unique = ~many & (low == high)
            destination[pair_leaf[pairs[unique]]] = high[unique]
        # merges: an attached leaf that touches an INSIDE leaf holds region points (those of
        # the shared face), so its destination and that leaf's group are one region component
        known = destination[touch_leaf] >= 0
        a, b = destination[touch_leaf[known]], group[touch_comp[known]]
        differ = a != b
        if not differ.any():
            break
        graph = sp.coo_matrix((np.ones(int(differ.sum())), (a[differ], b[differ])),
                              shape=(count, count))
        _, label = connected_components(graph, directed=False)
        # group and destination hold group ids: both are relabelled (a destination found in
        # this pass names a group of this pass, which the merge may have joined to others)
        group = label[group]
        destination = np.where(destination >= 0, label[np.maximum(destination, 0)], -1)
    # compact the group ids: raw components through their group, destinations (group ids)
    # directly
    groups_left, compact = np.unique(group, return_inverse=True)
    new_raw = compact[raw]
    destination = np.where(destination >= 0,
                           np.searchsorted(groups_left, np.maximum(destination, 0)), -1)
    return new_raw, int(compact.max()) + 1, destination
