"""Progress on a terminal, silence in a pipe: one bar style for every long command.

A bar is drawn on stderr only when stderr is a terminal (tqdm's ``disable=None``), so output
piped into a file or another program holds only the tool's own lines.
"""

from __future__ import annotations

import sys
from typing import IO


def on_terminal(stream: IO[str] | None = None) -> bool:
    """Whether ``stream`` (default stderr) is a terminal, so a bar would be drawn."""
    stream = stream if stream is not None else sys.stderr
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def progress_bar(
    total: float | None, desc: str, unit: str = "it", *, stream: IO[str] | None = None, enabled: bool = True, **kwargs
):
    """A tqdm bar on ``stream`` (default stderr), drawn only on a terminal and when ``enabled``."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=stream if stream is not None else sys.stderr,
        leave=False,
        dynamic_ncols=True,
        disable=None if enabled else True,
        **kwargs,
    )
