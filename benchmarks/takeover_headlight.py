"""How far VTK's lone-headlight shortcut is from the model (docs/pyvista.md).

Takes over PyVista's headlight plot (a smooth sphere and a bumpy surface, tan,
``specular_power=30``) with ``vl.Lighting.from_plotter`` and compares the shader backend's
picture (the model) with VTK's own (``pow(n.z, alpha)`` specular) over the covered pixels.

Run ``python benchmarks/takeover_headlight.py``.
"""

from __future__ import annotations

import warnings

import colour
import numpy as np
import pyvista as pv

import vislight as vl


def plot(specular: float) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=(200, 150), lighting="none")
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.1, 0.1, 0.1))
    pl.add_light(pv.Light(light_type="headlight"))
    hills = pv.ParametricRandomHills(random_seed=3, number_of_hills=12).scale(0.12)
    pl.add_mesh(pv.Sphere(radius=0.6, center=(0, 0, 0.4), theta_resolution=40), color="tan",
                smooth_shading=True, specular=specular, specular_power=30)  # fmt: skip
    pl.add_mesh(hills, color="tan", smooth_shading=True, specular=specular)
    pl.camera_position = [(1.5, -3, 2), (0, 0, 0.2), (0, 0, 1)]
    return pl


def shot(pl: pv.Plotter) -> np.ndarray:
    pl.render()
    return pl.screenshot(return_img=True)[..., :3].astype(np.float64)


def main() -> None:
    print("| specular= | p99 | max | mean | mean CIEDE2000 |")
    print("| --- | --- | --- | --- | --- |")
    for specular in (0.0, 0.3, 0.6):
        pl = plot(specular)
        ref = shot(pl)
        mask = ~np.isnan(pl.get_image_depth(fill_value=np.nan))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", vl.ApproximationWarning)
            vl.Lighting.from_plotter(pl).apply(pl, backend="shader")
        img = shot(pl)
        d = np.abs(ref - img)[mask]
        lab = [colour.XYZ_to_Lab(colour.sRGB_to_XYZ(x[mask] / 255)) for x in (ref, img)]
        de = float(np.mean(colour.delta_E(*lab, method="CIE 2000")))
        print(f"| {specular:g} | {np.percentile(d, 99):.0f}/255 | {d.max():.0f}/255 | "
              f"{d.mean():.2f}/255 | {de:.2f} |")  # fmt: skip
        pl.close()


if __name__ == "__main__":
    main()
