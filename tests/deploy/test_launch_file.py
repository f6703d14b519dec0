"""pick_and_place.launch.py builds the same graph as youbot-launch, from youbot_bringup.graph.

launch and launch_ros are not installable here (they come with a ROS 2 installation, not
from PyPI), so the launch file is compiled, then its ``generate_launch_description()`` runs
against the minimal stand-ins below, put into ``sys.modules`` for the duration of one test
only. ``ament_index_python`` is the real one, on a real (tiny) ament index in tmp_path holding the shipped
default.yaml (the launch reads the params file for the description nodes: a cell places the lift).
"""

from __future__ import annotations

import importlib.util
import py_compile
import shutil
import sys
import types
from pathlib import Path

import pytest

from youbot_bringup import launcher
from youbot_bringup.graph import LOCKSTEP, NODES, RECORDER, REALTIME, description_nodes, node_parameters

ROOT = Path(__file__).resolve().parents[2]
LAUNCH_FILE = ROOT / "ros2_ws" / "src" / "youbot_bringup" / "launch" / "pick_and_place.launch.py"


class StandIns:
    """Stand-ins for the few launch / launch_ros classes the launch file uses.

    They are stand-ins because launch_ros is not installable here: they only record what
    they are given, and LaunchConfiguration.perform() reads the declared defaults and the
    arguments passed on the (imagined) command line, which is what ``ros2 launch`` does.
    """

    def __init__(self, arguments: dict[str, str]) -> None:
        self.arguments = arguments

        class LaunchDescription:
            def __init__(self, entities):
                self.entities = list(entities)

        class DeclareLaunchArgument:
            def __init__(self, name, *, default_value=None, description=""):
                self.name, self.default_value, self.description = name, default_value, description

        class OpaqueFunction:
            def __init__(self, *, function):
                self.function = function

        class Shutdown:
            def __init__(self, *, reason=""):
                self.reason = reason

        class LaunchConfiguration:
            def __init__(self, name):
                self.name = name

            def perform(self, context):
                return context.launch_configurations[self.name]

        class Node:
            def __init__(self, *, package, executable, name, namespace="", arguments=(), parameters=(),
                         remappings=(), output="log", on_exit=None):
                self.package, self.executable, self.name, self.namespace = package, executable, name, namespace
                self.arguments, self.parameters, self.remappings = list(arguments), list(parameters), list(remappings)
                self.output, self.on_exit = output, on_exit

        self.classes = {c.__name__: c for c in (LaunchDescription, DeclareLaunchArgument, OpaqueFunction, Shutdown,
                                                 LaunchConfiguration, Node)}
        launch = types.ModuleType("launch")
        launch.LaunchDescription = LaunchDescription
        launch.actions = types.ModuleType("launch.actions")
        launch.actions.DeclareLaunchArgument = DeclareLaunchArgument
        launch.actions.OpaqueFunction = OpaqueFunction
        launch.actions.Shutdown = Shutdown
        launch.substitutions = types.ModuleType("launch.substitutions")
        launch.substitutions.LaunchConfiguration = LaunchConfiguration
        launch_ros = types.ModuleType("launch_ros")
        launch_ros.actions = types.ModuleType("launch_ros.actions")
        launch_ros.actions.Node = Node
        self.modules = {"launch": launch, "launch.actions": launch.actions, "launch.substitutions": launch.substitutions,
                        "launch_ros": launch_ros, "launch_ros.actions": launch_ros.actions}

    def run(self, description) -> tuple[dict[str, str], list]:
        """Declared arguments (defaults overridden by ``arguments``) and the actions, functions expanded."""
        configs = {e.name: e.default_value for e in description.entities
                   if isinstance(e, self.classes["DeclareLaunchArgument"])}
        configs.update(self.arguments)
        context = types.SimpleNamespace(launch_configurations=configs)
        actions = []
        for entity in description.entities:
            if isinstance(entity, self.classes["OpaqueFunction"]):
                actions.extend(entity.function(context))
            elif not isinstance(entity, self.classes["DeclareLaunchArgument"]):
                actions.append(entity)
        return configs, actions


def load_launch_module():
    spec = importlib.util.spec_from_file_location("pick_and_place_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def ament_index(tmp_path, monkeypatch) -> Path:
    """A real ament index holding youbot_core and its default.yaml, as an install prefix would."""
    from youbot_core.sim_config import shipped_config

    prefix = tmp_path / "prefix"
    (prefix / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (prefix / "share" / "ament_index" / "resource_index" / "packages" / "youbot_core").touch()
    (prefix / "share" / "youbot_core" / "config").mkdir(parents=True)
    shutil.copy(shipped_config("default"), prefix / "share" / "youbot_core" / "config" / "default.yaml")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    return prefix


def launch(monkeypatch, arguments: dict[str, str]):
    stand_ins = StandIns(arguments)
    for name, module in stand_ins.modules.items():
        monkeypatch.setitem(sys.modules, name, module)
    description = load_launch_module().generate_launch_description()
    configs, actions = stand_ins.run(description)
    return stand_ins, configs, actions


def launcher_nodes(tmp_path: Path, *argv: str) -> list:
    """The nodes youbot-launch starts, in its start order: the recorder, then the graph."""
    _, _, nodes = launcher.prepare(launcher.build_parser().parse_args(["--out", str(tmp_path / "launcher"), *argv]))
    return [RECORDER, *nodes]


def test_launch_file_compiles(tmp_path):
    py_compile.compile(str(LAUNCH_FILE), cfile=str(tmp_path / "launch.pyc"), doraise=True)


def test_launch_file_imports_without_launch_installed(monkeypatch):
    for name in ("launch", "launch.actions", "launch_ros", "launch_ros.actions"):
        monkeypatch.setitem(sys.modules, name, None)  # None in sys.modules makes the import fail
    module = load_launch_module()
    assert callable(module.generate_launch_description)


def graph_actions(actions: list) -> list:
    """The launch's own nodes, without the standard description nodes (tests/youbot_description checks those)."""
    return actions[: len(NODES) + 1]


def test_node_list_equals_the_launchers(tmp_path, monkeypatch, ament_index):
    _, _, actions = launch(monkeypatch, {"out": str(tmp_path / "run")})
    expected = [(s.package, s.executable, s.name) for s in launcher_nodes(tmp_path)]
    assert [(a.package, a.executable, a.name) for a in graph_actions(actions)] == expected
    assert len(actions) == len(NODES) + 1 + len(description_nodes())


def test_a_cell_params_file_starts_the_cell_graph_as_the_launcher_does(tmp_path, monkeypatch, ament_index):
    from youbot_bringup.graph import graph_specs
    from youbot_cell.config import CELL_CONFIG
    from youbot_core.sim_config import shipped_config

    cell_yaml = str(shipped_config(CELL_CONFIG))
    out = tmp_path / "run"
    _, _, actions = launch(monkeypatch, {"out": str(out), "params_file": cell_yaml})
    expected = [(s.package, s.executable, s.name) for s in launcher_nodes(tmp_path, "--config", cell_yaml)]
    graph = graph_specs(cell=True)
    assert [(a.package, a.executable, a.name) for a in actions[:len(graph)]] == expected
    assert "cell_node" in [name for *_, name in expected]
    by_name = {a.name: a for a in actions}
    assert by_name["plant_node"].parameters[1] == node_parameters(
        graph[-1], mode=LOCKSTEP, result_file=str(out / "result.json"), cell=True)
    assert by_name["plant_node"].parameters[1]["plant_node.min_subscribers"] == \
        node_parameters(graph[-1], mode=LOCKSTEP)["plant_node.min_subscribers"] + 1  # cell_node reads joint_states


def test_default_params_file_comes_from_the_ament_index(tmp_path, monkeypatch, ament_index):
    stand_ins, configs, actions = launch(monkeypatch, {"out": str(tmp_path / "run")})
    assert configs["params_file"] == str(ament_index / "share" / "youbot_core" / "config" / "default.yaml")
    for action in graph_actions(actions):
        params_file = action.parameters[0]
        assert isinstance(params_file, stand_ins.classes["LaunchConfiguration"]), action.name
        assert params_file.name == "params_file"


@pytest.mark.parametrize("realtime, mode", [("false", LOCKSTEP), ("true", REALTIME)])
def test_parameters_and_remappings_come_from_the_graph(tmp_path, monkeypatch, ament_index, realtime, mode):
    out = tmp_path / "run"
    _, _, actions = launch(monkeypatch, {"out": str(out), "realtime": realtime})
    by_name = {a.name: a for a in actions}
    for spec in (RECORDER, *NODES):
        action = by_name[spec.name]
        assert action.parameters[1] == node_parameters(spec, mode=mode, result_file=str(out / "result.json"),
                                                       graph=[s.name for s in (RECORDER, *NODES)])
        assert action.remappings == [tuple(r) for r in spec.remappings]
    assert by_name["plant_node"].parameters[1]["plant_node.realtime"] is (mode == REALTIME)


def test_recorder_writes_the_bag_into_the_run_directory(tmp_path, monkeypatch, ament_index):
    out = tmp_path / "run"
    _, _, actions = launch(monkeypatch, {"out": str(out)})
    recorder = next(a for a in actions if a.name == RECORDER.name)
    assert recorder.arguments == ["--out", str(out / "bag")]
    assert out.is_dir() and not (out / "bag").exists()  # the recorder itself refuses an existing bag
    assert all(a.arguments == [] for a in graph_actions(actions) if a is not recorder)


def test_required_nodes_end_the_launch_and_optional_ones_do_not(tmp_path, monkeypatch, ament_index):
    stand_ins, _, actions = launch(monkeypatch, {"out": str(tmp_path / "run")})
    required = {s.name: s.required for s in (RECORDER, *NODES)}
    assert not all(required.values())  # the lift is optional: both branches are exercised
    for action in graph_actions(actions):
        if required[action.name]:
            assert [type(a) for a in action.on_exit] == [stand_ins.classes["Shutdown"]], action.name
        else:
            assert action.on_exit is None, action.name


def test_bad_realtime_argument_is_refused(tmp_path, monkeypatch, ament_index):
    with pytest.raises(ValueError, match=r"realtime:='fast' must be true or false"):
        launch(monkeypatch, {"out": str(tmp_path / "run"), "realtime": "fast"})
