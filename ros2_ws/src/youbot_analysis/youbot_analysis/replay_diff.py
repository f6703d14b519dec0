"""youbot-replay's verdict: the replayed node's outputs against the recording's, signal by signal.

The signals are compared with youbot-analyze --compare's machinery (:mod:`youbot_analysis.compare`).
The recording holds every node's /diagnostics; only the statuses of the node under test count
(their names begin ``NAME:``). A signal's time is its header stamp, else the log time: the replay
logs an unstamped output at the tick it was feeding, the recording at the recorder's clock, which
lags at start-up, so the replay is the first side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from youbot_bag.bag_play import RawBag
from youbot_bag.errors import BagError

from youbot_core.stamps import stamp_to_ns
from youbot_ros import topics

from youbot_analysis.bag import Bag, read_bag
from youbot_analysis.compare import DIFFERENT, SignalDiff, compare_bags, render

DIAGNOSTICS = topics.spec(topics.DIAGNOSTICS).path


def own_status(msg: Any, name: str) -> bool:
    """Whether a DiagnosticArray carries a status of node ``name`` ('controller_node: joint_limit')."""
    return any(s.name.startswith(name + ":") for s in msg.status)


def stamp_or_time_ns(msg: Any, time_ns: int) -> int:
    """A message's header stamp, else its log time (ns): the tick it belongs to."""
    header = getattr(msg, "header", None)
    return time_ns if header is None else stamp_to_ns(header.stamp.sec, header.stamp.nanosec)


def recorded_outputs(bag: RawBag, outputs: Sequence[str], name: str, until_ns: int | None = None) -> Bag:
    """The recording's messages on ``outputs`` as an analysis Bag; /diagnostics: ``name``'s own only;
    with ``until_ns``, only those of the ticks up to that stamp."""
    out = Bag(bag.path, topics={t: [] for t in outputs}, msgtypes={t: bag.channels[t].msgtype for t in outputs})
    for m in bag.messages:
        if m.topic in out.topics:
            msg = bag.deserialize(m.data, bag.channels[m.topic].msgtype)
            if until_ns is not None and stamp_or_time_ns(msg, m.time_ns) > until_ns:
                continue
            if m.topic != DIAGNOSTICS or own_status(msg, name):
                out.topics[m.topic].append((m.time_ns, msg))
    return out


def first_divergence(diffs: Sequence[SignalDiff]) -> SignalDiff | None:
    """The diverging signal that diverges first (by time, then topic and signal), or None."""
    bad = [d for d in diffs if d.verdict == DIFFERENT]
    key = lambda d: (math.inf if d.first_divergence_s is None else d.first_divergence_s, d.topic, d.signal)  # noqa: E731
    return min(bad, key=key) if bad else None


def compare_replay(replayed: Path, recording: RawBag, outputs: Sequence[str], name: str,
                   tol: float, until_ns: int | None = None) -> tuple[bool, str, str]:
    """(identical within ``tol``?, the table, the verdict) of the bag ``replayed`` against ``recording``'s ``outputs``;
    with ``until_ns`` (a truncated recording's last complete tick), both sides up to that tick only."""
    try:
        ours = read_bag(replayed)
    except BagError:  # the replay's recorder wrote it: empty, the node published nothing at all
        ours = Bag(replayed)
    if until_ns is not None:
        for t in list(ours.topics):
            ours.topics[t] = [(t_ns, m) for t_ns, m in ours.topics[t] if stamp_or_time_ns(m, t_ns) <= until_ns]
    recorded = recorded_outputs(recording, outputs, name, until_ns)
    for t in outputs:  # a topic the node never published is an empty one, not a missing one
        ours.topics.setdefault(t, [])
        ours.msgtypes.setdefault(t, recorded.msgtypes[t])
    diffs = compare_bags(ours, recorded, tol)
    first = first_divergence(diffs)
    upto = "" if until_ns is None else f" up to its last complete tick, t = {until_ns * 1e-9:.4f} s (the bag is truncated)"
    if first is None:
        return True, render(diffs, tol), (f"IDENTICAL to the recording{upto} within --tol {tol:g} on "
                                          f"{', '.join(outputs)}")
    at = "-" if first.first_divergence_s is None else f"{first.first_divergence_s:.4f} s"
    n = sum(d.verdict == first.verdict for d in diffs)
    topics = sorted({d.topic for d in diffs if d.verdict == first.verdict})
    return False, render(diffs, tol), (f"DIFFERENT{upto}: first divergence {first.topic} {first.signal} at {at} (max |a-b| "
                                      f"{first.max_abs_diff:.3g}{'; ' + first.note if first.note else ''}); "
                                      f"{n} signals beyond --tol {tol:g} on {', '.join(topics)}")
