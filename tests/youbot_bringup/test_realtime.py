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


def deadline_statuses(bag) -> dict[str, dict[str, str]]:
    """The last published values of each node's deadline statuses in a bag's /diagnostics, by status name."""
    msgs, _ = read_anyreader(bag)
    last: dict[str, dict[str, str]] = {}
    for _, array in msgs["/diagnostics"]:
        for status in array.status:
            values = {kv.key: kv.value for kv in status.values}
            if values.get("kind") in ("tick_start", "command", "handling"):
                last[status.name] = values
    return last


def test_a_realtime_run_counts_its_deadlines_per_node_and_writes_them_at_the_end(realtime_run) -> None:
    """Every tick's start, every tick's command and every controller step are counted, once each: the
    plant's counts equal its ticks, the controller's its control steps; misses never exceed the count;
    the bag's last /diagnostics say what the result file says."""
    import json

    result = json.loads((realtime_run["out"] / "result.json").read_text(encoding="utf-8"))
    ticks = result["ticks"]
    found = deadline_statuses(realtime_run["bag"])
    assert set(found) == {"plant_node: tick_start", "plant_node: command", "controller_node: handling"}, found
    for name, values in found.items():
        count, misses = int(values["count"]), int(values["misses"])
        assert 0 <= misses <= count, (name, values)
        assert float(values["threshold_ms"]) > 0 and values["p50_ms"] != "nan", (name, values)
        assert float(values["p50_ms"]) <= float(values["p99_ms"]) <= float(values["max_ms"]) * 1.0001 + 1e-3
    for kind in ("tick_start", "command"):
        written = result["deadlines"][kind]
        assert int(written["count"]) == ticks, (kind, written, ticks)
        assert {k: found[f"plant_node: {kind}"][k] for k in written} == written
    # One handling a control step, and each step publishes one X_err: a tick the controller missed (its
    # state overtaken before its odometry came, on a loaded machine) is in neither.
    handled = int(found["controller_node: handling"]["count"])
    msgs, _ = read_anyreader(realtime_run["bag"])
    assert 0 < handled == len(msgs["/ee_error"]) <= ticks, (handled, len(msgs["/ee_error"]), ticks)


def test_a_starved_realtime_run_shows_deadline_misses_in_every_node(tmp_path) -> None:
    """A tick period far too short for any machine (k = 100: 0.1 ms, all nodes on one core's executor):
    the ticks start late and lose their commands, and the controller's handling overruns half a period.
    The run is stopped after a few seconds (the task would take minutes at that pace); the counts are
    published at the end all the same."""
    config = short_task_config(tmp_path / "short.yaml")
    params = write_params(config, tmp_path, k=100, mode=REALTIME, result_file=tmp_path / "result.json",
                          nodes=ROBOT_NODES)
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=4.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.FAILED  # stopped by the timeout: the plan is far from done
    found = deadline_statuses(tmp_path / "bag")
    for name in ("plant_node: tick_start", "plant_node: command", "controller_node: handling"):
        values = found[name]
        assert 0 < int(values["misses"]) <= int(values["count"]), (name, values)
    assert int(found["plant_node: tick_start"]["skipped_periods"]) > 0
