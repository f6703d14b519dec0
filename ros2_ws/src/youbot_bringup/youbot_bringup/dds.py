"""The Fast DDS settings a networked launch ships: a reliable link repairs a lost message in 0.1 s.

Fast DDS' reliable writers announce what they have sent (an RTPS HEARTBEAT) every 3 s by default;
a reader learns of a lost UDP datagram only then, and delivers nothing newer from that writer until
the gap is repaired. Over a network (``youbot-launch --network``: UDP, where a loaded receiver or a
pulled cable loses datagrams) that meant:

- after a cable pull, up to 3 s before the controller saw the plant's states again (tests/distributed:
  the realtime pull's "controller_node speaks again" came after the end of a 5 s run);
- at the end of a run, the recorder's drain (0.3 s of quiet) closing the bag while the last second of
  the controller's and trajectory's messages still waited behind a gap (two lockstep runs across the
  link, one of them 90 messages short, compared DIFFERENT).

:data:`HEARTBEAT_PERIOD_S` makes every data writer announce ten times a second instead. The
launcher writes :func:`profile_xml` to the run directory and points Fast DDS at it
(``FASTRTPS_DEFAULT_PROFILES_FILE``, Fast DDS 2.x as in Jazzy; ``FASTDDS_DEFAULT_PROFILES_FILE``,
3.x), unless the user has set either: a profile of one's own wins. QoS set by ROS (reliability,
history, durability) is not touched; a default profile only fills what ROS leaves to the middleware.
"""

from __future__ import annotations

import os
from pathlib import Path

from youbot_core.stamps import ns_to_stamp, seconds_to_ns

#: Every data writer's heartbeat period, s (Fast DDS default: 3 s).
HEARTBEAT_PERIOD_S = 0.1
#: The environment variables through which Fast DDS finds a default XML profile (2.x, 3.x).
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def profile_xml(heartbeat_period_s: float = HEARTBEAT_PERIOD_S) -> str:
    """The default profile: data writers with a ``heartbeat_period_s`` heartbeat.

    >>> "<nanosec>100000000</nanosec>" in profile_xml(0.1), "<sec>2</sec>" in profile_xml(2.5)
    (True, True)
    """
    sec, nanosec = ns_to_stamp(seconds_to_ns(heartbeat_period_s))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by youbot-launch (youbot_bringup/dds.py): the default profile of a networked launch. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="youbot_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>{sec}</sec>
          <nanosec>{nanosec}</nanosec>
        </heartbeatPeriod>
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
