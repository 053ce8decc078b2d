"""Pictures of a simulated run, rendered headless: plan.mp4, plan.gif and keyframes.png.

MuJoCo picks its OpenGL backend when it is first imported: `gl_backend()` sets MUJOCO_GL
to EGL (Mesa's software EGL works without a GPU or display), or to OSMesa when EGL's
library is missing, before that happens.  Shadows and multisampling are off in the world:
in software rendering they cost 6-10x."""

from __future__ import annotations

import ctypes.util
import os
from pathlib import Path

import numpy as np

from llmmap.errors import SimulatorMissing

CAMERA_LOOKAT = (0.7, 0.0, 0.85)  # over the NICOL table's middle ...
CAMERA_DISTANCE = 2.1  # ... from where its 1.6 m width fills the picture
NICOL_TABLE_WIDTH = 1.6
CAMERA_AZIMUTH = 0.0  # degrees: from behind the arms, looking along +x as the robot does
CAMERA_ELEVATION = -58.0
GIF_EVERY = 2  # frames: the GIF keeps every second frame ...
GIF_COLOURS = 128  # ... in this many colours
SHEET_COLUMNS = 4
LABEL_LINES = 3


def gl_backend() -> str:
    """Choose the headless OpenGL backend, unless the user set MUJOCO_GL."""
    if "MUJOCO_GL" not in os.environ:
        missing_egl = ctypes.util.find_library("EGL") is None
        has_osmesa = ctypes.util.find_library("OSMesa") is not None
        os.environ["MUJOCO_GL"] = "osmesa" if missing_egl and has_osmesa else "egl"
    return os.environ["MUJOCO_GL"]


class Recorder:
    """Frames at a fixed rate of simulated time, and one keyframe at the end of each step."""

    def __init__(self, model, data, size: tuple[int, int], fps: int, table=None) -> None:
        import mujoco

        self._mujoco = mujoco
        self.data = data
        self.width, self.height = size
        self.fps = fps
        try:
            self.renderer = mujoco.Renderer(model, self.height, self.width)
        except Exception as e:  # the GL library is there but cannot make a context
            raise SimulatorMissing(
                f"cannot render with MUJOCO_GL={os.environ.get('MUJOCO_GL')} ({e}); "
                "try MUJOCO_GL=osmesa (apt-get install libosmesa6) or --no-render"
            ) from None
        self.camera = mujoco.MjvCamera()
        self.camera.lookat[:] = CAMERA_LOOKAT
        self.camera.distance = CAMERA_DISTANCE
        if table is not None:  # frame the whole table, however wide: further back for wider
            width = table.y_max - table.y_min
            self.camera.lookat[1] = (table.y_min + table.y_max) / 2
            self.camera.lookat[2] = table.height + 0.02
            self.camera.distance = CAMERA_DISTANCE * max(width / NICOL_TABLE_WIDTH, 1.0)
        self.camera.azimuth = CAMERA_AZIMUTH
        self.camera.elevation = CAMERA_ELEVATION
        self.frames: list = []
        self.keyframes: list = []
        self._next_s = 0.0

    def frame(self):
        self.renderer.update_scene(self.data, self.camera)
        return self.renderer.render().copy()

    def visible_share(self, geom: str) -> float:
        """The share of the picture a geom covers: what the camera sees of it."""
        return float(np.mean(self.visible(geom)))

    def visible(self, geom: str) -> np.ndarray:
        """Which pixels of the picture show the geom."""
        mujoco = self._mujoco
        gid = mujoco.mj_name2id(self.renderer.model, mujoco.mjtObj.mjOBJ_GEOM, geom)
        self.renderer.enable_segmentation_rendering()
        try:
            self.renderer.update_scene(self.data, self.camera)
            ids = self.renderer.render()
        finally:
            self.renderer.disable_segmentation_rendering()
        is_geom = ids[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
        return is_geom & (ids[..., 0] == gid)

    def on_tick(self, time_s: float) -> None:
        if time_s + 1e-9 >= self._next_s:
            self.frames.append(self.frame())
            self._next_s += 1.0 / self.fps

    def on_step(self, t: int, actions) -> None:
        self.keyframes.append((t, tuple(str(a) for a in actions), self.frame()))

    def close(self) -> None:
        self.renderer.close()  # else OSMesa complains at exit

    def write(self, out: Path) -> dict[str, str]:
        import imageio.v2 as imageio

        out.mkdir(parents=True, exist_ok=True)
        written = {}
        if self.frames:
            video = out / "plan.mp4"
            imageio.mimwrite(
                video, self.frames, fps=self.fps, codec="libx264", quality=7, macro_block_size=8
            )
            written["video"] = str(video)
            gif = out / "plan.gif"
            _write_gif(gif, self.frames[::GIF_EVERY], self.fps / GIF_EVERY)
            written["gif"] = str(gif)
        if self.keyframes:
            sheet = out / "keyframes.png"
            _contact_sheet(self.keyframes, self.width, self.height).save(sheet)
            written["keyframes"] = str(sheet)
        return written


def _write_gif(path: Path, frames, fps: float) -> None:
    from PIL import Image

    images = [Image.fromarray(f).quantize(GIF_COLOURS) for f in frames]
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )


def _contact_sheet(keyframes, width: int, height: int):
    """One tile per plan step: the picture at the step's end over the step's actions."""
    from PIL import Image, ImageDraw, ImageFont

    font_size = max(10, width // 32)
    font = ImageFont.load_default(size=font_size)
    label_h = (LABEL_LINES + 1) * (font_size + 3)
    columns = min(SHEET_COLUMNS, len(keyframes))
    rows = -(-len(keyframes) // columns)
    sheet = Image.new("RGB", (columns * width, rows * (height + label_h)), "white")
    draw = ImageDraw.Draw(sheet)
    for k, (t, actions, frame) in enumerate(keyframes):
        x, y = (k % columns) * width, (k // columns) * (height + label_h)
        sheet.paste(Image.fromarray(frame), (x, y))
        lines = [f"step {t + 1}"] + [_fit(a, draw, font, width - 6) for a in actions]
        for i, line in enumerate(lines[: LABEL_LINES + 1]):
            draw.text((x + 3, y + height + 2 + i * (font_size + 3)), line, fill="black", font=font)
    return sheet


def _fit(text: str, draw, font, width: int) -> str:
    while draw.textlength(text, font=font) > width and len(text) > 4:
        text = text[:-2] + "…" if not text.endswith("…") else text[:-2] + "…"
    return text
