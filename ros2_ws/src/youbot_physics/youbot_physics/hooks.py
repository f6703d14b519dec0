"""What youbot-capstone calls directly and youbot-analyze through the entry point of ``setup.py``.

youbot-analyze lives in a package below this one (youbot_analysis, whose bag reading the check uses), which
must not import it: it looks up the ``youbot_physics.checks`` entry point (:data:`GROUP`) and calls
:func:`check_signals`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

#: The entry-point group, and the names in it.
GROUP, RUN_DIR, SIGNALS = "youbot_physics.checks", "run_dir", "signals"
PROG = "youbot-physics"


def check_run_dir(run_dir: Path, out: Path) -> tuple[dict, str]:
    """The check of a run directory (a youbot-capstone folder): (verdict, line); InputError on bad input."""
    from youbot_physics.cli import check_and_write, writable_dir
    from youbot_physics.inputs import read_run

    verdict, line, _ = check_and_write(read_run(run_dir), writable_dir(out), title=f"{PROG}: {run_dir.name}")
    return verdict, line


def check_signals(sig: Any, source: str, out: Path) -> tuple[dict, str]:
    """The check of a bag youbot-analyze has extracted (``RunSignals``): (verdict, line)."""
    from youbot_physics.cli import check_and_write, writable_dir
    from youbot_physics.inputs import from_signals

    verdict, line, _ = check_and_write(from_signals(sig, source), writable_dir(out), title=f"{PROG}: {source}")
    return verdict, line
