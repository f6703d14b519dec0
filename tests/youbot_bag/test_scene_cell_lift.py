"""A cell's lift is drawn as the run configured it (issue 31): the stroke of the run's lift section, read from the
bag's /lift/config as the recorder writes it, at the cell's lift station, in /lift/robot_description."""

from __future__ import annotations

from dataclasses import replace

import pytest

from lift_hydraulics.lift_params import LiftParams
from youbot_bag.scene import LIFT_CONFIG, LIFT_DESCRIPTION, TF_STATIC, SceneInputs, SceneSetup, latched_topics, \
    lift_config_cdr
from youbot_bag.typestore import typestore
from youbot_cell.config import CellSimConfig
from youbot_core.sim_config import shipped_config
from youbot_description import scene as description
from youbot_description.urdf import parse_urdf


@pytest.mark.parametrize("stroke_m", [0.45, 0.6])
def test_a_cell_with_a_non_default_stroke_draws_that_stroke(stroke_m: float) -> None:
    ts = typestore()
    cfg = CellSimConfig.from_file(shipped_config("cell"))
    assert cfg.cell.enabled and stroke_m != LiftParams().stroke_m
    inputs = SceneInputs()
    inputs.add(LIFT_CONFIG, 0, lift_config_cdr(ts, replace(LiftParams(), stroke_m=stroke_m)))
    setup = SceneSetup(cfg, SceneSetup.of(inputs, ts).lift_params)  # the lift's parameters as the bag has them
    assert setup.cell is not None and setup.lift_params.stroke_m == stroke_m
    topics_ = {t.topic: t for t in latched_topics(setup, ts, 0, None, True)}
    ((_, raw),) = topics_[LIFT_DESCRIPTION].messages
    urdf = ts.deserialize_cdr(raw, "std_msgs/msg/String").data
    assert parse_urdf(urdf).joint("lift_cylinder").upper == pytest.approx(stroke_m)
    assert parse_urdf(description.lift_urdf_text(setup.cell)).joint("lift_cylinder").upper != pytest.approx(stroke_m)
    ((_, static),) = topics_[TF_STATIC].messages
    frames = ts.deserialize_cdr(static, "tf2_msgs/msg/TFMessage").transforms
    station = next(f.transform.translation for f in frames if f.child_frame_id == description.LIFT_ROOT)
    x, y, _ = description.lift_station(setup.cell)
    assert (station.x, station.y) == pytest.approx((x, y))  # drawn at the cell's station, not the default one
