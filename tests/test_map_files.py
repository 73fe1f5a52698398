"""Damaged aspect-map files (issue 12): every one is refused with a FileFormatError that names
the file and says what is wrong, on one line; the file is always closed; no damaged header makes
numpy allocate more than the file holds; metadata whose parts disagree is refused at load, not
by a later IndexError or AttributeError. The random version of this lives in tests/test_fuzz.py;
these are the deterministic cases."""

from __future__ import annotations

import gc
import io
import json
import warnings
import zipfile

import numpy as np
import pytest

from moveplan.aspects import AspectMap, free_aspects
from moveplan.errors import FileFormatError
from moveplan.robots import load_robot


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A coarse five-bar map with a joint-space tree, its file, arrays and metadata."""
    amap = free_aspects(load_robot("fivebar"), depth=4, q_depth=4)
    path = tmp_path_factory.mktemp("maps") / "map.npz"
    amap.save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    return amap, path, arrays, json.loads(str(arrays["metadata"]))


class _NoOpenFiles:
    """Fails when a file opened inside the block is left for the collector to close."""

    def __enter__(self):
        self._catcher = warnings.catch_warnings(record=True)
        self._caught = self._catcher.__enter__()
        warnings.simplefilter("always")
        return self

    def __exit__(self, *exc_info):
        gc.collect()  # an unclosed file is reported when it is collected
        self._catcher.__exit__(*exc_info)
        leaks = [str(w.message) for w in self._caught
                 if issubclass(w.category, ResourceWarning)]
        assert leaks == [], leaks


def _refusal(path) -> str | None:
    """Load ``path``: None when it loads, the text of its FileFormatError otherwise (checked to
    be one line naming the file). Any other exception fails the test. (The text, not the
    error: the error's context would keep the frames that hold an unclosed file alive.)"""
    try:
        AspectMap.load(path)
    except FileFormatError as error:
        text = str(error)
        assert "\n" not in text and path.name in text, text
        return text
    return None


def _load_refused(path) -> str | None:
    """:func:`_refusal`, and the file is closed."""
    with _NoOpenFiles():
        return _refusal(path)


def _npz(arrays: dict, compressed: bool = True) -> bytes:
    buffer = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buffer, **arrays)
    return buffer.getvalue()


@pytest.mark.slow
@pytest.mark.parametrize("compressed", [True, False])
def test_every_truncation_and_byte_flip_is_a_file_format_error(tmp_path, saved, compressed):
    _, _, arrays, _ = saved
    original = _npz(arrays, compressed)
    path = tmp_path / "damaged.npz"
    positions = np.unique(np.linspace(0, len(original) - 1, 48).astype(int))
    loaded = 0
    with _NoOpenFiles():
        for at in positions:
            path.write_bytes(original[:at])
            assert _refusal(path) is not None, at  # a truncated file never loads
            for flip in (0x01, 0xFF):
                data = bytearray(original)
                data[at] ^= flip
                path.write_bytes(bytes(data))
                loaded += _refusal(path) is None
    # flips in padding or in unused zip fields may leave a loadable map; most do not
    assert loaded < len(positions)


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04", b"PK\x05\x06" + bytes(18),
                                     b"\x93NUMPY\x01\x00", b"not a map\n"])
def test_short_and_foreign_files_are_refused_and_closed(tmp_path, content):
    path = tmp_path / "short.npz"
    path.write_bytes(content)
    assert _load_refused(path) is not None


@pytest.mark.parametrize("extra", ["notes.txt", "w_level.npy"])
def test_a_member_that_is_not_one_array_of_the_map_is_refused(tmp_path, saved, extra):
    """Another file in the zip, or an array stored twice, is not a map this code wrote."""
    _, path, _, _ = saved
    damaged = tmp_path / "extra.npz"
    damaged.write_bytes(path.read_bytes())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (zipfile: "Duplicate name")
        with zipfile.ZipFile(damaged, "a") as archive:
            archive.writestr(extra, b"\x93NUMPY")
    text = _load_refused(damaged)
    assert text is not None and f"holds an unexpected member '{extra}'" in text


def test_a_header_claiming_more_than_the_file_holds_is_refused_before_allocating(tmp_path,
                                                                                   saved):
    _, path, _, _ = saved
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    level = members["w_level.npy"]
    end = level.index(b"\n")
    head = level[:end]
    start = head.index(b"'shape': (")
    stop = head.index(b")", start) + 1
    claim = b"'shape': (1000000000000000,)"  # a petabyte of int8
    body = (head[:start] + claim + head[stop:]).rstrip(b" ")
    assert len(body) < len(head)  # (the header is padded with spaces before its newline)
    patched = body.ljust(len(head)) + level[end:]
    assert len(patched) == len(level)
    target = tmp_path / "huge.npz"
    with zipfile.ZipFile(target, "w") as archive:  # with the CRC of the patched member
        for name, content in members.items():
            archive.writestr(name, patched if name == "w_level.npy" else content)
    error = _load_refused(target)
    assert error is not None and "w_level.npy" in error and "shape" in error, error


def _edited(meta: dict, edit: str) -> dict:
    meta = json.loads(json.dumps(meta))
    if edit == "settings":
        meta["settings"] = 1.5
    elif edit == "min_cells":
        meta["settings"]["min_cells"] = "many"
    elif edit == "links":
        meta["links"] = {"0": [[10**9, 0]]}
    elif edit == "links_type":
        meta["links"] = [1, 2]
    elif edit == "chart":
        meta["aspects"][0]["chart"] = 99
    elif edit == "component":
        meta["aspects"][0]["component"] = 50
    elif edit == "free":
        meta["aspects"][0]["free"] = False
    elif edit == "mode":
        meta["aspects"][0]["working_mode"] = [1, 1, 1]
    elif edit == "charts":
        meta["charts"] = meta["charts"][:-1]
    elif edit == "sign":
        meta["charts"][0][1] = 0
    elif edit == "q_channels":
        meta["q_channels"] = [[0, 1, 99]]
    elif edit == "robot":  # another robot type, with the digest removed
        meta["robot"] = {"type": "rpr3"}
        meta.pop("robot_sha256")
    return meta


@pytest.mark.parametrize("edit", ["settings", "min_cells", "links", "links_type", "chart",
                                  "component", "free", "mode", "charts", "sign", "q_channels",
                                  "robot"])
def test_metadata_whose_parts_disagree_is_refused_at_load(tmp_path, saved, edit):
    _, _, arrays, meta = saved
    path = tmp_path / f"{edit}.npz"
    path.write_bytes(_npz({**arrays, "metadata": np.array(json.dumps(_edited(meta, edit)))}))
    assert _load_refused(path) is not None


def test_an_undamaged_file_still_loads(tmp_path, saved):
    amap, path, arrays, _ = saved
    assert _load_refused(path) is None
    again = tmp_path / "again.npz"
    again.write_bytes(_npz(arrays, compressed=False))
    loaded = AspectMap.load(again)
    assert loaded.to_json() == amap.to_json()
