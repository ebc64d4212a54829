"""The products built on the renderers: the ``vislight`` command (:mod:`~vislight.apps.cli`),
the default scene (:mod:`~vislight.apps.demo`), report figures, scene files and batches,
the lab, the study and the teaching figures (``vl.teach``, ``vl.lab``, ``vl.study``,
``vl.batch``).
"""
