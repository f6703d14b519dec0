"""The docker path as far as this machine allows: every command of docker/README.md, run unchanged.

There is no container engine here, so ``docker`` is ``tests/deploy/emulated_image.py`` (its
docstring says exactly what is emulated and how). The README's commands are typed into a
user's shell on the host: ``env -i`` with only ``HOME``, ``PATH=<the docker stand-in>:/usr/bin:/bin``
and the stand-in's own settings, in a fresh directory (the build from the repository root).
Inside, every container starts from the image's ENV alone: nothing of this venv is on PATH,
our packages come only from the install tree the Dockerfile's ``colcon build`` step made, and
the third-party ones from the base image's Python (this venv's packages, ours left out).

- Every command in the README's ``bash`` blocks is one test (lines typed into a shell that a
  ``docker run -it ... bash`` opens belong to it), so a command added to the README that this
  module cannot check fails. Commands that need ``ros2 launch`` or ``ros2 bag`` (not installable
  here) skip with that reason.
- The README's first ``docker run`` is the demo on the default task, run once (module-scoped
  fixture): recorded, then analysed. The README's other demo runs check options and
  environment; they get ``--config /out/short.yaml`` (the short task of the graph tests)
  appended, to keep the wall time modest.
- A bag that a README command reads and that only ``ros2 launch`` could have written is the
  demo's, copied (the launch file builds the same graph: test_launch_file.py).
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from youbot_bringup.graph import EVERY_NODE, RECORDED_TOPICS, RECORDER
from youbot_ros import topics

from ..youbot_bringup.test_inprocess import short_task_config
from .emulated_image import Config, PathMap, netns_available, parse_run, workspace_packages
from .test_packaging import console_scripts

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "docker" / "README.md"
ENTRYPOINT = ROOT / "docker" / "entrypoint.sh"
IMAGE = "youbot-capstone"
#: Generous bounds so a hang fails the test instead of stalling the suite (not timing asserts).
BUILD_TIMEOUT_S = 1200
RUN_TIMEOUT_S = 600
JOIN_DEADLINE_S = 90.0
#: What the analysis writes (README: What `make demo` produces).
ANALYSIS_FILES = ("youbot_scene6.csv", "reference_scene8.csv", "xerr.csv", "summary.json", "report.md", "xerr.png")
#: The short task, written into the volume so a container sees it as /out/short.yaml.
SHORT_TASK = "--config /out/short.yaml"
# The image's build is a session fixture (tests/deploy/conftest.py) that test_packaging.py reads too: its colcon
# tree is the one both modules check. Under --dist loadgroup this group keeps them on one worker, one build.
pytestmark = pytest.mark.xdist_group("deploy_colcon_tree")


# --- the README's commands --------------------------------------------------------------------

@dataclass(frozen=True)
class ReadmeCommand:
    """A command line of the README (continuations joined) and the lines typed into the shell it opens."""

    text: str
    typed: tuple[str, ...] = ()

    @property
    def argv(self) -> list[str]:
        return shlex.split(self.text)

    def docker_run(self) -> tuple | None:
        """(options, image, command) when this is a ``docker run``, else None."""
        return parse_run(self.argv[2:]) if self.argv[:2] == ["docker", "run"] else None

    def opens_a_shell(self) -> bool:
        run = self.docker_run()
        return run is not None and run[0].interactive and run[2] == ["bash"]


def readme_commands(markdown: str) -> list[ReadmeCommand]:
    """The commands of the ``bash`` code blocks, in order; comment lines dropped.

    >>> md = "```bash\\nmkdir -p out  # here\\ndocker run -it img bash\\n# in it:\\nls \\\\\\n  -l\\n```\\n"
    >>> readme_commands(md)
    [ReadmeCommand(text='mkdir -p out', typed=()), ReadmeCommand(text='docker run -it img bash', typed=('ls -l',))]
    """
    commands: list[ReadmeCommand] = []
    for block in re.findall(r"^```bash\n(.*?)^```", markdown, re.M | re.S):
        shell: list[str] | None = None
        for line in block.replace("\\\n", " ").splitlines():
            line = re.sub(r"\s+#[^'\"]*$", "", line).strip()
            line = re.sub(r"\s+", " ", line)
            if not line or line.startswith("#"):
                continue
            if shell is not None:
                shell.append(line)
                commands[-1] = ReadmeCommand(commands[-1].text, tuple(shell))
                continue
            commands.append(ReadmeCommand(line))
            if commands[-1].opens_a_shell():
                shell = []
    return commands


COMMANDS = readme_commands(README.read_text(encoding="utf-8"))
DEMO = next(c for c in COMMANDS if (r := c.docker_run()) and (not r[2] or r[2][0] == "demo"))


def _discovery_range(command: ReadmeCommand) -> str:
    run = command.docker_run()
    env = dict(e.partition("=")[::2] for e in run[0].env) if run else {}
    return env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def _param(index: int, command: ReadmeCommand):
    marks = []
    run = command.docker_run()
    if run and run[2][:2] in (["ros2", "launch"], ["ros2", "bag"]):
        marks.append(pytest.mark.machine(f"`{' '.join(run[2][:2])}` is not installable on this machine "
                                         "(launch_ros, rosbag2 come with a ROS 2 installation, not from PyPI)"))
    elif _discovery_range(command) != "LOCALHOST" and not netns_available():
        marks.append(pytest.mark.machine("a discovery range other than LOCALHOST runs only in a network "
                                         "namespace of its own (unshare -rn), which this machine does not give"))
    return pytest.param(command, marks=marks, id=f"{index:02d} {command.text[:70]}")


# --- the host, the image, the demo ------------------------------------------------------------

@dataclass
class Host:
    """A user's shell on the host, with the docker stand-in on PATH."""

    session: Path
    env: dict[str, str]
    store: Path

    def run(self, text: str, *, cwd: Path | None = None, stdin: str | None = None,
            timeout: float = RUN_TIMEOUT_S) -> subprocess.CompletedProcess:
        return subprocess.run(["bash", "-c", text], cwd=cwd or self.session, env=self.env, input=stdin,
                              capture_output=True, text=True, timeout=timeout, check=False)

    def argv(self, command: ReadmeCommand) -> list[str]:
        """The command's words after the shell's expansions (``$PWD``, ``$(id -u)``), without running it."""
        out = self.run(f"set -- {command.text}; printf '%s\\0' \"$@\"").stdout
        return out.split("\0")[:-1]

    def volume(self, command: ReadmeCommand, container_path: str) -> Path:
        """The host path of ``container_path`` through the command's ``-v`` volumes."""
        options, _, _ = parse_run(self.argv(command)[2:])
        return Path(PathMap(Path("/nonexistent"), {k: Path(v) for k, v in options.volumes.items()}).host(container_path))

    def config(self) -> Config:
        return Config.load(self.store / IMAGE)


def new_host(base: Path) -> Host:
    """A user's shell in ``base/session`` with the docker stand-in (its image store ``base/images``) on PATH.

    tests/deploy/conftest.py makes the session's one (fixture ``host``) and builds the image in it (``image``)."""
    bindir = base / "bin"
    bindir.mkdir()
    docker = bindir / "docker"
    docker.write_text(f"#!{sys.executable}\nimport sys\nsys.path.insert(0, {str(ROOT)!r})\n"
                      "from tests.deploy.emulated_image import main\nsys.exit(main())\n", encoding="utf-8")
    docker.chmod(0o755)
    (base / "session").mkdir()
    env = {"HOME": os.environ["HOME"], "PATH": f"{bindir}:/usr/bin:/bin",
           "DOCKER_STANDIN_STORE": str(base / "images"),
           "DOCKER_STANDIN_ROS_DOMAIN_ID": os.environ["ROS_DOMAIN_ID"]}  # this worker's DDS domain
    return Host(base / "session", env, base / "images")


BUILD = next(c for c in COMMANDS if c.argv[:2] == ["docker", "build"])


def build_image(host: Host) -> subprocess.CompletedProcess:
    """The README's ``docker build``, run from the repository root (tests/deploy/conftest.py: fixture ``image``)."""
    result = host.run(BUILD.text, cwd=ROOT, timeout=BUILD_TIMEOUT_S)
    assert result.returncode == 0, f"{BUILD.text} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


@pytest.fixture(scope="module")
def demo(host, image) -> dict:
    """The README's demo on the default task, after the commands before it in its block (``mkdir -p out``)."""
    before = COMMANDS[:COMMANDS.index(DEMO)]
    for command in before[-1:] if before and before[-1].argv[0] == "mkdir" else []:
        assert host.run(command.text).returncode == 0
    result = host.run(DEMO.text)
    out = host.volume(DEMO, host.config().env["DEMO_OUT"])
    short_task_config(host.volume(DEMO, "/out") / "short.yaml")  # for the other demo runs
    return {"result": result, "out": out}


def output(result: subprocess.CompletedProcess) -> str:
    return f"exit {result.returncode}\n--- stdout\n{result.stdout[-4000:]}\n--- stderr\n{result.stderr[-4000:]}"


def check_demo(result: subprocess.CompletedProcess, out: Path, *, must_place: bool = True) -> dict:
    """The demo ran to the end: the graph recorded (bag, verdict), then analysed (report, capstone files).

    The exit status is the launcher's verdict (0 placed, 1 not). A lockstep run is deterministic
    and must place the cube; whether a realtime run on this loaded machine keeps up is the realtime
    tests' subject (tests/youbot_bringup/test_realtime.py), not the docker path's.
    """
    assert (out / "bag" / "metadata.yaml").is_file() and list((out / "bag").glob("*.mcap")), output(result)
    verdict = json.loads((out / "result.json").read_text(encoding="utf-8"))
    assert result.returncode == (0 if verdict["success"] else 1), output(result)
    assert verdict["success"] or not must_place, output(result)
    missing = [f for f in ANALYSIS_FILES if not (out / "analysis" / f).is_file()]
    assert not missing, f"analysis lacks {missing}:\n{output(result)}"
    return verdict


def launched_commands(result: subprocess.CompletedProcess, volume: Path) -> list[str]:
    """The commands the entrypoint printed (``+ ...``), with the volume's host path written as /out."""
    return [line.replace(str(volume), "/out") for line in result.stderr.splitlines() if line.startswith("+ ")]


# --- the README's commands, one test each -----------------------------------------------------

def _launch_bags() -> set[str]:
    """The bags the README's ``ros2 launch`` commands write (``out:=DIR`` -> ``DIR/bag``)."""
    bags = set()
    for c in COMMANDS:
        if (run := c.docker_run()) and run[2][:2] == ["ros2", "launch"]:
            bags |= {f"{a.partition(':=')[2]}/bag" for a in run[2] if a.startswith("out:=")}
    return bags


def _bag_written_by_ros2_launch(container_bag: str, host_bag: Path, demo: dict) -> None:
    """``ros2 launch`` cannot run here: the bag it would write is the demo's (same graph, test_launch_file.py)."""
    if container_bag in _launch_bags() and not host_bag.exists():
        shutil.copytree(demo["out"] / "bag", host_bag)


def _run_demo(host: Host, command: ReadmeCommand, demo: dict) -> None:
    options, _, inner = parse_run(host.argv(command)[2:])
    if command == DEMO:
        result, out = demo["result"], demo["out"]
    else:
        result = host.run(f"{command.text} {'demo ' if not inner else ''}{SHORT_TASK}")
        env = dict(e.partition("=")[::2] for e in options.env)
        out = host.volume(command, env.get("DEMO_OUT", host.config().env["DEMO_OUT"]))
    check_demo(result, out, must_place="--realtime" not in inner)
    launch = launched_commands(result, host.volume(command, "/out"))[0].split()
    params = yaml.safe_load((out / "params.yaml").read_text(encoding="utf-8"))
    realtime = params["plant_node"]["ros__parameters"]["plant_node"]["realtime"]
    assert realtime == ("--realtime" in inner), launch
    assert ("--network" in launch) == (_discovery_range(command) != "LOCALHOST"), launch


def _run_product_command(host: Host, command: ReadmeCommand, demo: dict) -> None:
    _, _, inner = parse_run(host.argv(command)[2:])
    out = inner[inner.index("--out") + 1] if "--out" in inner else None
    if inner[0] == "youbot-analyze":
        _bag_written_by_ros2_launch(inner[1], host.volume(command, inner[1]), demo)
    result = host.run(command.text)
    assert result.returncode == 0, output(result)
    if out is not None:
        written = host.volume(command, out)
        assert written.is_dir() and any(written.iterdir()), f"{written} is empty:\n{output(result)}"
        if inner[0] == "youbot-analyze":
            assert (written / "report.md").is_file()


def _run_in_a_shell(host: Host, command: ReadmeCommand, ros_context) -> None:
    """The README's shell: its typed lines go to the container's bash; a node joins the graph, then Ctrl-C."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    nodes = [shlex.split(line) for line in command.typed if shlex.split(line)[:2] == ["ros2", "run"]]
    assert nodes, f"{command}: no `ros2 run` typed into the shell; teach this test what to check"
    specs = {(s.package, s.executable): s.name for s in (*EVERY_NODE, RECORDER)}
    name = specs[tuple(nodes[0][2:4])]
    log = (host.session / f"shell-{name}.log").open("w+", encoding="utf-8")
    proc = subprocess.Popen(["bash", "-c", command.text], cwd=host.session, env=host.env, stdin=subprocess.PIPE,
                            stdout=log, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    proc.stdin.write("\n".join(command.typed) + "\n")
    proc.stdin.close()
    probe = rclpy.create_node("docker_probe", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(probe)
    try:
        deadline, seen = time.monotonic() + JOIN_DEADLINE_S, False
        while not seen and proc.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            seen = name in probe.get_node_names()
        log.seek(0)
        assert seen, f"{name} never joined the graph (exit {proc.poll()}):\n{log.read()[-3000:]}"
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C in the terminal: the whole foreground group
        code = proc.wait(60)
        log.seek(0)
        assert code == 0, f"exit {code} after Ctrl-C:\n{log.read()[-3000:]}"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()
        executor.remove_node(probe)
        probe.destroy_node()
        executor.shutdown()


PRODUCT_COMMANDS = {exe for pkg in workspace_packages() for exe in console_scripts(pkg)}


@pytest.mark.parametrize("command", [_param(i, c) for i, c in enumerate(COMMANDS)])
def test_readme_command(command: ReadmeCommand, host, image, demo, request) -> None:
    argv = command.argv
    if argv[0] == "mkdir":
        result = host.run(command.text)
        assert result.returncode == 0, output(result)
        assert all((host.session / d).is_dir() for d in argv[1:] if not d.startswith("-"))
        return
    if argv[:2] == ["docker", "build"]:
        assert command == BUILD and f"Successfully tagged {IMAGE}" in image.stdout
        return
    run = command.docker_run()
    if run is None:
        pytest.fail(f"no check for README command {command.text!r}: teach {Path(__file__).name} how to verify it")
    options, tag, inner = run
    assert tag == IMAGE, f"{command.text}: the README builds {IMAGE}"
    if run[2][:2] in (["ros2", "launch"], ["ros2", "bag"]):
        pytest.skip(f"{' '.join(run[2][:2])} is not installable on this machine")
    if not inner or inner[0] == "demo":
        _run_demo(host, command, demo)
    elif inner[0] in PRODUCT_COMMANDS:
        _run_product_command(host, command, demo)
    elif command.opens_a_shell():
        _run_in_a_shell(host, command, request.getfixturevalue("ros_context"))
    else:
        pytest.fail(f"no check for README command {command.text!r}: teach {Path(__file__).name} how to verify it")


# --- the demo, the image ----------------------------------------------------------------------

def test_the_demo_runs_to_the_end_on_the_default_task_recorded_then_analysed(demo) -> None:
    verdict = check_demo(demo["result"], demo["out"])
    assert verdict["sim_time_s"] > 20.0  # the default task (21.19 s), not a short one
    assert "youbot-analyze: SUCCESS" in demo["result"].stdout


def test_the_demo_runs_the_commands_the_readme_shows(host, demo) -> None:
    shown = re.search(r"^```text\n(\+ .*?)^```", README.read_text(encoding="utf-8"), re.M | re.S)
    assert shown, "docker/README.md shows the demo's commands in a text block of '+ ' lines"
    assert launched_commands(demo["result"], host.volume(DEMO, "/out")) == shown.group(1).splitlines()


def test_the_bag_lists_every_recorded_topic_with_its_type_and_count(demo) -> None:
    # What `ros2 bag info` prints (it cannot run here): the bag's metadata, read by rosbags.
    from rosbags.rosbag2 import Reader

    with Reader(demo["out"] / "bag") as reader:
        listed = {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
    scene = {t.path: t.msgtype for t in topics.SCENE_TOPICS}  # written by the recorder at close
    assert {t: m for t, (m, _) in listed.items()} == {**dict(RECORDED_TOPICS), **scene}
    assert all(count > 0 for _, count in listed.values()), listed


def test_every_console_script_runs_by_name_from_the_sourced_image(host, image) -> None:
    """In the container, each command resolves to the install tree's lib/<pkg>/<exe>, and each CLI starts."""
    scripts = {exe: pkg for pkg in workspace_packages() for exe in console_scripts(pkg)}
    nodes = {s.executable for s in (*EVERY_NODE, RECORDER)}
    probe = " && ".join(f'echo "$(command -v {exe})"' for exe in sorted(scripts))
    clis = " && ".join(f"{exe} --help >/dev/null" for exe in sorted(set(scripts) - nodes))
    result = host.run(f"docker run --rm {IMAGE} bash -c {shlex.quote(probe + ' && ' + clis)}")
    assert result.returncode == 0, output(result)
    install = host.store / IMAGE / "rootfs" / "ws" / "install"
    expected = [str(install / scripts[exe] / "lib" / scripts[exe] / exe) for exe in sorted(scripts)]
    assert result.stdout.split() == expected


def test_the_image_python_has_the_dependencies_and_none_of_our_packages(host, image) -> None:
    ours = sorted(workspace_packages())
    probe = ("import importlib.util as u, sys; "
             "print(sorted(p for p in sys.argv[1:] if u.find_spec(p))); import rclpy, numpy, rosbags, mcap")
    python = Path(host.config().python) / "python3"
    result = subprocess.run([str(python), "-c", probe, *ours], env={"PATH": "/usr/bin:/bin"},
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, output(result)
    assert result.stdout.strip() == "[]"


def test_the_image_holds_what_the_dockerignore_admits(host, image) -> None:
    src = host.store / IMAGE / "rootfs" / "ws" / "src"
    assert sorted(p.parent.name for p in src.glob("*/package.xml")) == sorted(workspace_packages())
    assert sorted(p.parent.name for p in src.glob("*/colcon.pkg")) == sorted(
        p.parent.name for p in (ROOT / "ros2_ws" / "src").glob("*/colcon.pkg"))
    junk = [p for p in src.rglob("*") if p.name == "__pycache__" or p.name.endswith(".egg-info")]
    assert junk == []
    rootfs = host.store / IMAGE / "rootfs"
    assert (rootfs / "entrypoint.sh").read_bytes() == ENTRYPOINT.read_bytes()
    assert (rootfs / "entrypoint.sh").stat().st_mode & 0o777 == 0o755


def test_the_build_skips_only_the_system_package_step(host, image) -> None:
    skipped = host.config().skipped
    assert len(skipped) == 1 and "rosdep install --from-paths" in skipped[0], skipped


def test_an_image_whose_workspace_is_missing_fails_in_one_line(host, image) -> None:
    result = host.run(f"docker run --rm -e WS=/nowhere {IMAGE}")
    assert result.returncode != 0
    assert result.stderr.strip().count("\n") == 0 and "/nowhere/install/setup.bash" in result.stderr, output(result)


def test_a_workspace_that_does_not_put_the_commands_on_path_is_named(host, image, tmp_path) -> None:
    # The failure: install/setup.bash sourced, youbot-launch still not found. The demo
    # stops before launching anything, with one line that says so, exit 127 (command not found).
    (tmp_path / "ws" / "install").mkdir(parents=True)
    (tmp_path / "ws" / "install" / "setup.bash").write_text("# sets nothing\n", encoding="utf-8")
    result = host.run(f"docker run --rm -v {tmp_path / 'ws'}:/bare -e WS=/bare -v {tmp_path / 'out'}:/out {IMAGE}")
    assert result.returncode == 127, output(result)
    assert result.stderr.strip().splitlines() == [
        f"entrypoint: youbot-launch is not on PATH after sourcing {tmp_path / 'ws'}/install/setup.bash"]
    assert not (tmp_path / "out" / "run").exists()


def test_the_readme_parser_reads_continuations_comments_and_typed_lines() -> None:
    md = ("```bash\ndocker run --rm -v \"$PWD/out:/out\" \\\n    img demo  # a comment\n```\n"
          "```text\nnot a command\n```\n```bash\ndocker run --rm -it img bash\n# then:\nros2 run a b \\\n  --x y\n```\n")
    assert readme_commands(md) == [
        ReadmeCommand('docker run --rm -v "$PWD/out:/out" img demo'),
        ReadmeCommand("docker run --rm -it img bash", ("ros2 run a b --x y",)),
    ]


def test_container_paths_are_mapped_and_nothing_else(tmp_path) -> None:
    (tmp_path / "ws").mkdir()
    paths = PathMap(tmp_path, {"/out": Path("/host/out")})
    text = 'youbot-analyze /out/run/bag --out=/out/a https://app.foxglove.dev /usr/bin/x "/ws/install":/opt/x $PWD/out'
    assert paths.text(text) == (f'youbot-analyze /host/out/run/bag --out=/host/out/a https://app.foxglove.dev '
                                f'/usr/bin/x "{tmp_path}/ws/install":/opt/x $PWD/out')
