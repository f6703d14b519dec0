"""B13 recorder writes: what each way of writing the bag costs the recorder, and what a SIGKILL may lose.

The messages are the default task's as the graph records them (a real ``simulate`` run written by
the analysis tests' bag writer, ``tests/youbot_analysis/bagfixture.py``, lift included), replayed into
rosbags' MCAP writer in their log order, as the recorder's callback hands them over. Timed: the
CPU seconds of the writes (the recorder's loop) and of the close, each way:

- ``chunk per message`` (shipped): every message closes its MCAP chunk and flushes the file;
- ``chunk per tick``: a chunk closed at each /clock (the shipped recorder dropped it: the executor
  may take /clock k+1 before /reference/current k, so a SIGKILL lost two ticks);
- ``buffered``: rosbags' own chunking (about 1 MiB), flushed when a chunk fills;
- ``append log``: each message appended to a raw log (length, time, topic, CDR) and flushed; the
  MCAP bag written from the log at close (what ``youbot-bag-recover`` would do after a crash).

The loss bound is what sits in the process after a flush: nothing, a tick, or a chunk of ticks.
Beside it the row gives the recorder's whole CPU per message in a real run (B3's recording case),
so the writes' share of it is a ratio measured in one run.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WAYS = ("chunk per message", "chunk per tick", "buffered", "append log")


def _messages(tmp: Path, quick: bool) -> list[tuple[str, str, int, bytes]]:
    sys.path.insert(0, str(ROOT / "tests" / "youbot_analysis"))
    from bagfixture import write_sim_bag

    from youbot_bag.reader import open_bag
    from youbot_core.sim_config import SimConfig, shipped_config
    from youbot_core.simulate import simulate

    cfg = SimConfig.from_file(shipped_config("default"))
    if quick:
        cfg = cfg.override("task", cube_initial=[0.6, 0.0, 0.0], cube_goal=[0.6, -0.25, 0.0])
    bag = write_sim_bag(tmp / "source", cfg, simulate(cfg), lift={"seq_hold_s": 2.0, "working_height_m": 0.2})
    with open_bag(bag) as reader:
        return [(topic, reader.topics[topic].msgtype, t, raw) for topic, t, raw in reader]


def write(way: str, messages: list[tuple[str, str, int, bytes]], out: Path) -> tuple[float, float, int]:
    """(CPU s of the writes, CPU s of the close, most messages a SIGKILL could lose) for one way."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from youbot_bag.typestore import typestore as jazzy

    typestore = jazzy()
    shutil.rmtree(out, ignore_errors=True)
    writer = Writer(out / "bag", version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    for topic, msgtype, _, _ in messages:
        if topic not in conns:
            conns[topic] = writer.add_connection(topic, msgtype, typestore=typestore)
    storage = writer.storage
    at_risk = unflushed = 0
    log = (out / "append.log").open("wb") if way == "append log" else None
    topic_ids = {topic: i for i, topic in enumerate(conns)}
    start = time.process_time()
    for topic, _, t, raw in messages:
        if log is not None:
            log.write(len(raw).to_bytes(4, "little") + t.to_bytes(8, "little") + topic_ids[topic].to_bytes(2, "little")
                      + raw)
            log.flush()
            continue
        if way == "chunk per tick" and topic == "/clock" and storage.chunk.bio.tell():
            storage.close_chunk()
            storage.bio.flush()
            unflushed = 0
        writer.write(conns[topic], t, raw)
        unflushed += 1
        if way == "chunk per message":
            storage.close_chunk()
            storage.bio.flush()
            unflushed = 0
        elif way == "buffered" and not storage.chunk.bio.tell():  # the writer just closed a full chunk
            storage.bio.flush()
            unflushed = 0
        at_risk = max(at_risk, unflushed)
    writes = time.process_time() - start
    start = time.process_time()
    if log is not None:
        log.close()
        by_id = {i: topic for topic, i in topic_ids.items()}
        data = (out / "append.log").read_bytes()
        pos = 0
        while pos < len(data):
            n, t, i = (int.from_bytes(data[pos:pos + 4], "little"), int.from_bytes(data[pos + 4:pos + 12], "little"),
                       int.from_bytes(data[pos + 12:pos + 14], "little"))
            writer.write(conns[by_id[i]], t, data[pos + 14:pos + 14 + n])
            pos += 14 + n
    writer.close()
    return writes, time.process_time() - start, at_risk


def _recorder_cpu_per_message(quick: bool) -> tuple[float, int] | None:
    """The recorder's CPU seconds and message count in one real recorded launch (None in quick mode)."""
    if quick:
        return None
    from graph_runs import bag_counts, cleanup, launch

    run = launch()
    try:
        return run["cpu_s"].get("recorder", 0.0), sum(bag_counts(Path(run["dir"]) / "bag").values())
    finally:
        cleanup(run)


def _ticks(n: float) -> str:
    """
    >>> _ticks(0.9), _ticks(312.6)
    ("a tick's worth", "about 313 ticks' worth")
    """
    return "a tick's worth" if round(n) <= 1 else f"about {round(n)} ticks' worth"


def run(quick: bool = False) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="youbot-b13-"))
    try:
        messages = _messages(tmp, quick)
        ticks = sum(1 for topic, *_ in messages if topic == "/clock")
        repeats = 1 if quick else 5
        results = {}
        for way in WAYS:
            runs = [write(way, messages, tmp / "out") for _ in range(repeats)]
            writes = sorted(r[0] for r in runs)[len(runs) // 2]
            close = sorted(r[1] for r in runs)[len(runs) // 2]
            results[way] = {"writes_s": writes, "close_s": close, "at_risk": runs[0][2],
                            "us_per_message": writes / len(messages) * 1e6}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    recorder = _recorder_cpu_per_message(quick)
    parts = []
    for way, r in results.items():
        per_tick = len(messages) / ticks
        risk = ("nothing it took" if r["at_risk"] <= 1 else
                f"up to {r['at_risk']} messages ({_ticks(r['at_risk'] / per_tick)})")
        parts.append(f"{way}: writes {r['writes_s']:.2f} s CPU ({r['us_per_message']:.1f} us/message), close "
                     f"{r['close_s']:.2f} s; a SIGKILL loses {risk}")
    measured = f"{len(messages)} messages of {ticks} ticks (median of {repeats}): " + "; ".join(parts)
    shipped = results["chunk per message"]
    if recorder is not None:
        cpu, count = recorder
        measured += (f"; the recorder in a real recorded run: {cpu:.1f} CPU s for {count} messages "
                     f"({cpu / count * 1e6:.0f} us/message), of which the shipped writes are "
                     f"{shipped['us_per_message'] / (cpu / count * 1e6) * 100:.0f}%")
    return {
        "id": "B13",
        "what": "recorder write strategies on the default run's messages (rosbags MCAP writer): CPU of the writes "
                "and the close, the messages a SIGKILL may lose; beside the recorder's whole CPU in a real run",
        "measured": measured,
        "target": "reported: the choice for B4 (a SIGKILL loses at most one tick)",
        "met": True,
        "ways": results,
        "recorder_cpu": recorder,
    }


if __name__ == "__main__":
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    print(run(quick="--quick" in sys.argv)["measured"])
