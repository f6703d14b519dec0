"""The scene around the two URDFs: where the lift stands, the frames the bag adds, where the files are.

The robot's URDF is rooted at ``base_footprint`` (odometry gives ``odom -> base_footprint``), the
lift's at ``lift_base``, placed in ``odom`` at :func:`lift_station` by a static transform:
:data:`LIFT_STATION` with the shipped lift URDF, or in a workcell at ``cell.lift_xy`` with the cell's
platform (:func:`lift_urdf_text`). In the simulation ``odom`` is the capstone's floor frame {s}. The
cube is the frame :data:`CUBE_FRAME` (its centre, from the plant's ``/cube/pose``).

>>> [p.name for p in urdf_paths().values()]
['youbot.urdf', 'lift.urdf']
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

from lift_hydraulics.lift_params import LiftParams
from youbot_description.generate import CellLayout, in_cell, lift_urdf
from youbot_description.urdf import Robot, parse_urdf

PACKAGE = "youbot_description"
#: The lift's base in odom: x (m), y (m), yaw (rad). Off the paths of the shipped tasks.
LIFT_STATION = (-1.6, -1.4, 0.0)
LIFT_ROOT = "lift_base"
CUBE_FRAME = "cube"
ROBOT_URDF, LIFT_URDF = "youbot.urdf", "lift.urdf"
LAYOUT = "youbot_layout.json"


def share_dir() -> Path:
    """``share/youbot_description`` of the install (ament index), else this source package's data."""
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory(PACKAGE))
        if (share / "urdf" / ROBOT_URDF).is_file():
            return share
    except (ImportError, LookupError, ValueError, OSError):
        pass
    return Path(__file__).resolve().parent


def urdf_paths() -> dict[str, Path]:
    """'youbot' and 'lift' -> the shipped URDF file."""
    base = share_dir() / "urdf"
    return {"youbot": base / ROBOT_URDF, "lift": base / LIFT_URDF}


def layout_path() -> Path:
    """The Foxglove layout JSON."""
    return share_dir() / "foxglove" / LAYOUT


@lru_cache(maxsize=None)
def urdf_text(which: str) -> str:
    """The text of the shipped URDF 'youbot' or 'lift'."""
    return urdf_paths()[which].read_text(encoding="utf-8")


@lru_cache(maxsize=None)
def robot(which: str) -> Robot:
    """The parsed shipped URDF 'youbot' or 'lift'."""
    return parse_urdf(urdf_text(which))


def lift_station(cell: CellLayout | None = None) -> tuple[float, float, float]:
    """Where ``lift_base`` stands in odom, x (m), y (m), yaw (rad): :data:`LIFT_STATION`, or in a cell
    (``cell.enabled``) on the lift's axis ``cell.lift_xy``, unturned (the cell's platform is square).

    >>> from types import SimpleNamespace as Cell
    >>> lift_station(), lift_station(Cell(enabled=True, lift_xy=[0.0, -1.2]))
    ((-1.6, -1.4, 0.0), (0.0, -1.2, 0.0))
    """
    if not in_cell(cell):
        return LIFT_STATION
    return (float(cell.lift_xy[0]), float(cell.lift_xy[1]), 0.0)


def lift_station_quaternion(cell: CellLayout | None = None) -> tuple[float, float, float, float]:
    """The station's yaw as a quaternion (x, y, z, w)."""
    yaw = lift_station(cell)[2]
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def lift_urdf_text(cell: CellLayout | None = None, params: LiftParams | None = None) -> str:
    """The lift's URDF: the shipped file, or the lift as configured: in a cell (``cell.enabled``) with the
    cell's platform, and with ``params`` (the run's lift_node parameters: stroke, bores, clamp travel) when
    they are not the defaults.

    >>> 'upper="0.42"' in lift_urdf_text(params=LiftParams(stroke_m=0.42)), lift_urdf_text() == urdf_text("lift")
    (True, True)
    """
    shipped = params is None or params == LiftParams()
    return urdf_text("lift") if shipped and not in_cell(cell) else lift_urdf(params, cell=cell)


def lift_robot(cell: CellLayout | None = None, params: LiftParams | None = None) -> Robot:
    """The parsed :func:`lift_urdf_text`."""
    shipped = params is None or params == LiftParams()
    return robot("lift") if shipped and not in_cell(cell) else parse_urdf(lift_urdf_text(cell, params))
