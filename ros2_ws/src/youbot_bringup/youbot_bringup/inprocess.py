"""Run the whole graph in one process, on one executor: the same nodes, parameters and recorder.

Used by ``youbot-launch --in-process`` and by the tests. The plant starts as soon as the
plan and its joint_states subscribers are there, exactly as in a multi-process launch.

The executor is ``YOUBOT_EXECUTOR``'s (youbot_ros.main.make_executor): one events executor for every
node by default; ``per-node`` gives each node an events executor of its own, spun in a thread of its
own (B3 measures both, and rclpy's multi-threaded executor).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from pathlib import Path

import rclpy

from youbot_bag.recorder import Recorder, drain, lift_params_of
from youbot_bringup.graph import NodeSpec
from youbot_core.cli_args import ExitCode
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.dds import ensure_profile
from youbot_ros.main import executor_kind, make_executor
from youbot_ros.overrides import overrides_for


def build_nodes(params: Path, nodes: Sequence[NodeSpec], context: rclpy.context.Context) -> list:
    """Instantiate every node of ``nodes`` with its parameters from ``params``."""
    built = []
    for spec in nodes:
        overrides = overrides_for(params, spec.name)
        built.append(spec.load_class()(context=context, parameter_overrides=overrides))
    return built


def run_graph(params: Path, bag_dir: Path | None, nodes: Sequence[NodeSpec], *, timeout_s: float = 600.0,
              domain_id: int | None = None, foxglove: str | None = None) -> int:
    """Run until the plant finishes; record into ``bag_dir`` (None: no recording, and ``params`` must
    have been written with ``recording=False`` so the plant does not wait for a recorder) and serve it live
    at ``foxglove`` (``[HOST:]PORT``). Returns an exit code."""
    per_node = executor_kind() == "per-node"
    context = rclpy.context.Context()
    ensure_profile()  # Fast DDS: peers found and lost samples repaired in 0.1 s (youbot_ros.dds)
    rclpy.init(context=context, domain_id=domain_id)
    executor = make_executor(context)
    built: list = []
    recorder = None
    spinners: list[_Spinner] = []
    try:
        if bag_dir is not None or foxglove is not None:
            recorder = Recorder(bag_dir, context=context, parameter_overrides=overrides_for(params, "recorder"),
                                lift_params=lift_params_of([params]), live=foxglove)
            if not per_node:
                executor.add_node(recorder)
        built = build_nodes(params, nodes, context)
        plant = next(n for n in built if n.get_name() == "plant_node")
        deadline = time.monotonic() + timeout_s
        if per_node:
            spinners = [_Spinner(node, context) for node in ([recorder] if recorder else []) + built]
            while not plant.finished and time.monotonic() < deadline and all(s.alive() for s in spinners):
                time.sleep(0.05)
            for spinner in spinners:
                spinner.stop()  # the recorder drains on the main thread's executor below
            for spinner in spinners:
                spinner.raise_error()
        else:
            for node in built:
                executor.add_node(node)
            while not plant.finished and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.1)
        if per_node:
            for node in [*([recorder] if recorder else []), *built]:
                executor.add_node(node)
        if recorder is not None:
            drain(executor, recorder)  # what the nodes still do with the last tick's messages, recorded
        for node in built:  # then the running counts not yet published, as each node's run_node does at its end
            if isinstance(diagnostics := getattr(node, "diag", None), NodeDiagnostics):
                diagnostics.flush()
        if recorder is not None:
            drain(executor, recorder)
        return ExitCode.OK if plant.finished else ExitCode.FAILED
    finally:
        for spinner in spinners:
            spinner.stop()
        if recorder is not None:
            recorder.close()
        for node in [*built, *([recorder] if recorder else [])]:
            if node in executor.get_nodes():
                executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.shutdown(context=context)


class _Spinner:
    """``YOUBOT_EXECUTOR=per-node``: one node on an events executor of its own, spun in a thread of its own."""

    def __init__(self, node, context: rclpy.context.Context) -> None:
        from rclpy.experimental import EventsExecutor

        self.node = node
        self.executor = EventsExecutor(context=context)
        self.executor.add_node(node)
        self.stopping = threading.Event()
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._spin, name=f"spin {node.get_name()}", daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        try:
            while not self.stopping.is_set() and self.node.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except BaseException as exc:
            self.error = exc

    def alive(self) -> bool:
        return self.error is None

    def stop(self) -> None:
        """Stop spinning and hand the node back (idempotent)."""
        if self.thread.is_alive():
            self.stopping.set()
            self.thread.join()
        if self.node in self.executor.get_nodes():
            self.executor.remove_node(self.node)
            self.executor.shutdown()

    def raise_error(self) -> None:
        if self.error is not None:
            raise self.error
