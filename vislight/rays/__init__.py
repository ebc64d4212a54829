"""Rays: Embree's C API (:mod:`~vislight.rays.rtc`), the adapter from a scene
(:mod:`~vislight.rays.embree`), thread policy (:mod:`~vislight.rays.threads`) and the one
ray-origin offset (:mod:`~vislight.rays.optics`, :mod:`~vislight.rays._optics_jit`), used
by the shadows and the ray tracer alike.
"""
