"""The one rosbags typestore: ROS 2 Jazzy's message definitions, built once per process.

The recorder and the recovery write with it, and the reader decodes with it; for a bag with types
it lacks, :func:`extended` gives a copy that has the bag's own definitions too (the shared store is
never changed). Building a store takes about a second, hence one.
"""

from __future__ import annotations

import functools
from typing import Any

from rosbags.typesys import Stores, get_typestore

STORE = Stores.ROS2_JAZZY


@functools.cache
def typestore() -> Any:
    """The shared Jazzy typestore (rosbags' ``Typestore``)."""
    return get_typestore(STORE)


def extended(types: dict[str, Any]) -> Any:
    """A new Jazzy typestore with ``types`` (name -> rosbags field definitions, none of Jazzy's) registered too."""
    store = get_typestore(STORE)
    store.register(types)
    return store
