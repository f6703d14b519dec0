"""Run every registered benchmark; write bench/results.json and bench/results.md.

    python bench/run.py [--quick] [--only B1,B2] [--out DIR]

A benchmark is a function ``run(quick: bool) -> dict`` that returns at least ``id``, ``what``,
``measured``, ``target`` and ``met`` (it does its own repeats and reports median and
min–max). Register one by adding a "module:function" line to BENCHMARKS (modules are
files in this directory). Targets are ratios or rates measured in this process, because
absolute times on a shared machine drift.

On a terminal a progress bar (stderr) names the benchmark running; piped, only the result lines.
"""

from __future__ import annotations

import importlib
import json
import platform
import sys
import time
from pathlib import Path

from youbot_core.cli_args import ArgumentParser
from youbot_core.progress import progress_bar

HERE = Path(__file__).resolve().parent

#: One line per benchmark, run in this order.
BENCHMARKS = [
    "b1_control_step:run",
    "b2_sweep:run",
    "b3_graph:run",
    "b4_recorder:run",
    "b5_realtime:run",
    "b6_replay:run",
    "b7_random_tasks:run",
    "b8_windup_grid:run",
    "b9_scene:run",
    "b10_bag_qos:run",
    "b11_demo:run",
    "b12_profile:run",
    "b13_recorder_writes:run",
    "b14_raw_cdr:run",
    "b15_launch_phases:run",
]

REQUIRED = ("id", "what", "measured", "target", "met")


def load(spec: str):
    module, _, func = spec.partition(":")
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    return getattr(importlib.import_module(module), func or "run")


def run_all(quick: bool = False, only: set[str] | None = None, specs=None) -> list[dict]:
    """Each benchmark's dict, plus its wall time; a benchmark that raises is reported as not met."""
    results = []
    # "b3_graph:run" is B3: skip it without running it
    selected = [s for s in (specs if specs is not None else BENCHMARKS) if not only or s.split("_")[0].upper() in only]
    bar = progress_bar(len(selected), "bench", "benchmark")
    for spec in selected:
        bar.set_description(f"bench: {spec.partition(':')[0]}")
        t0 = time.perf_counter()
        try:
            r = load(spec)(quick=quick)
            missing = [k for k in REQUIRED if k not in r]
            if missing:
                raise KeyError(f"{spec} returned no {', '.join(missing)}")
        except Exception as exc:  # noqa: BLE001 - one failing benchmark must not hide the others
            r = {"id": spec.split("_")[0].upper(), "what": spec, "measured": f"failed: {type(exc).__name__}: {exc}",
                 "target": "-", "met": False, "error": repr(exc)}
        bar.update(1)
        if only and r["id"] not in only:
            continue
        r["bench_wall_s"] = round(time.perf_counter() - t0, 3)
        results.append(r)
        bar.write(f"{r['id']}: {r['measured']} (target {r['target']}: {'met' if r['met'] else 'NOT met'})",
                  file=sys.stdout)
        sys.stdout.flush()
    bar.close()
    return results


def markdown(results: list[dict], quick: bool) -> str:
    lines = [
        "| id | what | measured | target | met? |",
        "|---|---|---|---|---|",
    ]
    for r in results:
        cells = [str(r[k]).replace("|", "\\|") for k in ("id", "what", "measured", "target")]
        lines.append("| " + " | ".join(cells) + f" | {'yes' if r['met'] else 'no'} |")
    lines += ["", f"Command: `make bench` (= `.venv/bin/python bench/run.py{' --quick' if quick else ''}`); "
              f"{platform.python_implementation()} {platform.python_version()}, {platform.machine()}."]
    for r in results:
        if r.get("profile_top"):
            lines += ["", f"### {r['id']}: where the time goes (cProfile, own time)", "",
                      "| function | calls | share of own time |", "|---|---|---|"]
            lines += [f"| `{p['function']}` | {p['calls']} | {p['own_share'] * 100:.1f}% |" for p in r["profile_top"]]
        if r.get("notes"):
            lines += ["", f"{r['id']}: {r['notes']}"]
    return "\n".join(lines) + "\n"


def merged(path: Path, fresh: list[dict], quick: bool) -> list[dict]:
    """``fresh`` results in place of the same ids in the results file at ``path`` (of the same kind,
    full or quick), the others kept: ``--only B7`` reruns one benchmark without dropping the rest."""
    try:
        kept = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return fresh
    if kept.get("quick") != quick:
        return fresh
    by_id = {r["id"]: r for r in kept.get("results", [])}
    by_id.update({r["id"]: r for r in fresh})
    return sorted(by_id.values(), key=lambda r: (len(r["id"]), r["id"]))


README = HERE.parent / "README.md"


def table_of(markdown_text: str) -> str:
    """The first benchmark table (header row to its last row) in ``markdown_text``, or ''."""
    lines = markdown_text.splitlines()
    try:
        start = lines.index("| id | what | measured | target | met? |")
    except ValueError:
        return ""
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return "\n".join(lines[start:end])


def sync_readme(results_md: Path = HERE / "results.md", readme: Path = README) -> bool:
    """Put results.md's table in place of the README's; True when the README changed."""
    fresh, text = table_of(results_md.read_text(encoding="utf-8")), readme.read_text(encoding="utf-8")
    old = table_of(text)
    if not fresh or not old or fresh == old:
        return False
    readme.write_text(text.replace(old, fresh), encoding="utf-8")
    return True


def main(argv=None) -> int:
    p = ArgumentParser(prog="bench/run.py", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="tiny sizes, one repeat: checks the harness, not speed")
    p.add_argument("--only", default="", help="comma-separated ids to keep, e.g. B1,B2")
    p.add_argument("--out", type=Path, default=HERE, help="directory for results.json and results.md")
    p.add_argument("--readme", action="store_true",
                   help="run nothing: copy bench/results.md's table into the README's Performance section")
    args = p.parse_args(argv)
    if args.readme:
        changed = sync_readme()
        print(f"bench: README table {'updated from' if changed else 'already equals'} {HERE / 'results.md'}")
        return 0
    only = {s.strip() for s in args.only.split(",") if s.strip()} or None
    results = run_all(quick=args.quick, only=only)
    if only:
        results = merged(args.out / "results.json", results, args.quick)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps({"quick": args.quick, "results": results}, indent=2) + "\n")
    (args.out / "results.md").write_text(markdown(results, args.quick))
    print(f"bench: wrote {args.out / 'results.json'} and {args.out / 'results.md'}; "
          f"`python bench/run.py --readme` copies its table into the README")
    return 0


if __name__ == "__main__":
    sys.exit(main())
