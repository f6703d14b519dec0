"""The recorder's messages name the console script it was started as (setup.py's console_scripts): the user's
``youbot-record`` or the graph's ``recorder``, in its usage, its errors and its lines."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from youbot_bag.recorder import CONSOLE_SCRIPTS

from ..youbot_bringup.replay_helpers import ros_env

BIN = Path(sys.executable).parent


def test_the_names_are_the_console_scripts_of_the_recorders_main() -> None:
    from importlib.metadata import entry_points

    scripts = {ep.name for ep in entry_points(group="console_scripts") if ep.value == "youbot_bag.recorder:main"}
    assert scripts == set(CONSOLE_SCRIPTS)


@pytest.mark.parametrize("script", CONSOLE_SCRIPTS)
def test_usage_and_errors_name_the_script_it_was_started_as(tmp_path, script) -> None:
    usage = subprocess.run([str(BIN / script), "--help"], env=ros_env(), capture_output=True, text=True, timeout=60)
    assert usage.returncode == 0 and usage.stdout.startswith(f"usage: {script} "), usage.stdout
    (tmp_path / "bag").mkdir()
    refused = subprocess.run([str(BIN / script), "--out", str(tmp_path / "bag")], env=ros_env(), capture_output=True,
                             text=True, timeout=60)
    assert refused.returncode == 2
    assert refused.stderr.strip().splitlines() == [f"{script}: error: {str(tmp_path / 'bag')!r} already exists; "
                                                   "choose a new bag directory"]
