"""The lighting lab: every formula of the model live in the browser, on trame.

``vislight lab`` serves it; :class:`~vislight.apps.lab.app.Lab` builds it (also inside
Jupyter). The modules, one concept each:

- :mod:`vislight.apps.lab.state`: every control, its URL query parameter, and the
  :class:`~vislight.Lighting` it means;
- :mod:`vislight.apps.lab.views`: the meshes, the off-screen plotters of the two views
  (one camera), and their CIEDE2000 difference from the exact reference;
- :mod:`vislight.apps.lab.terms`: the point under the cursor: ``n, l, v, r, h`` and every
  term of the sum with its numbers substituted;
- :mod:`vislight.apps.lab.app`: the trame page, its bindings and the server.

Importing this package imports neither trame nor VTK; the submodules do what they need.
"""

from __future__ import annotations

from vislight.apps.lab.state import PARAMETERS, LabError, LabState, parse_query

__all__ = ["PARAMETERS", "LabError", "LabState", "parse_query"]
