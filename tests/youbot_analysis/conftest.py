"""Fixtures: real youbot_core.simulate runs, youbot-sim's files for them, and bags recorded from them."""

from __future__ import annotations

from pathlib import Path

import pytest

from youbot_batch.cli_sim import main as youbot_sim
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.simulate import simulate

from bagfixture import write_sim_bag

#: A short lift cycle that fits in the 20 s task: clamp at 1 s, raise 0.2 m, hold 2 s, lower, release.
LIFT = {"seq_hold_s": 2.0, "working_height_m": 0.2}


@pytest.fixture(scope="session")
def default_cfg() -> SimConfig:
    return SimConfig.from_file(shipped_config("default"))


@pytest.fixture(scope="session")
def default_run(default_cfg):
    return simulate(default_cfg)


@pytest.fixture(scope="session")
def sim_out(tmp_path_factory) -> Path:
    """youbot-sim's files for the default config."""
    out = tmp_path_factory.mktemp("sim")
    assert youbot_sim(["--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="session")
def default_bag(tmp_path_factory, default_cfg, default_run) -> Path:
    return write_sim_bag(tmp_path_factory.mktemp("bags") / "default", default_cfg, default_run)


@pytest.fixture(scope="session")
def lift_bag(tmp_path_factory, default_cfg, default_run) -> Path:
    return write_sim_bag(tmp_path_factory.mktemp("bags") / "lift", default_cfg, default_run, lift=LIFT)
