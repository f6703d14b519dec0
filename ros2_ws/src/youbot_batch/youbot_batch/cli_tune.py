"""youbot-tune: sweep (Kp, Ki) over the full default task in one compiled batch; write sweep.csv and heatmap.png.

Exit codes: :data:`EXIT_CODES` (``--help`` lists them).
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from youbot_cell.config import CellSimConfig
from youbot_core.cli_args import ArgumentParser, ExitCode, command, output_dir
from youbot_core.control import ControlConfig
from youbot_core.declared_params import fields_of
from youbot_core.errors import YoubotError
from youbot_core.progress import on_terminal, progress_bar
from youbot_core.sim_config import SimConfig, shipped_config

PROG = "youbot-tune"
EXIT_CODES = {ExitCode.OK: "sweep.csv and heatmap.png written, whatever the pairs did (sweep.csv's failure column says)"}
#: More grid points than this would need more memory than a laptop has ((B, N, 6) errors).
MAX_PAIRS = 10_000


def gain_bound(gain: str) -> float:
    """The declared upper bound of ``control.<gain>`` (``kp`` or ``ki``)."""
    return fields_of(ControlConfig)[gain][1].metadata["le"]


def grid(text: str, name: str) -> np.ndarray:
    """'a:b:n' -> n evenly spaced gains from a to b inclusive, all >= 0 and within the gain's declared range.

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
    gain = name.removeprefix("--").removesuffix("-range")
    upper = gain_bound(gain)
    if not (np.isfinite(a) and np.isfinite(b)) or a < 0 or b < a or b > upper or n < 1:
        raise YoubotError(f"{name} must have 0 <= a <= b <= {upper:g} (control.{gain}'s range) and n >= 1, got {text!r}")
    return np.linspace(a, b, n)


def build_parser() -> argparse.ArgumentParser:
    p = ArgumentParser(prog=PROG, description=__doc__.splitlines()[0], exit_codes=EXIT_CODES)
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


def write_heatmap(path: Path, kps: np.ndarray, kis: np.ndarray, rows: list[dict], title: str = "") -> None:
    """heatmap.png (:func:`heatmap_figure`)."""
    import matplotlib.pyplot as plt

    fig = heatmap_figure(kps, kis, rows, title)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def heatmap_figure(kps: np.ndarray, kis: np.ndarray, rows: list[dict], title: str = ""):
    """Settling time and largest overshoot over Kp × Ki, with the critical-damping curve Ki = Kp²/4 and a
    red cross on every pair that did not place the cube (sweep.csv's ``failure`` says why); one legend for
    both panels, below them, so it covers no cell."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shape = (len(kis), len(kps))
    settle = np.array([np.nan if r["settling_time_s"] is None else r["settling_time_s"] for r in rows]).reshape(shape)
    over = np.array([r["overshoot_max"] for r in rows]).reshape(shape) * 100.0
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), layout="constrained")
    extent = _extent(kps, kis)
    for ax, data, panel, unit in ((axes[0], settle, "settling time (blank: never settles)", "s"),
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
        ax.set_title(panel)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=9, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def slow_pairs_warning(cfg: SimConfig, kps: np.ndarray, kis: np.ndarray) -> str | None:
    """The start-up gain check over the grid (:func:`youbot_core.gain_check.warned_pairs`): one pair's warning,
    or one line counting the pairs it warns for, with the first one's warning."""
    from youbot_core.gain_check import LoopModel, warned_pairs

    warned = np.flatnonzero(warned_pairs(kps, kis, cfg.segment_1_s, LoopModel.of(cfg)))
    if len(warned) == 0:
        return None
    first = cfg.gain_warning(float(kps[warned[0]]), float(kis[warned[0]]))
    if len(warned) == 1:
        return first
    return (f"warning: {len(warned)} of {len(kps)} pairs will not settle the start error in segment 1; the first: "
            f"{first.removeprefix('warning: ')}")


def _extent(kps: np.ndarray, kis: np.ndarray) -> list[float]:
    def half(v: np.ndarray) -> float:
        return 0.5 * float(v[1] - v[0]) if len(v) > 1 else 0.5

    return [kps[0] - half(kps), kps[-1] + half(kps), kis[0] - half(kis), kis[-1] + half(kis)]


@command(PROG)
def main(argv: Sequence[str] | None = None) -> int:
    from youbot_core.batch import simulate_batch, sweep_rows

    args = build_parser().parse_args(argv)
    try:
        output_dir(args.out)
        cfg = CellSimConfig.from_file(args.config if args.config is not None else shipped_config("default"))
        kps, kis = grid(args.kp_range, "--kp-range"), grid(args.ki_range, "--ki-range")
        if len(kps) * len(kis) > MAX_PAIRS:
            raise YoubotError(f"--kp-range x --ki-range gives {len(kps) * len(kis)} pairs, at most {MAX_PAIRS}")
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
        write_heatmap(args.out / "heatmap.png", kps, kis, rows,
                      title=f"{PROG} {args.config.name if args.config is not None else 'default.yaml'}: "
                            f"anti-windup {cfg.control.anti_windup}, k = {cfg.control.k}")
    except OSError as exc:
        print(f"youbot-tune: error: cannot write results to {str(args.out)!r}: {exc.strerror}", file=sys.stderr)
        return ExitCode.BAD_INPUT
    ok = sum(r["success"] for r in rows)
    print(f"youbot-tune: {len(rows)} pairs, {ok} placed the cube (anti_windup: {cfg.control.anti_windup}); "
          f"results in {args.out}/ (sweep.csv, heatmap.png)")
    return ExitCode.OK


if __name__ == "__main__":
    sys.exit(main())
