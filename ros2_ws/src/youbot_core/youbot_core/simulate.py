"""The capstone's final program: reference, FF+PI control and the plant in closed loop, without ROS.

:func:`run_closed_loop` is the one closed loop: B members of one task (gains per member) run
through :class:`youbot_core.servo.Run` (control, joint-limit holds and NextState, compiled), and
each member's :class:`youbot_core.plant_session.PlantSession` takes the gripper events between the
compiled stretches. :func:`simulate` is B = 1; :func:`youbot_core.batch.simulate_batch` any B.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.control import ControlLaw
from youbot_core.errors import InputError
from youbot_core.metrics import SETTLE_THRESHOLD, overshoot_fraction, settling_time
from youbot_core.plant_session import PlantSession, verdict
from youbot_core.robot_plant import PlantState
from youbot_core.servo import PlantStep, Run
from youbot_core.sim_config import SimConfig
from youbot_core.trajectory import TrajectoryPlan

#: Ticks between progress callbacks.
PROGRESS_EVERY = 100


@dataclass(frozen=True)
class SimResult:
    """A closed-loop run. Arrays are per tick: ``configs`` (N, 12), ``gripper`` (N), ``xerr`` (N−1, 6)."""

    config: SimConfig
    plan: TrajectoryPlan
    configs: NDArray[np.float64]
    gripper: NDArray[np.float64]
    xerr: NDArray[np.float64]
    limited: NDArray[np.bool_]  #: (N−1, 5): the limited joints at that tick
    saturated: NDArray[np.bool_]  #: (N−1,): some speed was clipped at that tick
    final: PlantState
    plant_result: dict  #: the plant's result, as plant_node publishes it on /plant/result

    @property
    def scene6_rows(self) -> NDArray[np.float64]:
        """(N, 13): φ, x, y, J1..J5, W1..W4, gripper — CoppeliaSim scene 6's format."""
        return np.column_stack([self.configs, self.gripper])

    def summary(self) -> dict:
        """The run's headline numbers (written as summary.json)."""
        return summarize(
            self.config,
            self.plan,
            self.xerr,
            self.limited,
            self.saturated,
            self.final,
            self.plant_result.get("safe_stop"),
        )


def summarize(
    cfg: SimConfig,
    plan: TrajectoryPlan,
    xerr,
    limited,
    saturated,
    final: PlantState,
    safe_stop: str | None = None,
    goal_surface_m: float | None = None,
) -> dict:
    """summary.json: see the README for each key's meaning. The outcome keys come from
    :func:`youbot_core.plant_session.verdict`, the same function as the plant node's result
    (``goal_surface_m``: where the goal's surface is at the end, if it moved: a cell's platform)."""
    settle = settling_time(xerr, plan.dt)
    norms = np.linalg.norm(xerr, axis=1)
    known = norms[~np.isnan(norms)]  # a NaN row: a step whose X_err a realtime run did not record
    outcome = verdict(cfg.task, final.cube, goal_surface_m)
    success = outcome.pop("success")
    out = {
        "steps": int(len(xerr)),
        "duration_s": round(len(xerr) * plan.dt, 12),
        "k": plan.k,
        "dt_s": plan.dt,
        "xerr_final_norm": float(known[-1]),
        "xerr_max_norm": float(np.max(known)),
        "xerr_missing_steps": int(len(norms) - len(known)),
        "settling_threshold": SETTLE_THRESHOLD,
        "settling_time_s": settle,
        "settled_in_segment_1": settle is not None and settle <= plan.segment_durations_s[0],
        "segment_starts_s": list(plan.segment_starts_s),
        **outcome,
        "limited_joint_ticks": int(np.count_nonzero(np.any(limited, axis=1))),
        "speed_saturations": int(np.count_nonzero(saturated)),
        "success": success,
    }
    if safe_stop is not None:
        out["safe_stop"] = safe_stop
    return out


@dataclass(frozen=True)
class ClosedLoop:
    """B closed-loop runs of one task (gains per member), what ``simulate`` and ``simulate_batch`` run.

    ``run`` holds the servo arrays, leading with the member axis (``run.xerr`` (B, N−1, 6),
    ``run.limited``, ``run.saturated``, ``run.dropped``, ``run.posture_scaled``, ``run.configs``;
    see :class:`youbot_core.servo.Run`); ``gripper`` is (B, N); ``sessions`` each member's plant.
    """

    config: SimConfig
    plan: TrajectoryPlan
    run: Run
    gripper: NDArray[np.float64]
    sessions: tuple[PlantSession, ...]

    def member(self, b: int) -> SimResult:
        """Member b as a single run (its ``configs`` are only the start unless the loop kept every tick)."""
        run, session = self.run, self.sessions[b]
        return SimResult(
            self.config,
            self.plan,
            run.configs[b],
            self.gripper[b],
            run.xerr[b],
            run.limited[b],
            run.saturated[b],
            session.state,
            session.result(),
        )

    def summary(self, b: int) -> dict:
        """Member b's summary, exactly :meth:`SimResult.summary` of the single run, plus ``overshoot``
        (per X_err component, :func:`youbot_core.metrics.overshoot_fraction` after the first segment)."""
        out = self.member(b).summary()
        first = round(self.plan.segment_durations_s[0] / self.plan.dt)
        out["overshoot"] = overshoot_fraction(self.run.xerr[b], first).tolist()
        return out


def segment_ends(gripper: NDArray[np.float64], chunk: int | None = None) -> list[int]:
    """Where the compiled stretches stop: after each step whose gripper command changes, and at the end.

    Step i takes tick i to i+1 with the command ``gripper[i+1]``; it is an event when that differs
    from ``gripper[i]``. ``chunk`` adds a stop every that many steps (for progress reports).

    >>> segment_ends(np.array([0, 0, 1, 1, 1, 0.0]))
    [2, 5]
    """
    n = len(gripper) - 1
    ends = set((np.flatnonzero(gripper[1:] != gripper[:-1]) + 1).tolist()) | {n}
    if chunk:
        ends |= set(range(chunk, n, chunk))
    return sorted(ends)


def run_closed_loop(
    cfg: SimConfig,
    kp: Sequence[float],
    ki: Sequence[float],
    *,
    keep_configs: bool = True,
    max_ticks: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> ClosedLoop:
    """``cfg``'s task for every (kp[b], ki[b]) (1/s, 1/s²); everything else comes from ``cfg``.

    ``max_ticks`` stops after that many servo ticks (smoke runs). ``progress(n)`` is told every
    :data:`PROGRESS_EVERY` steps how many steps were done.
    """
    if cfg.plant.engine != "kinematic":  # the compiled loop steps NextState: never give it a MuJoCo config silently
        raise InputError(
            f"plant.engine: {cfg.plant.engine}: this closed loop (youbot-tune, youbot-capstone) runs "
            "the kinematic plant only; youbot-sim and youbot-launch run MuJoCo"
        )
    kps = np.atleast_1d(np.asarray(kp, dtype=float))
    kis = np.atleast_1d(np.asarray(ki, dtype=float))
    if kps.ndim != 1 or kps.shape != kis.shape or len(kps) == 0:
        raise InputError(
            f"kp and ki must be equal-length non-empty 1-D gain lists, got shapes {kps.shape} and {kis.shape}"
        )
    if not (np.all(np.isfinite(kps)) and np.all(np.isfinite(kis)) and np.all(kps >= 0) and np.all(kis >= 0)):
        raise InputError("kp and ki must be finite and >= 0")
    plan = cfg.plan()
    rows = plan.rows
    if max_ticks is not None:
        if max_ticks < 1:
            raise InputError(f"max_ticks must be >= 1, got {max_ticks}")
        rows = rows[: max_ticks + 1]
    commands = rows[:, 12]
    sessions = tuple(PlantSession(cfg.task, cfg.plant, plan.dt, gripper=float(commands[0])) for _ in kps)
    law = ControlLaw.from_config(cfg.control, cfg.plant)
    run = Run(
        rows,
        law,
        PlantStep(plan.dt, cfg.plant.max_speed),
        kps,
        kis,
        sessions[0].state.config,
        keep_configs=keep_configs,
    )
    gripper = np.empty((len(kps), len(rows)))
    gripper[:, 0] = commands[0]
    s0 = 0
    for s1 in segment_ends(commands, PROGRESS_EVERY if progress is not None else None):
        run.steps(s0, s1, np.array([s.holding for s in sessions]))
        for b, session in enumerate(sessions):
            gripper[b, s0 + 1 : s1] = session.state.gripper
            session.moved(
                run.q[b].copy(),
                s1 - s0,
                int(np.count_nonzero(run.saturated[b, s0:s1])),
                bool(run.saturated[b, s1 - 1]),
                float(commands[s1]),
            )
            gripper[b, s1] = session.state.gripper
        if progress is not None:
            progress(s1 - s0)
        s0 = s1
    return ClosedLoop(cfg, plan, run, gripper, sessions)


def simulate(cfg: SimConfig, progress: Callable[[int], None] | None = None) -> SimResult:
    """Run the whole task in closed loop; ``progress(n)`` is called every 100 ticks with n = 100."""
    return run_closed_loop(cfg, [cfg.control.kp], [cfg.control.ki], progress=progress).member(0)
