"""Camera rays and their nearest hits: each pixel's ray (its centre or a sample in it) cast
through Embree, the first step of every path."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vislight.renderers.raytrace.options import _kernels, _numpy_form


class CameraRays:
    """Camera rays and nearest hits (a part of :class:`Tracer`)."""

    def _primary(self, w: int, h: int, offsets: NDArray, start: int, stop: int):
        """Primary rays for pixels ``start:stop`` (row-major, top-left first), sampled at
        sub-pixel ``offsets`` ``(stop - start, 2)``: the formula of
        :meth:`vislight.plots.scene.Camera.pixel_rays`, in one compiled pass."""
        cam = self.scene.camera
        if _numpy_form():
            rows, cols = np.divmod(np.arange(start, stop), w)
            return cam.pixel_rays(w, h, cols, rows, offsets)
        n = stop - start
        right, up, fwd = cam.basis()
        o, d = np.empty((n, 3)), np.empty((n, 3))
        off = np.ascontiguousarray(offsets, dtype=np.float64).reshape(-1, 2)
        kern = _kernels()
        fn = kern.camera_rays if self._parallel is None else kern.camera_rays_serial
        fn(np.asarray(cam.position, np.float64), right, up, np.asarray(fwd, np.float64),
           w, h, start, off, float(np.tan(np.radians(cam.view_angle) / 2.0)),
           bool(cam.parallel_projection), float(cam.parallel_scale), o, d)  # fmt: skip
        return o, d

    def _nearest(self, o: NDArray, d: NDArray, coherent: bool) -> dict[str, NDArray]:
        """Nearest hits of rays ``o + t d`` (:meth:`Geometry.intersect`; on the calling
        thread when the tracer's workers share the cores): ``primID`` global (-1: a
        miss), ``u``, ``v``, ``tfar``."""
        geo = self.geometry
        if _numpy_form() or not hasattr(geo.scene, "handle"):
            return geo.intersect(o, d, coherent=coherent)
        from vislight.rays import rtc

        n = o.shape[0]
        prim = np.empty(n, np.int64)
        u, v, t = np.empty(n, np.float32), np.empty(n, np.float32), np.empty(n, np.float32)
        kern = _kernels()
        fn = kern.nearest if self._parallel is None else kern.nearest_serial
        fn(geo.scene.handle, rtc.query_arguments(coherent), np.ascontiguousarray(o),
           np.ascontiguousarray(d), geo.center, geo.geom_base, prim, u, v, t)  # fmt: skip
        return {"primID": prim, "u": u, "v": v, "tfar": t}
