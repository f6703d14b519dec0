"""B14 (raw CDR against message objects on the /joint_states hop) at its quick size, so it cannot rot (no
timings asserted)."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import b14_raw_cdr  # noqa: E402
import run as bench_run  # noqa: E402


def test_raw_cdr_benchmark_b14_times_both_ways_encode_decode_and_the_hop() -> None:
    assert "b14_raw_cdr:run" in bench_run.BENCHMARKS
    r = b14_raw_cdr.run(quick=True)
    assert r["id"] == "B14" and all(k in r for k in bench_run.REQUIRED)
    for way in ("message objects", "raw CDR"):
        assert r["codec_us"][way]["encode"] > 0 and r["codec_us"][way]["decode"] > 0
        for where in ("one process", "two processes"):
            assert r["hop_us"][where][way]["cpu"] > 0 and r["hop_us"][where][way]["wall"] > 0
    assert "raw" in r["measured"] and isinstance(r["met"], bool)
