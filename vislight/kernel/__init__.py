"""The light kernel: docs/model.md's local model, once.

:mod:`~vislight.kernel.specification` is the numpy specification every compiled form is held
to; :mod:`~vislight.kernel.compiled` is its compiled form; :mod:`~vislight.kernel.model` is the
reference (:func:`vislight.shade`, :func:`vislight.shade_terms`) built on it. Imports only
:mod:`vislight.core`.
"""
