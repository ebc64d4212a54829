"""Backend ``"shader"``: docs/model.md in vislight's own GLSL through VTK shader replacements.

``lighting.apply(plotter, backend="shader")`` gives every lit surface actor of
every renderer of ``plotter`` the source of :mod:`vislight.renderers.glsl`,
generated for exactly the scene's light kinds and terms, and feeds it:

- *values* (light matrices, attenuation, cone, the total ambient light, each
  actor's material matrix and shininess) as custom uniforms, written when the
  lighting changes (:meth:`ShaderHandle.update`) or an actor's material or
  property changes;
- *geometry* (light positions, directions and spot axes transformed from world
  to view coordinates, and whether the projection is parallel) at the start of
  every render of each renderer (an observer on its ``StartEvent``), so moving
  the camera or a light re-renders correctly.

Where a light row or an actor's material carries a spectrum (and the actor is
not coloured by scalars), the light uniforms of that actor are the spectral
products of each (light, material) pair (:func:`vislight.exact_lights`) and its
material uniforms white (:func:`vislight.renderers.glsl.effective`): spectrally
exact direct light for the price of different uniform values per actor.

Values only ever change uniforms, never the source, so they never recompile.
The source changes only when the structure does (a light kind added, an
attenuation leaving ``(1, 0, 0)``, a specular row becoming non-zero, the model,
interpolation or two-sidedness).

VTK's renderers keep VTK lights converted as the built-in backend converts
them (:func:`vislight.renderers.builtin.to_vtk_light`), so that actors this
backend does not shade (points and wireframe representations, meshes of
lines or vertices only) still get VTK's
approximation, and VTK keeps declaring ``normalVCVSOutput``; a scene with only
ambient light gets one zero-intensity VTK light. Actors whose lighting is off
stay unlit. :meth:`ShaderHandle.remove` restores VTK's own shaders, lights and
settings.

A replaced ``//VTK::Light::Impl`` drops VTK's shadow-map pass: shadows come
from the ray tracer (see ``docs/shader.md``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import vtk

from ..actors import actor_departures, get_interpolation, get_material
from ..light_kernel import specular_exponent
from ..lights import AmbientLight, DistantLight, SpotLight, resolve_lights
from ..limits import gl_light_scale
from ..materials import Material
from . import glsl
from .builtin import install_lights, total_ambient
from .handle import PlotterHandle, unlit_if_lines_only

__all__ = ["ShaderHandle", "apply", "light_values", "material_values", "view_geometry"]

_FEATURE = "vislight"
_STAGES = {
    "vertex": vtk.vtkShader.Vertex,
    "fragment": vtk.vtkShader.Fragment,
    "geometry": vtk.vtkShader.Geometry,
}
_SURFACE = 2  # VTK_SURFACE
_VTK_FLAT, _VTK_PHONG = 0, 2
#: f_spot's cone for a general slot holding a light without one: always inside.
_NO_CONE = -2.0


def light_values(lighting: Any, spec: glsl.ShaderSpec) -> dict[str, Any]:
    """The view-independent light uniforms of ``spec`` (name -> value).

    ``lighting`` is a :class:`~vislight.Lighting` or the per-actor
    :class:`~vislight.renderers.glsl.ActorLighting` of
    :func:`~vislight.renderers.glsl.effective` (rows = spectral products).

    Examples
    --------
    >>> from vislight import AmbientLight, Lighting, PointLight
    >>> from vislight.renderers.glsl import spec_for
    >>> lighting = Lighting([AmbientLight(0.2), PointLight(ambient=0.1)])
    >>> light_values(lighting, spec_for(lighting))["vl_A"].round(3).tolist()
    [0.3, 0.3, 0.3]
    """
    out: dict[str, Any] = {"vl_A": total_ambient(lighting.lights)}
    lights = [x for x in lighting.lights if not isinstance(x, AmbientLight)]
    for i, (light, ls) in enumerate(zip(lights, spec.lights, strict=True)):
        m = light.matrix * gl_light_scale(light, f"lights[{i}]")  # float32 uniforms
        out[f"vl_Ld{i}"] = m[1]
        if ls.specular:
            out[f"vl_Ls{i}"] = m[2]
        if ls.attenuated:
            out[f"vl_att{i}"] = np.asarray(light.attenuation)
        if ls.kind in ("spot", "general"):
            is_spot = isinstance(light, SpotLight)
            out[f"vl_cos{i}"] = light.cos_cutoff if is_spot else _NO_CONE
            out[f"vl_exp{i}"] = light.exponent if is_spot else 0.0
    return out


def view_geometry(lighting: Any, spec: glsl.ShaderSpec, camera: Any) -> dict[str, Any]:
    """The view-dependent uniforms: light geometry in view coordinates of ``camera``.

    Positions map by the camera's view transform ``M``; directions by its
    rotation (docs/model.md, "Normals under a model-view matrix": shade in eye
    coordinates). Distant lights give
    ``l = -normalize(w)``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import Lighting, PointLight
    >>> from vislight.renderers.glsl import spec_for
    >>> cam = pv.Camera()
    >>> cam.position, cam.focal_point = (0, 0, 10), (0, 0, 0)
    >>> lighting = Lighting([PointLight((0, 0, 4))])
    >>> view_geometry(lighting, spec_for(lighting), cam)["vl_P0"].round(6).tolist()
    [0.0, 0.0, -6.0]
    """
    view = _matrix(camera.GetViewTransformMatrix())
    rot, shift = view[:3, :3], view[:3, 3]
    out: dict[str, Any] = {"vl_parallel": 1.0 if camera.GetParallelProjection() else 0.0}
    # camera-frame lights placed at this camera (docs/model.md), every render
    lights = [
        x for x in resolve_lights(lighting.lights, camera) if not isinstance(x, AmbientLight)
    ]
    for i, (light, ls) in enumerate(zip(lights, spec.lights, strict=True)):
        if isinstance(light, DistantLight):
            l_vc = _unit(rot @ -light.direction)
            if ls.kind == "general":
                out[f"vl_Q{i}"] = np.append(l_vc, 0.0)
            else:
                out[f"vl_W{i}"] = l_vc
        else:
            q_vc = rot @ light.position + shift
            if ls.kind == "general":
                out[f"vl_Q{i}"] = np.append(q_vc, 1.0)
            else:
                out[f"vl_P{i}"] = q_vc
        if ls.kind in ("spot", "general"):
            axis = light.direction if isinstance(light, SpotLight) else np.array([0.0, 0, -1])
            out[f"vl_U{i}"] = _unit(rot @ axis)
    return out


def material_values(lighting: Any, material: Material, spec: glsl.ShaderSpec) -> dict[str, Any]:
    """An actor's material uniforms: ``R`` rows, coefficients and the specular exponent.

    Examples
    --------
    >>> from vislight import Lighting, Material, PointLight
    >>> from vislight.renderers.glsl import spec_for
    >>> lighting = Lighting([PointLight()], model="blinn-phong", blinn_scale=4)
    >>> m = Material(shininess=10)
    >>> material_values(lighting, m, spec_for(lighting, m))["vl_shin"]  # k alpha
    40.0
    """
    out: dict[str, Any] = {
        "vl_matA": material.ambient,
        "vl_matD": material.diffuse,
        "vl_ka": material.ambient_coefficient,
        "vl_kd": material.diffuse_coefficient,
    }
    if spec.has_specular:
        out["vl_matS"] = material.specular
        # alpha, or k alpha (docs/model.md, "The colour of a point"): the light kernel's
        out["vl_shin"] = specular_exponent(
            lighting.model, material.shininess, lighting.blinn_scale
        )
    return out


def _has_surfaces(mapper: Any) -> bool:
    """Whether a mapper draws polygons (line and vertex data keep VTK's lighting)."""
    if mapper is None:
        return False
    data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
    if data is None or not data.IsA("vtkPolyData") or data.GetNumberOfCells() == 0:
        return True  # grids draw their surface; an empty input may fill later
    return data.GetNumberOfPolys() + data.GetNumberOfStrips() > 0


def _matrix(m: Any) -> np.ndarray:
    return np.array([[m.GetElement(r, c) for c in range(4)] for r in range(4)])


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def _scalar_colored(mapper: Any) -> bool:
    """Whether VTK colours the mapper's surface by scalars (vtkMapper's own test).

    Scalar visibility on and scalars found for the mapper's scalar mode and
    array; an input that is not a ``vtkDataSet`` (composite data) counts as
    coloured, so that it keeps the RGB path, which is right either way.
    """
    if mapper is None or not mapper.GetScalarVisibility():
        return False
    data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
    if data is None:
        return False
    if not data.IsA("vtkDataSet"):
        return True
    scalars = vtk.vtkAbstractMapper.GetAbstractScalars(
        data, mapper.GetScalarMode(), mapper.GetArrayAccessMode(), mapper.GetArrayId(),
        mapper.GetArrayName(), vtk.reference(0),
    )  # fmt: skip
    return scalars is not None


@dataclasses.dataclass
class _ActorState:
    actor: Any
    interpolation: int  # the actor's own (the property's before apply, or changed since)
    written: int | None = None  # the interpolation code this backend wrote
    spec: glsl.ShaderSpec | None = None
    types: dict[str, str] = dataclasses.field(default_factory=dict)
    material: Material | None = None
    lighting: glsl.ActorLighting | None = None  # the rows its uniforms carry
    token: tuple = ()
    keys: list = dataclasses.field(default_factory=list)


class ShaderHandle(PlotterHandle):
    """What :func:`apply` did to a plotter, so it can be updated and undone.

    Parameters
    ----------
    plotter : pyvista.Plotter
    lighting : Lighting
    specialize : bool
        ``True`` (the default) generates code for exactly the scene's light
        kinds and terms; ``False`` gives every light a general slot (the
        everything-enabled shader, for comparison).
    """

    def __init__(self, plotter: Any, lighting: Any, *, specialize: bool = True) -> None:
        if not isinstance(specialize, bool):
            raise TypeError(f"specialize must be True or False, got {specialize!r}")
        self.specialize = specialize
        self._removed = False
        super().__init__(plotter, lighting, on_start=self._on_start)
        try:
            self.update()
        except Exception:
            self.remove()  # leave the plotter as it was
            raise

    # --- structure ------------------------------------------------------
    def spec_for(
        self, material: Material | None, *, scalar_colors: bool = False
    ) -> glsl.ShaderSpec:
        """The shader structure this handle uses for an actor with ``material``.

        It follows the rows the actor's uniforms carry (:meth:`effective`): with
        spectra, a light has specular code where its specular product is non-zero.
        """
        spec = glsl.spec_for(*glsl.effective(self.lighting, material, scalar_colors=scalar_colors))
        return spec if self.specialize else glsl.general_spec(spec)

    def effective(self, actor: Any) -> tuple[glsl.ActorLighting, Material] | None:
        """The lighting and material whose rows ``actor``'s uniforms carry (``None``: unshaded).

        ``lighting.spectral`` is True where they are the spectral products
        (:func:`vislight.exact_lights`) and the material is white.
        """
        state = self._actors.get(id(actor))
        if state is None or state.spec is None or state.lighting is None:
            return None
        assert state.material is not None
        return state.lighting, state.material

    def source(self, actor: Any) -> str | None:
        """The generated GLSL lighting ``actor`` (``None`` if this handle does not shade it)."""
        state = self._actors.get(id(actor))
        return None if state is None or state.spec is None else glsl.source(state.spec)

    def shaded_actors(self) -> list[Any]:
        """The actors this handle currently shades."""
        return [s.actor for s in self._actors.values() if s.spec is not None]

    # --- updates --------------------------------------------------------
    def update(self) -> None:
        """Re-read the lighting: VTK's lights, every actor's uniforms (and source if needed)."""
        if self._removed:
            return
        lighting = self.lighting
        for state in self._renderers:
            install_lights(state.renderer, lighting)
        for state in list(self._actors.values()):
            state.token = ()  # re-read every material, rewrite every uniform
        for rstate in self._renderers:
            self._sync(rstate.renderer)
        if getattr(self.plotter, "_rendered", False) and self.plotter.render_window is not None:
            self.plotter.render()

    def _on_start(self, renderer: Any, _event: str) -> None:
        if not self._removed:
            self._sync(renderer)

    def _sync(self, ren: Any) -> None:
        """Bring the actors of ``ren`` up to date and feed this frame's view geometry."""
        cam = ren.GetActiveCamera()
        geometry: dict[glsl.ShaderSpec, dict[str, Any]] = {}
        actors = ren.GetActors()
        actors.InitTraversal()
        for index in range(actors.GetNumberOfItems()):
            actor = actors.GetNextActor()
            state = self._sync_actor(actor, index, ren)
            if state is None or state.spec is None:
                continue
            spec = state.spec
            if spec not in geometry:
                geometry[spec] = view_geometry(self.lighting, spec, cam)
            self._set(state, geometry[spec])

    def _sync_actor(self, actor: Any, index: int = 0, ren: Any = None) -> _ActorState | None:
        prop = actor.GetProperty()
        wanted = (
            prop is not None
            and bool(prop.GetLighting())
            and prop.GetRepresentation() == _SURFACE
            and _has_surfaces(actor.GetMapper())
        )
        key = id(actor)
        state = self._actors.get(key)
        if not wanted:
            unlit_if_lines_only(actor, self._unlit)  # docs/model.md, "Lines and vertices"
            if state is not None and state.spec is not None:
                self._teardown(state)
            return state
        if state is None:
            state = _ActorState(actor, prop.GetInterpolation())
            self._actors[key] = state
        current = prop.GetInterpolation()
        if state.written is None or current != state.written:  # the actor's own, maybe new
            state.interpolation = current
            for problem in actor_departures(
                actor, index, backend="shader", renderer=ren, edges=False
            ):
                self._warn(problem, stacklevel=5)
        colored = _scalar_colored(actor.GetMapper())
        token = (id(getattr(actor, "_vislight_material", None)), prop.GetMTime(), colored)
        if token == state.token and state.spec is not None:
            return state
        # the rows this actor's uniforms carry: spectral products, or the RGB rows
        lit, material = glsl.effective(self.lighting, get_material(actor), scalar_colors=colored)
        assert material is not None
        name = get_interpolation(
            actor, self.lighting.interpolation, vtk_interpolation=state.interpolation
        )
        lit = dataclasses.replace(lit, interpolation=name)  # this actor's interpolation
        spec = glsl.spec_for(lit, material)
        if not self.specialize:
            spec = glsl.general_spec(spec)
        if spec != state.spec:
            self._install(state, spec)
        state.material, state.lighting = material, lit
        interp = _VTK_FLAT if name == "flat" else _VTK_PHONG
        if prop.GetInterpolation() != interp:
            prop.SetInterpolation(interp)  # flat: VTK uploads no point normals
            state.written = interp
        self._set(state, light_values(lit, spec))
        self._set(state, material_values(lit, material, spec))
        state.token = (token[0], prop.GetMTime(), colored)
        return state

    def _install(self, state: _ActorState, spec: glsl.ShaderSpec) -> None:
        """Replace an actor's vislight source and uniform list by those of ``spec``."""
        self._clear(state)
        actor = state.actor
        sp = actor.GetShaderProperty()
        for (stage, original, first), code in glsl.replacements(spec).items():
            if hasattr(actor, "add_shader_replacement"):  # pyvista >= 0.48 tracks conflicts
                try:
                    actor.add_shader_replacement(
                        stage, original, code, replace_first=first, _feature_name=_FEATURE
                    )
                except ValueError as error:
                    self._clear(state)
                    raise ValueError(
                        f"backend 'shader' cannot light this actor: another shader feature "
                        f"already replaces {original!r} in its {stage} shader ({error})"
                    ) from error
            else:
                sp.AddShaderReplacement(_STAGES[stage], original, first, code, False)
            state.keys.append((stage, original, first))
        state.spec = spec
        state.types = glsl.uniform_types(spec)
        zero = {"vec3": (0.0, 0.0, 0.0), "vec4": (0.0, 0.0, 0.0, 0.0), "float": 0.0}
        self._set(state, {name: zero[t] for name, t in state.types.items()})

    def _set(self, state: _ActorState, values: dict[str, Any]) -> None:
        sp = state.actor.GetShaderProperty()
        assert state.spec is not None
        lists = [sp.GetFragmentCustomUniforms()]
        if "vertex" in state.spec.stages:
            lists.append(sp.GetVertexCustomUniforms())
        types = state.types
        for name, value in values.items():
            t = types.get(name)
            if t is None:
                continue
            for uniforms in lists:
                if t == "float":
                    uniforms.SetUniformf(name, float(value))
                elif t == "vec3":
                    uniforms.SetUniform3f(name, [float(x) for x in value])
                else:
                    uniforms.SetUniform4f(name, [float(x) for x in value])

    def _clear(self, state: _ActorState) -> None:
        """Remove vislight's replacements and uniforms from an actor."""
        actor = state.actor
        sp = actor.GetShaderProperty()
        if state.keys:
            if hasattr(actor, "clear_shader_replacements"):
                actor.clear_shader_replacements(_feature_name=_FEATURE)
            else:
                for stage, original, first in state.keys:
                    sp.ClearShaderReplacement(_STAGES[stage], original, first)
        state.keys = []
        for name in state.types:
            sp.GetFragmentCustomUniforms().RemoveUniform(name)
            sp.GetVertexCustomUniforms().RemoveUniform(name)
        state.types = {}
        state.spec = None

    def _teardown(self, state: _ActorState) -> None:
        self._clear(state)
        prop = state.actor.GetProperty()
        if prop is not None and prop.GetInterpolation() != state.interpolation:
            prop.SetInterpolation(state.interpolation)
        state.token = ()

    def remove(self) -> None:
        """Restore VTK's own shaders, lights and settings."""
        if self._removed:
            return
        self._removed = True
        super().remove()

    def _restore_actor(self, state: _ActorState) -> None:
        self._teardown(state)


def apply(plotter: Any, lighting: Any, *, specialize: bool = True) -> ShaderHandle:
    """Light every surface actor of ``plotter`` with vislight's generated GLSL.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    >>> actor = pl.add_mesh(pv.Sphere())
    >>> handle = vl.Lighting([vl.PointLight((1, 1, 3))]).apply(pl, backend="shader")
    >>> handle.shaded_actors() == [actor]
    True
    >>> pl.close()
    """
    return ShaderHandle(plotter, lighting, specialize=specialize)
