"""The one way our tools write a bag: a Jazzy rosbag2 directory (metadata v9, MCAP storage) that
``ros2 bag play`` reads as it reads its own.

rosbags' Writer stores what rosbag2 needs (``offered_qos_profiles`` per topic, given with each
connection; ``starting_time`` and ``duration``, the first and last log times), but it names itself
as the distribution (``ros_distro: rosbags``) in ``metadata.yaml`` and in the MCAP's ``rosbag2``
metadata record. :func:`close` writes :data:`ROS_DISTRO` in both places, the distribution whose
message definitions the bag's schemas are (:data:`youbot_bag.typestore.STORE`). The recorder and
``youbot-bag-recover`` write through here.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from youbot_bag.typestore import STORE

#: rosbag2 metadata version of Jazzy.
BAG_VERSION = 9
#: The distribution the bag's message definitions come from ('ROS2_JAZZY' -> 'jazzy').
ROS_DISTRO = STORE.name.removeprefix("ROS2_").lower()
_ROSBAGS_DISTRO = re.compile(r"^(\s*)ros_distro: rosbags$", re.MULTILINE)


def with_distro(metadata: str) -> str:
    """rosbags' metadata YAML with :data:`ROS_DISTRO` as its ``ros_distro``; ValueError if it has no such line.

    >>> with_distro("a: 1\\n  ros_distro: rosbags\\n")
    'a: 1\\n  ros_distro: jazzy\\n'
    """
    text, found = _ROSBAGS_DISTRO.subn(rf"\g<1>ros_distro: {ROS_DISTRO}", metadata)
    if found != 1:
        raise ValueError(f"expected one 'ros_distro: rosbags' line in rosbags' metadata, found {found}")
    return text


def open_writer(path: Path) -> Any:
    """A new, open rosbags Writer of a v9 rosbag2 directory with MCAP storage at ``path`` (must not exist)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    return writer


def close(writer: Any) -> None:
    """Close ``writer`` (summary, footer, metadata.yaml) with the real ``ros_distro`` in the MCAP and in metadata.yaml."""
    storage = writer.storage
    close_storage = storage.close
    storage.close = lambda version, metadata: close_storage(version, with_distro(metadata))
    writer.close()
    meta: Path = writer.metapath
    meta.write_text(with_distro(meta.read_text(encoding="utf-8")), encoding="utf-8")
