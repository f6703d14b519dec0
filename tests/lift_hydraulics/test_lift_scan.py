"""lift_scan.LiftScan: the one scan that lift_node and the cell's batch simulator both run.

What each caller used to decide on its own is decided here once, so these are the rules the graph and the batch
share: the cell's reset wins over an operator command of the same scan, the cell's E-stop stops the lift whatever
the lift's own E-stop says, a caller's refusal stays on the record, and outside a cell the automatic sequence
proposes only when nothing was commanded. (That the graph and the batch then agree, tick for tick, is
tests/youbot_cell/test_cell_graph.py's.)
"""

from __future__ import annotations

from lift_hydraulics.cell_link import CellLink
from lift_hydraulics.interlock import Command
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.lift_scan import LiftScan
from lift_hydraulics.sequence import Phase

DT = LiftParams().scan_dt_s
NO_FAULTS: frozenset = frozenset()


def clamped(automatic: bool = False) -> LiftScan:
    """A lift scanned with CLAMP until the logic confirms the clamp (both channels), then a scan more."""
    lift = LiftScan.at_rest(LiftParams(), automatic=automatic)
    k = 0
    while not (lift.last and lift.last.confirmed):
        lift.step(k * DT, DT, Command.CLAMP if k == 0 else Command.NONE, estop=False, faults=NO_FAULTS)
        k += 1
        assert k * DT < 30.0, "the clamps never confirmed"
    return lift


def test_at_rest_follows_auto_sequence_unless_told() -> None:
    assert LiftScan.at_rest(LiftParams(auto_sequence=True)).seq.phase is Phase.WAIT
    assert LiftScan.at_rest(LiftParams(auto_sequence=False)).seq.phase is Phase.DONE
    assert LiftScan.at_rest(LiftParams(auto_sequence=True), automatic=False).seq.phase is Phase.DONE


def test_each_step_keeps_its_record_and_advances_the_machine_by_dt() -> None:
    lift = LiftScan.at_rest(LiftParams(), automatic=False)
    first = lift.step(0.0, DT, Command.CLAMP, estop=False, faults=NO_FAULTS)
    assert lift.last is first and first.t == 0.0 and first.y2  # Y2 clamps on the command's scan
    second = lift.step(DT, DT, Command.NONE, estop=False, faults=NO_FAULTS)
    assert lift.last is second and second.clamp_travel > first.clamp_travel  # the jaws moved during the first dt


def test_the_cells_reset_wins_over_an_operator_command_of_the_same_scan() -> None:
    lift = clamped()
    lift.step(lift.last.t + DT, DT, Command.NONE, estop=True, faults=NO_FAULTS)  # an E-stop: the lift stops
    assert lift.last.state == "ESTOP"
    t = lift.last.t + DT
    lift.step(t, DT, Command.NONE, estop=False, faults=NO_FAULTS)
    assert lift.last.state == "ESTOP"  # latched until a reset
    reset = CellLink(robot_clear=True, reset=True)
    record = lift.step(t + DT, DT, Command.RAISE, estop=False, faults=NO_FAULTS, link=reset)
    assert record.state != "ESTOP" and not record.y1  # reset, and the raise of the same scan is not driven


def test_the_cells_estop_stops_the_lift_whatever_its_own_says() -> None:
    lift = clamped()
    record = lift.step(lift.last.t + DT, DT, Command.NONE, estop=False, faults=NO_FAULTS,
                       link=CellLink(robot_clear=True, estop=True))
    assert record.estop and record.state == "ESTOP" and not (record.y1 or record.yn1 or record.pump)


def test_a_callers_refusal_stays_on_the_record_and_the_cells_comes_second() -> None:
    lift = clamped()
    record = lift.step(lift.last.t + DT, DT, Command.NONE, estop=False, faults=NO_FAULTS, refusal="mine")
    assert record.refused == "mine"
    record = lift.step(lift.last.t + DT, DT, Command.RAISE, estop=False, faults=NO_FAULTS,
                       link=CellLink(robot_clear=False))  # the robot in the zone: the cell's guard refuses
    assert record.refused == "raise refused: the robot is not clear of the lift zone" and not record.y1
    record = lift.step(lift.last.t + DT, DT, Command.RAISE, estop=False, faults=NO_FAULTS,
                       link=CellLink(robot_clear=False), refusal="mine")
    assert record.refused == "mine"


def test_outside_a_cell_the_sequence_proposes_only_when_nothing_is_commanded() -> None:
    """With nothing commanded, the automatic lift's sequence leaves WAIT and clamps; a manual lift drives nothing."""
    automatic, manual = LiftScan.at_rest(LiftParams(), automatic=True), LiftScan.at_rest(LiftParams(), automatic=False)
    k = 0
    while not automatic.step(k * DT, DT, Command.NONE, estop=False, faults=NO_FAULTS).y2:
        assert not manual.step(k * DT, DT, Command.NONE, estop=False, faults=NO_FAULTS).y2
        k += 1
        assert k * DT < 30.0, "the sequence never clamped"
    assert automatic.seq.phase is Phase.CLAMP and manual.seq.phase is Phase.DONE
    assert not (manual.last is not None and (manual.last.y2 or manual.last.pump))
    stopped = LiftScan.at_rest(LiftParams(), automatic=True)  # the same scans, but a STOP on the one that clamped:
    for j in range(k):  # the operator's command comes before the sequence's
        stopped.step(j * DT, DT, Command.NONE, estop=False, faults=NO_FAULTS)
    assert not stopped.step(k * DT, DT, Command.STOP, estop=False, faults=NO_FAULTS).y2


def test_cell_io_reports_the_motion_asked_for() -> None:
    lift = clamped()
    assert lift.seq.phase is Phase.DONE
    idle = lift.cell_io(asked=False)
    asked = lift.cell_io(asked=True)
    assert idle != asked  # the wants-motion flag is the only difference
    assert sum(a != b for a, b in zip(idle, asked, strict=True)) == 1
