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
    reads that run (tests/description, tests/reliability); read it only, copy what a test changes."""
    from tests.reliability.runs import default_graph_run

    return default_graph_run(tmp_path_factory.mktemp("default_graph_run"))
