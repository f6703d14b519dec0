"""Shared by B3–B5: run ``youbot-launch`` as a user would and read what it leaves behind."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import yaml

from youbot_core.sim_config import shipped_config

BIN = Path(sys.executable).parent


#: A graph process in a child's command line: the executable's name.
_PROCESS = re.compile(r"/(\w+_node|recorder)\b")


def graph_processes(parent: int) -> dict[str, tuple[int, list[str]]]:
    """Each graph process ``parent`` started, by name: its pid and its /proc stat fields (Linux /proc)."""
    out = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat", encoding="utf-8") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
            if int(fields[1]) != parent:  # field 4 of stat: the parent's pid
                continue
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                name = _PROCESS.search(fh.read().replace(b"\0", b" ").decode("utf-8", "replace"))
        except (OSError, IndexError, ValueError):
            continue
        if name:
            out[name.group(1)] = (int(pid), fields)
    return out


def _child_cpu_s(parent: int) -> dict[str, float]:
    """CPU seconds (user + system) so far of each graph process ``parent`` started, by name (Linux /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    return {name: (int(fields[11]) + int(fields[12])) / tick for name, (_, fields) in graph_processes(parent).items()}


def launch(*args: str, config: Path | None = None, timeout_s: float = 900.0, env: dict[str, str] | None = None) -> dict:
    """One ``youbot-launch`` run in a fresh directory; its result.json plus the run directory.

    ``env``: variables set for the run on top of this process's (``YOUBOT_EXECUTOR``).

    ``cpu_s``: each graph process's CPU seconds (start-up, loop and shutdown), sampled every 0.1 s
    until it exits (so the last sample misses at most its final 0.1 s).
    """
    out = Path(tempfile.mkdtemp(prefix="youbot-bench-"))
    argv = [str(BIN / "youbot-launch"), "--out", str(out / "run"), *args]
    if config is not None:
        argv += ["--config", str(config)]
    env = {**os.environ, **(env or {}), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    cpu: dict[str, float] = {}
    with subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) as proc:
        deadline = time.monotonic() + timeout_s
        while proc.poll() is None and time.monotonic() < deadline:
            if os.path.isdir("/proc"):
                cpu.update(_child_cpu_s(proc.pid))
            time.sleep(0.1)
        if proc.poll() is None:
            proc.kill()
        _, stderr = proc.communicate()
    result_file = out / "run" / "result.json"
    # Exit 1 with a result is a run whose task failed (B5 at 1 kHz): still a measurement.
    if proc.returncode not in (0, 1) or not result_file.is_file():
        raise RuntimeError(f"youbot-launch {' '.join(args)} failed ({proc.returncode}): {stderr[-500:]}")
    result = json.loads(result_file.read_text(encoding="utf-8"))
    result["dir"] = out / "run"
    result["cpu_s"] = cpu
    return result


def real_time_factor(result: dict) -> float:
    """Simulated seconds per wall second of the loop itself (start-up excluded)."""
    return result["sim_time_s"] / result["wall_time_s"]


def short_config(directory: Path, *, slower: float = 1.0, faster: float = 1.0) -> Path:
    """The default config with the reference speeds scaled (slower > 1 lengthens the task)."""
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    traj = doc["/**"]["ros__parameters"]["trajectory"]
    traj["max_linear_speed"] *= faster / slower
    traj["max_angular_speed"] *= faster / slower
    path = directory / f"config-{slower}-{faster}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def bag_counts(bag: Path) -> Counter:
    """Messages per topic, read back with rosbags' AnyReader."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        return Counter({c.topic: c.msgcount for c in reader.connections})


def bag_log_times(bag: Path, topic: str) -> list[int]:
    """Log times (ns) of one topic, in order."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        return [t for _, t, _ in reader.messages(connections=conns)]


def cleanup(result: dict) -> None:
    shutil.rmtree(Path(result["dir"]).parent, ignore_errors=True)
