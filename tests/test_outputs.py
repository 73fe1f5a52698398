"""Outputs (moveplan.core.files and the CLI's output checks): regular files are replaced atomically
and durably, links are followed and kept, special files are written through, and every output
path of every command is checked before any work starts.

Nothing here writes to a device node other than ``/dev/full`` (which any writer may try) or
through ``/dev/stdout``: the old behaviour replaced such paths with regular files, which as
root would destroy them, so the tests that must fail without the fix use FIFOs and links in a
temporary directory.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from moveplan.cli import main
from moveplan.core import files
from moveplan.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
POSE = ["pose", "fivebar", "--X", "4,6"]


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("moveplan: error: "), captured.err
    return lines[0]


# ------------------------------------------------------------------ links and special files
def test_json_through_a_symlink_replaces_the_target_and_keeps_the_link(tmp_path):
    target = tmp_path / "answers" / "pose.json"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "latest.json"
    link.symlink_to(target)
    assert main([*POSE, "--json", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text())["command"] == "pose"
    assert sorted(p.name for p in target.parent.iterdir()) == ["pose.json"]  # no temporary


def test_a_dangling_symlink_gets_its_target_created(tmp_path):
    link = tmp_path / "latest.json"
    link.symlink_to(tmp_path / "made.json")
    files.write_json(link, {"a": 1})
    assert link.is_symlink() and json.loads((tmp_path / "made.json").read_text()) == {"a": 1}


def fifo_with_reader(path: Path):
    """A FIFO at ``path`` and a thread reading it whole: (join, what it received)."""
    os.mkfifo(path)
    received = []
    reader = threading.Thread(target=lambda: received.append(path.read_bytes()), daemon=True)
    reader.start()
    return (lambda: reader.join(timeout=30)), received


def test_json_to_a_fifo_is_written_through(tmp_path):
    fifo = tmp_path / "answer.fifo"
    join, received = fifo_with_reader(fifo)
    assert main([*POSE, "--json", str(fifo)]) == 0
    join()
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # still a FIFO, not a regular file
    assert json.loads(received[0])["command"] == "pose"


def test_atomic_path_writes_through_to_a_fifo(tmp_path):
    fifo = tmp_path / "data.fifo"
    join, received = fifo_with_reader(fifo)
    with files.atomic_path(fifo) as temporary:
        Path(temporary).write_bytes(b"\x00payload")
    join()
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and received == [b"\x00payload"]


def test_dev_full_is_a_clear_error(capsys):
    assert main([*POSE, "--json", "/dev/full"]) == 2
    line = _one_line_error(capsys)
    assert "/dev/full" in line and "No space left" in line
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_dev_stdout_gets_only_the_json_document():
    done = subprocess.run([sys.executable, "-m", "moveplan", *POSE, "--json", "/dev/stdout"],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0 and done.stderr == ""
    assert json.loads(done.stdout)["command"] == "pose"  # one document, no summary around it


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash for process substitution")
def test_process_substitution():
    script = (f'"{sys.executable}" -m moveplan pose fivebar --X 4,6 '
              '--json >(cat >&2) > /dev/null')
    done = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stderr)["command"] == "pose"


# ------------------------------------------------------------------- atomic, durable writes
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "kept.txt"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with files.atomic_write(target) as out:
            out.write("new")
            raise RuntimeError("the writer failed")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["kept.txt"]


def test_the_file_and_its_directory_are_fsynced(tmp_path, monkeypatch):
    synced = []
    real_fsync = os.fsync

    def fsync(descriptor):
        synced.append(stat.S_IFMT(os.fstat(descriptor).st_mode))
        real_fsync(descriptor)

    monkeypatch.setattr(os, "fsync", fsync)
    with files.atomic_path(tmp_path / "by_name.bin") as temporary:
        Path(temporary).write_bytes(b"data")
    assert stat.S_IFREG in synced and stat.S_IFDIR in synced
    synced.clear()
    with files.atomic_write(tmp_path / "by_handle.txt") as out:
        out.write("data")
    assert stat.S_IFREG in synced and stat.S_IFDIR in synced


def test_the_mode_comes_from_the_umask_without_changing_it(tmp_path, monkeypatch):
    mask = os.umask(0o027)  # the test sets a known umask; the library must only read it
    try:
        files._umask.cache_clear()
        assert files._umask() == 0o027

        def forbidden(*_):
            raise AssertionError("os.umask called: it races with other threads")

        monkeypatch.setattr(os, "umask", forbidden)
        files.write_json(tmp_path / "mode.json", {})
        assert stat.S_IMODE(os.stat(tmp_path / "mode.json").st_mode) == 0o640
    finally:
        monkeypatch.undo()
        os.umask(mask)
        files._umask.cache_clear()


def test_the_umask_fallback_measures_it(monkeypatch):
    real_open = open

    def no_proc(path, *args, **kwargs):
        if str(path) == "/proc/self/status":
            raise FileNotFoundError(path)
        return real_open(path, *args, **kwargs)

    mask = os.umask(0o077)
    try:
        files._umask.cache_clear()
        monkeypatch.setattr("builtins.open", no_proc)
        assert files._umask() == 0o077
    finally:
        monkeypatch.undo()
        os.umask(mask)
        files._umask.cache_clear()


# ------------------------------------------------------- output paths checked before work
@pytest.fixture
def no_work(monkeypatch):
    """Make any command fail the test as soon as it starts working."""
    def started(*_, **__):
        raise AssertionError("the command started working before checking its outputs")

    monkeypatch.setattr("moveplan.robots.load_robot", started)
    monkeypatch.setattr("moveplan.cli.demo_run.run_demo", started)


def _cases(tmp: Path):
    (tmp / "a_file").write_text("x")
    (tmp / "a_dir").mkdir()
    read_only = "/proc/moveplan-output-test"  # no one can create files in /proc, not even root
    plan = ["plan", "fivebar", "--start", "4,6", "--goal", "10,4"]
    return [
        ([*POSE, "--json", str(tmp / "a_dir")], "is a directory"),
        ([*POSE, "--json", f"{read_only}/pose.json"], "cannot write into"),
        ([*POSE, "--json", str(tmp / "a_file" / "pose.json")], "not a directory"),
        ([*POSE, "--json", ""], "empty"),
        (["aspects", "fivebar", "--out", str(tmp / "a_file")], "not a directory"),
        (["aspects", "fivebar", "--out", read_only], "cannot write into"),
        (["aspects", "fivebar", "--json", str(tmp / "a_dir"), "--out", str(tmp / "o")],
         "is a directory"),
        (["certify", "fivebar", "--path", "4,6", "--json", str(tmp / "a_dir")], "directory"),
        ([*plan, "--plot", str(tmp / "a_dir")], "is a directory"),
        ([*plan, "--plot", str(tmp) + "/"], "directory"),
        ([*plan, "--plot", str(tmp / "motion.xyz")], "unknown figure format"),
        ([*plan, "--plot", f"{read_only}/motion.png"], "cannot write into"),
        (["bench", "fivebar", "--out", str(tmp / "a_file")], "not a directory"),
        (["bench", "fivebar", "--out", read_only], "cannot write into"),
        (["demo", "--out", str(tmp / "a_file")], "not a directory"),
        (["demo", "--out", read_only, "--quick"], "cannot write into"),
        (["aspects", "fivebar", "--out", str(tmp / "mine")], "did not write ('notes.txt')"),
        (["demo", "--out", str(tmp / "mine")], "did not write"),
        (["bench", "fivebar", "--out", str(tmp / "mine")], "did not write"),
        (["aspects", "fivebar", "--out", str(tmp)], "holds the current directory"),
        (["aspects", "fivebar", "--out", "/proc"], "mount point"),
    ]


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run in ``tmp_path``, with a directory of the user's own there (``mine/notes.txt``)."""
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("the user's")
    monkeypatch.chdir(tmp_path)


@pytest.mark.parametrize("index", range(21))
def test_every_output_path_is_checked_before_any_work(tmp_path, capsys, no_work, in_tmp,
                                                      index):
    argv, message = _cases(tmp_path)[index]
    assert main(argv) == 2
    assert message.lower() in _one_line_error(capsys).lower()
    assert not (tmp_path / "o").exists()
    assert (tmp_path / "mine" / "notes.txt").read_text() == "the user's"


def test_figure_formats_the_check_accepts_can_be_written(tmp_path):
    from matplotlib.figure import Figure

    from moveplan.plot.files import FIGURE_FORMATS, _save_figure, figure_format

    figure = Figure(figsize=(1, 1))
    figure.subplots().plot([0, 1], [0, 1])
    for suffix in FIGURE_FORMATS:
        path = _save_figure(figure, tmp_path / f"f.{suffix}")
        assert path.stat().st_size > 0
    assert figure_format(tmp_path / "no_extension") == "png"
    with pytest.raises(InputError, match="unknown figure format"):
        figure_format("motion.pgf")


@pytest.mark.slow
def test_aspects_out_for_a_3dof_robot_writes_everything_but_geojson(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["aspects", "rpr3", "--depth", "4", "--min-depth", "3", "--quiet", "--out",
                 str(out), "--json", str(tmp_path / "a.json")]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "no GeoJSON" in captured.out
    document = json.loads((tmp_path / "a.json").read_text())
    assert sorted(Path(p).name for p in document["files"]) == sorted(
        p.name for p in out.iterdir())
    assert "aspects.npz" in {p.name for p in out.iterdir()}
    assert "workspace.png" in {p.name for p in out.iterdir()}
    assert not (out / "aspects.geojson").exists() and document["notes"]


@pytest.mark.slow
def test_plot_and_out_through_links(tmp_path):
    """--plot through a link replaces the link's target; --out through a link to a directory
    writes into that directory; the links stay links."""
    from moveplan.aspects import free_aspects
    from moveplan.robots import load_robot

    amap_file = tmp_path / "map.npz"
    free_aspects(load_robot("fivebar"), depth=6, joint_space=False).save(amap_file)
    figure = tmp_path / "figures" / "motion.png"
    figure.parent.mkdir()
    figure.write_bytes(b"old")
    plot_link = tmp_path / "latest.png"
    plot_link.symlink_to(figure)
    assert main(["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--seed", "1",
                 "--aspects", str(amap_file), "--plot", str(plot_link)]) == 0
    assert plot_link.is_symlink() and figure.read_bytes()[:4] == b"\x89PNG"
    from moveplan.robots import fingerprint

    assert _png_text(figure)["Robot sha256"] == fingerprint(load_robot("fivebar"))
    target = tmp_path / "maps"
    target.mkdir()
    out_link = tmp_path / "out"
    out_link.symlink_to(target, target_is_directory=True)
    assert main(["aspects", "fivebar", "--depth", "4", "--quiet", "--out", str(out_link)]) == 0
    assert out_link.is_symlink() and (target / "aspects.npz").is_file()
    assert (target / "aspects.geojson").is_file()


# --------------------------------------------------------- a directory's files as one set
def _the_set(directory: Path) -> dict:
    """The manifest of ``directory``, checked: it lists every other file there, with its size
    and SHA-256, and nothing else; no temporary directory is left beside it."""
    import hashlib

    manifest = json.loads((directory / files.MANIFEST).read_text(encoding="utf-8"))
    assert manifest["format"] == "moveplan output set"
    listed = {entry["name"]: entry for entry in manifest["files"]}
    present = {p.name for p in directory.iterdir()} - {files.MANIFEST}
    assert set(listed) == present
    for name, entry in listed.items():
        data = (directory / name).read_bytes()
        assert len(data) == entry["bytes"] and hashlib.sha256(data).hexdigest() == entry[
            "sha256"], name
    assert [p.name for p in directory.parent.iterdir() if ".moveplan-" in p.name] == []
    return manifest


def _png_text(path: Path) -> dict:
    from PIL import Image

    with Image.open(path) as image:
        return dict(image.text)


@pytest.mark.slow
def test_aspects_over_another_robots_set_replaces_it_whole(tmp_path, capsys):
    from moveplan.robots import fingerprint, load_robot

    out = tmp_path / "maps"
    assert main(["aspects", "fivebar", "--depth", "4", "--quiet", "--out", str(out)]) == 0
    first = _the_set(out)
    assert "aspects.geojson" in {e["name"] for e in first["files"]}
    assert main(["aspects", "rpr3", "--depth", "4", "--min-depth", "3", "--quiet", "--out",
                 str(out), "--json", str(tmp_path / "a.json")]) == 0
    second = _the_set(out)  # no file of the five-bar is left (its GeoJSON was)
    sha256 = fingerprint(load_robot("rpr3"))
    assert second["command"] == "aspects" and second["robot_sha256"] == sha256
    assert second["robot"]["type"] == "rpr3"
    assert not (out / "aspects.geojson").exists()
    for png in out.glob("*.png"):
        assert _png_text(png)["Robot sha256"] == sha256, png.name
    document = json.loads((tmp_path / "a.json").read_text())
    assert document["robot_sha256"] == sha256
    assert sorted(Path(p).name for p in document["files"]) == sorted(
        p.name for p in out.iterdir())


def test_the_geojson_names_its_robot(tmp_path):
    from moveplan.aspects import free_aspects
    from moveplan.aspects.geojson import write_geojson
    from moveplan.robots import fingerprint, load_robot

    robot = load_robot("fivebar")
    write_geojson(tmp_path / "a.geojson", free_aspects(robot, depth=4, joint_space=False))
    collection = json.loads((tmp_path / "a.geojson").read_text())
    assert collection["robot_sha256"] == fingerprint(robot) and collection["robot"]["L0"] == 8
    assert collection["features"]
    assert {f["properties"]["robot_sha256"] for f in collection["features"]} == {
        fingerprint(robot)}


def test_every_figure_format_names_its_robot(tmp_path):
    import gzip

    from matplotlib.figure import Figure

    from moveplan.plot.files import FIGURE_FORMATS, _save_figure
    from moveplan.robots import fingerprint, load_robot

    robot = load_robot("rpr3")
    figure = Figure(figsize=(1, 1))
    figure.subplots().plot([0, 1], [0, 1])
    for suffix in FIGURE_FORMATS:
        data = _save_figure(figure, tmp_path / f"f.{suffix}", robot).read_bytes()
        data = gzip.decompress(data) if suffix == "svgz" else data
        assert (fingerprint(robot).encode() in data) == (suffix != "webp"), suffix


@pytest.mark.slow
@pytest.mark.parametrize("failure", [KeyboardInterrupt, RuntimeError, InputError])
def test_a_write_cut_short_leaves_the_old_set_whole(tmp_path, monkeypatch, capsys, failure):
    """Ctrl-C or an error after some of the new files are written: the directory keeps the
    old set, byte for byte, and the new files are gone."""
    out = tmp_path / "maps"
    assert main(["aspects", "fivebar", "--depth", "4", "--quiet", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    from moveplan.aspects import geojson

    def cut_short(path, *args, **kwargs):
        Path(path).write_text("half a GeoJSON")
        raise failure("stop")

    monkeypatch.setattr(geojson, "write_geojson", cut_short)
    status = main(["aspects", "fivebar", "--depth", "5", "--quiet", "--out", str(out)])
    assert status == {KeyboardInterrupt: 130, RuntimeError: 1, InputError: 2}[failure]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    _the_set(out)
    capsys.readouterr()


@pytest.mark.slow
def test_ctrl_c_at_random_moments_leaves_one_whole_set(tmp_path):
    """The real thing: ``aspects --out`` over an earlier set, SIGINT at random moments while
    it computes, draws and writes. Every time the directory holds one set whole (the old one
    or the new one), and nothing is left beside it."""
    import random
    import signal
    import time

    out = tmp_path / "maps"
    assert main(["aspects", "fivebar", "--depth", "4", "--quiet", "--out", str(out)]) == 0
    seed = int(os.environ.get("MOVEPLAN_INTERRUPT_SEED", time.time_ns() % 2**32))
    chooser = random.Random(seed)
    script = Path(sys.executable).parent / "moveplan"
    for trial in range(int(os.environ.get("MOVEPLAN_INTERRUPT_TRIALS", "6"))):
        depth = "6" if trial % 2 else "5"
        process = subprocess.Popen([str(script), "aspects", "fivebar", "--depth", depth,
                                    "--quiet", "--out", str(out)], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)
        time.sleep(chooser.uniform(1.0, 9.0))
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=120)
        # -SIGINT: the signal came before the interpreter had its handler (a loaded machine
        # can take more than a second to start Python): killed before anything was written
        killed_at_start = process.returncode == -signal.SIGINT and err == ""
        assert process.returncode in (0, 130) or killed_at_start, (seed, err)
        assert err in ("", "moveplan: interrupted\n"), (seed, err)
        assert _the_set(out)["command"] == "aspects"


def _write_set(out: Path, content: str) -> None:
    with files.output_set(out, command="test") as building:
        (building / "a.txt").write_text(content)
        (building / content).write_text(content)


def test_an_output_set_without_renameat2_is_swapped_by_two_renames(tmp_path, monkeypatch):
    out = tmp_path / "set"
    _write_set(out, "first")
    monkeypatch.setattr(files, "_exchange", lambda first, second: False)
    _write_set(out, "second")
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "manifest.json", "second"]
    _the_set(out)


def test_a_failed_second_rename_puts_the_old_set_back(tmp_path, monkeypatch):
    out = tmp_path / "set"
    _write_set(out, "first")
    monkeypatch.setattr(files, "_exchange", lambda first, second: False)
    real_rename = os.rename

    def second_fails(source, destination):
        name = Path(source).name
        if name.startswith(".set.moveplan-") and not name.endswith("-old") and \
                Path(destination) == out:  # the new set's rename, not the old one's return
            raise OSError(28, "No space left on device")
        real_rename(source, destination)

    monkeypatch.setattr(os, "rename", second_fails)
    with pytest.raises(InputError, match="No space left"):
        _write_set(out, "second")
    monkeypatch.undo()
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "first", "manifest.json"]
    _the_set(out)


def test_a_killed_runs_temporary_directory_is_removed_by_the_next_one(tmp_path):
    import subprocess as sub

    dead = sub.run([sys.executable, "-c", "import os; print(os.getpid())"],
                   capture_output=True, text=True).stdout.strip()  # a pid no longer running
    stale = tmp_path / f".set.moveplan-{dead}-abc123"
    stale.mkdir()
    (stale / "half.png").write_bytes(b"half")
    alive = tmp_path / f".set.moveplan-{os.getppid()}-def456"  # a running process's: kept
    alive.mkdir()
    _write_set(tmp_path / "set", "first")
    assert not stale.exists() and alive.exists()


def test_the_directory_keeps_its_mode(tmp_path):
    out = tmp_path / "set"
    _write_set(out, "first")
    out.chmod(0o2770)
    _write_set(out, "second")
    assert stat.S_IMODE(out.stat().st_mode) == 0o2770


def test_a_file_dropped_in_while_the_set_is_built_is_not_destroyed(tmp_path):
    out = tmp_path / "set"
    _write_set(out, "first")
    with pytest.raises(InputError, match="did not write"):
        with files.output_set(out, command="test") as building:
            (building / "a.txt").write_text("second")
            (out / "notes.txt").write_text("the user's, written meanwhile")
    assert (out / "notes.txt").read_text() == "the user's, written meanwhile"
    assert [p.name for p in tmp_path.iterdir() if ".moveplan-" in p.name] == []
