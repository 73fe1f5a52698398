"""An aspect map is built whole and does not change; what is derived from it lives in its
``data`` (issue 25, item 5): one per map, filled on first use, gone with the map."""

from __future__ import annotations

import dataclasses
import gc
import json
import pickle
import weakref

import numpy as np
import pytest

from moveplan.aspects import free_aspects
from moveplan.aspects.data import MapData
from moveplan.errors import InputError
from moveplan.planning.cells import aspect_cells
from moveplan.planning.sampler import aspect_region
from moveplan.planning.validity import AspectValidity
from moveplan.robots import load_robot

POSES = np.array([[4.0, 6.0], [10.0, 4.0], [4.0, -6.0], [0.0, 0.0]])


@pytest.fixture(scope="module")
def amap():
    return free_aspects(load_robot("fivebar"), depth=6, joint_space=False)


def test_a_map_is_frozen_and_its_data_is_its_own(amap):
    with pytest.raises(dataclasses.FrozenInstanceError):
        amap.links = {}
    assert isinstance(amap.data, MapData)
    channel = amap.chart_channel(amap.aspects[0])
    assert amap.components(channel) is amap.components(channel)
    assert amap.components(np.int64(channel)) is amap.components(channel)
    for bad in (True, 1.5, -1, 63):  # refused by the tree, as before; nothing kept
        with pytest.raises(InputError, match="channel must be an integer"):
            amap.components(bad)
    assert amap.data.chart_functions() is amap.data.chart_functions(collisions=True)
    assert amap.data.chart_functions(False) is not amap.data.chart_functions(True)
    # the planning lookups are kept per map, and shared by the plans on one map
    aspect = amap.aspects[0]
    assert aspect_cells(amap, aspect) is aspect_cells(amap, aspect)
    assert AspectValidity(amap, aspect).functions is amap.data.chart_functions(aspect.free)
    # a copy is another map: its data starts empty, and answers as the original's
    copy = dataclasses.replace(amap)
    assert copy.data is not amap.data
    assert aspect_cells(copy, aspect) is not aspect_cells(amap, aspect)
    np.testing.assert_array_equal(copy.locate(POSES), amap.locate(POSES))


def test_the_data_goes_with_its_map():
    amap = free_aspects(load_robot("fivebar"), depth=5, joint_space=False)
    aspect = amap.aspects[0]
    aspect_cells(amap, aspect)
    aspect_region(amap, aspect)
    amap.locate(POSES)  # (chart functions, components)
    gone = weakref.ref(amap)
    data = weakref.ref(amap.data)
    del amap, aspect
    gc.collect()
    assert gone() is None and data() is None  # no process-wide cache holds either


def test_a_pickled_map_carries_no_derived_data(amap):
    amap.locate(POSES)
    aspect_cells(amap, amap.aspects[0])
    again = pickle.loads(pickle.dumps(amap))
    assert repr(again.data) == "MapData(chart functions: 0, components: 0, derived: 0)"
    np.testing.assert_array_equal(again.locate(POSES), amap.locate(POSES))
    np.testing.assert_array_equal(again.chart_status(POSES), amap.chart_status(POSES))


def test_a_map_with_the_joint_space_is_built_whole():
    amap = free_aspects(load_robot("fivebar"), depth=5, q_depth=5)
    workspace_only = free_aspects(load_robot("fivebar"), depth=5, joint_space=False)
    # the same aspects, now with their Q measures; the trees and links are the same
    assert len(amap.aspects) == len(workspace_only.aspects) and amap.q_trees
    for with_q, without in zip(amap.aspects + amap.plain_aspects,
                               workspace_only.aspects + workspace_only.plain_aspects):
        same = dataclasses.replace(with_q, q_measure=without.q_measure,
                                   q_measure_bounds=without.q_measure_bounds)
        assert json.dumps(same.to_json()) == json.dumps(without.to_json())  # (NaN as NaN)
        assert np.isfinite(with_q.q_measure) and not np.isfinite(without.q_measure)
    assert amap.links == workspace_only.links
