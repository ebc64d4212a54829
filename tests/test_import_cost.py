"""``import vislight`` costs nothing beyond ``import pyvista``: the package is lazy
(PEP 562), so its backends, numba and the rest of VTK load when first used."""

from __future__ import annotations

import json
import subprocess
import sys

_PROBE = """
import json, sys
import pyvista
before = set(sys.modules)
import vislight
after_import = sorted(set(sys.modules) - before)
vislight.Lighting  # one public name: its module and the modules below it
after_touch = sorted(set(sys.modules) - before)
print(json.dumps([after_import, after_touch]))
"""


def _probe() -> tuple[list[str], list[str]]:
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True, timeout=120
    )
    first, second = json.loads(out.stdout.strip().splitlines()[-1])
    return first, second


def test_import_vislight_loads_only_the_package():
    first, second = _probe()
    assert first == ["vislight"]
    # a light set-up needs neither numba, nor Embree, nor a renderer
    heavy = [m for m in second if m.split(".")[0] in ("numba", "llvmlite", "embreex", "vtk")]
    assert heavy == []
    assert not any(
        m.startswith("vislight.renderers.")
        and m != "vislight.renderers.lighting"
        and m != "vislight.renderers.registry"
        for m in second
    ), second
