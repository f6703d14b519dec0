"""B10: what storing the offered QoS (``offered_qos_profiles``) would cost the recorder's bag (issue 16).

The recorder opens its bag with one connection per recorded topic and closes it when the graph
stops (the launcher's 5 s shutdown budget, shared with the scene, B9). It stores no QoS today:
rosbags' writer dumps each connection's profiles with ruamel.yaml when the connection is added
(into the MCAP channel's metadata) and again, nested, into ``metadata.yaml`` at close. This times
the recorder's own connections (``youbot_bag.recorded.RECORDED_TOPICS``, the registry's profile
each, ``youbot_bag.bag_qos``) through open + add_connection and through close, three ways:

- ``none``: what ships;
- ``full``: the profiles given to ``add_connection`` (channel metadata and metadata.yaml);
- ``channel``: given to ``add_connection``, then dropped from the connection before close, so only
  the MCAP channels carry them (what ``ros2 bag play`` and ``youbot-bag-play`` read) and the close
  is the shipped one.

No messages are written: both dumps are per connection, not per message.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

#: The cost added to the close, as a fraction of the launcher's shutdown budget, that storing the QoS may take.
#: Judged on the 'full' way: ``ros2 bag play`` reads a bag's QoS from metadata.yaml when there is one.
CLOSE_SHARE = 0.05


def write_bag(path: Path, way: str) -> tuple[float, float]:
    """Open a bag at ``path`` with the recorder's connections, QoS stored the ``way`` given, and close it: (open s, close s)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from youbot_bag.bag_qos import graph_profile, to_bag_qos
    from youbot_bag.recorded import RECORDED_TOPICS
    from youbot_bag.writer import BAG_VERSION
    from youbot_bag.typestore import typestore

    store = typestore()
    t0 = time.perf_counter()
    writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    for topic, msgtype in RECORDED_TOPICS:
        offered = [] if way == "none" else [to_bag_qos(graph_profile(topic))]
        conn = writer.add_connection(topic, msgtype, typestore=store, offered_qos_profiles=offered)
        if way == "channel":
            conn.ext.offered_qos_profiles.clear()  # written into the channel; not into metadata.yaml
    t1 = time.perf_counter()
    writer.close()
    t2 = time.perf_counter()
    return t1 - t0, t2 - t1


def _one(tmp: Path, way: str) -> tuple[float, float]:
    path = Path(tempfile.mkdtemp(dir=tmp))
    try:
        return write_bag(path / "bag", way)
    finally:
        shutil.rmtree(path)


def run(quick: bool = False) -> dict:
    from youbot_bag.recorded import RECORDED_TOPICS
    from youbot_bringup.launcher import STOP_TIMEOUT_S

    tmp = Path(tempfile.mkdtemp())
    repeats = 3 if quick else 15
    ways = ("none", "full", "channel")
    times = {w: [] for w in ways}
    load0 = os.getloadavg()[0]
    for _ in range(repeats):  # interleaved: the machine's load drifts alike for the three
        for way in ways:
            times[way].append(_one(tmp, way))
    shutil.rmtree(tmp)
    med = {w: tuple(float(np.median([t[i] for t in times[w]])) for i in (0, 1)) for w in ways}
    extra = {w: (med[w][0] - med["none"][0], med[w][1] - med["none"][1]) for w in ways}
    text = "; ".join(f"{w}: open {med[w][0] * 1e3:.0f} ms, close {med[w][1] * 1e3:.0f} ms" for w in ways)
    load1 = os.getloadavg()[0]
    return {
        "id": "B10",
        "what": f"offered QoS in the recorder's bag ({len(RECORDED_TOPICS)} connections): rosbags open + "
                f"add_connection and close, without, with (channels and metadata.yaml), channels only; "
                f"median of {repeats}",
        "measured": f"{text}; load average {load0:.1f} at the start, {load1:.1f} at the end, on {os.cpu_count()} cores",
        "seconds": {w: {"open": med[w][0], "close": med[w][1]} for w in ways},
        "extra_s": {w: {"open": extra[w][0], "close": extra[w][1]} for w in ways},
        "target": f"the stored QoS adds <= {CLOSE_SHARE * 100:.0f}% of the {STOP_TIMEOUT_S:g} s shutdown budget "
                  "to the close (the 'full' way, the one ros2 bag play reads)",
        "met": extra["full"][1] <= CLOSE_SHARE * STOP_TIMEOUT_S,
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(quick=False), indent=1))
