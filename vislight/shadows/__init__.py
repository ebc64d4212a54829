"""Shadows: which lights reach which points, as data and for the shader's frame.

:mod:`~vislight.shadows.visibility` holds :func:`vislight.visibility` and
:func:`vislight.shadow_mask`; :mod:`~vislight.shadows._kernels` the compiled shadow pass.
"""
