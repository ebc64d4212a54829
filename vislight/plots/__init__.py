"""What a PyVista plot holds, read as vislight sees it.

Materials on actors (:mod:`~vislight.plots.actors`), VTK's lights as vislight lights
(:mod:`~vislight.plots.conversion`), the effects a scene asks for
(:mod:`~vislight.plots.effects`), the scene as arrays (:mod:`~vislight.plots.scene`),
textures, overlays, read-back and the rule for non-finite points.
"""
