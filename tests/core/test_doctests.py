"""Every worked example in youbot_core's docstrings runs and gives the printed result."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import youbot_core

PACKAGE_DIR = Path(youbot_core.__file__).parent


def test_youbot_core_doctests_pass() -> None:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "--doctest-modules", str(PACKAGE_DIR), "-q", "-p", "no:cacheprovider",
         "-p", "no:xdist"],
        capture_output=True, text=True, timeout=120, env=env, cwd=PACKAGE_DIR.parent,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert " passed" in proc.stdout and "no tests ran" not in proc.stdout
