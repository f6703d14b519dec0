"""The one servo path: every entry point controls and moves the robot through this module.

- :func:`control_step`: one step of the control law (FeedbackControl with the weighted solve,
  the posture task and the joint-limit holds). The controller node calls it each tick.
- :func:`next_state`: NextState with speed clipping (the plant half). The plant node calls it
  each tick, through :class:`youbot_core.plant_session.PlantSession`.
- :class:`Run`: B closed-loop runs of one task advanced together, control then NextState each
  tick, in compiled loops between the gripper events (which :class:`PlantSession` handles).
  ``simulate`` is B = 1 and ``simulate_batch`` any B, through
  :func:`youbot_core.simulate.run_closed_loop`.

Each goes to one backend, chosen once per process: the compiled kernel (:mod:`youbot_core.kernel`,
numba) or, when it cannot load, the numpy reference (:func:`youbot_core.control.feedback_step`
and :func:`youbot_core.next_state.next_state`) with a one-line warning. ``YOUBOT_KERNEL`` chooses:
``auto`` (the default: compiled, else numpy), ``compiled`` (fail if the kernel cannot load) or
``numpy``. The kernel is loaded on first use (about 0.5 s from its cache, a minute to compile
cold); :func:`backend` loads it ahead, as the nodes do before their first tick.
"""

from __future__ import annotations

import logging
import os
import weakref
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from youbot_core.control import ControlLaw, FeedbackResult, feedback_step
from youbot_core.errors import KernelError
from youbot_core.model import CONFIG_LEN, N_ARM
from youbot_core.next_state import next_state as next_state_reference
from youbot_core.next_state import saturated
from youbot_core.se3 import SE3, row_to_se3

_log = logging.getLogger("youbot_core.servo")
#: The environment variable that chooses the backend, and its values.
KERNEL_ENV = "YOUBOT_KERNEL"
KERNEL_CHOICES = ("auto", "compiled", "numpy")


@dataclass(frozen=True)
class PlantStep:
    """NextState's settings: servo period dt (s) and the 9 speed limits (rad/s, NextState order)."""

    dt: float
    max_speed: NDArray[np.float64]


@dataclass
class Run:
    """B closed-loop runs of one task (same plan and law, gains per member), advanced by :meth:`steps`.

    Arrays lead with the member axis: ``q`` (B, 12) and ``integral`` (B, 6) are the current state;
    ``configs`` (B, N, 12) (only with ``keep_configs``, else (B, 1, 12)), ``xerr`` (B, N−1, 6),
    ``limited`` (B, N−1, 5: the limited joints), ``saturated`` (B, N−1), ``dropped`` (B, N−1: singular values the last
    solve
    dropped) and ``posture_scaled`` (B, N−1: the null-space motion was scaled down) are per step.
    """

    rows: NDArray[np.float64]
    law: ControlLaw
    plant: PlantStep
    kp: NDArray[np.float64]  #: (B,) scalar gains, 1/s
    ki: NDArray[np.float64]  #: (B,), 1/s²
    start: NDArray[np.float64]  #: (12,) the configuration at tick 0
    keep_configs: bool = True
    q: NDArray[np.float64] = field(init=False)
    integral: NDArray[np.float64] = field(init=False)
    configs: NDArray[np.float64] = field(init=False)
    xerr: NDArray[np.float64] = field(init=False)
    limited: NDArray[np.bool_] = field(init=False)
    saturated: NDArray[np.bool_] = field(init=False)
    dropped: NDArray[np.int8] = field(init=False)
    posture_scaled: NDArray[np.bool_] = field(init=False)
    #: V_d per step, the same for every member (the compiled backend fills it on first use).
    vd: NDArray[np.float64] | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        B, n = len(self.kp), len(self.rows)
        self.rows = np.ascontiguousarray(self.rows, dtype=np.float64)
        self.q = np.tile(np.asarray(self.start, dtype=np.float64), (B, 1))
        self.integral = np.zeros((B, 6))
        self.configs = np.empty((B, n if self.keep_configs else 1, CONFIG_LEN))
        self.configs[:, 0] = self.q
        self.xerr = np.empty((B, n - 1, 6))
        self.limited = np.zeros((B, n - 1, N_ARM), dtype=np.bool_)
        self.saturated = np.zeros((B, n - 1), dtype=np.bool_)
        self.dropped = np.zeros((B, n - 1), dtype=np.int8)
        self.posture_scaled = np.zeros((B, n - 1), dtype=np.bool_)

    def steps(self, s0: int, s1: int, hold: NDArray[np.bool_]) -> None:
        """Steps s0..s1−1 for every member; a member with ``hold`` applies zero speeds (a safe stop)."""
        backend().run(self, s0, s1, np.ascontiguousarray(hold, dtype=np.bool_))


class NumpyBackend:
    """The reference: control.feedback_step and next_state.next_state, one tick at a time in Python."""

    name = "numpy"

    def __init__(self, reason: str | None = None) -> None:
        #: Why the compiled kernel is not used (None when numpy was asked for).
        self.reason = reason

    def control_step(
        self, law: ControlLaw, q: NDArray[np.float64], xd: SE3, xd_next: SE3, integral: NDArray[np.float64]
    ) -> FeedbackResult:
        return feedback_step(law, np.asarray(q, dtype=float), xd, xd_next, np.asarray(integral, dtype=float))

    def next_state(
        self, config: NDArray[np.float64], controls: NDArray[np.float64], plant: PlantStep
    ) -> tuple[NDArray[np.float64], bool]:
        return (next_state_reference(config, controls, plant.dt, plant.max_speed), saturated(controls, plant.max_speed))

    def run(self, run: Run, s0: int, s1: int, hold: NDArray[np.bool_]) -> None:
        for b in range(len(run.kp)):
            law = run.law.with_gains(run.kp[b], run.ki[b])
            q, integral = run.q[b].copy(), run.integral[b].copy()
            for i in range(s0, s1):
                fb = feedback_step(law, q, row_to_se3(run.rows[i]), row_to_se3(run.rows[i + 1]), integral)
                integral = fb.integral
                run.xerr[b, i] = fb.xerr
                run.limited[b, i, list(fb.limited_joints)] = True
                run.dropped[b, i] = fb.dropped
                run.posture_scaled[b, i] = fb.posture_scale < 1.0
                controls = np.zeros_like(fb.controls) if hold[b] else fb.controls
                q, run.saturated[b, i] = self.next_state(q, controls, run.plant)
                if run.keep_configs:
                    run.configs[b, i + 1] = q
            run.q[b], run.integral[b] = q, integral


#: The kernel's bit mask of limited joints (bit j: θ_j+1) as FeedbackResult.limited_joints.
_LIMITED_JOINTS = tuple(tuple(j for j in range(N_ARM) if mask >> j & 1) for mask in range(1 << N_ARM))


class CompiledBackend:
    """The numba kernel, with each law's and plant's settings packed once (cached per object)."""

    name = "compiled"

    def __init__(self, kernel) -> None:
        kernel.PLANT_LAYOUT.check_packs(PlantStep)  # a PlantStep field the kernel does not pack fails here
        self.kernel = kernel
        self.reason = None
        #: Per law: its step setup, (K_p, K_i, law vector, robot vector), the kernel's ``_SETUP`` tuple.
        self._laws: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._plants: dict[int, tuple[PlantStep, NDArray[np.float64]]] = {}
        self._warm_up()

    def _warm_up(self) -> None:
        # The first call of each entry point pays a few ms of one-time set-up (LAPACK pointers, the
        # runtime): pay it here, at load, not on a node's first tick.
        law = ControlLaw(
            kp=np.eye(6),
            ki=np.zeros((6, 6)),
            dt=0.01,
            joint_limits=np.array([[-1.0, 1.0]] * N_ARM),
            posture_gain=1.0,
            speed_limits=np.ones(9),
        )
        q = np.zeros(CONFIG_LEN)
        self.control_step(law, q, np.eye(4), np.eye(4), np.zeros(6))
        self.next_state(q, np.zeros(9), PlantStep(0.01, np.ones(9)))

    def _setup(self, law: ControlLaw) -> tuple:
        setup = self._laws.get(law)
        if setup is None:
            f8 = np.float64
            setup = self._laws[law] = (
                np.ascontiguousarray(law.kp, dtype=f8),
                np.ascontiguousarray(law.ki, dtype=f8),
                self.kernel.pack_law(law),
                self.kernel.ROBOT,
            )
        return setup

    def _plant(self, plant: PlantStep) -> NDArray[np.float64]:
        hit = self._plants.get(id(plant))
        if hit is None or hit[0] is not plant:
            hit = self._plants[id(plant)] = (plant, self.kernel.pack_plant(plant))
        return hit[1]

    def control_step(
        self, law: ControlLaw, q: NDArray[np.float64], xd: SE3, xd_next: SE3, integral: NDArray[np.float64]
    ) -> FeedbackResult:
        f8 = np.float64
        out = controls, xerr, vd, v, je = np.empty(9), np.empty(6), np.empty(6), np.empty(6), np.empty((6, 9))
        acc = np.array(integral, dtype=f8)  # a copy: the kernel updates it in place
        dropped, alpha, _, speed_scale, limited = self.kernel.control_step(
            np.ascontiguousarray(q, dtype=f8),
            acc,
            (np.ascontiguousarray(xd, dtype=f8), np.ascontiguousarray(xd_next, dtype=f8)),
            self._setup(law),
            out,
        )
        return FeedbackResult(controls, xerr, vd, v, je, acc, _LIMITED_JOINTS[limited], dropped, alpha, speed_scale)

    def next_state(
        self, config: NDArray[np.float64], controls: NDArray[np.float64], plant: PlantStep
    ) -> tuple[NDArray[np.float64], bool]:
        out = np.empty(CONFIG_LEN)
        clipped = self.kernel.next_state_step(
            np.ascontiguousarray(config, dtype=np.float64),
            np.ascontiguousarray(controls, dtype=np.float64),
            self._plant(plant),
            out,
        )
        return out, bool(clipped)

    def run(self, run: Run, s0: int, s1: int, hold: NDArray[np.bool_]) -> None:
        k = self.kernel
        if run.vd is None:  # V_d is the same for every member: once per run
            run.vd = np.empty((len(run.rows) - 1, 6))
            k.feedforward_twists(run.rows, k.ROBOT, run.law.dt, run.vd)
        eye = np.eye(6)
        KP = np.ascontiguousarray(run.kp[:, None, None] * eye)
        KI = np.ascontiguousarray(run.ki[:, None, None] * eye)
        loop = k.run_parallel if len(run.kp) > 1 else k.run_serial
        # The kernel's tuples (_PLAN, _MEMBERS, _VECTORS, _RECORD); configs keeps every tick when it has a
        # row per plan row (keep_configs).
        loop(
            (run.rows, run.vd),
            (run.q, run.integral, KP, KI, hold),
            (self._setup(run.law)[2], k.ROBOT, self._plant(run.plant)),
            (run.configs, run.xerr, run.limited, run.saturated, run.dropped, run.posture_scaled),
            s0,
            s1,
        )


_BACKEND: NumpyBackend | CompiledBackend | None = None


def backend() -> NumpyBackend | CompiledBackend:
    """The backend of this process, loaded on first use (see the module docstring for ``YOUBOT_KERNEL``)."""
    global _BACKEND
    if _BACKEND is None:
        _BACKEND = _load()
    return _BACKEND


def _load() -> NumpyBackend | CompiledBackend:
    choice = os.environ.get(KERNEL_ENV, "auto").strip().lower() or "auto"
    if choice not in KERNEL_CHOICES:
        _log.warning("youbot_core: %s=%r is not one of %s; using 'auto'", KERNEL_ENV, choice, ", ".join(KERNEL_CHOICES))
        choice = "auto"
    if choice == "numpy":
        return NumpyBackend()
    try:
        from youbot_core import kernel
    except (ImportError, RuntimeError, OSError) as exc:  # numba or SciPy missing, or no usable cache
        why = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else 'no message'}"
        if choice == "compiled":
            raise KernelError(f"{KERNEL_ENV}=compiled, but the compiled kernel cannot load ({why})") from exc
        _log.warning("youbot_core: compiled kernel unavailable (%s); running the numpy reference (slower)", why)
        return NumpyBackend(reason=why)
    return CompiledBackend(kernel)


def control_step(
    law: ControlLaw, q: NDArray[np.float64], xd: SE3, xd_next: SE3, integral: NDArray[np.float64]
) -> FeedbackResult:
    """One step of ``law`` at configuration ``q`` (φ, x, y, θ1..θ5, …) for the reference pair; inputs validated."""
    return backend().control_step(law, q, xd, xd_next, integral)


def next_state(
    config: NDArray[np.float64], controls: NDArray[np.float64], plant: PlantStep
) -> tuple[NDArray[np.float64], bool]:
    """(the configuration after one tick of ``controls`` clipped to the limits, whether any was clipped)."""
    return backend().next_state(config, controls, plant)
