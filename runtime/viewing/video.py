"""MP4 and GIF of an animation scene, drawn with matplotlib's 3D axes (the
same shapes and poses as the HTML player): one image per scene frame,
streamed to ffmpeg (imageio-ffmpeg's bundled binary) or collected by Pillow."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

VIEW_HALF_WIDTH = 3.0     # [m] half the horizontal extent shown around the followed body
VIEW_HEIGHT = 1.5         # [m]
ELEVATION, AZIMUTH = 24.0, 135.0   # [deg] camera behind-left of a tractor heading +x
WHEEL_SEGMENTS = 24
TRACK_COLOURS = ("#5b3a1a", "#7a4f24", "#3d5a1a", "#5a6e23")


def rotations(q: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of unit quaternions (N, 4) in (x, y, z, w) order."""
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def _box_faces(center, size) -> np.ndarray:
    c, h = np.asarray(center, float), np.asarray(size, float) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h + c
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return corners[faces]                       # (6, 4, 3)


def _wheel_parts(shape) -> tuple[np.ndarray, np.ndarray]:
    """Two side discs (2, S, 3) and three diameters on the outer side (3, 2, 3):
    the diameters show the wheel turning."""
    c, r, w = np.asarray(shape["center"], float), shape["radius"], shape["width"]
    a = np.linspace(0, 2 * np.pi, WHEEL_SEGMENTS, endpoint=False)
    ring = np.column_stack([r * np.cos(a), np.zeros_like(a), r * np.sin(a)])
    discs = np.stack([ring + c + [0, -w / 2, 0], ring + c + [0, w / 2, 0]])
    b = np.array([0, np.pi / 3, 2 * np.pi / 3])
    ends = np.stack([np.column_stack([0.9 * r * np.cos(b), np.zeros(3), 0.9 * r * np.sin(b)]),
                     np.column_stack([-0.9 * r * np.cos(b), np.zeros(3), -0.9 * r * np.sin(b)])], 1)
    spokes = np.concatenate([ends + c + [0, w / 2 + 1e-3, 0], ends + c + [0, -w / 2 - 1e-3, 0]])
    return discs, spokes


class Renderer:
    """Draws frame k of a scene into an RGB image (``frame(k)``)."""

    def __init__(self, scene: dict, width: int, height: int):
        self.scene = scene
        self.t = np.asarray(scene["t"], float)
        self.poses = {b: (np.asarray(d["p"], float).reshape(-1, 3),
                          rotations(np.asarray(d["q"], float).reshape(-1, 4)))
                      for b, d in scene["bodies"].items()}
        self.fig = Figure(figsize=(width / 100, height / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes([0, 0, 1, 1], projection="3d", computed_zorder=False)
        ax.set_box_aspect((2 * VIEW_HALF_WIDTH, 2 * VIEW_HALF_WIDTH, VIEW_HEIGHT), zoom=1.35)
        ax.set_proj_type("persp", focal_length=0.6)
        ax.view_init(elev=ELEVATION, azim=AZIMUTH)
        ax.set_axis_off()
        el, az = np.radians(ELEVATION), np.radians(AZIMUTH)
        self.eye = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        self.ax = ax

        def add(collection):
            return ax.add_collection3d(collection, autolim=False)

        px_per_m = height / (2 * VIEW_HALF_WIDTH) * 1.6
        self.items = []          # (body, kind, local geometry, artist)
        for shape in scene["shapes"]:
            body, kind = shape["body"], shape["kind"]
            rgba = to_rgba(shape.get("color", "#888888"), shape.get("opacity", 1.0))
            if kind == "box":
                local = _box_faces(shape["center"], shape["size"])
                art = Poly3DCollection(local, facecolors=[rgba], edgecolors=[to_rgba(shape["color"], 0.9)],
                                       linewidths=0.8)
                self.items.append((body, "poly", local, add(art)))
            elif kind == "wheel":
                discs, spokes = _wheel_parts(shape)
                art = Poly3DCollection(discs, facecolors=[rgba], edgecolors=["#000000"], linewidths=0.5)
                self.items.append((body, "poly", discs, add(art)))
                lines = Line3DCollection(spokes, colors=["#e0e0e0"], linewidths=2.0)
                self.items.append((body, "lines", spokes, add(lines)))
            elif kind == "tube":
                local = np.array([[shape["from"], shape["to"]]], float)
                lw = max(2 * shape["radius"] * px_per_m * 72 / 100, 1.0)
                art = Line3DCollection(local, colors=[rgba], linewidths=lw)
                self.items.append((body, "lines", local, add(art)))
        self.tracks = []
        for k, (_name, flat) in enumerate(scene.get("tracks", {}).items()):
            xy = np.asarray(flat, float).reshape(-1, 2)
            line, = ax.plot([], [], [], color=TRACK_COLOURS[k % len(TRACK_COLOURS)], lw=1.0, zorder=-1e6)
            self.tracks.append((xy, line))
        self.ground = add(Line3DCollection([], colors=["#b9b29a"], linewidths=0.6, zorder=-2e6))
        self.title = self.fig.text(0.01, 0.97, scene.get("title", ""), fontsize=10, va="top")
        self.clock = self.fig.text(0.01, 0.93, "", fontsize=9, va="top", family="monospace")

    def _pose(self, body, k):
        if body not in self.poses:
            return np.zeros(3), np.eye(3)
        p, R = self.poses[body]
        return p[k], R[k]

    def frame(self, k: int) -> np.ndarray:
        """The RGB image (H, W, 3) of frame k.  Shapes are painted far to near
        (matplotlib's 3D axes have no depth buffer); a wheel's spokes just
        after their wheel."""
        for j, (body, kind, local, art) in enumerate(self.items):
            p, R = self._pose(body, k)
            world = local @ R.T + p
            if kind == "poly":
                art.set_verts(world)
            else:
                art.set_segments(world)
            spokes = kind == "lines" and j > 0 and self.items[j - 1][0] == body and len(local) == 6
            centre = self.items[j - 1][3].get_zorder() if spokes else float(world.reshape(-1, 3).mean(0) @ self.eye)
            art.set_zorder(centre + 1e-3 if spokes else centre)
        for xy, line in self.tracks:
            seg = xy[:k + 1]
            line.set_data_3d(seg[:, 0], seg[:, 1], np.full(len(seg), 0.002))
        cx, cy, _ = self._pose(self.scene.get("follow", ""), k)[0]
        self.ax.set_xlim(cx - VIEW_HALF_WIDTH, cx + VIEW_HALF_WIDTH)
        self.ax.set_ylim(cy - VIEW_HALF_WIDTH, cy + VIEW_HALF_WIDTH)
        self.ax.set_zlim(0.0, VIEW_HEIGHT)
        gx = np.arange(np.floor(cx - VIEW_HALF_WIDTH), np.ceil(cx + VIEW_HALF_WIDTH) + 1)
        gy = np.arange(np.floor(cy - VIEW_HALF_WIDTH), np.ceil(cy + VIEW_HALF_WIDTH) + 1)
        grid = [[(x, gy[0], 0), (x, gy[-1], 0)] for x in gx] + [[(gx[0], y, 0), (gx[-1], y, 0)] for y in gy]
        self.ground.set_segments(grid)
        hud = "".join(f"   {name} = {values[k]:.3g}" for name, values in self.scene.get("hud", {}).items())
        self.clock.set_text(f"t = {self.t[k]:6.2f} s{hud}")
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def write_video(scene: dict, path: Path, fps: float, width: int, height: int, fmt: str) -> int:
    """Render every frame of ``scene`` into ``path`` (fmt 'mp4' or 'gif');
    returns the number of frames written."""
    width, height = 2 * (width // 2), 2 * (height // 2)   # even sizes for yuv420p
    renderer = Renderer(scene, width, height)
    n = len(renderer.t)
    if fmt == "mp4":
        import imageio_ffmpeg
        writer = imageio_ffmpeg.write_frames(str(path), (width, height), fps=fps, codec="libx264",
                                             pix_fmt_out="yuv420p", quality=7, macro_block_size=2,
                                             output_params=["-f", "mp4"])
        writer.send(None)
        try:
            for k in range(n):
                writer.send(np.ascontiguousarray(renderer.frame(k)).tobytes())
        finally:
            writer.close()
    elif fmt == "gif":
        from PIL import Image
        frames = [Image.fromarray(renderer.frame(k)).quantize(colors=128, method=Image.Quantize.MEDIANCUT)
                  for k in range(n)]
        frames[0].save(path, format="GIF", save_all=True, append_images=frames[1:],
                       duration=int(round(1000 / fps)), loop=0, optimize=False, disposal=1)
    else:
        raise ValueError(f"unknown video format {fmt!r}")
    return n
