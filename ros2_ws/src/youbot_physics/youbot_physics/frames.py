"""``--frames``: a GIF of the replay from MuJoCo's offscreen renderer (EGL on a headless machine).

MuJoCo picks its OpenGL backend when it is imported, from ``MUJOCO_GL``: :func:`prefer_egl` sets
``MUJOCO_GL=egl`` and ``PYOPENGL_PLATFORM=egl`` unless the user chose otherwise, and must run first.
Where no renderer starts (no libEGL, a display-less GLFW, ...), :func:`open_renderer` says why in one
line and the check goes on without frames.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: The frames' size (pixels) and pace: one frame every FRAME_EVERY_S of the run, played at that rate.
WIDTH, HEIGHT, FRAME_EVERY_S = 320, 240, 0.2
#: What to install where the renderer cannot start (Debian/Ubuntu; PyOpenGL is pinned in requirements.txt).
INSTALL_HINT = "apt-get install libegl1 (with Mesa), and pip's PyOpenGL"


def prefer_egl() -> None:
    """Headless rendering through EGL, unless MUJOCO_GL or PYOPENGL_PLATFORM is set already."""
    if "MUJOCO_GL" not in os.environ:
        os.environ["MUJOCO_GL"] = "egl"
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


def open_renderer(model) -> tuple[object | None, str]:
    """(a ``mujoco.Renderer``, "") or (None, why it cannot draw)."""
    import mujoco

    try:
        return mujoco.Renderer(model, HEIGHT, WIDTH), ""
    except Exception as exc:  # noqa: BLE001 - every backend fails its own way (ImportError, RuntimeError, GLError)
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return None, (f"MuJoCo's renderer cannot start with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} "
                      f"({type(exc).__name__}: {first}); frames need EGL: {INSTALL_HINT}")


class FrameRecorder:
    """Draws one frame every ``every`` samples, the camera following the chassis and the cube."""

    def __init__(self, renderer, every: int) -> None:
        import mujoco

        self.renderer = renderer
        self.every = max(1, every)
        self.frames: list[np.ndarray] = []
        self._count = 0
        self.camera = mujoco.MjvCamera()
        self.camera.distance, self.camera.elevation, self.camera.azimuth = 2.2, -30.0, 135.0

    def __call__(self, world) -> None:
        if self._count % self.every == 0:
            d = world.data
            chassis = world.model.body("base_link").id
            self.camera.lookat[:] = 0.6 * d.xpos[chassis] + 0.4 * world.cube_pose()[:3, 3]
            self.renderer.update_scene(d, self.camera)
            self.frames.append(self.renderer.render().copy())
        self._count += 1

    def close(self) -> None:
        self.renderer.close()


def save_gif(path: Path, frames: list[np.ndarray], frame_s: float) -> Path:
    """An animated GIF of ``frames`` (H x W x 3 uint8), ``frame_s`` seconds each, looping."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=max(20, round(frame_s * 1000)), loop=0,
                   optimize=False)
    return path
