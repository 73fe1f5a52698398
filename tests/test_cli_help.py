"""The command line's help and usage errors (issue 27.12): every command's --help ends with
examples that parse, every argument has a help text, certify says that exactly one of --path
and --path-file is needed and that '-' reads stdin, bare ``moveplan`` prints the help (exit 0,
as pip does), and every error the command line prints starts ``moveplan: error: ``."""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys

import pytest

from moveplan.cli import COMMANDS, build_parser, main
from moveplan.cli.common import UsageError


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


def _example_commands(parser: argparse.ArgumentParser) -> list[list[str]]:
    """The argument lists of the ``moveplan ...`` examples in a parser's epilog."""
    commands = []
    for line in (parser.epilog or "").splitlines():
        text = line.strip()
        if "| moveplan " in text:  # a shell pipe into moveplan
            text = text.split("| ", 1)[1]
        if not text.startswith("moveplan "):
            continue
        commands.append(shlex.split(text, comments=True)[1:])  # '# what it does' dropped
    return commands


PARSER = build_parser()
SUBCOMMANDS = _subparsers(PARSER)


def test_every_command_is_walked():
    assert sorted(SUBCOMMANDS) == sorted(c.NAME for c in COMMANDS)


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_every_command_ends_its_help_with_examples_that_parse(name):
    sub = SUBCOMMANDS[name]
    text = sub.format_help()
    assert "\nexamples:\n" in text, name
    commands = _example_commands(sub)
    assert commands and all(c[0] == name for c in commands), (name, commands)
    for argv in commands:  # each example is a valid command line
        args = PARSER.parse_args(argv)
        assert args.command == name
    # the epilog is printed as written (RawDescriptionHelpFormatter), one example a line
    assert all(f"  moveplan {name}" in line for line in text.split("examples:\n")[1]
               .splitlines() if "moveplan" in line and "|" not in line)


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_every_argument_has_a_help_text(name):
    sub = SUBCOMMANDS[name]
    missing = [a.dest for a in sub._actions
               if not a.help or a.help == argparse.SUPPRESS or not a.help.strip()]
    assert missing == [], (name, missing)
    text = sub.format_help()
    for action in sub._actions:  # and it is shown
        words = action.help.split()[:3]
        assert " ".join(words) in " ".join(text.split()), (name, action.dest)


def test_the_robot_argument_says_what_a_robot_is():
    for name, sub in SUBCOMMANDS.items():
        robot = [a for a in sub._actions if a.dest == "robot"]
        if name == "demo":
            assert robot == []
            continue
        assert robot and "preset" in robot[0].help and "robot file" in robot[0].help, name


def test_the_top_level_help_has_examples_and_every_command():
    text = PARSER.format_help()
    assert "\nexamples:\n" in text and "moveplan COMMAND --help" in text
    for command in COMMANDS:
        assert f"    {command.NAME}" in text and command.HELP in text
    for argv in _example_commands(PARSER):
        PARSER.parse_args(argv)


def test_certify_needs_exactly_one_of_path_and_path_file(capsys):
    certify = SUBCOMMANDS["certify"]
    text = " ".join(certify.format_help().split())
    assert "(--path POINTS | --path-file FILE)" in text  # the usage line: one of the two
    assert "exactly one of --path and --path-file" in text
    assert "'-' reads stdin" in text
    for argv in (["certify", "fivebar"],
                 ["certify", "fivebar", "--path", "4,6", "--path-file", "p.csv"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.splitlines()
        assert len(err) == 1 and "--path" in err[0] and "--path-file" in err[0], err
        assert err[0].startswith("moveplan: error: ") and err[0].endswith(
            "(see 'moveplan certify --help')")


def test_bare_moveplan_prints_the_help_and_exits_0(capsys):
    """As pip does (git prints its usage and exits 1); it was a usage error, exit 2."""
    assert main([]) == 0
    captured = capsys.readouterr()
    assert captured.out == PARSER.format_help() and captured.err == ""


def test_bare_moveplan_in_a_fresh_process():
    run = subprocess.run([sys.executable, "-m", "moveplan"], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0 and run.stdout.startswith("usage: moveplan") and run.stderr == ""


@pytest.mark.parametrize("argv, command", [
    (["nope"], "moveplan"),
    (["--nope"], "moveplan"),
    (["plan", "fivebar"], "moveplan plan"),  # missing --start, --goal
    (["certify", "fivebar", "--path", "4,6", "--depth", "3"], "moveplan certify"),  # unknown
    (["aspects", "fivebar", "--depth", "x"], "moveplan aspects"),  # a bad value
    (["plan", "fivebar", "--start", "4,6", "--goal", "10,4", "--space", "curved"],
     "moveplan plan"),
    (["sweep", "fivebar"], "moveplan sweep"),  # missing --param
    (["sweep", "fivebar", "--param", "L1=6:7:2", "--samples", "x"], "moveplan sweep"),
    (["bench", "fivebar", "--runs", "2.0"], "moveplan bench"),
])
def test_usage_errors_have_the_one_error_prefix(argv, command, capsys):
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err.splitlines()
    assert captured.out == "" and len(err) == 1, captured.err
    assert err[0].startswith("moveplan: error: ") and err[0].endswith(
        f"(see '{command} --help')"), err[0]


@pytest.mark.parametrize("argv", [
    ["pose", "fivebar", "--X", "4;6"],
    ["pose", "sixbar", "--X", "4,6"],
    ["certify", "fivebar", "--path", "4,6 x,y"],
    ["sweep", "fivebar", "--param", "L1", "--out", "unused"],
])
def test_input_errors_have_the_same_prefix(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("moveplan: error: "), err


def test_parser_errors_are_usage_errors():
    with pytest.raises(UsageError, match=r"^moveplan: error: .* \(see 'moveplan pose --help'\)$"):
        PARSER.parse_args(["pose", "fivebar"])


def test_argparse_privates_are_used_in_one_function_only():
    """The command line builds its parsers by argparse's public API; the one private it needs
    (negative points such as -4,6 as option values) is set in one commented function."""
    import re
    from pathlib import Path

    import moveplan.cli

    private = re.compile(r"\._(option_string_actions|subparsers|group_actions|actions|"
                         r"negative_number_matcher|registry|get_\w+|parse_\w+)\b")
    uses = [(path.name, line.strip()) for path in Path(moveplan.cli.__file__).parent.glob("*.py")
            for line in path.read_text(encoding="utf-8").splitlines()
            if private.search(line) and not line.strip().startswith(("#", "number by"))]
    assert uses == [("common.py", 'parser._negative_number_matcher = re.compile(r"^-\\.?\\d")')]
