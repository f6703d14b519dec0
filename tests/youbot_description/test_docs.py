"""The README's scene table is the registry's (youbot_ros.topics.SCENE_TOPICS)."""

from __future__ import annotations

from pathlib import Path

from youbot_bag.scene import SCENE_PATHS
from youbot_ros import topics

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_scene_table_is_the_registry() -> None:
    from youbot_bringup.graph import declared

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert topics.markdown_table(declared(), topics.SCENE_TOPICS) in readme, \
        "regenerate: markdown_table(declared(), SCENE_TOPICS)"


def test_the_scene_writes_exactly_the_registered_scene_topics() -> None:
    # /lift/config is the recorder's (at the start, from the run's params): what the scene draws the lift from.
    assert set(SCENE_PATHS) == {t.path for t in topics.SCENE_TOPICS} - {topics.spec(topics.LIFT_CONFIG).path}
    assert not set(SCENE_PATHS) & {t.path for t in topics.TOPICS}  # none of them is subscribed by the recorder
