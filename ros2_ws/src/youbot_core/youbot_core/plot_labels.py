"""Labels along a time axis that never overlap, never leave their axes, and legends off the data.

Every figure of the product marks times with short labels (the trajectory's segments, the lift's
phases and commands). Segments can be 0.6 s apart on a 20 s axis, so labels at their start times
collide ("6 place7 open8 retreat"), and a label near the end runs past the axes. :func:`time_labels`
measures each label with the figure's renderer and gives it the first *lane* (a row of labels) where
it overlaps nothing; a label that would pass the axes' right edge ends at that edge instead.

:func:`layout_problems` is the check the tests run on every figure: overlapping texts, texts outside
the figure (or, for labels placed inside, outside their axes), and legends over plotted data.
matplotlib is imported by the caller; these helpers only take its objects.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

#: Space between two labels of a lane, and between lanes, in points.
GAP_PT = 3.0


def lanes(spans: Sequence[tuple[float, float]], gap: float = 0.0) -> list[int]:
    """A lane for each span (start, end): the first lane whose last span ends (plus ``gap``) before it starts.

    >>> lanes([(0.0, 2.0), (0.5, 2.5), (1.0, 3.0), (5.0, 7.0)])  # three close starts, then a far one
    [0, 1, 2, 0]
    """
    ends: list[float] = []
    out = []
    for start, end in spans:
        lane = next((i for i, last in enumerate(ends) if last + gap <= start), len(ends))
        if lane == len(ends):
            ends.append(end)
        else:
            ends[lane] = end
        out.append(lane)
    return out


def time_labels(
    ax: Any,
    times: Sequence[float],
    texts: Sequence[str],
    *,
    inside: bool = False,
    fontsize: float = 7.0,
    **text_kw: Any,
) -> list[Any]:
    """Label each time on ``ax``: above the axes (``inside`` False) or from its top edge down (True).

    Each label starts at its time; one that would pass the axes' right edge ends there instead. Lanes
    keep any two labels apart (:func:`lanes`, widths measured by the renderer in display units). Call it
    after the axes have their final width (after ``tight_layout``); labels above the axes take height, so
    lay out once more afterwards. Returns the Text artists.
    """
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    px_per_pt = fig.dpi / 72.0
    gap = GAP_PT * px_per_pt
    made, spans = [], []
    for t, text in zip(times, texts, strict=True):
        artist = ax.text(
            t,
            1.0,
            text,
            transform=ax.get_xaxis_transform(),
            fontsize=fontsize,
            va="top" if inside else "bottom",
            ha="left",
            clip_on=False,
            **text_kw,
        )
        extent = artist.get_window_extent(renderer)
        x0 = ax.transData.transform((t, 0.0))[0] + gap / 2  # a little right of the line it names
        x0 = min(x0, box.x1 - extent.width)  # end at the right edge rather than pass it
        x0 = max(x0, box.x0)
        artist.set_x(ax.transData.inverted().transform((x0, 0.0))[0])
        made.append(artist)
        spans.append((x0, x0 + extent.width))
    height = max((a.get_window_extent(renderer).height for a in made), default=0.0) + gap / 2
    for artist, lane in zip(made, lanes(spans, gap), strict=True):
        shift = lane * height / box.height if box.height > 0 else 0.0
        y = (1.0 - shift - 0.01) if inside else (1.0 + 0.005 + shift)
        artist.set_y(y)
    return made


def legend_outside(ax: Any, **kw: Any) -> Any:
    """The axes' legend to the right of it, outside the data (so no trace is ever hidden)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _overlap(a: Any, b: Any, slack: float = 0.5) -> bool:
    return a.x0 + slack < b.x1 and b.x0 + slack < a.x1 and a.y0 + slack < b.y1 and b.y0 + slack < a.y1


def drawn_texts(fig: Any) -> list[Any]:
    """Every text the figure draws: its own (suptitle, legends), and per axes the titles, axis labels, texts,
    legend and the tick labels of the ticks in view (an axis keeps others that it does not draw)."""
    out = list(fig.texts)
    for leg in fig.legends:
        out += leg.get_texts()
    for ax in fig.axes:
        out += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            span = hi - lo
            out += [
                tick.label1
                for tick in axis.get_major_ticks()
                if tick.label1.get_visible() and lo - 1e-9 * span <= tick.get_loc() <= hi + 1e-9 * span
            ]
    return [t for t in out if t.get_visible() and t.get_text().strip()]


def layout_problems(fig: Any, *, inside: Sequence[Any] = ()) -> list[str]:
    """What is wrong with a drawn figure, in words (empty when nothing is):

    - two texts (titles, labels, tick labels of one axis excluded among themselves) overlap;
    - a text lies partly outside the figure, or a text of ``inside`` outside its axes;
    - a legend covers a plotted point (a line's vertex or a scatter marker) of any axes.
    """
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    problems = []
    boxes = [(t, t.get_window_extent(renderer)) for t in drawn_texts(fig)]
    for t, b in boxes:
        if b.x0 < canvas.x0 - 0.5 or b.x1 > canvas.x1 + 0.5 or b.y0 < canvas.y0 - 0.5 or b.y1 > canvas.y1 + 0.5:
            problems.append(f"text {t.get_text()!r} is outside the figure")
    for t in inside:
        b, ax = t.get_window_extent(renderer), t.axes.get_window_extent(renderer)
        if b.x0 < ax.x0 - 0.5 or b.x1 > ax.x1 + 0.5:
            problems.append(f"label {t.get_text()!r} runs past its axes")
    legend_texts = {id(t) for leg in fig.findobj(lambda a: a.__class__.__name__ == "Legend") for t in leg.get_texts()}
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1 :]:
            if id(a) in legend_texts and id(b) in legend_texts:
                continue  # a legend lays out its own entries
            if _overlap(ba, bb):
                problems.append(f"texts {a.get_text()!r} and {b.get_text()!r} overlap")
    for leg in fig.findobj(lambda a: a.__class__.__name__ == "Legend"):
        lb = leg.get_window_extent(renderer)
        for ax in fig.axes:
            for line in ax.get_lines():
                xy = np.column_stack(line.get_data()).astype(float) if len(line.get_xdata()) else np.empty((0, 2))
                if line.get_transform() is not ax.transData or not len(xy):
                    continue  # axhline/axvline and the like span the axes: they are the frame, not data
                points = ax.transData.transform(xy)
                hidden = (
                    (points[:, 0] > lb.x0) & (points[:, 0] < lb.x1) & (points[:, 1] > lb.y0) & (points[:, 1] < lb.y1)
                )
                if np.any(hidden):
                    problems.append(f"the legend covers {int(np.count_nonzero(hidden))} points of {line.get_label()!r}")
            for coll in ax.collections:
                if coll.__class__.__name__ != "PathCollection":
                    continue
                points = coll.get_offset_transform().transform(coll.get_offsets())
                hidden = (
                    (points[:, 0] > lb.x0) & (points[:, 0] < lb.x1) & (points[:, 1] > lb.y0) & (points[:, 1] < lb.y1)
                )
                if np.any(hidden):
                    covered = int(np.count_nonzero(hidden))
                    problems.append(f"the legend covers {covered} markers of {coll.get_label()!r}")
    return problems
