"""What every subcommand shares: the parser with one-line usage errors, the --json answer, and
the check of every output path before any work starts."""

from __future__ import annotations

import argparse
import functools
import os
import re
import stat
import tempfile
from pathlib import Path

from moveplan.core.files import check_output_set, is_stdout, write_json
from moveplan.errors import InputError

__all__ = ["Parser", "UsageError", "add_json_option", "add_robot_argument", "check_outputs",
           "depth_help", "examples", "human", "load_aspect_map", "pose_help", "write_answer"]


@functools.lru_cache(maxsize=4)
def _preset_facts(registry: tuple[tuple[str, str], ...]) -> tuple:
    from moveplan.robots import DESCRIPTIONS, load_robot
    from moveplan.robots.platforms import PLATFORM_KINDS

    facts = []
    for name, _ in registry:
        data = DESCRIPTIONS.get(name)
        if data is not None and data.get("platform") in PLATFORM_KINDS:
            # a description says both itself: building the robot would cost every command's
            # start (its reach is checked on a grid)
            facts.append((name, PLATFORM_KINDS[data["platform"]].pose_names,
                          data.get("aspect_depth")))
        else:
            robot = load_robot(name)
            facts.append((name, robot.pose_names, robot.aspect_depth))
    return tuple(facts)


def _presets() -> tuple:
    """(name, pose names, aspect_depth) of every preset of the registry as it is now (read
    once per registry: every command's parser asks)."""
    import json

    from moveplan.robots import DESCRIPTIONS, PRESETS

    return _preset_facts(tuple((name, json.dumps(DESCRIPTIONS.get(name), sort_keys=True))
                               for name in PRESETS))


def pose_help() -> str:
    """How a pose is written, for the help of every option that takes one: each form of pose
    with the presets that take it (``x,y (fivebar, biglide), x,y,phi (rpr3, ...), ...``)."""
    forms: dict[str, list[str]] = {}
    for name, pose_names, _ in _presets():
        forms.setdefault(",".join(pose_names), []).append(name)
    listed = ", ".join(f"{form} ({', '.join(names)})" for form, names in forms.items())
    return f"{listed}; radians, or degrees on angles written e.g. 30deg"


def depth_help() -> str:
    """The default finest level of a map (moveplan.aspects.compute.default_depth, written out:
    importing the map code would cost every command's start), with the presets that choose
    their own."""
    own: dict[int, list[str]] = {}
    for name, _, depth in _presets():
        if depth is not None:
            own.setdefault(depth, []).append(name)
    text = f"{DEFAULT_DEPTHS[2]} for 2-DOF robots, {DEFAULT_DEPTHS[3]} for 3-DOF"
    return text + "".join(f", {depth} for {', '.join(names)}" for depth, names in own.items())


#: moveplan.aspects.compute.default_depth(dof) for 2 and 3 DOF (tests/test_presets_cli.py
#: holds the two equal)
DEFAULT_DEPTHS = {2: 9, 3: 6}


class UsageError(Exception):
    """A command-line usage error, already worded as its one stderr line."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line, ``moveplan: error: ...`` (the prefix
    of every error the command line prints), and exit status 2."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)
        _take_negative_points(self)

    def error(self, message: str):
        raise UsageError(f"moveplan: error: {message} (see '{self.prog} --help')")


def _take_negative_points(parser: argparse.ArgumentParser) -> None:
    """Let values such as ``-4,6`` or ``-1,2 3,4`` (points, paths) follow an option as its
    value, not read as options.

    argparse takes a word that starts with "-" as an option unless it looks like a negative
    number by its private ``_negative_number_matcher`` (``-4`` or ``-.5``, not ``-4,6``), and
    has no public way to widen that (``--start=-4,6`` works but nobody writes it): the one use
    of an argparse private in the command line, here alone.
    """
    parser._negative_number_matcher = re.compile(r"^-\.?\d")


def examples(*lines: str, note: str = "") -> str:
    """An epilog of examples: ``lines`` are commands (``moveplan ...``) and, after ``#``, what
    they do, printed as written under the options (RawDescriptionHelpFormatter); ``note``
    follows them as a paragraph."""
    text = "examples:\n" + "\n".join(f"  {line}" for line in lines)
    return text + (f"\n\n{note}" if note else "")


def add_robot_argument(parser: argparse.ArgumentParser) -> None:
    """The ROBOT positional every robot command takes, with its help."""
    from moveplan.robots import PRESETS, ROBOT_TYPES

    parser.add_argument("robot", metavar="ROBOT",
                        help=f"a preset ({', '.join(PRESETS)}) or a robot file (JSON with a "
                             f"\"type\": {', '.join(ROBOT_TYPES)}; docs/design.md section 5)")


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """``--json PATH``: every command writes exactly one JSON document there."""
    parser.add_argument("--json", metavar="PATH",
                        help="write the answer as one JSON document to PATH ('-' for stdout)")


def write_answer(args, document: dict) -> None:
    """Write ``document`` where ``--json`` says, if it says anywhere."""
    if args.json:
        write_json(args.json, document)


def load_aspect_map(path: str, robot, option: str = "--aspects"):
    """Load a saved aspect map and check that it was computed for ``robot``.

    A map made for another robot (another type, or any other parameter) would give wrong
    answers: InputError saying which parameters differ.
    """
    from moveplan.aspects import AspectMap

    amap = AspectMap.load(path)
    try:
        amap.check_robot(robot, f"{option}: {path!r}")
    except InputError as error:
        raise InputError(f"{error}; recompute it with 'moveplan aspects ROBOT --out DIR'"
                         ) from None
    return amap


def human(args) -> bool:
    """Whether to print the human summary: always, unless the JSON goes to stdout."""
    return not (args.json and is_stdout(args.json))


# ------------------------------------------------------------------------- output paths
def _probe_directory(directory: Path, option: str, given: str) -> None:
    """Raise InputError unless a file can be created in ``directory`` (tried, not guessed:
    permissions, read-only file systems and /proc all answer)."""
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as error:
        raise InputError(f"{option}: cannot write into {str(directory)!r} (for {given!r}): "
                         f"{error.strerror or error}") from None


def _existing_ancestor(path: Path, option: str, given: str) -> Path:
    """The nearest existing ancestor of a path that does not exist yet; it must be a directory
    that can be written into (the missing levels are created when the output is written)."""
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{option}: cannot create {given!r}: {str(ancestor)!r} is not a "
                         "directory")
    _probe_directory(ancestor, option, given)
    return ancestor


def check_output_file(given: str, option: str, figure: bool = False) -> None:
    """Check that ``given`` can receive an output file; InputError saying why not."""
    if is_stdout(given):
        return
    if figure:
        from moveplan.plot.files import figure_format

        try:
            figure_format(given)
        except InputError as error:
            raise InputError(f"{option}: {error}") from None
    through = given.startswith(("/dev/", "/proc/"))  # written through, never replaced
    path = Path(given)
    if os.path.islink(given) and not through:
        path = Path(os.path.realpath(given))  # the link's target is what gets written
    try:
        info = os.stat(path)
    except FileNotFoundError:
        _existing_ancestor(path.absolute(), option, given)
        return
    except OSError as error:
        raise InputError(f"{option}: cannot use {given!r}: {error.strerror or error}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{option}: {given!r} is a directory; give a file name")
    if stat.S_ISREG(info.st_mode) and not through:
        _probe_directory(path.absolute().parent, option, given)  # replaced beside itself
    elif not os.access(path, os.W_OK):
        raise InputError(f"{option}: {given!r} is not writable")


def check_output_dir(given: str, option: str) -> None:
    """Check that ``given`` is, or can become, a directory that receives output files."""
    path = Path(given)
    if path.exists():
        if not path.is_dir():
            raise InputError(f"{option}: {given!r} exists and is not a directory; give a "
                             "directory (it is created when missing)")
        _probe_directory(path, option, given)
        return
    _existing_ancestor(path.absolute(), option, given)


def check_outputs(args, outputs: dict[str, str]) -> None:
    """Check every output path of a command before it starts any work.

    ``outputs`` maps an argument name to its kind: ``file``, ``figure`` (a file whose extension
    names a figure format), ``dir`` (a directory written into, such as a sweep's, which
    resumes) or ``set`` (a directory replaced as a whole by a set of files,
    :func:`moveplan.core.files.check_output_set`).
    """
    for name, kind in outputs.items():
        given = getattr(args, name, None)
        if given is None:
            continue
        option = "--" + name.replace("_", "-")
        if not str(given).strip():
            raise InputError(f"{option}: the path is empty")
        if kind == "dir":
            check_output_dir(str(given), option)
        elif kind == "set":
            try:
                check_output_set(str(given))
            except InputError as error:
                raise InputError(f"{option}: {error}") from None
        else:
            check_output_file(str(given), option, figure=kind == "figure")


def load_nominal(args, command: str):
    """The robot of ``args.robot`` for a command that answers for one design: a robot file
    that gives design ranges is loaded as its nominal design, and stderr says so in one line
    (``certify``, ``verify``, ``plan`` and ``aspects`` prove for every design of the box)."""
    import sys

    from moveplan.robots import load_robot

    robot = load_robot(args.robot)
    box = getattr(robot, "design_box", None)
    if box is not None:
        names = ", ".join(box.names)
        print(f"moveplan: note: {args.robot} gives design ranges ({names}); '{command}' answers "
              "for the nominal design only ('moveplan certify', 'verify', 'plan' and 'aspects' "
              "prove for every design)",
              file=sys.stderr)
    return robot
