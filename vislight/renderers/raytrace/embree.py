"""The Embree adapter: every mesh of a scene merged into one Embree geometry.

Intel Embree 4 through ``embreex``, with one acceleration structure built per render
(``docs/raytrace.md``: 6-12 M rays/s per thread, versus 13k-350k rays/s for VTK's
locators driven from Python). :class:`Geometry` holds the merged triangles and their
per-triangle attributes, intersects rays, and gathers hit points and normals;
:func:`embree_mesh` fills Embree's buffers with one copy each.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...scene import SceneMesh

__all__ = ["EPS_REL", "Geometry", "embree_mesh"]

#: Offsets off a surface, relative to the scene's bounding-box diagonal (docs/model.md,
#: "Self-intersection"). float32 coordinates centred on the scene resolve ~6e-8 of
#: the extent; 1e-5 keeps two orders of magnitude above that.
EPS_REL = 1e-5


class Geometry:
    """All meshes merged into one Embree geometry, plus per-triangle attributes."""

    def __init__(self, meshes: Sequence[SceneMesh]) -> None:
        from embreex import mesh_construction, rtcore_scene

        self.meshes = list(meshes)
        offsets = np.cumsum([0] + [m.points.shape[0] for m in meshes])
        tri_offsets = np.cumsum([0] + [m.n_triangles for m in meshes])
        self.tri_offsets = tri_offsets
        self.point_offsets = offsets
        self.points = np.concatenate([m.points for m in meshes])
        self.tris = np.concatenate(
            [m.triangles + o for m, o in zip(meshes, offsets, strict=False)]
        )
        self.vnormals = np.concatenate([m.normals for m in meshes])
        self.fnormals = np.concatenate([m.face_normals for m in meshes])
        self.mesh_of_tri = np.repeat(np.arange(len(meshes)), [m.n_triangles for m in meshes])
        lo, hi = self.points.min(0), self.points.max(0)
        self.center = (lo + hi) / 2.0
        self.diagonal = max(float(np.linalg.norm(hi - lo)), 1e-12)
        self.eps = EPS_REL * self.diagonal
        #: Per mesh: can the terminator correction move a point? Not on a plane whose
        #: vertex normals all equal its normal (a floor): ``(P - X).n_X = 0`` there.
        self.curved = [not m.flat and not _planar(m, self.eps) for m in meshes]
        self.scene = rtcore_scene.EmbreeScene()
        verts = np.ascontiguousarray(self.points - self.center)
        # embreex's TriangleMesh copies element by element (about 1.2 us per triangle, 1.1-1.6
        # s for 1M); embree_mesh fills the same Embree buffers with one memcpy each.
        self.fast_mesh = _FAST_MESH and embree_mesh(self.scene, verts, self.tris)
        if not self.fast_mesh:
            mesh_construction.TriangleMesh(self.scene, verts, self.tris.astype(np.int32))
        # The BVH is built (committed) on the first run(): do it now, on this thread.
        self.scene.run(np.zeros((1, 3), np.float32), np.array([[0, 0, 1]], np.float32))

    def _cast(self, o: NDArray, d: NDArray) -> tuple[NDArray, NDArray]:
        return (
            np.ascontiguousarray(o - self.center, dtype=np.float32),
            np.ascontiguousarray(d, dtype=np.float32),
        )

    def intersect(self, o: NDArray, d: NDArray) -> dict[str, NDArray]:
        """Nearest hits: ``primID`` (-1 on a miss), barycentric ``u``, ``v``, ``tfar``."""
        o32, d32 = self._cast(o, d)
        return self.scene.run(o32, d32, output=1)

    def hit_data(self, prim: NDArray, u: NDArray, v: NDArray, smooth: bool):
        """Hit points, interpolated normals (``None`` unless ``smooth``) and face normals.

        ``p = p0 + u (p1 - p0) + v (p2 - p0)`` with Embree's barycentrics, from the
        float64 vertices (exact on the triangle, not ``o + t d``); the vertex normals
        likewise (docs/model.md, "Interpolation"). Gathered per hit (one ``np.take`` of the three
        corners): as fast per hit as a precomputed per-triangle table, and nothing to
        build (a 1M-triangle table took 0.3-0.5 s).
        """
        corners = np.take(self.tris, prim, axis=0).ravel()
        g = np.take(self.points, corners, axis=0).reshape(-1, 3, 3)
        p0 = g[:, 0]
        p = p0 + u * (g[:, 1] - p0) + v * (g[:, 2] - p0)
        n = None
        if smooth:
            g = np.take(self.vnormals, corners, axis=0).reshape(-1, 3, 3)
            n0 = g[:, 0]
            n = n0 + u * (g[:, 1] - n0) + v * (g[:, 2] - n0)
        return p, n, np.take(self.fnormals, prim, axis=0)

    def shadow_origins(
        self, p: NDArray, prim: NDArray, u: NDArray, v: NDArray, flip: NDArray | None = None
    ) -> NDArray:
        """Shadow-ray origins of smoothly shaded hits, corrected for the shadow terminator.

        Hanika, "Hacking the Shadow Terminator", Ray Tracing Gems II, ch. 4 (2021): the
        hit ``P`` on the flat triangle is lifted to ``P' = P + sum_X w_X t_X`` with
        ``t_X = (P - X) - min(0, (P - X).n_X) n_X`` for the corners ``X`` (vertex
        normals ``n_X``, barycentric weights ``w = (1 - u - v, u, v)``): ``P`` projected
        onto each corner's tangent plane where it lies below it, blended. Since
        ``sum_X w_X (P - X) = 0`` this is ``P - sum_X w_X min(0, (P - X).n_X) n_X``,
        computed so. ``flip`` marks hits whose shading normal was turned to face the
        viewer (two-sided lighting): their corner normals are turned likewise. ``u``,
        ``v`` are ``(N,)`` or ``(N, 1)``; returns ``(N, 3)`` float64 points.
        """
        u = np.reshape(u, -1)
        v = np.reshape(v, -1)
        corners = np.take(self.tris, prim, axis=0).T  # (3, N): one contiguous row per corner
        out = p.copy()
        for k, w in enumerate((1.0 - u - v, u, v)):
            nk = np.take(self.vnormals, corners[k], axis=0)
            h = np.einsum("ij,ij->i", p - np.take(self.points, corners[k], axis=0), nk)
            if flip is None:
                np.minimum(h, 0.0, out=h)  # min(0, (P - X).n_X)
            else:  # n_X -> -n_X where flipped: min(0, -h) (-n_X) = max(0, h) n_X
                h = np.where(flip, np.maximum(h, 0.0), np.minimum(h, 0.0))
            h *= w
            out -= h[:, None] * nk
        return out


def _planar(mesh: SceneMesh, tol: float) -> bool:
    """One vertex normal for all points, and all points on one plane normal to it."""
    n = mesh.normals
    if n.shape[0] == 0:
        return True
    if np.ptp(n, axis=0).max() > 1e-9:
        return False
    return bool(np.ptp(mesh.points @ n[0]) <= tol)


#: Build Embree meshes through :func:`embree_mesh` (False: embreex's TriangleMesh).
_FAST_MESH = True
_EMBREE: Any = None


def _embree_lib() -> Any:
    """ctypes handle of the libembree4 that embreex loaded (the same instance), or None."""
    global _EMBREE
    if _EMBREE is None:
        import ctypes
        import glob

        import embreex

        libs = os.path.join(os.path.dirname(embreex.__file__), os.pardir, "embreex.libs")
        found = sorted(glob.glob(os.path.join(libs, "libembree4*.so*")))
        if not found:
            _EMBREE = False
            return None
        lib = ctypes.CDLL(found[0])
        vp, c_int, c_uint, c_size = ctypes.c_void_p, ctypes.c_int, ctypes.c_uint, ctypes.c_size_t
        lib.rtcNewGeometry.restype = vp
        lib.rtcNewGeometry.argtypes = [vp, c_int]
        lib.rtcSetNewGeometryBuffer.restype = vp
        lib.rtcSetNewGeometryBuffer.argtypes = [vp, c_int, c_uint, c_int, c_size, c_size]
        lib.rtcCommitGeometry.argtypes = [vp]
        lib.rtcAttachGeometry.argtypes = [vp, vp]
        lib.rtcAttachGeometry.restype = c_uint
        lib.rtcReleaseGeometry.argtypes = [vp]
        _EMBREE = lib
    return _EMBREE or None


def embree_mesh(scene: Any, verts: NDArray, tris: NDArray) -> bool:
    """Attach a triangle mesh to an uncommitted embreex scene with one copy per buffer.

    Embree 4's C API (``rtcNewGeometry``, ``rtcSetNewGeometryBuffer``,
    ``rtcAttachGeometry``) through ctypes, on the ``RTCScene`` and ``RTCDevice`` of
    embreex's objects (their Cython layout, ``rtcore_scene.pxd``: ``scene_i``,
    ``is_committed``, ``device``, checked here before use). The buffers hold the same
    float32 vertices and uint32 indices as ``TriangleMesh`` writes: hits are
    bit-identical (``tests/test_raytrace.py``). Returns False, having done nothing,
    where the layout or the library is not as expected (the caller falls back).
    """
    import ctypes
    import gc

    from embreex import rtcore

    lib = _embree_lib()
    if lib is None or type(scene).__basicsize__ < 40 or scene.is_committed != 0:
        return False
    base = id(scene)
    committed = ctypes.c_int.from_address(base + 24)
    scene.is_committed = 12345  # the public int must be where the layout says
    moved = committed.value == 12345
    scene.is_committed = 0
    dev_obj = ctypes.c_void_p.from_address(base + 32).value
    # The device field must be the EmbreeDevice the scene holds (found through the
    # garbage collector's view of its references: no raw pointer is followed unchecked).
    devices = [r for r in gc.get_referents(scene) if isinstance(r, rtcore.EmbreeDevice)]
    if not moved or len(devices) != 1 or dev_obj != id(devices[0]):
        return False
    rtc_scene = ctypes.c_void_p.from_address(base + 16).value
    device = ctypes.c_void_p.from_address(dev_obj + 16).value
    if not rtc_scene or not device:
        return False
    nv, nt = verts.shape[0], tris.shape[0]
    geom = lib.rtcNewGeometry(device, 0)  # RTC_GEOMETRY_TYPE_TRIANGLE
    if not geom:
        return False
    # RTC_BUFFER_TYPE_VERTEX = 1 with RTC_FORMAT_FLOAT3 = 0x9003, INDEX = 0 with UINT3 = 0x5003.
    vbuf = lib.rtcSetNewGeometryBuffer(geom, 1, 0, 0x9003, 12, nv)
    ibuf = lib.rtcSetNewGeometryBuffer(geom, 0, 0, 0x5003, 12, nt)
    if not vbuf or not ibuf:
        lib.rtcReleaseGeometry(geom)
        return False
    v_out = np.ctypeslib.as_array((ctypes.c_float * (3 * nv)).from_address(vbuf))
    i_out = np.ctypeslib.as_array((ctypes.c_uint32 * (3 * nt)).from_address(ibuf))
    v_out.reshape(nv, 3)[:] = verts  # float64 -> float32, round to nearest (as embreex)
    i_out.reshape(nt, 3)[:] = tris
    lib.rtcCommitGeometry(geom)
    lib.rtcAttachGeometry(rtc_scene, geom)
    lib.rtcReleaseGeometry(geom)  # the scene holds it
    return True
