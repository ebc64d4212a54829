"""The ``"shader"`` backend against the numpy reference, pixel by pixel.

A flat quad is rendered; from the camera's matrices the exact world point
under each pixel centre follows (ray-plane intersection), where
:func:`vislight.shade` gives the exact colour. VTK writes linear values (no
sRGB), so the screenshot compares directly: the 99th percentile of the error
must be within 2/255.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from scipy import ndimage
from vtkmodules.util import vtkConstants
from vtkmodules.util.misc import calldata_type

import vislight as vl
from vislight.renderers import glsl
from vislight.renderers.shader import ShaderHandle

W, H = 160, 120
TOL = 2.0 / 255.0
HALF = 2.0  # the quad spans [-HALF, HALF]^2 in the plane z = 0

MAT = vl.Material(ambient=0.2, diffuse=0.6, specular=0.5, shininess=20, color=(1.0, 0.6, 0.3))
CAMERA = [(1.0, -2.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def quad(normals: str = "up") -> pv.PolyData:
    """Two counter-clockwise triangles (0,1,2) and (0,2,3) facing +z."""
    pts = np.array([[-HALF, -HALF, 0], [HALF, -HALF, 0], [HALF, HALF, 0], [-HALF, HALF, 0]], float)
    mesh = pv.PolyData(pts, faces=[3, 0, 1, 2, 3, 0, 2, 3])
    if normals == "up":
        mesh.point_data.active_normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    elif normals == "zero":
        mesh.point_data.active_normals = np.zeros((4, 3))
    return mesh


def plotter(shape=(1, 1), size=(W, H)) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=size, shape=shape, border=False)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    return pl


def snap(pl: pv.Plotter) -> np.ndarray:
    pl.render()
    return pl.screenshot(return_img=True)[..., :3].astype(float) / 255.0


def show(pl: pv.Plotter) -> np.ndarray:
    pl.show(auto_close=False)
    return snap(pl)


def _matrix(m) -> np.ndarray:
    return np.array([[m.GetElement(r, c) for c in range(4)] for r in range(4)])


def pixel_points(pl: pv.Plotter, renderer=None):
    """World points on the plane z = 0 under each pixel centre, and the inside mask.

    Returns ``points (h, w, 3)`` and ``mask (h, w)`` for the renderer's viewport,
    rows from the top as in a screenshot.
    """
    ren = renderer or pl.renderer
    win_w, win_h = pl.ren_win.GetSize()
    x0, y0, x1, y1 = ren.GetViewport()
    px0, px1 = round(x0 * win_w), round(x1 * win_w)
    py0, py1 = round(y0 * win_h), round(y1 * win_h)
    w, h = px1 - px0, py1 - py0
    cam = ren.GetActiveCamera()
    inv = np.linalg.inv(_matrix(cam.GetCompositeProjectionTransformMatrix(w / h, -1, 1)))
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    x = 2.0 * (i + 0.5) / w - 1.0
    y = 2.0 * ((h - 1 - j) + 0.5) / h - 1.0
    ends = []
    for z in (-1.0, 1.0):
        ndc = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], -1)
        world = ndc @ inv.T
        ends.append(world[..., :3] / world[..., 3:])
    near, far = ends
    d = far - near
    t = -near[..., 2] / d[..., 2]
    pts = near + t[..., None] * d
    inside = (np.abs(pts[..., 0]) < HALF) & (np.abs(pts[..., 1]) < HALF) & (t > 0)
    mask = ndimage.binary_erosion(inside, iterations=2)  # away from the edges
    rows = slice(win_h - py1, win_h - py0)
    cols = slice(px0, px1)
    return pts, mask, (rows, cols)


def reference(pl, lighting, material, normal=(0.0, 0.0, 1.0), renderer=None, colors=None):
    pts, mask, region = pixel_points(pl, renderer)
    cam = (renderer or pl.renderer).GetActiveCamera()
    flat = pts[mask]
    normals = np.tile(normal, (len(flat), 1))
    kw = {}
    if cam.GetParallelProjection():
        kw["view_direction"] = np.subtract(cam.GetFocalPoint(), cam.GetPosition())
    if colors is not None:
        kw["colors"] = np.tile(colors, (len(flat), 1))
    ref = vl.shade(
        flat, normals, cam.GetPosition(), lighting.lights, material,
        model=lighting.model, blinn_scale=lighting.blinn_scale,
        two_sided=lighting.two_sided, **kw,
    )  # fmt: skip
    return np.clip(ref, 0.0, 1.0), mask, region


def check(img, ref, mask, region=None, tol=TOL):
    if region is not None:
        img = img[region]
    err = np.abs(img[mask] - ref)
    assert mask.sum() > 500, "the quad must cover a good part of the frame"
    assert np.percentile(err, 99) <= tol, (np.percentile(err, 99) * 255, err.max() * 255)
    return err


def scene(lighting, material=MAT, mesh=None, camera=CAMERA, parallel=False):
    pl = plotter()
    actor = pl.add_mesh(quad() if mesh is None else mesh, color="white")
    vl.set_material(actor, material)
    pl.camera_position = camera
    if parallel:
        pl.camera.parallel_projection = True
        pl.camera.parallel_scale = 3.0
    handle = lighting.apply(pl, backend="shader")
    return pl, actor, handle


class Programs:
    """Records the shader program each draw of an actor uses (UpdateShaderEvent)."""

    def __init__(self, actor):
        self.programs = []
        mapper = actor.GetMapper()
        inner = mapper.GetPolyDataMapper() if mapper.IsA("vtkDataSetMapper") else mapper

        @calldata_type(vtkConstants.VTK_OBJECT)
        def on_update(_caller, _event, program):
            self.programs.append(program)

        inner.AddObserver("UpdateShaderEvent", on_update)

    @property
    def fragment(self) -> str:
        return self.programs[-1].GetFragmentShader().GetSource()

    @property
    def vertex(self) -> str:
        return self.programs[-1].GetVertexShader().GetSource()


# --- per pixel against the reference ---------------------------------------


def test_phong_point_light_matches_reference():
    lighting = vl.Lighting(
        [vl.AmbientLight(0.15), vl.PointLight((1.0, 1.0, 2.0), attenuation=(0.5, 0.1, 0.05))]
    )
    pl, _, _ = scene(lighting)
    ref, mask, _ = reference(pl, lighting, MAT)
    err = check(show(pl), ref, mask)
    assert ref.max() - ref.min() > 0.3  # a scene with contrast, highlight included
    assert err.mean() < 1.0 / 255
    pl.close()


def test_blinn_phong_spot_4alpha_matches_reference():
    spot = vl.SpotLight(
        (0.5, -0.5, 3.0), (-0.1, 0.1, -1.0), cutoff=35, exponent=6, color=(1.0, 0.9, 0.8),
        ambient=0.05, attenuation=(1.0, 0.05, 0.0),
    )  # fmt: skip
    lighting = vl.Lighting([vl.AmbientLight(0.1), spot], model="blinn-phong", blinn_scale=4.0)
    pl, _, _ = scene(lighting)
    ref, mask, _ = reference(pl, lighting, MAT)
    img = show(pl)
    check(img, ref, mask)
    # the cone edge is in the picture: some pixels lit, some only ambient
    assert (ref[:, 1] < 0.06).sum() > 100 and (ref[:, 1] > 0.3).sum() > 100
    pl.close()


def test_distant_light_parallel_projection_matches_reference():
    lighting = vl.Lighting(
        [vl.DistantLight((0.3, 0.5, -1.0), color=(0.9, 0.9, 1.0)), vl.AmbientLight(0.1)]
    )
    material = MAT.replace(shininess=5.0)
    pl, _, _ = scene(lighting, material, parallel=True)
    ref, mask, _ = reference(pl, lighting, material)
    check(show(pl), ref, mask)
    # positional lights and Blinn-Phong under the parallel projection: v is constant
    lighting.lights = [vl.SpotLight((0.5, 0.0, 2.0), cutoff=50, attenuation=(0.5, 0.2, 0.0))]
    lighting.model = "blinn-phong"
    ref, mask, _ = reference(pl, lighting, material)
    check(snap(pl), ref, mask)
    pl.close()


def gouraud_reference(pl, lighting, material, mesh, colors=None):
    """The model at the quad's 4 vertices, interpolated barycentrically at the exact
    world point under each pixel (what perspective-correct interpolation computes)."""
    cam = pl.camera
    verts = vl.shade(
        mesh.points, mesh.point_data.active_normals, cam.position, lighting.lights, material,
        model=lighting.model, blinn_scale=lighting.blinn_scale, two_sided=lighting.two_sided,
        colors=None if colors is None else np.tile(colors, (4, 1)),
    )  # fmt: skip
    pts, mask, _ = pixel_points(pl)
    p = pts[mask]
    x, y = (p[:, 0] + HALF) / (2 * HALF), (p[:, 1] + HALF) / (2 * HALF)  # in [0, 1]^2
    lower = x >= y  # triangle (0, 1, 2) below the diagonal from vertex 0 to vertex 2
    w0 = np.where(lower, 1 - x, 1 - y)
    w1 = np.where(lower, x - y, 0.0)
    w3 = np.where(lower, 0.0, y - x)
    w2 = 1 - w0 - w1 - w3
    ref = w0[:, None] * verts[0] + w1[:, None] * verts[1] + w2[:, None] * verts[2]
    ref += w3[:, None] * verts[3]
    return np.clip(ref, 0, 1), mask


def test_gouraud_interpolates_vertex_colours():
    light = vl.PointLight((0.5, 0.8, 1.2), attenuation=(0.2, 0.0, 0.3))
    lighting = vl.Lighting([vl.AmbientLight(0.1), light], interpolation="gouraud")
    mesh = quad()
    pl, _, _ = scene(lighting, mesh=mesh)
    img = show(pl)
    ref, mask = gouraud_reference(pl, lighting, MAT, mesh)
    check(img, ref, mask)
    # and it is not Phong: per-pixel evaluation differs visibly here
    phong, _, _ = reference(pl, lighting, MAT)
    assert np.abs(phong - ref).max() > 0.05
    # Blinn-Phong, seen and lit from below: two-sided Gouraud uses the back face's terms
    lighting.model = "blinn-phong"
    pl.camera_position = [(1.0, -2.0, -5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
    lighting.set_light(1, light.replace(position=(0.5, 0.8, -1.2)))
    ref, mask = gouraud_reference(pl, lighting, MAT, mesh)
    assert ref.max() > 5 * (MAT.ambient * 0.1).max()  # lit, not only ambient
    check(snap(pl), ref, mask)
    pl.close()


def test_camera_move_and_light_move_rerender_without_recompiling():
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((1.0, 0.0, 2.0))])
    pl, actor, _ = scene(lighting)
    show(pl)
    programs = Programs(actor)
    pl.camera_position = [(-2.0, 1.0, 4.0), (0.2, 0.0, 0.0), (0.0, 1.0, 0.0)]
    img = snap(pl)
    ref, mask, _ = reference(pl, lighting, MAT)
    check(img, ref, mask)
    first, source = programs.programs[-1], programs.fragment
    lighting.set_light(1, lighting.lights[1].replace(position=(-1.0, 1.0, 1.5)))
    img = snap(pl)
    ref, mask, _ = reference(pl, lighting, MAT)
    check(img, ref, mask)
    assert programs.programs[-1] is first and programs.fragment == source
    pl.close()


def test_value_changes_only_update_uniforms():
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.SpotLight((0, 0, 3), cutoff=40)])
    pl, actor, _ = scene(lighting)
    show(pl)
    programs = Programs(actor)
    sp = actor.GetShaderProperty()
    snap(pl)
    first, source, shader_mtime = programs.programs[-1], programs.fragment, sp.GetShaderMTime()
    changes = [
        lambda: lighting.set_light(1, lighting.lights[1].replace(color=(0.2, 1.0, 0.5))),
        lambda: lighting.set_light(1, lighting.lights[1].replace(cutoff=20, exponent=3)),
        lambda: setattr(lighting, "lights", [vl.AmbientLight(0.3), lighting.lights[1]]),
        lambda: setattr(lighting, "blinn_scale", 2.0),
    ]
    for change in changes:
        change()
        snap(pl)
        assert programs.programs[-1] is first
        assert sp.GetShaderMTime() == shader_mtime  # not even a rebuild of the source
    # a new material goes through the vtkProperty too (VTK rebuilds, hits its cache)
    material = MAT.replace(shininess=80.0, color=(0.2, 0.3, 0.9))
    vl.set_material(actor, material)
    img = snap(pl)
    assert programs.programs[-1] is first and programs.fragment == source
    ref, mask, _ = reference(pl, lighting, material)
    check(img, ref, mask)
    pl.close()


def test_flat_and_missing_normals_use_face_normals():
    # a tilted quad without point normals, one-sided: the back face gets ambient only
    lighting = vl.Lighting(
        [vl.AmbientLight(0.2), vl.PointLight((0.5, 0.5, 2.0))], interpolation="flat",
        two_sided=False,
    )  # fmt: skip
    pl, _, _ = scene(lighting, mesh=quad(normals="none"))
    ref, mask, _ = reference(pl, lighting, MAT)
    check(show(pl), ref, mask)
    for interpolation in ("phong", "gouraud"):  # no point normals: still the face normal
        lighting.interpolation = interpolation
        check(snap(pl), ref, mask)
    # seen and lit from below: the CCW normal points away, one-sided leaves ambient
    pl.camera_position = [(1.0, -2.0, -5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
    lighting.set_light(1, lighting.lights[1].replace(position=(0.5, 0.5, -2.0)))
    ref, mask, _ = reference(pl, lighting, MAT)
    assert np.allclose(ref, MAT.ambient * 0.2)
    check(snap(pl), ref, mask)
    lighting.two_sided = True
    ref2, mask, _ = reference(pl, lighting, MAT)
    check(snap(pl), ref2, mask)
    assert ref2.max() > ref.max() + 0.2
    pl.close()


def _random_lighting(rng: np.random.Generator) -> tuple[vl.Lighting, vl.Material]:
    lights: list[vl.Light] = []
    if rng.random() < 0.7:
        lights.append(vl.AmbientLight(tuple(rng.uniform(0, 0.3, 3))))
    for _ in range(rng.integers(1, 5)):
        kind = rng.choice(["point", "spot", "distant"])
        rows = dict(
            ambient=tuple(rng.uniform(0, 0.1, 3)),
            diffuse=tuple(rng.uniform(0, 1, 3)),
            specular=tuple(rng.uniform(0, 1, 3)) if rng.random() < 0.7 else 0.0,
            intensity=float(rng.uniform(0.3, 1.2)),
        )
        att = (1.0, 0.0, 0.0) if rng.random() < 0.4 else tuple(rng.uniform(0.05, 0.5, 3))
        pos = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.5, 3))
        if kind == "distant":
            lights.append(vl.DistantLight((*rng.uniform(-1, 1, 2), -1.0), **rows))
        elif kind == "point":
            lights.append(vl.PointLight(pos, attenuation=att, **rows))
        else:
            axis = (-pos[0] * 0.5, -pos[1] * 0.5, -pos[2])
            lights.append(
                vl.SpotLight(
                    pos,
                    axis,
                    cutoff=float(rng.uniform(15, 90)),
                    exponent=float(rng.choice([0.0, 1.0, 5.0])),
                    attenuation=att,
                    **rows,
                )  # fmt: skip
            )
    model = str(rng.choice(["phong", "blinn-phong"]))
    lighting = vl.Lighting(lights, model=model, blinn_scale=float(rng.choice([1.0, 4.0])))
    material = vl.Material(
        ambient=float(rng.uniform(0, 1)), diffuse=float(rng.uniform(0, 1)),
        specular=0.0 if rng.random() < 0.2 else float(rng.uniform(0.2, 1)),
        shininess=float(rng.choice([0.0, 1.0, 10.0, 200.0])), color=tuple(rng.uniform(0, 1, 3)),
    )  # fmt: skip
    return lighting, material


@pytest.mark.parametrize("seed", range(12))
def test_random_scenes_match_reference(seed):
    lighting, material = _random_lighting(np.random.default_rng(seed))
    pl, _, _ = scene(lighting, material)
    ref, mask, _ = reference(pl, lighting, material)
    check(show(pl), ref, mask)
    pl.close()


def test_flat_ignores_point_normals():
    # point normals that disagree with the face: flat shading uses the face normal
    mesh = quad()
    mesh.point_data.active_normals = np.tile([0.6, 0.0, 0.8], (4, 1))
    lighting = vl.Lighting(
        [vl.AmbientLight(0.1), vl.PointLight((-1.0, 0.5, 1.5))], interpolation="flat"
    )
    pl, _, _ = scene(lighting, mesh=mesh)
    ref, mask, _ = reference(pl, lighting, MAT)
    check(show(pl), ref, mask)
    lighting.interpolation = "phong"  # now the (tilted) point normal counts
    tilted, _, _ = reference(pl, lighting, MAT, normal=(0.6, 0.0, 0.8))
    check(snap(pl), tilted, mask)
    assert np.abs(tilted - ref).max() > 0.1
    pl.close()


def test_far_from_the_origin():
    # shading in eye coordinates keeps float32 precision far from the origin
    offset = np.array([2.0e4, -3.0e4, 1.0e4])
    mesh = quad().translate(offset)
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight(offset + (0.5, 0.5, 1.5))])
    camera = [tuple(offset + CAMERA[0]), tuple(offset), (0.0, 1.0, 0.0)]
    pl, _, _ = scene(lighting, mesh=mesh, camera=camera)
    img = show(pl)
    pl.close()
    # the reference of the same scene shifted back to the origin, in float64
    shifted = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((0.5, 0.5, 1.5))])
    pl, _, _ = scene(shifted)
    near = show(pl)
    ref, mask, _ = reference(pl, shifted, MAT)
    check(img, ref, mask)
    check(near, ref, mask)
    pl.close()


def test_lighting_switched_off_later_restores_vtk():
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((1.0, 1.0, 2.0))])
    pl, actor, handle = scene(lighting)
    show(pl)
    assert handle.shaded_actors() == [actor]
    actor.prop.lighting = False
    img = snap(pl)
    assert handle.shaded_actors() == []
    assert actor.GetShaderProperty().GetNumberOfShaderReplacements() == 0
    _, mask, _ = pixel_points(pl)
    unlit = np.clip(MAT.ambient + MAT.diffuse, 0, 1)  # VTK unlit: k_a C_a + k_d C_d
    assert np.abs(img[mask] - unlit).max() < 2 / 255
    actor.prop.lighting = True
    img = snap(pl)
    ref, mask, _ = reference(pl, lighting, MAT)
    check(img, ref, mask)
    pl.close()


# --- hard cases -----------------------------------------------------------------


def test_zero_normals_give_ambient_only():
    lighting = vl.Lighting(  # Phong: the zero point normals are used (flat would not)
        [vl.AmbientLight(0.3), vl.PointLight((0, 0, 2), ambient=0.1)], interpolation="phong"
    )
    pl, _, _ = scene(lighting, mesh=quad(normals="zero"))
    img = show(pl)
    ref, mask, _ = reference(pl, lighting, MAT, normal=(0.0, 0.0, 0.0))
    assert np.allclose(ref, MAT.ambient * 0.4)
    check(img, ref, mask)
    assert (img[mask] > 0).all()  # a NaN would come out black


def test_only_ambient_light():
    lighting = vl.Lighting([vl.AmbientLight((0.5, 0.4, 0.3))])
    pl, _, handle = scene(lighting)
    img = show(pl)
    assert pl.renderer.GetLights().GetNumberOfItems() == 1  # a zero-intensity VTK light
    ref, mask, _ = reference(pl, lighting, MAT)
    assert np.allclose(ref, MAT.ambient * (0.5, 0.4, 0.3))
    check(img, ref, mask)
    pl.close()


def test_huge_shininess_and_light_on_the_surface():
    material = MAT.replace(shininess=1e4)
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((0.0, 0.0, 1.0))])
    pl, _, _ = scene(lighting, material, camera=[(0, 0, 5), (0, 0, 0), (0, 1, 0)])
    img = show(pl)
    ref, mask, _ = reference(pl, lighting, material)
    check(img, ref, mask)
    # light exactly on the surface, inside the frame, inverse-square attenuation
    on = vl.PointLight((0.3, 0.2, 0.0), attenuation=(0, 0, 1), ambient=0.2)
    lighting.lights = [vl.AmbientLight(0.1), on]
    img = snap(pl)
    ref, mask, _ = reference(pl, lighting, material)
    assert np.allclose(ref, material.ambient * 0.3, atol=1e-6)  # l in the plane: n.l = 0
    check(img, ref, mask)
    assert (img[mask] > 0).all()
    pl.close()


# --- what scientific plots use -------------------------------------------------


@pytest.mark.parametrize("before_map", [True, False])
def test_scalar_colours_replace_material_colour(before_map):
    mesh = quad()
    mesh.point_data["s"] = np.full(4, 0.25)
    lighting = vl.Lighting([vl.AmbientLight(0.3), vl.PointLight((0.5, 0.5, 2.0))])
    pl = plotter()
    actor = pl.add_mesh(
        mesh,
        scalars="s",
        clim=(0.0, 1.0),
        cmap="viridis",
        show_scalar_bar=False,
        interpolate_before_map=before_map,
    )
    vl.set_material(actor, MAT)
    pl.camera_position = CAMERA
    lighting.apply(pl, backend="shader")
    img = show(pl)
    rgba = np.array(actor.mapper.lookup_table.map_value(0.25, opacity=False), float)
    ref, mask, _ = reference(pl, lighting, MAT, colors=rgba[:3])
    check(img, ref, mask, tol=3.0 / 255)  # the LUT colour itself is 8-bit
    lighting.interpolation = "gouraud"
    ref, mask = gouraud_reference(pl, lighting, MAT, mesh, colors=rgba[:3])
    check(snap(pl), ref, mask, tol=3.0 / 255)
    pl.close()


def test_cell_scalars_colour_each_face():
    mesh = quad()
    mesh.cell_data["c"] = np.array([0.2, 0.9])
    lighting = vl.Lighting([vl.AmbientLight(0.3), vl.PointLight((0.5, 0.5, 2.0))])
    pl = plotter()
    actor = pl.add_mesh(mesh, scalars="c", clim=(0.0, 1.0), cmap="plasma", show_scalar_bar=False)
    vl.set_material(actor, MAT)
    pl.camera_position = CAMERA
    lighting.apply(pl, backend="shader")
    img = show(pl)
    lut = actor.mapper.lookup_table
    colours = np.array([lut.map_value(v, opacity=False) for v in (0.2, 0.9)], float)
    pts, mask, _ = pixel_points(pl)
    p = pts[mask]
    cell = (p[:, 0] < p[:, 1]).astype(int)  # below the diagonal: cell 0
    ref = vl.shade(
        p, np.tile([0.0, 0, 1], (len(p), 1)), pl.camera.position, lighting.lights, MAT,
        two_sided=True, colors=colours[cell],
    )  # fmt: skip
    mask &= np.abs(pts[..., 0] - pts[..., 1]) > 0.1  # away from the shared edge
    keep = np.abs(p[:, 0] - p[:, 1]) > 0.1
    check(img, np.clip(ref[keep], 0, 1), mask, tol=3.0 / 255)
    pl.close()


def test_show_edges_keeps_vtk_edges():
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((0.5, 0.5, 2.0))])
    pl = plotter()
    mesh = quad()
    actor = pl.add_mesh(mesh, show_edges=True, edge_color="red", line_width=2)
    vl.set_material(actor, MAT)
    pl.camera_position = CAMERA
    lighting.apply(pl, backend="shader")
    img = show(pl)
    red = (img[..., 0] > 0.9) & (img[..., 1] < 0.1) & (img[..., 2] < 0.1)
    assert red.sum() > 100  # the diagonal and the border
    ref, mask, _ = reference(pl, lighting, MAT)
    away = ndimage.binary_erosion(~red, iterations=3)[mask]
    err = np.abs(img[mask][away] - ref[away])
    assert np.percentile(err, 99) <= TOL
    pl.close()


def test_opacity_blends():
    material = MAT.replace(opacity=0.5)
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((0.5, 0.5, 2.0))])
    pl, _, _ = scene(lighting, material)
    ref, mask, _ = reference(pl, lighting, material)
    check(show(pl), 0.5 * ref, mask)
    pl.close()


def test_several_actors_materials_and_unlit_actor():
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((0.0, 0.0, 3.0))])
    pl = plotter()
    lit = vl.set_material(pl.add_mesh(quad(), color="white"), MAT)
    other = vl.Material(ambient=0.3, diffuse=0.4, specular=0.0, color=(0.2, 0.9, 0.4))
    second = vl.set_material(pl.add_mesh(quad().translate((0, 0, 0.5)), color="white"), other)
    second.SetScale(0.3, 0.3, 1.0)
    unlit = pl.add_mesh(pv.Sphere(radius=0.2, center=(1.2, 0.9, 0.3)), color=(0.1, 0.2, 0.9))
    unlit.prop.lighting = False
    hidden = quad().translate((0, 0, -1.0))  # behind the big quad
    pl.add_mesh(hidden.outline(), color="red")  # lines only: VTK's own lighting
    pl.add_mesh(hidden, style="wireframe", color="red")  # not a surface: VTK's too
    pl.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    handle = lighting.apply(pl, backend="shader")
    img = show(pl)
    assert set(map(id, handle.shaded_actors())) == {id(lit), id(second)}
    assert "vl_spe" in handle.source(lit) and "vl_spe" not in handle.source(second)
    ref, mask, _ = reference(pl, lighting, MAT)
    pts, _, _ = pixel_points(pl)
    outside = mask & ((np.abs(pts[..., 0]) > 0.8) | (np.abs(pts[..., 1]) > 0.8))
    # the big quad where neither the small one nor the sphere covers it
    outside &= ~((np.abs(pts[..., 0] - 1.2) < 0.45) & (np.abs(pts[..., 1] - 0.9) < 0.45))
    check(img, ref[outside[mask]], outside)
    # the small quad's centre: its own material (z = 0.5, normal +z)
    centre = img[H // 2 - 3 : H // 2 + 3, W // 2 - 3 : W // 2 + 3].reshape(-1, 3)
    expect = vl.shade(
        [[0, 0, 0.5]], [[0, 0, 1]], (0, 0, 6), lighting.lights, other, two_sided=True
    )[0]
    assert np.abs(centre - expect).max() < 3.0 / 255
    # the unlit sphere shows its colour as VTK draws it unlit
    pl.renderer.SetWorldPoint(1.2, 0.9, 0.5, 1.0)
    pl.renderer.WorldToDisplay()
    x, y = (int(v) for v in pl.renderer.GetDisplayPoint()[:2])
    assert np.abs(img[H - 1 - y, x] - (0.1, 0.2, 0.9)).max() < 2.0 / 255
    pl.close()


def test_several_renderers():
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((1.0, 1.0, 2.0))])
    pl = plotter(shape=(1, 2), size=(2 * W, H))
    for index, cam in enumerate([CAMERA, [(-3.0, 0.5, 4.0), (0, 0, 0), (0, 1, 0)]]):
        pl.subplot(0, index)
        vl.set_material(pl.add_mesh(quad(), color="white"), MAT)
        pl.camera_position = cam
    handle = lighting.apply(pl, backend="shader")
    img = show(pl)
    assert len(handle.shaded_actors()) == 2
    for ren in pl.renderers:
        ref, mask, region = reference(pl, lighting, MAT, renderer=ren)
        check(img, ref, mask, region)
    pl.close()


def test_remove_restores_vtk():
    pl = plotter()
    actor = pl.add_mesh(quad(), color="white")
    pl.camera_position = CAMERA
    before = show(pl)
    lights_before = list(pl.renderer.GetLights())
    interpolation = actor.prop.interpolation
    programs = Programs(actor)
    lighting = vl.Lighting([vl.PointLight((1.0, 0.0, 1.0), color="red")], interpolation="flat")
    lighting.apply(pl, backend="shader")
    during = snap(pl)
    assert "vl_dif" in programs.fragment
    assert np.abs(during - before).max() > 0.2
    assert lighting.remove(pl)
    after = snap(pl)
    assert "vl_" not in programs.fragment
    assert list(pl.renderer.GetLights()) == lights_before
    sp = actor.GetShaderProperty()
    assert sp.GetNumberOfShaderReplacements() == 0
    assert sp.GetFragmentCustomUniforms().GetNumberOfUniforms() == 0
    assert actor.prop.interpolation == interpolation
    assert np.abs(after - before).max() <= 1.0 / 255
    pl.close()


def test_a_removed_handle_keeps_no_plotter_alive():
    """After ``remove()`` nothing of the shader backend holds the plotter in a cycle: it
    goes with its last reference, not whenever the garbage collector runs (which may be
    while another window's GL context is current: VTK then deletes the plotter's buffers
    in that context)."""
    import gc
    import weakref

    pl = plotter()
    pl.add_mesh(pv.Sphere(), style="points_gaussian", point_size=6, color="w")
    pl.add_mesh(pv.Sphere(center=(2, 0, 0)))
    lighting = vl.Lighting([vl.PointLight((1.0, 0.0, 3.0))])
    handle = lighting.apply(pl, backend="shader")
    show(pl)
    lighting.remove(pl)
    pl.close()
    plotter_ref, handle_ref = weakref.ref(pl), weakref.ref(handle)
    was = gc.isenabled()
    gc.disable()
    try:
        del pl, handle, lighting
        assert handle_ref() is None and plotter_ref() is None
    finally:
        if was:
            gc.enable()


def test_a_points_gaussian_plot_shaded_then_another_plot_peeled_draws():
    """The crash that cycle caused, in a new process: a points_gaussian plot shaded and
    closed, then another plot ray traced (its translucent surfaces' depth-peeled GL
    render crashed inside llvmpipe's draw)."""
    import subprocess
    import sys

    script = (
        "import numpy as np, pyvista as pv, vislight as vl\n"
        "pl = pv.Plotter(off_screen=True, window_size=(300, 300))\n"
        "pl.add_mesh(pv.Sphere(), style='points_gaussian', point_size=6, color='w')\n"
        "pl.screenshot(return_img=True)\n"
        "lit = vl.Lighting.from_plotter(pl)\n"
        "lit.apply(pl, backend='shader'); pl.screenshot(return_img=True); lit.remove(pl)\n"
        "pl.close()\n"
        "pl = pv.Plotter(off_screen=True, window_size=(300, 300))\n"
        "grid = pv.ImageData(dimensions=(10, 10, 10))\n"
        "s = grid.points.sum(1); s[s < s.mean()] = np.nan; grid['s'] = s\n"
        "pl.add_mesh(grid, scalars='s', nan_opacity=0, show_scalar_bar=False)\n"
        "pl.screenshot(return_img=True)\n"
        "import gc; gc.collect()  # the first plotter, were it still held in a cycle\n"
        "res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=1)  # peels in GL\n"
        "print(res.image.shape)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "(300, 300, 3)"


def test_actor_added_after_apply_is_shaded():
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((1.0, 1.0, 2.0))])
    pl = plotter()
    pl.camera_position = CAMERA
    handle = lighting.apply(pl, backend="shader")
    actor = vl.set_material(pl.add_mesh(quad(), color="white"), MAT)
    pl.camera_position = CAMERA
    img = show(pl)
    assert handle.shaded_actors() == [actor]
    ref, mask, _ = reference(pl, lighting, MAT)
    check(img, ref, mask)
    pl.close()


# --- specialisation -------------------------------------------------------------


def test_generated_source_is_specialised():
    simple = vl.Lighting([vl.PointLight((0, 0, 5)), vl.DistantLight((0, 0, -1))])
    text = simple.glsl()
    assert "vl_U" not in text and "f_spot" not in text  # no spot code without spots
    assert "vl_att" not in text and "f_att" not in text  # no attenuation for (1, 0, 0)
    assert "vl_Ls0" in text and "vl_spe" in text
    no_spec = vl.Lighting([vl.PointLight((0, 0, 5), specular=0.0)])
    assert "vl_spe" not in no_spec.glsl() and "vl_shin" not in no_spec.glsl()
    assert "vl_spe" not in simple.glsl(material=vl.Material(specular=0.0))
    full = vl.Lighting([vl.SpotLight((0, 0, 5), attenuation=(0, 0, 1))])
    text = full.glsl()
    assert "f_spot" in text and "f_att" in text
    general = simple.glsl(general=True)
    assert general.count("f_spot") == 2 and general.count("f_att") == 2
    with pytest.raises(TypeError, match="general"):
        simple.glsl(general=1)
    with pytest.raises(TypeError, match="lighting"):
        glsl.spec_for("not a lighting")


def test_compiled_shader_is_specialised_and_structure_changes_recompile():
    lighting = vl.Lighting([vl.PointLight((0, 0, 3))])
    pl, actor, _ = scene(lighting)
    show(pl)
    programs = Programs(actor)
    snap(pl)
    fs = programs.fragment
    assert "vl_dif" in fs and "f_spot" not in fs and "f_att" not in fs
    assert "vl_spe" in fs
    lighting.lights = [vl.PointLight((0, 0, 3), specular=0.0), vl.DistantLight(specular=0.0)]
    snap(pl)
    assert "vl_spe" not in programs.fragment and "vl_shin" not in programs.fragment
    assert "pow(" not in programs.fragment.split("//VTK::Light::Dec")[-1].split("main()")[-1]
    lighting.lights = [vl.SpotLight((0, 0, 3), attenuation=(0, 0, 1))]
    img = snap(pl)
    assert "f_spot" in programs.fragment and "f_att" in programs.fragment
    ref, mask, _ = reference(pl, lighting, MAT)
    check(img, ref, mask)
    pl.close()


def test_general_shader_matches_specialised():
    lights = [
        vl.AmbientLight(0.1),
        vl.SpotLight((0.5, 0, 3), cutoff=30, exponent=2, attenuation=(1, 0.1, 0)),
        vl.DistantLight((0.2, 0.3, -1), intensity=0.5),
        vl.PointLight((-1, 1, 1.5), specular=0.0),
    ]
    lighting = vl.Lighting(lights, model="blinn-phong")
    pl, actor, handle = scene(lighting)
    ref, mask, _ = reference(pl, lighting, MAT)
    special = show(pl)
    check(special, ref, mask)
    lighting.remove(pl)
    general = ShaderHandle(pl, lighting, specialize=False)
    assert "vl_Q0" in general.source(actor)
    check(snap(pl), ref, mask)
    general.remove()
    pl.close()


def test_conflicting_replacement_is_refused_and_undone():
    pl = plotter()
    actor = pl.add_mesh(quad())
    actor.add_shader_replacement("fragment", "//VTK::Light::Impl", "//VTK::Light::Impl\n")
    lights_before = list(pl.renderer.GetLights())
    with pytest.raises(ValueError, match="another shader feature"):
        vl.Lighting([vl.PointLight()]).apply(pl, backend="shader")
    assert list(pl.renderer.GetLights()) == lights_before
    assert actor.GetShaderProperty().GetNumberOfShaderReplacements() == 1  # the user's own
    assert not pl.renderer.HasObserver("StartEvent")
    pl.close()


def test_bad_arguments():
    pl = plotter()
    with pytest.raises(TypeError, match="specialize"):
        ShaderHandle(pl, vl.Lighting(), specialize="yes")
    with pytest.raises(TypeError, match="material"):
        glsl.spec_for(vl.Lighting(), material="gold")
    pl.close()
