"""Benchmark B9 (bench/b9_scene.py) runs at its quick size: the code that times the scene and the animation works."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_b9_runs_quick_and_reports_the_scene_and_the_animation() -> None:
    sys.path.insert(0, str(ROOT / "bench"))
    import run as bench_run

    (result,) = bench_run.run_all(quick=True, only={"B9"})
    assert "error" not in result, result
    assert result["id"] == "B9" and result["met"] is False  # a quick run never claims the target
    assert result["animation"]["frames"] >= 10 and 0 < result["animation"]["mb"] < 5
    assert set(result["analysis_s"]) == {"without_animation", "with_animation"} and list(result["scene_s"]) == [1]
