"""Run a command-line tool as a user does: a real subprocess, piped or with stderr on a terminal."""

from __future__ import annotations

import fcntl
import os
import pty
import select
import struct
import subprocess
import sys
import termios
import time
from dataclasses import dataclass
from pathlib import Path

BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[2]
#: A guard against a hung tool, not a timing assertion.
GUARD_S = 600


@dataclass
class Ran:
    code: int
    stdout: str
    stderr: str


def tool(name: str) -> list[str]:
    """The argv prefix of a tool: a console script next to the interpreter, or bench/run.py."""
    if name == "bench/run.py":
        return [sys.executable, str(ROOT / "bench" / "run.py")]
    return [str(BIN / name)]


def env() -> dict[str, str]:
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])


def run(name: str, *args: str, cwd: Path, tty: bool = False) -> Ran:
    """Run ``name args`` in ``cwd``; stdout piped; stderr piped, or a pseudo-terminal if ``tty``."""
    argv = [*tool(name), *args]
    if not tty:
        p = subprocess.run(argv, cwd=cwd, env=env(), capture_output=True, text=True, timeout=GUARD_S, check=False)
        return Ran(p.returncode, p.stdout, p.stderr)
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # 24 rows, 100 columns, as a terminal
    proc = subprocess.Popen(argv, cwd=cwd, env=env(), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    chunks, deadline = [], time.monotonic() + GUARD_S
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        data = b""
        if ready:
            try:
                data = os.read(master, 65536)
            except OSError:  # EIO: every holder of the terminal's other end has closed it
                data = b""
        if data:
            chunks.append(data)
        elif proc.poll() is not None:
            break
    out = proc.stdout.read().decode()
    proc.wait(timeout=30)
    os.close(master)
    return Ran(proc.returncode, out, b"".join(chunks).decode(errors="replace"))


def has_bar(text: str) -> bool:
    """Whether a tqdm bar was drawn: carriage returns redraw it in place."""
    return "\r" in text
