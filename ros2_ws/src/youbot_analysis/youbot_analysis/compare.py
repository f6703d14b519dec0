"""Comparing two recorded runs topic by topic and signal by signal.

Every numeric field of every message is a signal (``/joint_states.position[3]``,
``/ee_error.twist.linear.x``, ...). Messages are paired in order per topic; a signal's
time is the header stamp if the message has one, else its log time.

Messages of one topic that share a stamp come from different publishers (``/diagnostics``:
the plant and the controller both report at t_k) and reach the recorder in either order, so
they are compared in a deterministic order: by stamp, then by the publisher's identity the
message carries (a diagnostic status's ``name``), then by content (:func:`canonical_order`).
Messages without a stamp keep their recorded order: their log time is the recorder's clock when
they arrived, which several of one publisher's messages can share (at start-up, or on replay).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from youbot_core.stamps import stamp_to_ns

from youbot_analysis.bag import Bag

IDENTICAL, WITHIN, DIFFERENT = "identical", "within tolerance", "different"


@dataclass(frozen=True)
class SignalDiff:
    """One signal of one topic in both runs."""

    topic: str
    signal: str
    max_abs_diff: float  # inf when the signal is missing in one run or the counts differ
    first_divergence_s: float | None  # first time |a − b| > tol
    verdict: str
    note: str = ""


def flatten(msg: Any, prefix: str = "") -> dict[str, Any]:
    """Numeric, boolean and string leaves of a message by dotted path; arrays indexed ``[i]``."""
    out: dict[str, Any] = {}
    if hasattr(msg, "__dataclass_fields__"):
        for name in msg.__dataclass_fields__:
            if name != "__msgtype__":
                out.update(flatten(getattr(msg, name), f"{prefix}.{name}" if prefix else name))
    elif isinstance(msg, (list, tuple, np.ndarray)):
        for i, v in enumerate(msg):
            out.update(flatten(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = msg
    return out


def _time(log_ns: int, msg: Any) -> float:
    stamp = _stamp(msg)
    return log_ns * 1e-9 if stamp is None else stamp


def _identity(msg: Any) -> tuple:
    """Who published a message, where the message says so: the status names of a DiagnosticArray."""
    status = getattr(msg, "status", None)
    if isinstance(status, (list, tuple)):
        return tuple(str(getattr(s, "name", "")) for s in status)
    return ()


def _stamp(msg: Any) -> float | None:
    """The header stamp of a message, s; None when it has no header."""
    h = getattr(msg, "header", None)
    return None if h is None else stamp_to_ns(h.stamp.sec, h.stamp.nanosec) * 1e-9


def canonical_order(items: list[tuple[int, Any]]) -> list[tuple[int, Any]]:
    """``items`` (log time, message) with each run of equal stamps sorted by publisher identity, then content.

    Runs of distinct stamps keep their recorded order, so a topic with one publisher is unchanged;
    so do messages without a header (the order of an unstamped stream is the only order it has).

    >>> from types import SimpleNamespace as M
    >>> stamp = M(sec=1, nanosec=0)
    >>> a, b = M(header=M(stamp=stamp), status=[M(name="plant")]), M(header=M(stamp=stamp), status=[M(name="ctrl")])
    >>> [m.status[0].name for _, m in canonical_order([(5, a), (6, b)])]
    ['ctrl', 'plant']
    >>> [m.x for _, m in canonical_order([(80, M(x=2.0)), (80, M(x=1.0))])]  # unstamped, one log time
    [2.0, 1.0]
    """
    out: list[tuple[int, Any]] = []
    i = 0
    while i < len(items):
        j = i + 1
        t = _stamp(items[i][1])
        while t is not None and j < len(items) and _stamp(items[j][1]) == t:
            j += 1
        group = items[i:j]
        if len(group) > 1 and getattr(items[i][1], "header", None) is not None:
            group = sorted(group, key=lambda item: (_identity(item[1]), repr(sorted(flatten(item[1]).items()))))
        out.extend(group)
        i = j
    return out


def signal_distance(a: float, b: float) -> float:
    """|a - b|, where two NaNs and two equal infinities are the same signal (0) and one of them against a number
    is a difference (inf).

    >>> signal_distance(1.0, 1.5), signal_distance(float("inf"), float("inf")), signal_distance(float("nan"), 1.0)
    (0.5, 0.0, inf)
    >>> signal_distance(float("nan"), float("nan")), signal_distance(float("inf"), float("-inf"))
    (0.0, inf)
    """
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0
    d = abs(a - b)
    return math.inf if math.isnan(d) else d


def compare_topic(topic: str, a: list[tuple[int, Any]], b: list[tuple[int, Any]], tol: float) -> list[SignalDiff]:
    """Diffs of every signal of one topic, messages paired in :func:`canonical_order`."""
    a, b = canonical_order(a), canonical_order(b)
    n = min(len(a), len(b))
    rows_a = [flatten(m) for _, m in a[:n]]
    rows_b = [flatten(m) for _, m in b[:n]]
    times = [_time(t, m) for t, m in a[:n]]
    keys = sorted({k for r in rows_a + rows_b for k in r})
    out = []
    count_note = "" if len(a) == len(b) else f"message counts differ: {len(a)} vs {len(b)}"
    for key in keys:
        worst, first, mismatch = 0.0, None, False
        for t, ra, rb in zip(times, rows_a, rows_b):
            va, vb = ra.get(key), rb.get(key)
            if isinstance(va, (bool, np.bool_, int, float, np.integer, np.floating)) and \
                    isinstance(vb, (bool, np.bool_, int, float, np.integer, np.floating)):
                d = signal_distance(float(va), float(vb))
            else:
                d = 0.0 if va == vb else np.inf  # strings, or missing in one run
            if d > worst:
                worst = d
            if d > tol and first is None:
                first = t
            mismatch |= d > 0
        if count_note:
            worst, first = np.inf, first if first is not None else (times[-1] if times else 0.0)
        verdict = DIFFERENT if worst > tol else (WITHIN if mismatch else IDENTICAL)
        out.append(SignalDiff(topic, key, worst, first, verdict, count_note))
    if not keys:
        out.append(SignalDiff(topic, "(messages)", 0.0 if not count_note else np.inf, None,
                              IDENTICAL if not count_note else DIFFERENT, count_note))
    return out


def compare_bags(a: Bag, b: Bag, tol: float = 1e-9) -> list[SignalDiff]:
    """Diffs of every signal of every topic in either bag."""
    out = []
    for topic in sorted(set(a.topics) | set(b.topics)):
        if topic not in a.topics or topic not in b.topics:
            only = "A" if topic in a.topics else "B"
            out.append(SignalDiff(topic, "(topic)", np.inf, None, DIFFERENT, f"only in bag {only}"))
            continue
        out.extend(compare_topic(topic, a.topics[topic], b.topics[topic], tol))
    return out


def render(diffs: list[SignalDiff], tol: float, *, verbose: bool = False) -> str:
    """A table per topic: the worst signal of each topic, plus every signal that is not identical."""
    lines = [f"{'topic':<24} {'signal':<42} {'max |a-b|':>11} {'diverges at':>12}  verdict"]
    by_topic: dict[str, list[SignalDiff]] = {}
    for d in diffs:
        by_topic.setdefault(d.topic, []).append(d)
    for topic, ds in by_topic.items():
        show = ds if verbose else [d for d in ds if d.verdict != IDENTICAL]
        if not show:
            lines.append(f"{topic:<24} {f'all {len(ds)} signals':<42} {0.0:>11.3g} {'-':>12}  {IDENTICAL}")
            continue
        for d in show[:20]:
            at = "-" if d.first_divergence_s is None else f"{d.first_divergence_s:.4f} s"
            note = f"  ({d.note})" if d.note else ""
            lines.append(f"{topic:<24} {d.signal:<42} {d.max_abs_diff:>11.3g} {at:>12}  {d.verdict}{note}")
        if len(show) > 20:
            lines.append(f"{topic:<24} ... {len(show) - 20} more signals not identical")
    n_diff = sum(d.verdict == DIFFERENT for d in diffs)
    overall = DIFFERENT if n_diff else (WITHIN if any(d.verdict == WITHIN for d in diffs) else IDENTICAL)
    lines.append(f"overall: {overall} (tol {tol:g}; {n_diff} of {len(diffs)} signals beyond it)")
    return "\n".join(lines)
