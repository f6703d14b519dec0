"""The argument parser every command-line tool uses: a value may start with a minus sign.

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
import re
from enum import IntEnum

from youbot_core.errors import YoubotError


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


class ArgumentParser(argparse.ArgumentParser):
    """argparse.ArgumentParser reading ``-<digit>...`` and ``-.<digit>...`` as values, on every Python."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # argparse consults this private matcher for exactly this decision (3.11 to 3.13); 3.13 ships this pattern.
        self._negative_number_matcher = NEGATIVE_VALUE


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
