"""Real runs for the physics check: youbot-sim in a subprocess, youbot-physics in a subprocess, files in tmp_path."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from youbot_core.sim_config import shipped_config

from tests.cli.conftest import BIN, GUARD_S, Ran


def run(name: str, *args: str, env: dict | None = None, cwd: Path | None = None) -> Ran:
    full = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", **(env or {}))
    p = subprocess.run([str(BIN / name), *args], capture_output=True, text=True, timeout=GUARD_S, env=full, cwd=cwd,
                       check=False)
    return Ran(p.returncode, p.stdout, p.stderr)


def sim(out: Path, *args: str) -> Path:
    ran = run("youbot-sim", "--out", str(out), "--quiet", *args)
    assert ran.code == 0, ran.stdout + ran.stderr
    return out


def physics(run_dir: Path, *args: str, env: dict | None = None) -> tuple[Ran, dict | None]:
    """youbot-physics on ``run_dir`` into run_dir/physics; (what it printed, physics.json or None)."""
    ran = run("youbot-physics", str(run_dir), *args, env=env)
    doc = run_dir / "physics" / "physics.json"
    return ran, json.loads(doc.read_text(encoding="utf-8")) if doc.is_file() else None


def copy_run(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("physics"))
    return dst


def rows(run_dir: Path) -> np.ndarray:
    return np.loadtxt(run_dir / "youbot_scene6.csv", delimiter=",")


def write_rows(run_dir: Path, values: np.ndarray) -> None:
    np.savetxt(run_dir / "youbot_scene6.csv", values, delimiter=",", fmt="%.17g")


@pytest.fixture(scope="session")
def default_dir(tmp_path_factory) -> Path:
    """youbot-sim's run directory of the shipped default task."""
    return sim(tmp_path_factory.mktemp("default") / "run", "--config", str(shipped_config("default")))
