"""Per-map caches for planning: what is built once per aspect map and reused by every plan.

An :class:`~moveplan.aspects.AspectMap` is a mutable dataclass (not hashable), so the caches are
keyed by its id and dropped when the map is garbage-collected.
"""

from __future__ import annotations

import weakref

_CACHES: dict[int, dict] = {}


def map_cache(aspect_map) -> dict:
    """A dict that lives as long as ``aspect_map`` (empty on first use)."""
    key = id(aspect_map)
    cache = _CACHES.get(key)
    if cache is None:
        cache = _CACHES[key] = {}
        weakref.finalize(aspect_map, _CACHES.pop, key, None)
    return cache


def cached(aspect_map, key, build):
    """``build()`` once per map and ``key``; later calls return the same object."""
    cache = map_cache(aspect_map)
    if key not in cache:
        cache[key] = build()
    return cache[key]
