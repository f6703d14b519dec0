"""The ``cell`` parameters: where the lift stands in the robot's world, its keep-out zone, and the cell's timing.

One group of the params YAML (``/**``: ``cell.*``) that the batch cell (``youbot-sim`` with
``cell.enabled: true``) and every node of a cell graph read: :class:`CellConfig`. The robot's
configuration (:class:`youbot_core.sim_config.SimConfig`) does not know it; :class:`CellSimConfig`
is the robot's with the cell's group on top, the config every tool above both layers reads a file
through (youbot-sim, youbot-launch, the analysis, the bag's scene, the physics check). The robot's
nodes and the lift's keep their own groups; the cell's variants of them (this package's
``cell_*_node`` modules, started under the same node names) declare ``cell.*`` too.

The lift's working height in a cell is ``cell.working_height_m``: the lift node's sequence raises
to it, the supervisor calls the lift ready there, and the cube's goal sits on the platform's top
at that height (:meth:`CellConfig.goal_height_m`).

>>> c = CellConfig(platform_height_at_home_m=0.05, working_height_m=0.2)
>>> round(c.platform_height_m(c.working_height_m), 3), round(c.goal_height_m(), 3)
(0.25, 0.275)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

from youbot_core.declared_params import param
from youbot_core.errors import ConfigError, InputError
from youbot_core.sim_config import GROUPS as ROBOT_GROUPS
from youbot_core.sim_config import SimConfig
from youbot_core.task import CUBE_SIZE
from youbot_core.trajectory import TrajectoryPlan

#: The cell's group in the params YAML (``cell.*``), and the name of the shipped workcell config
#: (``youbot_core.sim_config.shipped_config(CELL_CONFIG)``).
CELL = "cell"
CELL_CONFIG = "cell"


@dataclass(frozen=True)
class CellConfig:
    """The ``cell`` group: the lift's place and zone, its working height, and the readiness tolerances."""

    enabled: bool = param(
        False,
        "run robot and lift as one cell (the supervisor, the permit and robot-clear "
        "interlocks, the cube placed on the platform)",
    )
    # Where the lift stands and what the robot must keep out of
    lift_xy: tuple = param([1.5, 0.0], "the lift's axis on the floor (x, y) in {s}, m", length=2)
    zone_radius_m: float = param(
        0.45,
        "radius of the lift zone, the vertical cylinder the platform, clamps and workpiece can sweep, m",
        gt=0.0,
        le=5.0,
    )
    platform_half_size_m: float = param(
        0.2,
        "half the side of the platform's square top (centred on the lift's "
        "axis): a cube released over it rests on it, m",
        gt=0.0,
        le=2.0,
    )
    link_margin_m: float = param(0.05, "margin around the arm's links (width, gripper, a held cube), m", ge=0.0, le=0.5)
    # The platform's heights, and when the lift counts as ready for the robot
    platform_height_at_home_m: float = param(
        0.05, "height of the platform's top above the floor with the lift at home, m", ge=0.0, le=2.0
    )
    working_height_m: float = param(
        0.15,
        "the lift's working height in the cell (stroke from home), m; the lift node's sequence raises to it",
        gt=0.0,
        le=5.0,
    )
    height_tolerance_m: float = param(0.005, "X1 this close to the working height counts as there, m", gt=0.0, le=0.1)
    still_speed_m_s: float = param(0.001, "|X1's rate| at or below this counts as stationary, m/s", gt=0.0, le=0.1)
    # The robot's side: when a run ends, where the robot waits, how late the nodes act
    max_run_s: float = param(120.0, "a cell run ends at this sim time, the lift finished or not, s", gt=0.0, le=3600.0)
    wait_clearance_m: float = param(
        0.3,
        "the waiting pose: the end effector at least this far outside the zone's wall (and the whole robot outside), m",
        gt=0.0,
        le=5.0,
    )
    delay_ticks: int = param(
        1,
        "ticks by which the robot's and the lift's nodes act on the supervisor's outputs "
        "late (at least their real delay)",
        ge=1,
        le=100,
    )

    def __post_init__(self) -> None:
        if len(self.lift_xy) != 2 or not all(math.isfinite(float(v)) for v in self.lift_xy):
            raise InputError(f"parameter 'cell.lift_xy' must be two finite coordinates (m), got {self.lift_xy!r}")
        if self.platform_half_size_m >= self.zone_radius_m:
            raise InputError(
                f"parameter 'cell.platform_half_size_m' = {self.platform_half_size_m} must be below "
                f"cell.zone_radius_m = {self.zone_radius_m}: the zone holds the whole platform"
            )

    def platform_height_m(self, x1_m: float) -> float:
        """The platform top's height above the floor with the lift at stroke position ``x1_m``, m.

        >>> CellConfig(platform_height_at_home_m=0.05).platform_height_m(0.2)
        0.25
        """
        return self.platform_height_at_home_m + x1_m

    def goal_height_m(self) -> float:
        """The cube centre's height on the platform at working height, m: the cell task's goal."""
        return self.platform_height_m(self.working_height_m) + CUBE_SIZE / 2

    def on_platform(self, x_m: float, y_m: float) -> bool:
        """Whether a point (m, in {s}) is over the platform's top.

        >>> c = CellConfig(lift_xy=[1.5, 0.0], platform_half_size_m=0.2)
        >>> c.on_platform(1.6, -0.19), c.on_platform(1.75, 0.0)
        (True, False)
        """
        return (
            abs(x_m - float(self.lift_xy[0])) <= self.platform_half_size_m
            and abs(y_m - float(self.lift_xy[1])) <= self.platform_half_size_m
        )


#: The groups of a config with the cell on top of the robot.
GROUPS: dict[str, type] = {**ROBOT_GROUPS, CELL: CellConfig}


@dataclass(frozen=True)
class CellSimConfig(SimConfig):
    """The robot's configuration with the cell's group (``cell.*``; left out, the cell is off).

    >>> cfg = CellSimConfig.from_flat({"cell.enabled": True, "cell.lift_xy": [0.0, -1.2]})
    >>> cfg.layer_on(), cfg.cell.lift_xy, CellSimConfig().layer_on()
    ('cell', (0.0, -1.2), None)
    """

    cell: CellConfig = field(default_factory=CellConfig)

    GROUPS: ClassVar[Mapping[str, type]] = GROUPS

    @classmethod
    def of(cls, sim: SimConfig, cell: CellConfig | None = None) -> CellSimConfig:
        """``sim``'s robot groups with ``cell`` (default: ``sim``'s own, or the cell off)."""
        robot = {g: getattr(sim, g) for g in ROBOT_GROUPS}
        return cls(**robot, cell=cell if cell is not None else getattr(sim, CELL, CellConfig()))

    def layer_on(self) -> str | None:
        """``"cell"`` when ``cell.enabled``, else None (the robot's task alone)."""
        return CELL if self.cell.enabled else None

    def plan(self) -> TrajectoryPlan:
        """The robot-only plan (:meth:`SimConfig.plan`). A workcell's reference is longer and gated
        (:func:`youbot_cell.cell_plan.cell_plan`); asking a cell config for the robot-only plan is an error
        rather than a plan the run does not follow."""
        if self.cell.enabled:
            raise ConfigError(
                "this config is a workcell (cell.enabled: true): its reference is "
                "youbot_cell.cell_plan.cell_plan, not the eight-segment plan"
            )
        return super().plan()

    def reach_warning(self) -> str | None:
        """:meth:`SimConfig.reach_warning`, and None for a workcell, whose trajectory node says it."""
        return None if self.cell.enabled else super().reach_warning()

    def length_warning(self) -> str | None:
        """:meth:`SimConfig.length_warning`, and None for a workcell, whose ``cell.max_run_s`` bounds its run."""
        return None if self.cell.enabled else super().length_warning()
