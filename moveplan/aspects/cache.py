"""Aspect maps kept on disk between runs: ``moveplan plan`` without ``--aspects`` would rebuild
the robot's map on every call (what that costs for the Delta, first call and next: the
README's commands table, ``python -m benchmarks --commands-only``), so it keeps it in a cache
directory.

An entry is one :meth:`AspectMap.save` file, named by a key over everything the map depends on:
the robot's fingerprint (:func:`moveplan.robots.fingerprint`: its type and every parameter,
obstacles included), the map settings (method, depths, joint space) and a digest of moveplan's
own source (a map built by other code is never reused). Entries are written atomically; an
entry that cannot be read, or that holds another robot or other settings, is recomputed and
replaced; entries of older code for the same robot and settings are removed when a new one is
written. The cache lives in ``$MOVEPLAN_CACHE_DIR``, else ``$XDG_CACHE_HOME/moveplan``, else
``~/.cache/moveplan``; delete it at any time.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from moveplan.errors import MoveplanError
from moveplan.robots.base import ParallelManipulator

__all__ = ["CachedMap", "cache_dir", "cached_aspect_map", "map_settings"]


def cache_dir() -> Path:
    """Where cached maps live: ``$MOVEPLAN_CACHE_DIR``, else ``$XDG_CACHE_HOME/moveplan``, else
    ``~/.cache/moveplan``."""
    explicit = os.environ.get("MOVEPLAN_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "moveplan"


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """SHA-256 over moveplan's Python sources (names and contents): a map is only as good as
    the code that built it."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def map_settings(robot: ParallelManipulator, joint_space: bool = False) -> dict:
    """The settings of the map :func:`moveplan.planning.plan` builds for ``robot`` when given
    none: certified, the robot's default depths, no joint space."""
    from moveplan.aspects.compute import _check_depths

    depth, min_depth, q_depth = _check_depths(robot, None, None, None)
    return {"method": "certified", "depth": int(depth), "min_depth": int(min_depth),
            "q_depth": int(q_depth), "joint_space": bool(joint_space)}


@dataclass(frozen=True)
class CachedMap:
    """A map and where it came from: ``source`` is ``"cache"`` (read from ``path``),
    ``"computed"`` (built and written to ``path``) or ``"computed, not cached"`` (built; the
    cache could not be written: ``note`` says why)."""

    amap: object
    source: str
    path: Path
    note: str = ""

    def to_json(self) -> dict:
        return {"source": self.source, "path": str(self.path), "note": self.note or None}


def _entry(robot: ParallelManipulator, settings: dict) -> tuple[str, str]:
    """(the prefix every entry of this robot and these settings shares, the file name)."""
    from moveplan.robots import fingerprint

    text = json.dumps({"robot": fingerprint(robot), "settings": settings}, sort_keys=True)
    key = hashlib.sha256(text.encode()).hexdigest()[:24]
    prefix = f"{robot.to_json().get('type', 'robot')}-{key}-"
    return prefix, f"{prefix}{_code_digest()[:16]}.npz"


def _readable(path: Path, robot, settings: dict):
    """The map stored at ``path`` when it is whole and made for this robot and these
    settings, else None (a damaged or foreign entry is recomputed)."""
    from moveplan.aspects.map import AspectMap

    try:
        amap = AspectMap.load(path)
        amap.check_robot(robot)
    except (MoveplanError, OSError):
        return None
    stored = amap.settings
    wanted = {k: v for k, v in settings.items() if k != "joint_space"}
    if any(stored.get(k) != v for k, v in wanted.items()) or \
            bool(amap.q_trees) != settings["joint_space"]:
        return None
    return amap


def cached_aspect_map(robot: ParallelManipulator, *, joint_space: bool = False,
                      progress: bool = False, directory=None) -> CachedMap:
    """The robot's default map (:func:`map_settings`), from the cache when it holds it, else
    computed and written there.

    Parameters
    ----------
    directory:
        The cache directory (default :func:`cache_dir`).

    Returns
    -------
    CachedMap
        The map, its source and the entry's path.
    """
    from moveplan.aspects.compute import free_aspects

    settings = map_settings(robot, joint_space)
    folder = Path(directory) if directory is not None else cache_dir()
    prefix, name = _entry(robot, settings)
    path = folder / name
    if path.is_file():
        amap = _readable(path, robot, settings)
        if amap is not None:
            return CachedMap(amap, "cache", path)
    amap = free_aspects(robot, depth=settings["depth"], min_depth=settings["min_depth"],
                        q_depth=settings["q_depth"], joint_space=joint_space, progress=progress)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        amap.save(path)  # atomic: a failure leaves no partial entry
    except (OSError, MoveplanError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        return CachedMap(amap, "computed, not cached", path,
                         f"cannot write the cache {str(folder)!r}: {reason}")
    for stale in folder.glob(f"{prefix}*.npz"):  # the same robot and settings, older code
        if stale.name != name:
            stale.unlink(missing_ok=True)
    return CachedMap(amap, "computed", path)
