"""B9 scene: what seeing the run costs: the scene the recorder writes at close, and youbot-analyze with animation.gif.

The scene is timed on bags written from a real ``simulate`` run of the default task (lift
included) by the analysis tests' bag writer (``tests/youbot_analysis/bagfixture.py``), at k = 1 and 10.
The analysis is timed as it ships: the ``youbot-analyze`` command, a fresh process each time
(interpreter, imports and all), on the bag a ``youbot-launch`` run of the default task recorded.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _bag(tmp: Path, k: int, quick: bool) -> tuple[Path, int]:
    sys.path.insert(0, str(ROOT / "tests" / "youbot_analysis"))
    from bagfixture import write_sim_bag

    from youbot_core.sim_config import SimConfig, shipped_config
    from youbot_core.simulate import simulate

    cfg = SimConfig.from_file(shipped_config("default")).override("control", k=k)
    if quick:
        cfg = cfg.override("task", cube_initial=[0.6, 0.0, 0.0], cube_goal=[0.6, -0.25, 0.0])
    result = simulate(cfg)
    path = write_sim_bag(tmp / f"bag_k{k}", cfg, result, lift={"seq_hold_s": 2.0, "working_height_m": 0.2})
    return path, len(result.configs)


def _scene_inputs(bag: Path):
    from youbot_bag.reader import open_bag
    from youbot_bag.scene import SceneInputs
    from youbot_bag.typestore import typestore

    with open_bag(bag) as reader:
        inputs = SceneInputs.of(reader)  # of every message, only the scene's inputs are kept
    return inputs, typestore()


def _median(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def _analyze(bag: Path, out: Path, *extra: str) -> Path:
    """One ``youbot-analyze`` process, as a user runs it."""
    from graph_runs import BIN

    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    proc = subprocess.run([str(BIN / "youbot-analyze"), str(bag), "--out", str(out), *extra], capture_output=True,
                          text=True, timeout=600, env=env, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"youbot-analyze failed ({proc.returncode}): {proc.stderr[-500:]}")
    return out


def _stages(bag: Path, out: Path) -> dict[str, float]:
    """The analysis' parts one after the other in this process (one core, imports already paid): the profile
    of what the command spreads over two processes."""
    from youbot_analysis.animation import render_animation
    from youbot_analysis.bag import read_bag
    from youbot_analysis.cli import _deliverables, run_label
    from youbot_analysis.plots import plot_joints, plot_lift, pyplot
    from youbot_analysis.report import run_summary
    from youbot_analysis.signals import extract

    out.mkdir(parents=True, exist_ok=True)
    t = {}
    t0 = time.perf_counter()
    pyplot()
    t["matplotlib import"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    bag_path = bag
    bag = read_bag(bag)
    t["read"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sig = extract(bag)
    summary = run_summary(sig)
    t["extract"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    _deliverables(out, sig, summary, run_label(bag_path))
    t["capstone files and xerr.png"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    plot_joints(out / "joints.png", sig)
    t["joints.png"] = time.perf_counter() - t0
    if sig.lift is not None:
        t0 = time.perf_counter()
        plot_lift(out / "lift.png", sig.lift, summary["lift"]["events"])
        t["lift.png"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    render_animation(out / "animation.gif", sig)
    t["animation.gif"] = time.perf_counter() - t0
    return t


def run(quick: bool = False) -> dict:
    from graph_runs import cleanup, launch, short_config

    from youbot_bag.scene import TF, scene_topics

    tmp = Path(tempfile.mkdtemp())
    repeats = 1 if quick else 3
    scene_s, ticks = {}, {}
    for k in ((1,) if quick else (1, 10)):
        bag, ticks[k] = _bag(tmp, k, quick)
        inputs, store = _scene_inputs(bag)
        scene_s[k], topics = _median(lambda: scene_topics(inputs, store), repeats)
        tf = next(t for t in topics if t.topic == TF)
        assert len(tf.messages) == 2 * ticks[k], "one /tf message per state tick and per lift scan"
    launched = launch(config=short_config(tmp, faster=3.0) if quick else None)
    try:
        recorded = launched["dir"] / "bag"
        runs = iter(range(1000))
        plain_s, _ = _median(lambda: _analyze(recorded, tmp / f"plain{next(runs)}", "--no-animation"), repeats)
        full_s, analysed = _median(lambda: _analyze(recorded, tmp / f"full{next(runs)}"), repeats)
        stages = _stages(recorded, tmp / "stages")
        gif = analysed / "animation.gif"
        from PIL import Image

        with Image.open(gif) as im:
            frames = im.n_frames
        size_mb = gif.stat().st_size / 1e6
        sim_s = launched["sim_time_s"]
    finally:
        cleanup(launched)
    load = os.getloadavg()[0]
    scene_text = "; ".join(f"k={k}: {scene_s[k]:.2f} s for {ticks[k]} ticks" for k in scene_s)
    return {
        "id": "B9",
        "what": "seeing the run: scene at the recorder's close (tf, descriptions, markers); youbot-analyze (the "
                "command, start-up included) of the default run's bag with and without animation.gif",
        "scene_s": scene_s,
        "analysis_s": {"without_animation": plain_s, "with_animation": full_s},
        "animation": {"frames": frames, "mb": size_mb},
        "measured": (f"scene at close {scene_text}; youbot-analyze of a youbot-launch bag ({sim_s:.2f} s of sim "
                     f"time), the whole command: {plain_s:.2f} s with --no-animation, {full_s:.2f} s with animation.gif "
                     f"({frames} frames, {size_mb:.2f} MB, drawn on the second core); its parts one after the other "
                     f"in one process: " + ", ".join(f"{k} {v:.2f} s" for k, v in stages.items())
                     + f"; load average {load:.1f} on {os.cpu_count()} cores"),
        "stages_s": stages,
        "load_average": load,
        "target": "analysis of the default bag <= 2 s (with the animation)",
        "met": (not quick) and full_s <= 2.0,
    }
