"""colcon builds the workspace into the layout ROS tools expect, and every node runs from it.

One ``colcon build`` (not --symlink-install, as a user or the docker image builds) per session: the one
the docker image's build runs (``colcon build --base-paths src`` as docker/Dockerfile has it, from the
build context's copy of ros2_ws/src; tests/deploy/conftest.py), so that the suite builds the workspace
once for this module and test_docker_image.py. Then: every console script is at
``install/<pkg>/lib/<pkg>/<exe>`` (what ``ros2 run`` executes) and, once ``setup.bash`` is
sourced in a clean shell, on PATH by name; config and launch files are in
``install/<pkg>/share/<pkg>/``, and each node executable of the graph, started from the
install tree with the environment ``source install/setup.bash`` gives, joins the graph (a
test node sees it by name) and exits 0 on SIGINT.
"""

from __future__ import annotations

import ast
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from youbot_bringup.graph import EVERY_NODE, RECORDER

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "ros2_ws" / "src"
PACKAGES = sorted(p.parent.name for p in SRC.glob("*/package.xml"))
PY = f"python{sys.version_info.major}.{sys.version_info.minor}"
#: Generous bounds so a broken node fails the test instead of hanging it (not timing asserts).
JOIN_DEADLINE_S = 60.0
# With test_docker_image.py, whose image build makes the tree checked here: under --dist loadgroup one worker runs
# both, one build (tests/deploy/conftest.py).
pytestmark = pytest.mark.xdist_group("deploy_colcon_tree")
EXIT_DEADLINE_S = 30.0


def console_scripts(package: str) -> list[str]:
    """Executable names from the ``console_scripts`` entry points of ``package``'s setup.py."""
    tree = ast.parse((SRC / package / "setup.py").read_text(encoding="utf-8"))
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "setup":
            for kw in call.keywords:
                if kw.arg == "entry_points":
                    scripts = ast.literal_eval(kw.value).get("console_scripts", [])
                    return [s.partition("=")[0].strip() for s in scripts]
    return []


@pytest.fixture(scope="module")
def install(image_install) -> Path:
    """The install base of one colcon build of the whole workspace (the docker image's; tests/deploy/conftest.py)."""
    assert not any(p.is_symlink() for p in (image_install / "youbot_core").rglob("*.py")), \
        "a --symlink-install tree: the image must build a copy, as a user does"
    return image_install


def seed_kernel_cache(install: Path) -> int:
    """Copy ``make setup``'s compiled kernel (numba's cache beside the source kernel.py) beside the installed copy.

    colcon copies kernel.py unchanged, and numba keys its cache on the function's name and line and a SHA-256
    of the file's contents (numba 0.68), so ``youbot_core.warm`` then loads it instead of compiling it again
    (a minute or more on a loaded machine); had the source changed since ``make setup``, the hash differs
    and numba compiles as before. A cache the tree already has (the docker image's build warms its own) is kept.
    """
    source = SRC / "youbot_core" / "youbot_core" / "__pycache__"
    target = install / "youbot_core" / "lib" / PY / "site-packages" / "youbot_core" / "__pycache__"
    target.mkdir(parents=True, exist_ok=True)
    files = [f for f in source.glob("kernel.*") if f.suffix in (".nbi", ".nbc") and not (target / f.name).exists()]
    for f in files:
        shutil.copy2(f, target / f.name)
    return len(files)


@pytest.fixture(scope="module")
def install_env(install) -> dict[str, str]:
    """The environment of a shell that sourced install/setup.bash (loopback DDS, our test domain)."""
    env = {k: v for k, v in os.environ.items() if k not in ("AMENT_PREFIX_PATH", "PYTHONPATH", "COLCON_PREFIX_PATH")}
    prefixes = [install / pkg for pkg in PACKAGES]
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(map(str, prefixes))
    env["COLCON_PREFIX_PATH"] = str(install)
    env["PYTHONPATH"] = os.pathsep.join(str(p / "lib" / PY / "site-packages") for p in prefixes)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = os.environ["ROS_DOMAIN_ID"]  # set per xdist worker by tests/conftest.py
    env["ROS_LOG_DIR"] = str(install.parent / "ros_log")
    env["PYTHONUNBUFFERED"] = "1"
    # The servo kernel compiles once per install into numba's cache beside the installed kernel.py, as
    # `make setup` does for the development tree: the documented step after a build, so the nodes below
    # start warm (a cold compile takes a minute or two, and a Ctrl-C waits for it).
    # make setup's compiled kernel is seeded into that cache first: the warm step loads it when the source
    # is the one make setup compiled (seed_kernel_cache), and compiles otherwise.
    seed_kernel_cache(install)
    warm = subprocess.run([sys.executable, "-m", "youbot_core.warm"], env=env, capture_output=True, text=True,
                          timeout=900, check=False)
    assert warm.returncode == 0, warm.stdout[-2000:] + warm.stderr[-2000:]
    assert str(install) in warm.stdout, warm.stdout  # the install tree's cache, not the source tree's
    return env


def test_all_packages_are_installed(install):
    assert sorted(p.name for p in install.iterdir() if p.is_dir()) == PACKAGES
    for pkg in PACKAGES:
        assert (install / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (install / pkg / "share" / pkg / "package.xml").is_file()


@pytest.mark.parametrize("package", PACKAGES)
def test_console_scripts_are_where_ros2_run_looks(install, package):
    for exe in console_scripts(package):
        path = install / package / "lib" / package / exe
        assert path.is_file() and os.access(path, os.X_OK), f"{path} missing or not executable"


def test_every_graph_node_has_an_installed_executable():
    for spec in (*EVERY_NODE, RECORDER):
        assert spec.executable in console_scripts(spec.package), spec


@pytest.mark.parametrize("package, subdir, pattern", [
    ("youbot_core", "config", "*.yaml"),
    ("lift_hydraulics", "config", "*.yaml"),
    ("lift_hydraulics", "scenarios", "*.yaml"),
    ("youbot_bringup", "launch", "*.launch.py"),
    ("youbot_description", "urdf", "*.urdf"),
    ("youbot_description", "foxglove", "*.json"),
])
def test_data_files_are_in_share(install, package, subdir, pattern):
    source_dir = SRC / package / subdir if (SRC / package / subdir).is_dir() else SRC / package / package / subdir
    expected = sorted(p.name for p in source_dir.glob(pattern))
    assert expected, f"no {pattern} under {source_dir}"
    assert sorted(p.name for p in (install / package / "share" / package / subdir).glob(pattern)) == expected


def test_launch_file_and_default_config_are_installed(install):
    assert (install / "youbot_bringup" / "share" / "youbot_bringup" / "launch" / "pick_and_place.launch.py").is_file()
    assert (install / "youbot_core" / "share" / "youbot_core" / "config" / "default.yaml").is_file()


def test_install_tree_shadows_the_source_checkout(install, install_env):
    # The nodes below must run the installed copy, not the editable install in the venv.
    probe = "import youbot_traj, youbot_core.sim_config as c; print(youbot_traj.__file__); print(c.shipped_config())"
    out = subprocess.run([sys.executable, "-c", probe], env=install_env, capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()
    assert all(Path(p).is_relative_to(install) for p in out), out


@pytest.mark.parametrize("tree", ["tmp", "workspace"])
def test_sourcing_the_install_tree_in_a_clean_shell_puts_every_console_script_on_path(install, tree):
    # Issue 17's check, as a new user would try it: env -i, HOME and a minimal PATH, source
    # install/setup.bash, then each command by name. Both this module's build and `make setup`'s
    # (--symlink-install) tree; each command must be the install tree's lib/<pkg>/<exe>.
    base = install if tree == "tmp" else ROOT / "ros2_ws" / "install"
    scripts = sorted((exe, pkg) for pkg in PACKAGES for exe in console_scripts(pkg))
    probe = f"source {base}/setup.bash && " + " && ".join(f"command -v {exe}" for exe, _ in scripts)
    result = subprocess.run(["bash", "-c", probe], env={"HOME": os.environ["HOME"], "PATH": "/usr/bin:/bin"},
                            capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 0, f"not on PATH after sourcing {base}/setup.bash (rebuilt since the colcon.pkg " \
        f"hooks? make setup):\n{result.stdout}{result.stderr}"
    assert result.stdout.split() == [str(base / pkg / "lib" / pkg / exe) for exe, pkg in scripts]


@pytest.mark.parametrize("spec", [*EVERY_NODE, RECORDER], ids=lambda s: f"{s.package}.{s.executable}")
def test_node_starts_joins_the_graph_and_exits_0_on_sigint(install, install_env, ros_context, tmp_path, spec):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    exe = install / spec.package / "lib" / spec.package / spec.executable
    config = "cell.yaml" if spec.package == "youbot_cell" else "default.yaml"  # the cell's nodes run in a workcell only
    params = install / "youbot_core" / "share" / "youbot_core" / "config" / config
    own_args = ["--out", str(tmp_path / "bag")] if spec is RECORDER else []
    log = (tmp_path / f"{spec.name}.log").open("w+", encoding="utf-8")
    proc = subprocess.Popen([str(exe), *own_args, "--ros-args", "--params-file", str(params)],
                            env=install_env, stdout=log, stderr=subprocess.STDOUT)
    probe = rclpy.create_node("deploy_probe", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(probe)
    try:
        deadline = time.monotonic() + JOIN_DEADLINE_S
        seen = False
        while not seen and proc.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            seen = spec.name in probe.get_node_names()
        log.seek(0)
        assert seen, f"{spec.name} never joined the graph (exit {proc.poll()}):\n{log.read()[-3000:]}"
        proc.send_signal(signal.SIGINT)
        code = proc.wait(EXIT_DEADLINE_S)
        log.seek(0)
        assert code == 0, f"{spec.name} exited {code} on SIGINT:\n{log.read()[-3000:]}"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        log.close()
        executor.remove_node(probe)
        probe.destroy_node()
        executor.shutdown()
    if spec is RECORDER:  # SIGINT closed a complete bag
        assert (tmp_path / "bag" / "metadata.yaml").is_file()
        assert list((tmp_path / "bag").glob("*.mcap"))


@pytest.mark.parametrize("package, exe", [
    (pkg, exe) for pkg in PACKAGES for exe in console_scripts(pkg)
    if exe not in {s.executable for s in (*EVERY_NODE, RECORDER) if s.package == pkg}
])
def test_cli_runs_from_the_install_tree(install, install_env, package, exe):
    result = subprocess.run([str(install / package / "lib" / package / exe), "--help"], env=install_env,
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert "usage:" in result.stdout
