"""The ``"shader"`` backend with spectra: exact (light, material) products as uniforms.

Each test renders a flat quad (160x120, MSAA off) and compares every covered
pixel with the spectrally exact reference, :func:`vislight.shade_exact` (the
products desaturated into gamut, as the shader gets them from
:func:`vislight.exact_lights`), evaluated at the exact world point under the
pixel (:func:`vislight.plots.readback.world_points`, from the depth buffer). VTK
writes linear values, so the screenshot compares directly: the 99th percentile
of the error must be within 2/255.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from scipy import ndimage
from vtkmodules.util import vtkConstants
from vtkmodules.util.misc import calldata_type

import vislight as vl
from vislight.core import color
from vislight.plots.readback import rendered_rgb, world_points
from vislight.renderers import glsl, shader

W, H = 160, 120
TOL = 2.0 / 255.0
HALF = 2.0
CAMERA = [(1.0, -2.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def quad(x0: float = -HALF, x1: float = HALF) -> pv.PolyData:
    """Two counter-clockwise triangles in z = 0 facing +z, x in [x0, x1], y in [-2, 2]."""
    pts = np.array([[x0, -HALF, 0], [x1, -HALF, 0], [x1, HALF, 0], [x0, HALF, 0]], float)
    mesh = pv.PolyData(pts, faces=[3, 0, 1, 2, 3, 0, 2, 3])
    mesh.point_data.active_normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    return mesh


def patch(name: str, **rows) -> vl.Material:
    rows = {"ambient": 0.3, "diffuse": 0.9, "specular": 0.3, "shininess": 15.0, **rows}
    return vl.Material(color=vl.reflectance(name), **rows)


def scene(lighting, materials, meshes=None):
    pl = pv.Plotter(off_screen=True, window_size=(W, H))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    meshes = meshes or [quad()]
    actors = []
    for mesh, material in zip(meshes, materials, strict=True):
        actor = pl.add_mesh(mesh, color="white")
        vl.set_material(actor, material)
        actors.append(actor)
    pl.camera_position = CAMERA
    handle = lighting.apply(pl, backend="shader")
    pl.show(auto_close=False)
    return pl, actors, handle


def points(pl):
    """Exact world points under the covered pixels (2 pixels away from every edge)."""
    pts, covered = world_points(pl)
    return pts, ndimage.binary_erosion(covered, iterations=2)


def shade(pl, lighting, material, pts, *, exact=True, gamut="desaturate"):
    normals = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    kw = dict(model=lighting.model, blinn_scale=lighting.blinn_scale, two_sided=lighting.two_sided)
    eye = pl.camera.position
    if exact:
        out = vl.shade_exact(pts, normals, eye, lighting.lights, material, gamut=gamut, **kw)
    else:
        out = vl.shade(pts, normals, eye, lighting.lights, material, **kw)
    return np.clip(out, 0.0, 1.0)


def check(img, ref, tol=TOL):
    err = np.abs(img - ref)
    assert len(ref) > 500, "the quad must cover a good part of the frame"
    assert np.percentile(err, 99) <= tol, (np.percentile(err, 99) * 255, err.max() * 255)
    return err


class Programs:
    """Records the shader program each draw of an actor uses (UpdateShaderEvent)."""

    def __init__(self, actor):
        self.programs = []

        @calldata_type(vtkConstants.VTK_OBJECT)
        def on_update(_caller, _event, program):
            self.programs.append(program)

        mapper = actor.GetMapper()
        inner = mapper.GetPolyDataMapper() if mapper.IsA("vtkDataSetMapper") else mapper
        inner.AddObserver("UpdateShaderEvent", on_update)

    @property
    def fragment(self) -> str:
        return self.programs[-1].GetFragmentShader().GetSource()


# --- per pixel against the exact reference ---------------------------------


def test_illuminant_a_on_dark_skin_matches_exact_products():
    lighting = vl.Lighting(
        [
            vl.AmbientLight(vl.blackbody(2700), intensity=0.4),
            vl.PointLight(
                (1.0, 1.0, 2.0),
                color=vl.illuminant("A", intensity=2.5),
                attenuation=(0.5, 0.1, 0.05),
            ),
        ]  # fmt: skip
    )
    material = patch("dark skin")
    pl, (actor,), handle = scene(lighting, [material])
    pts, mask = points(pl)
    img = rendered_rgb(pl)[mask]
    ref = shade(pl, lighting, material, pts[mask])
    err = check(img, ref)
    assert err.mean() < 1.0 / 255
    assert ref.max() - ref.min() > 0.2  # contrast, highlight included
    # the products here are in gamut: the unclamped exact reference is the same
    np.testing.assert_allclose(ref, shade(pl, lighting, material, pts[mask], gamut=None))
    # ... and equal to vislight.shade on exact_lights
    cam = pl.camera.position
    normals = np.tile([0.0, 0.0, 1.0], (len(ref), 1))
    again = vl.shade(pts[mask], normals, cam, *vl.exact_lights(lighting.lights, material))
    np.testing.assert_allclose(ref, np.clip(again, 0, 1), atol=1e-12)
    lit, white = handle.effective(actor)
    assert lit.spectral and np.all(white.diffuse == 1.0)
    pl.close()


def test_fl2_on_saturated_patches_follows_the_spectral_answer():
    # FL2 (spiky fluorescent) on magenta: the componentwise RGB product is ~40/255 off
    lighting = vl.Lighting(
        [vl.AmbientLight(0.1), vl.PointLight((0.5, 1.0, 2.5), color=vl.illuminant("FL2"),
                                             intensity=1.5)],
        model="blinn-phong",
    )  # fmt: skip
    material = patch("magenta")
    pl, _, _ = scene(lighting, [material])
    pts, mask = points(pl)
    img = rendered_rgb(pl)[mask]
    exact = shade(pl, lighting, material, pts[mask])
    rgb = shade(pl, lighting, material, pts[mask], exact=False)
    err = check(img, exact)
    apart = np.abs(rgb - exact).max(axis=1)
    assert np.median(apart) > 20.0 / 255, np.median(apart) * 255  # measurably different
    off_rgb = np.abs(img - rgb).max(axis=1)
    assert np.median(off_rgb) > 15.0 / 255  # the picture is not the RGB one
    assert np.percentile(err.max(axis=1), 99) < 0.1 * np.percentile(off_rgb, 50)
    # in CIEDE2000 too: the shader is close to exact, far from RGB
    to_exact = color.delta_e_stats(img, exact)["delta_e_mean"]
    to_rgb = color.delta_e_stats(img, rgb)["delta_e_mean"]
    assert to_exact < 1.0 < 5.0 < to_rgb, (to_exact, to_rgb)
    pl.close()


def gouraud_exact(pl, lighting, material, mesh, pts):
    """shade_exact at the quad's 4 vertices, interpolated barycentrically at ``pts``."""
    normals = mesh.point_data.active_normals
    verts = vl.shade_exact(
        mesh.points, normals, pl.camera.position, lighting.lights, material, gamut="desaturate",
        model=lighting.model, blinn_scale=lighting.blinn_scale, two_sided=lighting.two_sided,
    )  # fmt: skip
    x, y = (pts[:, 0] + HALF) / (2 * HALF), (pts[:, 1] + HALF) / (2 * HALF)
    lower = x >= y  # triangle (0, 1, 2) below the diagonal from vertex 0 to vertex 2
    w0 = np.where(lower, 1 - x, 1 - y)
    w1 = np.where(lower, x - y, 0.0)
    w3 = np.where(lower, 0.0, y - x)
    w2 = 1 - w0 - w1 - w3
    ref = w0[:, None] * verts[0] + w1[:, None] * verts[1] + w2[:, None] * verts[2]
    return np.clip(ref + w3[:, None] * verts[3], 0.0, 1.0)


@pytest.mark.parametrize("variant", ["gouraud", "flat", "general"])
def test_interpolations_and_the_general_shader(variant):
    light = vl.SpotLight(
        (0.5, 0.8, 1.5),
        (-0.2, -0.3, -1.0),
        cutoff=70,
        exponent=2,
        color=vl.illuminant("LED-B1", intensity=1.5),
        attenuation=(0.3, 0.0, 0.3),
    )
    lighting = vl.Lighting(
        [vl.AmbientLight(vl.illuminant("D50"), intensity=0.15), light],
        model="blinn-phong",
        interpolation="phong" if variant == "general" else variant,
    )
    material = patch("cyan")  # fmt: skip
    mesh = quad()
    pl = pv.Plotter(off_screen=True, window_size=(W, H))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    actor = pl.add_mesh(mesh, color="white")
    vl.set_material(actor, material)
    pl.camera_position = CAMERA
    handle = shader.apply(pl, lighting, specialize=variant != "general")
    pl.show(auto_close=False)
    pts, mask = points(pl)
    img = rendered_rgb(pl)[mask]
    if variant == "gouraud":
        ref = gouraud_exact(pl, lighting, material, mesh, pts[mask])
        assert np.abs(ref - shade(pl, lighting, material, pts[mask])).max() > 0.05  # not Phong
    else:
        ref = shade(pl, lighting, material, pts[mask])
    check(img, ref)
    assert np.abs(ref - shade(pl, lighting, material, pts[mask], exact=False)).max() > 8 / 255
    assert handle.effective(actor)[0].spectral
    pl.close()


def test_each_actor_gets_its_own_products():
    # one light, three quads: a spectral red, an out-of-gamut orange (desaturated
    # products) and an RGB-only material (upsampled, because the light is spectral)
    lighting = vl.Lighting([vl.SpotLight((0.0, 0.0, 3.0), (0.0, 0.2, -1.0), cutoff=60,
                                         color=vl.blackbody(2700, intensity=1.2))])  # fmt: skip
    edges = [(-HALF, -0.7), (-0.65, 0.65), (0.7, HALF)]
    materials = [patch("red"), patch("orange"), vl.Material(color=(0.2, 0.5, 0.8), specular=0.2)]
    pl, actors, handle = scene(lighting, materials, [quad(a, b) for a, b in edges])
    pts, mask = points(pl)
    img = rendered_rgb(pl)
    for (a, b), material, actor in zip(edges, materials, actors, strict=True):
        sel = mask & (pts[..., 0] > a + 0.05) & (pts[..., 0] < b - 0.05)
        ref = shade(pl, lighting, material, pts[sel])
        check(img[sel], ref)
        assert handle.effective(actor)[0].spectral
    p_orange = vl.spectral_products(lighting.lights[0], materials[1])
    assert p_orange.min() < 0  # out of gamut: the shader got the desaturated rows
    rows = [handle.effective(actor)[0].lights[0].diffuse for actor in actors]
    assert np.abs(rows[0] - rows[1]).max() > 0.1  # different uniforms per actor
    pl.close()


# --- structure: no recompiling, no code per pixel ---------------------------


def test_switching_illuminants_only_changes_uniforms():
    light = vl.PointLight((1.0, 0.0, 2.0), color=(1.0, 1.0, 1.0))  # RGB to start with
    lighting = vl.Lighting([vl.AmbientLight(0.1), light], interpolation="phong")
    material = patch("cyan")
    pl, (actor,), handle = scene(lighting, [material])
    programs = Programs(actor)
    sp = actor.GetShaderProperty()
    rendered_rgb(pl)
    first, source, mtime = programs.programs[-1], programs.fragment, sp.GetShaderMTime()
    pts, mask = points(pl)
    seen = []
    for colour in (vl.illuminant("A"), vl.illuminant("FL2"), vl.blackbody(5000),
                   vl.illuminant("LED-B1")):  # fmt: skip
        lighting.set_light(1, light.replace(color=colour))
        img = rendered_rgb(pl)[mask]
        assert programs.programs[-1] is first and programs.fragment == source
        assert sp.GetShaderMTime() == mtime  # not even a rebuild of the source
        check(img, shade(pl, lighting, material, pts[mask]))
        seen.append(img)
    assert np.abs(seen[0] - seen[1]).max() > 0.1  # the illuminants do change the picture
    # a new spectral material: through the vtkProperty (VTK's cache), same program
    other = patch("blue sky")
    vl.set_material(actor, other)
    img = rendered_rgb(pl)[mask]
    assert programs.programs[-1] is first and programs.fragment == source
    check(img, shade(pl, lighting, other, pts[mask]))
    # the spectral actor runs the RGB path's very source: nothing per pixel
    assert handle.source(actor) == glsl.source(glsl.spec_for(lighting, other))
    pl.close()


def test_specialisation_follows_the_products():
    narrow = vl.spectrum(([440, 445, 450, 455, 460], [0, 1, 2, 1, 0]), name="blue line")
    wl = np.arange(360.0, 831.0)
    red_only = vl.reflectance((wl, np.where(wl >= 600, 0.9, 0.0)), name="red only")
    lighting = vl.Lighting([vl.PointLight((0, 0, 3), color=narrow)], interpolation="phong")
    # the specular rows (light: blue, material: red) are both non-zero as RGB,
    # but their spectral product is zero: no specular code
    material = vl.Material(color=(0.5, 0.5, 0.5), specular=red_only, shininess=10)
    assert lighting.lights[0].matrix[2].any() and material.has_specular
    assert not vl.spectral_products(lighting.lights[0], material)[2].any()
    lit, white = glsl.effective(lighting, material)
    spec = glsl.spec_for(lit, white)
    assert not spec.has_specular
    assert glsl.spec_for(lighting, material).has_specular  # what RGB rows alone say
    pl, (actor,), handle = scene(lighting, [material])
    assert handle.spec_for(material) == spec
    assert "vl_spe" not in handle.source(actor) and "vl_shin" not in handle.source(actor)
    assert lighting.glsl(material=material) == handle.source(actor)
    pts, mask = points(pl)
    check(rendered_rgb(pl)[mask], shade(pl, lighting, material, pts[mask]))
    # a material without a specular row: none either way
    flat = patch("green", specular=0.0)
    assert not glsl.spec_for(*glsl.effective(lighting, flat)).has_specular
    pl.close()


# --- where the RGB path stays ----------------------------------------------


def test_scalar_colours_keep_the_rgb_path():
    lighting = vl.Lighting(
        [vl.AmbientLight(0.1), vl.PointLight((1, 1, 2), color=vl.illuminant("A"))]
    )
    material = patch("dark skin")
    mesh = quad()
    colour = np.array([200, 120, 60], np.uint8)
    mesh.point_data["rgb"] = np.tile(colour, (4, 1))
    pl = pv.Plotter(off_screen=True, window_size=(W, H))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    actor = pl.add_mesh(mesh, scalars="rgb", rgb=True)
    vl.set_material(actor, material)
    pl.camera_position = CAMERA
    handle = lighting.apply(pl, backend="shader")
    pl.show(auto_close=False)
    assert not handle.effective(actor)[0].spectral
    pts, mask = points(pl)
    normals = np.tile([0.0, 0.0, 1.0], (mask.sum(), 1))
    ref = vl.shade(pts[mask], normals, pl.camera.position, lighting.lights, material,
                   colors=np.tile(colour / 255.0, (mask.sum(), 1)))  # fmt: skip
    check(rendered_rgb(pl)[mask], np.clip(ref, 0, 1), tol=3.0 / 255)
    # scalars switched off: the material's spectrum counts again (no recompiling needed)
    actor.GetMapper().ScalarVisibilityOff()
    img = rendered_rgb(pl)[mask]
    assert handle.effective(actor)[0].spectral
    check(img, shade(pl, lighting, material, pts[mask]))
    pl.close()


def test_without_spectra_nothing_changes():
    lighting = vl.Lighting([vl.PointLight((0, 0, 3), color=(1.0, 0.8, 0.6))])
    material = vl.Material(color=(0.3, 0.6, 0.2))
    lit, same = glsl.effective(lighting, material)
    assert not lit.spectral and same is material and lit.lights == tuple(lighting.lights)
    # identity: a D65 light on a grey reflectance gives the RGB rows exactly
    d65 = vl.Lighting([vl.PointLight((0, 0, 3), color=vl.illuminant("D65"))])
    grey = vl.Material(color=vl.reflectance("neutral 5 (.70 D)"))
    lit, white = glsl.effective(d65, grey)
    assert lit.spectral
    np.testing.assert_allclose(lit.lights[0].matrix, d65.lights[0].matrix * grey.matrix,
                               atol=1e-12)  # fmt: skip
    with pytest.raises(TypeError, match="lighting"):
        glsl.effective("not a lighting", material)
    with pytest.raises(TypeError, match="material"):
        glsl.effective(lighting, "gold")
