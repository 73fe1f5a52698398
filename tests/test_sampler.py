"""Tests of the aspect sampler, the pose projection and the cell lookup behind validity."""

from __future__ import annotations

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.errors import PlanningError
from moveplan.planning import PlanningProblem, plan
from moveplan.planning.cells import ACCEPT, EXACT, REJECT, AspectCells
from moveplan.planning.sampler import aspect_region
from moveplan.planning.space import ConstrainedProblem
from moveplan.planning.validity import AspectValidity, ExactValidity
from moveplan.robots import load_robot

# A4 of the paper's five-bar, working mode (-1, -1), det A > 0: a crescent over the base whose
# horns end near (0, 1) and (14, 2); its middle (x = 7) is at y = 8 to 10.
CRESCENT = 4
# A1, working mode (1, -1), det A > 0: a C around the right base joint over which theta1 turns
# by about 5 rad, across +-pi (its joints must be lifted, not wrapped).
WINDING = 1
# The published 3-RPR pair: same rho, two assembly modes in one aspect (det A > 0).
RPR3_START = np.array([14.674, -3.013, np.radians(122.2)])
RPR3_GOAL = np.array([-5.496, -13.935, np.radians(-2.7)])

RESIDUAL = 1e-9  # |F(X, q)| of a sampled state, relative to the squared length scale


def _problem(amap, aspect, start, goal, **options) -> PlanningProblem:
    robot = amap.robot
    mode = amap.charts[aspect.chart].working_mode
    q, ok = robot.inverse(np.stack([start, goal]), mode)
    assert ok.all()
    return PlanningProblem(robot, mode, AspectValidity(amap, aspect), np.r_[start, q[0]],
                           np.r_[goal, q[1]], **options)


def _draw(problem: PlanningProblem, count: int) -> np.ndarray:
    """(count, 2n) states from the problem's valid-state sampler, through OMPL's allocator."""
    sampler = problem.si.allocValidStateSampler()
    state = problem.si.allocState()
    rows = []
    for _ in range(count):
        assert sampler.sample(state)
        rows.append([state[i] for i in range(2 * problem.n)])
    problem.check_callbacks()
    return np.array(rows)


def _horns(amap, k: int = CRESCENT):
    """Two far apart poses of aspect k (its leftmost and rightmost among draws)."""
    region = aspect_region(amap, amap.aspects[k])
    X, _ = region.draw(np.random.default_rng(5), 4000)
    left, right = X[np.argmin(X[:, 0])], X[np.argmax(X[:, 0])]
    assert amap.locate(np.stack([left, right]))[:, k].all()
    return left, right


# ------------------------------------------------------------------------------ the sampler
@pytest.mark.parametrize("k", [CRESCENT, WINDING])
def test_sampled_states_are_valid_configurations_of_the_aspect(robot, amap, k):
    aspect = amap.aspects[k]
    left, right = _horns(amap, k)
    problem = _problem(amap, aspect, left, right)
    states = _draw(problem, 2000)
    X, q = states[:, :2], states[:, 2:]
    # in the aspect: its validity and the map's location agree
    assert AspectValidity(amap, aspect).valid(X).all()
    assert amap.locate(X)[:, k].all()
    # on the loop closure, in the chart's working mode and det sign
    scale = robot.length_scale**2
    assert np.abs(robot.constraint(X, q)).max() < RESIDUAL * scale
    _, B = robot.jacobians(X, q)
    assert np.all(np.sign(B) == np.asarray(aspect.working_mode))
    assert np.all(np.sign(robot.det_A(X, q)) == aspect.det_sign)
    # the joints are q_s(X) up to whole turns, and continuous over the aspect: nearby poses
    # get nearby joints (never a 2 pi jump between neighbours), as a motion would have them
    reference, _ = robot.inverse(X, aspect.working_mode)
    turns = (q - reference) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    gaps = np.linalg.norm(X[:, None] - X[None], axis=2) + np.eye(len(X)) * 1e9
    near = np.argmin(gaps, axis=1)
    close = gaps[np.arange(len(X)), near] < 0.1
    assert close.sum() > 100
    assert np.abs(q[close] - q[near[close]]).max() < 0.5
    # they continue the start's joints (its representative), within the space's bounds
    start_q, _ = robot.inverse(left[None], aspect.working_mode)
    by_start = np.linalg.norm(X - left, axis=1) < 0.5
    assert by_start.any()
    assert np.abs(q[by_start] - start_q).max() < 1.0
    bounds = problem.constrained.ambient.getBounds()
    for j in range(2):
        assert np.all(q[:, j] >= bounds.low[2 + j]) and np.all(q[:, j] <= bounds.high[2 + j])


def test_samples_cover_the_crescent_in_proportion_to_its_volume(amap):
    aspect = amap.aspects[CRESCENT]
    left, right = _horns(amap)
    X = _draw(_problem(amap, aspect, left, right), 20000)[:, :2]
    region = aspect_region(amap, aspect)
    inside = ~region.exact
    lower, upper = region.lower[inside], region.lower[inside] + region.width[inside]
    volume = np.prod(region.width[inside], axis=1)
    for cut in (3.0, 7.0, 11.0):  # both horns and both halves
        share = np.clip((cut - lower[:, 0]) / (upper[:, 0] - lower[:, 0]), 0, 1)
        expected = float((share * volume).sum() / volume.sum())
        # binomial standard deviation is at most 0.0035 for 20000 draws
        assert abs(np.mean(X[:, 0] < cut) - expected) < 0.02, cut
    assert np.mean(X[:, 0] < 3.0) > 0.05 and np.mean(X[:, 0] > 11.0) > 0.05


def test_corridor_draws_stay_in_the_corridor(amap):
    from moveplan.planning.route import aspect_corridor

    aspect = amap.aspects[CRESCENT]
    left, right = _horns(amap)
    route = aspect_corridor(amap, aspect, left, right)
    region = aspect_region(amap, aspect)
    corridor = region.corridor(route.leaves)
    X, leaf = region.draw(np.random.default_rng(0), 5000, corridor, share=1.0)
    assert set(leaf.tolist()) <= set(corridor.tolist())
    assert np.isin(amap.w_tree.locate(X), region.leaves[corridor]).all()
    # the route's own leaves are part of it
    assert set(route.leaves.tolist()) <= set(region.leaves[corridor].tolist())


def test_sampled_3rpr_poses_take_a_representative_within_the_problem_span():
    robot = load_robot("rpr3")
    amap = free_aspects(robot, depth=5, joint_space=False)
    aspect = next(a for a in amap.plain_aspects if a.det_sign > 0)
    goal = RPR3_GOAL + np.array([0, 0, 2 * np.pi])  # the turn the motion makes
    problem = _problem(amap, aspect, RPR3_START, goal)
    states = _draw(problem, 3000)
    X, q = states[:, :3], states[:, 3:]
    assert np.all(X[:, 2] >= RPR3_START[2] - np.pi) and np.all(X[:, 2] <= goal[2] + np.pi)
    assert X[:, 2].max() > np.pi  # some beyond the wrapped box, on the way to the goal
    assert AspectValidity(amap, aspect).valid(X).all()
    assert np.abs(robot.constraint(X, q)).max() < RESIDUAL * robot.length_scale**2


def test_sampler_choice_is_checked(amap):
    aspect = amap.aspects[CRESCENT]
    left, right = _horns(amap)
    with pytest.raises(PlanningError, match="unknown sampler"):
        _problem(amap, aspect, left, right, sampler="gaussian")
    robot = amap.robot
    mode = aspect.working_mode
    q, _ = robot.inverse(np.stack([left, right]), mode)
    exact = ExactValidity(robot, mode, aspect.det_sign)
    with pytest.raises(PlanningError, match="AspectValidity"):
        PlanningProblem(robot, mode, exact, np.r_[left, q[0]], np.r_[right, q[1]])
    # uniform: OMPL's own sampler, none of ours allocated
    problem = PlanningProblem(robot, mode, exact, np.r_[left, q[0]], np.r_[right, q[1]],
                              sampler="uniform")
    problem.si.allocValidStateSampler()
    assert problem.samplers == [] and problem.projection is None


def test_writer_refuses_wrong_states(robot):
    problem = ConstrainedProblem(robot, (1, 1))
    state = problem.space.allocState()
    for bad in ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0, float("nan")], [1.0] * 5):
        with pytest.raises(PlanningError, match="4 finite numbers"):
            problem.write(state, bad)
    problem.write(state, [1.0, 2.0, 3.0, 4.0])
    assert [state[i] for i in range(4)] == [1.0, 2.0, 3.0, 4.0]


# --------------------------------------------------------------------------- the projection
@pytest.mark.parametrize("space", ["projected", "atlas", "tangent"])
def test_pose_projection_is_the_space_default_after_setup(amap, space):
    aspect = amap.aspects[CRESCENT]
    left, right = _horns(amap)
    problem = _problem(amap, aspect, left, right, space=space, planner="KPIECE1")
    problem.setup.setup()
    projection = problem.constrained.space.getDefaultProjection()
    assert projection.getDimension() == 2
    region = aspect_region(amap, aspect)
    sizes = [projection.getCellSizes(i) for i in range(2)]
    np.testing.assert_allclose(sizes, region.cell_sizes)
    assert np.all(np.isfinite(sizes)) and min(sizes) > 0
    # a multiple of the side of a leaf of the tree: between its finest cell and its box
    tree = amap.w_tree
    side = tree.box[:, 1] - tree.box[:, 0]
    levels = np.log2(side / region.cell_sizes)
    np.testing.assert_allclose(levels, np.round(levels), atol=1e-12)
    assert np.all(levels >= 0) and np.all(levels <= tree.max_depth)
    state = problem.si.allocState()
    problem.constrained.write(state, [5.0, 8.0, 0.3, 1.4])
    out = np.zeros(2)
    projection.project(state, out)
    np.testing.assert_array_equal(out, [5.0, 8.0])


# ----------------------------------------------------------------------- the cell lookup
def _held_codes(cells, tree, X):
    """Independent: the code of each pose from every leaf whose closed box holds it (plain
    numpy comparisons with the leaf boxes, every leaf), EXACT where they disagree, REJECT in
    none."""
    boxes = tree.leaf_boxes()
    codes = np.where(cells.inside, ACCEPT, np.where(cells.undecided, EXACT, REJECT))
    out = np.empty(len(X), dtype=np.int64)
    for i, x in enumerate(X):
        held = np.all((boxes[:, :, 0] <= x) & (x <= boxes[:, :, 1]), axis=1)
        found = np.unique(codes[held])
        out[i] = REJECT if not found.size else found[0] if found.size == 1 else EXACT
    return out


@pytest.mark.parametrize("lattice, count", [pytest.param(True, 20000, marks=pytest.mark.slow),
                                            (False, 4000)])
def test_cell_codes_match_the_tree(amap, lattice, count):
    """Lattice or leaf lookup (without the lattice: the tree's locate), the codes agree with
    the leaves that hold each pose (``count`` random poses and every leaf's corners)."""
    aspect = amap.aspects[CRESCENT]
    cells = AspectCells(amap, aspect, lattice_cells=(1 << 24) if lattice else 0)
    assert cells.lattice == lattice
    tree = amap.w_tree
    rng = np.random.default_rng(3)
    boxes = tree.leaf_boxes()
    # random poses in and around the box, every leaf's corners (faces between leaves), and
    # poses one ulp either side of them
    corners = np.concatenate([boxes[:, :, 0], boxes[:, :, 1]])
    X = np.concatenate([rng.uniform(tree.box[:, 0] - 1, tree.box[:, 1] + 1, (count, 2)),
                        corners, np.nextafter(corners, np.inf), np.nextafter(corners, -np.inf),
                        [[np.nan, 0.0], [np.inf, 1.0]]])
    held = tree.holding(np.where(np.isfinite(X), X, 0.0))
    held[~np.isfinite(X).all(axis=1)] = -1
    leaf_codes = np.where(cells.inside, ACCEPT, np.where(cells.undecided, EXACT, REJECT))
    found = np.where(held >= 0, leaf_codes[np.maximum(held, 0)], -1)
    agree = np.all((found == found[:, :1]) | (held < 0), axis=1)
    expected = np.where(held[:, 0] < 0, REJECT, np.where(agree, found[:, 0], EXACT))
    np.testing.assert_array_equal(cells.codes(X), expected)
    picks = rng.choice(len(X) - 2, count // 7, replace=False)
    assert [cells.code(x) for x in X[picks].tolist()] == expected[picks].tolist()
    # the leaves that hold a pose, independently: every leaf box compared with it
    sample = rng.choice(len(X) - 2, count // 50, replace=False)
    np.testing.assert_array_equal(expected[sample], _held_codes(cells, tree, X[sample]))


def test_a_pose_just_below_a_face_is_not_judged_by_the_leaf_above(amap):
    # (4, -1e-16) lies in the leaf below y = 0 (an undecided leaf of aspect A2); its lattice
    # coordinate rounds to the face, and the leaf above (of another outer component of the
    # chart) used to reject it: OMPL then had no valid start
    aspect = next(a for a in amap.aspects if a.working_mode == (-1, 1) and a.det_sign == 1
                  and a.component == 0)
    cells = AspectCells(amap, aspect)
    X = np.array([[4.0, -1e-16], [4.0, -5e-17]])
    tree = amap.w_tree
    assert np.all(_held_codes(cells, tree, X) == EXACT)
    assert cells.codes(X).tolist() == [EXACT, EXACT]
    assert [cells.code(x) for x in X.tolist()] == [EXACT, EXACT]
    assert AspectValidity(amap, aspect).valid(X).all()
    assert cells.lattice and cells.code([1e6, 0.0]) == REJECT == cells.code([4.0, np.nan])


def test_cell_codes_wrap_periodic_coordinates():
    robot = load_robot("rpr3")
    amap = free_aspects(robot, depth=5, joint_space=False)
    aspect = amap.plain_aspects[0]
    cells = AspectCells(amap, aspect)
    rng = np.random.default_rng(4)
    X = rng.uniform(amap.w_tree.box[:, 0], amap.w_tree.box[:, 1], (5000, 3))
    turned = X + np.array([0.0, 0.0, 2 * np.pi]) * rng.integers(-3, 4, (5000, 1))
    np.testing.assert_array_equal(cells.codes(turned), cells.codes(X))
    assert [cells.code(x) for x in turned[:500].tolist()] == cells.codes(X[:500]).tolist()


def test_segments_are_checked_at_most_half_a_finest_cell_apart_per_axis(amap):
    validity = AspectValidity(amap, amap.aspects[CRESCENT])
    seen = []
    original = validity.valid
    validity.valid = lambda X: (seen.append(np.array(X)), original(X))[1]
    validity.segment(np.array([1.0, 5.0]), np.array([9.0, 9.5]))
    steps = np.abs(np.diff(seen[0], axis=0))
    tree = amap.w_tree
    half_cell = (tree.box[:, 1] - tree.box[:, 0]) / 2 ** (tree.max_depth + 1)
    assert np.all(steps <= half_cell * (1 + 1e-12))
    assert len(seen[0]) <= 8.0 / half_cell[0] + 2  # not stepped by the Euclidean length


# ------------------------------------------------------------------------- planning with it
def test_plan_with_the_sampler_solves_and_certifies_the_paper_queries(robot, amap):
    from benchmarks.planning import choose_queries

    queries, _ = choose_queries(robot, amap)
    for a, b, k in queries:
        result = plan(robot, a, b, aspect_map=amap, seed=1, time=2.0)
        assert result.status == "solved", (a, b, result.reason)
        assert result.sampler == "aspect" and result.planner == "PRM"
        assert result.aspect == amap.aspects[k].id
        cert = certify_path(robot, result.X, charts=[(result.working_mode, result.det_sign)])
        assert cert.feasible and cert.proof


@pytest.mark.slow
def test_plan_with_the_sampler_changes_the_3rpr_assembly_mode():
    robot = load_robot("rpr3")
    amap = free_aspects(robot, depth=6, joint_space=False)
    for seed in (1, 2):
        result = plan(robot, RPR3_START, RPR3_GOAL, aspect_map=amap, seed=seed, time=2.0,
                      collisions=False)
        assert result.status == "solved", result.reason
        assert result.route_waypoints == 0  # solved directly, not along route legs
        cert = certify_path(robot, result.X, charts=[(result.working_mode, result.det_sign)],
                            collisions=False)
        assert cert.feasible and cert.proof
        ends = result.X[[0, -1]] - np.stack([RPR3_START, RPR3_GOAL])
        ends[:, 2] = np.angle(np.exp(1j * ends[:, 2]))  # phi up to whole turns
        np.testing.assert_allclose(ends, 0, atol=1e-9)


def test_plan_with_uniform_sampling_still_works(robot, amap):
    result = plan(robot, (4, 6), (10, 4), aspect_map=amap, seed=1, sampler="uniform")
    assert result.status == "solved" and result.sampler == "uniform"
    with pytest.raises(PlanningError, match="unknown sampler"):
        plan(robot, (4, 6), (10, 4), aspect_map=amap, sampler="nope")


def test_a_sampler_that_cannot_be_built_fails_the_solve_not_the_process(amap, monkeypatch):
    import moveplan.planning.sampler as sampler_module

    def broken(*args, **kwargs):
        raise RuntimeError("no sampler today")

    monkeypatch.setattr(sampler_module, "aspect_sampler", broken)
    left, right = _horns(amap)
    problem = _problem(amap, amap.aspects[CRESCENT], left, right, planner="PRM")
    with pytest.raises(PlanningError, match="no sampler today"):
        problem.solve(0.2)
