"""Adaptive 2^n-trees over a box: proven (or corner-sampled) labels, measures, components.

This layer knows no robot: a tree is built from a classifier of cells
(:class:`~moveplan.regions.tree.BoxClassifier`) or of points, and answers measures, point
location, adjacency and connected components with what they prove
(:mod:`moveplan.regions.components`).
"""

from moveplan.regions.components import Components
from moveplan.regions.labels import BOUNDARY, INSIDE, OUTSIDE, UNDECIDED, direction_vectors
from moveplan.regions.tree import BoxClassifier, Estimate, RegionTree

__all__ = ["BOUNDARY", "INSIDE", "OUTSIDE", "UNDECIDED", "BoxClassifier", "Components",
           "Estimate", "RegionTree", "direction_vectors"]
