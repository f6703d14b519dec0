"""``lift-verify``: the lift's verification figures, from the shipped code.

``lift-verify table [--detection FILE.json]`` prints the README's fault table, measured from the shipped
scenarios, with the worst times to detect that ``lift-verify detection --json FILE.json`` measured.
``lift-verify detection`` measures them: every fault in every phase of the automatic cycle, on the
defaults and on each parameter at each end of its declared range (:mod:`lift_hydraulics.detection_sweep`);
``--resume`` keeps the runs of its ``--json`` file that the shipped code measured and runs only the rest.
``lift-verify figures FILE.json ...`` prints the README's exploration figures from explore's ``--json`` files.
``lift-verify explore`` runs the exhaustive exploration of :mod:`lift_hydraulics.verification`:
no fault, every single component fault and (``--pairs``) every pair of them, each with power and
supply lost and back at every scan (``--events``), for each parameter set of ``--configs`` (the
defaults, the timing parameters at the low and at the high ends of their declared ranges, the
non-timing ones likewise, and a load near the stall load). No fault and the single faults run first, then the pairs,
cheapest first. It
prints one line per exploration as each finishes, and the totals; ``--json`` is rewritten after each
exploration, so a long run stopped part-way keeps what it found.

Exit codes: 0 when every invariant held and every single fault was detected; 1 otherwise (the
first violation or the undetected fault is printed); 2 on bad arguments or an unusable file (a
``--json`` path that is a directory or lies in a missing or unwritable folder is refused before any
exploration runs; one line names it); 130 when interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import TYPE_CHECKING

from lift_hydraulics import fault_table, verification
from lift_hydraulics.errors import FaultNameError
from lift_hydraulics.lift_faults import INTERMITTENT, Fault, parse_fault
from youbot_core.cli_args import ArgumentParser, ExitCode

if TYPE_CHECKING:
    from lift_hydraulics.detection_sweep import Run
    from lift_hydraulics.lift_params import LiftParams
    from lift_hydraulics.sequence import Phase

PROG = "lift-verify"


def _explore(args: argparse.Namespace) -> int:
    configs = verification.configurations(quantum_s=args.quantum)
    names = args.configs.split(",")
    unknown = [n for n in names if n not in configs]
    if unknown:
        print(f"{PROG}: error: --configs {unknown[0]!r} is not one of {', '.join(configs)}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    try:
        kinds = (
            [parse_fault(n, where="--faults") for n in args.faults.split(",") if n and n != "none"]
            if args.faults
            else list(verification.COMPONENTS)
        )
        events = tuple(parse_fault(n, where="--events") for n in args.events.split(",") if n and n != "none")
    except FaultNameError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    wrong = [k.value for k in kinds if k in INTERMITTENT] + [e.value for e in events if e not in INTERMITTENT]
    if wrong:
        print(
            f"{PROG}: error: {wrong[0]!r}: --faults takes component faults, --events "
            f"{' and '.join(sorted(f.value for f in INTERMITTENT))}",
            file=sys.stderr,
        )
        return ExitCode.BAD_INPUT
    sets = verification.fault_sets(args.pairs, kinds)
    t0 = time.perf_counter()
    failures: list[str] = []
    rows = []
    jobs = [(configs[name], kinds, args.quantum, name, events) for name in names for kinds in sets]
    order: dict[tuple[str, tuple[Fault, ...]], int] = {}

    def record(r: verification.Report) -> None:
        row = verification.result_row(r)
        verdict = "BROKEN" if r.violation else "ok"
        print(
            f"{r.config:8s} {r.name:40s} {verdict:6s} {r.states:8d} states {r.transitions:10d} transitions "
            f"depth {r.depth:4d} {r.seconds:7.1f} s  detected by: {', '.join(row['detected_by']) or '-'}",
            flush=True,
        )
        if r.violation:
            failures.append(f"{r.config}: {r.violation}")
        if len(r.kinds) == 1 and not verification.single_detected(row):
            failures.append(
                f"{r.config}: single fault {r.kinds[0].value} was never detected by "
                + ", ".join(sorted(m.value for m in verification.DETECTED_BY[r.kinds[0]]))
            )
        rows.append(row)
        rows.sort(key=lambda x: order[(x["config"], tuple(Fault(k) for k in x["faults"]))])
        if args.json:  # after every exploration: a long run stopped part-way keeps what it found
            with open(args.json, "w", encoding="utf-8") as fh:
                json.dump(rows, fh, indent=1)

    def run(batch: list[tuple]) -> None:
        order.update({(job[3], job[1]): len(order) + i for i, job in enumerate(batch)})
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for done in as_completed([pool.submit(_one, job) for job in batch]):
                record(done.result())

    # No fault and the single faults first; then the pairs, cheapest first (the product of their two single
    # faults' transition counts), so that a run stopped part-way has explored the most pairs.
    run([job for job in jobs if len(job[1]) < 2])
    cost = {(row["config"], row["faults"][0]): row["transitions"] for row in rows if len(row["faults"]) == 1}
    run(
        sorted(
            (job for job in jobs if len(job[1]) == 2),
            key=lambda job: cost[(job[3], job[1][0].value)] * cost[(job[3], job[1][1].value)],
        )
    )
    pairs = [r for r in rows if len(r["faults"]) == 2]
    safe_pairs = [r for r in pairs if r["violation"] is None]
    print(
        f"total: {len(rows)} explorations ({', '.join(names)}), {sum(r['states'] for r in rows)} states, "
        f"{sum(r['transitions'] for r in rows)} transitions, {time.perf_counter() - t0:.0f} s; "
        f"fault pairs with every invariant holding: {len(safe_pairs)} of {len(pairs)}"
    )
    for failure in failures:
        print(f"{PROG}: {failure}", file=sys.stderr)
    return ExitCode.FAILED if failures else ExitCode.OK


def _is_count(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _row_problem(row: object) -> str | None:
    """What makes ``row`` no row of ``lift-verify explore --json`` (None if it is one), naming the field.

    >>> _row_problem({"config": "default", "faults": []})
    "no field 'states'"
    """
    if not isinstance(row, dict):
        return "not a JSON object"
    for key in ("config", "faults", "states", "transitions", "depth", "violation", "detected_by"):
        if key not in row:
            return f"no field {key!r}"
    names = {f.value for f in Fault}
    if not isinstance(row["config"], str):
        return "'config' must be a string"
    for key in ("faults", "events"):  # 'events' is optional (rows explored without the events may lack it)
        value = row.get(key, [])
        if not isinstance(value, list) or not all(isinstance(k, str) and k in names for k in value):
            return f"{key!r} must be a list of fault names"
    if len(row["faults"]) > 2:
        return "'faults' lists more than two faults"
    for key in ("states", "transitions", "depth"):
        if not _is_count(row[key]):
            return f"{key!r} must be a count (an integer >= 0)"
    if row["violation"] is not None and not isinstance(row["violation"], str):
        return "'violation' must be null or a string"
    if not isinstance(row["detected_by"], list) or not all(isinstance(m, str) for m in row["detected_by"]):
        return "'detected_by' must be a list of monitor names"
    return None


def _figures(paths: list[str]) -> int:
    rows: list[dict] = []
    for path in paths:
        try:
            with open(path, encoding="utf-8") as fh:
                loaded = json.load(fh)
        except (OSError, ValueError) as exc:
            print(f"{PROG}: error: {path}: {exc}", file=sys.stderr)
            return ExitCode.BAD_INPUT
        problem = (
            "not a list of rows"
            if not isinstance(loaded, list)
            else next((f"row {i}: {p}" for i, r in enumerate(loaded) if (p := _row_problem(r))), None)
        )
        if problem is not None:
            print(f"{PROG}: error: {path}: {problem}: not the JSON of lift-verify explore --json", file=sys.stderr)
            return ExitCode.BAD_INPUT
        rows += loaded
    print(verification.figures_markdown(rows, command=f"{PROG} figures {' '.join(paths)}"))
    return ExitCode.OK


def parse_part(text: str) -> tuple[int, int]:
    """``K/N`` of ``--part``: the K-th of N interleaved shares of the configurations (1 <= K <= N).

    >>> parse_part("2/3")
    (2, 3)
    """
    try:
        k, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise ValueError(f"--part {text!r} is not K/N (two whole numbers)") from None
    if not 1 <= k <= n:
        raise ValueError(f"--part {text!r} is out of range: must be 1 <= K <= N")
    return k, n


def _detection_run(config: str, params: LiftParams, fault: Fault, phase: Phase, delay: float) -> Run | str:
    """One fault (of ``MEASURED``) in one phase (of ``PHASES``) on one configuration, as one job; a broken invariant
    is its message."""
    from lift_hydraulics import detection_sweep
    from lift_hydraulics.invariants import InvariantError

    try:
        return detection_sweep.drive(params, fault, phase, delay, config)
    except InvariantError as exc:
        return f"{config}, {fault.value} while {phase.value}: {str(exc)[:600]}"


def _detection(args: argparse.Namespace, part: tuple[int, int]) -> int:
    from lift_hydraulics import detection_sweep

    every = detection_sweep.configurations()
    k, n = part
    configs = {name: p for i, (name, p) in enumerate(every.items()) if i % n == k - 1}
    rows: list[dict] = []
    if args.resume and args.json and os.path.exists(args.json):
        code = detection_sweep.fingerprint()  # a row the shipped code did not measure is measured again
        rows = [r for r in _detection_rows(args.json) if r.get("code") == code and r["config"] in configs]
    measured = {(r["config"], r["fault"], r["phase"]) for r in rows}
    jobs = [
        (name, params, fault, phase, delay)
        for name, params in configs.items()
        for fault in detection_sweep.MEASURED
        for phase, delay in detection_sweep.PHASES
        if (name, fault.value, phase.value) not in measured
    ]
    if measured:
        print(f"resumed: {len(rows)} runs kept from {args.json}, {len(jobs)} left to run", flush=True)
    left = {name: sum(job[0] == name for job in jobs) for name in configs}
    finished: dict[str, list] = {name: [] for name in configs}
    t0 = time.perf_counter()
    broken: list[str] = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:  # one run per job: no configuration is a long tail
        futures = {pool.submit(_detection_run, *job): job[0] for job in jobs}
        for done in as_completed(futures):
            name, result = futures[done], done.result()
            if isinstance(result, str):
                broken.append(result)
            else:
                finished[name].append(result)
                rows.append(detection_sweep.row_of(result))
                rows.sort(key=lambda r: (list(every).index(r["config"]), r["fault"], r["phase"]))
            left[name] -= 1
            if left[name]:
                continue
            runs = finished[name]
            worst = max(runs, key=lambda r: r.worst_s, default=None)
            failed = sum(msg.startswith(f"{name}, ") for msg in broken)
            print(
                f"{name:40s} {len(runs)} runs"
                + (
                    f", worst {worst.worst_s:7.3f} s ({worst.fault.value} while {worst.phase.value}; bound "
                    f"{worst.bound_s:.3f} s)"
                    if worst
                    else ""
                )
                + (f", {failed} broke an invariant" if failed else ""),
                flush=True,
            )
            if args.json:  # after every configuration: a run stopped part-way keeps what it measured
                with open(args.json, "w", encoding="utf-8") as fh:
                    json.dump(rows, fh, indent=1)
    for fault, row in sorted(fault_table.detection_sweep_worst(rows).items()):
        print(
            f"worst {fault:22s} {row['worst_s']:8.3f} s  ({row['config']}, fault while {row['phase']}; bound "
            f"{row['bound_s']:.3f} s)"
        )
    print(
        f"total: {len(rows)} runs on {len(configs)} of {len(every)} configurations, "
        f"{time.perf_counter() - t0:.0f} s; "
        + (
            f"{len(broken)} broke an invariant"
            if broken
            else "every invariant held and every demand was reported within its bound"
        )
    )
    for message in broken:
        print(f"{PROG}: {message}", file=sys.stderr)
    return ExitCode.FAILED if broken else ExitCode.OK


def json_target_problem(path: str) -> str | None:
    """Why ``path`` cannot take the ``--json`` output (None: it can), checked before any work is done.

    >>> json_target_problem("/")
    "'/' is a directory, not a file"
    >>> json_target_problem("/no/such/folder/out.json")
    "'/no/such/folder/out.json': the folder '/no/such/folder' does not exist"
    """
    target = Path(path)
    if target.is_dir():
        return f"{path!r} is a directory, not a file"
    folder = target.parent
    if not folder.is_dir():
        return (
            f"{path!r}: the folder {str(folder)!r} does not exist"
            if not folder.exists()
            else f"{path!r}: {str(folder)!r} is not a folder"
        )
    if target.exists() and not os.access(target, os.W_OK) or not target.exists() and not os.access(folder, os.W_OK):
        return f"{path!r} cannot be written (permission denied)"
    return None


def _detection_rows(path: str) -> list[dict]:
    """The rows of ``lift-verify detection --json``; ValueError (with the reason) on a file that is not that."""
    with open(path, encoding="utf-8") as fh:
        rows = json.load(fh)
    keys = {"config", "fault", "phase", "worst_s", "bound_s"}
    if not isinstance(rows, list) or not all(
        isinstance(r, dict)
        and keys <= r.keys()
        and isinstance(r["worst_s"], (int, float))
        and isinstance(r["bound_s"], (int, float))
        for r in rows
    ):
        raise ValueError("not the JSON of lift-verify detection --json")
    return rows


def _one(job: tuple) -> verification.Report:
    params, kinds, _quantum, name, events = job
    return verification.explore(params, kinds, events=events, config=name)  # at the configuration's scan


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="what", required=True)
    table = sub.add_parser("table", help="the fault table, measured from the shipped scenarios (markdown)")
    table.add_argument(
        "--detection",
        nargs="+",
        help="the JSON file(s) of lift-verify detection --json (one per --part), for the worst times to detect",
    )
    det = sub.add_parser("detection", help="the worst time to detect each fault over the declared ranges")
    det.add_argument("--json", help="also write the runs to this JSON file")
    det.add_argument("--jobs", type=int, default=1, help="configurations run in parallel processes (default 1)")
    det.add_argument(
        "--part",
        default="1/1",
        help="K/N: only the K-th of N interleaved shares of the "
        "configurations, for N machines or a run in stages (default 1/1: all)",
    )
    det.add_argument(
        "--resume",
        action="store_true",
        help="keep the runs of --json that the shipped code measured and run only the others "
        "(a run stopped part-way goes on where it stopped)",
    )
    ex = sub.add_parser("explore", help="exhaustive exploration over faults, commands and E-stop")
    ex.add_argument("--pairs", action="store_true", help="every pair of fault kinds too (slow: see make verify)")
    ex.add_argument(
        "--configs",
        default="default",
        help="comma-separated: default, low, high, physical_low, physical_high, heavy (default: default)",
    )
    ex.add_argument("--quantum", type=float, default=0.1, help="scan time of the abstraction, s (default 0.1)")
    ex.add_argument("--json", help="also write the results to this JSON file")
    ex.add_argument("--jobs", type=int, default=1, help="explorations run in parallel processes (default 1)")
    ex.add_argument("--faults", help="comma-separated component fault kinds to explore (default: all); 'none' for none")
    ex.add_argument(
        "--events",
        default=",".join(sorted(f.value for f in INTERMITTENT)),
        help="comma-separated events that come and go at every scan besides (default: power_loss and "
        "supply_pressure_loss); 'none' for none",
    )
    fig = sub.add_parser("figures", help="the README's exploration figures (markdown) from explore's --json files")
    fig.add_argument(
        "results",
        nargs="+",
        help="JSON files of lift-verify explore --json (a later file's row for the same configuration and faults wins)",
    )
    args = parser.parse_args(argv)  # a usage error exits 2 (ExitCode.BAD_INPUT), as argparse does

    def refuse(message: str) -> int:
        print(f"{PROG}: error: {message}", file=sys.stderr)
        return ExitCode.BAD_INPUT

    try:
        if args.what == "table":
            detection = None
            for path in args.detection or ():
                try:
                    detection = (detection or []) + _detection_rows(path)
                except (OSError, ValueError) as exc:
                    return refuse(f"{path}: {exc}")
            print(fault_table.markdown(detection=detection))
            return ExitCode.OK
        if args.what == "figures":
            return _figures(args.results)
        if args.jobs < 1:
            return refuse(f"--jobs {args.jobs} is out of range: must be >= 1")
        if args.json and (problem := json_target_problem(args.json)):
            return refuse(f"--json {problem}")
        if args.what == "detection":
            try:
                part = parse_part(args.part)
            except ValueError as exc:
                return refuse(str(exc))
            if args.resume and not args.json:
                return refuse("--resume needs --json (the file to go on with)")
            if args.resume and os.path.exists(args.json):
                try:
                    _detection_rows(args.json)
                except (OSError, ValueError) as exc:
                    return refuse(f"--resume {args.json}: {exc}")
            return _detection(args, part)
        if not 0.0 < args.quantum <= 0.1:
            return refuse(f"--quantum {args.quantum} is out of range: must be > 0 and <= 0.1")
        return _explore(args)
    except KeyboardInterrupt:
        return ExitCode.INTERRUPTED
    except OSError as exc:  # the --json file went away or filled the disk part-way
        return refuse(f"{exc.filename or args.json}: {exc.strerror}")


if __name__ == "__main__":
    sys.exit(main())
