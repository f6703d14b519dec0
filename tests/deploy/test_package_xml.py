"""Every package.xml is valid format 3, and the docker image gets every dependency the code imports.

Imports are read with ``ast`` (top-level module roots of every ``import``/``from`` in the
package's Python package and its launch files, wherever they sit in the file). Each root that
is neither the standard library nor one of our packages is either

- mapped to a rosdep key (``PYTHON_KEYS``, ``ROS_KEYS``), which the package's ``package.xml``
  declares as an exec dependency (the image's ``rosdep install`` installs it), or
- pip-installed by docker/Dockerfile, from a line pinned in requirements.txt (the root's
  distribution, found with ``importlib.metadata``, is in the Dockerfile's pip list).

Anything else fails, naming the import. Declared keys must be used (nothing unused), and the
Dockerfile pip-installs exactly the imported pip-only distributions. Two kinds of use are not
``import`` statements and are added explicitly: youbot_bringup starts the nodes of
``graph.EVERY_NODE``, the recorder and ``graph.description_nodes()`` (by executable) and youbot_bag's recorder
imports the message packages of ``recorded.RECORDED_TOPICS`` and ``recorded.CELL_TOPICS`` by name. Everything is
derived from the tree, so new packages, imports and requirements are covered as they land.
"""

from __future__ import annotations

import ast
import re
import sys
from importlib import metadata
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

from youbot_bag import recorded
from youbot_bringup import graph

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "ros2_ws" / "src"
PACKAGE_DIRS = sorted(p.parent for p in SRC.glob("*/package.xml"))
OURS = {p.name for p in PACKAGE_DIRS}

DOCKERFILE = ROOT / "docker" / "Dockerfile"
REQUIREMENTS = ROOT / "requirements.txt"

#: Python import root -> rosdep key, for third-party libraries with a key in rosdistro's
#: rosdep/python.yaml that resolves on Ubuntu (checked at ros/rosdistro 8468e88, 2026-08-22).
#: numba and scipy (the kernel), PIL (matplotlib's images) are here before their first import.
PYTHON_KEYS = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "scipy": "python3-scipy",
    "PIL": "python3-pil",
}


def ament_packages(prefix: Path = Path(sys.prefix)) -> set[str]:
    """The ROS packages installed under ``prefix`` (its ament index): the ROS 2 wheels of this venv."""
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    return {p.name for p in index.iterdir()} if index.is_dir() else set()


#: ROS packages: their Python module has the package's name, which is also its rosdep key. Those of
#: the ROS 2 installation here (the wheels' ament index), and launch/launch_ros, which come with a
#: ROS 2 installation and are not on PyPI, as are robot_state_publisher and tf2_ros (the launch file's
#: description nodes).
ROS_KEYS = ament_packages() | {"launch", "launch_ros", "robot_state_publisher", "tf2_ros"}
TEST_KEYS = {"python3-pytest", "python3-hypothesis"}
ALLOWED = set(PYTHON_KEYS.values()) | ROS_KEYS | TEST_KEYS | OURS


def canonical(name: str) -> str:
    """A distribution name as pip compares them (PEP 503).

    >>> canonical("PyYAML"), canonical("mcap_ros2.support")
    ('pyyaml', 'mcap-ros2-support')
    """
    return re.sub(r"[-_.]+", "-", name).lower()


def dockerfile_pip_names() -> list[str]:
    """The distributions the Dockerfile pip-installs: its ``grep -E '^(a|b)=='`` of requirements.txt."""
    m = re.search(r"grep -E '\^\(([^)]*)\)==' /tmp/requirements\.txt", DOCKERFILE.read_text(encoding="utf-8"))
    assert m, "docker/Dockerfile takes its pip pins from requirements.txt with grep -E '^(name|name)=='"
    return m.group(1).split("|")


def pip_installed_roots() -> set[str]:
    """Import roots whose distribution the Dockerfile pip-installs."""
    names = {canonical(n) for n in dockerfile_pip_names()}
    return {root for root, dists in packages_distributions().items() if names & {canonical(d) for d in dists}}


#: Imported, with no rosdep key: pip-installed by the Dockerfile (pinned in requirements.txt) and
#: named in a comment of the package.xml.
PIP_ONLY = pip_installed_roots() - set(PYTHON_KEYS) - ROS_KEYS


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
    if package == "youbot_bringup":
        return {spec.package for spec in (*graph.EVERY_NODE, graph.RECORDER, *graph.description_nodes())}
    if package == "youbot_bag":
        return {msgtype.partition("/")[0] for _, msgtype in (*recorded.RECORDED_TOPICS, *recorded.CELL_TOPICS)}
    return set()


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
    assert {"youbot_core", "youbot_ros", "youbot_bag", "youbot_analysis", "youbot_bringup", "lift_hydraulics"} <= OURS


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
    assert unknown == set(), (
        f"{pkg_dir.name} imports {sorted(unknown)}: no rosdep key in PYTHON_KEYS/ROS_KEYS (rosdistro's "
        "rosdep/python.yaml) and not pip-installed by docker/Dockerfile from a pinned requirements.txt line")
    assert {"missing": sorted(used - declared), "unused": sorted(declared - used)} == {"missing": [], "unused": []}


def test_pip_only_dependencies_are_documented_and_pinned(pkg_dir):
    imports = pip_only_imports(pkg_dir)
    comments = " ".join(re.findall(r"<!--(.*?)-->", (pkg_dir / "package.xml").read_text(encoding="utf-8"), re.S))
    requirements = REQUIREMENTS.read_text(encoding="utf-8")
    dists = packages_distributions()  # an import's distribution may have another name (foxglove: foxglove-sdk)
    for name in sorted(imports):
        assert re.search(rf"\b{name}\b", comments), f"{pkg_dir.name}/package.xml: document pip dependency {name!r}"
        pins = dists.get(name, [name])
        assert any(re.search(rf"^{re.escape(d)}==\S+", requirements, re.M | re.I) for d in pins), (
            f"requirements.txt must pin {name} (distribution {', '.join(pins)})")


def _requires(dist: str) -> set[str]:
    """The distributions ``dist`` requires (unconditional requirements only), canonical names."""
    out = set()
    for req in metadata.requires(dist) or []:
        if ";" not in req:
            out.add(canonical(re.split(r"[\s<>=!~\[(]", req, maxsplit=1)[0]))
    return out


def test_the_dockerfile_pip_installs_exactly_the_imports_without_a_rosdep_key():
    imported = set().union(*(pip_only_imports(d) for d in PACKAGE_DIRS))
    dists = packages_distributions()
    needed = {canonical(d) for root in imported for d in dists[root]}
    listed = {canonical(n) for n in dockerfile_pip_names()}
    assert needed <= listed, f"docker/Dockerfile must pip-install {sorted(needed - listed)}"
    # Beyond the imports, only pins of what those distributions require (numba's llvmlite, whose
    # version must match numba's), never an unused package.
    allowed = needed | set().union(*(_requires(d) for d in needed))
    assert listed <= allowed, f"docker/Dockerfile pip-installs {sorted(listed - allowed)}, which nothing needs"


def test_every_pip_line_of_the_dockerfile_is_a_requirements_pin():
    requirements = REQUIREMENTS.read_text(encoding="utf-8")
    for name in dockerfile_pip_names():
        assert re.search(rf"^{re.escape(name)}==\S+$", requirements, re.M), f"{name} is not pinned in requirements.txt"


def test_a_keyed_import_is_not_pip_only_whatever_its_distribution_is_called():
    # yaml is PyYAML's import: keyed (python3-yaml), so never in the pip list's imports.
    assert "yaml" not in PIP_ONLY and packages_distributions()["yaml"] == ["PyYAML"]


def test_import_scan_sees_nested_and_dotted_imports(tmp_path):
    # The scan must find imports inside functions too: the analysis imports rosbags lazily.
    f = tmp_path / "m.py"
    f.write_text("import os.path\nfrom . import x\ndef f():\n    from rosbags.highlevel import AnyReader\n"
                 "    import numpy as np\n", encoding="utf-8")
    assert import_roots(f) == {"os", "rosbags", "numpy"}
