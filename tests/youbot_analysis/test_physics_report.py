"""youbot-analyze --physics: the bag's run replayed in MuJoCo, its verdict in report.md and on stdout."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path


def test_physics_adds_the_mujoco_verdict_to_the_report(default_bag, tmp_path):
    out = tmp_path / "analysis"
    ran = subprocess.run([str(Path(sys.executable).parent / "youbot-analyze"), str(default_bag), "--out", str(out),
                          "--no-animation", "--physics"], capture_output=True, text=True, timeout=600, check=False,
                         env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST"))
    assert ran.returncode == 0, ran.stdout + ran.stderr
    verdict = json.loads((out / "physics" / "physics.json").read_text(encoding="utf-8"))["verdict"]
    assert verdict["success"] and verdict["grasped"]
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Physics (MuJoCo)" in report and "PLACED: grasped" in report
    assert any(line.startswith("youbot-physics: PLACED") for line in ran.stdout.splitlines())
