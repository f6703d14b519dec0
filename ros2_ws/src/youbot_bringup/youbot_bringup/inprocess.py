"""Run the whole graph in one process, on one executor: the same nodes, parameters and recorder.

Used by ``youbot-launch --in-process`` and by the tests. The plant starts as soon as the
plan and its joint_states subscribers are there, exactly as in a multi-process launch.
"""

from __future__ import annotations

import time
from youbot_core.cli_args import ExitCode
from collections.abc import Sequence
from pathlib import Path

import rclpy

from youbot_bag.recorder import Recorder, drain, lift_params_of
from youbot_bringup.graph import NodeSpec
from youbot_ros.diagnostics import NodeDiagnostics
from youbot_ros.main import make_executor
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
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = make_executor(context)
    built: list = []
    recorder = None
    try:
        if bag_dir is not None or foxglove is not None:
            recorder = Recorder(bag_dir, context=context, parameter_overrides=overrides_for(params, "recorder"),
                                lift_params=lift_params_of([params]), live=foxglove)
            executor.add_node(recorder)
        built = build_nodes(params, nodes, context)
        for node in built:
            executor.add_node(node)
        plant = next(n for n in built if n.get_name() == "plant_node")
        deadline = time.monotonic() + timeout_s
        while not plant.finished and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        for node in built:  # the running counts not yet published, as each node's run_node does at its end
            if isinstance(diagnostics := getattr(node, "diag", None), NodeDiagnostics):
                diagnostics.flush()
        if recorder is not None:
            drain(executor, recorder)
        return ExitCode.OK if plant.finished else ExitCode.FAILED
    finally:
        if recorder is not None:
            recorder.close()
        for node in [*built, *([recorder] if recorder else [])]:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.shutdown(context=context)
