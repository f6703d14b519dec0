"""Bag replay analysis: a recorded run (rosbag2 directory or bare MCAP) -> capstone files, plots, report.

Layers: :mod:`.bag` reads messages (rosbags AnyReader), :mod:`.signals` turns them into
numpy arrays, :mod:`.report` builds summary.json and report.md from the arrays,
:mod:`.plots` draws them, :mod:`.compare` diffs two bags, :mod:`.cli` is ``youbot-analyze``.
"""
