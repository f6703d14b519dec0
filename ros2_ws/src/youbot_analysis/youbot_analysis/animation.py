"""animation.gif: the run from above and from the side: chassis, arm, gripper, cube and lift.

Every frame is drawn from the recorded states: the link poses are the URDF's forward kinematics
(:mod:`youbot_description.urdf`, the same transforms as the bag's /tf) of the recorded joint
angles, placed by the true chassis pose; the cube is ``/cube/pose``; the lift platform and its
clamps come from ``/lift/joint_states``. A workcell run draws its lift where the cell puts it
(``cell.lift_xy``, its platform from the ``cell`` parameters) and the lift zone around it, from the
same source as the bag's 3-D scene (``youbot_description``: ``scene.lift_station``,
``generate.lift_drawing``). One
frame per ``1/fps`` s of sim time (default 10), and the GIF plays at that rate, so it runs in
real time.

Rendering is cheap on purpose: a small figure drawn once, then per frame only the moving
artists are redrawn over the saved background (blitting), and the frames are mapped onto one
fixed palette taken from the first frame (Pillow's quantize, no dithering) so the GIF's frames
store only what changed.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, WHEEL_JOINT_NAMES, finger_opening
from youbot_core.se3 import planar_pose
from youbot_core.task import CUBE_SIZE
from youbot_description import generate
from youbot_description import scene as description

from youbot_analysis.signals import RunSignals, segment_labels

FPS = 10  #: frames per second of sim time
DPI = 80
FIGURE_WIDTH_IN = 7.0  #: 560 px at DPI; the height follows the scene's extent
ARM_LINKS = ("arm_link_0", "arm_link_2", "arm_link_3", "arm_link_4", "arm_link_5", "end_effector")
#: A finger drawn from this far behind {e} to its tip (m), along z_e.
FINGER_SPAN = (generate.FINGER_TIP_PAST_E - generate.FINGER_SIZE[2], generate.FINGER_TIP_PAST_E)
_CUBE_CORNERS = np.array([[sx, sy, sz, 1.0] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * \
    np.array([CUBE_SIZE / 2] * 3 + [1.0])


#: Height of the legend's rows under the views, in.
LEGEND_IN = 0.45


def legend_key(fig, lift: bool, cell: bool):
    """The legend below the views: what each colour and mark of the drawing is (the lift's only when drawn)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    key = [(Patch(color="tab:orange", alpha=0.85), "chassis (wheels dark)"),
           (Line2D([], [], color="0.15", linewidth=2.5, marker="o", markersize=2.5), "arm, fingers"),
           (Patch(color="gold"), "cube"),
           (Patch(facecolor="none", edgecolor="tab:green", linestyle="--"), "cube's goal"),
           (Line2D([], [], color="tab:cyan", linewidth=0.8), "reference path of {e}")]
    if lift:
        key += [(Patch(color="tab:blue", alpha=0.6), "lift platform"),
                (Line2D([], [], color="tab:red", linestyle="none", marker="s", markersize=3), "clamps")]
    if cell:
        key += [(Line2D([], [], color="tab:red", linestyle=":", linewidth=1.2), "lift zone")]
    key += [(Line2D([], [], color="tab:red", linewidth=2.0), "now (timeline)")]
    return fig.legend([h for h, _ in key], [label for _, label in key], loc="lower center", ncol=(len(key) + 1) // 2,
                      fontsize=6.5, frameon=False, bbox_to_anchor=(0.5, 0.0), handlelength=1.6, columnspacing=1.0)


def frame_indices(times: NDArray[np.float64], fps: float = FPS) -> NDArray[np.int64]:
    """The recorded ticks nearest to 0, 1/fps, 2/fps, ... s, through the last one.

    >>> frame_indices(np.arange(0, 0.35, 0.01)).tolist()
    [0, 10, 20, 30, 34]
    """
    wanted = np.arange(times[0], times[-1], 1.0 / fps)
    idx = np.clip(np.searchsorted(times, wanted - 1e-9), 0, len(times) - 1)
    return np.unique(np.append(idx, len(times) - 1))


def _hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Convex hull (counter-clockwise) of 2-D points, Andrew's monotone chain."""
    pts = sorted(map(tuple, np.round(points, 12)))

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def _rect(cx: float, cy: float, w: float, h: float, yaw: float = 0.0) -> NDArray[np.float64]:
    c, s = np.cos(yaw), np.sin(yaw)
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2
    return corners @ np.array([[c, s], [-s, c]]) + [cx, cy]


def robot_poses(sig: RunSignals, idx: NDArray[np.int64]) -> dict[str, NDArray[np.float64]]:
    """World (odom) poses (n, 4, 4) of the links the animation draws, at ticks ``idx``."""
    rows = sig.scene6[idx]
    positions = {name: rows[:, 3 + i] for i, name in enumerate((*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES))}
    positions.update({name: finger_opening(rows[:, 12]) for name in FINGER_JOINT_NAMES})
    local = description.robot("youbot").link_poses(positions)
    base = np.array([planar_pose(x, y, phi) for phi, x, y in rows[:, :3]])
    keep = ("base_link", *ARM_LINKS, "gripper_finger_l", "gripper_finger_r")
    return {link: base @ local[link] for link in keep}


def lift_series(sig: RunSignals, frame_times: NDArray[np.float64]) -> tuple[NDArray, NDArray] | None:
    """(platform height above home m, clamp travel m) at the frame times, or None without lift topics."""
    lift = sig.lift
    if lift is None or lift.position is None:
        return None
    height = np.interp(frame_times, *lift.position)
    clamp = np.interp(frame_times, *lift.clamp) if lift.clamp is not None else np.zeros_like(frame_times)
    return height, clamp


def render_animation(path: Path, sig: RunSignals, *, fps: float = FPS, dpi: int = DPI,
                     progress: Callable[[int], None] | None = None,
                     on_figure: Callable[[Any], None] | None = None) -> Path:
    """Write ``path`` (GIF); ``progress(1)`` after each frame; ``on_figure(fig)`` once the still parts (views,
    timeline, legend) are drawn, before the frames (a test looks at the layout there)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    idx = frame_indices(sig.times, fps)
    t = sig.times[idx]
    poses = robot_poses(sig, idx)
    cubes = np.array([sig.cube[i] for i in idx])
    lift = lift_series(sig, t)
    cell = sig.cfg.cell if sig.cfg.cell.enabled else None
    # The lift as the bag's scene has it: in a workcell where the cell says, its platform and zone, no workpiece.
    lx, ly, lyaw = description.lift_station(cell)
    drawing = generate.lift_drawing(cell, sig.lift_params)  # the run's clamp travel, from the bag's /lift/config
    home_z = drawing.home_height_m
    plat_l, plat_w, plat_t = drawing.platform_size
    work_l, work_w, work_h = drawing.workpiece_size or (0.0, 0.0, 0.0)

    # Bounds: everything the robot, the cube and the lift ever cover, and the goal.
    xy = np.concatenate([poses["base_link"][:, :2, 3], cubes[:, :2, 3], sig.reference[:, 9:11],
                         _rect(lx, ly, plat_l, plat_w, lyaw),
                         *([_rect(lx, ly, 2 * cell.zone_radius_m, 2 * cell.zone_radius_m)] if cell else [])])
    pad = 0.45
    (x0, y0), (x1, y1) = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    z_top = max(0.8, home_z + (lift[0].max() if lift is not None else 0.0) + work_h + 0.1)

    # Plan view above the elevation, sharing x (an engineering drawing), a timeline on top, the legend below.
    width_in = FIGURE_WIDTH_IN
    plot_h = width_in * 0.86 * ((y1 - y0) + (z_top + 0.05)) / (x1 - x0)
    height_in = plot_h + 1.2 + LEGEND_IN
    fig = plt.figure(figsize=(width_in, height_in), dpi=dpi)
    grid = fig.add_gridspec(3, 1, height_ratios=[0.06 * (y1 - y0 + z_top), y1 - y0, z_top + 0.05], hspace=0.12,
                            left=0.09, right=0.98, top=1.0 - 0.07 * (plot_h + 1.2) / height_in,
                            bottom=(0.08 * (plot_h + 1.2) + LEGEND_IN) / height_in)
    timeline, top, side = (fig.add_subplot(grid[i]) for i in range(3))
    top.sharex(side)
    top.set(xlim=(x0, x1), ylim=(y0, y1), aspect="equal", ylabel="y (m)")
    top.tick_params(labelbottom=False)
    side.set(ylim=(-0.05, z_top), aspect="equal", xlabel="x (m)", ylabel="z (m)")
    for ax in (top, side):
        ax.grid(True, alpha=0.25)
        ax.tick_params(labelsize=7)
        ax.xaxis.label.set_fontsize(8)
        ax.yaxis.label.set_fontsize(8)
    top.text(0.01, 0.97, "top view", transform=top.transAxes, fontsize=8, va="top")
    side.text(0.01, 0.95, "side view (from -y)", transform=side.transAxes, fontsize=8, va="top")
    side.axhline(0.0, color="0.4", linewidth=1.0)
    # The timeline: segments by name, the gripper closed (shaded); a marker moves along it.
    duration = float(sig.times[-1])
    timeline.set(xlim=(0.0, duration), ylim=(0, 1), yticks=[])
    timeline.tick_params(labelsize=7, pad=1)
    starts = list(sig.plan.segment_starts_s)
    for start, end, label in zip(starts, [*starts[1:], duration], segment_labels(starts)):
        timeline.axvline(start, color="0.5", linewidth=0.6)
        wide = (end - start) > 0.09 * duration  # a name where it fits, the number everywhere
        timeline.text((start + end) / 2, 0.5, label if wide else label.split()[0], fontsize=6.5, va="center",
                      ha="center")
    closed = sig.scene6[:, 12] >= 0.5
    timeline.fill_between(sig.times, 0, 1, where=closed, color="0.85", step="post")
    timeline.set_title(f"segments over {duration:.2f} s of sim time (shaded: gripper closed)", fontsize=7, loc="left",
                       pad=2)
    # Static: the reference path of {e}, the cube's goal, the lift's footprint.
    top.plot(sig.reference[:, 9], sig.reference[:, 10], color="tab:cyan", linewidth=0.8, alpha=0.6)
    side.plot(sig.reference[:, 9], sig.reference[:, 11], color="tab:cyan", linewidth=0.8, alpha=0.6)
    goal = sig.cfg.task.tsc_final()
    top.fill(*_rect(goal[0, 3], goal[1, 3], CUBE_SIZE, CUBE_SIZE, np.arctan2(goal[1, 0], goal[0, 0])).T,
             facecolor="none", edgecolor="tab:green", linestyle="--", linewidth=1.0)
    if lift is not None:
        top.fill(*_rect(lx, ly, plat_l, plat_w, lyaw).T, color="tab:blue", alpha=0.35)
        if drawing.workpiece_size is not None:
            top.fill(*_rect(lx, ly, work_l, work_w, lyaw).T, color="0.5", alpha=0.6)
    if cell is not None:  # the lift zone: the robot may be inside only with the permit
        from matplotlib.patches import Circle

        top.add_patch(Circle((lx, ly), cell.zone_radius_m, fill=False, edgecolor="tab:red", linestyle=":",
                             linewidth=1.2))
        top.text(lx, ly + cell.zone_radius_m, "lift zone", color="tab:red", fontsize=7, ha="center", va="bottom")

    legend_key(fig, lift is not None, cell is not None)

    def line(ax, color, width, **kw):
        return ax.plot([], [], color=color, linewidth=width, solid_capstyle="round", animated=True, **kw)[0]

    def patch(ax, color, alpha=1.0):
        return ax.fill([0], [0], color=color, alpha=alpha, animated=True)[0]

    artists = {
        "chassis_top": patch(top, "tab:orange", 0.85), "arm_top": line(top, "0.15", 2.5, marker="o", markersize=2.5),
        "fingers_top": line(top, "0.35", 1.5), "cube_top": patch(top, "gold"),
        "chassis_side": patch(side, "tab:orange", 0.85), "arm_side": line(side, "0.15", 2.5, marker="o", markersize=2.5),
        "fingers_side": line(side, "0.35", 1.5), "cube_side": patch(side, "gold"),
        "platform_side": patch(side, "tab:blue", 0.8), "work_side": patch(side, "0.5", 0.8),
        "rod_side": line(side, "0.6", 3.0), "clamps_top": line(top, "tab:red", 2.0, linestyle="none", marker="s",
                                                               markersize=3),
        "now": line(timeline, "tab:red", 2.0),
        **{f"wheel_{i}": patch(top, "0.2") for i in range(len(generate.WHEEL_SIGNS))},
    }
    if on_figure is not None:
        on_figure(fig)
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    plate_l, plate_w, _ = generate.PLATE_SIZE
    chassis_bottom = 0.015  # m above the floor, the body's underside
    wheel_l, wheel_w = 2 * generate.model.WHEEL_RADIUS_R, generate.WHEEL_WIDTH
    frames = []
    palette = None
    for f in range(len(idx)):
        base = poses["base_link"][f]
        yaw = float(np.arctan2(base[1, 0], base[0, 0]))
        artists["chassis_top"].set_xy(_rect(base[0, 3], base[1, 3], plate_l, plate_w, yaw))
        for i, (sx, sy) in enumerate(generate.WHEEL_SIGNS):
            centre = base[:2, :2] @ [sx * generate.model.HALF_LENGTH_L, sy * generate.model.HALF_WIDTH_W] + base[:2, 3]
            artists[f"wheel_{i}"].set_xy(_rect(centre[0], centre[1], wheel_l, wheel_w, yaw))
        along = np.abs(np.cos(yaw)) * plate_l + np.abs(np.sin(yaw)) * plate_w  # the chassis' extent in x
        artists["chassis_side"].set_xy(_rect(base[0, 3], (chassis_bottom + base[2, 3]) / 2, along,
                                             base[2, 3] - chassis_bottom))
        arm = np.array([poses[link][f][:3, 3] for link in ARM_LINKS])
        artists["arm_top"].set_data(arm[:, 0], arm[:, 1])
        artists["arm_side"].set_data(arm[:, 0], arm[:, 2])
        fingers = []
        for side_name in ("gripper_finger_l", "gripper_finger_r"):
            T = poses[side_name][f]
            fingers += [T[:3, 3] + T[:3, 2] * FINGER_SPAN[0], T[:3, 3] + T[:3, 2] * FINGER_SPAN[1], [np.nan] * 3]
        fingers = np.array(fingers)
        artists["fingers_top"].set_data(fingers[:, 0], fingers[:, 1])
        artists["fingers_side"].set_data(fingers[:, 0], fingers[:, 2])
        corners = (cubes[f] @ _CUBE_CORNERS.T).T[:, :3]
        artists["cube_top"].set_xy(_hull(corners[:, :2]))
        artists["cube_side"].set_xy(_hull(corners[:, [0, 2]]))
        artists["now"].set_data([t[f], t[f]], [0.0, 1.0])
        if lift is not None:
            z = home_z + lift[0][f]
            artists["platform_side"].set_xy(_rect(lx, z - plat_t / 2, plat_l, plat_t))
            artists["work_side"].set_xy(_rect(lx, z + work_h / 2, work_l, work_h))
            artists["rod_side"].set_data([lx, lx], [0.0, z - plat_t])
            jaw_y = drawing.open_y - lift[1][f]
            jaws = np.array([[sx * drawing.clamp_x, sy * jaw_y] for sx, sy in generate.WHEEL_SIGNS])
            c, s = np.cos(lyaw), np.sin(lyaw)
            jaws = jaws @ np.array([[c, s], [-s, c]]) + [lx, ly]
            artists["clamps_top"].set_data(jaws[:, 0], jaws[:, 1])
        fig.canvas.restore_region(background)
        for a in artists.values():
            a.axes.draw_artist(a)
        image = Image.frombuffer("RGBA", fig.canvas.get_width_height(), fig.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        rgb = image.convert("RGB")
        if palette is None:
            palette = rgb.quantize(colors=64, method=Image.Quantize.MEDIANCUT)
        frames.append(rgb.quantize(palette=palette, dither=Image.Dither.NONE))
        if progress is not None:
            progress(1)
    plt.close(fig)
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=round(1000 / fps), loop=0)
    return path
