"""The argument parser every command-line tool uses: one-line errors, exit codes in ``--help``, negative values.

- A usage error (an unknown option, a missing or malformed value) is one line,
  ``prog: error: <what> (see prog --help)``, and exit code 2 (:data:`ExitCode.BAD_INPUT`); stock
  argparse prints the whole usage first (five lines for the larger tools).
- ``--help`` ends with what each :class:`ExitCode` means for that tool (``exit_codes=``).
- A value may start with a minus sign (below).

argparse in Python 3.11 and 3.12 takes an argument that starts with ``-`` for an option unless
it is a plain negative number (``-1``, ``-.5``), so ``--cube-goal -0.3,-1.1,2.0``,
``--kp-range -1:2:3`` or ``--tol -1e-9`` fail with "expected one argument". Python 3.13 reads
anything that starts with ``-`` and a digit (or ``-.`` and a digit) as a value; :class:`ArgumentParser`
gives every version that rule. None of our options is spelled like a number, so no option is
lost.

>>> p = ArgumentParser(prog="demo")
>>> _ = p.add_argument("--cube-goal")
>>> _ = p.add_argument("--tol", type=float)
>>> p.parse_args(["--cube-goal", "-0.3,-1.1,2.0", "--tol", "-1e-9"])
Namespace(cube_goal='-0.3,-1.1,2.0', tol=-1e-09)
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import sys
from collections.abc import Callable, Mapping
from enum import IntEnum
from pathlib import Path

from youbot_core.errors import InputError, YoubotError


class ExitCode(IntEnum):
    """What every command-line tool (and every node's process) exits with.

    >>> [int(c) for c in ExitCode]
    [0, 1, 2, 130]
    """

    OK = 0
    #: The run did its work and the answer is no: the task failed, two runs differ, an invariant broke.
    FAILED = 1
    #: The input was refused before any work: a bad argument, parameter or file (one line says which).
    BAD_INPUT = 2
    #: Stopped by SIGINT or SIGTERM (128 + SIGINT, the shell's convention).
    INTERRUPTED = 130


#: What a value looks like (Python 3.13's rule): a minus, an optional point, a digit.
NEGATIVE_VALUE = re.compile(r"^-\.?\d")


#: What a code means when a tool does not say otherwise.
DEFAULT_MEANINGS = {
    ExitCode.OK: "done",
    ExitCode.BAD_INPUT: "bad input, refused before any work: one line says which",
    ExitCode.INTERRUPTED: "stopped by Ctrl-C (SIGINT) or SIGTERM",
}


class ArgumentParser(argparse.ArgumentParser):
    """argparse.ArgumentParser with one-line usage errors (exit 2), the exit codes at the end of ``--help``
    (``exit_codes``: what OK and FAILED mean for this tool, and any other code it gives another meaning;
    the rest from :data:`DEFAULT_MEANINGS`), and ``-<digit>...``, ``-.<digit>...`` read as values.

    >>> p = ArgumentParser(prog="demo", exit_codes={ExitCode.OK: "written"})
    >>> print(p.format_help().split("exit codes:")[1].rstrip())
    <BLANKLINE>
      0    written
      2    bad input, refused before any work: one line says which
      130  stopped by Ctrl-C (SIGINT) or SIGTERM
    """

    def __init__(self, *args, exit_codes: Mapping[ExitCode, str] | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # argparse consults this private matcher for exactly this decision (3.11 to 3.13); 3.13 ships this pattern.
        self._negative_number_matcher = NEGATIVE_VALUE
        meanings = {**DEFAULT_MEANINGS, **(exit_codes or {})}
        self.exit_codes = {code: meanings[code] for code in ExitCode if code in meanings}

    def format_help(self) -> str:
        lines = [f"  {int(code):<4d} {meaning}" for code, meaning in self.exit_codes.items()]
        return super().format_help().rstrip("\n") + "\n\nexit codes:\n" + "\n".join(lines) + "\n"

    def error(self, message: str):
        r"""One line on stderr and exit 2: every tool's usage errors look alike, and nothing scrolls the reason away.

        >>> import contextlib, io
        >>> err = io.StringIO()
        >>> with contextlib.redirect_stderr(err):
        ...     try:
        ...         ArgumentParser(prog="demo").parse_args(["--nope"])
        ...     except SystemExit as exc:
        ...         code = exc.code
        >>> int(code), err.getvalue()
        (2, 'demo: error: unrecognized arguments: --nope (see demo --help)\n')
        """
        self.exit(ExitCode.BAD_INPUT, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


#: The errors a user causes at a command line: ours (a bad value, named with its range) and the
#: operating system's (a file that is missing or cannot be written). A tool catches these, prints
#: :func:`error_line` and exits 2; anything else is a bug and keeps its traceback.
USER_ERRORS = (YoubotError, OSError)


def error_line(prog: str, exc: BaseException) -> str:
    """The one line a tool prints for an error in :data:`USER_ERRORS`.

    >>> error_line("youbot-x", FileNotFoundError(2, "No such file or directory", "a.bag"))
    'youbot-x: error: a.bag: No such file or directory'
    >>> error_line("youbot-x", YoubotError("--tol must be >= 0, got -1"))
    'youbot-x: error: --tol must be >= 0, got -1'
    """
    if isinstance(exc, OSError):
        return f"{prog}: error: {exc.filename or ''}: {exc.strerror}"
    return f"{prog}: error: {exc}"


def raise_interrupt(*_: object) -> None:
    """A signal handler that turns SIGTERM (or SIGINT) into KeyboardInterrupt, so one clean-up path serves both."""
    raise KeyboardInterrupt


def command(prog: str) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Wrap a tool's ``main``: an error in :data:`USER_ERRORS` that reaches it is one line and exit 2, and
    Ctrl-C (SIGINT; SIGTERM too where the tool installs :func:`raise_interrupt`) is one line and exit 130,
    never a traceback. Anything else is a bug and keeps its traceback."""

    def wrap(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def guarded(*args, **kwargs) -> int:
            try:
                return main(*args, **kwargs)
            except USER_ERRORS as exc:
                print(error_line(prog, exc), file=sys.stderr)
                return ExitCode.BAD_INPUT
            except KeyboardInterrupt:
                print(f"{prog}: interrupted", file=sys.stderr)
                return ExitCode.INTERRUPTED

        return guarded

    return wrap


def output_dir(path: Path, flag: str = "--out") -> Path:
    """``path`` if it can be made an output directory, checked before any work; else InputError naming it.

    It must be a directory or not exist yet, and its nearest existing ancestor must be a directory this
    process may write to (so ``mkdir -p`` and the writes after it will succeed). Nothing is created.

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     (Path(d) / "f").write_text("x")
    ...     try:
    ...         output_dir(Path(d) / "f" / "run")
    ...     except InputError as exc:
    ...         print(str(exc).replace(d, "D"))
    1
    --out 'D/f/run': 'D/f' is a file, not a directory
    """
    if path.exists() and not path.is_dir():
        raise InputError(f"{flag} {str(path)!r} exists and is not a directory")
    existing = path
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if existing != path and not existing.is_dir():
        raise InputError(f"{flag} {str(path)!r}: {str(existing)!r} is a file, not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {str(path)!r}: {str(existing)!r} is not writable")
    return path
