"""Declared parameters: every bad value is a ConfigError naming the parameter and what is allowed."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from youbot_core import ConfigError, SimConfig, shipped_config
from youbot_cell.config import CELL_CONFIG, CellSimConfig
from youbot_core.sim_config import SHIPPED_CONFIGS
from youbot_core.control import ControlConfig
from youbot_core.declared_params import from_mapping, node_params, read_params_file, to_mapping
from youbot_core.trajectory import TrajectoryOptions


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "params.yaml"
    path.write_text(text, encoding="utf-8")
    return path


# --- from_mapping -------------------------------------------------------------------------------


def test_unknown_key_names_it_and_lists_the_known_ones() -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(ControlConfig, {"kpp": 1.0}, prefix="control.")
    msg = str(info.value)
    assert msg.startswith("unknown parameter 'control.kpp': known parameters are ")
    assert "control.kp" in msg and "control.joint_lower" in msg


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"kp": "fast"}, "parameter 'control.kp' = 'fast' has the wrong type: must be a number"),
        ({"kp": True}, "parameter 'control.kp' = True has the wrong type: must be a number"),
        ({"k": 2.5}, "parameter 'control.k' = 2.5 has the wrong type: must be an integer"),
        ({"joint_limit_avoidance": 1}, "parameter 'control.joint_limit_avoidance' = 1 has the wrong type: "
                                       "must be true or false"),
        ({"joint_lower": 0.5}, "parameter 'control.joint_lower' = 0.5 has the wrong type: must be a list of numbers"),
    ],
)
def test_wrong_type_names_the_parameter(values: dict, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(ControlConfig, values, prefix="control.")
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"kp": -1.0}, "parameter 'control.kp' = -1.0 is out of range: must be >= 0.0 and <= 1000000000.0"),
        ({"k": 0}, "parameter 'control.k' = 0 is out of range: must be >= 1 and <= 100"),
        ({"k": 101}, "parameter 'control.k' = 101 is out of range: must be >= 1 and <= 100"),
        ({"pinv_tol": 1.0}, "parameter 'control.pinv_tol' = 1.0 is out of range: must be > 0.0 and < 1.0"),
        ({"kp": math.nan}, "parameter 'control.kp' = nan must be finite"),
    ],
)
def test_out_of_range_names_the_parameter_and_the_allowed_range(values: dict, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(ControlConfig, values, prefix="control.")
    assert str(info.value) == message


def test_wrong_length_list_names_the_parameter() -> None:
    with pytest.raises(ConfigError, match=r"^parameter 'control.joint_upper' has 4 values: must have exactly 5$"):
        from_mapping(ControlConfig, {"joint_upper": [1, 1, 1, 1]}, prefix="control.")


def test_list_element_is_checked_with_its_index() -> None:
    with pytest.raises(ConfigError, match=r"parameter 'control.joint_upper\[2\]' = 'x' has the wrong type"):
        from_mapping(ControlConfig, {"joint_upper": [1, 1, "x", 1, 1]}, prefix="control.")


def test_choice_not_allowed_lists_the_choices() -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(TrajectoryOptions, {"scaling": "linear"}, prefix="trajectory.")
    assert str(info.value) == (
        "parameter 'trajectory.scaling' = 'linear' is not allowed: must be one of ['cubic', 'quintic']"
    )


def test_cross_check_lower_below_upper_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match=r"'control.joint_lower\[2\]' = 0.0 must be below 'control.joint_upper\[2\]'"):
        from_mapping(ControlConfig, {"joint_lower": [-1, -1, 0.0, -1, -1], "joint_upper": [1, 1, -0.2, 1, 1]})


def test_from_mapping_round_trips_through_to_mapping() -> None:
    cfg = from_mapping(ControlConfig, {"kp": 3.0, "k": 4, "joint_upper": [2, 1, -0.3, -0.3, 2]})
    assert from_mapping(ControlConfig, to_mapping(cfg)) == cfg
    assert cfg.joint_upper == (2.0, 1.0, -0.3, -0.3, 2.0)


# --- params files ---------------------------------------------------------------------------------


def test_malformed_yaml_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, "/**:\n  ros__parameters:\n    control:\n      kp: [1.0\n      ki: 2\n")
    with pytest.raises(ConfigError) as info:
        read_params_file(path)
    msg = str(info.value)
    assert str(path) in msg and "is not valid YAML at line" in msg


def test_malformed_yaml_line_number_is_right(tmp_path: Path) -> None:
    # A tab indentation on line 3 is a scanner error there.
    path = write(tmp_path, "/**:\n  ros__parameters:\n\tcontrol: 1\n")
    with pytest.raises(ConfigError, match=r"is not valid YAML at line 3"):
        read_params_file(path)


def test_missing_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"cannot read parameter file .*nope.yaml"):
        read_params_file(tmp_path / "nope.yaml")


def test_section_without_ros_parameters_is_rejected(tmp_path: Path) -> None:
    path = write(tmp_path, "/**:\n  control:\n    kp: 1.0\n")
    with pytest.raises(ConfigError, match=r"section '/\*\*' must contain exactly one key 'ros__parameters'"):
        read_params_file(path)


def test_top_level_not_a_mapping_is_rejected(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="must map node names to 'ros__parameters'"):
        read_params_file(write(tmp_path, "- 1\n- 2\n"))


def test_nested_namespaces_are_flattened(tmp_path: Path) -> None:
    path = write(tmp_path, "/**:\n  ros__parameters:\n    control:\n      kp: 1.5\n"
                           "    plant:\n      max_arm_speed: 3\n")
    assert read_params_file(path) == {"/**": {"control.kp": 1.5, "plant.max_arm_speed": 3}}


def test_node_section_overlays_the_all_nodes_section() -> None:
    nodes = {"/**": {"a": 1, "b": 2}, "lift_node": {"b": 3}, "/other": {"a": 9}}
    assert node_params(nodes, "lift_node") == {"a": 1, "b": 3}
    assert node_params(nodes, "other") == {"a": 9, "b": 2}


def test_node_params_reads_every_section_rclpy_gives_the_node_in_file_order() -> None:
    """rclpy (7.1.6, checked with Node('lift_node') and --params-file) applies every section that names the node,
    ``/**``, ``name``, ``/name`` and ``/**/name``, in the file's order, a later one over an earlier one."""
    assert node_params({"/**": {"a": 1, "b": 2}, "/**/lift_node": {"b": 3}}, "lift_node") == {"a": 1, "b": 3}
    assert node_params({"lift_node": {"a": 1}, "/lift_node": {"a": 1, "b": 2}}, "lift_node") == {"a": 1, "b": 2}
    assert node_params({"/**/other": {"a": 1}, "/**/lift_node/x": {"a": 2}}, "lift_node") == {}


@pytest.mark.parametrize(
    ("nodes", "message"),
    [
        ({"lift_node": {"b": 1}, "/lift_node": {"b": 2}}, "'b' is given twice for node lift_node: 1 in section "
                                                          "lift_node, 2 in /lift_node"),
        ({"/**/lift_node": {"b": 1.0}, "lift_node": {"b": 1}}, "1.0 in section /\\*\\*/lift_node, 1 in lift_node"),
        # /** after the node's own section would override it in rclpy: refused, not taken either way
        ({"lift_node": {"b": 1}, "/**": {"b": 2}}, "1 in section lift_node, 2 in /\\*\\*"),
    ],
)
def test_node_params_refuses_a_parameter_given_two_values(nodes, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        node_params(nodes, "lift_node")


def test_a_merge_key_in_a_params_file_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "/**:\n  ros__parameters: &base\n    a: 1\nlift_node:\n  ros__parameters:\n"
                           "    <<: *base\n    a: 2\n")
    with pytest.raises(ConfigError, match="line 6: a merge key '<<' is not taken in a parameter file"):
        read_params_file(path)


# --- SimConfig ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", (*SHIPPED_CONFIGS, CELL_CONFIG))
def test_each_shipped_config_loads(name: str) -> None:
    path = shipped_config(name)
    assert path.is_file()
    cfg = CellSimConfig.from_file(path)  # the layer-aware reader: youbot-sim's and youbot-launch's
    assert isinstance(cfg, SimConfig)
    assert cfg.cell.enabled is (name == CELL_CONFIG)
    # Every parameter is spelled out in the shipped files: the file and the declared defaults
    # agree on which names exist (a robot-only config leaves the cell group out: the cell is off).
    names = set(CellSimConfig().to_flat())
    if name != CELL_CONFIG:
        names = set(SimConfig().to_flat())
        assert SimConfig.from_file(path).to_flat() == {n: v for n, v in cfg.to_flat().items() if n in names}
    assert set(read_params_file(path)["/**"]) == names


def test_the_robot_only_config_refuses_a_layer_switched_on_and_leaves_one_switched_off(tmp_path: Path) -> None:
    """youbot_core's SimConfig knows no cell: a file that switches the cell on is refused in one line naming the
    switch (the run would not be what the file says), one that switches it off is the robot's task, and a
    group it does not know without a switch is an unknown parameter, as a typo is."""
    with pytest.raises(ConfigError, match=r"^parameter 'cell.enabled' = true switches on the cell layer, which a "
                                          r"robot-only config does not run: read the file with the layer's tools "
                                          r"\(youbot-sim, youbot-launch\)$"):
        SimConfig.from_file(shipped_config(CELL_CONFIG))
    off = CellSimConfig.from_file(shipped_config(CELL_CONFIG)).override("cell", enabled=False)
    robot = SimConfig.from_flat(off.to_flat())
    assert robot.to_flat() == {n: v for n, v in off.to_flat().items() if not n.startswith("cell.")}
    assert off.layer_on() is None and robot.layer_on() is None
    with pytest.raises(ConfigError, match=r"^unknown parameter 'cell.zone_radius_m': parameters are grouped as "
                                          r"task.\*, trajectory.\*, control.\*, plant.\*$"):
        SimConfig.from_flat({"cell.zone_radius_m": 0.5})
    with pytest.raises(ConfigError, match=r"^unknown parameter 'contrl.kp'"):  # a misspelt group is no layer
        SimConfig.from_flat({"contrl.kp": 1.0})
    with pytest.raises(ConfigError, match=r"^unknown parameter 'contrl.kp'"):  # nor to the cell's reader
        CellSimConfig.from_flat({"cell.enabled": False, "contrl.kp": 1.0})


def test_shipped_configs_differ_where_their_comments_say() -> None:
    default, overshoot, newtask = (SimConfig.from_file(shipped_config(n)) for n in ("default", "overshoot", "newtask"))
    assert default.control.ki == 0.0 and overshoot.control.ki > 0.0
    assert overshoot.task == default.task
    assert newtask.task.cube_initial != default.task.cube_initial and newtask.control == default.control


def test_default_file_matches_the_declared_defaults() -> None:
    # The shipped default.yaml is the capstone's best run; the dataclass defaults are the same run.
    assert SimConfig.from_file(shipped_config("default")) == SimConfig()


def test_unknown_group_is_rejected() -> None:
    with pytest.raises(ConfigError, match=r"unknown parameter 'contro.kp': parameters are grouped as task\.\*"):
        SimConfig.from_flat({"contro.kp": 1.0})


def test_bad_value_in_a_file_names_the_dotted_parameter(tmp_path: Path) -> None:
    path = write(tmp_path, "/**:\n  ros__parameters:\n    control:\n      kp: -2.0\n")
    with pytest.raises(ConfigError, match=r"^parameter 'control.kp' = -2.0 is out of range: must be >= 0.0 and <= 1000000000.0$"):
        SimConfig.from_file(path)


def test_override_is_validated_like_a_file() -> None:
    cfg = SimConfig().override("control", kp=5.0)
    assert cfg.control.kp == 5.0
    with pytest.raises(ConfigError, match=r"parameter 'control.k' = 0 is out of range"):
        cfg.override("control", k=0)


def test_bad_task_reference_is_rejected_as_a_config_error(tmp_path: Path) -> None:
    # reference_initial must be an SE(3) row; a scaled rotation is not.
    path = write(tmp_path, "/**:\n  ros__parameters:\n    task:\n"
                           "      reference_initial: [2, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0.5]\n")
    with pytest.raises(ConfigError, match=r"task.reference_initial is not in SE\(3\)"):
        SimConfig.from_file(path)


def test_a_parameter_name_that_is_not_a_string_is_refused() -> None:
    """YAML gives ``{1: 2, a: 3}`` an integer key; it is refused by name, not a TypeError from sorting the names."""
    with pytest.raises(ConfigError, match=r"^parameter name 1 \(int\) is not a string: known parameters are "):
        from_mapping(ControlConfig, {1: 2, "a": 3})


def test_a_node_section_may_repeat_a_robot_group_value_or_set_its_own_parameters(tmp_path: Path) -> None:
    """The robot's groups are read from '/**' (attack 8, F2): a node's own section that gives the same value, or
    parameters of the node's own (plant_node's command timeout), is fine; another value is refused."""
    import yaml

    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    kp = doc["/**"]["ros__parameters"]["control"]["kp"]
    doc["controller_node"] = {"ros__parameters": {"control": {"kp": kp}}}
    doc["plant_node"] = {"ros__parameters": {"plant_node": {"command_timeout_s": 0.2}}}
    path = tmp_path / "same.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert SimConfig.from_file(path) == SimConfig.from_file(shipped_config("default"))
    doc["/**/plant_node"] = {"ros__parameters": {"plant": {"max_wheel_speed": 5.0}}}
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"section '/\*\*/plant_node' sets plant.max_wheel_speed = 5.0, but the "
                                          r"'plant' group is read from '/\*\*'"):
        SimConfig.from_file(path)
