"""Measure where VTK's built-in pipeline departs from docs/model.md (docs/vtk-differences.md).

Each case renders a small scene with VTK (as vislight configures it, or raw where the
point is VTK's own default), evaluates the reference ``vislight.shade`` at the exact
world point under every pixel (depth-buffer unprojection), and prints the error over
the covered pixels: max and 99th percentile in 8-bit steps and mean CIEDE2000.

Run: ``python benchmarks/vtk_differences.py`` (320x240, MSAA off, Mesa llvmpipe).
"""

from __future__ import annotations

import warnings

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.core.color import delta_e
from vislight.plots.readback import rendered_rgb, world_points

SIZE = (320, 240)
warnings.simplefilter("ignore", vl.ApproximationWarning)


def plotter(mesh, material=None, *, camera=None, parallel=False, **mesh_kw):
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.0, 0.0, 0.0))
    actor = pl.add_mesh(mesh, **mesh_kw)
    if material is not None:
        vl.set_material(actor, material)
    pl.camera_position = camera or [(0.8, -3.0, 3.2), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
    if parallel:
        pl.enable_parallel_projection()
    return pl, actor


def compare(pl, actor, lights, *, normal_fn, model="phong", parallel=False):
    img = rendered_rgb(pl)
    pts, covered = world_points(pl)
    p = pts[covered]
    cam = pl.camera
    kw = {}
    if parallel:
        kw["view_direction"] = np.subtract(cam.focal_point, cam.position)
    ref = vl.shade(p, normal_fn(p), cam.position, lights, vl.get_material(actor), model=model,
                   two_sided=True, **kw)  # fmt: skip
    ref = np.clip(ref, 0, 1)
    err = np.abs(img[covered] - ref).max(-1) * 255
    de = delta_e(img[covered], ref)
    pl.close()
    return {"max_255": err.max(), "p99_255": np.percentile(err, 99), "de_mean": de.mean()}


def plane_normal(p):
    return np.tile([0.0, 0.0, 1.0], (len(p), 1))


def sphere_normal(p):
    return p / np.linalg.norm(p, axis=1, keepdims=True)


QUAD = pv.Plane(i_size=4, j_size=4, i_resolution=1, j_resolution=1)
SPHERE = pv.Sphere(radius=1.0, theta_resolution=200, phi_resolution=200)
MAT = vl.Material(ambient=0.2, diffuse=0.6, specular=0.5, shininess=20, color=(0.9, 0.7, 0.4))


def case_expressible():
    light = vl.PointLight((0.5, -0.5, 1.5), color=(1.0, 0.95, 0.9), attenuation=(0.5, 0.2, 0.1))
    lighting = vl.Lighting([light])
    pl, actor = plotter(QUAD, MAT)
    lighting.apply(pl)
    return compare(pl, actor, lighting.lights, normal_fn=plane_normal)


def case_specular_row():
    light = vl.PointLight((0.0, -0.6, 1.2), diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0))
    lighting = vl.Lighting([light])
    pl, actor = plotter(QUAD, MAT)
    lighting.apply(pl)
    return compare(pl, actor, lighting.lights, normal_fn=plane_normal)


def case_ambient_raw():
    """Raw VTK: the light's ambient colour and the renderer's ambient change nothing."""
    lights = [vl.AmbientLight((0.3, 0.3, 0.3)), vl.PointLight((0.5, -0.5, 1.5),
                                                             ambient=(0.2, 0.2, 0.2))]  # fmt: skip
    pl, actor = plotter(QUAD, MAT)
    vl.Lighting(lights).apply(pl)
    # Undo vislight's folding to show VTK's own behaviour: ambient as if I_a = 1 ...
    actor.prop.ambient = MAT.ambient_coefficient
    actor.prop.ambient_color = (0.9, 0.7, 0.4)
    vtk_light = pl.renderer.GetLights().GetItemAsObject(0)
    vtk_light.SetAmbientColor(0.2, 0.2, 0.2)
    pl.renderer.SetAmbient(0.3, 0.3, 0.3)  # ... and these are ignored by OpenGL2
    raw = compare(pl, actor, lights, normal_fn=plane_normal)
    pl, actor = plotter(QUAD, MAT)
    vl.Lighting(lights).apply(pl)
    folded = compare(pl, actor, lights, normal_fn=plane_normal)
    return raw, folded


def case_headlight():
    """PyVista's default single headlight: pow(n.z, power) instead of (r.v)^alpha."""
    pl, actor = plotter(SPHERE, MAT, camera=[(0, -4, 0), (0, 0, 0), (0, 0, 1)])
    pl.remove_all_lights()
    pl.add_light(pv.Light(light_type="headlight"))
    actor.prop.ambient = 0.0
    cam = pl.camera
    lights = [vl.DistantLight(np.subtract(cam.focal_point, cam.position))]
    return compare(pl, actor, lights, normal_fn=sphere_normal)


def case_gouraud_equals_phong():
    images = []
    for interp in ("gouraud", "phong"):
        pl, _ = plotter(pv.Sphere(theta_resolution=12, phi_resolution=12), MAT,
                        camera=[(0, -4, 1), (0, 0, 0), (0, 0, 1)])  # fmt: skip
        vl.Lighting([vl.PointLight((1, -3, 2))], interpolation=interp).apply(pl)
        images.append(rendered_rgb(pl))
        pl.close()
    return float(np.abs(images[0] - images[1]).max() * 255)


def case_blinn():
    lighting = vl.Lighting([vl.PointLight((0.5, -0.5, 1.5))], model="blinn-phong")
    pl, actor = plotter(QUAD, MAT)
    lighting.apply(pl)
    return compare(pl, actor, lighting.lights, normal_fn=plane_normal, model="blinn-phong")


def case_pv_light_default_cone():
    pl, _ = plotter(QUAD, vl.Material(0.0, 0.8, 0.0))
    pl.remove_all_lights()
    light = pv.Light(position=(0, 0, 2), focal_point=(0, 0, 0), positional=True)
    pl.add_light(light)
    img = rendered_rgb(pl)
    _, covered = world_points(pl)
    dark = float((img[covered].max(-1) < 1 / 255).mean())
    pl.close()
    return light.cone_angle, dark


def case_parallel_view_vector():
    lighting = vl.Lighting([vl.DistantLight((0.8, -3.0, -3.2))])  # highlight mid-quad
    pl, actor = plotter(QUAD, vl.Material(0.0, 0.3, 0.7, shininess=40), parallel=True)
    lighting.apply(pl)
    return compare(pl, actor, lighting.lights, normal_fn=plane_normal, parallel=True)


def fmt(r):
    return f"max {r['max_255']:.1f}/255, p99 {r['p99_255']:.1f}/255, mean dE00 {r['de_mean']:.2f}"


def main() -> None:
    print(f"VTK {pv.vtk_version_info}, PyVista {pv.__version__}, {SIZE[0]}x{SIZE[1]}, MSAA off")
    print("expressible scene (1 point light, equal rows):", fmt(case_expressible()))
    print("light specular row ignored:", fmt(case_specular_row()))
    raw, folded = case_ambient_raw()
    print("ambient, raw VTK:", fmt(raw))
    print("ambient, folded by vislight:", fmt(folded))
    print("headlight pow(n.z):", fmt(case_headlight()))
    print(f"gouraud vs phong in VTK: max difference {case_gouraud_equals_phong():.1f}/255")
    print("blinn-phong asked, VTK renders phong:", fmt(case_blinn()))
    cone, dark = case_pv_light_default_cone()
    print(f"pv.Light default cone_angle {cone}: {dark:.0%} of the quad unlit")
    print("parallel projection view vector:", fmt(case_parallel_view_vector()))


if __name__ == "__main__":
    main()
