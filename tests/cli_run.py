"""Run the command line in this process: ``moveplan.cli.main(argv)`` with its stdin, stdout,
stderr and working directory replaced for the call, the answer shaped as ``subprocess.run``'s.

A fresh process costs about 2-4 s of imports on the test machine; most tests check what the
command prints and its exit status, which ``main`` gives in-process. Tests of what only a fresh
process shows (signals, the console script, OMPL's C++ output, a clean import) keep
``subprocess``.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys


class _Stream(io.TextIOWrapper):
    """A text stream over bytes (``.buffer`` works, as on a real stdout) that reads back."""

    def __init__(self, data: bytes = b"") -> None:
        super().__init__(io.BytesIO(data), encoding="utf-8", newline=None,
                         write_through=True)

    def isatty(self) -> bool:
        return False

    def text(self) -> str:
        self.flush()
        return self.buffer.getvalue().decode("utf-8", errors="replace")


def run_in_process(*args: str, cwd=None, input: str | None = None
                   ) -> subprocess.CompletedProcess:
    """``moveplan ARGS`` in this process: a CompletedProcess with returncode, stdout, stderr."""
    from moveplan.cli import main

    stdin, stdout, stderr = _Stream((input or "").encode()), _Stream(), _Stream()
    saved = sys.stdin, sys.stdout, sys.stderr
    with contextlib.chdir(cwd) if cwd is not None else contextlib.nullcontext():
        sys.stdin, sys.stdout, sys.stderr = stdin, stdout, stderr
        try:
            code = main([os.fspath(a) for a in args])
        except SystemExit as stop:  # (argparse's --help and --version)
            code = stop.code if isinstance(stop.code, int) else 0
        finally:
            sys.stdin, sys.stdout, sys.stderr = saved
    return subprocess.CompletedProcess(["moveplan", *args], code, stdout.text(), stderr.text())
