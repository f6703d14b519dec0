"""Every package.xml is valid format 3 and declares exactly the dependencies its code imports.

Imports are read with ``ast`` (top-level module roots of every ``import``/``from`` in the
package's Python package and its launch files, wherever they sit in the file), mapped to
rosdep keys, and compared with the declared exec dependencies: nothing missing, nothing
unused. Two kinds of use are not ``import`` statements and are added explicitly:
youbot_bringup starts the nodes of ``graph.NODES`` and ``graph.DESCRIPTION_NODES`` (by
executable) and the recorder imports
the message packages of ``graph.RECORDED_TOPICS`` by name.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

from youbot_bringup import graph

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "ros2_ws" / "src"
PACKAGE_DIRS = sorted(p.parent for p in SRC.glob("*/package.xml"))
OURS = {p.name for p in PACKAGE_DIRS}

#: Python import root -> rosdep key, for the third-party libraries we use (rosdep's python.yaml).
PYTHON_KEYS = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "PIL": "python3-pil",
}
#: ROS packages we may use; their Python module has the package's name, which is also its rosdep key.
ROS_KEYS = {
    "rclpy", "std_msgs", "geometry_msgs", "sensor_msgs", "nav_msgs", "std_srvs", "diagnostic_msgs",
    "rosgraph_msgs", "trajectory_msgs", "builtin_interfaces", "rcl_interfaces", "ament_index_python",
    "launch", "launch_ros", "robot_state_publisher", "tf2_ros",
}
TEST_KEYS = {"python3-pytest", "python3-hypothesis"}
ALLOWED = set(PYTHON_KEYS.values()) | ROS_KEYS | TEST_KEYS | OURS
#: Imported, but with no rosdep key: pip-installed (pinned in requirements.txt, installed by the
#: Dockerfile) and named in a comment of the package.xml.
PIP_ONLY = {"rosbags", "mcap"}


def sources(pkg_dir: Path) -> list[Path]:
    files = [f for f in (pkg_dir / pkg_dir.name).rglob("*.py") if "__pycache__" not in f.parts]
    return files + sorted((pkg_dir / "launch").glob("*.py"))


def import_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            roots |= {alias.name.partition(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.partition(".")[0])
    return roots


def dynamic_uses(package: str) -> set[str]:
    if package != "youbot_bringup":
        return set()
    launched = {spec.package for spec in (*graph.NODES, *graph.DESCRIPTION_NODES)}
    recorded = {msgtype.partition("/")[0] for _, msgtype in graph.RECORDED_TOPICS}
    return launched | recorded


def used_keys(pkg_dir: Path) -> tuple[set[str], set[str]]:
    """(rosdep keys the code needs, import roots that are neither stdlib, keyed nor pip-only)."""
    keys, unknown = set(), set()
    roots = set().union(*(import_roots(f) for f in sources(pkg_dir))) | dynamic_uses(pkg_dir.name)
    for root in roots - set(sys.stdlib_module_names) - {pkg_dir.name, "__future__"} - PIP_ONLY:
        if root in PYTHON_KEYS:
            keys.add(PYTHON_KEYS[root])
        elif root in ROS_KEYS or root in OURS:
            keys.add(root)
        else:
            unknown.add(root)
    return keys, unknown


def pip_only_imports(pkg_dir: Path) -> set[str]:
    return set().union(*(import_roots(f) for f in sources(pkg_dir))) & PIP_ONLY


@pytest.fixture(params=PACKAGE_DIRS, ids=lambda p: p.name)
def pkg_dir(request) -> Path:
    return request.param


def test_all_packages_found():
    assert {"youbot_core", "youbot_ros", "youbot_bringup", "lift_hydraulics"} <= OURS


def test_package_xml_is_format_3(pkg_dir):
    package = parse_package(str(pkg_dir / "package.xml"))  # raises InvalidPackage if malformed
    assert package.package_format == 3
    assert package.name == pkg_dir.name
    package.validate()
    assert [e.tagname for e in package.exports] == ["build_type"]
    assert package.exports[0].content == "ament_python"


def test_dependencies_are_known_rosdep_keys(pkg_dir):
    package = parse_package(str(pkg_dir / "package.xml"))
    declared = {d.name for d in (*package.build_depends, *package.exec_depends, *package.test_depends,
                                 *package.build_export_depends, *package.buildtool_depends)}
    assert declared - ALLOWED == set()


def test_declared_exec_dependencies_equal_imports(pkg_dir):
    package = parse_package(str(pkg_dir / "package.xml"))
    declared = {d.name for d in package.exec_depends}
    used, unknown = used_keys(pkg_dir)
    assert unknown == set(), f"imports with no rosdep key in this test's map: {sorted(unknown)}"
    assert {"missing": sorted(used - declared), "unused": sorted(declared - used)} == {"missing": [], "unused": []}


def test_pip_only_dependencies_are_documented_and_pinned(pkg_dir):
    imports = pip_only_imports(pkg_dir)
    comments = " ".join(re.findall(r"<!--(.*?)-->", (pkg_dir / "package.xml").read_text(encoding="utf-8"), re.S))
    requirements = (ROOT / "requirements.txt").read_text(encoding="utf-8")
    dockerfile = (ROOT / "docker" / "Dockerfile").read_text(encoding="utf-8")
    for name in sorted(imports):
        assert re.search(rf"\b{name}\b", comments), f"{pkg_dir.name}/package.xml: document pip dependency {name!r}"
        assert re.search(rf"^{name}==\S+", requirements, re.M), f"requirements.txt must pin {name}"
        assert re.search(rf"\b{name}\b", dockerfile), f"docker/Dockerfile must pip install {name}"


def test_import_scan_sees_nested_and_dotted_imports(tmp_path):
    # The scan must find imports inside functions too: the analysis imports rosbags lazily.
    f = tmp_path / "m.py"
    f.write_text("import os.path\nfrom . import x\ndef f():\n    from rosbags.highlevel import AnyReader\n"
                 "    import numpy as np\n", encoding="utf-8")
    assert import_roots(f) == {"os", "rosbags", "numpy"}
