"""The Fast DDS settings every launch ships: peers found in a tenth of a second, a lost message repaired in 0.1 s.

Two Fast DDS defaults cost a launch seconds, on one machine as over a network:

- **Discovery.** A participant announces itself five times, 0.1 s apart, when it is created, and then
  every 3 s. The launch's processes come up over a second or two (their imports); one created after
  another's first announcements learned of it only at that one's next periodic announcement, and the
  plant's first tick waited for it. :data:`INITIAL_ANNOUNCEMENTS` (every 0.1 s for 3 s) and
  :data:`ANNOUNCEMENT_PERIOD_S` find it at once.
- **Repair.** Reliable writers announce what they have sent (an RTPS HEARTBEAT) every 3 s; a reader
  learns of a lost sample (a UDP datagram a loaded receiver dropped, a full shared-memory port, a
  pulled cable) only then, and delivers nothing newer from that writer until the gap is repaired. A
  writer waiting for its readers' acknowledgements (a node's exit, ``youbot_ros.main.flush``) waits
  for them just as long. That meant a slow shut-down after the plant's last tick; after a cable
  pull, up to 3 s before the controller saw the plant's states again
  (tests/distributed); at the end of a networked run, the recorder's drain (0.3 s of quiet) closing
  the bag while the last second of the controller's messages still waited behind a gap; on one
  machine under load, a recorder 113 ticks behind on five topics (tests/reliability/test_supervision.py).
  :data:`HEARTBEAT_PERIOD_S` makes every data writer announce ten times a second instead.

``make bench``'s B15 times a launch's phases with this profile and with Fast DDS' defaults (the README's
benchmark table).

Every process of ours takes it unless the user has set a profile of one's own (``FASTRTPS_DEFAULT_PROFILES_FILE``,
Fast DDS 2.x as in Jazzy, or ``FASTDDS_DEFAULT_PROFILES_FILE``, 3.x): :func:`ensure_profile`, called before
``rclpy.init`` by every node's main (:func:`youbot_ros.main.run_node`, so ``ros2 run`` and ``ros2 launch`` too), the
recorder, bag play and youbot-replay, writes it once to :func:`default_profile_path` (in ROS's home, ``~/.ros``)
and points this process (and what it starts) at it. ``youbot-launch`` writes a copy into its run directory
(:func:`use_profile`, ``DIR/fastdds.xml``), a record of the settings the run had, and points the graph at that.
A default profile only fills what ROS leaves to the middleware: QoS set by ROS (reliability, history, durability)
and the discovery range (``ROS_AUTOMATIC_DISCOVERY_RANGE``, the peers) are not touched.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import tempfile
from collections.abc import Mapping, MutableMapping
from pathlib import Path

from youbot_core.stamps import ns_to_stamp, seconds_to_ns

#: Every data writer's heartbeat period, s (Fast DDS default: 3 s).
HEARTBEAT_PERIOD_S = 0.1
#: A new participant's announcements: how many, how far apart (s); Fast DDS default: 5, 0.1 s.
INITIAL_ANNOUNCEMENTS = (30, 0.1)
#: A participant's periodic announcement after those, s (Fast DDS default: 3 s; its lease stays 20 s).
ANNOUNCEMENT_PERIOD_S = 1.0
#: The environment variables through which Fast DDS finds a default XML profile (2.x, 3.x).
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def duration_xml(tag: str, seconds: float) -> str:
    """A Fast DDS XML duration element.

    >>> duration_xml("period", 2.5)
    '<period><sec>2</sec><nanosec>500000000</nanosec></period>'
    """
    sec, nanosec = ns_to_stamp(seconds_to_ns(seconds))
    return f"<{tag}><sec>{sec}</sec><nanosec>{nanosec}</nanosec></{tag}>"


def profile_xml(
    heartbeat_period_s: float = HEARTBEAT_PERIOD_S,
    initial_announcements: tuple[int, float] = INITIAL_ANNOUNCEMENTS,
    announcement_period_s: float = ANNOUNCEMENT_PERIOD_S,
) -> str:
    """The default profile: participants that announce themselves often, data writers with a ``heartbeat_period_s``
    heartbeat.

    >>> text = profile_xml(0.1)
    >>> "<heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>" in text
    True
    >>> "<count>30</count>" in text, "<leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>" in text
    (True, True)
    """
    count, period_s = initial_announcements
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by youbot_ros/dds.py: the default Fast DDS profile of the youBot graph's processes. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="youbot_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>{count}</count>
              {duration_xml("period", period_s)}
            </initialAnnouncements>
            {duration_xml("leaseAnnouncement", announcement_period_s)}
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="youbot_writer" is_default_profile="true">
      <times>
        {duration_xml("heartbeatPeriod", heartbeat_period_s)}
      </times>
    </data_writer>
  </profiles>
</dds>
"""


def default_profile_path(env: Mapping[str, str] | None = None) -> Path:
    """Where :func:`ensure_profile` keeps the profile: ROS's home (``ROS_HOME``, default ``~/.ros``, where ROS keeps
    its logs: the user's own, never a directory others can write), named by the content's hash (a changed profile
    never reuses an old file).

    >>> path = default_profile_path({"ROS_HOME": "/tmp/ros"})
    >>> path.parent, path.name.startswith("youbot-fastdds-")
    (PosixPath('/tmp/ros'), True)
    """
    env = os.environ if env is None else env
    digest = hashlib.sha256(profile_xml().encode("utf-8")).hexdigest()[:12]
    home = Path(env["ROS_HOME"]) if env.get("ROS_HOME") else Path.home() / ".ros"
    return home / f"youbot-fastdds-{digest}.xml"


def users_own(env: Mapping[str, str]) -> bool:
    """Whether ``env`` names a Fast DDS profile other than ours (:func:`default_profile_path`): the user's, which wins.

    >>> ours = str(default_profile_path({"ROS_HOME": "/tmp/ros"}))
    >>> users_own({}), users_own({"ROS_HOME": "/tmp/ros", "FASTRTPS_DEFAULT_PROFILES_FILE": ours})
    (False, False)
    >>> users_own({"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/my_profile.xml"})
    True
    """
    named = [env[name] for name in PROFILE_VARIABLES if env.get(name)]
    if not named:
        return False
    try:
        ours = str(default_profile_path(env))
    except (KeyError, RuntimeError):  # no home directory: nothing of ours can be named
        return True
    return any(path != ours for path in named)


def _point_at(path: Path, env: MutableMapping[str, str]) -> None:
    for name in PROFILE_VARIABLES:
        env[name] = str(path)


def _write(path: Path) -> None:
    """Write the profile to ``path`` atomically (processes starting together may race to write it)."""
    text = profile_xml()
    try:
        if path.read_text(encoding="utf-8") == text:
            return
    except OSError:
        pass
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as out:
        out.write(text)
    os.replace(tmp, path)


def ensure_profile(env: MutableMapping[str, str] | None = None) -> Path | None:
    """Point ``env`` (default: this process's environment, before ``rclpy.init``) at our profile, written to
    :func:`default_profile_path`; None, and nothing changed, when it names a profile of the user's own (or there is
    no home to write ours to: then Fast DDS' defaults, rather than not running)."""
    env = os.environ if env is None else env
    if users_own(env):
        return None
    try:
        path = default_profile_path(env)
        _write(path)
    except (OSError, KeyError, RuntimeError):  # a read-only or missing home directory
        return None
    _point_at(path, env)
    return path


def use_profile(out: Path, env: MutableMapping[str, str] | None = None) -> Path | None:
    """Write the profile to ``out/fastdds.xml`` and point ``env`` (default: this process's environment) at it.

    Returns its path, or None when ``env`` names a profile of the user's own (left as it is).
    """
    env = os.environ if env is None else env
    if users_own(env):
        return None
    path = (out / "fastdds.xml").resolve()
    path.write_text(profile_xml(), encoding="utf-8")
    _point_at(path, env)
    return path


def add_network_argument(parser: argparse.ArgumentParser) -> None:
    """``--network``: every command that starts a DDS participant keeps it on loopback unless given this."""
    parser.add_argument(
        "--network",
        action="store_true",
        help="allow DDS discovery beyond this machine (default: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST)",
    )


def keep_on_loopback(network: bool, env: MutableMapping[str, str] | None = None) -> None:
    """Unless ``network``, set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` in ``env`` (default: this process's
    environment, which its children inherit): Fast DDS multicasts onto the network otherwise.

    >>> env = {}
    >>> keep_on_loopback(False, env); env
    {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    >>> env = {}
    >>> keep_on_loopback(True, env); env
    {}
    """
    if not network:
        (os.environ if env is None else env)["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
