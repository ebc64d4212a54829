#!/usr/bin/env python
"""A scene file and its sweep
============================

A figure described in a TOML scene file, and a ``[sweep]`` that makes one figure per
position of the key light: ``vislight render scene.toml --output DIR``.

A scene file is a figure you can keep in version control: the meshes (file, scalars,
colormap, material), the lights (spectral colours by name), the model, the camera, the
size and the renderer. A ``[sweep]`` table varies any of its keys; here the key light
moves round the object in three steps. The batch writes one PNG per figure and a
``manifest.json`` (settings, backend, seconds, rays, status and a hash of what made each
figure); run it again and the finished figures are skipped. ``docs/batch.md`` has the
whole format.

Run ``python examples/reports/scene_file.py`` (writes ``scene_file.png`` here: the three
figures side by side); ``--output``, ``--size WxH``, ``--backend``.
"""

from __future__ import annotations

import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps import teach
from vislight.io.output import write_image

TITLE = "A scene file and its sweep: one figure per light position"

# %%
# The scene file: a surface coloured by its height, a warm key light (a 3200 K blackbody)
# and a cool fill, and a sweep over the key light's position (``lights.1`` is the second
# ``[[lights]]`` table, counting from 0).

SCENE = """\
size = [{w}, {h}]
backend = "{backend}"
samples = 1

[camera]
view = "iso"
elevation = 10

[[lights]]
kind = "ambient"
color = 0.12

[[lights]]
kind = "point"
position = [3, -3, 4]
color = {{blackbody = 3200}}
intensity = 0.9

[[lights]]
kind = "distant"
direction = [-1, 1, -1]
color = [0.6, 0.7, 1.0]
intensity = 0.3
shadows = false

[[meshes]]
path = "wave.vtk"
scalars = "height"
cmap = "viridis"
material = {{ambient = 0.2, diffuse = 0.75, specular = 0.35, shininess = 40}}

[sweep]
"lights.1.position" = [[3, -3, 4], [3, 3, 4], [-3, 3, 4]]
"""


def write_mesh(folder: Path) -> Path:
    """A damped radial wave as a VTK file with a ``height`` point array."""
    x, y = np.meshgrid(np.linspace(-4, 4, 120), np.linspace(-4, 4, 120))
    r = np.hypot(x, y)
    z = np.cos(2.2 * r) * np.exp(-0.35 * r)
    wave = pv.StructuredGrid(x, y, z).extract_surface(algorithm=None)
    wave["height"] = wave.points[:, 2]
    path = folder / "wave.vtk"
    wave.save(path)
    return path


# %%
# The batch: ``vl.render_many`` (the same as ``vislight render scene.toml --output DIR``;
# ``--workers 2`` would render on a local Dask cluster, with the same bytes). The three
# figures are then put side by side.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        TITLE, "scene_file.png", default_size="480x360", backend="auto",
        backends=("auto", "raytrace", "shader", "vtk"),
    )  # fmt: skip
    args = teach.parse_args(parser, argv)
    w, h = args.size
    with tempfile.TemporaryDirectory() as folder:
        d = Path(folder)
        write_mesh(d)
        scene = d / "scene.toml"
        scene.write_text(SCENE.format(w=w, h=h, backend=args.backend))
        manifest = vl.render_many([str(scene)], d / "figures", progress=False)
        if manifest["summary"]["failed"]:
            for f in manifest["figures"]:
                print(f"failed: {f['output']}: {f['error']}", file=sys.stderr)
            return 1
        from PIL import Image

        figs = [np.asarray(Image.open(d / "figures" / f["output"]).convert("RGB"))
                for f in manifest["figures"]]  # fmt: skip
        sheet = np.concatenate(figs, axis=1)
        out = write_image(args.output, sheet)
    backends = sorted({f["backend"] for f in manifest["figures"]})
    print(f"wrote {out.name} ({len(figs)} figures of {w}x{h}, backend {', '.join(backends)})")
    return 0


# %%
# Run as a script, the example writes its PNG into the current folder; in this gallery the
# figure above is that PNG.

if __name__ == "__main__":
    # Exit only on failure, so that sphinx-gallery can run the script too.
    if status := teach.run_example(main, None):
        sys.exit(status)
