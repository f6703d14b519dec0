"""youbot-bag-recover: rebuild a readable, indexed rosbag2 directory from one a crash left truncated.

  youbot-bag-recover BAG [--out DIR]

BAG is the recorder's bag directory (its ``.mcap`` without summary, footer or
``metadata.yaml``) or a bare ``.mcap`` file. The file is streamed record by record with
the ``mcap`` package's StreamReader up to the first unreadable record (the recorder
closes its chunks often enough that this is at most the tick in flight). Every
message that survived is written, raw CDR bytes unchanged, with the rosbags Writer into
DIR (default ``<BAG>_recovered``): a complete MCAP with its index and ``metadata.yaml``.
``metadata.yaml`` carries ``custom_data: {youbot.recovered: ...}`` saying what was
recovered from where, so ``youbot-analyze`` reports that it is looking at recovered data.
The scene the recorder writes at close (``/tf``, the descriptions, markers) is computed afresh
from the recovered joint states (:mod:`youbot_bag.scene`); whatever part of it survived is
dropped, so a crash during the close cannot leave half of it.

The original is never modified. Exit codes: :data:`EXIT_CODES` (``--help`` lists them).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from youbot_bag.errors import RecoverError
from youbot_bag.mcap_scan import Recovered, is_mcap, offered_qos, read_surviving
from youbot_bag.reader import RECOVERED_KEY
from youbot_core.cli_args import USER_ERRORS, ArgumentParser, ExitCode, command, error_line

PROG = "youbot-bag-recover"


def source_mcap(bag: Path) -> Path:
    """The one .mcap file of a bag directory, or the file itself; RecoverError otherwise."""
    if not bag.exists():
        raise RecoverError(f"{str(bag)!r}: no such file or directory")
    if bag.is_dir():
        files = sorted(bag.glob("*.mcap"))
        if len(files) != 1:
            raise RecoverError(f"{str(bag)!r}: expected exactly one .mcap file in the bag directory, found {len(files)}")
        bag = files[0]
    if not is_mcap(bag):
        raise RecoverError(f"{str(bag)!r} is not an MCAP file (no MCAP magic at its start)")
    return bag


def write_bag(rec: Recovered, out: Path) -> None:
    """A complete rosbag2 directory (MCAP with index, metadata.yaml) of the recovered messages, raw CDR kept."""
    from youbot_bag import writer as bag_writer
    from youbot_bag.bag_qos import graph_profile, to_bag_qos
    from youbot_bag.scene import SceneInputs, write_scene
    from youbot_bag.typestore import typestore as jazzy

    typestore = jazzy()
    rec = without_scene(rec)
    writer = bag_writer.open_writer(out)
    try:
        conns = {cid: writer.add_connection(topic, msgtype, typestore=typestore,
                                            offered_qos_profiles=offered_qos(rec.channel_metadata.get(cid, {}))
                                            or [to_bag_qos(graph_profile(topic))])
                 for cid, (topic, msgtype) in sorted(rec.connections.items())}
        for cid, t_ns, raw in sorted(rec.messages, key=lambda m: m[1]):
            writer.write(conns[cid], t_ns, raw)
        write_scene(writer, SceneInputs.of((rec.connections[cid][0], t_ns, raw) for cid, t_ns, raw in rec.messages),
                    typestore)
        writer.set_custom_data(RECOVERED_KEY, f"{len(rec.messages)} messages recovered from {rec.source}: {rec.reason}")
    finally:
        bag_writer.close(writer)


def without_scene(rec: Recovered) -> Recovered:
    """``rec`` without the scene's topics (the recorder's close writes them; they are computed afresh), in log-time order."""
    from youbot_bag.scene import SCENE_PATHS

    kept = {cid: c for cid, c in rec.connections.items() if c[0] not in SCENE_PATHS}
    messages = sorted((m for m in rec.messages if m[0] in kept), key=lambda m: m[1])
    metadata = {cid: m for cid, m in rec.channel_metadata.items() if cid in kept}
    return Recovered(rec.source, kept, metadata, messages, rec.reason, rec.complete, rec.definitions)


def recover(bag: Path, out: Path) -> Recovered:
    """Recover ``bag`` into the new directory ``out``."""
    src = source_mcap(bag)
    if out.exists():
        raise RecoverError(f"--out {str(out)!r} already exists; choose a new directory")
    if not out.parent.is_dir():
        raise RecoverError(f"--out {str(out)!r}: parent directory does not exist")
    rec = read_surviving(src)
    if not rec.messages:
        raise RecoverError(f"{str(src)!r}: no message could be recovered ({rec.reason})")
    unknown = sorted({t for t, m in rec.connections.values() if not m})
    if unknown:
        raise RecoverError(f"{str(src)!r}: channels without a message type: {unknown}")
    write_bag(rec, out)
    return rec


def default_out(bag: Path) -> Path:
    """<bag>_recovered next to the bag (the .mcap suffix dropped)."""
    base = bag.resolve()
    return base.with_name((base.stem if base.suffix == ".mcap" else base.name) + "_recovered")


EXIT_CODES = {ExitCode.OK: "recovered",
              ExitCode.BAD_INPUT: "bad input (missing path, not an MCAP, DIR exists, nothing recoverable): one line"}


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], exit_codes=EXIT_CODES)
    p.add_argument("bag", type=Path, help="truncated rosbag2 directory or .mcap file")
    p.add_argument("--out", type=Path, default=None, help="new bag directory to write (default: <BAG>_recovered)")
    args = p.parse_args(argv)
    out = args.out if args.out is not None else default_out(args.bag)
    try:
        rec = recover(args.bag, out)
    except USER_ERRORS as exc:
        print(error_line(PROG, exc), file=sys.stderr)
        return ExitCode.BAD_INPUT
    counts = ", ".join(f"{t}={n}" for t, n in sorted(rec.counts().items()))
    print(f"{PROG}: {out}: {len(rec.messages)} messages ({rec.reason}); {counts}")
    return ExitCode.OK


if __name__ == "__main__":
    sys.exit(main())
