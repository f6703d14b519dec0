"""``lift-scenario`` in the test's own process, as its console script calls it (shared by the attack and
hostile-input tests): exit code, stdout and stderr."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from lift_hydraulics import cli_scenario


def run_cli(path: Path, *extra: str) -> tuple[int, str, str]:
    """``lift-scenario PATH EXTRA...``: exit code (argparse's SystemExit included), stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli_scenario.main([str(path), *extra])
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def cli(tmp_path: Path, content: str | bytes, *extra: str, name: str = "attack.yaml") -> tuple[int, str, str]:
    """``content`` written to ``tmp_path / name`` (text or bytes), then :func:`run_cli` on it."""
    path = tmp_path / name
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    return run_cli(path, *extra)
