"""The Foxglove layout: a 3D panel in odom with both URDFs from their topics, X_err plots, the lift timeline.

Foxglove itself is not here; what can be checked is that the layout is the JSON its importer
takes (``configById`` and a ``layout`` tree naming exactly those panels), and that every message
path it plots resolves on a message of a real default-run bag (in test_scene.py, beside the run).
"""

from __future__ import annotations

import json
import re

import pytest

from youbot_description import scene
from youbot_ros import topics


@pytest.fixture(scope="module")
def layout() -> dict:
    return json.loads(scene.layout_path().read_text(encoding="utf-8"))


def panel_ids(tree) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    return panel_ids(tree["first"]) + panel_ids(tree["second"])


def test_the_layout_is_an_importable_foxglove_layout(layout):
    assert set(layout) >= {"configById", "layout", "globalVariables", "userNodes", "playbackConfig"}
    assert sorted(panel_ids(layout["layout"])) == sorted(layout["configById"])
    kinds = {pid.partition("!")[0] for pid in layout["configById"]}
    assert kinds == {"3D", "Plot", "StateTransitions"}


def test_the_3d_panel_shows_odom_with_both_urdfs_from_their_topics(layout):
    (panel,) = [c for pid, c in layout["configById"].items() if pid.startswith("3D!")]
    assert panel["followTf"] == topics.ODOM_FRAME
    urdfs = [layer for layer in panel["layers"].values() if layer["layerId"] == "foxglove.Urdf"]
    assert {(u["sourceType"], u["topic"]) for u in urdfs} == {
        ("topic", topics.spec(topics.ROBOT_DESCRIPTION).path), ("topic", topics.spec(topics.LIFT_DESCRIPTION).path)}
    assert panel["topics"][topics.spec(topics.SCENE_MARKERS).path]["visible"] is True
    assert panel["scene"]["transforms"]["enablePreloading"] is True


def message_paths(layout) -> list[str]:
    return [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]


def resolve(msg, path: str):
    """Foxglove's message path syntax, the part used here: fields and [index]."""
    value = msg
    for field, index in re.findall(r"\.?([A-Za-z_]\w*)(?:\[(\d+)\])?", path):
        value = getattr(value, field)
        if index:
            value = value[int(index)]
    return value


def test_the_3d_panel_shows_the_odometry_estimate_and_the_truth_apart(layout):
    """REP-105: the robot is drawn at odom -> base_footprint (the estimate); the estimate (/odom, with its
    covariance) and the truth (/ground_truth/odom, world -> base_footprint_truth) are both shown, in two colours."""
    (panel,) = [c for pid, c in layout["configById"].items() if pid.startswith("3D!")]
    shown = panel["topics"]
    odom, truth = shown[topics.spec(topics.ODOM).path], shown[topics.spec(topics.GROUND_TRUTH).path]
    assert odom["visible"] is True and truth["visible"] is True
    assert odom["color"] != truth["color"] and odom["showCovariance"] is True
