"""Every node's real endpoints equal its declaration in the one declared graph (youbot_ros.topics and the
cell's layer), both ways: what it publishes, subscribes and serves, with the declared types and QoS.

Each node is started in-process on the test's own Context, with the shipped config it runs with (the
workcell's nodes with cell.yaml) and the parameters a lockstep launch gives it; a probe node reads the
ROS graph (rclpy's node-name queries) until the endpoints settle. The nodes on the /cmd_vel link also run
with ``link.cmd_vel_stamped: false`` (a plain Twist, for old consumers), which the declaration types too."""

from __future__ import annotations

import pytest
import rclpy

from youbot_bringup.graph import (CELL_NODE, CELL_VARIANTS, LOCKSTEP, NODES, RECORDER, NodeSpec, cmd_vel_nodes,
                                  node_parameters)
from youbot_core.sim_config import shipped_config
from youbot_ros import qos, topics
from youbot_ros.overrides import overrides_for

#: What rclpy gives every node (its log and parameter plumbing), not part of the graph's declarations.
ROS_PLUMBING = {"/rosout", "/parameter_events"}
PLUMBING_SERVICE_SUFFIXES = ("/describe_parameters", "/get_parameter_types", "/get_parameters", "/list_parameters",
                             "/set_parameters", "/set_parameters_atomically", "/get_type_description")

CELL_SPECS = {CELL_NODE.name: CELL_NODE, **CELL_VARIANTS}
CASES = [(spec, False, True) for spec in NODES]
CASES += [(CELL_SPECS.get(spec.name, spec), True, True) for spec in (*NODES, CELL_NODE)]
CASES += [(RECORDER, False, True), (RECORDER, True, True)]
CASES += [(spec, False, False) for spec in (*NODES, RECORDER) if spec.name in cmd_vel_nodes()]


def _type(msgtype: str) -> str:
    return msgtype  # the graph reports 'pkg/msg/Type', as declared


def start(spec: NodeSpec, cell: bool, ros_context, tmp_path, stamped: bool = True):
    config = shipped_config("cell" if cell else "default")
    params = node_parameters(spec, mode=LOCKSTEP, cell=cell, graph=[s.name for s in (*NODES, CELL_NODE)] if cell
                             else [s.name for s in NODES], stamped_cmd_vel=stamped)
    overrides = overrides_for(config, spec.name, params)
    cls = spec.load_class()
    if spec is RECORDER:
        # Alone, the launch's recorder would defer /joint_states until the awaited publishers come, at most
        # AWAIT_LIMIT_S (10 s): none come here. That wait is tests/youbot_bag/test_recorder.py's.
        overrides = [o for o in overrides if o.name != "await_publishers"]
        return cls(tmp_path / "bag", context=ros_context, parameter_overrides=overrides)
    return cls(context=ros_context, parameter_overrides=overrides)


def declared_sets(spec: NodeSpec, cell: bool, stamped: bool = True) -> tuple[dict, dict, dict]:
    io = spec.io(cell)
    pubs = {t.path: _type(t.type_on(stamped)) for t in io.publishes}
    subs = {t.path: _type(t.type_on(stamped)) for t in io.inputs(sim_time=spec.use_sim_time)}
    services = {s.path: s.srvtype for s in io.services}
    return pubs, subs, services


def real_sets(probe, name: str) -> tuple[dict, dict, dict]:
    def flat(pairs):
        return {topic: types[0] for topic, types in pairs}

    pubs = {t: ty for t, ty in flat(probe.get_publisher_names_and_types_by_node(name, "/")).items()
            if t not in ROS_PLUMBING}
    subs = {t: ty for t, ty in flat(probe.get_subscriber_names_and_types_by_node(name, "/")).items()
            if t not in ROS_PLUMBING}
    services = {s: ty for s, ty in flat(probe.get_service_names_and_types_by_node(name, "/")).items()
                if not s.startswith(f"/{name}/") or not s.endswith(PLUMBING_SERVICE_SUFFIXES)}
    return pubs, subs, services


@pytest.mark.parametrize("spec, cell, stamped", CASES,
                         ids=[f"{s.executable}{'-cell' if c else ''}{'' if st else '-twist'}" for s, c, st in CASES])
def test_a_nodes_real_endpoints_are_its_declared_ones(spec, cell, stamped, ros_context, executor, spin_until,
                                                      tmp_path) -> None:
    node = start(spec, cell, ros_context, tmp_path, stamped)
    executor.add_node(node)
    probe = rclpy.create_node("endpoint_probe", context=ros_context)
    executor.add_node(probe)
    want = declared_sets(spec, cell, stamped)
    spin_until(lambda: real_sets(probe, spec.name) == want, timeout_s=10.0)
    got = real_sets(probe, spec.name)
    for kind, w, g in zip(("publishes", "subscribes", "serves"), want, got):
        assert g == w, f"{spec.name} {kind}: only declared {sorted(set(w) - set(g))}, only real {sorted(set(g) - set(w))}"
    link = qos.LinkConfig()
    for info_of, found in ((probe.get_publishers_info_by_topic, spec.io(cell).publishes),
                           (probe.get_subscriptions_info_by_topic, spec.io(cell).subscribes)):
        for topic in found:
            mine = [i for i in info_of(topic.path) if i.node_name == spec.name]
            assert mine, f"{spec.name}: no endpoint info on {topic.path}"
            want_qos = qos.profile(spec.io(cell).qos_of(topic), link)
            # A use_sim_time node has a second /clock subscription of its own, its time source's (best effort).
            got = {(i.qos_profile.reliability, i.qos_profile.durability) for i in mine}
            assert (want_qos.reliability, want_qos.durability) in got, \
                f"{spec.name} on {topic.path}: {sorted((r.name, d.name) for r, d in got)}, declared " \
                f"{spec.io(cell).qos_of(topic)} " \
                f"({want_qos.reliability.name}/{want_qos.durability.name})"
