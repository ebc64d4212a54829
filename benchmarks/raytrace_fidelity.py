"""The ray tracer against PyVista's GL picture, one small plot per cause of issue 22.

Each case builds a plot from PyVista's documented API, screenshots it (GL), then ray
traces it with ``vl.raytrace(pl, vl.Lighting.from_plotter(pl))`` and compares:

- **coverage IoU**: the pixels each picture covers (differs from the background drawn
  alone by more than 16/255 in a channel), intersection over union (1 where neither
  covers anything);
- **colour**: the median largest channel difference where both cover (8-bit);
- the ``ApproximationWarning`` messages the trace gave.

A case passes when the trace does not raise and either its IoU is at least 0.9 and its
colour difference at most 24/255 ("same"), or a warning names what differs ("warned").

Run: ``python benchmarks/raytrace_fidelity.py`` (2 cores, Mesa llvmpipe: about a minute
once the tracer's kernels are compiled). Prints one row per case and the counts.
"""

from __future__ import annotations

import dataclasses
import sys
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pyvista as pv

import vislight as vl

SIZE = (160, 120)
#: A channel difference above this (8-bit) counts as covered.
COVERED = 16
#: The median colour difference (8-bit) where both cover, at most, for "same".
COLOUR = 24


def plotter() -> pv.Plotter:
    """A small off-screen plotter, MSAA off (pixel comparisons need it off)."""
    pl = pv.Plotter(off_screen=True, window_size=list(SIZE))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.1, 0.1, 0.2))
    return pl


def _blocks() -> pv.MultiBlock:
    return pv.MultiBlock(
        [
            pv.Sphere(center=(-1.2, 0, 0), radius=0.5),
            pv.Cube(center=(0, 0, 0)),
            pv.Cone(center=(1.2, 0, 0), radius=0.5),
            pv.Sphere(center=(0, 1.2, 0), radius=0.4),
        ]
    )


def composite_multi_colors(pl):
    pl.add_composite(_blocks(), multi_colors=True)


def composite_block_attrs(pl):
    _, mapper = pl.add_composite(_blocks(), color="white")
    mapper.block_attr[1].color = "red"
    mapper.block_attr[2].color = "blue"
    mapper.block_attr[3].visible = False
    mapper.block_attr[4].opacity = 0.5


def composite_nan_color(pl):
    mb = _blocks()
    mb[0]["z"] = mb[0].points[:, 2]
    mb[1]["z"] = mb[1].points[:, 2]
    pl.add_composite(mb, scalars="z", color_missing_with_nan=True, nan_color="green")


def volume_only(pl):
    pl.add_volume(pv.Wavelet(extent=(-8, 8, -8, 8, -8, 8)), show_scalar_bar=False)


def text_only(pl):
    pl.add_text("vislight", font_size=18)


def title_only(pl):
    pl.add_title("title")


def background_gradient(pl):
    pl.set_background("white", top="navy")


def background_radial(pl):
    pl.set_background("white", corner="navy")


def lines_only(pl):
    pl.add_mesh(
        pv.Spline(np.c_[np.linspace(-1, 1, 9), np.sin(np.linspace(0, 6, 9)), 0 * np.ones(9)]),
        line_width=3,
        color="w",
    )


def wireframe_only(pl):
    pl.add_mesh(pv.Sphere(), style="wireframe", color="w")


def points_gaussian(pl):
    pl.add_mesh(pv.Sphere(), style="points_gaussian", point_size=6, color="w")


def opacity_linear(pl):
    s = pv.Sphere()
    pl.add_mesh(s, scalars=s.points[:, 2], opacity="linear", show_scalar_bar=False)


def opacity_point_array(pl):
    s = pv.Sphere()
    pl.add_mesh(s, color="w", opacity=np.linspace(0.0, 1.0, s.n_points))


def opacity_cell_array(pl):
    s = pv.Sphere()
    pl.add_mesh(s, color="w", opacity=np.linspace(0.0, 1.0, s.n_cells))


def nan_opacity(pl):
    grid = pv.ImageData(dimensions=(10, 10, 10))
    s = grid.points[:, 0] + grid.points[:, 1] + grid.points[:, 2]
    s[s < s.mean()] = np.nan
    grid["s"] = s
    pl.add_mesh(grid, scalars="s", nan_opacity=0, show_scalar_bar=False)


def user_transform(pl):
    actor = pl.add_mesh(pv.Cube(), color="w", opacity=0.5)
    m = np.eye(4)
    m[:3, :3] = np.diag([2.0, 1.0, 0.5])
    m[:3, 3] = (0.5, 0, 0)
    actor.user_matrix = m


def culling_back(pl):
    pl.add_mesh(pv.Sphere().clip("x"), color="w", culling="back")
    pl.camera_position = [(3, 0.5, 0.3), (0, 0, 0), (0, 0, 1)]


def culling_front(pl):
    pl.add_mesh(pv.Sphere().clip("x"), color="w", culling="front")
    pl.camera_position = [(-3, 0.5, 0.3), (0, 0, 0), (0, 0, 1)]  # the bowl's outside


def culling_front_closed(pl):
    pl.add_mesh(pv.Cube(), scalars=np.arange(6), culling="front", show_scalar_bar=False)


def eye_dome_lighting(pl):
    pl.add_mesh(pv.Sphere(), color="w")
    pl.enable_eye_dome_lighting()


def eye_dome_points(pl):
    rng = np.random.default_rng(1)
    pl.add_points(rng.normal(size=(400, 3)), point_size=6, color="w")
    pl.enable_eye_dome_lighting()


def ssao(pl):
    pl.add_mesh(pv.Cube(), color="w")
    pl.add_mesh(pv.Plane(center=(0, 0, -0.5), i_size=4, j_size=4), color="w")
    pl.enable_ssao()


def depth_of_field(pl):
    pl.add_mesh(pv.Sphere(), color="w")
    pl.add_mesh(pv.Cube(center=(0, 0, -2)), color="w")
    pl.enable_depth_of_field()


def ssaa(pl):
    pl.add_mesh(pv.Sphere(), color="w")
    pl.enable_anti_aliasing("ssaa")


def point_squares(pl):
    rng = np.random.default_rng(0)
    pl.add_points(rng.uniform(-1, 1, (40, 3)), point_size=9, color="w")


def point_spheres(pl):
    rng = np.random.default_rng(0)
    pl.add_points(
        rng.uniform(-1, 1, (40, 3)), point_size=12, color="w", render_points_as_spheres=True
    )


def vertices_opacity(pl):
    pl.add_mesh(
        pv.Plane(i_resolution=4, j_resolution=4),
        color="gray",
        show_vertices=True,
        vertex_color="red",
        vertex_opacity=0.6,
        point_size=10,
    )


def translucent_edges(pl):
    pl.add_mesh(pv.Sphere(), color="w", opacity=0.4, show_edges=True, name="ball")


def background_image(pl, path=None):
    import tempfile

    from PIL import Image

    img = np.zeros((32, 32, 3), np.uint8)
    img[:, :16] = (200, 40, 40)
    img[:, 16:] = (40, 40, 200)
    path = path or tempfile.NamedTemporaryFile(suffix=".png", delete=False).name
    Image.fromarray(img).save(path)
    pl.add_mesh(pv.Sphere(), color="w")
    pl.add_background_image(path)


@dataclasses.dataclass
class Case:
    name: str
    build: Callable[[pv.Plotter], Any]
    #: The cause of issue 22 it stands for.
    cause: str


CASES = [
    Case("composite_multi_colors", composite_multi_colors, "composite"),
    Case("composite_block_attrs", composite_block_attrs, "composite"),
    Case("composite_nan_color", composite_nan_color, "composite"),
    Case("volume_only", volume_only, "no triangles"),
    Case("text_only", text_only, "no triangles"),
    Case("title_only", title_only, "no triangles"),
    Case("background_gradient", background_gradient, "no triangles"),
    Case("background_radial", background_radial, "no triangles"),
    Case("lines_only", lines_only, "no triangles"),
    Case("wireframe_only", wireframe_only, "no triangles"),
    Case("points_gaussian", points_gaussian, "no triangles"),
    Case("opacity_linear", opacity_linear, "opacity"),
    Case("opacity_point_array", opacity_point_array, "opacity"),
    Case("opacity_cell_array", opacity_cell_array, "opacity"),
    Case("nan_opacity", nan_opacity, "opacity"),
    Case("user_transform", user_transform, "opacity"),
    Case("culling_back", culling_back, "culling"),
    Case("culling_front", culling_front, "culling"),
    Case("culling_front_closed", culling_front_closed, "culling"),
    Case("eye_dome_lighting", eye_dome_lighting, "passes"),
    Case("eye_dome_points", eye_dome_points, "passes"),
    Case("ssao", ssao, "passes"),
    Case("depth_of_field", depth_of_field, "passes"),
    Case("ssaa", ssaa, "passes"),
    Case("point_squares", point_squares, "points"),
    Case("point_spheres", point_spheres, "points"),
    Case("vertices_opacity", vertices_opacity, "points"),
    Case("background_image", background_image, "warnings"),
    Case("translucent_edges", translucent_edges, "warnings"),
]


def _background(pl: pv.Plotter) -> np.ndarray:
    """The GL picture with every prop of the plotter's renderers hidden."""
    hidden = []
    for ren in pl.renderers:
        props = ren.GetViewProps()
        props.InitTraversal()
        for _ in range(props.GetNumberOfItems()):
            p = props.GetNextProp()
            if p.GetVisibility():
                p.SetVisibility(False)
                hidden.append(p)
    try:
        pl.ren_win.Render()
        return pl.screenshot(return_img=True)[..., :3]
    finally:
        for p in hidden:
            p.SetVisibility(True)
        pl.ren_win.Render()


def covered(image: np.ndarray, background: np.ndarray) -> np.ndarray:
    """``(H, W)``: where ``image`` differs from ``background`` by more than COVERED."""
    return np.abs(image.astype(int) - background.astype(int)).max(-1) > COVERED


def coverage_iou(gl: np.ndarray, traced: np.ndarray, background: np.ndarray) -> float:
    """IoU of the pixels each image covers (differs from ``background``), 1 if none."""
    a, b = covered(gl, background), covered(traced, background)
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else np.count_nonzero(a & b) / union


def colour_difference(gl: np.ndarray, traced: np.ndarray) -> float:
    """The median over all pixels of the largest channel difference, 8-bit."""
    return float(np.median(np.abs(gl.astype(int) - traced.astype(int)).max(-1)))


def covered_difference(gl: np.ndarray, traced: np.ndarray, background: np.ndarray) -> float:
    """The median of the largest channel difference where both images cover, 8-bit."""
    both = covered(gl, background) & covered(traced, background)
    if not both.any():
        return colour_difference(gl, traced)
    return float(np.median(np.abs(gl.astype(int) - traced.astype(int)).max(-1)[both]))


@dataclasses.dataclass
class Outcome:
    case: str
    error: str | None
    iou: float
    warnings: list[str]
    #: :func:`covered_difference` (8-bit).
    colour: float = 0.0
    gl: np.ndarray | None = None
    traced: np.ndarray | None = None

    @property
    def verdict(self) -> str:
        if self.error is not None:
            return "error"
        if self.iou >= 0.9 and self.colour <= COLOUR:
            return "same"
        return "warned" if self.warnings else "silent"


def measure(case: Case, **options: Any) -> Outcome:
    """Build, screenshot and trace one case."""
    pl = plotter()
    try:
        case.build(pl)
        gl = pl.screenshot(return_img=True)[..., :3]
        bg = _background(pl)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=1, **options)
            except Exception as exc:  # noqa: BLE001 - what the table counts
                return Outcome(case.name, f"{type(exc).__name__}: {exc}", 0.0, [])
        traced = (np.clip(res.image[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)
        msgs = [str(w.message) for w in caught if issubclass(w.category, vl.ApproximationWarning)]
        iou = coverage_iou(gl, traced, bg)
        return Outcome(case.name, None, iou, msgs, covered_difference(gl, traced, bg), gl, traced)
    finally:
        pl.close()


def main(argv: list[str]) -> int:
    names = set(argv)
    counts: dict[str, int] = {}
    for case in CASES:
        if names and case.name not in names:
            continue
        out = measure(case)
        counts[out.verdict] = counts.get(out.verdict, 0) + 1
        note = out.error or "; ".join(out.warnings)
        print(
            f"{case.name:24s} {out.verdict:7s} IoU {out.iou:5.3f} d{out.colour:5.1f}  {note[:140]}"
        )
    print(" ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
