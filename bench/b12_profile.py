"""B12 profile: where the graph's CPU goes in the two busiest processes, sampled while the demo runs.

One ``youbot-launch`` of the default task as the demo ships it (multi-process, recording), with the
reference speeds halved so the loop lasts long enough to sample. ``py-spy record --native`` is
attached to the controller and the plant from start to exit; only samples inside the spin loop
(under ``run_node``'s ``executor.spin_once`` line) count, so start-up (imports, loading the kernel)
stays out, and py-spy leaves idle threads out by itself. Each sample goes to the first category its stack matches:

- publish: rclpy's ``Publisher.publish`` down through rcl and Fast DDS (shared-memory send and the
  semaphore that wakes each reader);
- take: taking a message and converting it to Python (``rcl_take``, ``*_convert_to_py``);
- servo step: the compiled kernel and its Python call (``control_step``, ``PlantSession.advance``);
- convert: our message <-> array code (``youbot_ros/convert.py``);
- diagnostics: ``youbot_ros/diagnostics.py``;
- node Python: the rest of the nodes' callbacks;
- executor: the rest inside ``spin_once`` (waiting for and dispatching events).

The quick smoke run (``make test``) profiles a short task at 50 Hz: it checks the harness only.

py-spy pauses a process to read its native stack, so the run is slower than B3's; the shares, not
the times, are the result. Needs py-spy (requirements-dev.txt) and ptrace rights (root, or
``kernel.yama.ptrace_scope`` 0); otherwise the row says why it has no figures.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from graph_runs import BIN, _child_cpu_s, graph_processes, short_config

#: Category, and the stack substrings that put a sample in it (first match wins).
CATEGORIES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("publish", ("Publisher.publish", "rcl_publish")),
    ("take", ("rcl_take", "_convert_to_py", "take_serialized", "__rmw_take")),
    ("servo step", ("control_step", "PlantSession.advance", "cell_control")),
    ("convert", ("youbot_ros/convert.py",)),
    ("diagnostics", ("youbot_ros/diagnostics.py",)),
    ("node Python", ("_node.py",)),
)
EXECUTOR = "executor"
PROCESSES = ("controller_node", "plant_node")


def spin_frame() -> str:
    """py-spy's name of the frame that runs the spin loop: ``run_node`` at its ``spin_once`` line."""
    import inspect

    from youbot_ros import main

    lines, first = inspect.getsourcelines(main.run_node)
    return f"run_node (youbot_ros/main.py:{first + next(i for i, l in enumerate(lines) if 'executor.spin_once(' in l)})"


def categorise(stack: str, loop: str = "run_node (youbot_ros/main.py:90)") -> str | None:
    """The category of one sampled stack (frames root first, ';'-separated); None outside the spin
    loop (``loop``: :func:`spin_frame`).

    >>> categorise("main;run_node (youbot_ros/main.py:90);0x7f3f (rclpy.so);Publisher.publish;rcl_publish;sem_post")
    'publish'
    >>> categorise("run_node (youbot_ros/main.py:90);on_odom (youbot_control/controller_node.py:150)")
    'node Python'
    >>> categorise("run_node (youbot_ros/main.py:90);epoll_wait"), categorise("run_node (youbot_ros/main.py:77);import")
    ('executor', None)
    """
    if loop not in stack:
        return None
    for name, needles in CATEGORIES:
        if any(n in stack for n in needles):
            return name
    return EXECUTOR


def shares(raw: str, loop: str) -> tuple[Counter, int]:
    """Samples per category in py-spy's raw output (``stack count`` per line), and their total."""
    counts: Counter = Counter()
    for line in raw.splitlines():
        stack, _, n = line.rpartition(" ")
        if not stack or not n.isdigit():
            continue
        name = categorise(stack, loop)
        if name is not None:
            counts[name] += int(n)
    return counts, sum(counts.values())


def profile_run(pyspy: str, slower: float, faster: float, rate_hz: int) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="youbot-b12-"))
    config = short_config(tmp, slower=slower, faster=faster)
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    argv = [str(BIN / "youbot-launch"), "--out", str(tmp / "run"), "--config", str(config)]
    spies: dict[str, subprocess.Popen] = {}
    cpu: dict[str, float] = {}
    try:
        with subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env) as proc:
            deadline = time.monotonic() + 600
            while proc.poll() is None and time.monotonic() < deadline:
                for name, (pid, _) in graph_processes(proc.pid).items():
                    if name in PROCESSES and name not in spies:
                        spies[name] = subprocess.Popen(
                            [pyspy, "record", "--native", "--format", "raw", "--rate", str(rate_hz), "--pid", str(pid),
                             "--output", str(tmp / f"{name}.txt")],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                cpu.update(_child_cpu_s(proc.pid))
                time.sleep(0.05)
            if proc.poll() is None:
                proc.kill()
            _, stderr = proc.communicate()
        for spy in spies.values():
            spy.wait(timeout=60)
        if proc.returncode != 0:
            raise RuntimeError(f"youbot-launch failed ({proc.returncode}): {stderr[-300:]}")
        out = {}
        for name in PROCESSES:
            path = tmp / f"{name}.txt"
            if not path.is_file():
                why = spies[name].stderr.read()[-300:] if name in spies else "never started"
                raise RuntimeError(f"py-spy left no profile of {name}: {why}")
            counts, total = shares(path.read_text(encoding="utf-8"), spin_frame())
            out[name] = {"samples": total, "shares": {k: v / total for k, v in counts.items()} if total else {},
                         "cpu_s": cpu.get(name)}
        return out
    finally:
        for spy in spies.values():
            if spy.poll() is None:
                spy.kill()
        shutil.rmtree(tmp, ignore_errors=True)


def run(quick: bool = False) -> dict:
    base = {"id": "B12", "what": "where the CPU goes in the controller and the plant during the demo run (py-spy --native, "
            "samples in the spin loop; the default task at half its reference speeds, recording)",
            "target": "reported (no target set)"}
    pyspy = shutil.which("py-spy", path=str(BIN)) or shutil.which("py-spy")
    if pyspy is None:
        return {**base, "measured": "not measured: py-spy is not installed (requirements-dev.txt has it)", "met": True}
    try:
        profiles = profile_run(pyspy, slower=1.0 if quick else 2.0, faster=3.0 if quick else 1.0,
                               rate_hz=50 if quick else 200)
    except RuntimeError as exc:
        return {**base, "measured": f"not measured: {exc}", "met": True}
    order = [name for name, _ in CATEGORIES] + [EXECUTOR]
    parts = []
    for name, p in profiles.items():
        each = ", ".join(f"{c} {p['shares'][c] * 100:.0f}%" for c in order if p["shares"].get(c))
        cpu = f", {p['cpu_s']:.1f} CPU s in all" if p["cpu_s"] is not None else ""
        parts.append(f"{name.removesuffix('_node')}: {each} ({p['samples']} samples{cpu})")
    return {**base, "measured": "; ".join(parts), "met": True, "profiles": profiles}


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv)["measured"])
