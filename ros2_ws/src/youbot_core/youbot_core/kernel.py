"""The compiled servo step (numba): the control law (with the integral's anti-windup and the uniform
speed scaling), the joint-limit holds and NextState in machine code.

This is the fast path of :mod:`youbot_core.servo`; :mod:`youbot_core.control`,
:mod:`youbot_core.se3`, :mod:`youbot_core.mecanum` and :mod:`youbot_core.next_state` are its
specification, and ``tests/youbot_core/test_kernel.py`` holds it to them to 1e-12 on every branch. Every
formula below names the reference function it mirrors.

Rules this file follows (measured in the design note on the kernel):

- **Everything jitted lives in this one file.** numba's cache key covers this file's bytes only,
  and module globals are frozen into the compiled code, so the compiled code reads no constant of
  another module: the robot's geometry, the SE(3) thresholds, the law's settings and NextState's
  settings and thresholds (odometry's ω ≈ 0, ``next_state.SATURATION_RTOL``) arrive in three
  packed vectors, built from the modules that define them (see *The packed vectors*).
- **Explicit signatures**: the entry points compile (or load from the cache) at import, and a
  wrong dtype or a non-contiguous array raises ``TypeError`` instead of compiling mid-run. Their
  arguments come in a few tuples (the step's settings, the outputs, a run's members and records),
  each spelled once below as a signature type (``_SETUP``, ``_STEP_OUT``, ...).
- ``cache=True``: compiled once per machine into ``__pycache__`` beside this file, or into
  ``NUMBA_CACHE_DIR`` when that is set; ``make setup`` warms it.
- No ``fastmath`` (it would reorder sums and fuse multiply-adds); scalar loops over preallocated
  work arrays instead of ``@`` on 4×4 and 6×6 matrices.
- **The solve.** ``pinv(J S)`` needs an SVD (LAPACK, about 14 µs). When J S provably keeps every
  singular value it equals the least-norm solution Q R⁻ᵀ from a Householder QR of (J S)ᵀ, which
  costs about a microsecond: with R's Frobenius condition bound κ_F = ‖R‖_F ‖R⁻¹‖_F ≥ σ_max/σ_min,
  κ_F ≤ CERTIFY / pinv_tol proves that no σ falls below pinv_tol·σ_max. Otherwise (a rank-deficient
  or nearly singular J, a singular value near the cut-off) the kernel takes the SVD, with numpy's
  cut-off rule. Both branches are backward stable (error ≈ cond(J S)·ε), unlike the normal
  equations (cond²·ε).
- The batch runs members in parallel (``prange``), each through the same serial loop one run uses.

**The packed vectors.** ``robot`` (:data:`ROBOT`: the arm's geometry, T_b0 and T_0b, log6's
thresholds), ``law`` (:func:`pack_law`: a :class:`~youbot_core.control.ControlLaw`'s settings) and
``plant`` (:func:`pack_plant`: a :class:`~youbot_core.servo.PlantStep` with the chassis' F and
NextState's thresholds) are float64 vectors, each declared once below as an ordered list of fields,
a :class:`Layout`: one ``field(name, size, source)`` line per field, whose source is an attribute of
the packed object (by default the one of the field's name, optionally converted) or a constant
``value`` of the module that defines it. Each line returns the field's offset, bound to a
module-level integer (``R_``, ``L_`` or ``P_`` and the name in capitals) that numba freezes into
the compiled code; ``seal()`` returns the length and :meth:`Layout.pack` fills a vector. No offset
is written by hand, and these are checked at import (:class:`LayoutError`, with a message naming
what to add): every constant matches its field, every field of ControlLaw is packed or declared to
travel separately (the gains: a batch varies them per member), so a new setting of the law fails
here until the kernel packs it, and the choice codes cover ``control.ANTI_WINDUP`` and
``control.SPEED_LIMITING``. PlantStep's fields are checked the same way when the servo loads the
kernel. ``print(kernel.LAW_LAYOUT)`` shows a layout as a table.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numba
import numpy as np
import scipy.linalg.cython_lapack  # noqa: F401 - numba's np.linalg needs SciPy's LAPACK; fail here, clearly
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from youbot_core import control, mecanum, model, se3
from youbot_core.next_state import SATURATION_RTOL  # packed into the plant vector, like every constant here

#: The structural sizes the compiled loops are written for (frozen; checked against model below).
N_ARM, N_WHEELS, N_Q = 5, 4, 9

#: Certify the QR solve when κ_F ≤ CERTIFY / pinv_tol: half the bound, ample slack for the rounding
#: in R and R⁻¹ (a certificate only decides which of two equal answers is computed).
CERTIFY = 0.5

# --- the packed vectors: how a layout is declared --------------------------------------------------------


class LayoutError(Exception):
    """A packed vector's declaration disagrees with what it packs: a programming error, raised at import."""


@dataclasses.dataclass(frozen=True)
class Field:
    """``size`` float64 entries from ``offset``: attribute ``attr`` of the packed object through
    ``convert``, or the constant ``value`` when ``attr`` is None. A source of None packs as zeros
    (an absent optional setting; its flag says so), a single number fills the field."""

    name: str
    offset: int
    size: int
    attr: str | None = None
    convert: Callable[[Any], Any] | None = None
    value: NDArray[np.float64] | None = None

    def read(self, obj: object) -> NDArray[np.float64]:
        raw = self.value if self.attr is None else getattr(obj, self.attr)
        if self.convert is not None:
            raw = self.convert(raw)
        if raw is None:
            return np.zeros(self.size)
        flat = np.asarray(raw, dtype=np.float64).reshape(-1)
        if flat.size == 1:
            return np.full(self.size, flat[0])
        if flat.size != self.size:
            raise LayoutError(f"kernel: field {self.name!r} holds {self.size} numbers, its source gives {flat.size}")
        return flat


class Layout:
    """A packed float64 vector, declared as an ordered list of fields (see the module docstring).

    >>> demo = Layout("demo", "D_")
    >>> demo.field("dt"), demo.field("limits", 2, attr="bounds"), demo.field("eps", value=1e-9), demo.seal()
    (0, 1, 3, 4)
    >>> from types import SimpleNamespace
    >>> demo.pack(SimpleNamespace(dt=0.01, bounds=(-1.0, 1.0))).tolist()
    [0.01, -1.0, 1.0, 1e-09]
    >>> demo.check_packs(dataclasses.make_dataclass("Law", ["dt", "bounds", "gain"]))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    youbot_core.kernel.LayoutError: kernel: Law.gain is neither packed in the demo layout nor declared to travel ...
    """

    def __init__(self, name: str, prefix: str) -> None:
        self.name, self.prefix = name, prefix
        self.fields: list[Field] = []
        self.length: int | None = None  # set by seal()
        #: Fields of the packed dataclass that reach the kernel another way (seal's ``separate``).
        self.separate: tuple[str, ...] = ()

    def field(
        self,
        name: str,
        size: int = 1,
        *,
        attr: str | None = None,
        convert: Callable[[Any], Any] | None = None,
        value: ArrayLike | None = None,
    ) -> int:
        """Append a field and return its offset. Its source: ``value`` (a constant), else attribute
        ``attr`` (default: ``name``) of the packed object, through ``convert`` if given."""
        if self.length is not None:
            raise LayoutError(f"kernel: the {self.name} layout is sealed; declare {name!r} before seal()")
        if any(f.name == name for f in self.fields):
            raise LayoutError(f"kernel: the {self.name} layout declares {name!r} twice")
        offset = sum(f.size for f in self.fields)
        if value is not None:
            if attr is not None or convert is not None:
                raise LayoutError(f"kernel: field {name!r} has a constant value and an attribute source")
            entry = Field(name, offset, size, value=np.asarray(value, dtype=np.float64).reshape(-1))
            entry.read(None)  # a constant of the wrong size fails here, at import
        else:
            entry = Field(name, offset, size, attr=name if attr is None else attr, convert=convert)
        self.fields.append(entry)
        return offset

    def seal(self, packs: type | None = None, *, separate: tuple[str, ...] = ()) -> int:
        """No more fields; the vector's length. With ``packs`` (a dataclass), :meth:`check_packs` it;
        ``separate`` names its fields that reach the kernel another way."""
        self.length = sum(f.size for f in self.fields)
        self.separate = tuple(separate)
        if packs is not None:
            self.check_packs(packs)
        return self.length

    @property
    def reads(self) -> set[str]:
        """The attributes of the packed object this layout reads."""
        return {f.attr for f in self.fields if f.attr is not None}

    def check_packs(self, cls: type) -> None:
        """Every field of dataclass ``cls`` is read by this layout or declared :attr:`separate`, and the
        layout reads nothing ``cls`` lacks."""
        names = [f.name for f in dataclasses.fields(cls)]
        for name in names:
            if name not in self.reads and name not in self.separate:
                raise LayoutError(
                    f"kernel: {cls.__name__}.{name} is neither packed in the {self.name} layout nor declared to travel "
                    f"separately: add a field for it to {self.name}'s declaration in youbot_core/kernel.py (and read "
                    f"it in the compiled code), or name it in seal(separate=...)"
                )
        for name in sorted((self.reads | set(self.separate)) - set(names)):
            raise LayoutError(f"kernel: the {self.name} layout reads {cls.__name__}.{name}, which does not exist")

    def pack(self, obj: object = None) -> NDArray[np.float64]:
        """The vector for ``obj`` (None for a layout of constants only)."""
        if self.length is None:
            raise LayoutError(f"kernel: the {self.name} layout is not sealed")
        out = np.empty(self.length)
        for f in self.fields:
            out[f.offset : f.offset + f.size] = f.read(obj)
        return out

    def unpack(self, vector: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
        """Each field's entries in ``vector``, by name (views)."""
        return {f.name: vector[f.offset : f.offset + f.size] for f in self.fields}

    def check_constants(self, namespace: dict[str, Any], length_name: str) -> None:
        """The module's integer constants of this layout are exactly its fields' offsets, and its length."""
        declared = {self.prefix + f.name.upper(): f.offset for f in self.fields}
        for name, offset in declared.items():
            if namespace.get(name) != offset:
                raise LayoutError(
                    f"kernel: {name} must be the {self.name} layout's field() offset {offset}, "
                    f"got {namespace.get(name)!r}"
                )
        for name, value in namespace.items():
            if name.startswith(self.prefix) and isinstance(value, int) and name not in declared:
                raise LayoutError(f"kernel: {name} = {value} is not a field of the {self.name} layout: declare it")
        if namespace.get(length_name) != self.length:
            raise LayoutError(f"kernel: {length_name} must be the {self.name} layout's seal() = {self.length}")

    def __str__(self) -> str:
        rows = [f"{self.name} layout ({self.length} float64):"]
        for f in self.fields:
            source = "constant" if f.attr is None else f".{f.attr}" + (f" -> {f.convert.__name__}" if f.convert else "")
            rows.append(f"  {self.prefix}{f.name.upper():<20} {f.offset:>3}  x{f.size:<3} {source}")
        return "\n".join(rows)


def _given(setting: object) -> float:
    """An optional setting's flag: 1 when it is set, 0 when it is None."""
    return 0.0 if setting is None else 1.0


# --- the packed vectors: the three declarations (the only place a layout is defined) ---------------------

#: robot: the model's constants and log6's thresholds, read from model and se3.
ROBOT_LAYOUT = Layout("robot", "R_")
R_ARM_X = ROBOT_LAYOUT.field("arm_x", value=model.ARM_X_OFFSET)  # m, like the rest of the arm
R_SHOULDER_Z = ROBOT_LAYOUT.field("shoulder_z", value=model.SHOULDER_Z_0)
R_UPPER = ROBOT_LAYOUT.field("upper", value=model.UPPER_ARM)
R_FORE = ROBOT_LAYOUT.field("fore", value=model.FOREARM)
R_HAND = ROBOT_LAYOUT.field("hand", value=model.HAND)
R_CHASSIS_H = ROBOT_LAYOUT.field("chassis_h", value=model.CHASSIS_HEIGHT)
R_T_B0 = ROBOT_LAYOUT.field("t_b0", 16, value=model.T_B0)  # row-major
R_T_0B = ROBOT_LAYOUT.field("t_0b", 16, value=se3.trans_inv(model.T_B0))  # T_b0⁻¹, row-major
R_SMALL_ANGLE = ROBOT_LAYOUT.field("small_angle", value=se3.SMALL_ANGLE)
R_NEAR_PI = ROBOT_LAYOUT.field("near_pi", value=se3.NEAR_PI)
ROBOT_LEN = ROBOT_LAYOUT.seal()

#: control.ANTI_WINDUP's methods and control.SPEED_LIMITING's choices as the law vector's codes.
AW_NONE, AW_CONDITIONAL, AW_CLAMP = 0.0, 1.0, 2.0
ANTI_WINDUP_CODES = {"none": AW_NONE, "conditional": AW_CONDITIONAL, "clamp": AW_CLAMP}
SPEED_LIMITING_CODES = {"clip": 0.0, "scale": 1.0}  # 1: scale the whole command (needs the speed limits)


def _anti_windup_code(method: str) -> float:
    return ANTI_WINDUP_CODES[method]


def _speed_limiting_code(choice: str) -> float:
    return SPEED_LIMITING_CODES[choice]


#: law: a ControlLaw's settings. The gains travel separately: a batch varies them per member.
LAW_LAYOUT = Layout("law", "L_")
L_DT = LAW_LAYOUT.field("dt")  # s
L_PINV_TOL = LAW_LAYOUT.field("pinv_tol")
L_WHEEL_WEIGHT = LAW_LAYOUT.field("wheel_weight")
L_POSTURE_GAIN = LAW_LAYOUT.field("posture_gain")  # 1/s
L_HAS_LIMITS = LAW_LAYOUT.field("has_limits", attr="joint_limits", convert=_given)
L_HAS_SPEED_LIMITS = LAW_LAYOUT.field("has_speed_limits", attr="speed_limits", convert=_given)
L_LIMITS = LAW_LAYOUT.field("limits", 2 * N_ARM, attr="joint_limits")  # (lower, upper) of θ1..θ5, rad
L_SPEED_LIMITS = LAW_LAYOUT.field("speed_limits", N_Q)  # rad/s, J_e's column order
L_F6 = LAW_LAYOUT.field("f6", 6 * N_WHEELS, attr="geom", convert=mecanum.f6_matrix)  # F6 (6×4), row-major
L_ANTI_WINDUP = LAW_LAYOUT.field("anti_windup", convert=_anti_windup_code)
L_INTEGRAL_WINDOW = LAW_LAYOUT.field("integral_window")
L_INTEGRAL_LIMIT = LAW_LAYOUT.field("integral_limit")
L_SPEED_SCALING = LAW_LAYOUT.field("speed_scaling", attr="speed_limiting", convert=_speed_limiting_code)
LAW_LEN = LAW_LAYOUT.seal(control.ControlLaw, separate=("kp", "ki"))

#: plant: a PlantStep (NextState's period and limits), the chassis' F and NextState's thresholds.
PLANT_LAYOUT = Layout("plant", "P_")
P_DT = PLANT_LAYOUT.field("dt")  # s
P_MAX_SPEED = PLANT_LAYOUT.field("max_speed", N_Q)  # rad/s, NextState order (θ̇1..θ̇5, u1..u4)
P_F = PLANT_LAYOUT.field("f", 3 * N_WHEELS, value=mecanum.f_matrix(model.ChassisGeometry()))  # F (3×4), row-major
P_SMALL_ROTATION = PLANT_LAYOUT.field("small_rotation", value=mecanum.SMALL_ROTATION)
P_SATURATION_RTOL = PLANT_LAYOUT.field("saturation_rtol", value=SATURATION_RTOL)
PLANT_LEN = PLANT_LAYOUT.seal()  # PlantStep is checked by servo, which defines it


def _check_declarations() -> None:
    """What the compiled code takes for granted, checked at import (LayoutError names what to fix)."""
    if (N_ARM, N_WHEELS, N_Q) != (model.N_ARM, model.N_WHEELS, model.CONTROLS_LEN):
        raise LayoutError(
            f"kernel: written for {N_ARM} arm joints and {N_WHEELS} wheels, model has "
            f"{model.N_ARM} and {model.N_WHEELS}"
        )
    for codes, choices, what in (
        (ANTI_WINDUP_CODES, control.ANTI_WINDUP, "control.ANTI_WINDUP"),
        (SPEED_LIMITING_CODES, control.SPEED_LIMITING, "control.SPEED_LIMITING"),
    ):
        if set(codes) != set(choices):
            raise LayoutError(f"kernel: the law's codes {sorted(codes)} do not match {what} {sorted(choices)}")
    for layout, length_name in ((ROBOT_LAYOUT, "ROBOT_LEN"), (LAW_LAYOUT, "LAW_LEN"), (PLANT_LAYOUT, "PLANT_LEN")):
        layout.check_constants(globals(), length_name)


_check_declarations()

#: The robot vector, packed at import from the modules that define its constants.
ROBOT = ROBOT_LAYOUT.pack()


def pack_law(law: control.ControlLaw) -> NDArray[np.float64]:
    """A :class:`youbot_core.control.ControlLaw`'s settings as the law vector (its gains travel separately)."""
    return LAW_LAYOUT.pack(law)


def pack_plant(plant: Any) -> NDArray[np.float64]:
    """A :class:`youbot_core.servo.PlantStep` (``dt`` s, ``max_speed`` rad/s) as the plant vector."""
    return PLANT_LAYOUT.pack(plant)


# --- SE(3) (se3.py) ---------------------------------------------------------------------------------


@njit(cache=True)
def _matmul4(a, b, out):
    for i in range(4):
        for j in range(4):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j] + a[i, 3] * b[3, j]


@njit(cache=True)
def _trans_inv(T, out):
    """se3.trans_inv: (Rᵀ, −Rᵀp)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = T[j, i]
        out[i, 3] = -(T[0, i] * T[0, 3] + T[1, i] * T[1, 3] + T[2, i] * T[2, 3])
        out[3, i] = 0.0
    out[3, 3] = 1.0


@njit(cache=True)
def _adjoint(T, out):
    """se3.adjoint: [[R, 0], [[p]R, R]]."""
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    for i in range(3):
        for j in range(3):
            out[i, j] = T[i, j]
            out[i + 3, j + 3] = T[i, j]
            out[i, j + 3] = 0.0
    for j in range(3):  # [p] R, column by column: p × R[:, j]
        r0, r1, r2 = T[0, j], T[1, j], T[2, j]
        out[3, j] = py * r2 - pz * r1
        out[4, j] = pz * r0 - px * r2
        out[5, j] = px * r1 - py * r0


@njit(cache=True)
def _log6(T, robot, out):
    """se3.log6 (with se3.log3): the exponential coordinates (ω̂θ, vθ) of T. Returns the branch taken:
    0 generic, 1 θ ≈ 0 (θ < SMALL_ANGLE), 2 θ ≈ π (π − θ < NEAR_PI)."""
    small, near_pi = robot[R_SMALL_ANGLE], robot[R_NEAR_PI]
    vx = (T[2, 1] - T[1, 2]) / 2.0
    vy = (T[0, 2] - T[2, 0]) / 2.0
    vz = (T[1, 0] - T[0, 1]) / 2.0
    sin_theta = math.sqrt(vx * vx + vy * vy + vz * vz)
    cos_theta = (T[0, 0] + T[1, 1] + T[2, 2] - 1.0) / 2.0
    theta = math.atan2(sin_theta, cos_theta)
    branch = 0
    if theta < small:
        wx, wy, wz = vx, vy, vz
        branch = 1
    elif math.pi - theta < near_pi:
        # log3's θ ≈ π branch: the axis from the best column of B = ω̂ω̂ᵀ, signed by vee(R − Rᵀ).
        denom = 1.0 - cos_theta
        b00 = (T[0, 0] - cos_theta) / denom
        b11 = (T[1, 1] - cos_theta) / denom
        b22 = (T[2, 2] - cos_theta) / denom
        col = 0
        if b11 > b00:
            col = 1
        if b22 > (b11 if col == 1 else b00):
            col = 2
        bcc = b00 if col == 0 else (b11 if col == 1 else b22)
        # Column `col` of B: (R + Rᵀ)/2 − cos θ I, over 1 − cos θ.
        a0 = ((T[0, col] + T[col, 0]) / 2.0 - (cos_theta if col == 0 else 0.0)) / denom
        a1 = ((T[1, col] + T[col, 1]) / 2.0 - (cos_theta if col == 1 else 0.0)) / denom
        a2 = ((T[2, col] + T[col, 2]) / 2.0 - (cos_theta if col == 2 else 0.0)) / denom
        root = math.sqrt(max(bcc, 1e-300))
        a0, a1, a2 = a0 / root, a1 / root, a2 / root
        norm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        a0, a1, a2 = a0 / norm, a1 / norm, a2 / norm
        if a0 * vx + a1 * vy + a2 * vz < 0.0:
            a0, a1, a2 = -a0, -a1, -a2
        wx, wy, wz = a0 * theta, a1 * theta, a2 * theta
        branch = 2
    else:
        f = theta / sin_theta
        wx, wy, wz = vx * f, vy * f, vz * f
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    out[0], out[1], out[2] = wx, wy, wz
    th = math.sqrt(wx * wx + wy * wy + wz * wz)
    if th < small:  # pure translation: v = p − ω × p / 2
        out[3] = px - 0.5 * (wy * pz - wz * py)
        out[4] = py - 0.5 * (wz * px - wx * pz)
        out[5] = pz - 0.5 * (wx * py - wy * px)
        return branch
    # θ·G⁻¹(θ)p = p − (θ/2)[ω̂]p + (1 − (θ/2)cot(θ/2))[ω̂]²p, ω̂ = ω/θ.
    ux, uy, uz = wx / th, wy / th, wz / th
    cx, cy, cz = uy * pz - uz * py, uz * px - ux * pz, ux * py - uy * px
    ccx, ccy, ccz = uy * cz - uz * cy, uz * cx - ux * cz, ux * cy - uy * cx
    half = th / 2.0
    coeff = 1.0 - half * (math.cos(half) / math.sin(half))
    out[3] = px - half * cx + coeff * ccx
    out[4] = py - half * cy + coeff * ccy
    out[5] = pz - half * cz + coeff * ccz
    return branch


@njit(cache=True)
def _row_to_se3(row, out):
    """se3.row_to_se3: r11..r33, px, py, pz."""
    for i in range(3):
        for j in range(3):
            out[i, j] = row[3 * i + j]
        out[i, 3] = row[9 + i]
        out[3, i] = 0.0
    out[3, 3] = 1.0


# --- the robot (model.py) ------------------------------------------------------------------------


@njit(cache=True)
def _arm_kinematics(q, robot, T0e, jarm):
    """model.arm_kinematics on θ = q[3:8]: T_0e and the body Jacobian J_arm (6×5), same closed form."""
    AX, SZ, UA, FA, HA = robot[R_ARM_X], robot[R_SHOULDER_Z], robot[R_UPPER], robot[R_FORE], robot[R_HAND]
    c1, c2, c3, c4, c5 = math.cos(q[3]), math.cos(q[4]), math.cos(q[5]), math.cos(q[6]), math.cos(q[7])
    s1, s2, s3, s4, s5 = math.sin(q[3]), math.sin(q[4]), math.sin(q[5]), math.sin(q[6]), math.sin(q[7])
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    c34, s34 = c3 * c4 - s3 * s4, s3 * c4 + c3 * s4
    c234, s234 = c23 * c4 - s23 * s4, s23 * c4 + c23 * s4
    x_e = AX - UA * s2 - FA * s23 - HA * s234
    z_e = SZ + UA * c2 + FA * c23 + HA * c234
    r00, r01, r02 = c234 * c5, -c234 * s5, -s234
    r10, r11, r12 = s5, c5, 0.0 * c5
    r20, r21, r22 = s234 * c5, -s234 * s5, c234
    T0e[0, 0], T0e[0, 1], T0e[0, 2], T0e[0, 3] = c1 * r00 - s1 * r10, c1 * r01 - s1 * r11, c1 * r02 - s1 * r12, c1 * x_e
    T0e[1, 0], T0e[1, 1], T0e[1, 2], T0e[1, 3] = s1 * r00 + c1 * r10, s1 * r01 + c1 * r11, s1 * r02 + c1 * r12, s1 * x_e
    T0e[2, 0], T0e[2, 1], T0e[2, 2], T0e[2, 3] = r20, r21, r22, z_e
    T0e[3, 0], T0e[3, 1], T0e[3, 2], T0e[3, 3] = 0.0, 0.0, 0.0, 1.0
    x4, z4 = 0.0 * c5, -HA + 0.0 * c5
    x3, z3 = -FA * s4, -HA - FA * c4
    x2, z2 = x3 - UA * s34, z3 - UA * c34
    jarm[0, 0], jarm[1, 0], jarm[2, 0] = c5 * s234, -s5 * s234, c234
    jarm[3, 0], jarm[4, 0], jarm[5, 0] = x_e * s5, x_e * c5, 0.0
    jarm[0, 1], jarm[1, 1], jarm[2, 1], jarm[3, 1], jarm[4, 1], jarm[5, 1] = -s5, -c5, 0.0, z2 * c5, -z2 * s5, -x2
    jarm[0, 2], jarm[1, 2], jarm[2, 2], jarm[3, 2], jarm[4, 2], jarm[5, 2] = -s5, -c5, 0.0, z3 * c5, -z3 * s5, -x3
    jarm[0, 3], jarm[1, 3], jarm[2, 3], jarm[3, 3], jarm[4, 3], jarm[5, 3] = -s5, -c5, 0.0, z4 * c5, -z4 * s5, -x4
    for i in range(6):
        jarm[i, 4] = 0.0
    jarm[2, 4] = 1.0


@njit(cache=True)
def _chassis_pose(phi, x, y, height, out):
    """model.chassis_pose: T_sb for (φ, x, y)."""
    c, s = math.cos(phi), math.sin(phi)
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = c, -s, 0.0, x
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = s, c, 0.0, y
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = 0.0, 0.0, 1.0, height
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


# --- the solve (control.pseudoinverse / redundancy_solve) -----------------------------------------------


@njit(cache=True)
def _new_solve_work():
    return (
        np.empty((6, N_Q)),
        np.empty(6),
        np.empty(6),
        np.empty((6, 6)),
        np.empty((6, N_Q)),
        np.empty(N_Q),
        np.empty(6),
    )


@njit(cache=True)
def _apply_reflector(W, w0, tau, k, x):
    """x ← (I − τ w wᵀ) x for reflector k: w = (w0 at k, W[k, k+1:] after it), zeros before k."""
    s = w0 * x[k]
    for i in range(k + 1, N_Q):
        s += W[k, i] * x[i]
    s *= tau
    x[k] -= s * w0
    for i in range(k + 1, N_Q):
        x[i] -= s * W[k, i]


@njit(cache=True)
def _least_norm(js, tol, v, z0, want_proj, x, proj, work):
    """x = pinv(js)·v and, if ``want_proj``, proj = pinv(js)·js·z0 (control.pseudoinverse's cut-off).

    Returns (singular values dropped, whether the certified QR branch ran). The QR branch drops
    none; the SVD branch applies numpy's rule σ > tol·σ_max.
    """
    W, w0s, taus, Rinv, P, t9, t6 = work
    m = 6
    # Householder QR of A = jsᵀ (9×6), kept row-wise: row k of W is column k of A. After the loop
    # R[i, j] = W[j, i] (i ≤ j) and reflector k is w = (w0s[k], W[k, k+1:]), H_k = I − τ_k w wᵀ.
    for k in range(m):
        for i in range(N_Q):
            W[k, i] = js[k, i]
    singular = False
    for k in range(m):
        sub = 0.0
        for i in range(k + 1, N_Q):
            sub += W[k, i] * W[k, i]
        akk = W[k, k]
        alpha = math.sqrt(akk * akk + sub)
        if alpha == 0.0:  # a zero column of A: R is singular, the SVD decides
            singular = True
            w0s[k] = 0.0
            taus[k] = 0.0
            continue
        if akk > 0.0:
            alpha = -alpha
        w0 = akk - alpha  # |w0| = |akk| + |alpha|: no cancellation
        tau = 2.0 / (w0 * w0 + sub)
        w0s[k], taus[k] = w0, tau
        for j in range(k + 1, m):
            s = w0 * W[j, k]
            for i in range(k + 1, N_Q):
                s += W[k, i] * W[j, i]
            s *= tau
            W[j, k] -= s * w0
            for i in range(k + 1, N_Q):
                W[j, i] -= s * W[k, i]
        W[k, k] = alpha
    certified = False
    if not singular:
        # R⁻¹ by back substitution, then κ_F = ‖R‖_F ‖R⁻¹‖_F ≥ σ_max/σ_min.
        r2, ri2 = 0.0, 0.0
        for j in range(m):
            for i in range(j, -1, -1):
                s = 1.0 if i == j else 0.0
                for k in range(i + 1, j + 1):
                    s -= W[k, i] * Rinv[k, j]
                Rinv[i, j] = s / W[i, i]
                ri2 += Rinv[i, j] * Rinv[i, j]
                r2 += W[j, i] * W[j, i]
        certified = math.sqrt(r2) * math.sqrt(ri2) <= CERTIFY / tol  # False for NaN and inf
    if certified:
        # x = Q R⁻ᵀ v, Q = H_0 ··· H_5 [I; 0]: y = R⁻ᵀ v, then the reflectors right to left.
        for i in range(m):
            s = 0.0
            for k in range(i + 1):
                s += Rinv[k, i] * v[k]
            x[i] = s
        for i in range(m, N_Q):
            x[i] = 0.0
        for k in range(m - 1, -1, -1):
            _apply_reflector(W, w0s[k], taus[k], k, x)
        if want_proj:  # pinv(js)·js = Q Qᵀ when js has full row rank
            for i in range(N_Q):
                proj[i] = z0[i]
            for k in range(m):
                _apply_reflector(W, w0s[k], taus[k], k, proj)
            for i in range(m, N_Q):
                proj[i] = 0.0
            for k in range(m - 1, -1, -1):
                _apply_reflector(W, w0s[k], taus[k], k, proj)
        return 0, True
    # The SVD branch: P = V Σ⁺ Uᵀ with numpy's arithmetic (Σ⁺ scales Uᵀ's rows, then V·(Σ⁺Uᵀ)).
    u, s, vt = np.linalg.svd(js, full_matrices=False)
    dropped = 0
    for k in range(m):
        if s[k] > tol * s[0]:
            t6[k] = 1.0 / s[k]
        else:
            t6[k] = 0.0
            dropped += 1
    for i in range(N_Q):
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += vt[k, i] * (t6[k] * u[j, k])
            P[j, i] = acc  # P stored transposed (6×9): P[j, i] = pinv[i, j]
    for i in range(N_Q):
        acc = 0.0
        for j in range(m):
            acc += P[j, i] * v[j]
        x[i] = acc
    if want_proj:
        for j in range(m):
            acc = 0.0
            for i in range(N_Q):
                acc += js[j, i] * z0[i]
            t6[j] = acc
        for i in range(N_Q):
            acc = 0.0
            for j in range(m):
                acc += P[j, i] * t6[j]
            proj[i] = acc
    return dropped, False


@njit(cache=True)
def _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, work):
    """control.redundancy_solve: speeds = S·pinv(J S)·V + α·S (z0 − pinv(J S) J S z0). Returns (dropped, α)."""
    w = law[L_WHEEL_WEIGHT]
    for i in range(6):
        for j in range(N_Q):
            js[i, j] = je[i, j] * (w if j < N_WHEELS else 1.0)
    any_preferred = False
    for j in range(N_Q):
        if preferred[j] != 0.0:
            any_preferred = True
        z0[j] = preferred[j] / (w if j < N_WHEELS else 1.0)
    dropped, _ = _least_norm(js, law[L_PINV_TOL], v, z0, any_preferred, x, proj, work)
    for j in range(N_Q):
        speeds[j] = (w if j < N_WHEELS else 1.0) * x[j]
    if not any_preferred:
        return dropped, 1.0
    # delta = S (z0 − proj), kept in proj; α from control.posture_scale.
    alpha = 1.0
    for j in range(N_Q):
        proj[j] = (w if j < N_WHEELS else 1.0) * (z0[j] - proj[j])
    if law[L_HAS_SPEED_LIMITS] != 0.0:
        for j in range(N_Q):
            d, lim, s = proj[j], law[L_SPEED_LIMITS + j], speeds[j]
            if abs(s) <= lim < abs(s + d):
                alpha = min(alpha, ((lim if d > 0.0 else -lim) - s) / d)
    for j in range(N_Q):
        speeds[j] = speeds[j] + alpha * proj[j]
    return dropped, alpha


# --- one control step (control.feedback_step) ---------------------------------------------------------


@njit(cache=True)
def _new_control_work():
    return (
        (
            np.empty((4, 4)),
            np.empty((6, 5)),
            np.empty((4, 4)),
            np.empty((4, 4)),
            np.empty((4, 4)),
            np.empty((4, 4)),
            np.empty((6, 6)),
            np.empty(6),
        ),
        (
            np.empty((6, N_Q)),
            np.empty(N_Q),
            np.empty(N_Q),
            np.empty(N_Q),
            np.empty(N_Q),
            np.empty(N_Q),
            np.empty(N_ARM),
            np.empty(N_ARM, dtype=np.bool_),
        ),
        _new_solve_work(),
    )


@njit(cache=True)
def _integrate(integral, xerr, law):
    """control.ControlLaw.integrate: the one place ∫X_err dt is updated, with the law's anti-windup.

    Returns the branch taken: 0 integrated, 1 held (conditional, ‖X_err‖ above the window),
    2 integrated and clamped (some component reached ±integral_limit)."""
    method, dt = law[L_ANTI_WINDUP], law[L_DT]
    if method == AW_CONDITIONAL:
        sq = 0.0
        for i in range(6):
            sq += xerr[i] * xerr[i]
        if math.sqrt(sq) > law[L_INTEGRAL_WINDOW]:
            return 1
    for i in range(6):
        integral[i] = integral[i] + xerr[i] * dt
    if method != AW_CLAMP:
        return 0
    lim = law[L_INTEGRAL_LIMIT]
    clamped = 0
    for i in range(6):
        if integral[i] > lim:
            integral[i], clamped = lim, 2
        elif integral[i] < -lim:
            integral[i], clamped = -lim, 2
    return clamped


@njit(cache=True)
def _control(q, xd, vd, integral, setup, out, work):
    """control.feedback_step with V_d given. ``setup`` is (K_p, K_i, law, robot); writes ``out`` =
    (controls, X_err, V, J_e with the limited joints' columns zeroed, the limited joints) and updates ``integral`` in
    place.
    Returns (dropped, α, log branch of X_err, speed scale)."""
    kp, ki, law, robot = setup
    controls, xerr, v, je, limited = out
    (T0e, jarm, T1, T2, X, XiXd, Ad, t6), (js, speeds, preferred, z0, x, proj, excess_now, leaving), solve = work
    dt = law[L_DT]
    _arm_kinematics(q, robot, T0e, jarm)
    _chassis_pose(q[0], q[1], q[2], robot[R_CHASSIS_H], T1)
    for i in range(4):
        for j in range(4):
            T2[i, j] = robot[R_T_B0 + 4 * i + j]
    _matmul4(T1, T2, X)  # T_sb T_b0
    _matmul4(X, T0e, T1)  # X = T_sb T_b0 T_0e
    _trans_inv(T1, X)
    _matmul4(X, xd, XiXd)  # X⁻¹ X_d
    branch = _log6(XiXd, robot, xerr)
    _integrate(integral, xerr, law)
    _adjoint(XiXd, Ad)
    for i in range(6):
        a = 0.0
        for k in range(6):
            a += Ad[i, k] * vd[k]
        b = 0.0
        for k in range(6):
            b += kp[i, k] * xerr[k]
        c = 0.0
        for k in range(6):
            c += ki[i, k] * integral[k]
        v[i] = a + b + c
    # J_base = [Ad_{T_0e⁻¹ T_b0⁻¹}] F6.
    _trans_inv(T0e, T1)
    for i in range(4):
        for j in range(4):
            T2[i, j] = robot[R_T_0B + 4 * i + j]
    _matmul4(T1, T2, X)
    _adjoint(X, Ad)
    for i in range(6):
        for j in range(N_WHEELS):
            a = 0.0
            for k in range(6):
                a += Ad[i, k] * law[L_F6 + 4 * k + j]
            je[i, j] = a
        for j in range(N_ARM):
            je[i, N_WHEELS + j] = jarm[i, j]
    # control.posture_rates.
    has_limits = law[L_HAS_LIMITS] != 0.0
    gain = law[L_POSTURE_GAIN]
    for j in range(N_WHEELS):
        preferred[j] = 0.0
    for j in range(N_ARM):
        lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
        preferred[N_WHEELS + j] = gain * (0.5 * (lo + hi) - q[3 + j]) if (has_limits and gain > 0.0) else 0.0
        limited[j] = False
    dropped, alpha = _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, solve)
    if has_limits:
        # The joint-limit holds (control.range_excess), at most N_ARM rounds.
        for j in range(N_ARM):
            lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
            th = q[3 + j]
            excess_now[j] = max(max(lo - th, th - hi), 0.0)
        for _ in range(N_ARM):
            new = False
            for j in range(N_ARM):
                leaving[j] = False
                if limited[j]:
                    continue
                lo, hi = law[L_LIMITS + 2 * j], law[L_LIMITS + 2 * j + 1]
                nxt = q[3 + j] + speeds[N_WHEELS + j] * dt
                leaving[j] = max(max(lo - nxt, nxt - hi), 0.0) > excess_now[j]
                new = new or leaving[j]
            if not new:
                break
            for j in range(N_ARM):
                if leaving[j] and not limited[j]:
                    limited[j] = True
                    for i in range(6):
                        je[i, N_WHEELS + j] = 0.0
                    preferred[N_WHEELS + j] = 0.0
            dropped, alpha = _redundancy_solve(je, v, law, preferred, speeds, js, z0, x, proj, solve)
        for j in range(N_ARM):
            if limited[j]:
                speeds[N_WHEELS + j] = 0.0
    # control.uniform_speed_scale, then the clip that absorbs the rounding at the worst speed.
    speed_scale = 1.0
    if law[L_SPEED_SCALING] != 0.0 and law[L_HAS_SPEED_LIMITS] != 0.0:
        worst = 0.0
        for j in range(N_Q):
            worst = max(worst, abs(speeds[j]) / law[L_SPEED_LIMITS + j])
        if worst > 1.0:
            speed_scale = 1.0 / worst
            for j in range(N_Q):
                lim = law[L_SPEED_LIMITS + j]
                speeds[j] = min(max(speeds[j] * speed_scale, -lim), lim)
    for j in range(N_ARM):
        controls[j] = speeds[N_WHEELS + j]
    for j in range(N_WHEELS):
        controls[N_ARM + j] = speeds[j]
    return dropped, alpha, branch, speed_scale


# --- NextState (next_state.py, mecanum.odometry_step) ---------------------------------------------------


@njit(cache=True)
def _next_state(q, controls, plant, out):
    """next_state.next_state with its clipping; returns whether any speed was clipped by more than
    round-off (next_state.saturated, with the plant vector's SATURATION_RTOL)."""
    dt, rtol = plant[P_DT], plant[P_SATURATION_RTOL]
    saturated = False
    d0 = d1 = d2 = d3 = 0.0
    for j in range(N_Q):
        lim = plant[P_MAX_SPEED + j]
        c = controls[j]
        if abs(c) > lim * (1.0 + rtol):
            saturated = True
        u = min(max(c, -lim), lim)
        if j < N_ARM:
            out[3 + j] = q[3 + j] + u * dt
        else:
            dw = u * dt
            out[3 + j] = q[3 + j] + dw
            if j == N_ARM:
                d0 = dw
            elif j == N_ARM + 1:
                d1 = dw
            elif j == N_ARM + 2:
                d2 = dw
            else:
                d3 = dw
    f = plant[P_F:]
    w = f[0] * d0 + f[1] * d1 + f[2] * d2 + f[3] * d3
    vx = f[4] * d0 + f[5] * d1 + f[6] * d2 + f[7] * d3
    vy = f[8] * d0 + f[9] * d1 + f[10] * d2 + f[11] * d3
    if abs(w) < plant[P_SMALL_ROTATION]:  # mecanum.body_displacement's first-order branch
        dphi, dx, dy = w, vx - 0.5 * vy * w, vy + 0.5 * vx * w
    else:
        s, h = math.sin(w), math.sin(0.5 * w)
        versine = 2.0 * h * h  # 1 − cos ω
        dphi, dx, dy = w, (vx * s - vy * versine) / w, (vy * s + vx * versine) / w
    cp, sp = math.cos(q[0]), math.sin(q[0])
    out[0] = q[0] + dphi
    out[1] = q[1] + cp * dx - sp * dy
    out[2] = q[2] + sp * dx + cp * dy
    return saturated


# --- entry points ---------------------------------------------------------------------------------------
# Each bundle of arguments is one tuple, its type spelled once here (plain tuples: numba types a
# namedtuple argument in Python on every call, a plain one in C).

_VEC, _MAT, _STACK = "f8[::1]", "f8[:, ::1]", "f8[:, :, ::1]"
#: setup: (K_p, K_i (6×6), the law vector, the robot vector): what a step needs besides the state.
_SETUP = f"Tuple(({_MAT}, {_MAT}, {_VEC}, {_VEC}))"
#: the reference pair (X_d, X_d,next), 4×4 each.
_REFERENCE = f"UniTuple({_MAT}, 2)"
#: a step's outputs: (controls (9), X_err (6), V_d (6), V (6), J_e (6×9)).
_STEP_OUT = f"Tuple(({_VEC}, {_VEC}, {_VEC}, {_VEC}, {_MAT}))"
#: a run's plan: (rows (N, 13), V_d per step (N−1, 6)).
_PLAN = f"UniTuple({_MAT}, 2)"
#: a run's members: (q (B, 12), ∫X_err (B, 6), K_p (B, 6, 6), K_i (B, 6, 6), hold (B)).
_MEMBERS = f"Tuple(({_MAT}, {_MAT}, {_STACK}, {_STACK}, b1[::1]))"
#: the vectors of a run: (law, robot, plant).
_VECTORS = f"UniTuple({_VEC}, 3)"
#: a run's per-step records: (configs (B, N or 1, 12), X_err (B, N−1, 6), limited (B, N−1, 5),
#: saturated (B, N−1), dropped (B, N−1), posture scaled (B, N−1)).
_RECORD = f"Tuple(({_STACK}, {_STACK}, b1[:, :, ::1], b1[:, ::1], i1[:, ::1], b1[:, ::1]))"


@njit(f"Tuple((i8, f8, i8, f8, i8))({_VEC}, {_VEC}, {_REFERENCE}, {_SETUP}, {_STEP_OUT})", cache=True)
def control_step(q, integral, reference, setup, out):
    """One control step (control.feedback_step) at ``q`` for ``reference`` = (X_d, X_d,next) with
    ``setup`` = (K_p, K_i, law, robot). ``integral`` is updated in place; ``out`` = (controls, X_err,
    V_d, V, J_e) is written. Returns (singular values dropped, posture scale α, X_err's log6 branch,
    speed scale, the limited joints as a bit mask: bit j for θ_j+1)."""
    xd, xd_next = reference
    law, robot = setup[2], setup[3]
    controls, xerr, vd, v, je = out
    work = _new_control_work()
    T1, T2 = work[0][2], work[0][3]
    _trans_inv(xd, T1)
    _matmul4(T1, xd_next, T2)
    _log6(T2, robot, vd)
    dt = law[L_DT]
    for i in range(6):
        vd[i] = vd[i] / dt
    limited = np.empty(N_ARM, dtype=np.bool_)
    dropped, alpha, branch, speed_scale = _control(q, xd, vd, integral, setup, (controls, xerr, v, je, limited), work)
    mask = 0
    for j in range(N_ARM):
        if limited[j]:
            mask |= 1 << j
    return dropped, alpha, branch, speed_scale, mask


@njit(f"b1({_VEC}, {_VEC}, {_VEC}, {_VEC})", cache=True)
def next_state_step(q, controls, plant, out):
    """NextState with clipping into ``out``, with the plant vector's settings; returns whether a speed
    was clipped by more than round-off."""
    return _next_state(q, controls, plant, out)


@njit(f"i8({_MAT}, {_VEC}, {_VEC})", cache=True)
def log6_into(T, robot, out):
    """se3.log6 of T into ``out`` (tests of the branches). Returns the branch: 0 generic, 1 θ ≈ 0, 2 θ ≈ π."""
    return _log6(T, robot, out)


@njit(f"i8({_VEC}, {_VEC}, {_VEC})", cache=True)
def integrate_into(integral, xerr, law):
    """∫X_err dt updated in place with the law's anti-windup (tests of its branches). Returns the
    branch: 0 integrated, 1 held (outside the conditional window), 2 clamped."""
    return _integrate(integral, xerr, law)


@njit(f"Tuple((i8, b1))({_MAT}, f8, UniTuple({_VEC}, 2), UniTuple({_VEC}, 2))", cache=True)
def least_norm_into(js, tol, rhs, out):
    """``out`` = (x, proj) with x = pinv(js)·v and proj = pinv(js)·js·z0 for ``rhs`` = (v, z0) (tests of
    both branches). Returns (singular values dropped, whether the certified QR branch ran)."""
    v, z0 = rhs
    x, proj = out
    return _least_norm(js, tol, v, z0, True, x, proj, _new_solve_work())


@njit(f"void({_MAT}, {_VEC}, f8, {_MAT})", cache=True)
def feedforward_twists(rows, robot, dt, out):
    """V_d,i = log6(X_d,i⁻¹ X_d,i+1)/dt (control.end_effector_twists) for every pair of plan rows."""
    A, B, C, D = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4))
    _row_to_se3(rows[0], B)
    for i in range(rows.shape[0] - 1):
        for r in range(4):
            for c in range(4):
                A[r, c] = B[r, c]
        _row_to_se3(rows[i + 1], B)
        _trans_inv(A, C)
        _matmul4(C, B, D)
        _log6(D, robot, out[i])
        for k in range(6):
            out[i, k] = out[i, k] / dt


@njit(cache=True)
def _run_member(plan, members, vectors, record, b, s0, s1):
    """Steps s0..s1−1 of member b's closed-loop run: control, then NextState (zero speeds while it holds).
    Every tick's configuration is recorded when ``configs`` has a row per plan row."""
    rows, vd = plan
    Q, INTEGRAL, KP, KI, hold = members
    law, robot, plant = vectors
    configs, xerr, limited, saturated, dropped, scaled = record
    q, integral, stop = Q[b], INTEGRAL[b], hold[b]
    keep = configs.shape[1] == rows.shape[0]
    setup = (KP[b], KI[b], law, robot)
    work = _new_control_work()
    xd = np.empty((4, 4))
    controls, nq = np.empty(N_Q), np.empty(12)
    v, je = np.empty(6), np.empty((6, N_Q))
    for i in range(s0, s1):
        _row_to_se3(rows[i], xd)
        d, alpha, _, _ = _control(q, xd, vd[i], integral, setup, (controls, xerr[b, i], v, je, limited[b, i]), work)
        dropped[b, i] = d
        scaled[b, i] = alpha < 1.0
        if stop:
            for j in range(N_Q):
                controls[j] = 0.0
        saturated[b, i] = _next_state(q, controls, plant, nq)
        for j in range(12):
            q[j] = nq[j]
        if keep:
            for j in range(12):
                configs[b, i + 1, j] = q[j]


_RUN_SIG = f"void({_PLAN}, {_MEMBERS}, {_VECTORS}, {_RECORD}, i8, i8)"


@njit(_RUN_SIG, cache=True)
def run_serial(plan, members, vectors, record, s0, s1):
    """Steps s0..s1−1 of every member's run, one after the other (B = 1: ``simulate``): ``plan``,
    ``members``, ``vectors`` and ``record`` as the signature's tuples say (``_PLAN`` ...)."""
    for b in range(members[0].shape[0]):
        _run_member(plan, members, vectors, record, b, s0, s1)


@njit(_RUN_SIG, cache=True, parallel=True)
def run_parallel(plan, members, vectors, record, s0, s1):
    """:func:`run_serial` with the members spread over the cores (``prange``)."""
    for b in prange(members[0].shape[0]):
        _run_member(plan, members, vectors, record, b, s0, s1)


#: Every entry point, for the cache report.
ENTRY_POINTS = {
    "control_step": control_step,
    "next_state_step": next_state_step,
    "log6_into": log6_into,
    "integrate_into": integrate_into,
    "least_norm_into": least_norm_into,
    "feedforward_twists": feedforward_twists,
    "run_serial": run_serial,
    "run_parallel": run_parallel,
}


def cache_report() -> dict:
    """Where the compiled code is cached, and whether each entry point was loaded from it."""
    entries: dict[str, Any] = ENTRY_POINTS  # numba dispatchers: their stats and cache are not in its stubs
    # numba's locator: NUMBA_CACHE_DIR, __pycache__ or the user cache
    cache_dir = control_step._cache._cache_path  # type: ignore[attr-defined]
    return {
        "numba": numba.__version__,
        "cache_dir": str(cache_dir),
        "cache_hits": {name: sum(fn.stats.cache_hits.values()) for name, fn in entries.items()},
        "cache_misses": {name: sum(fn.stats.cache_misses.values()) for name, fn in entries.items()},
    }
