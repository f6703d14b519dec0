"""The workcell's lift_node: the lift with the cell's link in its motion-permission hook.

It is :class:`lift_hydraulics.node.LiftNode` (same name, topics and parameters, plus ``cell.*``),
whose hook :meth:`~lift_hydraulics.node.LiftNode.cell_link` it fills from the ``cell`` group: with
``cell.enabled`` the lift raises to ``cell.working_height_m``, reads ``cell/status`` (the previous
tick's, in lockstep it waits for it), moves and releases only with the supervisor's robot clear, takes
the cell's E-stop and reset, and publishes ``lift/cell_io`` and ``lift/ground_truth`` every scan
(:mod:`lift_hydraulics.cell_link`). The batch cell scans the same lift with the same link.
"""

from __future__ import annotations

import sys
from typing import Any

from lift_hydraulics.node import LiftNode
from youbot_cell.config import CELL, CellConfig
from youbot_ros.main import run_node


class CellLiftNode(LiftNode):
    """The lift, linked to the cell's supervisor when ``cell.enabled``."""

    GROUPS = {**LiftNode.GROUPS, CELL: CellConfig}

    def cell_link(self, groups: dict[str, Any]) -> float | None:
        self.cell: CellConfig = groups[CELL]
        return self.cell.working_height_m if self.cell.enabled else None


def main(args: list[str] | None = None) -> int:
    return run_node(CellLiftNode, args)


if __name__ == "__main__":
    sys.exit(main())
