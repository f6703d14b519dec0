"""youbot-tune: sweep (Kp, Ki) over the full default task in one compiled batch; write sweep.csv and heatmap.png.

Exit codes: 0 written; 2 bad input.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from youbot_core.cli_args import ArgumentParser, ExitCode
from youbot_core.errors import YoubotError
from youbot_core.progress import on_terminal, progress_bar
from youbot_core.sim_config import SimConfig, shipped_config

#: More grid points than this would need more memory than a laptop has ((B, N, 6) errors).
MAX_PAIRS = 10_000


def grid(text: str, name: str) -> np.ndarray:
    """'a:b:n' -> n evenly spaced gains from a to b inclusive, all >= 0.

    >>> grid("0:2:3", "--kp-range").tolist()
    [0.0, 1.0, 2.0]
    """
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise YoubotError(f"{name} must be a:b:n (two numbers and a count), got {text!r}") from None
    if not (np.isfinite(a) and np.isfinite(b)) or a < 0 or b < a or n < 1:
        raise YoubotError(f"{name} must have 0 <= a <= b and n >= 1, got {text!r}")
    return np.linspace(a, b, n)


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog="youbot-tune", description=__doc__.splitlines()[0])
    p.add_argument("--config", type=Path, default=None, help="ROS 2 params YAML (default: the shipped default.yaml)")
    p.add_argument("--kp-range", default="0.5:8:20", metavar="A:B:N", help="Kp grid, 1/s (default 0.5:8:20)")
    p.add_argument("--ki-range", default="0:10:10", metavar="A:B:N", help="Ki grid, 1/s^2 (default 0:10:10)")
    p.add_argument("--out", type=Path, default=Path("tune"), help="output directory (default: ./tune)")
    return p


def write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def write_heatmap(path: Path, kps: np.ndarray, kis: np.ndarray, rows: list[dict]) -> None:
    """Settling time and largest overshoot over Kp × Ki, with the critical-damping curve Ki = Kp²/4 and a
    red cross on every pair that did not place the cube (sweep.csv's ``failure`` says why)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shape = (len(kis), len(kps))
    settle = np.array([np.nan if r["settling_time_s"] is None else r["settling_time_s"] for r in rows]).reshape(shape)
    over = np.array([r["overshoot_max"] for r in rows]).reshape(shape) * 100.0
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
    extent = _extent(kps, kis)
    for ax, data, title, unit in ((axes[0], settle, "settling time (blank: never settles)", "s"),
                                  (axes[1], over, "largest overshoot of X_err, segment 1", "%")):
        im = ax.imshow(data, origin="lower", aspect="auto", extent=extent, cmap="viridis")
        fig.colorbar(im, ax=ax, label=unit)
        k = np.linspace(kps[0], kps[-1], 200)
        ax.plot(k, k**2 / 4.0, "w--", lw=1.5, label="critical damping Ki = Kp²/4")
        failed = [(r["kp"], r["ki"]) for r in rows if not r["success"]]
        if failed:
            ax.scatter(*zip(*failed), marker="x", s=60, c="red", linewidths=2,
                       label=f"cube not placed ({len(failed)} of {len(rows)})")
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_xlabel("Kp (1/s)")
        ax.set_ylabel("Ki (1/s²)")
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def slow_pairs_warning(cfg: SimConfig, kps: np.ndarray, kis: np.ndarray) -> str | None:
    """The start-up gain check over the grid: one pair's warning, or one line counting the slow pairs."""
    warnings = [w for p, i in zip(kps.tolist(), kis.tolist()) if (w := cfg.gain_warning(p, i)) is not None]
    if len(warnings) <= 1:
        return warnings[0] if warnings else None
    return (f"warning: {len(warnings)} of {len(kps)} pairs give a slow closed-loop pole; the first: "
            f"{warnings[0].removeprefix('warning: ')}")


def _extent(kps: np.ndarray, kis: np.ndarray) -> list[float]:
    def half(v: np.ndarray) -> float:
        return 0.5 * float(v[1] - v[0]) if len(v) > 1 else 0.5

    return [kps[0] - half(kps), kps[-1] + half(kps), kis[0] - half(kis), kis[-1] + half(kis)]


def main(argv: Sequence[str] | None = None) -> int:
    from youbot_core.batch import simulate_batch, sweep_rows

    args = build_parser().parse_args(argv)
    try:
        cfg = SimConfig.from_file(args.config if args.config is not None else shipped_config("default"))
        kps, kis = grid(args.kp_range, "--kp-range"), grid(args.ki_range, "--ki-range")
        if len(kps) * len(kis) > MAX_PAIRS:
            raise YoubotError(f"--kp-range x --ki-range gives {len(kps) * len(kis)} pairs, at most {MAX_PAIRS}")
        if args.out.exists() and not args.out.is_dir():
            raise YoubotError(f"--out {str(args.out)!r} exists and is not a directory")
        KP, KI = np.meshgrid(kps, kis)  # row-major: Ki rows, Kp columns
        if (warning := slow_pairs_warning(cfg, KP.ravel(), KI.ravel())) is not None:
            print(f"youbot-tune: {warning}", file=sys.stderr)
        ticks = len(cfg.plan().rows) - 1 if on_terminal() else None  # the plan once more, only for a bar
        with progress_bar(ticks, f"youbot-tune ({KP.size} pairs)", "tick") as bar:
            result = simulate_batch(cfg, KP.ravel(), KI.ravel(), progress=bar.update)
    except YoubotError as exc:
        print(f"youbot-tune: error: {exc}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    rows = sweep_rows(result)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(args.out / "sweep.csv", rows)
        write_heatmap(args.out / "heatmap.png", kps, kis, rows)
    except OSError as exc:
        print(f"youbot-tune: error: cannot write results to {str(args.out)!r}: {exc.strerror}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    ok = sum(r["success"] for r in rows)
    print(f"youbot-tune: {len(rows)} pairs, {ok} placed the cube (anti_windup: {cfg.control.anti_windup}); "
          f"results in {args.out}/ (sweep.csv, heatmap.png)")
    return ExitCode.OK


if __name__ == "__main__":
    sys.exit(main())
