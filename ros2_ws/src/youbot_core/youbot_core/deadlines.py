"""Deadline counts of a per-tick latency in a fixed histogram: count, misses over a threshold, p50/p99.

A node on a wall-clock loop (realtime mode) adds one latency a tick (the plant: its tick's start
against its schedule; the controller: its handling of the tick) and reports the summary on its
/diagnostics. Memory is fixed at construction: a list of bin counts, log-spaced from ``LOW_NS`` to
``HIGH_NS`` with ``BINS_PER_DECADE`` bins a decade (each bin 12 % wide), one underflow bin below
(a latency of zero or less, a timer that fired on time to the microsecond) and one overflow bin
above. Adding a sample is one ``log10`` and two integer increments: no list grows, no string is made.

A quantile is the upper edge of the bin it falls in, or the largest latency seen if that is less (a
bound: the true value is at most 12 % less). A miss is a latency over the threshold, or an event
that never came (:meth:`DeadlineCounter.add_missing`: a command that had not arrived when the next
tick began), which has no latency and counts into ``count`` and ``misses`` only.
"""

from __future__ import annotations

import math

#: The histogram's range, ns: 1 µs to 10 s.
LOW_NS = 1_000
HIGH_NS = 10_000_000_000
#: Bins per decade of latency (10 ** (1/20) = 1.122: each bin 12 % wide).
BINS_PER_DECADE = 20
_DECADES = round(math.log10(HIGH_NS / LOW_NS))
_LOG_LOW = math.log10(LOW_NS)
N_BINS = _DECADES * BINS_PER_DECADE + 2  #: the log bins, the underflow bin (index 0) and the overflow bin (last)


def bin_of(latency_ns: float) -> int:
    """The histogram bin of ``latency_ns``: 0 below ``LOW_NS``, ``N_BINS - 1`` at ``HIGH_NS`` or above.

    >>> bin_of(0), bin_of(999), bin_of(1_000), bin_of(1_123), bin_of(10_000), bin_of(10**10), N_BINS
    (0, 0, 1, 2, 21, 141, 142)
    """
    if latency_ns < LOW_NS:
        return 0
    if latency_ns >= HIGH_NS:
        return N_BINS - 1
    return 1 + int((math.log10(latency_ns) - _LOG_LOW) * BINS_PER_DECADE)


def upper_edge_ns(index: int) -> float:
    """The upper edge of bin ``index`` (ns): ``LOW_NS`` · 10^(index / BINS_PER_DECADE); the overflow bin's is inf.

    >>> upper_edge_ns(0), round(upper_edge_ns(1)), round(upper_edge_ns(20)), upper_edge_ns(N_BINS - 1)
    (1000.0, 1122, 10000, inf)
    """
    if index >= N_BINS - 1:
        return math.inf
    return LOW_NS * 10.0 ** (index / BINS_PER_DECADE)


class DeadlineCounter:
    """One latency's counts against ``threshold_ns`` (see the module).

    >>> c = DeadlineCounter(threshold_ns=500_000)
    >>> for latency_us in (100, 120, 130, 140, 900):
    ...     c.add(latency_us * 1_000)
    >>> c.add_missing()
    >>> c.count, c.misses, c.samples
    (6, 2, 5)
    >>> round(c.quantile_ns(0.5)), round(c.quantile_ns(0.99)), c.max_ns
    (141254, 900000, 900000)
    >>> sorted(c.summary().items())  # doctest: +NORMALIZE_WHITESPACE
    [('count', '6'), ('max_ms', '0.900'), ('misses', '2'), ('missing', '1'), ('p50_ms', '0.141'),
     ('p99_ms', '0.900'), ('threshold_ms', '0.500')]
    >>> DeadlineCounter(threshold_ns=1).summary()["p99_ms"]  # nothing yet
    'nan'
    """

    def __init__(self, threshold_ns: float) -> None:
        if not threshold_ns > 0:
            raise ValueError(f"a deadline threshold must be > 0 ns, got {threshold_ns!r}")
        self.threshold_ns = float(threshold_ns)
        self.bins = [0] * N_BINS
        self.count = 0  #: events: samples and missing ones
        self.misses = 0  #: samples over the threshold, and missing events
        self.samples = 0  #: events with a latency (in the histogram)
        self.max_ns = 0.0  #: the largest latency added

    def add(self, latency_ns: float) -> None:
        """One event of ``latency_ns`` (a miss if over the threshold)."""
        self.bins[bin_of(latency_ns)] += 1
        self.count += 1
        self.samples += 1
        if latency_ns > self.threshold_ns:
            self.misses += 1
        if latency_ns > self.max_ns:
            self.max_ns = latency_ns

    def add_missing(self) -> None:
        """One event that did not happen in time (no latency): a miss."""
        self.count += 1
        self.misses += 1

    def quantile_ns(self, q: float) -> float:
        """The ``q`` quantile (0..1) of the latencies added, as its bin's upper edge or the largest latency
        seen if less (ns); nan before the first sample."""
        if not self.samples:
            return math.nan
        rank = max(1, math.ceil(q * self.samples))
        seen = 0
        for index, n in enumerate(self.bins):
            seen += n
            if seen >= rank:
                return min(upper_edge_ns(index), self.max_ns)
        return self.max_ns  # unreachable: the bins add up to samples

    def summary(self) -> dict[str, str]:
        """The diagnostic key/values: count, misses, threshold, p50, p99 and max (ms), and the events missing."""
        return {
            "count": str(self.count),
            "misses": str(self.misses),
            "threshold_ms": f"{self.threshold_ns * 1e-6:.3f}",
            "p50_ms": f"{self.quantile_ns(0.5) * 1e-6:.3f}",
            "p99_ms": f"{self.quantile_ns(0.99) * 1e-6:.3f}",
            "max_ms": f"{self.max_ns * 1e-6:.3f}",
            "missing": str(self.count - self.samples),
        }
