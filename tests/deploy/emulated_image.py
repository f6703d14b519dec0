"""``docker build`` and ``docker run`` of docker/Dockerfile, emulated where there is no container engine.

This machine has no docker engine, so the image is emulated as closely as it allows, and the
commands of docker/README.md run against the emulation unchanged (``main`` is a ``docker``
command for a shell's PATH).

**The base image** ``ros:jazzy-ros-base`` is stood in for by:

- *its Python*: a virtual environment (``python/``, with no pip of its own) whose site-packages
  and ``lib/`` link to the entries of this venv's, less our workspace's packages (their
  editable installs and dist-info). The ROS 2 wheels, numpy, matplotlib, rosbags and the rest
  thus come from a site-packages, as apt and pip put them in the image's
  ``/usr/lib/python3/dist-packages``; our packages come only from the install tree. The
  test-only packages (pytest, hypothesis, modern_robotics) are there too: that the product
  imports nothing the image lacks is the job of tests/deploy/test_package_xml.py;
- *its ROS underlay* ``/opt/ros/jazzy``: ``tests/deploy/standin/opt/ros/jazzy`` (``setup.bash``,
  ``local_setup.bash``, a ``ros2`` that runs ``ros2 run`` and ``ros2 pkg prefix`` only) with
  ``share/`` linked to this venv's (the wheels' ament index);
- *its tools*: ``python3`` and ``colcon`` first on PATH; bash, coreutils and the rest are the host's.

**The build** follows the Dockerfile instruction by instruction: ENV (with ``${VAR}``
substitution), WORKDIR, SHELL, COPY (from the build context as its ``.dockerignore`` filters
it, ``--chmod`` applied), VOLUME, ENTRYPOINT, CMD, and every RUN through the Dockerfile's SHELL,
with ``PIP_NO_INDEX=1`` so pip can only find what the stand-in already has. A RUN that calls
apt-get or rosdep cannot run here and is recorded as skipped (test_package_xml.py checks the
rosdep keys it would install). Any other instruction is refused, so a new one gets handled here.

**The filesystem.** A container path whose first component is a host system directory
(``/usr``, ``/bin``, ``/etc``, ...) is the host's. Any other one is mapped: ``-v`` volumes to
their host directory, ``/tmp`` and ``/root`` to directories of their own per container (the
writable layer), the rest to the image's ``rootfs/``. Container paths are rewritten wherever
they appear as paths: in ENV and ``-e`` values, in RUN commands and in the container's arguments.

**A container** is the ENTRYPOINT exec'ed with the image's ENV and the ``-e`` variables, in a
clean environment (``PATH`` the image's, ``HOME`` its ``/root``), in its WORKDIR; stdin only
with ``-i``. ``ROS_DOMAIN_ID`` is forced to ``DOCKER_STANDIN_ROS_DOMAIN_ID`` when that is set
(what a container's own network gives docker: no other graph is seen). A container whose
``ROS_AUTOMATIC_DISCOVERY_RANGE`` is anything but ``LOCALHOST`` runs in a network namespace of its
own with only a loopback interface (``unshare -rn``), so its DDS traffic cannot leave this
machine whatever the range says; without ``unshare`` it is refused. ``--user`` must be the
caller's own uid:gid; ``--rm``, ``-t``, ``--network`` are accepted.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STANDIN = Path(__file__).resolve().parent / "standin"
BASE_IMAGE = "ros:jazzy-ros-base"
#: Top-level container directories that are the host's own (the tools a container runs with).
HOST_DIRS = frozenset({"usr", "bin", "sbin", "lib", "lib32", "lib64", "libx32", "etc", "dev", "proc", "sys", "run"})
#: Per-container writable directories (docker's writable layer), fresh for each run.
WRITABLE = ("/tmp", "/root")
#: What the stand-in base image sets, as ros:jazzy-ros-base does (PATH gets the stand-in Python first).
BASE_ENV = {"ROS_DISTRO": "jazzy", "LANG": "C.UTF-8", "LC_ALL": "C.UTF-8",
            "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"}
#: RUN steps this machine cannot run (system packages).
UNRUNNABLE = re.compile(r"\b(apt-get|rosdep)\b")


class StandInError(Exception):
    """A Dockerfile or docker command this stand-in cannot emulate, or a build step that failed."""


# --- Dockerfile -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Instruction:
    keyword: str
    flags: tuple[str, ...]
    args: str
    line: int


def parse_dockerfile(text: str) -> list[Instruction]:
    """The instructions of a Dockerfile: continuation lines joined, comment lines dropped, as BuildKit does.

    >>> [(i.keyword, i.flags, i.args) for i in parse_dockerfile("FROM a:1\\nRUN --mount=x b \\\\\\n  # note\\n  && c\\n")]
    [('FROM', (), 'a:1'), ('RUN', ('--mount=x',), 'b && c')]
    """
    instructions: list[Instruction] = []
    parts: list[str] = []
    start = 0
    for number, raw in enumerate(text.splitlines(), 1):
        stripped = raw.strip()
        if stripped.startswith("#") or not stripped:
            continue  # comments, also inside a continued instruction
        if not parts:
            start = number
        if stripped.endswith("\\"):
            parts.append(stripped[:-1].strip())
            continue
        parts.append(stripped)
        keyword, _, rest = " ".join(p for p in parts if p).partition(" ")
        parts = []
        flags = []
        rest = rest.strip()
        while rest.startswith("--"):
            flag, _, rest = rest.partition(" ")
            flags.append(flag)
            rest = rest.strip()
        instructions.append(Instruction(keyword.upper(), tuple(flags), rest, start))
    return instructions


def expand(text: str, env: Mapping[str, str]) -> str:
    """``$VAR`` and ``${VAR}`` replaced from ``env`` (unset: empty), as Dockerfile instructions do.

    >>> expand("/opt/ros/${ROS_DISTRO}/setup.bash $X", {"ROS_DISTRO": "jazzy"})
    '/opt/ros/jazzy/setup.bash '
    """
    return re.sub(r"\$\{(\w+)\}|\$(\w+)", lambda m: env.get(m.group(1) or m.group(2), ""), text)


def env_assignments(args: str, env: Mapping[str, str]) -> dict[str, str]:
    """``ENV K=V K2=V2``, values expanded with the environment before the instruction (Docker's rule)."""
    pairs = {}
    for word in shlex.split(args):
        name, sep, value = word.partition("=")
        if not sep:
            raise StandInError(f"ENV {args!r}: only the K=V form is emulated")
        pairs[name] = expand(value, env)
    return pairs


def _glob_regex(pattern: str) -> re.Pattern[str]:
    """A .dockerignore pattern as a regex: ``**`` any depth, ``*`` and ``?`` within one path component."""
    out, i = [], 0
    while i < len(pattern):
        if pattern.startswith("**/", i):
            out.append("(?:.*/)?")
            i += 3
        elif pattern.startswith("**", i):
            out.append(".*")
            i += 2
        elif pattern[i] == "*":
            out.append("[^/]*")
            i += 1
        elif pattern[i] == "?":
            out.append("[^/]")
            i += 1
        else:
            out.append(re.escape(pattern[i]))
            i += 1
    return re.compile("".join(out))


def dockerignore(text: str) -> Callable[[str], bool]:
    """``excluded(path)`` for a build context path, by .dockerignore rules.

    The last pattern that matches the path or one of its parent directories decides; ``!``
    re-includes. ``**`` matches any number of directories.

    >>> excluded = dockerignore("**\\n!src/**\\n**/__pycache__\\n")
    >>> [excluded(p) for p in ("README.md", "src/a.py", "src/pkg/__pycache__/a.pyc")]
    [True, False, True]
    """
    rules = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        negate = line.startswith("!")
        rules.append((negate, _glob_regex(line.removeprefix("!").strip().strip("/"))))

    def excluded(path: str) -> bool:
        parts = path.strip("/").split("/")
        candidates = ["/".join(parts[:n]) for n in range(1, len(parts) + 1)]
        verdict = False
        for negate, regex in rules:
            if any(regex.fullmatch(c) for c in candidates):
                verdict = not negate
        return verdict

    return excluded


# --- paths ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PathMap:
    """Container paths -> host paths: ``mounts`` (container prefix -> host dir) first, then ``rootfs``."""

    rootfs: Path
    mounts: Mapping[str, Path]

    def host(self, path: str) -> str:
        """The host path of container path ``path`` (a host system directory stays as it is)."""
        if not path.startswith("/"):
            return path
        for prefix in sorted(self.mounts, key=len, reverse=True):
            if path == prefix or path.startswith(prefix.rstrip("/") + "/"):
                return str(self.mounts[prefix]) + path[len(prefix.rstrip("/")):]
        first = path.strip("/").split("/")[0]
        return path if not first or first in HOST_DIRS else str(self.rootfs) + path

    def text(self, text: str) -> str:
        """``text`` with every container path that starts a word (or follows ``=`` or ``:``) mapped.

        A path is only recognised by its first component: one of the mounts or an entry of the
        image's rootfs. Host system directories and anything else are left alone.
        """
        firsts = {p.strip("/").split("/")[0] for p in self.mounts}
        if self.rootfs.is_dir():
            firsts |= {e.name for e in self.rootfs.iterdir()}
        firsts -= HOST_DIRS
        if not firsts:
            return text
        names = "|".join(re.escape(n) for n in sorted(firsts, key=len, reverse=True))
        regex = re.compile(rf"(?<![\w.$/~-])/(?:{names})(?:/[^\s\"':;,)]*)?(?![\w.-])")
        return regex.sub(lambda m: self.host(m.group(0)), text)


# --- the base image ---------------------------------------------------------------------------

def workspace_packages() -> set[str]:
    return {p.parent.name for p in (ROOT / "ros2_ws" / "src").glob("*/package.xml")}


def _ours(entry: str, ours: set[str]) -> bool:
    """Is this site-packages entry one of our packages' (editable install, finder, dist-info)?"""
    if entry.startswith("__editable__"):
        return True
    if entry.endswith((".dist-info", ".egg-info", ".egg-link", ".pth")):
        return entry.split("-")[0].split(".")[0].lower().replace("-", "_") in ours
    return False


def base_image(image: Path, venv: Path = Path(sys.prefix)) -> Path:
    """Lay out the stand-in of ros:jazzy-ros-base in ``image``; returns its Python's bin directory."""
    python = image / "python"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(python)], check=True, timeout=120)
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = Path(sysconfig.get_path("purelib"))
    target = python / "lib" / version / "site-packages"
    ours = workspace_packages()
    for entry in site.iterdir():
        if entry.name != "__pycache__" and not _ours(entry.name, ours):
            (target / entry.name).symlink_to(entry)
    for entry in (venv / "lib").iterdir():  # the ROS wheels' shared libraries (sys.prefix/lib)
        if entry.name != version and not (python / "lib" / entry.name).exists():
            (python / "lib" / entry.name).symlink_to(entry)
    colcon = python / "bin" / "colcon"
    colcon.write_text(f"#!{python / 'bin' / 'python3'}\nimport sys\nfrom colcon_core.command import main\n"
                      "sys.exit(main())\n", encoding="utf-8")
    colcon.chmod(0o755)
    jazzy = image / "rootfs" / "opt" / "ros" / "jazzy"
    shutil.copytree(STANDIN / "opt" / "ros" / "jazzy", jazzy, symlinks=True)
    (jazzy / "share").symlink_to(venv / "share")
    return python / "bin"


# --- build ------------------------------------------------------------------------------------

def environment(env: Mapping[str, str], paths: PathMap, python: str) -> dict[str, str]:
    """A container's environment on the host: container paths mapped, the stand-in Python first on PATH.

    The Python's directory is a host path, so it is added after the mapping, never mapped itself.
    """
    mapped = {k: paths.text(v) for k, v in env.items()}
    mapped["PATH"] = f"{python}:{mapped.get('PATH', BASE_ENV['PATH'])}"
    return mapped


@dataclass
class Config:
    """What ``docker inspect`` would show of the built image, and what the build could not run."""

    env: dict[str, str]
    python: str
    workdir: str
    shell: list[str]
    entrypoint: list[str]
    cmd: list[str]
    volumes: list[str]
    skipped: list[str]

    @classmethod
    def load(cls, image: Path) -> Config:
        return cls(**json.loads((image / "config.json").read_text(encoding="utf-8")))


def _json_or_shell(args: str) -> list[str]:
    return json.loads(args) if args.lstrip().startswith("[") else shlex.split(args)


def _copy(src: Path, dest: str, target: Path, rel: str, excluded: Callable[[str], bool], mode: int | None) -> int:
    """COPY one source from the context: a directory's contents into ``target``, a file to or into it."""
    if src.is_dir():
        files = [(f, target / f.relative_to(src), f"{rel}/{f.relative_to(src).as_posix()}")
                 for f in sorted(src.rglob("*")) if f.is_file()]
    else:
        files = [(src, target / src.name if dest.endswith("/") or target.is_dir() else target, rel)]
    count = 0
    for f, out, relpath in files:
        if excluded(relpath):
            continue
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, out)
        if mode is not None:
            out.chmod(mode)
        count += 1
    return count


def build(dockerfile: Path, context: Path, image: Path, log: Callable[[str], None] = print) -> Config:
    """Build ``dockerfile`` with ``context`` into the directory ``image`` (emptied first)."""
    if image.exists():
        shutil.rmtree(image)
    rootfs = image / "rootfs"
    rootfs.mkdir(parents=True)
    ignore = Path(f"{dockerfile}.dockerignore")
    if not ignore.is_file():
        ignore = context / ".dockerignore"
    excluded = dockerignore(ignore.read_text(encoding="utf-8") if ignore.is_file() else "")
    env: dict[str, str] = {}
    config = Config(env=env, python="", workdir="/", shell=["/bin/sh", "-c"], entrypoint=[], cmd=[], volumes=[],
                    skipped=[])
    paths = PathMap(rootfs, {})
    (rootfs / "root").mkdir()
    for ins in parse_dockerfile(dockerfile.read_text(encoding="utf-8")):
        where = f"{dockerfile.name}:{ins.line} {ins.keyword}"
        if ins.keyword == "FROM":
            if ins.args != BASE_IMAGE:
                raise StandInError(f"{where}: only {BASE_IMAGE} is stood in for, not {ins.args!r}")
            config.python = str(base_image(image))
            env.update(BASE_ENV)
        elif ins.keyword == "ENV":
            env.update(env_assignments(ins.args, env))
        elif ins.keyword == "WORKDIR":
            config.workdir = expand(ins.args, env)
            Path(paths.host(config.workdir)).mkdir(parents=True, exist_ok=True)
        elif ins.keyword == "SHELL":
            config.shell = json.loads(ins.args)
        elif ins.keyword == "COPY":
            *sources, dest = (expand(w, env) for w in shlex.split(ins.args))
            modes = [f.partition("=")[2] for f in ins.flags if f.startswith("--chmod=")]
            if any(not f.startswith("--chmod=") for f in ins.flags):
                raise StandInError(f"{where}: flags {ins.flags} not emulated")
            for src in sources:
                target = Path(paths.host(dest if dest.startswith("/") else f"{config.workdir}/{dest}"))
                n = _copy(context / src, dest, target, src, excluded, int(modes[0], 8) if modes else None)
                if not n:
                    raise StandInError(f"{where}: {src} not found in the build context (see {ignore.name})")
                log(f"{where} {src}: {n} files")
        elif ins.keyword == "RUN":
            if UNRUNNABLE.search(ins.args):
                config.skipped.append(f"{where}: {ins.args}")
                log(f"{where}: skipped (system packages; not on this machine)")
                continue
            if ins.flags:
                raise StandInError(f"{where}: flags {ins.flags} not emulated")
            run_env = environment(env, paths, config.python) | {"HOME": str(rootfs / "root"), "PIP_NO_INDEX": "1"}
            command = paths.text(ins.args)
            log(f"{where}: {command}")
            result = subprocess.run([*config.shell, command], env=run_env, cwd=paths.host(config.workdir),
                                    capture_output=True, text=True, timeout=1200, check=False)
            if result.returncode:
                raise StandInError(f"{where} failed with exit {result.returncode}:\n{result.stdout[-4000:]}\n"
                                   f"{result.stderr[-4000:]}")
        elif ins.keyword == "VOLUME":
            config.volumes += [expand(v, env) for v in _json_or_shell(ins.args)]
        elif ins.keyword == "ENTRYPOINT":
            config.entrypoint = _json_or_shell(ins.args)
        elif ins.keyword == "CMD":
            config.cmd = _json_or_shell(ins.args)
        else:
            raise StandInError(f"{where}: instruction not emulated")
    if not config.python:
        raise StandInError(f"{dockerfile}: no FROM")
    (image / "config.json").write_text(json.dumps(config.__dict__, indent=2), encoding="utf-8")
    return config


# --- run --------------------------------------------------------------------------------------

@dataclass
class RunOptions:
    """The ``docker run`` options the stand-in emulates (``volumes``: container path -> host path)."""

    interactive: bool = False
    volumes: dict[str, str] = field(default_factory=dict)
    env: list[str] = field(default_factory=list)
    user: str | None = None


def parse_run(args: list[str]) -> tuple[RunOptions, str, list[str]]:
    """``docker run`` arguments -> (options, image, command).

    >>> o, image, cmd = parse_run(["--rm", "-it", "-v", "/h:/out", "-e", "A=1", "img", "bash"])
    >>> (o.interactive, o.volumes, o.env, image, cmd)
    (True, {'/out': '/h'}, ['A=1'], 'img', ['bash'])
    """
    options = RunOptions()
    with_value = {"-v", "--volume", "-e", "--env", "-u", "--user", "--network", "--net", "--name"}
    i = 0
    while i < len(args) and args[i].startswith("-"):
        flag, eq, inline = args[i].partition("=")
        if flag in with_value:
            value = inline if eq else args[i + 1]
            i += 1 if eq else 2
            if flag in ("-v", "--volume"):
                host, _, rest = value.partition(":")
                options.volumes[rest.split(":")[0]] = host
            elif flag in ("-e", "--env"):
                options.env.append(value)
            elif flag in ("-u", "--user"):
                options.user = value
        elif flag in ("--rm", "--tty", "--interactive") or re.fullmatch(r"-[it]+", flag):
            options.interactive |= flag == "--interactive" or (not flag.startswith("--") and "i" in flag)
            i += 1
        else:
            raise StandInError(f"docker run {args[i]}: option not emulated")
    if i >= len(args):
        raise StandInError("docker run: no image given")
    return options, args[i], args[i + 1:]


def container(image: Path, options: RunOptions, command: list[str], host_env: Mapping[str, str]
              ) -> tuple[list[str], dict[str, str], str]:
    """(argv, environment, working directory) of a container of ``image``: what ``docker run`` execs."""
    config = Config.load(image)
    if options.user is not None and options.user != f"{os.getuid()}:{os.getgid()}":
        raise StandInError(f"--user {options.user}: only the caller's own uid:gid is emulated")
    layer = Path(tempfile.mkdtemp(prefix="container-", dir=image))
    mounts: dict[str, Path] = {}
    for path in WRITABLE:
        mounts[path] = layer / path.strip("/")
        mounts[path].mkdir(parents=True)
    for path in config.volumes:  # anonymous volumes unless -v binds them
        mounts[path] = layer / "volumes" / path.strip("/")
        mounts[path].mkdir(parents=True)
    for path, host in options.volumes.items():
        if not os.path.isabs(host):
            raise StandInError(f"-v {host}:{path}: only bind mounts of absolute host paths are emulated")
        mounts[path] = Path(host)
        mounts[path].mkdir(parents=True, exist_ok=True)
    paths = PathMap(image / "rootfs", mounts)
    env = dict(config.env)
    env["HOME"] = "/root"
    for item in options.env:
        name, sep, value = item.partition("=")
        if sep:
            env[name] = value
        elif name in host_env:
            env[name] = host_env[name]
    env = environment(env, paths, config.python)
    if host_env.get("DOCKER_STANDIN_ROS_DOMAIN_ID"):
        env["ROS_DOMAIN_ID"] = host_env["DOCKER_STANDIN_ROS_DOMAIN_ID"]
    argv = [paths.host(config.entrypoint[0]), *(paths.text(a) for a in config.entrypoint[1:]),
            *(paths.text(a) for a in (command or config.cmd))]
    if env.get("ROS_AUTOMATIC_DISCOVERY_RANGE") != "LOCALHOST":
        argv = [*own_network_namespace(), *argv]
    return argv, env, paths.host(config.workdir)


def own_network_namespace() -> list[str]:
    """The argv prefix that runs a command in a new network namespace with only loopback, up."""
    unshare, ip = shutil.which("unshare"), shutil.which("ip", path="/usr/sbin:/sbin:/usr/bin:/bin")
    probe = [unshare, "-rn", "true"] if unshare else None
    if not probe or not ip or subprocess.run(probe, capture_output=True, timeout=30, check=False).returncode:
        raise StandInError("a discovery range other than LOCALHOST needs a network namespace of its own "
                           "(unshare -rn and ip), which this machine does not give")
    return [unshare, "-rn", "--", "/bin/sh", "-c", f'{ip} link set lo up && exec "$@"', "sh"]


def netns_available() -> bool:
    try:
        own_network_namespace()
    except StandInError:
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    """A ``docker`` command: ``build -f FILE -t TAG CONTEXT`` and ``run [OPTIONS] TAG [COMMAND...]``."""
    args = list(sys.argv[1:] if argv is None else argv)
    store = Path(os.environ["DOCKER_STANDIN_STORE"])
    try:
        if args[:1] == ["build"]:
            dockerfile, tag, rest, i = None, None, [], 1
            while i < len(args):
                if args[i] in ("-f", "--file", "-t", "--tag"):
                    dockerfile, tag = ((args[i + 1], tag) if args[i] in ("-f", "--file") else (dockerfile, args[i + 1]))
                    i += 2
                else:
                    rest.append(args[i])
                    i += 1
            if len(rest) != 1 or not tag:
                raise StandInError("docker build: give -t TAG and one build context")
            context = Path(rest[0]).resolve()
            build(Path(dockerfile).resolve() if dockerfile else context / "Dockerfile", context, store / tag)
            print(f"Successfully tagged {tag}")
            return 0
        if args[:1] == ["run"]:
            options, tag, command = parse_run(args[1:])
            if not (store / tag / "config.json").is_file():
                raise StandInError(f"Unable to find image '{tag}' (build it first)")
            argv_, env, cwd = container(store / tag, options, command, os.environ)
            os.chdir(cwd)
            if not options.interactive:
                devnull = os.open(os.devnull, os.O_RDONLY)
                os.dup2(devnull, 0)
            os.execve(argv_[0], argv_, env)
        raise StandInError(f"docker {' '.join(args[:1])}: not emulated (build and run are)")
    except StandInError as exc:
        print(f"docker (stand-in): {exc}", file=sys.stderr)
        return 125


if __name__ == "__main__":
    sys.exit(main())
