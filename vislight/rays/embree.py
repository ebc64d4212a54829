"""The Embree adapter: every mesh of a scene merged into one Embree geometry.

Intel Embree 4 through its C API (:mod:`.rtc`), with one acceleration structure built
per render (``docs/raytrace.md``). :class:`Geometry` holds the merged triangles and
their per-element attributes, intersects rays (on every core), and
gathers hit points and normals.
"""

from __future__ import annotations

import collections
import copy
import hashlib
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.plots.scene import SceneMesh

__all__ = ["EPS_REL", "Geometry", "shared_geometry"]

#: Offsets off a surface, relative to the scene's bounding-box diagonal (docs/model.md,
#: "Self-intersection"). float32 coordinates centred on the scene resolve ~6e-8 of
#: the extent; 1e-5 keeps two orders of magnitude above that.
EPS_REL = 1e-5


class Geometry:
    """A scene's objects in one Embree scene, plus per-element attributes.

    Triangles of every mesh are merged into one triangle geometry; points drawn as
    spheres are Embree's ``SPHERE_POINT`` geometry, plain points its ``ORIENTED_DISC_POINT``
    facing the camera (``disc_normals``), tubes its ``ROUND_LINEAR_CURVE`` (cylinders
    with round joints). Every element has one global index: triangles first, then each
    primitive geometry in turn (:meth:`intersect` returns it as ``primID``), and
    ``mesh_of_tri`` maps it to its object: ``meshes`` lists the triangle meshes first,
    then the :class:`~vislight.plots.scene.ScenePoints` and
    :class:`~vislight.plots.scene.SceneTubes`
    (``kinds`` says which).
    """

    def __init__(
        self,
        meshes: Sequence[SceneMesh],
        points: Sequence[Any] = (),
        tubes: Sequence[Any] = (),
        disc_normals: Sequence[NDArray] | None = None,
    ) -> None:
        meshes = list(meshes)
        self.n_meshes = len(meshes)
        spheres = [p for p in points if p.spheres]
        discs = [p for p in points if not p.spheres]
        if disc_normals is None:
            normals = [np.tile([0.0, 0.0, 1.0], (p.n_points, 1)) for p in discs]
        else:
            normals = [n for p, n in zip(points, disc_normals, strict=True) if not p.spheres]
        self.meshes: list[Any] = meshes + spheres + discs + list(tubes)
        self.kinds = (
            ["mesh"] * len(meshes)
            + ["sphere"] * len(spheres)
            + ["disc"] * len(discs)
            + ["tube"] * len(tubes)
        )
        offsets = np.cumsum([0] + [m.points.shape[0] for m in meshes])
        tri_offsets = np.cumsum([0] + [m.n_triangles for m in meshes])
        self.tri_offsets = tri_offsets
        self.point_offsets = offsets
        self.points = np.concatenate([m.points for m in meshes]) if meshes else np.zeros((0, 3))
        self.tris = np.empty((int(tri_offsets[-1]), 3), np.int64)
        for m, o, a, b in zip(meshes, offsets, tri_offsets, tri_offsets[1:], strict=False):
            self.tris[a:b] = m.triangles
            if o:
                self.tris[a:b] += o
        self.vnormals = np.concatenate([m.normals for m in meshes]) if meshes else np.zeros((0, 3))
        self.fnormals = (
            np.concatenate([m.face_normals for m in meshes]) if meshes else np.zeros((0, 3))
        )
        # Primitive elements: centres (segment ends), radii, normals of discs.
        sc = [p.centers for p in spheres + discs]
        self.prim_center = np.concatenate(sc) if sc else np.zeros((0, 3))
        self.prim_radius = np.concatenate(
            [np.full(p.n_points, p.radius) for p in spheres + discs] or [np.zeros(0)]
        )
        n_sph = sum(p.n_points for p in spheres)
        self.disc_normal = np.concatenate(normals) if normals else np.zeros((0, 3))
        self.seg_a = np.concatenate(
            [t.points[t.segments[:, 0]] for t in tubes] or [np.zeros((0, 3))]
        )
        self.seg_b = np.concatenate(
            [t.points[t.segments[:, 1]] for t in tubes] or [np.zeros((0, 3))]
        )
        self.seg_radius = np.concatenate(
            [np.full(t.n_segments, t.radius) for t in tubes] or [np.zeros(0)]
        )
        counts = (
            [m.n_triangles for m in meshes]
            + [p.n_points for p in spheres + discs]
            + [t.n_segments for t in tubes]
        )
        self.mesh_of_tri = np.repeat(np.arange(len(self.meshes)), counts)
        #: First global element index of each object.
        self.first = np.cumsum([0] + counts)[:-1]
        n_tri = int(self.tris.shape[0])
        self.n_spheres = n_sph
        lo, hi = _bounds(self)
        self.center = (lo + hi) / 2.0
        self.diagonal = max(float(np.linalg.norm(hi - lo)), 1e-12)
        self.eps = EPS_REL * self.diagonal
        #: Per mesh: can the terminator correction move a point? Not on a plane whose
        #: vertex normals all equal its normal (a floor): ``(P - X).n_X = 0`` there.
        self.curved = [not m.flat and not _planar(m, self.eps) for m in meshes] + [False] * (
            len(self.meshes) - len(meshes)
        )
        from vislight.rays import rtc  # numba and Embree load on the first geometry, not on import

        self.scene = rtc.RtcScene()
        base: list[int] = []  # global index of element 0 of each Embree geometry, by geomID
        #: Per object: whether it hides lights (``casts_shadows=False``: shadow rays pass
        #: through it, :data:`.rtc.MASK_SEEN`); each run of objects that agree is one
        #: Embree geometry.
        self.casts = np.array([bool(getattr(m, "casts_shadows", True)) for m in self.meshes])
        casts = self.casts
        if n_tri:
            # Embree's own buffers, filled with one copy (and float32 cast) each.
            for a, b in _runs(casts[: len(meshes)]):
                p0, p1 = int(offsets[a]), int(offsets[b])
                t0, t1 = int(tri_offsets[a]), int(tri_offsets[b])
                if t1 > t0:
                    self.scene.add_triangles(self.points[p0:p1] - self.center,
                                             self.tris[t0:t1] - p0,
                                             casts_shadows=bool(casts[a]))  # fmt: skip
                    base.append(t0)
        start = n_tri
        n_prim = self.prim_center.shape[0]
        kinds = (
            (rtc.SPHERE_POINT, 0, n_sph, spheres, len(meshes)),
            (rtc.ORIENTED_DISC_POINT, n_sph, n_prim, discs, len(meshes) + len(spheres)),
        )
        for kind, lo_k, hi_k, objs, first_obj in kinds:
            if hi_k <= lo_k:
                continue
            ends = np.cumsum([0] + [p.n_points for p in objs]) + lo_k
            for a, b in _runs(casts[first_obj : first_obj + len(objs)]):
                lo_i, hi_i = int(ends[a]), int(ends[b])
                if hi_i <= lo_i:
                    continue
                xyzr = np.column_stack(
                    [self.prim_center[lo_i:hi_i] - self.center, self.prim_radius[lo_i:hi_i]]
                )
                normal = (
                    self.disc_normal[lo_i - n_sph : hi_i - n_sph]
                    if kind == rtc.ORIENTED_DISC_POINT
                    else None
                )
                self.scene.add_points(kind, xyzr, normal, casts_shadows=bool(casts[first_obj + a]))
                base.append(start + lo_i - lo_k)
            start += hi_k - lo_k
        if self.seg_a.shape[0]:
            first_obj = len(self.meshes) - len(tubes)
            ends = np.cumsum([0] + [t.n_segments for t in tubes])
            for a, b in _runs(casts[first_obj:]):
                s0, s1 = int(ends[a]), int(ends[b])
                k = s1 - s0
                if k <= 0:
                    continue
                xyzr = np.empty((2 * k, 4))
                xyzr[0::2, :3] = self.seg_a[s0:s1] - self.center
                xyzr[1::2, :3] = self.seg_b[s0:s1] - self.center
                xyzr[0::2, 3] = xyzr[1::2, 3] = self.seg_radius[s0:s1]
                self.scene.add_curves(xyzr, np.arange(0, 2 * k, 2),
                                      casts_shadows=bool(casts[first_obj + a]))  # fmt: skip
                base.append(start + s0)
        self.geom_base = np.array(base + [0], dtype=np.int64)
        self.n_primitives = n_prim + int(self.seg_a.shape[0])
        self.scene.commit()  # the BVH, built now on this thread (Embree's own threads)

    def intersect(self, o: NDArray, d: NDArray, *, coherent: bool = False) -> dict[str, NDArray]:
        """Nearest hits of world rays ``o + t d``: ``primID`` (-1 on a miss), ``geomID``,
        barycentric ``u``, ``v``, ``tfar`` (every core, :mod:`.rtc`).

        ``primID`` is the global element index (triangles, then primitives).
        """
        from vislight.rays import rtc

        o32 = np.ascontiguousarray(o - self.center, dtype=np.float32)
        hits = rtc.nearest(self.scene, o32, d, np.inf, geom_base=self.geom_base,
                           coherent=coherent)  # fmt: skip
        return {"primID": hits.prim, "geomID": hits.geom, "u": hits.u, "v": hits.v,
                "tfar": hits.tfar}  # fmt: skip

    def occluded(self, o32: NDArray, d32: NDArray, t32: NDArray) -> NDArray[np.bool_]:
        """Whether each segment ``o32 + t d32``, ``0 <= t <= t32``, meets an element.

        ``o32`` in Embree's frame (world minus :attr:`center`), like the rays the kernels
        make; on every core (:func:`.rtc.occluded`).
        """
        from vislight.rays import rtc

        return rtc.occluded(self.scene, o32, d32, t32)

    def nearest32(self, o32: NDArray, d32: NDArray, t32: NDArray, *, coherent: bool = False):
        """:func:`.rtc.nearest` of rays in Embree's frame (global ``prim``)."""
        from vislight.rays import rtc

        return rtc.nearest(self.scene, o32, d32, t32, geom_base=self.geom_base,
                           coherent=coherent)  # fmt: skip

    def primitive_hits(self, mi: int, elem: NDArray, o: NDArray, d: NDArray, t: NDArray):
        """Hit points, normals and face normals on the spheres, discs or tubes of object ``mi``.

        From ``p = o + t d`` in float64, moved onto the exact surface: a sphere's
        ``c + r (p - c) / |p - c|`` with normal ``(p - c) / |p - c|``; a disc's plane
        (normal: the disc's, facing the camera); a tube's ``q + r (p - q) / |p - q|``
        with ``q`` the nearest point of its axis segment (normal ``(p - q) / |p - q|``).
        Returns ``(p, n, n, u)`` with ``u`` the position along a tube's segment
        (``None`` otherwise).
        """
        p = o + t[:, None] * d
        kind = self.kinds[mi]
        if kind == "tube":
            k = elem - self.n_tris_total - self.prim_center.shape[0]
            a, b = self.seg_a[k], self.seg_b[k]
            ab = b - a
            ab2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
            s = np.einsum("ij,ij->i", p - a, ab) / ab2
            s = np.clip(s, 0.0, 1.0)
            q = a + s[:, None] * ab
            n = _unit_rows(p - q, fallback=-d)
            return q + self.seg_radius[k, None] * n, n, n, s
        k = elem - self.n_tris_total
        c = self.prim_center[k]
        if kind == "sphere":
            n = _unit_rows(p - c, fallback=-d)
            return c + self.prim_radius[k, None] * n, n, n, None
        n = self.disc_normal[k - self.n_spheres]
        p = p - np.einsum("ij,ij->i", p - c, n)[:, None] * n
        return p, n, n, None

    @property
    def n_tris_total(self) -> int:
        """Number of triangles (the first global element index of the primitives)."""
        return int(self.tris.shape[0])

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


def _runs(flags: NDArray) -> list[tuple[int, int]]:
    """The runs ``[a, b)`` of consecutive equal ``flags`` (one for all when they agree)."""
    n = len(flags)
    if n == 0:
        return []
    cuts = [0] + [i for i in range(1, n) if flags[i] != flags[i - 1]] + [n]
    return list(zip(cuts[:-1], cuts[1:], strict=True))


def _unit_rows(v: NDArray, fallback: NDArray) -> NDArray:
    """Rows normalised; a zero row takes the ``fallback`` row."""
    n = np.sqrt(np.einsum("ij,ij->i", v, v))
    out = np.where((n > 0)[:, None], v / np.where(n > 0, n, 1.0)[:, None], fallback)
    return out


def _bounds(geo: Geometry) -> tuple[NDArray, NDArray]:
    """Lower and upper corner of every element of ``geo``."""
    lo, hi = [], []
    if geo.points.shape[0]:
        lo.append(_columns(np.min, geo.points))
        hi.append(_columns(np.max, geo.points))
    if geo.prim_center.shape[0]:
        lo.append(_columns(np.min, geo.prim_center - geo.prim_radius[:, None]))
        hi.append(_columns(np.max, geo.prim_center + geo.prim_radius[:, None]))
    for e in (geo.seg_a, geo.seg_b):
        if e.shape[0]:
            lo.append(_columns(np.min, e - geo.seg_radius[:, None]))
            hi.append(_columns(np.max, e + geo.seg_radius[:, None]))
    return np.min(lo, axis=0), np.max(hi, axis=0)


def _columns(reduce: Any, a: NDArray) -> NDArray:
    """``reduce(a, axis=0)`` of an ``(N, 3)`` array, column by column: the same values,
    several times faster than numpy's reduction across rows of 3 (159k rows: 0.5 ms,
    not 3.2 ms)."""
    return np.array([reduce(a[:, k]) for k in range(a.shape[1])])


#: Geometries kept by :func:`shared_geometry` (``None``: off, every tracer builds its own).
#: On by default: a second frame of the same triangles (only the camera, the lights or
#: the materials changed, or a sweep's next figure) reuses the first frame's BVH.
GEOMETRY_CACHE: collections.OrderedDict | None = collections.OrderedDict()
#: How many geometries :data:`GEOMETRY_CACHE` keeps (least recently used dropped).
GEOMETRY_CACHE_SIZE = 2
_CACHE_LOCK = threading.Lock()


def shared_geometry(
    meshes: Sequence[SceneMesh],
    points: Sequence[Any] = (),
    tubes: Sequence[Any] = (),
    disc_normals: Sequence[NDArray] | None = None,
) -> Geometry:
    """:class:`Geometry` of a scene, reused from :data:`GEOMETRY_CACHE` when it is on.

    Only triangle meshes are kept (points and tubes are built each time: camera-facing
    discs depend on the camera). A cached geometry is found by a cheap key
    (:func:`_geometry_key`) and reused only where its arrays hold the same bits as the
    meshes' points, triangles, vertex and face normals, with the same flat shading and
    shadow casting (:func:`_built_from`); a reused geometry is a shallow copy holding the
    new ``meshes`` (their materials and colours).
    """
    if GEOMETRY_CACHE is None or points or tubes:
        return Geometry(meshes, points, tubes, disc_normals=disc_normals)
    key = _geometry_key(meshes)
    cache = GEOMETRY_CACHE
    with _CACHE_LOCK:
        geo = cache.get(key)
        if geo is not None:
            cache.move_to_end(key)
    if geo is None or not _built_from(geo, meshes):
        geo = Geometry(meshes)
        with _CACHE_LOCK:
            cache[key] = geo
            cache.move_to_end(key)
            while len(cache) > GEOMETRY_CACHE_SIZE:
                cache.popitem(last=False)
        return geo
    out = copy.copy(geo)
    out.meshes = list(meshes)  # a mesh-only geometry: its meshes are all it holds
    return out


#: Values of each array sampled for :func:`_geometry_key` (at most; evenly spaced).
_KEY_SAMPLES = 256


def _geometry_arrays(m: SceneMesh) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    return (m.points, m.triangles, m.normals, m.face_normals)


def _geometry_key(meshes: Sequence[SceneMesh]) -> str:
    """A digest of what a mesh-only :class:`Geometry` is built from that is cheap to take:
    each array's dtype and shape and a few hundred of its values, the flat shading and
    the shadow casting of every mesh. Geometries that differ elsewhere share a key;
    :func:`_built_from` tells them apart."""
    h = hashlib.blake2b(digest_size=20)
    for m in meshes:
        for a in _geometry_arrays(m):
            arr = np.asarray(a)
            h.update(f"{arr.dtype.str}{arr.shape}".encode())
            flat = arr.reshape(-1)
            step = max(1, flat.size // _KEY_SAMPLES)
            h.update(np.ascontiguousarray(flat[::step]))
        h.update(b"flat" if m.flat else b"smooth")
        h.update(b"casts" if getattr(m, "casts_shadows", True) else b"passes")
    return h.hexdigest()


def _same_bits(a: NDArray, b: NDArray) -> bool:
    """``a`` and ``b`` hold the same values bit for bit (-0.0 is not 0.0, NaN is NaN)."""
    a = np.asarray(a)
    b = np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" and a.dtype.itemsize in (4, 8):
        as_int = np.dtype(f"u{a.dtype.itemsize}")
        return bool(
            np.array_equal(
                np.ascontiguousarray(a).view(as_int), np.ascontiguousarray(b).view(as_int)
            )
        )
    return bool(np.array_equal(a, b))


def _built_from(geo: Geometry, meshes: Sequence[SceneMesh]) -> bool:
    """Whether ``geo`` (mesh-only) is what :class:`Geometry` would build of ``meshes``: as
    many meshes, each one's points, triangles, vertex and face normals
    the same bits as the parts of ``geo``'s joined arrays, the same flat shading and
    shadow casting. A comparison of the arrays, not a digest of them: several times
    cheaper than hashing every byte (a 318k-triangle scene: 2 ms against 21-31 ms), and
    exact; none at all for a mesh whose arrays are the read-only ones ``geo`` was built
    from (a surface reused by :data:`vislight.plots.scene.SURFACE_CACHE`)."""
    old = geo.meshes
    if len(old) != len(meshes) or geo.n_meshes != len(meshes):
        return False
    po, to = geo.point_offsets, geo.tri_offsets
    for i, m in enumerate(meshes):
        was = old[i]
        if bool(m.flat) != bool(was.flat):
            return False
        if getattr(m, "casts_shadows", True) != getattr(was, "casts_shadows", True):
            return False
        p0, p1, t0, t1 = int(po[i]), int(po[i + 1]), int(to[i]), int(to[i + 1])
        if all(
            a is b and isinstance(a, np.ndarray) and not a.flags.writeable
            for a, b in zip(_geometry_arrays(m), _geometry_arrays(was), strict=True)
        ):
            continue  # the very read-only arrays it was built from (SURFACE_CACHE)
        tris = np.asarray(m.triangles)
        held = geo.tris[t0:t1] if p0 == 0 else geo.tris[t0:t1] - p0
        if tris.shape != held.shape or not np.array_equal(held, tris):
            return False
        if not (
            _same_bits(geo.points[p0:p1], m.points)
            and _same_bits(geo.vnormals[p0:p1], m.normals)
            and _same_bits(geo.fnormals[t0:t1], m.face_normals)
        ):
            return False
    return True


def _planar(mesh: SceneMesh, tol: float) -> bool:
    """One vertex normal for all points, and all points on one plane normal to it."""
    n = mesh.normals
    if n.shape[0] == 0:
        return True
    if (_columns(np.max, n) - _columns(np.min, n)).max() > 1e-9:
        return False
    return bool(np.ptp(mesh.points @ n[0]) <= tol)
