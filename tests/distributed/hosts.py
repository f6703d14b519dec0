"""Emulated hosts for the distributed tests: Linux network namespaces joined by veth pairs.

Each host is a network namespace with its loopback and one veth end on a private test subnet
(10.200.0.0/24); the other end of every veth lives in another test namespace, never in the
machine's own, and no namespace has a default route, so nothing can reach the machine's real
interface. Two layouts:

- **one link** (``routed=False``): robot 10.200.0.1/30 <-> workstation 10.200.0.2/30, one Ethernet
  segment; DDS discovers over multicast (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``);
- **routed** (``routed=True``): robot 10.200.0.5/30 <-> router <-> workstation 10.200.0.10/30, two
  subnets and a router namespace that forwards unicast but no multicast, so discovery needs
  ``ROS_STATIC_PEERS`` with the other side's address, as on a network without multicast.

Namespace names carry the creating process id and a counter (``ybt<pid>n<k>r``), so a crashed run
cannot break the next; :func:`remove_stale` deletes those whose creator is gone. Every process a
test starts in a namespace is killed (by its id, from ``ip netns pids``) before the namespace is
deleted, in a ``finally``, whatever happened.

Needs root and iproute2; :func:`why_not` says why not when they are missing.
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

PREFIX = "ybt"
_COUNTER = itertools.count()
#: The test subnets; the leak check watches them on the real interface.
TEST_NET = "10.200.0.0/24"
#: Fast DDS' shared-memory transport joins processes of one machine through /dev/shm, which the
#: namespaces share; real hosts cannot. UDP only, so every message crosses the emulated link.
DDS_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4", "ROS_DOMAIN_ID": "0"}


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check, timeout=30)


def why_not() -> str | None:
    """Why network namespaces cannot be made here, or None when they can (tried, then removed)."""
    if os.geteuid() != 0:
        return "needs root and iproute2 for network namespaces (not root here)"
    if shutil.which("ip") is None:
        return "needs root and iproute2 for network namespaces (no `ip` command here)"
    probe = f"{PREFIX}{os.getpid()}probe"
    made = ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"needs root and iproute2 for network namespaces (`ip netns add` failed: {made.stderr.strip()})"
    ip("netns", "del", probe, check=False)
    return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale() -> list[str]:
    """Delete the test namespaces left by runs whose process is gone (after a crash or a SIGKILL)."""
    listing = ip("netns", "list", check=False).stdout
    removed = []
    for line in listing.splitlines():
        name = line.split()[0] if line.split() else ""
        m = re.fullmatch(rf"{PREFIX}(\d+)n\d+[a-z]", name)
        if m and not _alive(int(m.group(1))):
            kill_namespace_processes(name)
            ip("netns", "del", name, check=False)
            removed.append(name)
    return removed


def kill_namespace_processes(netns: str) -> None:
    """SIGKILL every process still inside ``netns`` (all of them started by this test), by pid."""
    pids = [int(p) for p in ip("netns", "pids", netns, check=False).stdout.split()]
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


@dataclass
class Host:
    """One emulated machine: a network namespace, its interface and address."""

    netns: str
    iface: str
    address: str
    peer: str  #: the other side's address (for ROS_STATIC_PEERS)

    def argv(self, argv: Sequence[str]) -> list[str]:
        """``argv`` run inside this host's namespace (``ip netns exec``; no shell)."""
        return ["ip", "netns", "exec", self.netns, *argv]

    def pids(self) -> list[int]:
        return [int(p) for p in ip("netns", "pids", self.netns, check=False).stdout.split()]


@dataclass
class Network:
    """The robot and the workstation, and (routed) the router between them."""

    robot: Host
    workstation: Host
    routed: bool
    namespaces: list[str] = field(default_factory=list)

    def env(self, host: Host, base: dict[str, str]) -> dict[str, str]:
        """The environment for a process on ``host``: DDS over the test link only."""
        env = {**base, **DDS_ENV}
        env.pop("ROS_STATIC_PEERS", None)
        if self.routed:
            env["ROS_STATIC_PEERS"] = host.peer
        return env

    def link(self, up: bool) -> None:
        """Plug or pull the robot's cable: its interface up or down (the peer loses carrier)."""
        ip("-n", self.robot.netns, "link", "set", self.robot.iface, "up" if up else "down")
        if up and self.routed:  # routes through a downed interface are gone; put the robot's back
            ip("-n", self.robot.netns, "route", "replace", "10.200.0.8/30", "via", "10.200.0.6")

    def link_is_up(self) -> bool:
        out = ip("-n", self.robot.netns, "-br", "link", "show", self.robot.iface).stdout
        return " UP " in f" {out} "


def _make(names: list[str]) -> None:
    for name in names:
        ip("netns", "add", name)
        ip("-n", name, "link", "set", "lo", "up")


def _veth(ns_a: str, ns_b: str, if_a: str, if_b: str, addr_a: str, addr_b: str) -> None:
    ip("link", "add", if_a, "netns", ns_a, "type", "veth", "peer", "name", if_b, "netns", ns_b)
    ip("-n", ns_a, "addr", "add", addr_a, "dev", if_a)
    ip("-n", ns_b, "addr", "add", addr_b, "dev", if_b)
    ip("-n", ns_a, "link", "set", if_a, "up")
    ip("-n", ns_b, "link", "set", if_b, "up")
    _wait_up(ns_a, if_a)
    _wait_up(ns_b, if_b)


#: How long a new veth end may take to come up (carrier on both ends), s: a guard, not a timing.
LINK_UP_S = 10.0


def _wait_up(ns: str, iface: str) -> None:
    """Wait until ``iface`` in ``ns`` is operationally UP (both veth ends up) before anything starts.

    Without this wait the realtime cable-pull set-up failed here about one time in two: the
    workstation launcher's own participant never received the plant's /task/config, while a fresh
    participant started beside it 20 s later got it at once. With it, 5 of 5 set-ups came up. The
    wait is a few ms; the cause inside Fast DDS (which interfaces a participant takes at creation)
    is a hypothesis, not shown."""
    deadline = time.monotonic() + LINK_UP_S
    while time.monotonic() < deadline:
        state = ip("-n", ns, "-br", "link", "show", iface, check=False).stdout.split()
        if len(state) > 1 and state[1] == "UP":
            return
        time.sleep(0.02)
    raise RuntimeError(f"{iface} in {ns} did not come up within {LINK_UP_S:g} s")


@contextmanager
def network(*, routed: bool = False) -> Iterator[Network]:
    """A fresh robot/workstation network; everything inside is killed and removed on exit."""
    remove_stale()
    tag = f"{PREFIX}{os.getpid()}n{next(_COUNTER)}"
    robot_ns, ws_ns, router_ns = tag + "r", tag + "w", tag + "x"
    names = [robot_ns, ws_ns, *([router_ns] if routed else [])]
    made: list[str] = []
    try:
        for name in names:
            _make([name])
            made.append(name)
        if routed:
            _veth(robot_ns, router_ns, "veth0", "veth0", "10.200.0.5/30", "10.200.0.6/30")
            _veth(ws_ns, router_ns, "veth0", "veth1", "10.200.0.10/30", "10.200.0.9/30")
            ip("-n", robot_ns, "route", "add", "10.200.0.8/30", "via", "10.200.0.6")
            ip("-n", ws_ns, "route", "add", "10.200.0.4/30", "via", "10.200.0.9")
            subprocess.run(["ip", "netns", "exec", router_ns, "sysctl", "-qw", "net.ipv4.ip_forward=1"],
                           check=True, timeout=30)
            robot = Host(robot_ns, "veth0", "10.200.0.5", "10.200.0.10")
            ws = Host(ws_ns, "veth0", "10.200.0.10", "10.200.0.5")
        else:
            _veth(robot_ns, ws_ns, "veth0", "veth0", "10.200.0.1/30", "10.200.0.2/30")
            robot = Host(robot_ns, "veth0", "10.200.0.1", "10.200.0.2")
            ws = Host(ws_ns, "veth0", "10.200.0.2", "10.200.0.1")
        yield Network(robot, ws, routed, list(made))
    finally:
        for name in made:
            kill_namespace_processes(name)
        deadline = time.monotonic() + 10
        while any(ip("netns", "pids", n, check=False).stdout.split() for n in made) and time.monotonic() < deadline:
            time.sleep(0.1)
        for name in made:
            ip("netns", "del", name, check=False)
