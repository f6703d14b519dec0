"""--realtime: the plant ticks on a wall timer, stamps wall time t_0 + k·dt, the recorder logs receive
times, and the analysis reports the tick period and each topic's latency from the recorded bag."""

from __future__ import annotations

import os

import numpy as np
import pytest

import rclpy  # noqa: E402,F401 - tests.required checks it imports

from youbot_analysis.cli import analyze  # noqa: E402
from youbot_bringup.graph import REALTIME, NODES  # noqa: E402
from youbot_core.cli_args import ExitCode
from youbot_bringup.inprocess import run_graph  # noqa: E402
from youbot_bringup.launcher import write_params  # noqa: E402
from youbot_core.outputs import read_xerr_ticks
from youbot_core.sim_config import SimConfig  # noqa: E402

from .bags import read_anyreader, stamp_ns  # noqa: E402
from .test_inprocess import short_task_config  # noqa: E402

ROBOT_NODES = [n for n in NODES if n.name != "lift_node"]


@pytest.fixture(scope="module")
def realtime_run(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("realtime")
    config = short_task_config(out / "short.yaml")
    params = write_params(config, out, k=None, mode=REALTIME, result_file=out / "result.json", nodes=ROBOT_NODES)
    code = run_graph(params, out / "bag", ROBOT_NODES, timeout_s=120.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    return {"code": code, "out": out, "bag": out / "bag", "cfg": SimConfig.from_file(config)}


def test_a_realtime_run_finishes_and_stamps_wall_time_on_the_nominal_schedule(realtime_run) -> None:
    assert realtime_run["code"] == ExitCode.OK
    msgs, _ = read_anyreader(realtime_run["bag"])
    stamps = [stamp_ns(m) for _, m in msgs["/joint_states"]]
    dt_ns = round(realtime_run["cfg"].dt * 1e9)
    assert stamps[0] > 10**18  # wall time (ns since 1970), not sim time from zero
    assert all(b - a == dt_ns for a, b in zip(stamps, stamps[1:]))  # t_0 + k·dt exactly


def test_the_analysis_of_a_realtime_bag_reports_tick_period_and_latency(realtime_run, tmp_path) -> None:
    summary, paths = analyze(realtime_run["bag"], tmp_path / "analysis")
    report = paths["report.md"].read_text(encoding="utf-8")
    assert "tick period (/clock receive times)" in report
    latency_rows = [line for line in report.splitlines() if line.startswith("| /joint_states | mean")]
    assert latency_rows, report
    assert "the latency of /reference/current is about a tick period less" in report  # why it is the smallest
    assert summary["steps"] == len(realtime_run["cfg"].plan().rows) - 1
    # X_err spans the whole run, one row per tick, a tick the controller missed a NaN row (issue 31): never cut.
    times, xerr = read_xerr_ticks(paths["xerr_ticks.csv"])
    assert xerr.shape == (summary["steps"], 6)
    assert times[-1] == pytest.approx((summary["steps"] - 1) * realtime_run["cfg"].dt)
    assert int(np.isnan(xerr).any(axis=1).sum()) == summary["xerr_missing_steps"]
    assert np.isfinite(xerr).all(axis=1).sum() > 0.5 * summary["steps"]


def test_in_realtime_each_reference_arrives_before_its_tick_and_the_state_after(realtime_run) -> None:
    """The trajectory sends t_{k+1}'s reference on the clock of t_k, which the plant publishes with the
    state of t_k: at the recorder a reference's latency (log time - stamp) is a period less than the
    state's, whatever the load adds to both; so on the median it is the smaller."""
    from youbot_analysis.bag import read_bag
    from youbot_analysis.signals import extract

    sig = extract(read_bag(realtime_run["bag"]))
    ahead, state = sig.latency_ns["/reference/current"], sig.latency_ns["/joint_states"]
    assert len(ahead) > 100 and np.median(ahead) < np.median(state), (np.median(ahead), np.median(state))
