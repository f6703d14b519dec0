"""The bag, the analysis and the launch packages import one way only: bringup -> analysis -> bag.

youbot_bag (recorder, reader, recovery, playback) imports nothing of youbot_analysis or
youbot_bringup, and youbot_analysis nothing of youbot_bringup, so recording and reading a bag need
neither the analysis nor the launcher. youbot_mujoco (the MuJoCo model, world and plant) sits just above
youbot_core and youbot_description: the plant node (youbot_sim), youbot-sim (youbot_batch) and the check
(youbot_physics) import it, and it imports none of them nor anything above, so the plant on MuJoCo closes no
cycle (youbot_sim -> youbot_physics -> youbot_analysis -> youbot_cell -> youbot_sim would be one); youbot_core
imports none of ours. The workcell is a layer on top (issue 28): the robot's nodes (youbot_traj,
youbot_control, youbot_sim, youbot_odom), the lift (lift_hydraulics), the declared graph (youbot_ros) and
the drawings (youbot_description) import nothing of youbot_cell, and youbot_core has no cell at all: no
module, class, group or attribute of it. Read with ``ast`` from every module, imports inside
functions included.
"""

from __future__ import annotations

import ast
import dataclasses

import pytest

from tests.deploy.test_package_xml import OURS, SRC, import_roots, sources

#: What youbot_mujoco may import of ours.
MUJOCO_BELOW = {"youbot_core", "youbot_description", "youbot_mujoco"}
#: The packages below the workcell's layer: they expose hooks that youbot_cell fills, and know nothing of it.
BELOW_THE_CELL = ("youbot_traj", "youbot_control", "youbot_sim", "youbot_odom", "lift_hydraulics", "youbot_ros",
                  "youbot_description")
NOT_IMPORTED = {"youbot_bag": {"youbot_analysis", "youbot_bringup"}, "youbot_analysis": {"youbot_bringup"},
                "youbot_mujoco": OURS - MUJOCO_BELOW, "youbot_core": OURS - {"youbot_core"},
                **{p: {"youbot_cell"} for p in BELOW_THE_CELL}}


@pytest.mark.parametrize("package", sorted(NOT_IMPORTED))
def test_a_lower_package_imports_nothing_of_the_packages_above_it(package: str) -> None:
    found = {f.relative_to(SRC).as_posix(): sorted(import_roots(f) & NOT_IMPORTED[package])
             for f in sources(SRC / package)}
    assert {f: roots for f, roots in found.items() if roots} == {}
    assert found, f"no module found in {package}"


def test_reading_and_analysing_a_bag_imports_no_rclpy(tmp_path) -> None:
    """The reader and the analysis decode with rosbags alone (youbot-analyze runs where no ROS is sourced)."""
    import subprocess
    import sys

    from tests.youbot_bringup.replay_helpers import write_tiny_bag

    bag = write_tiny_bag(tmp_path / "tiny")
    probe = ("import sys\nfrom youbot_bag.reader import open_bag\nfrom youbot_analysis.bag import read_bag\n"
             "import youbot_analysis.signals, youbot_analysis.report, youbot_analysis.compare\n"
             f"with open_bag({str(bag)!r}) as b:\n    n = len(list(b))\n"
             f"read_bag({str(bag)!r}).messages('/cube/pose')\nprint(n, 'rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["41", "False"], out.stderr


def _string_literals(path):
    """Every string constant of a module but its docstrings, with its line."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return [(n.lineno, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs]


def test_a_topic_path_is_written_only_in_the_declared_graph() -> None:
    """Issue 28: the graph's wiring is written once. A topic's path (``/joint_states``, or a relative name with a
    namespace such as ``arm/command``) appears as a string literal only in ``youbot_ros/topics.py``; every other
    module names it by its constant. A node written with its own literal would drift from the table (the endpoint
    test compares the running nodes with it)."""
    from youbot_ros import topics

    declared = [*topics.GRAPH_TOPICS, *topics.SCENE_TOPICS]
    paths = {t.path for t in declared} | {t.name for t in declared if "/" in t.name.strip("/")}
    table = SRC / "youbot_ros" / "youbot_ros" / "topics.py"
    modules = [f for pkg in sorted(SRC.iterdir()) if (pkg / "package.xml").exists() for f in sources(pkg)]
    found = [f"{f.relative_to(SRC)}:{line}: {text!r}" for f in modules if f != table
             for line, text in _string_literals(f) if text in paths]
    assert len(modules) > 100
    assert found == []
    assert "/joint_states" in paths and "arm/command" in paths  # the check is not vacuous


def test_youbot_core_has_no_cell() -> None:
    """No module, class or function of the core is the cell's, no code reads a ``.cell`` attribute, and the
    robot's config has no ``cell`` group: the cell's config is youbot_cell.config's (CellSimConfig adds it)."""
    from youbot_cell.config import CellSimConfig
    from youbot_core.sim_config import GROUPS, SimConfig

    found = []
    for path in sources(SRC / "youbot_core"):
        name = path.relative_to(SRC).as_posix()
        if "cell" in path.stem.lower():
            found.append(f"{name}: the module")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and "cell" in node.name.lower():
                found.append(f"{name}:{node.lineno}: {node.name}")
            elif isinstance(node, ast.Attribute) and node.attr == "cell":
                found.append(f"{name}:{node.lineno}: .cell")
    assert found == []
    assert "cell" not in GROUPS and "cell" not in {f.name for f in dataclasses.fields(SimConfig)}
    assert set(CellSimConfig.GROUPS) == {*GROUPS, "cell"}  # the layer's config is the robot's and its group
