"""The values and the maths every other wing stands on.

Validation (:mod:`~vislight.core.validate`), the warnings (:mod:`~vislight.core.diagnostics`),
geometry (the normal matrix), colour encodings and CIEDE2000 (:mod:`~vislight.core.color`),
spectra (:mod:`~vislight.core.spectra`), the lights and materials as the course's 3x3
matrices (:mod:`~vislight.core.lights`, :mod:`~vislight.core.materials`) and the stated
limits (:mod:`~vislight.core.limits`). This wing imports nothing else of vislight.
"""
