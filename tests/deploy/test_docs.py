"""Facts the README states that have one source in the code: the docs are checked against it."""

from __future__ import annotations

from pathlib import Path

from youbot_ros import topics

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_topic_table_is_the_registry() -> None:
    from youbot_bringup.graph import declared

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert topics.markdown_table(declared(), topics.TOPICS) in readme, \
        "regenerate the table with youbot_ros.topics.markdown_table(youbot_bringup.graph.declared(), topics.TOPICS)"
    assert topics.markdown_table(declared(cell=True), topics.CELL_TOPICS) in readme, \
        "regenerate: markdown_table(declared(cell=True), CELL_TOPICS)"


def test_every_recorded_topic_is_in_the_registry() -> None:
    from youbot_bringup.graph import CELL_TOPICS, RECORDED_TOPICS

    assert {t for t, _ in RECORDED_TOPICS} == {t.path for t in topics.TOPICS}
    assert {t for t, _ in CELL_TOPICS} == {t.path for t in topics.CELL_TOPICS}
    assert len({t.path for t in topics.TOPICS}) == len(topics.TOPICS), "a topic registered twice"


def test_the_readme_package_table_has_a_row_per_package() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    table = readme[readme.index("## Packages (`ros2_ws/src/`"):readme.index("## The graph")]
    rows = {line.split("|")[1].strip().strip("`") for line in table.splitlines() if line.startswith("| `")}
    assert rows == {p.parent.name for p in (ROOT / "ros2_ws" / "src").glob("*/package.xml")}
