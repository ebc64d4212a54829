"""Files: atomic output (:mod:`~vislight.io.output`), mesh files
(:mod:`~vislight.io.meshfile`) and time series (:mod:`~vislight.io.series`).
Imports only :mod:`vislight.core`.
"""
