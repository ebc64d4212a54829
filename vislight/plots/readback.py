"""Reading rendered images back, and the exact world point under every pixel.

The point under a pixel comes from the depth buffer: each pixel centre and its
depth are unprojected through the inverse of the camera's composite projection
matrix, so the reference model can be evaluated at the very points the
rasteriser shaded (used by the tests, the study and ``docs/vtk-differences.md``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["rendered_rgb", "unproject", "world_points"]


def rendered_rgb(plotter: Any) -> NDArray[np.float64]:
    """Re-render and read back the RGB image as floats in [0, 1] (row 0 at the top).

    VTK applies no transfer function, so these are the shader's linear values
    quantised to 8 bits.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.plots.readback import rendered_rgb
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> rendered_rgb(pl).shape
    (24, 32, 3)
    """
    plotter.render()
    img = plotter.screenshot(return_img=True)
    return img[..., :3].astype(np.float64) / 255.0


def world_points(plotter: Any) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """World points ``(H, W, 3)`` under each pixel centre, and the mask of covered pixels.

    Uses the active renderer's camera; pixels showing the background are
    masked out and their points are NaN.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.plots.readback import world_points
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> _ = pl.add_mesh(pv.Plane())
    >>> pts, covered = world_points(pl)
    >>> bool(covered.any()), pts.shape
    (True, (24, 32, 3))
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkFloatArray

    # A screenshot, not plotter.render(): PyVista renders nothing before a plotter's first
    # show or screenshot, and the depth buffer would be uninitialised memory.
    plotter.screenshot(return_img=True)
    ren_win = plotter.ren_win
    w, h = ren_win.GetSize()
    z = vtkFloatArray()
    ren_win.GetZbufferData(0, 0, w - 1, h - 1, z)
    # Row 0 at the top, like screenshots; float64, so that junk in pixels nothing was drawn
    # on (llvmpipe can leave FLT_MAX there) cannot overflow.
    depth = vtk_to_numpy(z).reshape(h, w)[::-1].astype(np.float64)
    covered = np.isfinite(depth) & (depth >= 0.0) & (depth < 1.0)
    pts = np.full((h, w, 3), np.nan)
    pts[covered] = unproject(plotter, np.where(covered, depth * 2.0 - 1.0, 1.0))[covered]
    return pts, covered


def unproject(plotter: Any, ndc_z: ArrayLike, *, aspect: float | None = None) -> NDArray:
    """World points ``(H, W, 3)`` of every pixel centre at normalised depths ``ndc_z``.

    Pixel ``(row i, column j)`` of a ``W x H`` image has its centre at normalised device
    coordinates ``x = 2 (j + 0.5) / W - 1``, ``y = 1 - 2 (i + 0.5) / H``; with ``ndc_z``
    (a scalar or an ``(H, W)`` array, -1 near and 1 far) it is mapped back through the
    inverse of the active camera's composite projection matrix (at the renderer's aspect
    ratio unless ``aspect`` is given).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.plots.readback import unproject
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> unproject(pl, -1.0).shape
    (24, 32, 3)
    """
    w, h = (int(v) for v in plotter.ren_win.GetSize())
    ren = plotter.renderer
    cam = ren.GetActiveCamera()
    ratio = ren.GetTiledAspectRatio() if aspect is None else aspect
    m = cam.GetCompositeProjectionTransformMatrix(ratio, -1, 1)
    inv = np.linalg.inv(np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)]))
    xs = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    ys = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    X, Y = np.meshgrid(xs, ys)
    Z = np.broadcast_to(np.asarray(ndc_z, dtype=np.float64), X.shape)
    world = np.stack([X, Y, Z, np.ones_like(X)], axis=-1) @ inv.T
    with np.errstate(invalid="ignore", divide="ignore"):
        return world[..., :3] / world[..., 3:4]
