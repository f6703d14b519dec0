"""Shared fixtures: every test gets its own rclpy Context, and every xdist worker its own DDS domain."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator

import pytest

# Discovery stays on loopback in every process the tests start (never multicast off this machine).
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def _worker_domain_id() -> int:
    """A distinct ROS_DOMAIN_ID per pytest-xdist worker (gw0 -> base, gw1 -> base+1, ...)."""
    base = int(os.environ.get("YOUBOT_TEST_DOMAIN_BASE", "40"))
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    return base + int(worker.removeprefix("gw") or 0)


os.environ["ROS_DOMAIN_ID"] = str(_worker_domain_id())


def _our_fast_dds_profile() -> None:
    """The tests' own participants (probes, operators, in-process graphs) take the Fast DDS profile every process of
    the product takes (youbot_ros.dds), unless the caller set one: they discover and are discovered as the graph's
    processes are. The processes the tests start inherit it; a launcher still writes its run's copy."""
    from youbot_ros.dds import ensure_profile

    ensure_profile()


_our_fast_dds_profile()


@pytest.fixture
def ros_context() -> Iterator["object"]:
    """An isolated, initialised rclpy Context, shut down after the test."""
    import rclpy
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=_worker_domain_id())
    try:
        yield context
    finally:
        if context.ok():
            rclpy.shutdown(context=context)


@pytest.fixture
def executor(ros_context) -> Iterator["object"]:
    """A SingleThreadedExecutor on the test's own Context; its nodes are destroyed afterwards."""
    from rclpy.executors import SingleThreadedExecutor

    exe = SingleThreadedExecutor(context=ros_context)
    try:
        yield exe
    finally:
        for node in list(exe.get_nodes()):
            exe.remove_node(node)
            node.destroy_node()
        exe.shutdown()


@pytest.fixture
def spin_until(executor) -> Callable[..., bool]:
    """``spin_until(predicate, timeout_s=5.0)``: spin the executor until predicate() holds."""
    import time

    def _spin(predicate: Callable[[], bool], timeout_s: float = 5.0) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            executor.spin_once(timeout_sec=0.01)
        return predicate()

    return _spin


@pytest.fixture(scope="session")
def shared_default_graph_run(tmp_path_factory) -> dict:
    """``tests.reliability.runs.default_graph_run`` once per session (per xdist worker), for every module that
    reads that run (tests/youbot_description/test_scene.py, tests/reliability/test_robot.py: the xdist group
    ``default_graph_run`` keeps them on one worker); read it only, copy what a test changes."""
    from tests.reliability.runs import default_graph_run

    return default_graph_run(tmp_path_factory.mktemp("default_graph_run"))



@pytest.fixture(scope="session")
def shared_default_launch(tmp_path_factory) -> dict:
    """One multi-process ``youbot-launch --out DIR`` of the shipped default task (the lift running), as ``make demo``
    runs it, once per session (per xdist worker) for the modules that read that run (tests/youbot_bringup/test_launcher.py,
    tests/youbot_bringup/test_replay_default_run.py; the xdist group ``default_launch`` keeps them on one worker): the finished
    process and its run directory. Read it only; a test that needs its own run starts one."""
    import subprocess
    import sys
    from pathlib import Path

    base = tmp_path_factory.mktemp("default_launch")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"])
    proc = subprocess.run([str(Path(sys.executable).with_name("youbot-launch")), "--out", str(base / "run")],
                          cwd=base, env=env, capture_output=True, text=True, timeout=300, check=False)
    return {"proc": proc, "out": base / "run"}

# --- how `make test` spreads the modules over its two workers --------------------------------------------------
#
# `make test` runs ``-n 2 --dist loadgroup --no-loadscope-reorder``: a work unit is an ``xdist_group`` and goes to
# one worker whole, and the units are handed out in collection order, one at a time, to whichever worker is free.
# Every test without a group of its own is put in its module's group (so a module's fixtures run once, as under
# ``--dist loadfile``); modules that share an expensive artifact through a session fixture name one group
# (tests/deploy: one colcon tree). The units are collected heaviest first (the greedy longest-first schedule),
# so that no worker is left alone with a long module at the end while the other idles.

#: Seconds of each heavy work unit (module or group) on one worker of a quiet 2-core machine, the heaviest first;
#: from ``--durations=0`` per module (a whole-suite run on main under load ~15, divided by 5, less what the shared
#: runs save). The rest follow in their collection order. Refresh it when a module's time changes a lot: a stale
#: figure only costs balance, never a test.
UNIT_COST_S = {
    "deploy_colcon_tree": 230,
    "tests/bench/test_bench_smoke.py": 158,
    "default_graph_run": 115,
    "tests/youbot_cell/test_cell_layouts.py": 110,
    "tests/youbot_physics/test_runs.py": 109,
    "tests/youbot_batch/test_cli_sim.py": 90,
    "tests/youbot_bringup/test_inprocess.py": 85,
    "tests/youbot_analysis/test_bad_input_and_compare.py": 84,
    "tests/youbot_cell/test_cell_graph.py": 69,
    "tests/distributed/test_two_hosts.py": 59,
    "tests/youbot_cell/test_cell_sim.py": 53,
    "tests/youbot_analysis/test_analyze.py": 47,
    "default_launch": 45,
    "tests/youbot_bringup/test_replay_short_run.py": 42,
    "tests/youbot_physics/test_faults.py": 39,
    "tests/distributed/test_split_launch.py": 34,
    "tests/youbot_core/test_gain_check.py": 31,
    "tests/youbot_cell/test_cell_graph_faults.py": 26,
    "tests/reliability/test_supervision.py": 22,
    "tests/cli/test_progress.py": 22,
    "tests/lift_hydraulics/test_lift_exhaustive.py": 20,
    "tests/bench/test_batch.py": 18,
    "tests/youbot_batch/test_capstone.py": 17,
    "tests/lift_hydraulics/test_lift_node.py": 17,
    "tests/youbot_analysis/test_bag_reading.py": 16,
    "tests/youbot_bag/test_bag_play.py": 16,
    "tests/cli/test_negative_numbers.py": 15,
    "tests/youbot_bringup/test_replay_bad_input.py": 14,
    "tests/lift_hydraulics/test_lift_scenarios.py": 13,
    "tests/youbot_core/test_servo_path.py": 13,
    "tests/youbot_core/test_kernel.py": 10,
}


def _unit(item: pytest.Item) -> str:
    marks = [m.args[0] if m.args else m.kwargs.get("name", "default") for m in item.iter_markers("xdist_group")]
    return "_".join(sorted(map(str, marks))) if marks else item.nodeid.split("::")[0]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Each test without an ``xdist_group`` joins its module's; the heaviest units first (see above)."""
    units = {}
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
        units[id(item)] = _unit(item)
    first_seen = {}
    for item in items:
        first_seen.setdefault(units[id(item)], len(first_seen))
    items.sort(key=lambda item: (-UNIT_COST_S.get(units[id(item)], 0), first_seen[units[id(item)]]))
