"""Sweep tables, summaries and atlases never present the top of a count range as a count
(issue 27, item 2): ``free_aspects`` is the proven count or the estimate, the range sits in
``free_aspects_lo`` / ``_hi``, and uncertified designs are marked."""

from __future__ import annotations

import pytest

pytest.importorskip("pyarrow")

from moveplan.sweep import atlas, sweep
from moveplan.sweep.run import count_text


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """Four designs at depth 9; L1 = 7, L3 = 3 is not certified (its slivers leave ranges)."""
    return sweep("fivebar", ["L1=6.5:7:2", "L3=3:5:2"], out_dir=tmp_path_factory.mktemp("mix"),
                 depth=9, joint_space=False)


def _rows(result):
    return {(r["L1"], r["L3"]): r for r in result.table.to_pylist()}


@pytest.mark.slow
def test_the_main_column_is_the_estimate_not_the_range_top(mixed):
    rows = _rows(mixed)
    short = rows[(7.0, 3.0)]
    assert short["certified"] is False
    assert short["free_aspects_lo"] < short["free_aspects"] < short["free_aspects_hi"]
    assert short["plain_aspects_lo"] <= short["plain_aspects"] < short["plain_aspects_hi"]
    for row in rows.values():
        if row["certified"]:
            assert row["free_aspects"] == row["free_aspects_lo"] == row["free_aspects_hi"]
            assert row["plain_aspects"] == row["plain_aspects_lo"] == row["plain_aspects_hi"]


def test_the_summary_prints_ranges_as_ranges(mixed):
    short = _rows(mixed)[(7.0, 3.0)]
    assert count_text(short) == (f"{short['free_aspects_lo']} to {short['free_aspects_hi']} "
                                 f"free aspects: not certified, estimate "
                                 f"{short['free_aspects']}")
    assert count_text(mixed.preset) == f"{mixed.preset['free_aspects']} free aspects"
    text = mixed.summary()
    rows = mixed.table.to_pylist()
    exact = sum(1 for r in rows if r["free_aspects_lo"] == r["free_aspects_hi"])
    certified = sum(1 for r in rows if r["certified"])
    assert f"count proven exact in {exact} of 4 valid designs (maps certified, plain counts " \
           f"too: {certified})" in text
    assert "free_aspects_lo to free_aspects_hi" in text


def test_the_atlas_hatches_uncertified_designs(mixed):
    figure = atlas._heat_maps(mixed, "L1", "L3")
    count = figure.axes[0]
    hatched = [c for c in count.collections if c.get_hatch() == atlas._HATCH]
    ranges = sum(1 for r in mixed.table.to_pylist()
                 if r["free_aspects_lo"] != r["free_aspects_hi"])
    assert len(hatched) == 1 and len(hatched[0].get_paths()) == ranges >= 1
    assert "hatched: a range, its estimate shown" in count.get_title()
    labels = [t.get_text() for t in count.get_legend().get_texts()]
    assert atlas._UNCERTIFIED in labels
    for other in figure.axes[1:]:  # only the count panel: the measures are estimates anyway
        assert not [c for c in other.collections if c.get_hatch() == atlas._HATCH]


@pytest.mark.slow  # (its every line is also run by the fast tests)
def test_a_certified_sweep_draws_no_hatching(tmp_path):
    result = sweep("fivebar", ["L1=6:8:2", "L3=3:5:2"], out_dir=tmp_path, depth=7,
                   joint_space=False)
    assert all(r["certified"] for r in result.table.to_pylist())
    figure = atlas._heat_maps(result, "L1", "L3")
    assert not [c for c in figure.axes[0].collections if c.get_hatch() == atlas._HATCH]
    assert figure.axes[0].get_title() == "free aspects"
