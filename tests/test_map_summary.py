"""AspectMap.summary() on degenerate maps (issue 12): a W, Q or joint box without measure, empty
charts and maps without a joint-space tree print a table that says so; no ZeroDivisionError,
and no 'nan' or 'inf' left unexplained."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.regions import RegionTree
from moveplan.robots import load_robot

UNEXPLAINED = re.compile(r"\b(nan|inf)\b", re.IGNORECASE)


def _check(text: str) -> None:
    assert isinstance(text, str) and text
    assert not UNEXPLAINED.search(text), text


def test_a_joint_box_without_measure(monkeypatch):
    # joint ranges 1e-300 rad wide made the joint box's area underflow to 0 (they are refused
    # now, robots.params.MIN_LIMIT_WIDTH); the summary must still print a box without measure
    from moveplan.aspects import AspectMap

    amap = free_aspects(load_robot("fivebar"), depth=3, q_depth=3)
    monkeypatch.setattr(AspectMap, "joint_box_measure", property(lambda self: 0.0))
    assert amap.joint_box_measure == 0.0
    text = amap.summary()
    _check(text)
    assert "the joint box has no measure" in text


def test_a_map_without_joint_space_tree_prints_no_nan():
    amap = free_aspects(load_robot("fivebar"), depth=4, joint_space=False)
    text = str(amap)
    _check(text)
    assert "Q not computed" in text
    assert len(amap.aspects) == 8  # every aspect row is printed, with "-" for its Q measure
    assert len(re.findall(r"^\s.*A\d+ .*-$", text, re.MULTILINE)) == len(amap.aspects)


@pytest.mark.parametrize("joint_space", [True, False])
def test_a_map_with_empty_charts_and_no_workspace_measure(joint_space):
    amap = free_aspects(load_robot("fivebar"), depth=4, q_depth=4, joint_space=joint_space)

    def nothing(X):
        return np.zeros(len(X), dtype=np.int64)

    def empty_tree(tree):
        return RegionTree.build(tree.box, nothing, min_depth=2, max_depth=3,
                                periodic=tree.periodic)

    empty = replace(amap, w_tree=empty_tree(amap.w_tree), aspects=[], plain_aspects=[],
                    links={}, q_trees=[empty_tree(t) for t in amap.q_trees[:1]],
                    q_channels=[[]] if joint_space else [])
    assert empty.workspace_measure[0] == 0.0
    text = empty.summary()
    _check(text)
    assert "(W has no measure)" in text
    assert ("(Q has no measure)" in text) == joint_space
    assert text.count("   -") == len(empty.charts)  # every chart listed, without aspects
