"""Counts say what is proven (issue 27, items 2, 3 and 11): a count range is printed as a range
with its estimate, never as its top; "certified" states the assumption it rests on; free and
plain aspects are named as what they are (collisions counted, collisions ignored)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from moveplan.aspects import MIN_CELLS, AspectMap, free_aspects
from moveplan.robots import load_robot

# the five-bar with L3 = 3: its (-,+) det+ and (+,-) det- charts hold single-cell slivers
SHORT_L3 = {"type": "fivebar", "L0": 8, "L1": 7, "L2": 7, "L3": 3, "L4": 5}


@pytest.fixture(scope="module")
def short_l3():
    return free_aspects(load_robot(SHORT_L3), depth=9, joint_space=False)


@pytest.fixture(scope="module")
def paper():
    return free_aspects(load_robot("fivebar"), depth=7, joint_space=False)


def _headline(amap) -> list[str]:
    lines = amap.summary().splitlines()
    start = next(i for i, line in enumerate(lines) if "working mode" in line)
    return lines[start:start + 2]


def _estimate_by_hand(amap, plain: bool = False) -> int:
    """Per chart: the aspects whose proven-inside part holds MIN_CELLS finest cells or more,
    clipped to the chart's proven range; summed."""
    tree = amap.w_tree
    cell = float(np.prod(tree.box[:, 1] - tree.box[:, 0])) / 2.0 ** (tree.n * tree.max_depth)
    pool = amap.plain_aspects if plain else amap.aspects
    total = 0
    for c in range(len(amap.charts)):
        lo, hi = amap.chart_count(c, collisions=not plain).count_range
        large = sum(1 for a in pool if a.chart == c and a.w_measure_bounds[0] >= MIN_CELLS * cell
                    * (1 - 1e-9))
        total += min(max(large, lo), hi)
    return total


def test_a_count_range_is_printed_as_a_range_with_its_estimate(short_l3):
    free = short_l3.total_count()
    lo, hi = free.count_range
    assert lo < hi == len(short_l3.aspects)  # the range's top is what the map lists
    assert free.estimate == _estimate_by_hand(short_l3)
    assert lo <= free.estimate < hi  # the slivers are not counted as aspects
    counts, basis = _headline(short_l3)
    assert f"{lo} to {hi} free aspects (collisions counted): not certified, estimate " \
           f"{free.estimate}" in counts
    assert f"; {hi} free aspect" not in counts and "free aspect(s)" not in counts
    assert basis.startswith("not certified: each count is a proven range, its upper end "
                            "assuming that every aspect holds a cell proven inside")


def test_the_json_adds_the_totals_and_keeps_its_keys(short_l3):
    document = short_l3.to_json()
    free = document["free_aspect_count"]
    assert free == {"count_range": list(short_l3.total_count().count_range),
                    "estimate": _estimate_by_hand(short_l3), "exact": False, "proven": True,
                    "resolved": False}
    assert document["plain_aspect_count"]["estimate"] == _estimate_by_hand(short_l3, True)
    for entry in document["aspect_counts"]:  # the keys of before, and the estimates beside
        assert {"free_aspects", "count_range", "exact", "resolved", "plain_aspects",
                "plain_count_range", "plain_exact"} <= set(entry)
        assert entry["count_range"][0] <= entry["count_estimate"] <= entry["count_range"][1]
    assert sum(e["count_estimate"] for e in document["aspect_counts"]) == free["estimate"]


def test_certified_says_what_it_assumes(paper):
    assert paper.certified
    counts, basis = _headline(paper)
    assert counts == ("4 working modes; 10 free aspects (collisions counted); 10 plain aspects "
                      "(collisions ignored)")
    assert basis == ("certified: every count proven exact, assuming that every aspect holds a "
                     "cell proven inside (an aspect thinner than a finest cell everywhere is "
                     "not sought)")


def test_a_resolved_map_needs_no_assumption(paper, monkeypatch):
    original = AspectMap.chart_count

    def resolved(self, chart, collisions=True):
        return replace(original(self, chart, collisions), resolved=True)

    monkeypatch.setattr(AspectMap, "chart_count", resolved)
    _, basis = _headline(paper)
    assert basis.startswith("certified: every count proven exact, with no assumption")
    assert paper.to_json()["free_aspect_count"]["resolved"] is True


def test_free_and_plain_counts_do_not_read_as_a_part_of_each_other():
    data = load_robot("fivebar").to_json()
    data["obstacles"] = [{"type": "circle", "center": [4.5, -3.0], "radius": 1.0}]
    amap = free_aspects(load_robot(data), depth=8, joint_space=False)
    counts, _ = _headline(amap)
    assert "without collisions" not in counts
    assert "free aspects (collisions counted)" in counts
    assert counts.endswith(f"; {len(amap.plain_aspects)} plain aspects (collisions ignored)")


def test_a_corner_sampled_map_calls_its_counts_estimates():
    amap = free_aspects(load_robot("fivebar"), depth=7, joint_space=False, method="sampled")
    counts, basis = _headline(amap)
    assert "10 free aspects (collisions counted, estimated)" in counts
    assert basis.startswith("corner-sampled (fast mode): nothing proven")
    assert amap.to_json()["free_aspect_count"]["proven"] is False
