"""The analysis of a recorded run (rosbag2 directory or bare MCAP) -> capstone files, plots, report.

Layers: :mod:`.bag` holds a bag's messages in memory (read with :mod:`youbot_bag`), :mod:`.signals`
turns them into numpy arrays, :mod:`.report` builds summary.json and report.md from the arrays,
:mod:`.plots` draws them, :mod:`.compare` diffs two bags, :mod:`.cli` is ``youbot-analyze``.
"""
