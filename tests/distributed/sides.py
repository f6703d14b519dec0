"""Both sides of a split launch, each ``youbot-launch --nodes ...`` inside its emulated host.

:func:`start_side` runs one launcher in a host's namespace (``ip netns exec``), with DDS on the
test link only (:meth:`hosts.Network.env`); :class:`Side` collects its output, exit code and run
directory. Lines of stderr are also kept with the time they arrived, so a test can act on what a
side says ("the other side is up and running") while the run goes on.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from .hosts import Host, Network

LAUNCH = Path(sys.executable).with_name("youbot-launch")
#: What each side starts: the robot the plant (and the lift), the workstation the rest.
ROBOT_NODES = "plant_node,lift_node"
WORKSTATION_NODES = "recorder,trajectory_node,odometry_node,controller_node"
#: A guard against a hung run, not a performance assertion.
RUN_GUARD_S = 300.0


@dataclass
class Side:
    """One running ``youbot-launch`` in one host."""

    name: str
    out: Path
    proc: subprocess.Popen
    lines: list[tuple[float, str]] = field(default_factory=list)  #: (time.monotonic(), stderr line)
    stdout: str = ""  #: all of it, once :meth:`finish` returned
    _readers: list[threading.Thread] = field(default_factory=list)
    _stdout: list[str] = field(default_factory=list)

    def wait_for(self, text: str, timeout_s: float) -> float:
        """Block until a stderr line containing ``text`` arrives; its arrival time (time.monotonic())."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for t, line in list(self.lines):
                if text in line:
                    return t
            if self.proc.poll() is not None and not any(r.is_alive() for r in self._readers):
                break
            time.sleep(0.02)
        raise AssertionError(f"{self.name} never said {text!r}; it said:\n{self.stderr}")

    def finish(self, timeout_s: float = RUN_GUARD_S) -> int:
        """Wait for the launcher's exit; its exit code.

        Only the reader threads read the pipes: ``communicate()`` would read stderr too, taking lines
        from under the stderr reader (lost to :attr:`lines`) and closing the pipe it reads.
        """
        try:
            self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            self._join()
            raise AssertionError(f"{self.name} did not end within {timeout_s:g} s:\n{self.stderr}") from None
        self._join()
        return self.proc.returncode

    def _join(self) -> None:
        for reader in self._readers:
            reader.join(10)
        self.stdout = "".join(self._stdout)

    @property
    def stderr(self) -> str:
        return "\n".join(line for _, line in self.lines)

    @property
    def result(self) -> dict:
        return json.loads((self.out / "result.json").read_text(encoding="utf-8"))


def start_side(name: str, net: Network, host: Host, nodes: str, out: Path, config: Path,
               extra: Sequence[str] = ()) -> Side:
    """``youbot-launch --network --nodes NODES --config CONFIG --out OUT EXTRA...`` inside ``host``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    argv = [str(LAUNCH), "--network", "--nodes", nodes, "--config", str(config), "--out", str(out), *extra]
    env = net.env(host, dict(os.environ, PYTHONUNBUFFERED="1"))
    proc = subprocess.Popen(host.argv(argv), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=out.parent)
    side = Side(name, out, proc)

    def read_stderr() -> None:  # kept beside the run too (OUT.stderr), to read after a failure
        with out.with_suffix(".stderr").open("w", encoding="utf-8") as keep:
            for line in proc.stderr:
                side.lines.append((time.monotonic(), line.rstrip("\n")))
                keep.write(f"{time.monotonic():.3f} {line}")
                keep.flush()

    def read_stdout() -> None:
        for line in proc.stdout:
            side._stdout.append(line)

    side._readers = [threading.Thread(target=f, daemon=True) for f in (read_stderr, read_stdout)]
    for reader in side._readers:
        reader.start()
    return side


def run_pair(net: Network, base: Path, config: Path, *, robot_nodes: str = ROBOT_NODES,
             workstation_nodes: str = WORKSTATION_NODES, extra: Sequence[str] = ()) -> tuple[Side, Side, float]:
    """Both sides to the end; (robot, workstation, wall time from the first start to the last exit, s)."""
    t0 = time.monotonic()
    robot = start_side("robot", net, net.robot, robot_nodes, base / "robot", config, extra)
    ws = start_side("workstation", net, net.workstation, workstation_nodes, base / "workstation", config, extra)
    robot.finish()
    ws.finish()
    return robot, ws, time.monotonic() - t0
