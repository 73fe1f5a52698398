"""The ``Examples`` sections of the public entry points, run as doctests.

Each entry point must carry examples (a docstring without any fails), and every example must
give the output written under it.
"""

from __future__ import annotations

import doctest

import pytest

from moveplan.aspects import free_aspects
from moveplan.certify import certify_path
from moveplan.planning import plan
from moveplan.regions import RegionTree
from moveplan.robots import fingerprint, load_robot
from moveplan.verification import verify

ENTRY_POINTS = {
    "moveplan.robots.load_robot": load_robot,
    "moveplan.robots.fingerprint": fingerprint,
    "moveplan.regions.RegionTree.build": RegionTree.build,
    "moveplan.aspects.free_aspects": free_aspects,
    "moveplan.certify.certify_path": certify_path,
    "moveplan.planning.plan": plan,
    "moveplan.verification.verify": verify,
}


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_docstring_examples(name, capsys):
    tests = doctest.DocTestFinder(recurse=False).find(ENTRY_POINTS[name], name, globs={})
    examples = sum(len(test.examples) for test in tests)
    assert examples >= 2, f"{name} has no Examples section"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in tests:
        runner.run(test)
    failed, _ = runner.summarize(verbose=False)
    assert failed == 0, capsys.readouterr().out
