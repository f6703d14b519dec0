"""In a workcell the lift stands where the cell puts it, with the cell's platform: in its URDF, in the
bag's scene (/tf_static, /lift/robot_description, /scene/markers) and for the launch's description nodes.

Every expectation is derived here from the cell's parameters: the station is ``cell.lift_xy``; the
platform is a square of side ``2 * platform_half_size_m`` whose top (the ``lift_platform`` frame,
composed from the URDF's joint origins) is ``platform_height_at_home_m`` above the floor at home and
``platform_height_m(x1)`` at stroke x1; the zone marker is a disc of ``zone_radius_m`` about
``lift_xy`` on the floor. Two cells are used, the shipped one and one moved elsewhere with another
platform, so nothing here holds for the shipped numbers only. The bag is a real MCAP written with
rosbags' Writer: a few ticks of the recorder's scene inputs, then the scene the recorder adds at
close (``write_scene``), read back by both readers.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.node import CLAMP_JOINT_NAME, JOINT_NAME
from youbot_bag import scene
from youbot_cell.cell_plan import cell_task
from youbot_cell.config import CellConfig
from youbot_cell.config import CellSimConfig
from youbot_core.sim_config import shipped_config
from youbot_core.task import CUBE_SIZE
from youbot_description import generate
from youbot_description import scene as description
from youbot_description.urdf import parse_urdf
from youbot_ros import topics

from tests.youbot_analysis.bagfixture import JOINTS, TS, T, header, joint_state, odometry, pose

from .conftest import bag_messages
from .test_scene import chain, tf_tables

TOL = 1e-9
SHIPPED_CELL = CellSimConfig.from_file(shipped_config("cell"))
#: The lift moved (and its platform, zone and heights changed), the goal moved onto the new platform.
MOVED_CELL = SHIPPED_CELL.override("cell", lift_xy=[0.8, -1.4], platform_half_size_m=0.25, zone_radius_m=0.5,
                                   platform_height_at_home_m=0.08, working_height_m=0.12).override(
    "task", cube_goal=[0.85, -1.35, 0.3])
#: A platform so low at home that the floor frame is thinned to half of it (the other branch of lift_drawing).
LOW_CELL = SHIPPED_CELL.override("cell", platform_height_at_home_m=0.012)
CELLS = {"shipped": SHIPPED_CELL, "moved": MOVED_CELL}


def boxes(urdf: str) -> dict[str, list[tuple[tuple[float, ...], tuple[float, ...]]]]:
    """link -> [(box size, its origin xyz)] of a URDF's box visuals (m)."""
    out = {}
    for link in ET.fromstring(urdf).findall("link"):
        out[link.get("name")] = [(tuple(float(v) for v in visual.find("geometry/box").get("size").split()),
                                  tuple(float(v) for v in visual.find("origin").get("xyz").split()))
                                 for visual in link.findall("visual") if visual.find("geometry/box") is not None]
    return out


def joint_limits(urdf: str) -> dict[str, dict[str, str]]:
    return {j.get("name"): dict(j.find("limit").attrib) for j in ET.fromstring(urdf).findall("joint")}


# --- where the lift stands, and its URDF ------------------------------------------------------------

def test_outside_a_cell_the_lift_is_the_shipped_one_at_its_station():
    off = CellConfig()  # cell.enabled false: what every robot-only config carries
    assert description.lift_station() == description.lift_station(off) == description.LIFT_STATION
    assert generate.lift_urdf(cell=off) == generate.lift_urdf() == description.urdf_text("lift")
    assert description.lift_urdf_text(off) == description.urdf_text("lift")
    assert description.lift_robot(off) is description.robot("lift")


@pytest.mark.parametrize("name", sorted(CELLS))
def test_in_a_cell_the_lift_stands_on_the_cells_axis(name):
    cell = CELLS[name].cell
    assert description.lift_station(cell) == (cell.lift_xy[0], cell.lift_xy[1], 0.0)
    assert description.lift_station_quaternion(cell) == (0.0, 0.0, 0.0, 1.0)


@pytest.mark.parametrize("cfg", [SHIPPED_CELL, MOVED_CELL, LOW_CELL], ids=["shipped", "moved", "low"])
def test_the_cells_lift_urdf_has_the_cells_platform_on_its_floor_frame(cfg):
    cell = cfg.cell
    urdf = description.lift_urdf_text(cell)
    lift = parse_urdf(urdf)
    side, home = 2 * cell.platform_half_size_m, cell.platform_height_at_home_m
    ((frame, frame_at),) = boxes(urdf)["lift_base"]
    ((platform, platform_at),) = boxes(urdf)["lift_platform"]
    # The platform frame at home, composed from the joint origins: the cell's home height.
    poses = lift.link_poses({JOINT_NAME: [0.0], CLAMP_JOINT_NAME: [0.0]})
    np.testing.assert_allclose(poses["lift_platform"][0][:3, 3], [0.0, 0.0, home], atol=TOL)
    assert platform[:2] == pytest.approx((side, side))
    # The platform's box hangs from its top face and rests on the floor frame, which lies on the floor.
    assert platform_at[2] + platform[2] / 2 == pytest.approx(0.0, abs=TOL)
    assert home - platform[2] == pytest.approx(frame[2], abs=TOL)
    assert frame_at[2] - frame[2] / 2 == pytest.approx(0.0, abs=TOL)
    assert frame[2] == pytest.approx(min(generate.LIFT_FRAME_SIZE[2], home / 2), abs=TOL)  # thin, and never all of it
    assert all(f > p for f, p in zip(frame[:2], platform[:2]))
    # The jaws are on the platform's x edges, open by the clamp travel about its middle.
    travel = LiftParams().clamp_travel_m
    for i in range(1, 5):
        jaw = (np.linalg.inv(poses["lift_platform"][0]) @ poses[f"lift_clamp_{i}"][0])[:3, 3]
        assert abs(jaw[0]) == pytest.approx(cell.platform_half_size_m, abs=TOL)
        assert (abs(jaw[1]), jaw[2]) == pytest.approx((travel, 0.0), abs=TOL)


def test_the_cells_lift_moves_like_the_shipped_one():
    """Same joints, axes, limits and mimics: /lift/joint_states drives either the same way."""
    cell, shipped = description.lift_urdf_text(MOVED_CELL.cell), description.urdf_text("lift")
    assert cell != shipped

    def motion(urdf):
        return [(j.name, j.type, j.parent, j.child, j.axis, j.lower, j.upper, j.mimic)
                for j in parse_urdf(urdf).joints]

    assert motion(cell) == motion(shipped)
    assert joint_limits(cell) == joint_limits(shipped)


# --- the scene of a cell bag ------------------------------------------------------------------------

#: The lift's (x1 m, clamp travel m) at the ticks of the bag: home and open, half way and clamped, at working height.
def lift_samples(cfg: CellSimConfig) -> list[tuple[float, float]]:
    travel = LiftParams().clamp_travel_m
    return [(0.0, 0.0), (cfg.cell.working_height_m / 2, travel), (cfg.cell.working_height_m, travel)]


START_NS = 1_000_000_000
TICK_NS = 10_000_000


def published_config(cfg: CellSimConfig) -> CellSimConfig:
    """What the plant publishes on /task/config: in a cell, the task with its goal on the platform."""
    return CellSimConfig(task=cell_task(cfg.task, cfg.cell), trajectory=cfg.trajectory, control=cfg.control,
                     plant=cfg.plant, cell=cfg.cell) if cfg.cell.enabled else cfg


def write_scene_bag(path: Path, cfg: CellSimConfig) -> Path:
    """A bag of three ticks of the scene's inputs, closed as the recorder closes it: with the scene added."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    q = cfg.task.initial_robot_config()
    cube = cfg.task.tsc_initial()
    msgs = [(scene.TASK_CONFIG, START_NS, T["std_msgs/msg/String"](data=json.dumps(published_config(cfg).to_flat())))]
    for k, (x1, clamp) in enumerate(lift_samples(cfg)):
        ns = START_NS + k * TICK_NS
        msgs += [(scene.JOINT_STATES, ns, joint_state(ns, JOINTS, [*q[3:12], 0.0])),
                 (scene.GROUND_TRUTH, ns, odometry(ns, q[:3])),
                 (scene.CUBE_POSE, ns, T["geometry_msgs/msg/PoseStamped"](header=header(ns, "odom"), pose=pose(cube))),
                 (scene.LIFT_JOINT_STATES, ns, joint_state(ns, [JOINT_NAME, CLAMP_JOINT_NAME], [x1, clamp]))]
    raws = [(topic, ns, bytes(TS.serialize_cdr(msg, msg.__msgtype__))) for topic, ns, msg in msgs]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        types = {topic: msg.__msgtype__ for topic, _, msg in msgs}
        conns = {topic: writer.add_connection(topic, msgtype, typestore=TS) for topic, msgtype in types.items()}
        for topic, ns, raw in raws:
            writer.write(conns[topic], ns, raw)
        scene.write_scene(writer, scene.SceneInputs.of(raws), TS)
    return path


@pytest.fixture(scope="module", params=[(name, reader) for name in ("shipped", "moved", "robot-only")
                                        for reader in ("anyreader", "mcap")], ids=lambda p: "-".join(p))
def run(request, tmp_path_factory):
    name, reader = request.param
    cfg = CELLS.get(name) or CellSimConfig.from_file(shipped_config("default"))
    bag = write_scene_bag(tmp_path_factory.mktemp("scene") / "bag", cfg)
    msgs, _ = bag_messages(bag, reader)
    return cfg, msgs


def test_the_lift_description_is_the_cells_lift(run):
    cfg, msgs = run
    ((_, urdf),) = msgs[scene.LIFT_DESCRIPTION]
    ((platform, _),) = boxes(urdf.data)["lift_platform"]
    if cfg.cell.enabled:
        assert urdf.data == description.lift_urdf_text(cfg.cell)
        assert platform[:2] == pytest.approx((2 * cfg.cell.platform_half_size_m,) * 2)
    else:
        assert urdf.data == description.urdf_text("lift")
        assert platform == generate.LIFT_PLATFORM_SIZE


def test_the_platform_is_where_the_cell_puts_it_at_every_lift_state(run):
    """odom -> lift_base (/tf_static) -> lift_platform (/tf): over lift_xy at platform_height_m(x1)."""
    cfg, msgs = run
    static, stamped = tf_tables(msgs)
    assert static[description.LIFT_ROOT][0] == topics.ODOM_FRAME
    lift = [table for _, table in stamped if "lift_platform" in table]
    samples = lift_samples(cfg)
    assert len(lift) == len(samples)
    for table, (x1, _) in zip(lift, samples):
        T_platform = chain("lift_platform", topics.ODOM_FRAME, table, static)
        if cfg.cell.enabled:
            expected = [cfg.cell.lift_xy[0], cfg.cell.lift_xy[1], cfg.cell.platform_height_m(x1)]
        else:
            x, y, _ = description.LIFT_STATION
            expected = [x, y, generate.LIFT_FRAME_SIZE[2] + generate.LIFT_PLATFORM_SIZE[2] + x1]
        np.testing.assert_allclose(T_platform[:3, 3], expected, atol=TOL)
        np.testing.assert_allclose(T_platform[:3, :3], np.eye(3), atol=TOL)


def test_the_markers_show_the_cells_zone_and_no_workpiece(run):
    cfg, msgs = run
    ((_, array),) = msgs[scene.MARKERS]
    by_ns = {m.ns: m for m in array.markers}
    if not cfg.cell.enabled:
        assert set(by_ns) == {"cube", "cube_start", "cube_goal", "workpiece"}
        return
    assert set(by_ns) == {"cube", "cube_start", "cube_goal", "lift_zone"}
    zone = by_ns["lift_zone"]
    assert (zone.header.frame_id, zone.type, zone.frame_locked) == (topics.ODOM_FRAME, 3, False)  # 3: CYLINDER
    r, thickness = cfg.cell.zone_radius_m, scene.ZONE_MARKER_THICKNESS
    assert (zone.scale.x, zone.scale.y, zone.scale.z) == pytest.approx((2 * r, 2 * r, thickness))
    p = zone.pose.position
    assert (p.x, p.y, p.z - thickness / 2) == pytest.approx((*cfg.cell.lift_xy, 0.0))  # its base on the floor
    assert 0.0 < zone.color.a < 1.0


def test_the_goal_marker_sits_on_the_platform_at_working_height(run):
    """In a cell the goal's underside is the platform's top at x1 = working height (the last lift state)."""
    cfg, msgs = run
    ((_, array),) = msgs[scene.MARKERS]
    goal = next(m for m in array.markers if m.ns == "cube_goal").pose
    gx, gy, gyaw = cfg.task.cube_goal
    assert (goal.position.x, goal.position.y) == pytest.approx((gx, gy))
    assert 2 * math.atan2(goal.orientation.z, goal.orientation.w) == pytest.approx(gyaw)
    if not cfg.cell.enabled:
        assert goal.position.z == pytest.approx(CUBE_SIZE / 2)
        return
    assert cfg.cell.on_platform(gx, gy)
    static, stamped = tf_tables(msgs)
    top = chain("lift_platform", topics.ODOM_FRAME, [t for _, t in stamped if "lift_platform" in t][-1], static)
    assert goal.position.z - CUBE_SIZE / 2 == pytest.approx(top[2, 3], abs=TOL)
    assert goal.position.z == pytest.approx(cfg.cell.goal_height_m(), abs=TOL)


def test_a_task_config_that_does_not_read_leaves_the_lift_at_its_station():
    """A bag whose /task/config is no CellSimConfig (here: an unknown parameter) gets the shipped scene, no goal."""
    store = TS
    flat = {**SHIPPED_CELL.to_flat(), "cell.no_such_parameter": 1}
    q = SHIPPED_CELL.task.initial_robot_config()
    items = [(scene.TASK_CONFIG, START_NS, T["std_msgs/msg/String"](data=json.dumps(flat))),
             (scene.JOINT_STATES, START_NS, joint_state(START_NS, JOINTS, [*q[3:12], 0.0])),
             (scene.LIFT_JOINT_STATES, START_NS, joint_state(START_NS, [JOINT_NAME, CLAMP_JOINT_NAME], [0.0, 0.0]))]
    inputs = scene.SceneInputs.of((t, ns, bytes(store.serialize_cdr(m, m.__msgtype__))) for t, ns, m in items)
    out = {item.topic: item.messages for item in scene.scene_topics(inputs, store)}
    ((_, raw),) = out[scene.LIFT_DESCRIPTION]
    assert store.deserialize_cdr(raw, "std_msgs/msg/String").data == description.urdf_text("lift")
    ((_, raw),) = out[scene.MARKERS]
    assert {m.ns for m in store.deserialize_cdr(raw, "visualization_msgs/msg/MarkerArray").markers} == {
        "cube", "workpiece"}
