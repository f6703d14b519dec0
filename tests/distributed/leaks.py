"""The leak check: tcpdump on the machine's real interfaces while the emulated hosts talk.

The test link lives between two network namespaces; nothing of it may reach the machine's own
network. :func:`capture` runs one tcpdump per real interface (every interface of the machine's own
namespace that is up, loopback excepted: other sessions' DDS runs on loopback), filtered to the
DDS/RTPS ports 7400-7600 UDP and to the test subnet, and counts what it saw. A capture that did
not start (tcpdump missing, no interface, no permission) raises instead of counting nothing.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from .hosts import TEST_NET

#: What must never appear on a real interface during the test.
FILTER = f"udp portrange 7400-7600 or net {TEST_NET}"


#: What makes the capture tool: .ci/run does it before the tests.
INSTALL = "apt-get install -y tcpdump"


def missing_tool() -> str | None:
    """Why the leak check has no tool, with the line that installs it (a failure, never a skip), or None."""
    if shutil.which("tcpdump") is None:
        return f"the DDS leak check needs tcpdump, which is not installed: {INSTALL} (.ci/run does)"
    return None


def why_not() -> str | None:
    """Why the leak check cannot run on this machine (no real interface to watch), or None."""
    if not real_interfaces():
        return "the leak check needs a real network interface (none is up besides loopback)"
    return None


def real_interfaces() -> list[str]:
    """The machine's own interfaces that are up, loopback excepted."""
    out = subprocess.run(["ip", "-br", "link", "show", "up"], capture_output=True, text=True, check=False).stdout
    names = [line.split()[0].split("@")[0] for line in out.splitlines() if line.split()]
    return [n for n in names if n != "lo"]


@dataclass
class Capture:
    """What the tcpdumps saw: packets per interface, and the first few lines of them."""

    packets: dict[str, int] = field(default_factory=dict)
    sample: list[str] = field(default_factory=list)

    @property
    def total(self) -> int:
        return sum(self.packets.values())


@contextmanager
def capture(workdir: Path) -> Iterator[Capture]:
    """Capture :data:`FILTER` on every real interface for the duration of the ``with`` block."""
    result = Capture()
    procs: dict[str, tuple[subprocess.Popen, Path, Path]] = {}
    try:
        for iface in real_interfaces():
            pcap, log = workdir / f"leak-{iface}.pcap", workdir / f"leak-{iface}.log"
            with log.open("w") as err:
                proc = subprocess.Popen(["tcpdump", "-i", iface, "-n", "-U", "-w", str(pcap), FILTER],
                                        stdout=subprocess.DEVNULL, stderr=err)
            procs[iface] = (proc, pcap, log)
        deadline = time.monotonic() + 10
        for iface, (proc, _, log) in procs.items():
            while "listening on" not in log.read_text() and time.monotonic() < deadline and proc.poll() is None:
                time.sleep(0.05)
            if "listening on" not in log.read_text():
                raise RuntimeError(f"tcpdump on {iface} did not start: {log.read_text().strip()}")
        yield result
    finally:
        for proc, _, _ in procs.values():
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGINT)
        for iface, (proc, pcap, log) in procs.items():
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            m = re.search(r"(\d+) packets? captured", log.read_text())
            if m is None:
                raise RuntimeError(f"tcpdump on {iface} did not report its count: {log.read_text().strip()}")
            result.packets[iface] = int(m.group(1))
            if result.packets[iface]:
                read = subprocess.run(["tcpdump", "-n", "-r", str(pcap), "-c", "5"], capture_output=True, text=True)
                result.sample += [f"{iface}: {line}" for line in read.stdout.splitlines()]
