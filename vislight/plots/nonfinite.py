"""The rule for non-finite geometry: points with NaN or Inf are dropped, with a warning.

One NaN or Inf coordinate (or point normal) in a mesh used to blank the whole
ray-traced image (the scene's bounds became NaN) or smear a GL image. The rule, the
same in every backend (docs/reliability.md): the points whose coordinates or normals
are not finite are removed together with every cell that uses them, and a
:class:`~vislight.NonFiniteGeometryWarning` names the actor and the counts. The figure
is drawn without them; the user's dataset is never modified (a cleaned copy is drawn).

Examples
--------
>>> import numpy as np, pyvista as pv, warnings
>>> from vislight.plots.nonfinite import without_nonfinite
>>> s = pv.Sphere(theta_resolution=8, phi_resolution=8)
>>> s.points[5] = (np.nan, 0.0, 0.0)
>>> with warnings.catch_warnings(record=True) as w:
...     warnings.simplefilter("always")
...     clean = without_nonfinite(s, "sphere")
>>> clean.n_points, str(w[0].message)[:50]
(49, "actor 'sphere': 1 of 50 points are not finite (NaN")
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.diagnostics import NonFiniteGeometryWarning

__all__ = ["clean_plotter", "mapper_input", "nonfinite_points", "without_nonfinite"]

_CLEANED = "_vislight_finite"  # field-data flag on the copies this module made


def nonfinite_points(mesh: Any) -> NDArray[np.bool_]:
    """``(n_points,)`` mask of the points whose coordinates or active normals are NaN/Inf.

    Datasets without explicit points (``ImageData``, ``RectilinearGrid``) are finite.
    """
    # Read VTK's arrays directly: pyvista.wrap would rename the mapper input's unnamed
    # arrays ("" -> "Unnamed_2"), and PyVista's opacity arrays are unnamed RGBA scalars,
    # so wrapping it made the mapper lose them (an opacity array drawn opaque).
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkPointSet

    n = int(mesh.GetNumberOfPoints())
    if n == 0 or not isinstance(mesh, vtkPointSet) or mesh.GetPoints() is None:
        return np.zeros(n, dtype=bool)
    points = vtk_to_numpy(mesh.GetPoints().GetData())
    normals = mesh.GetPointData().GetNormals()
    if normals is not None:
        normals = np.asarray(vtk_to_numpy(normals), dtype=np.float64)
    # The common case first: all finite (one pass over each array; the row-wise test
    # below costs ~10x as much: 2.4 ms for 159k points).
    if np.isfinite(points).all() and (normals is None or np.isfinite(normals).all()):
        return np.zeros(n, dtype=bool)
    bad = ~np.isfinite(points).all(axis=1)
    if normals is not None:
        bad |= ~np.isfinite(normals).all(axis=1)
    return bad


def without_nonfinite(mesh: Any, name: str) -> Any:
    """``mesh`` itself if every point is finite, else a copy without the bad points.

    The copy lacks the non-finite points and every cell using one; a
    :class:`~vislight.NonFiniteGeometryWarning` names the actor ``name`` and the counts.
    A PolyData stays a PolyData (what its mapper expects).
    """
    bad = nonfinite_points(mesh)
    n_bad = int(np.count_nonzero(bad))
    if n_bad == 0:
        return mesh
    import pyvista as pv

    ds = pv.wrap(mesh)
    clean = ds.remove_points(ind=np.flatnonzero(bad), pass_point_ids=False, pass_cell_ids=False)
    if isinstance(ds, pv.PolyData) and not isinstance(clean, pv.PolyData):
        clean = clean.extract_surface(algorithm=None)
    dropped = int(ds.n_cells) - int(clean.n_cells)
    warnings.warn(
        f"actor {name!r}: {n_bad} of {ds.n_points} points are not finite (NaN or Inf in "
        f"the coordinates or normals); they and the {dropped} cells using them are not drawn",
        NonFiniteGeometryWarning,
        stacklevel=3,
    )
    clean.field_data[_CLEANED] = np.array([n_bad])
    return clean


def mapper_input(mapper: Any) -> Any:
    """The dataset a mapper draws, or ``None``.

    PyVista feeds a mapper through a pipeline when it colours by scalars: the mapper's
    ``GetInput()`` is then empty until the pipeline runs. This runs it (the producer's
    ``Update``) and returns its output.
    """
    if mapper is None or not mapper.GetNumberOfInputPorts():
        return None
    if mapper.GetNumberOfInputConnections(0):
        producer = mapper.GetInputAlgorithm()
        if producer is not None:
            producer.Update()
            return producer.GetOutputDataObject(0)
    return mapper.GetInputDataObject(0, 0)


def clean_plotter(plotter: Any) -> int:
    """Draw every actor of ``plotter`` without its non-finite points (GL backends).

    An actor whose mapper input has non-finite points gets a cleaned copy as its
    input (:func:`without_nonfinite`, with its warning); the user's dataset is kept
    as it is, and a camera fitted to the bounds that counted those points is fitted
    again. A surface too small beside the scene for GL to draw is warned about
    (:func:`vislight.core.limits.check_actor_scales`). Returns the number of actors
    changed.
    """
    from vislight.plots.actors import actor_name

    changed = 0
    for ren in plotter.renderers:
        before = np.array(ren.ComputeVisiblePropBounds(), dtype=np.float64)
        cleaned = 0
        props = ren.GetViewProps()
        props.InitTraversal()
        for _ in range(props.GetNumberOfItems()):
            actor = props.GetNextProp()
            mapper = actor.GetMapper() if hasattr(actor, "GetMapper") else None
            if mapper is None or not hasattr(mapper, "SetInputData"):
                continue
            data = mapper_input(mapper)
            if data is None or not hasattr(data, "GetNumberOfPoints"):
                continue
            clean = without_nonfinite(data, actor_name(actor))
            if clean is not data:
                mapper.SetInputData(clean)
                cleaned += 1
        if cleaned:
            _refit(ren, before)
        changed += cleaned
        _check_scales(ren)
    return changed


def _check_scales(ren: Any) -> None:
    """:func:`vislight.core.limits.check_actor_scales` over a renderer's visible surfaces."""
    from vislight.core.limits import check_actor_scales
    from vislight.plots.actors import actor_name

    sizes: dict[str, float] = {}
    for actor in ren.GetActors():
        if not actor.GetVisibility() or actor.GetProperty().GetRepresentation() == 0:
            continue  # points are drawn a fixed number of pixels wide
        data = mapper_input(actor.GetMapper())
        if data is None or not data.GetNumberOfPoints():
            continue
        if data.IsA("vtkPolyData") and not (data.GetNumberOfPolys() + data.GetNumberOfStrips()):
            continue  # lines and vertices have a width in pixels too
        b = np.array(actor.GetBounds(), dtype=np.float64)
        if np.all(np.isfinite(b)):
            sizes[actor_name(actor)] = float(np.linalg.norm(b[1::2] - b[0::2]))
    if len(sizes) > 1:
        b = np.array(ren.ComputeVisiblePropBounds(), dtype=np.float64)
        if np.all(np.isfinite(b)):
            check_actor_scales(sizes, float(np.linalg.norm(b[1::2] - b[0::2])))


def _refit(ren: Any, before: NDArray[np.float64]) -> None:
    """Fit the camera again if it was fitted to bounds that counted non-finite points.

    VTK's bounds with an Inf point are garbage (a flat box, or Inf): a camera reset to
    them (``reset_camera``, or PyVista's first render) shows the wrong place or nothing.
    A camera whose focal point is the centre of those bounds is fitted again, in the
    same direction, to what is drawn; one placed by hand is kept. A non-finite depth
    range is recomputed.
    """
    cam = ren.GetActiveCamera()
    after = np.array(ren.ComputeVisiblePropBounds(), dtype=np.float64)
    centre = (before[0::2] + before[1::2]) / 2.0
    focal = np.array(cam.GetFocalPoint(), dtype=np.float64)
    scale = max(float(np.max(np.abs(after))), 1e-300) if np.all(np.isfinite(after)) else 1.0
    fitted = np.all(np.isfinite(centre)) and np.allclose(focal, centre, rtol=0, atol=1e-9 * scale)
    if (
        np.all(np.isfinite(after))
        and not np.allclose(before, after)
        and (fitted or not np.all(np.isfinite(before)))
    ):
        ren.ResetCamera(*after)
    near, far = cam.GetClippingRange()
    if not (np.isfinite(near) and np.isfinite(far)):
        ren.ResetCameraClippingRange()
