"""Number arguments of free_aspects and of AspectMap's chart queries (issue 12): a value of the
wrong type or out of range is an InputError saying what is allowed, never a TypeError,
ValueError or OverflowError from a conversion, and it is refused before any tree is built."""

from __future__ import annotations

import math

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.errors import InputError

JUNK = [math.nan, math.inf, -1, 1.5, True, None, "3", [1], 1 + 0j, 10**400]


# `robot` is the session's five-bar (conftest.py); the map here is a coarse one of its own
@pytest.fixture(scope="module")
def amap(robot):
    return free_aspects(robot, depth=4, joint_space=False)


@pytest.mark.parametrize("min_cells", JUNK)
def test_min_cells_of_the_wrong_type_or_range_is_an_input_error(robot, min_cells):
    with pytest.raises(InputError, match=r"min_cells must be a whole number in \[0, 2\*\*62\]"):
        free_aspects(robot, depth=4, method="sampled", joint_space=False, min_cells=min_cells)


@pytest.mark.parametrize("min_cells", [0, np.int64(4), 2**62])
def test_whole_min_cells_are_accepted(robot, min_cells):
    amap = free_aspects(robot, depth=4, method="sampled", joint_space=False,
                        min_cells=min_cells)
    assert amap.settings["min_cells"] == int(min_cells)


@pytest.mark.parametrize("chart", [*JUNK, 8, -9])
def test_chart_queries_take_a_chart_index_only(amap, chart):
    assert len(amap.charts) == 8
    with pytest.raises(InputError, match=r"chart must be a whole number in \[0, 8\)"):
        amap.chart_count(chart)
    with pytest.raises(InputError, match=r"chart must be a whole number in \[0, 8\)"):
        amap.outer_component([[4.0, 6.0]], chart)


def test_chart_queries_take_numpy_integers(amap):
    numpy_count, count = amap.chart_count(np.int64(0)), amap.chart_count(0)
    assert (numpy_count.count, numpy_count.count_range) == (count.count, count.count_range)
    assert np.array_equal(amap.outer_component([[4.0, 6.0]], np.int32(7)),
                          amap.outer_component([[4.0, 6.0]], 7))


@pytest.mark.parametrize("collisions", [1, 0, "no", None, [True]])
def test_the_collision_switch_takes_true_or_false_only(amap, collisions):
    """``collisions=`` is the one name of the switch (issue 25.3); a number or a text for it is
    a mistake (0 for "plain" would read as the opposite of the plain= it replaced)."""
    calls = [lambda: amap.locate([[4.0, 6.0]], collisions=collisions),
             lambda: amap.chart_status([[4.0, 6.0]], collisions=collisions),
             lambda: amap.chart_count(0, collisions=collisions),
             lambda: amap.total_count(collisions=collisions),
             lambda: amap.counts(collisions=collisions),
             lambda: amap.outer_component([[4.0, 6.0]], 0, collisions=collisions)]
    for call in calls:
        with pytest.raises(InputError, match="collisions must be True or False"):
            call()


def test_collisions_false_is_the_plain_aspects():
    """collisions=False answers over the plain aspects (collisions ignored), the default over
    the free ones: a pose inside an obstacle is in no free aspect and in a plain one, and the
    columns of locate and the counts per chart follow the two lists."""
    from moveplan.robots import load_robot

    data = load_robot("fivebar").to_json()
    data["obstacles"] = [{"type": "circle", "center": [4.5, -3.0], "radius": 1.0}]
    amap = free_aspects(load_robot(data), depth=6, joint_space=False)
    X = np.array([[4.5, -3.0], [4.0, 6.0]])  # the obstacle's centre; a free pose
    free, plain = amap.locate(X), amap.locate(X, collisions=False)
    assert free.shape[1] == len(amap.aspects) and plain.shape[1] == len(amap.plain_aspects)
    assert not free[0].any() and plain[0].any() and free[1].any() and plain[1].any()
    for pool, collisions in ((amap.aspects, True), (amap.plain_aspects, False)):
        per_chart = amap.counts(collisions=collisions)
        for c, chart in enumerate(amap.charts):
            listed = sum(a.chart == c for a in pool)
            assert per_chart[(chart.working_mode, chart.det_sign)] == listed
            assert amap.chart_count(c, collisions=collisions).count == listed


def test_aspects_out_of_a_three_dof_robot_says_why_it_writes_no_geojson(monkeypatch, tmp_path,
                                                                        capsys):
    """(Its figures are drawn in tests/test_plot.py: here that step draws none.)"""
    from moveplan import plot
    from moveplan.cli import main

    monkeypatch.setattr(plot, "aspect_figures", lambda amap, folder: [])
    out = tmp_path / "out"
    assert main(["aspects", "rpr3", "--depth", "3", "--min-depth", "2", "--q-depth", "3",
                 "--quiet", "--out", str(out)]) == 0
    assert "(no GeoJSON: its polygons are for 2-D workspaces, this robot has 3 DOF)" in \
        capsys.readouterr().out
    assert {p.name for p in out.iterdir()} == {"aspects.npz", "manifest.json"}
