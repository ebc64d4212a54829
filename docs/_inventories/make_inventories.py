"""Write the small intersphinx inventories that let the site link to numpy, PyVista, VTK
and colour-science offline.

Sphinx's intersphinx fetches each project's ``objects.inv`` over the network; the machines
that build this site reach only package registries, so the site ships, for each project,
an inventory of exactly the names vislight's docs refer to, with the URLs of those names in
the project's own documentation. ``docs/conf.py`` reads these files (never the network), so
the build is the same on every machine.

Run ``python docs/_inventories/make_inventories.py`` after adding a name below.
"""

from __future__ import annotations

from pathlib import Path

import sphobjinv as soi

HERE = Path(__file__).resolve().parent

#: project -> (version, {(domain:role, name): relative URL}).
NAMES: dict[str, tuple[str, dict[tuple[str, str], str]]] = {
    "numpy": (
        "2.4",
        {
            ("py:class", "numpy.ndarray"): "reference/generated/numpy.ndarray.html#numpy.ndarray",
            ("py:data", "numpy.typing.ArrayLike"): "reference/typing.html#numpy.typing.ArrayLike",
            ("py:data", "numpy.typing.NDArray"): "reference/typing.html#numpy.typing.NDArray",
            ("py:class", "numpy.dtype"): "reference/generated/numpy.dtype.html#numpy.dtype",
            ("py:class", "numpy.uint8"): "reference/arrays.scalars.html#numpy.uint8",
            ("py:class", "numpy.float64"): "reference/arrays.scalars.html#numpy.float64",
        },
    ),
    "pyvista": (
        "0.49",
        {
            ("py:class", f"pyvista.{name}"): f"api/{path}/_autosummary/pyvista.{name}.html"
            f"#pyvista.{name}"
            for name, path in [
                ("Plotter", "plotting"),
                ("Light", "plotting"),
                ("Camera", "core"),
                ("Actor", "plotting"),
                ("Property", "plotting"),
                ("Renderer", "plotting"),
                ("PolyData", "core"),
                ("DataSet", "core"),
                ("UnstructuredGrid", "core"),
                ("Texture", "core"),
                ("MultiBlock", "core"),
            ]
        },
    ),
    "vtk": (
        "9.7",
        {
            ("std:doc", f"vtk.{name}"): f"class{name}.html"
            for name in [
                "vtkLight",
                "vtkProperty",
                "vtkActor",
                "vtkRenderer",
                "vtkRenderWindow",
                "vtkPolyData",
                "vtkTexture",
                "vtkCamera",
                "vtkShaderProperty",
                "vtkOpenGLPolyDataMapper",
                "vtkLightKit",
            ]
        },
    ),
    "colour": (
        "0.4",
        {
            ("py:class", "colour.SpectralDistribution"): "generated/colour.SpectralDistribution"
            ".html#colour.SpectralDistribution",
            ("py:class", "colour.SpectralShape"): "generated/colour.SpectralShape.html"
            "#colour.SpectralShape",
            ("py:function", "colour.sd_blackbody"): "generated/colour.sd_blackbody.html"
            "#colour.sd_blackbody",
            ("py:function", "colour.delta_E"): "generated/colour.delta_E.html#colour.delta_E",
            ("py:function", "colour.sd_to_XYZ"): "generated/colour.sd_to_XYZ.html"
            "#colour.sd_to_XYZ",
        },
    ),
}


def write(project: str, version: str, names: dict[tuple[str, str], str]) -> Path:
    inv = soi.Inventory()
    inv.project, inv.version = project, version
    for (role, name), uri in sorted(names.items()):
        domain, kind = role.split(":")
        inv.objects.append(
            soi.DataObjStr(
                name=name, domain=domain, role=kind, priority="1", uri=uri, dispname="-"
            )
        )
    out = HERE / f"{project}.inv"
    soi.writebytes(out, soi.compress(inv.data_file(contract=True)))
    return out


if __name__ == "__main__":
    for project, (version, names) in NAMES.items():
        print(f"wrote {write(project, version, names)}")
