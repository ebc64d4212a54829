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

Shadows: every light with ``shadows=True`` casts exact per-pixel shadows (the
visibility of the point under each pixel, traced with Embree at the start of each
render and read by the GLSL from a texture; :mod:`vislight.shadows.visibility`,
``docs/shader.md``, "Shadows"). VTK's shadow-map pass, which cannot shade this GLSL,
is paused while the backend is applied.
"""

from __future__ import annotations

import dataclasses
import weakref
from typing import Any

import numpy as np
from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonCore import VTK_OBJECT, VTK_UNSIGNED_CHAR, reference, vtkCommand
from vtkmodules.vtkRenderingCore import vtkAbstractMapper
from vtkmodules.vtkRenderingOpenGL2 import vtkShader, vtkTextureObject

from vislight.core.diagnostics import actor_label
from vislight.core.lights import AmbientLight, resolve_lights
from vislight.core.materials import Material
from vislight.core.validate import as_bool
from vislight.plots.actors import actor_departures, get_interpolation, get_material
from vislight.renderers import glsl
from vislight.renderers.builtin import install_lights
from vislight.renderers.glsl import light_values, material_values, view_geometry
from vislight.renderers.handle import PlotterHandle, unlit_if_lines_only

__all__ = ["ShaderHandle", "apply", "light_values", "material_values", "view_geometry"]

_FEATURE = "vislight"
_STAGES = {
    "vertex": vtkShader.Vertex,
    "fragment": vtkShader.Fragment,
    "geometry": vtkShader.Geometry,
}
_SURFACE = 2  # VTK_SURFACE
_VTK_FLAT, _VTK_PHONG = 0, 2


def _has_surfaces(mapper: Any) -> bool:
    """Whether a mapper draws polygons (line and vertex data keep VTK's lighting)."""
    if mapper is None:
        return False
    data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
    if data is None or not data.IsA("vtkPolyData") or data.GetNumberOfCells() == 0:
        return True  # grids draw their surface; an empty input may fill later
    return data.GetNumberOfPolys() + data.GetNumberOfStrips() > 0


def _tiled_viewport(ren: Any) -> tuple[int, int, int, int]:
    """``(width, height, x0, y0)`` of the renderer's viewport as this render draws it."""
    w, h, x0, y0 = [0], [0], [0], [0]
    ren.GetTiledSizeAndOrigin(w, h, x0, y0)
    return max(1, int(w[0])), max(1, int(h[0])), int(x0[0]), int(y0[0])


def _composite(mapper: Any) -> bool:
    """Whether ``mapper`` draws composite data (``vtkCompositePolyDataMapper``).

    Its batched helper sets each block's colour (``multi_colors``, ``block_attr[i].color``,
    the NaN colour of a block without the scalars) in VTK's ``ambientColorUniform`` /
    ``diffuseColorUniform`` and its opacity in ``opacityUniform`` before drawing the
    block (``vtkOpenGLBatchedPolyDataMapper::SetShaderValues``), so the shader must read
    the colour from VTK's variables, not from one material uniform per actor.
    """
    return mapper is not None and bool(mapper.IsA("vtkCompositePolyDataMapper"))


def _scalar_colored(mapper: Any) -> bool:
    """Whether VTK colours the mapper's surface by scalars (vtkMapper's own test).

    Scalar visibility on and scalars found for the mapper's scalar mode and
    array; an input that is not a ``vtkDataSet`` (composite data) counts as
    coloured, so that it keeps the RGB path, which is right either way.
    """
    if _composite(mapper):
        return True  # block colours arrive in VTK's colour uniforms (see _composite)
    if mapper is None or not mapper.GetScalarVisibility():
        return False
    data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
    if data is None:
        return False
    if not data.IsA("vtkDataSet"):
        return True
    scalars = vtkAbstractMapper.GetAbstractScalars(
        data, mapper.GetScalarMode(), mapper.GetArrayAccessMode(), mapper.GetArrayId(),
        mapper.GetArrayName(), reference(0),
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
    shader_observer: int = -1  # UpdateShaderEvent: points the sampler at the texture
    shader_target: Any = None  # the mapper that observer is on (the one that draws)
    backface: Any = None  # the actor's back-face property, set aside while shaded


class _ViewShadows:
    """One renderer's shadows: its occluders (rebuilt when the geometry changes) and the
    per-pixel visibility textures of its current view (docs/shader.md, "Shadows")."""

    def __init__(self) -> None:
        self.geometry_token: tuple | None = None
        self.occluders: Any = None
        self.view_token: tuple | None = None
        self.texture: Any = None
        self.origin = (0.0, 0.0)
        self.size = (0, 0)
        #: Wall time of the stages of the last update: ``scene`` (extraction and BVH, only
        #: when the geometry changed), ``primary``, ``shadow``, ``upload`` (seconds).
        self.seconds: dict[str, float] = {}
        self.visibility: Any = None  # the last PixelShadows
        self.enclosure_key: Any = None  # the geometry and lights last tested for enclosure

    def release(self) -> None:
        if self.texture is not None:
            self.texture.Deactivate()
            self.texture.ReleaseGraphicsResources(self.texture.GetContext())
        self.texture = None


def _plots_own_ssao(ssao: Any, light: Any) -> bool:
    """``ssao`` (a renderer's ``vtkSSAOPass``) is the pass ``light`` was read from by
    :meth:`Lighting.from_plotter` (its radius and kernel size)."""
    return (float(ssao.GetRadius()), int(ssao.GetKernelSize())) == (
        float(light.occlusion_distance),
        int(light.samples),
    )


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
    shadows : bool
        ``True`` (the default) draws the shadows of every light with
        ``shadows=True`` (docs/shader.md, "Shadows"); ``False`` draws none.
    occlusion : {"pixel", "cached"}
        How the ambient occlusion of an ``AmbientLight(occlusion=True)`` is computed
        (docs/shader.md, "Ambient occlusion"): rays from the surface under every pixel
        at every view (``"pixel"``), or once per geometry, per vertex on fine smooth
        meshes and per texel on planar ones, interpolated per pixel (``"cached"``, the
        default: measured 0.3x the per-pixel frame after a camera move, docs/shader.md).
    """

    def __init__(
        self,
        plotter: Any,
        lighting: Any,
        *,
        specialize: bool = True,
        shadows: bool = True,
        occlusion: str = "cached",
    ) -> None:
        self.specialize = as_bool(specialize, "specialize")
        self.shadows = as_bool(shadows, "shadows")
        from vislight.shadows.occlusion import VARIANTS

        if occlusion not in VARIANTS:
            raise ValueError(f"occlusion must be one of {VARIANTS}, got {occlusion!r}")
        self.occlusion = occlusion
        self._removed = False
        self._channels: dict[int, int] = {}
        self._current: _ViewShadows | None = None  # the renderer being rendered
        self._views: dict[int, _ViewShadows] = {}  # id(renderer) -> its shadows
        self._end_observers: list[tuple[Any, int]] = []

        this = weakref.ref(self)  # no cycle through the callback (see remove())

        @calldata_type(VTK_OBJECT)
        def shader_callback(_mapper: Any, _event: str, program: Any) -> None:
            handle = this()
            if handle is not None:
                handle._bind_texture(program)

        self._shader_callback = shader_callback
        super().__init__(plotter, lighting, on_start=self._on_start)
        self._vtk_shadows: list[Any] = []  # renderers whose VTK shadow pass is paused
        self._vtk_ssao: list[tuple] = []  # renderers whose SSAO pass is paused, its settings
        self._vtk_ssaa: list[Any] = []  # renderers whose SSAA pass is paused
        self._kept_ssao = False  # the plot's own SSAO pass draws the occlusion
        for number, rstate in enumerate(self._renderers):
            ren = rstate.renderer
            self._end_observers.append((ren, ren.AddObserver("EndEvent", self._on_end)))
            passes = getattr(ren, "_render_passes", None)
            if getattr(passes, "_shadow_map_pass", None) is not None:
                # VTK's shadow-map pass cannot shade vislight's GLSL (it rewrites VTK's
                # own light code); vislight draws the shadows: pause it until remove()
                ren.disable_shadows()
                self._vtk_shadows.append(ren)
                if self.shadows:
                    self._warn(
                        f"renderer {number}: enable_shadows(): VTK's shadow map is replaced "
                        "by backend 'shader''s exact per-pixel shadows (docs/shader.md, "
                        '"Shadows"); they differ from VTK\'s where its map lets light '
                        "through the geometry or its bias and resolution blur the edges",
                        stacklevel=3,
                    )
                if self.shadows and getattr(passes, "_ssaa_pass", None) is not None:
                    # SSAA draws the scene at a larger size than the window, while the
                    # shadow texture has one texel per window pixel: paused, and named
                    passes.disable_ssaa_pass()
                    self._vtk_ssaa.append(passes)
                    self._warn(
                        f"renderer {number}: enable_anti_aliasing('ssaa') is paused by backend "
                        "'shader' while it draws shadows (its shadow texture has one texel "
                        "per window pixel): edges are not anti-aliased",
                        stacklevel=3,
                    )
            ssao = getattr(passes, "_ssao_pass", None)
            occluding = [x for x in lighting.lights if getattr(x, "occlusion", False)]
            if ssao is not None and occluding:
                if _plots_own_ssao(ssao, occluding[0]):
                    # the plot's own pass, as Lighting.from_plotter read it: VTK's SSAO
                    # stays (PyVista's picture), and no occlusion of vislight's on top
                    self._kept_ssao = True
                    continue
                # vislight draws occlusion itself (an AmbientLight with occlusion=True
                # set by hand): pause VTK's screen-space pass until remove()
                self._vtk_ssao.append(
                    (ren, ssao.GetRadius(), ssao.GetBias(), ssao.GetKernelSize(), ssao.GetBlur())
                )
                ren.disable_ssao()
                self._warn(
                    f"renderer {number}: enable_ssao(): VTK's screen-space ambient occlusion "
                    "is replaced by backend 'shader''s exact occlusion of the ambient term "
                    '(docs/model.md, "Ambient occlusion"): darker where geometry hides the '
                    "sky, off screen included; no darkening of the lit terms",
                    stacklevel=3,
                )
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
        lit, mat = glsl.effective(self.lighting, material, scalar_colors=scalar_colors)
        spec = glsl.spec_for(lit, mat, shadows=self._channels)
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
        self._channels = glsl.shadow_channels(lighting) if self.shadows else {}
        if not self._kept_ssao:
            self._channels.update(glsl.occlusion_channels(lighting, len(self._channels)))
        for view in self._views.values():
            view.view_token = None  # the lights may have moved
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
            self._current = self._views.get(id(renderer))
            self._sync(renderer, rendering=True)

    def _on_end(self, renderer: Any, _event: str) -> None:
        view = self._current
        if view is not None and view.texture is not None:
            view.texture.Deactivate()  # free the unit for the next renderer
        self._current = None

    def shadow_stats(self, renderer: Any = None) -> dict[str, float]:
        """Seconds of each shadow stage in the last render of ``renderer`` (the plotter's
        active one by default): ``scene`` (casters and BVH, when they changed),
        ``rays`` (the points under the pixels and their shadow rays, one pass), ``upload``;
        empty without shadows."""
        ren = self.plotter.renderer if renderer is None else renderer
        view = self._views.get(id(ren))
        return {} if view is None else dict(view.seconds)

    def _sync(self, ren: Any, rendering: bool = False) -> None:
        """Bring the actors of ``ren`` up to date and feed this frame's view geometry.

        ``rendering``: called at the start of the renderer's render (the GL context is
        current and the viewport known): the shadows are brought up to date too.
        """
        cam = ren.GetActiveCamera()
        geometry: dict[glsl.ShaderSpec, dict[str, Any]] = {}
        actors = ren.GetActors()
        actors.InitTraversal()
        shaded = []
        for index in range(actors.GetNumberOfItems()):
            actor = actors.GetNextActor()
            state = self._sync_actor(actor, index, ren)
            if state is None or state.spec is None:
                continue
            spec = state.spec
            if spec not in geometry:
                geometry[spec] = view_geometry(self.lighting, spec, cam)
            self._set(state, geometry[spec])
            shaded.append(state)
        if rendering and any(s.spec is not None and s.spec.reads_texture for s in shaded):
            view = self._views.get(id(ren))
            if view is None:
                view = self._views[id(ren)] = _ViewShadows()
            self._current = view
            origin = self._update_shadows(ren, view)
            block = {"vl_origin": origin, "vl_block": float(view.size[0])}
            for state in shaded:
                self._set(state, block)
                self._observe_shader(state)

    def _observe_shader(self, state: _ActorState) -> None:
        """Observe UpdateShaderEvent on the mapper that draws the actor (a
        ``vtkDataSetMapper`` draws through an internal ``vtkPolyDataMapper``, made on
        its first render)."""
        mapper = state.actor.GetMapper()
        if mapper is not None and mapper.IsA("vtkDataSetMapper"):
            mapper = mapper.GetPolyDataMapper()
        if mapper is None or mapper is state.shader_target:
            return
        if state.shader_observer >= 0 and state.shader_target is not None:
            state.shader_target.RemoveObserver(state.shader_observer)
        state.shader_observer = mapper.AddObserver(
            vtkCommand.UpdateShaderEvent, self._shader_callback
        )
        state.shader_target = mapper

    def _update_shadows(self, ren: Any, view: _ViewShadows) -> tuple[float, float]:
        """Bring the renderer's visibility textures up to date with this frame's view.

        The occluders are rebuilt when the visible geometry changed; the visibility is
        recomputed when the geometry, the camera, the lights or the viewport did.
        Returns the viewport's lower-left pixel (``vl_origin``).
        """
        import time

        from vislight.shadows.occlusion import pixel_occlusion
        from vislight.shadows.visibility import Occluders, casters, pixel_visibility

        seconds = {"scene": 0.0, "rays": 0.0, "occlusion": 0.0, "upload": 0.0}
        t0 = time.perf_counter()
        token, _ = casters(ren)
        if token != view.geometry_token:
            view.occluders = Occluders.from_renderer(ren)
            view.geometry_token = token
            view.view_token = None
        seconds["scene"] = time.perf_counter() - t0
        w, h, x0, y0 = _tiled_viewport(ren)
        cam = ren.GetActiveCamera()
        aspect = ren.GetTiledAspectRatio()
        mat = cam.GetCompositeProjectionTransformMatrix(aspect, -1, 1)
        cam_token = tuple(mat.GetElement(i, j) for i in range(4) for j in range(4))
        cam_token += tuple(cam.GetPosition()) + (cam.GetParallelProjection(),)
        vtoken = (cam_token, w, h, id(self.lighting.lights), self.lighting.two_sided)
        lights = self.lighting.lights
        blocks = max(1, -(-len(self._channels) // 4))
        if vtoken != view.view_token or view.texture is None:
            index = sorted(self._channels, key=self._channels.get)
            chosen = [lights[i] for i in index if not isinstance(lights[i], AmbientLight)]
            if view.occluders is None or not chosen:
                texels = np.full((h, blocks, w, 4), 255, np.uint8)
            else:
                from vislight.core.diagnostics import LightingWarning
                from vislight.shadows.enclosure import enclosure_messages

                gouraud = self.lighting.interpolation == "gouraud"
                world = resolve_lights(chosen, cam)
                geo = view.occluders.geometry
                key = (id(geo), tuple(tuple(getattr(x, "position", ())) for x in world))
                if key != view.enclosure_key:  # once per geometry and light positions
                    view.enclosure_key = key
                    every = resolve_lights(lights, cam)  # lights[j] as the user gave them
                    for message in enclosure_messages(
                        geo.meshes[: geo.n_meshes], every, backend="shader"
                    ):
                        self._warn(message, stacklevel=2, category=LightingWarning)
                res = pixel_visibility(
                    view.occluders,
                    ren,
                    world,
                    two_sided=bool(self.lighting.two_sided),
                    size=(w, h),
                    need_facing=not gouraud,
                    texels=blocks,
                )
                texels = res.texels
                view.visibility = res
                seconds["rays"] = res.seconds["rays"]
            if view.occluders is not None:
                t1 = time.perf_counter()
                two_sided = bool(self.lighting.two_sided)
                for i in index:
                    if isinstance(lights[i], AmbientLight):  # docs/model.md, "Ambient occlusion"
                        pixel_occlusion(
                            view.occluders, ren, lights[i], two_sided=two_sided, size=(w, h),
                            variant=self.occlusion, texels=texels, blocks=blocks,
                            channel=self._channels[i],
                        )  # fmt: skip
                seconds["occlusion"] = time.perf_counter() - t1
            t1 = time.perf_counter()
            self._upload(ren, view, texels)
            if view.visibility is not None:
                view.visibility.texels = None  # GL holds them now: 4 bytes a pixel less
            seconds["upload"] = time.perf_counter() - t1
            view.view_token = vtoken
            view.seconds = seconds
        view.origin = (float(x0), float(y0))
        # Hold a texture unit for the whole render (released at EndEvent): the sampler's
        # default value is unit 0, which the texture gets when it is activated first;
        # UpdateShaderEvent sets the unit where the mapper reports its programs.
        view.texture.Activate()
        return view.origin

    @staticmethod
    def _upload(ren: Any, view: _ViewShadows, texels: Any) -> None:
        """The visibility texture ``(H, blocks, W, 4)`` (RGBA8: ``blocks`` blocks of
        ``W x H`` side by side, 4 lights each; channel ``m``: block ``m // 4``,
        component ``m % 4``; :func:`vislight.shadows.visibility.pixel_visibility` writes it)."""
        h, blocks, w = texels.shape[:3]
        if view.texture is None:
            view.texture = vtkTextureObject()
            view.texture.SetContext(ren.GetRenderWindow())
        tex = view.texture
        tex.Create2DFromRaw(w * blocks, h, 4, VTK_UNSIGNED_CHAR, texels.reshape(h, -1, 4))
        tex.SetMinificationFilter(vtkTextureObject.Nearest)
        tex.SetMagnificationFilter(vtkTextureObject.Nearest)
        tex.SetWrapS(vtkTextureObject.ClampToEdge)
        tex.SetWrapT(vtkTextureObject.ClampToEdge)
        view.size = (w, h)

    def _bind_texture(self, program: Any) -> None:
        """UpdateShaderEvent: point the program's sampler at the visibility texture's unit."""
        view = self._current
        if program is None or view is None:
            return
        tex = view.texture
        if tex is not None and program.IsUniformUsed(glsl.SAMPLER):
            program.SetUniformi(glsl.SAMPLER, tex.GetTextureUnit())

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
            if (
                self._channels
                and prop is not None
                and prop.GetLighting()
                and actor.GetVisibility()
                and prop.GetRepresentation() != _SURFACE
            ):
                rep = "points" if prop.GetRepresentation() == 0 else "wireframe"
                self._warn(
                    f"{actor_label(actor, index)}: representation {rep!r} keeps VTK's "
                    "lighting and receives no shadows in backend 'shader' (it shadows "
                    "surfaces) and casts none",
                    stacklevel=5,
                )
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
            if prop.GetEdgeVisibility() and actor.HasTranslucentPolygonalGeometry():
                # measured on PyVista's test_opacity_by_array_direct: the edge pixels of
                # translucent faces up to 52/255 darker than VTK's; opaque faces match
                self._warn(
                    f"{actor_label(actor, index)}: show_edges=True on translucent faces: "
                    "backend 'shader' blends the edge colour over the lit colour, VTK's "
                    "translucent pass draws the edges lighter (up to about 50/255)",
                    stacklevel=5,
                )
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
        spec = glsl.spec_for(lit, material, shadows=self._channels)
        if not self.specialize:
            spec = glsl.general_spec(spec)
        if spec != state.spec:
            self._install(state, spec)
        if actor.GetBackfaceProperty() is not None:
            # VTK would draw the back faces with it in its own light code, which this
            # backend replaces (they came out missing): set aside until remove(), so the
            # back faces get the front material, as the departure warning says
            state.backface = actor.GetBackfaceProperty()
            actor.SetBackfaceProperty(None)
        state.material, state.lighting = material, lit
        interp = _VTK_FLAT if name == "flat" else _VTK_PHONG
        if prop.GetInterpolation() != interp:
            prop.SetInterpolation(interp)  # flat: VTK uploads no point normals
            state.written = interp
        self._set(state, light_values(lit, spec))
        self._set(state, glsl.shadow_values(lit, spec))
        self._set(state, material_values(lit, material, spec))
        state.token = (token[0], prop.GetMTime(), colored)
        return state

    def _install(self, state: _ActorState, spec: glsl.ShaderSpec) -> None:
        """Replace an actor's vislight source and uniform list by those of ``spec``."""
        self._clear(state)
        actor = state.actor
        sp = actor.GetShaderProperty()
        composite = _composite(actor.GetMapper())
        for (stage, original, first), code in glsl.replacements(spec).items():
            if composite and original == glsl.UNIFORM_COLOR_MARK:
                continue  # the colour of each block is VTK's (see _composite)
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
        zero = {
            "vec2": (0.0, 0.0),
            "vec3": (0.0, 0.0, 0.0),
            "vec4": (0.0, 0.0, 0.0, 0.0),
            "float": 0.0,
        }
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
                elif t == "vec2":
                    uniforms.SetUniform2f(name, [float(x) for x in value])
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
        if state.shader_observer >= 0 and state.shader_target is not None:
            state.shader_target.RemoveObserver(state.shader_observer)
        state.shader_observer, state.shader_target = -1, None
        for name in state.types:
            sp.GetFragmentCustomUniforms().RemoveUniform(name)
            sp.GetVertexCustomUniforms().RemoveUniform(name)
        state.types = {}
        state.spec = None

    def _teardown(self, state: _ActorState) -> None:
        self._clear(state)
        if state.backface is not None:
            state.actor.SetBackfaceProperty(state.backface)
            state.backface = None
        prop = state.actor.GetProperty()
        if prop is not None and prop.GetInterpolation() != state.interpolation:
            prop.SetInterpolation(state.interpolation)
        state.token = ()

    def remove(self) -> None:
        """Restore VTK's own shaders, lights and settings."""
        if self._removed:
            return
        self._removed = True
        for ren, tag in self._end_observers:
            ren.RemoveObserver(tag)
        self._end_observers = []
        for view in self._views.values():
            view.release()
        self._views.clear()
        for passes in self._vtk_ssaa:
            passes.enable_ssaa_pass()  # PyVista's SSAA as it was
        self._vtk_ssaa = []
        for ren in self._vtk_shadows:
            ren.enable_shadows()  # PyVista's shadows as they were
        self._vtk_shadows = []
        for ren, radius, bias, kernel, blur in self._vtk_ssao:
            ren.enable_ssao(radius=radius, bias=bias, kernel_size=kernel, blur=bool(blur))
        self._vtk_ssao = []
        super().remove()
        # Nothing of the handle may hold the plotter in a cycle that only the garbage
        # collector frees (whenever it runs): a plotter freed then, while another window's
        # GL context is current, has VTK delete its buffers in that context (a later draw
        # there crashed inside llvmpipe: a points_gaussian plot shaded, then another plot's
        # depth-peeled render). The shader callback holds the handle weakly; dropped here,
        # the plotter goes with its last reference.
        self._shader_callback = None

    def _restore_actor(self, state: _ActorState) -> None:
        self._teardown(state)


def apply(
    plotter: Any,
    lighting: Any,
    *,
    specialize: bool = True,
    shadows: bool = True,
    occlusion: str = "cached",
) -> ShaderHandle:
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
    return ShaderHandle(
        plotter, lighting, specialize=specialize, shadows=shadows, occlusion=occlusion
    )
