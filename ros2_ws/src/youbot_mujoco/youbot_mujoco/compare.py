"""Where the closed loop on MuJoCo departs from the kinematic one: ``python -m youbot_mujoco.compare [CONFIG ...]``.

Runs each params file (default: the shipped default, overshoot and newtask) twice, ``plant.engine: kinematic``
and ``mujoco``, everything else as the file says, and prints one markdown row per run: the outcome, the
tracking error ‖X_err‖ (largest, and its largest after the first segment, where the servos' lag shows, with its
time and the reference segment 1..8 it falls in), the
settling time, the cube's final error, and how far the MuJoCo robot's configuration strays from the kinematic
one's (largest over the run, arm joints in rad, chassis in m). The README's table is this command's output.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from youbot_core.model import N_ARM
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_mujoco.plant import simulate

HEADER = ("| config | engine | success | max ‖X_err‖ | max ‖X_err‖ after seg. 1 (at s, in segment) | final ‖X_err‖ "
          "| settling s | cube error mm | max arm Δ rad | max chassis Δ mm |\n"
          "|---|---|---|---|---|---|---|---|---|---|")


def rows_for(path: Path) -> list[str]:
    """The two rows (kinematic, mujoco) of one params file."""
    base = SimConfig.from_file(path)
    runs = {engine: simulate(SimConfig.from_flat({**base.to_flat(), "plant.engine": engine}))
            for engine in ("kinematic", "mujoco")}
    ref = runs["kinematic"].configs
    out = []
    for engine, run in runs.items():
        s = run.summary()
        first = round(run.plan.segment_durations_s[0] / run.plan.dt)
        norm = np.linalg.norm(run.xerr, axis=1)
        arm = np.abs(run.configs[:, 3 : 3 + N_ARM] - ref[:, 3 : 3 + N_ARM]).max()
        chassis = np.linalg.norm(run.configs[:, 1:3] - ref[:, 1:3], axis=1).max() * 1000
        settle = "never" if s["settling_time_s"] is None else f"{s['settling_time_s']:.2f}"
        peak = first + int(np.argmax(norm[first:]))
        segment = int(np.searchsorted(run.plan.segment_starts_s, peak * run.plan.dt, side="right"))
        after = f"{norm[peak]:.4f} ({peak * run.plan.dt:.2f}, {segment})"
        out.append(f"| {path.stem} | {engine} | {s['success']} | {norm.max():.4f} | {after} | "
                   f"{norm[-1]:.2e} | {settle} | {s['cube_goal_position_error_m'] * 1000:.2f} | {arm:.4f} | "
                   f"{chassis:.2f} |")
    return out


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    paths = [Path(a) for a in args] or [shipped_config(n) for n in ("default", "overshoot", "newtask")]
    print(HEADER)
    for path in paths:
        print("\n".join(rows_for(path)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
