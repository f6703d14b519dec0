"""The Fast DDS settings every launch ships: peers found in a tenth of a second, a lost message repaired in 0.1 s.

Two Fast DDS defaults cost a launch seconds, on one machine as over a network:

- **Discovery.** A participant announces itself five times, 0.1 s apart, when it is created, and then
  every 3 s. The launch's processes come up over a second or two (their imports); one created after
  another's first announcements learned of it only at that one's next periodic announcement: on this
  2-core machine the plant's first tick came 3.2 s after the trajectory's plan, 1.4 s with
  :data:`INITIAL_ANNOUNCEMENTS` (every 0.1 s for 3 s) and :data:`ANNOUNCEMENT_PERIOD_S`.
- **Repair.** Reliable writers announce what they have sent (an RTPS HEARTBEAT) every 3 s; a reader
  learns of a lost sample (a UDP datagram a loaded receiver dropped, a full shared-memory port, a
  pulled cable) only then, and delivers nothing newer from that writer until the gap is repaired. A
  writer waiting for its readers' acknowledgements (a node's exit, ``youbot_ros.main.flush``) waits
  for them just as long. That meant a shut-down of 3.8 s instead of 1.3 s after the plant's last
  tick; after a cable pull, up to 3 s before the controller saw the plant's states again
  (tests/distributed); at the end of a networked run, the recorder's drain (0.3 s of quiet) closing
  the bag while the last second of the controller's messages still waited behind a gap; on one
  machine under load, a recorder 113 ticks behind on five topics (tests/reliability/test_supervision.py).
  :data:`HEARTBEAT_PERIOD_S` makes every data writer announce ten times a second instead.

(The seconds are the short task's, ``make bench``'s B11 times the demo with them.) The launcher writes
:func:`profile_xml` to the run directory and points Fast DDS at it (``FASTRTPS_DEFAULT_PROFILES_FILE``,
Fast DDS 2.x as in Jazzy; ``FASTDDS_DEFAULT_PROFILES_FILE``, 3.x), unless the user has set either: a
profile of one's own wins. QoS set by ROS (reliability, history, durability) and the discovery range
(``ROS_AUTOMATIC_DISCOVERY_RANGE``, the peers) are not touched; a default profile only fills what ROS
leaves to the middleware.
"""

from __future__ import annotations

import os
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


def profile_xml(heartbeat_period_s: float = HEARTBEAT_PERIOD_S,
                initial_announcements: tuple[int, float] = INITIAL_ANNOUNCEMENTS,
                announcement_period_s: float = ANNOUNCEMENT_PERIOD_S) -> str:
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
<!-- Written by youbot-launch (youbot_bringup/dds.py): the default profile of a launch. -->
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


def use_profile(out: Path, env: dict[str, str] | None = None) -> Path | None:
    """Write the profile to ``out/fastdds.xml`` and set it in ``env`` (default: this process's environment).

    Returns its path, or None when ``env`` names a profile already (left as it is).
    """
    env = os.environ if env is None else env
    if any(env.get(name) for name in PROFILE_VARIABLES):
        return None
    path = (out / "fastdds.xml").resolve()
    path.write_text(profile_xml(), encoding="utf-8")
    for name in PROFILE_VARIABLES:
        env[name] = str(path)
    return path
