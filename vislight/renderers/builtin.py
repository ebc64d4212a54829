"""VTK's built-in Phong pipeline, configured from vislight's lights and materials.

This backend computes what VTK's OpenGL2 shaders compute, which departs from
docs/model.md in the ways listed in ``docs/vtk-differences.md`` (only the diffuse
colour times intensity of a light reaches the shader; no Blinn-Phong; no
per-vertex stage; the light's own ambient row is ignored).
What it can express, it expresses:

- scene lights in world coordinates: positional lights with attenuation,
  cone angle and exponent for spots, directional lights for distant ones;
- the ambient term, folded into each actor's ambient colour: VTK adds
  ``k_a C_a`` as if lit by a white ambient light of 1, so vislight writes
  ``R_a * A`` there, with ``A = I_a + sum_i L_i,a`` (exact without scalar
  colouring, exact with it when ``A`` is grey);
- camera-frame lights as VTK camera lights (``DistantLight((0, 0, -1),
  frame="camera")`` as VTK's headlight), which VTK moves with the camera itself;
- each light's ``shadow_strength`` as its ``shadow_attenuation``, used by VTK's
  shadow pass where the plot has one (``plotter.enable_shadows()``);
- each actor's own interpolation (``Lighting(interpolation=None)``) or the
  lighting's, and two-sided lighting;
- an actor that casts no shadow (``vl.set_material(actor, casts_shadows=False)``) is
  left out of VTK's shadow maps: VTK 9's ``vtkShadowMapBakerPass`` draws every visible
  prop into them (the ``OCCLUDER``/``RECEIVER`` keys of VTK 5 are gone), so the actor's
  fragment shader discards its fragments where the baker writes its depth
  (:data:`BAKER_DEPTH`, the line ``vtkShadowMapBakerPass::PreReplaceShaderValues``
  adds); the main pass draws and shadows it as before.
- an ``AmbientLight(occlusion=True)`` as VTK's screen-space ambient occlusion pass
  (``renderer.enable_ssao``: radius the light's ``occlusion_distance``, or a quarter
  of the visible bounds' diagonal where it is infinite; kernel size its ``samples``),
  with an :class:`~vislight.ApproximationWarning`: SSAO sees only the front-most
  surfaces in the depth buffer, within the radius, and darkens the pixel's whole
  colour rather than the ambient term (docs/model.md, "Ambient occlusion").
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pyvista as pv

from vislight.core.diagnostics import actor_label, plain
from vislight.core.lights import Light
from vislight.core.limits import GL_MAX_LIGHT_VALUE, gl_light_scale
from vislight.core.materials import Material
from vislight.kernel.specification import DISTANT, SPOT, pack_lights
from vislight.plots.actors import (
    actor_departures,
    get_casts_shadows,
    get_interpolation,
    get_material,
    has_material,
)
from vislight.renderers.handle import PlotterHandle, unlit_if_lines_only

__all__ = [
    "BuiltinHandle",
    "apply",
    "departures",
    "install_lights",
    "ssao_parameters",
    "to_vtk_light",
    "total_ambient",
]

#: The line ``vtkShadowMapBakerPass::PreReplaceShaderValues`` (VTK 9, OpenGL2) puts into
#: every fragment shader of its pass: the fragment's depth from the light. Present in no
#: other pass, so a replacement of it acts in the shadow maps alone.
BAKER_DEPTH = "gl_FragData[0].r = exp(depthC * ldepth);"
_NO_CAST = "discard; // vislight: casts_shadows=False"

#: VTK treats a cone angle of 90 or more as "not a spot"; docs/model.md's cutoff may
#: be exactly 90 (a hemisphere), which this angle reproduces to 2e-6 in cos.
_MAX_VTK_CONE = 89.9999


def to_vtk_light(light: Light) -> pv.Light:
    """The ``pyvista.Light`` (a ``vtkLight``) closest to a vislight light.

    Examples
    --------
    >>> from vislight import SpotLight
    >>> from vislight.renderers.builtin import to_vtk_light
    >>> to_vtk_light(SpotLight((0, 0, 5), (0, 0, -1), cutoff=25)).cone_angle
    25.0
    """
    if light.kind == "ambient":
        raise TypeError("an AmbientLight has no vtkLight; it is folded into the materials")
    (row,) = pack_lights([light])  # kind, q or l, spot axis u, cos, e, a, b, c
    camera = light.frame == "camera"
    if is_headlight(light):
        vl = pv.Light(light_type="headlight")  # VTK places it at the camera every render
    else:
        vl = pv.Light(light_type="camera light" if camera else "scene light")
    vl.SetAmbientColor(*light.ambient)
    vl.SetDiffuseColor(*light.diffuse)
    vl.SetSpecularColor(*light.specular)
    vl.SetIntensity(light.intensity * gl_light_scale(light))  # float32 in VTK's shaders
    vl.SetShadowAttenuation(light.shadow_strength)  # docs/model.md "Shadows"
    if row[0] == DISTANT:
        vl.SetPositional(False)
        vl.SetPosition(*row[1:4])  # l = -w: VTK's light shines from its position to 0
        vl.SetFocalPoint(0.0, 0.0, 0.0)
    else:
        vl.SetPositional(True)
        vl.SetPosition(*row[1:4])
        vl.SetAttenuationValues(*row[9:12])
        if row[0] == SPOT:
            vl.SetFocalPoint(*(row[1:4] + row[4:7]))
            vl.SetConeAngle(min(light.cutoff, _MAX_VTK_CONE))
            vl.SetExponent(row[8])
        else:
            vl.SetFocalPoint(*(row[1:4] + np.array([0.0, 0.0, -1.0])))
            vl.SetConeAngle(180.0)  # >= 90: a point light, no cone
    return vl


def is_headlight(light: Light) -> bool:
    """Whether ``light`` is VTK's headlight: a camera-frame distant light along the view.

    Examples
    --------
    >>> from vislight import DistantLight
    >>> is_headlight(DistantLight((0, 0, -1), frame="camera"))
    True
    """
    return (
        light.kind == "distant"
        and light.frame == "camera"
        and bool(np.allclose(light.direction, (0.0, 0.0, -1.0), rtol=0.0, atol=1e-12))
    )


def install_lights(renderer: Any, lighting: Any) -> None:
    """Replace a renderer's lights by scene lights made from ``lighting``'s lights.

    Ambient lights have no vtkLight (they are folded into the materials). With no other
    light a zero-intensity one is added: it keeps VTK's lit shader path (without any
    light VTK draws ambient + diffuse colour unlit, and ``normalVCVSOutput`` is not
    declared for the shader backend). Also sets two-sided lighting.
    """
    renderer.RemoveAllLights()
    renderer.AutomaticLightCreationOff()
    count = 0
    for light in lighting.lights:
        if light.kind != "ambient":
            renderer.AddLight(to_vtk_light(light))
            count += 1
    if count == 0:
        renderer.AddLight(pv.Light(light_type="scene light", intensity=0.0))
    renderer.SetTwoSidedLighting(lighting.two_sided)


def total_ambient(lights: tuple[Light, ...]) -> np.ndarray:
    """``A = I_a + sum_i L_i,a``: all the ambient light a point receives.

    Ambient rows are never attenuated (docs/model.md, "The colour of a point").
    """
    total = np.zeros(3)
    for light in lights:
        total += light.matrix[0]
    return np.minimum(total, GL_MAX_LIGHT_VALUE)  # float32 uniforms (vislight.core.limits)


@dataclasses.dataclass
class _ActorState:
    actor: Any
    prop: pv.Property  # the property as it was before apply
    material: Material
    own_interpolation: int = 1  # the actor's own VTK interpolation code
    written: int | None = None  # the code this backend wrote, if any


def ssao_parameters(renderer: Any, light: Any) -> tuple[float, int]:
    """VTK's SSAO radius and kernel size for an occluding ambient light: its
    ``occlusion_distance`` (a quarter of the visible bounds' diagonal where infinite)
    and its ``samples``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import AmbientLight
    >>> pl = pv.Plotter(off_screen=True)
    >>> ssao_parameters(pl.renderer, AmbientLight(occlusion=True, occlusion_distance=0.5))
    (0.5, 16)
    """
    radius = light.occlusion_distance
    if not np.isfinite(radius):
        b = np.asarray(renderer.ComputeVisiblePropBounds(), dtype=np.float64)
        diag = float(np.linalg.norm(b[1::2] - b[::2])) if b[0] <= b[1] else 1.0
        radius = 0.25 * diag if np.isfinite(diag) and diag > 0 else 1.0
    return float(radius), int(light.samples)


class BuiltinHandle(PlotterHandle):
    """What :func:`apply` did to a plotter, so it can be updated and undone."""

    def __init__(self, plotter: Any, lighting: Any) -> None:
        self._no_cast: dict[int, Any] = {}  # id -> actor left out of VTK's shadow maps
        super().__init__(plotter, lighting)
        #: id(renderer) -> (renderer, its SSAO pass's (radius, kernel size) before, or None)
        self._ssao: dict[int, tuple[Any, tuple[float, int] | None]] = {}
        self.update()

    def _sync_casters(self, ren: Any) -> None:
        """Leave the actors that cast no shadow out of VTK's shadow maps (and put back
        those that cast one again): a post-replacement of :data:`BAKER_DEPTH`."""
        for actor in ren.GetActors():
            key = id(actor)
            sp = actor.GetShaderProperty() if hasattr(actor, "GetShaderProperty") else None
            if sp is None:
                continue
            if not get_casts_shadows(actor) and key not in self._no_cast:
                sp.AddFragmentShaderReplacement(BAKER_DEPTH, False, _NO_CAST, False)
                self._no_cast[key] = actor
            elif get_casts_shadows(actor) and key in self._no_cast:
                sp.ClearFragmentShaderReplacement(BAKER_DEPTH, False)
                del self._no_cast[key]

    def _warn_enclosed(self, ren: Any) -> None:
        """Warn about a closed caster around a spot light when VTK's shadow maps are on
        (VTK bakes maps for spot and directional lights alone)."""
        from vislight.core.diagnostics import LightingWarning

        passes = getattr(ren, "_render_passes", None)
        spots = [x for x in self.lighting.lights if x.kind == "spot"]
        if getattr(passes, "_shadow_map_pass", None) is None or not spots:
            return
        from vislight.core.lights import SpotLight, resolve_lights
        from vislight.shadows.enclosure import enclosure_messages
        from vislight.shadows.visibility import _caster_mesh, casters

        meshes = [m for m in (_caster_mesh(a) for a in casters(ren)[1]) if m is not None]
        world = resolve_lights(list(self.lighting.lights), ren.GetActiveCamera())
        for message in enclosure_messages(meshes, world, backend="vtk", only=(SpotLight,)):
            self._warn(message, stacklevel=5, category=LightingWarning)

    def _occlusion(self, lighting: Any) -> None:
        """Map an occluding ambient light to VTK's SSAO pass on every renderer."""
        occluding = [
            (i, x) for i, x in enumerate(lighting.lights) if x.kind == "ambient" and x.occlusion
        ]
        for state in self._renderers:
            ren = state.renderer
            passes = getattr(ren, "_render_passes", None)
            if passes is None or not hasattr(ren, "enable_ssao"):
                continue
            current = getattr(passes, "_ssao_pass", None)
            if not occluding:
                if id(ren) in self._ssao:  # a previous update turned it on: undo
                    self._restore_ssao(*self._ssao.pop(id(ren)))
                continue
            i, light = occluding[0]
            radius, kernel = ssao_parameters(ren, light)
            if id(ren) not in self._ssao:
                before = (
                    None
                    if current is None
                    else (float(current.GetRadius()), int(current.GetKernelSize()))
                )
                self._ssao[id(ren)] = (ren, before)
            if current is not None and (
                float(current.GetRadius()),
                int(current.GetKernelSize()),
            ) == (float(radius), int(kernel)):
                # the plot's own SSAO pass, as Lighting.from_plotter read it: PyVista's
                # picture, unchanged (nothing to warn about)
                continue
            if current is None:
                ren.enable_ssao(radius=radius, kernel_size=kernel)
            else:
                current.SetRadius(radius)
                current.SetKernelSize(kernel)
            self._warn(
                f"lights[{i}]: occlusion drawn by VTK's screen-space ambient occlusion "
                f"(SSAO, radius {plain(radius)}, kernel size {kernel}): it sees only the "
                "front-most surfaces on screen, within the radius, and darkens the "
                "pixel's whole colour, not the ambient term; use backend='shader' or "
                "'raytrace' for docs/model.md's occlusion",
                stacklevel=5,
            )
            if len(occluding) > 1:
                self._warn(
                    f"lights[{occluding[1][0]}]: VTK has one SSAO pass per renderer: only "
                    f"lights[{i}]'s occlusion settings are drawn",
                    stacklevel=5,
                )

    @staticmethod
    def _restore_ssao(ren: Any, before: tuple[float, int] | None) -> None:
        passes = getattr(ren, "_render_passes", None)
        current = getattr(passes, "_ssao_pass", None)
        if before is None:
            if current is not None:
                ren.disable_ssao()
        elif current is not None:
            current.SetRadius(before[0])
            current.SetKernelSize(before[1])

    def remove(self) -> None:
        """Restore what VTK had before: shadow maps, the SSAO pass and the actors left
        out of the shadow maps."""
        for actor in self._no_cast.values():
            actor.GetShaderProperty().ClearFragmentShaderReplacement(BAKER_DEPTH, False)
        self._no_cast.clear()
        for ren, before in self._ssao.values():
            self._restore_ssao(ren, before)
        self._ssao.clear()
        super().remove()

    def _lit_actors(self, ren: Any):
        for index, actor in enumerate(ren.GetActors()):
            prop = actor.GetProperty()
            if prop is None or not prop.GetLighting():
                continue  # lighting off: stays unlit
            yield index, actor

    def update(self) -> None:
        """Re-read the lighting and write it into VTK again."""
        lighting = self.lighting
        for problem in departures(lighting):
            self._warn(problem, stacklevel=4)
        self._occlusion(lighting)
        ambient = total_ambient(lighting.lights)
        codes = {"flat": 0, "gouraud": 1, "phong": 2}
        for state in self._renderers:
            ren = state.renderer
            install_lights(ren, lighting)
            self._sync_casters(ren)
            self._warn_enclosed(ren)
            for index, actor in self._lit_actors(ren):
                if unlit_if_lines_only(actor, self._unlit):
                    continue  # docs/model.md, "Lines and vertices": unlit
                key = id(actor)
                prop = actor.GetProperty()
                if key not in self._actors:
                    saved = pv.Property()
                    saved.DeepCopy(prop)
                    self._actors[key] = _ActorState(
                        actor, saved, get_material(actor), prop.GetInterpolation()
                    )
                elif has_material(actor):
                    self._actors[key].material = get_material(actor)
                st = self._actors[key]
                material = st.material
                # the actor's own interpolation: the property's, unless it is what we wrote
                current = prop.GetInterpolation()
                if st.written is None or current != st.written:
                    st.own_interpolation = current
                name = get_interpolation(
                    actor, lighting.interpolation, vtk_interpolation=st.own_interpolation
                )
                label = actor_label(actor, index)
                for problem in actor_departures(
                    actor, index, backend="vtk", renderer=ren, edges=False, prop=st.prop
                ):
                    self._warn(problem, stacklevel=4)
                if name == "gouraud" and lighting.interpolation is None:  # else departures()
                    self._warn(
                        f"{label}: interpolation 'gouraud': VTK's OpenGL2 mapper has no "
                        "per-vertex stage and renders per-fragment Phong; use "
                        "backend='shader' for Gouraud",
                        stacklevel=4,
                    )
                if material.shininess > prop.GetSpecularPowerMaxValue():
                    cap = prop.GetSpecularPowerMaxValue()
                    self._warn(
                        f"{label}: VTK clamps specular power to {plain(cap)}: shininess "
                        f"{plain(material.shininess)} renders as {plain(cap)}; "
                        "use backend='shader'",
                        stacklevel=4,
                    )
                material.to_property(prop)
                _fold_ambient(prop, material, ambient)
                if current != codes[name]:
                    prop.SetInterpolation(codes[name])
                    st.written = codes[name]
        self.plotter.render() if _has_window(self.plotter) else None

    def _restore_actor(self, state: _ActorState) -> None:
        state.actor.GetProperty().DeepCopy(state.prop)


def departures(lighting: Any) -> list[str]:
    """What of ``lighting`` VTK's built-in pipeline cannot express (docs/vtk-differences.md)."""
    out = []
    if lighting.model == "blinn-phong":
        out.append("VTK's built-in pipeline has no Blinn-Phong: it renders Phong (r.v)^alpha")
    if lighting.interpolation == "gouraud":
        out.append(
            "VTK's OpenGL2 mapper has no per-vertex (Gouraud) stage: it renders per-fragment "
            "Phong; use backend='shader' for Gouraud"
        )
    lit = [(i, x) for i, x in enumerate(lighting.lights) if x.kind != "ambient"]
    for i, light in lit:
        if not np.array_equal(light.specular, light.diffuse):
            out.append(
                f"lights[{i}]: VTK uses the diffuse row {plain(light.diffuse)} for the specular "
                f"term too; the specular row {plain(light.specular)} is ignored"
            )
    if len(lit) == 1 and is_headlight(lit[0][1]):
        out.append(
            f"lights[{lit[0][0]}]: VTK draws a lone headlight with diffuse max(n.z, 0) and "
            "specular pow(n.z, alpha) in view coordinates, not docs/model.md's (r.v)^alpha "
            "(docs/vtk-differences.md); use backend='shader' for the model"
        )
    return out


def _fold_ambient(prop: Any, material: Material, ambient: np.ndarray) -> None:
    """Write ``R_a * A`` into VTK's ambient term ``k_a * C_a``."""
    peak = float(ambient.max())
    ka = material.ambient_coefficient * peak
    if ka <= 0:
        prop.SetAmbient(0.0)
        return
    color = np.asarray(prop.GetAmbientColor()) * ambient / peak
    prop.SetAmbient(ka)
    prop.SetAmbientColor(*color)


def _has_window(plotter: Any) -> bool:
    return getattr(plotter, "_rendered", False) and plotter.render_window is not None


def apply(plotter: Any, lighting: Any) -> BuiltinHandle:
    """Configure VTK's built-in pipeline of every renderer of ``plotter``."""
    return BuiltinHandle(plotter, lighting)
