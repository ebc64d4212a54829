"""Local shading at the hits: surface data (points, normals, texture coordinates, scalar
colours) and the colour of a point through the light kernel (docs/model.md, "The colour of
a point")."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.lights import Light
from vislight.core.materials import Material
from vislight.kernel.specification import (
    light_weights,
    sample_light_compiled,
    shade_sum,
    surface_frame,
)
from vislight.plots.scene import SceneMesh
from vislight.renderers.raytrace import options
from vislight.renderers.raytrace.options import _kernels, _numpy_form
from vislight.shadows.visibility import light_samples


class SurfaceShading:
    """Hit data and the local model at the hits (a part of :class:`Tracer`)."""

    def _hit_data(self, prim: NDArray, u: NDArray, v: NDArray, smooth: bool):
        """Hit points, shading normals (the face normals unless ``smooth``) and face
        normals on the triangles (:meth:`Geometry.hit_data`, in one compiled pass)."""
        geo = self.geometry
        if _numpy_form():
            p, n, ng = geo.hit_data(prim, u, v, smooth=smooth)
            return p, (ng.copy() if n is None else n), ng
        m = prim.shape[0]
        p, n, ng = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        kern = _kernels()
        fn = kern.mesh_hits if self._parallel is None else kern.mesh_hits_serial
        fn(prim, np.reshape(u, -1), np.reshape(v, -1), geo.tris, geo.points, geo.vnormals,
           geo.fnormals, smooth, p, n, ng)  # fmt: skip
        return p, n, ng

    def _mesh_group(self, idx: NDArray, prim, u, v, d, smooth: bool):
        """Rows ``idx`` of a wavefront's hits on one mesh: ``prim``, ``u``, ``v`` (as
        ``(M, 1)``), ``d`` and the hit data of :meth:`_hit_data`, in one compiled pass."""
        geo = self.geometry
        m = idx.shape[0]
        pr = np.empty(m, np.int64)
        us, vs = np.empty(m, np.float32), np.empty(m, np.float32)
        ds, p, n, ng = (np.empty((m, 3)) for _ in range(4))
        kern = _kernels()
        fn = kern.mesh_group if self._parallel is None else kern.mesh_group_serial
        fn(idx, prim, np.asarray(u, np.float32), np.asarray(v, np.float32),
           np.ascontiguousarray(d, np.float64), geo.tris, geo.points, geo.vnormals,
           geo.fnormals, smooth, pr, us, vs, ds, p, n, ng)  # fmt: skip
        return pr, us[:, None], vs[:, None], ds, p, n, ng

    def _tcoords(self, mesh: SceneMesh, mesh_index: int, prim, u, v) -> NDArray:
        """Texture coordinates at the hit points, interpolated as VTK's rasteriser does
        (barycentric on the triangle; perspective-correct, which on a triangle in space is
        the barycentric interpolation of the hit point)."""
        t = self.geometry.tris[prim] - self.geometry.point_offsets[mesh_index]
        tc = mesh.tcoords
        return (1.0 - u - v) * tc[t[:, 0]] + u * tc[t[:, 1]] + v * tc[t[:, 2]]

    def _colors(self, mesh: SceneMesh, mesh_index: int, prim, u, v) -> NDArray | None:
        """Scalar-mapped colours at the hit points (``None`` without scalar colouring)."""
        if mesh.point_colors is None and mesh.cell_colors is None:
            return None
        geo = self.geometry
        t = geo.tris[prim] - geo.point_offsets[mesh_index]
        b0 = 1.0 - u - v
        if getattr(mesh, "color_texture", None) is not None:  # VTK's colour texture
            return mesh.colors_at(t, u, v)[:, :3]
        if mesh.point_scalars is not None:
            sv, nan = mesh.scalars_at(t, u, v)
            with self._lut_lock:  # VTK's lookup table is not documented thread-safe
                c = mesh.map_scalars(sv)
                if nan is not None:
                    c[nan] = np.array(mesh.lookup_table.GetNanColor())[:3]
            return c
        if mesh.point_colors is not None:
            c = mesh.point_colors
            return np.clip(b0 * c[t[:, 0]] + u * c[t[:, 1]] + v * c[t[:, 2]], 0.0, 1.0)
        return mesh.cell_colors[prim - geo.tri_offsets[mesh_index]]

    def _sprites(self, points: Any, local: NDArray, o, d, p, n, primary: bool) -> tuple:
        """``(point, normal, drawn)`` of hits on sphere points drawn as VTK's sprites.

        VTK's sprite is one fragment per pixel: a ray that starts inside its sphere (a
        camera ray gone on through the sprite) meets the sphere's far side, which is
        not drawn; camera rays, and their continuations straight through translucent
        surfaces, are shaded as the sprite (:meth:`_impostor_hits`), the other rays
        (reflections) see the sphere.
        """
        c = points.centers[local]
        radius = np.broadcast_to(np.asarray(points.radius, np.float64), (points.n_points,))
        inside = np.einsum("ij,ij->i", o - c, o - c) < radius[local] ** 2
        cam = self.scene.camera
        if primary:
            along = np.ones(local.shape[0], dtype=bool)
        elif cam.parallel_projection:
            along = d @ cam.direction > 1.0 - 1e-9
        else:  # on the camera ray through the origin: still the camera's line of sight
            e = o - cam.position[None, :]
            e /= np.maximum(np.linalg.norm(e, axis=1, keepdims=True), 1e-300)
            along = np.einsum("ij,ij->i", e, d) > 1.0 - 1e-9
        pos, nrm, drawn = p.copy(), n.copy(), ~inside
        if along.any():
            sp, sn, disc = self._impostor_hits(points, local[along], o[along], d[along])
            pos[along], nrm[along] = sp, sn
            drawn[along] &= disc
        return pos, nrm, drawn

    def _impostor_hits(self, points: Any, local: NDArray, o: NDArray, d: NDArray):
        """Camera rays' hits on sphere points shaded as VTK's sphere impostor shades them.

        VTK draws a sphere point as a point sprite (``vtkOpenGLPolyDataMapper``, "Render
        points as spheres"): at the sprite coordinate ``(x, y)`` in ``[-1, 1]`` (the
        fragment's offset from the point's window position over half the point size)
        the normal in view coordinates is ``(x, y, sqrt(1 - x^2 - y^2))``, whatever the
        perspective, and the lights see the point's centre (``vertexVC``). Here
        ``(x, y)`` is the offset from the centre of the ray's point at the centre's
        depth, in units of ``P / 2`` pixels there; VTK discards the fragment where
        ``x^2 + y^2 > 1``. Returns the point shaded (the centre; the sphere's surface
        along that normal where shadows are cast, so that the sphere does not shadow
        itself), the normal and whether the ray is inside the sprite's disc.
        """
        cam = self.scene.camera
        right, up, fwd = cam.basis()
        c = points.centers[local]
        z = (c - cam.position[None, :]) @ fwd
        dz = d @ fwd
        tq = (z - (o - cam.position[None, :]) @ fwd) / np.where(dz > 1e-12, dz, 1e-12)
        q = o + tq[:, None] * d
        h = self.scene.window_size[1]
        if cam.parallel_projection:
            px = np.full(z.shape, 2.0 * cam.parallel_scale / h)
        else:
            px = 2.0 * z * np.tan(np.radians(cam.view_angle) / 2.0) / h
        half = 0.5 * float(points.point_size) * px
        x = ((q - c) @ right) / half
        y = ((q - c) @ up) / half
        len2 = x * x + y * y
        nz = np.sqrt(np.clip(1.0 - len2, 0.0, 1.0))
        n = x[:, None] * right + y[:, None] * up - nz[:, None] * fwd
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        if self.shadow_lights:
            radius = np.broadcast_to(np.asarray(points.radius, np.float64), (points.n_points,))
            pos = c + radius[local, None] * n
        else:
            pos = c
        return pos, n, len2 <= 1.0

    def _alpha(self, mesh: SceneMesh, mesh_index: int, prim, u, v) -> NDArray | None:
        """Opacity at the hit points where it varies (``None`` where it is the mesh's
        constant :attr:`~SceneMesh.opacity`): the mapped alpha per point, interpolated
        (as VTK interpolates the vertex colour's alpha), or per triangle, times the
        opacity."""
        pa = getattr(mesh, "point_alpha", None)
        ca = getattr(mesh, "cell_alpha", None)
        if pa is None and ca is None:
            return None
        geo = self.geometry
        if pa is not None and getattr(mesh, "color_texture", None) is not None:
            t = geo.tris[prim] - geo.point_offsets[mesh_index]
            a = mesh.colors_at(t, u, v)[:, 3]  # the colour texture's alpha
        elif pa is not None and mesh.point_scalars is not None:  # the lookup table's alpha
            t = geo.tris[prim] - geo.point_offsets[mesh_index]
            sv, nan = mesh.scalars_at(t, u, v)
            with self._lut_lock:
                a = mesh.map_scalars(sv, alpha=True)[:, 3]
                if nan is not None:
                    a[nan] = mesh.lookup_table.GetNanColor()[3]
        elif pa is not None:
            t = geo.tris[prim] - geo.point_offsets[mesh_index]
            b0 = 1.0 - u - v
            a = (b0 * pa[t[:, 0], None] + u * pa[t[:, 1], None] + v * pa[t[:, 2], None])[:, 0]
        else:
            a = ca[prim - geo.tri_offsets[mesh_index]]
        return np.clip(a, 0.0, 1.0) * float(mesh.opacity)

    def _local(
        self,
        p,
        n,
        ng,
        d,
        lights,
        material,
        colors,
        primary,
        counts,
        bary=None,
        two_sided=None,
        front=None,
    ) -> NDArray:
        """The local colour at hit points, with shadow visibility ``V``.

        docs/model.md, "The colour of a point", through the light kernel
        (:func:`vislight.kernel.specification.shade_sum`: one compiled pass over the hits, the
        formulas of :func:`vislight.shade_terms`, which the tests hold this to). The
        viewer: the eye (or the view direction) for primary rays, as in the reference;
        the ray's own origin (``v = -d``) for secondary rays. The shadow rays need ``l``,
        ``d`` and where each shadow-casting light reaches a front face: the kernel's
        :func:`~vislight.kernel.specification.sample_light_compiled`, in the same frame.
        ``bary``: ``(prim, u, v)`` of smoothly shaded hits, for the shadow terminator
        correction of :meth:`Geometry.shadow_origins` (``None``: flat shading).
        ``two_sided``: overrides the lighting's (``False`` for VTK's sphere sprites, whose
        normal is never turned: a point's fragments are all front-facing). ``front``: where
        each hit's triangle faces its ray (``d.n_g < 0``, the winding's normal: GL's
        ``gl_FrontFacing``), the light kernel's ``front_facing``; two-sided lighting turns
        ``n`` on the other faces, as VTK does (``None``: where ``n.v < 0``).
        """
        lighting = self.lighting
        two = bool(lighting.two_sided if two_sided is None else two_sided)
        cam = self.scene.camera
        eye = views = None
        if not primary:
            views = -d
        elif cam.parallel_projection:
            views = -(cam.direction / np.linalg.norm(cam.direction))
        else:
            eye = cam.position
        vis = None
        casting = [i for i, x in enumerate(lights) if i in self.shadow_set]
        compiled = (
            casting and not _numpy_form() and all(light_samples(lights[i]) == 1 for i in casting)
        )
        if compiled:
            vis = self._visibility_compiled(
                p, n, ng, lights, casting, eye, views, bary, counts, two_sided=two, front=front
            )
        elif casting:
            nu, vu, flip = surface_frame(
                p, n, eye=eye, views=views, two_sided=two, front_facing=front
            )
            geom = []
            for i in casting:
                s = sample_light_compiled(lights[i], p, nu, vu, parallel=self._parallel)
                dist = None if s.distant else s.distance  # the sample says
                geom.append((i, lights[i], s.l, dist, s.n_dot_l, s.front, True, s.reach))
            found = dict(
                zip(casting, self._visibility(p, ng, geom, counts, bary, flip), strict=True)
            )
            # V per non-ambient light; a light's shadow_strength s: 1 - s (1 - V).
            vis = [
                None if found.get(i) is None else light.shadow_factor(found[i])
                for i, light in enumerate(lights)
                if light.kind != "ambient"
            ]
        if colors is not None:  # scalar colours replace the colour, coefficients kept
            tint = colors
            amb = np.full(3, material.ambient_coefficient)
            dif = np.full(3, material.diffuse_coefficient)
        else:
            tint, amb, dif = None, material.ambient, material.diffuse
        occluding = [
            x for x in lights if x.kind == "ambient" and x.occlusion and x.matrix[0].any()
        ]
        occluded = 0.0
        if occluding:  # docs/model.md, "Ambient occlusion": R_a L_a A(p) per such light
            ra = amb if tint is None else amb * tint
            for light in occluding:
                a = self._occlusion(p, n, ng, light, eye, views, bary, front)
                occluded = occluded + (ra * light.matrix[0]) * a[:, None]
            lights = [x for x in lights if all(x is not o for o in occluding)]
            if not lights:
                return np.broadcast_to(occluded, p.shape).copy()
        return occluded + shade_sum(
            p, n, lights, ambient=amb, diffuse=dif, specular=material.specular,
            shininess=material.shininess, tint=tint, eye=eye, views=views,
            model=lighting.model, blinn_scale=lighting.blinn_scale,
            two_sided=two, front_facing=front, visibility=vis, parallel=self._parallel,
            compiled_form=True,
        )  # fmt: skip

    def _occlusion(self, p, n, ng, light, eye, views, bary, front=None) -> NDArray:
        """``A`` of an occluding ambient light at the hits (docs/model.md, "Ambient
        occlusion"): the hemisphere of the shading normal (turned to the viewer when
        two-sided), rays from the shadow rays' origin (Hanika's point on smooth curved
        meshes), :func:`vislight.shadows.occlusion.occlusion_at_points`."""
        from vislight.shadows.occlusion import occlusion_at_points

        nu, _, flip = surface_frame(
            p, n, eye=eye, views=views, two_sided=self.lighting.two_sided, front_facing=front
        )
        origins = p
        if bary is not None and options.TERMINATOR:
            origins = self.geometry.shadow_origins(p, bary[0], bary[1], bary[2], flip)
        return occlusion_at_points(
            self.geometry, p, nu, ng, origins, light.occlusion_distance, light.samples
        )


def _primitive_colors(obj: Any, local: NDArray, along: NDArray | None) -> NDArray | None:
    """Scalar colours of spheres or discs (per point) or tubes (per vertex, linear along
    each segment), ``None`` without scalar colouring."""
    if obj.colors is None:
        return None
    if along is None:
        return obj.colors[local]
    seg = obj.segments[local]
    a = along[:, None]
    return (1.0 - a) * obj.colors[seg[:, 0]] + a * obj.colors[seg[:, 1]]


def _primitive_alpha(obj: Any, local: NDArray) -> NDArray | None:
    """Opacity per hit of spheres or discs with an opacity per point
    (:attr:`~vislight.plots.scene.ScenePoints.alphas`, times the actor's opacity);
    ``None`` where it is the constant :attr:`opacity`."""
    alphas = getattr(obj, "alphas", None)
    if alphas is None:
        return None
    return np.clip(alphas[local], 0.0, 1.0) * float(obj.opacity)


def specular_per_view(
    points: NDArray,
    normals: NDArray,
    views: NDArray,
    lights: Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    visibility: Sequence[NDArray | None] | None = None,
) -> NDArray[np.float64]:
    """The specular terms summed over lights, with one view vector per point.

    The terms of docs/model.md, "The colour of a point".

    :func:`vislight.shade` takes one eye; a secondary ray's viewer is its own
    origin (``v = -d``). This evaluates the same formulas (``S`` for Phong or
    Blinn-Phong, ``f_att``, ``f_spot``, ``S = 0`` where ``n.l <= 0``) with
    ``views`` given per point; ``tests/test_raytrace.py`` holds it to
    :func:`vislight.shade_terms` where the views share one eye.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import PointLight, Material
    >>> from vislight.renderers.raytrace import specular_per_view
    >>> p, n = np.zeros((1, 3)), np.array([[0.0, 0, 1]])
    >>> specular_per_view(p, n, n, [PointLight((0, 0, 5))], Material()).round(3).tolist()
    [[0.3, 0.3, 0.3]]
    """
    kept = [x for x in lights if x.kind != "ambient"]
    vis = None
    if visibility is not None:
        vis = [
            None if v is None else light.shadow_factor(v)
            for light, v in zip(lights, visibility, strict=True)
            if light.kind != "ambient"
        ]
    _, ws = light_weights(
        points, normals, kept, views=views, shininess=material.shininess, model=model,
        blinn_scale=blinn_scale, visibility=vis,
    )  # fmt: skip
    ls = np.array([x.matrix[2] for x in kept]).reshape(-1, 3)
    return ws @ (material.specular * ls)
