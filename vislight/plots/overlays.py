"""What the GL pipeline draws of a figure and the tracer does not: layers to composite.

A ray-traced figure of a PyVista window is the traced image with two layers from
VTK's own OpenGL rendering on top of it, both drawn by VTK exactly as in the GL
figure (fonts, antialiasing, placement, scaling with ``vtkWindowToImageFilter``):

1. the **3D GL layer** (:func:`gl_layer`): the 3D props the tracer does not trace
   (volumes, plain lines and wireframes at their pixel width, image slices, glyph
   mappers, assemblies) and the edges of surfaces drawn with ``show_edges``. The
   traced props are replaced by matte stand-ins (same data, matrix, representation,
   point size and line width; lighting off), so that the GL depth test lets traced
   geometry occlude the GL props exactly where VTK would;
2. the **2D layer** (:func:`overlay_layer`): every 2D actor of the traced renderers
   (scalar bars, text, titles, legends, corner annotations) and every renderer of
   the window that the tracer does not trace (the axes widget, PyVista's border
   renderer), in their own layers, over all traced renderers.

Each layer is rendered twice, over black and over white (stand-ins and backgrounds
black, then white). VTK's blending is linear in what lies under a fragment (the
``over`` operator, and ``mix(colour, edgeColor, m)`` for edges), so the two images
give the layer in premultiplied form: ``C = I_black`` and the transmittance
``T = I_white - I_black`` per channel, and for any colour ``B`` under the layer

    I = C + T * B

(:meth:`Layer.over`). Where the layer is opaque (``T = 0``) this is exactly VTK's
pixel; where it is partly transparent (antialiased text edges, translucent volumes)
it differs from a GL render over ``B`` by the 8-bit rounding of the two readbacks,
at most 1/255 per channel (measured in ``tests/test_figure.py``), and per channel, so
per-channel coverage (subpixel text) is kept too. This is premultiplied alpha
without reading the alpha plane (whose blending VTK does not guarantee) and without
any assumption about how a prop blends.

What lies behind the traced renderers where it is more than a colour or a vertical
gradient (horizontal and radial gradients, textured backgrounds, PyVista's background
images) is read from GL once (:func:`backgrounds`) and returned by the tracer's missed
rays. What even this cannot hold gives an :class:`~vislight.ApproximationWarning` naming
the prop: GL props seen *through* a translucent traced surface (the stand-ins are
opaque), and translucent traced surfaces that VTK blends in drawing order
(:func:`blending_order`).

A stand-in keeps a composite actor's block visibility but not its block colours or
opacities, and draws the ``show_edges`` edges in the 3D layer only. The plot's data is
read through VTK (PyVista's ``wrap`` names unnamed arrays, and a renamed array stops
being the active scalars).
"""

from __future__ import annotations

import contextlib
import dataclasses
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.diagnostics import ApproximationWarning

__all__ = [
    "Layer",
    "backgrounds",
    "blending_order",
    "pass_shading",
    "gl_layer",
    "overlay_layer",
    "read_window",
]


@dataclasses.dataclass
class Layer:
    """A premultiplied image layer: ``I = color + transmittance * under``.

    Attributes
    ----------
    color : ndarray, shape (H, W, 3)
        What the layer adds, in display values in [0, 1] (``I`` over black).
    transmittance : ndarray, shape (H, W, 3)
        How much of what lies under it shows through, per channel (1: nothing drawn).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.plots.overlays import Layer
    >>> layer = Layer(np.full((1, 1, 3), 0.25), np.full((1, 1, 3), 0.5))
    >>> layer.over(np.ones((1, 1, 3))).ravel().tolist()
    [0.75, 0.75, 0.75]
    """

    color: NDArray[np.float64]
    transmittance: NDArray[np.float64]

    @classmethod
    def from_pair(cls, black: NDArray, white: NDArray) -> Layer:
        """From 8-bit renders over black and over white."""
        c = black.astype(np.float64) / 255.0
        t = np.clip(white.astype(np.float64) / 255.0 - c, 0.0, 1.0)
        return cls(c, t)

    @property
    def coverage(self) -> NDArray[np.float64]:
        """``(H, W)``: where the layer draws anything (1 - the mean transmittance)."""
        return 1.0 - self.transmittance.mean(-1)

    @property
    def empty(self) -> bool:
        """Nothing drawn anywhere."""
        return bool(np.all(self.transmittance >= 1.0) and not np.any(self.color > 0))

    def over(self, under: NDArray) -> NDArray[np.float64]:
        """Composite this layer over ``under`` ``(H, W, 3)`` (display values)."""
        if under.shape[:2] != self.color.shape[:2]:
            raise ValueError(
                f"layer is {self.color.shape[1]}x{self.color.shape[0]} px, the image "
                f"{under.shape[1]}x{under.shape[0]}"
            )
        return self.color + self.transmittance * under[..., :3]


def read_window(ren_win: Any, scale: int = 1) -> NDArray[np.uint8]:
    """Render ``ren_win`` and read it as ``(H * scale, W * scale, 3)`` uint8, top row first.

    ``vtkWindowToImageFilter`` with ``scale``: tiles rendered at the window's size,
    2D actors (fonts, line widths) magnified, as PyVista's ``screenshot(scale=...)``.
    At scale 1 the filter reads the frame just rendered, without rendering it again
    through its tile path: that path moves the rays of
    ``vtkUnstructuredGridVolumeRayCastMapper`` (PyVista's volume mapper for an
    unstructured grid) off the window's own, and its artefacts along the cell faces
    came out in other pixels than in PyVista's picture (``test_plot_volume_ugrid``:
    one column, up to 83/255).
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    if ren_win.GetNeverRendered():
        # A window's first frame is not its steady one (a scalar bar's labels move on the
        # next): the frame PyVista's screenshot shows is its second.
        ren_win.Render()
    ren_win.Render()
    f = vtkWindowToImageFilter()
    f.SetInput(ren_win)
    f.SetScale(int(scale))
    f.FixBoundaryOn()
    f.SetShouldRerender(int(scale) != 1)
    f.ReadFrontBufferOff()
    f.SetInputBufferTypeToRGB()
    f.Update()
    img = f.GetOutput()
    w, h, _ = img.GetDimensions()
    arr = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)
    return np.ascontiguousarray(arr[::-1, :, :3])


class _Undo:
    """Changes to VTK objects, undone in reverse order."""

    def __init__(self) -> None:
        self.steps: list[Callable[[], None]] = []

    def set(self, obj: Any, name: str, *value: Any) -> None:
        old = getattr(obj, "Get" + name)()
        getattr(obj, "Set" + name)(*value)
        self.steps.append(lambda: getattr(obj, "Set" + name)(*_tuple(old)))

    def add(self, step: Callable[[], None]) -> None:
        self.steps.append(step)

    def undo(self) -> None:
        while self.steps:
            self.steps.pop()()


def _tuple(v: Any) -> tuple:
    return tuple(v) if isinstance(v, tuple | list) else (v,)


def _props(ren: Any) -> list[Any]:
    props = ren.GetViewProps()
    props.InitTraversal()
    return [props.GetNextProp() for _ in range(props.GetNumberOfItems())]


def _window_renderers(ren_win: Any) -> list[Any]:
    coll = ren_win.GetRenderers()
    coll.InitTraversal()
    return [coll.GetNextItem() for _ in range(coll.GetNumberOfItems())]


def _backgrounds(undo: _Undo, renderers: list[Any], value: float) -> None:
    for ren in renderers:
        undo.set(ren, "Background", value, value, value)
        undo.set(ren, "GradientBackground", False)
        undo.set(ren, "TexturedBackground", False)


def _background_renderers(plotter: Any) -> list[Any]:
    bgs = getattr(plotter.renderers, "_background_renderers", None) or []
    return [r for r in bgs if r is not None]


@contextlib.contextmanager
def _state(plotter: Any, traced: list[Any] = ()) -> Iterator[_Undo]:
    """The window as the layers render it: background renderers off (the background is
    under the traced image, :func:`backgrounds`), the ``traced`` renderers clearing their
    own viewports (a renderer above a background image keeps the buffer otherwise) and
    without render passes (the layers are GL's plain drawing of their props)."""
    undo = _Undo()
    try:
        for ren in _background_renderers(plotter):
            undo.set(ren, "Draw", False)
        for ren in traced:
            undo.set(ren, "PreserveColorBuffer", False)
            undo.set(ren, "PreserveDepthBuffer", False)
            if ren.GetPass() is not None:
                undo.set(ren, "Pass", None)
        yield undo
    finally:
        undo.undo()


def backgrounds(plotter: Any, window: Any, *, scale: int = 1) -> bool:
    """Read what GL draws behind the traced renderers, where that is more than a colour.

    Where a scene of ``window`` asks for it
    (:attr:`~vislight.plots.scene.Scene.background_from_gl`: a horizontal or radial
    gradient, a textured background) or a
    background image lies behind the window (``add_background_image``), the window is
    rendered once with every prop of the traced renderers hidden and the other
    renderers (the axes widget, the border) off, and each scene gets its part as
    :attr:`~vislight.plots.scene.Scene.background_pixels`: the tracer's missed rays
    return it, so the background is exactly VTK's. A background image is opaque, as in
    PyVista's ``screenshot(transparent_background=True)``: where it is drawn (the same
    over black and over white renderer backgrounds, two more renders) the scene's
    :attr:`~vislight.plots.scene.Scene.background_alpha` is 1, and the tracer's alpha
    channel counts it. Returns whether it read one.
    """
    ren_win = plotter.ren_win
    traced = list(window.renderers)
    images = [r for r in _background_renderers(plotter) if r.GetDraw() and _props(r)]
    if not images and not any(s.background_from_gl for s in window.scenes):
        return False
    undo = _Undo()
    try:
        for r in _window_renderers(ren_win):
            if all(r is not t for t in traced) and all(r is not b for b in images):
                undo.set(r, "Draw", False)
        for ren in traced:
            for p in _props(ren):
                if p.GetVisibility():
                    undo.set(p, "Visibility", False)
            if ren.GetPass() is not None:
                undo.set(ren, "Pass", None)
        img = read_window(ren_win, scale).astype(np.float64) / 255.0
        cover = None
        if images:  # where an image is drawn: the same over black and over white
            # every background colour black, then white (the images' renderers clear too)
            _backgrounds(undo, traced + images, 0.0)
            for ren in images:  # none of the window's renderers may keep the buffer
                undo.set(ren, "PreserveColorBuffer", False)
            black = read_window(ren_win, scale).astype(np.float64) / 255.0
            for ren in traced + images:
                ren.SetBackground(1.0, 1.0, 1.0)
            white = read_window(ren_win, scale).astype(np.float64) / 255.0
            cover = 1.0 - np.clip(white - black, 0.0, 1.0).mean(-1)
    finally:
        undo.undo()
    for i, scene in enumerate(window.scenes):
        x0, y0, w, h = window.pixel_box(i, scale)
        scene.background_pixels = np.ascontiguousarray(img[y0 : y0 + h, x0 : x0 + w])
        if cover is not None:
            scene.background_alpha = np.ascontiguousarray(cover[y0 : y0 + h, x0 : x0 + w])
    return True


def _has_pass(ren: Any, name: str) -> bool:
    return getattr(getattr(ren, "_render_passes", None), name, None) is not None


def pass_shading(plotter: Any, window: Any, *, scale: int = 1) -> NDArray | None:
    """The factor GL's shading passes multiply each pixel by; ``None`` without them.

    Eye-dome lighting (``enable_eye_dome_lighting``, ``vtkEDLShading``) and screen-space
    ambient occlusion (``enable_ssao``, ``vtkSSAOPass``, whose combine step writes
    ``col.rgb * ao``) multiply the frame their delegate drew by a factor of the depth
    buffer (and, for SSAO, of the positions and normals). The traced props are drawn as
    white stand-ins (the same data, matrix, representation, point size and line width;
    lit by the ambient term alone, 1, so that VTK's shaders keep the normals SSAO reads)
    over the renderers' own backgrounds, once with the passes and once without; the
    first divided by the second is that factor per pixel and channel, ``(H, W, 3)`` in
    [0, 1] (1 where the second is black), and the traced image times it is the passes
    applied to the traced figure (exact where the traced surfaces are opaque, as the
    stand-ins are). The backgrounds are the renderers' own because SSAO depends on
    them: its delegate clears the position texture with the background colour, so the
    background's blue channel is the view-space depth its mipmapped samples read
    beside the geometry (a white background instead of the plot's dark grey changed
    PyVista's ``test_ssao_pass`` by up to 15/255 inside the mesh). Two renders, only
    where a traced renderer has one of the passes.
    """
    traced = list(window.renderers)
    if not any(_has_pass(ren, "_edl_pass") or _has_pass(ren, "_ssao_pass") for ren in traced):
        return None
    ren_win = plotter.ren_win
    undo = _Undo()
    added: list[tuple[Any, Any]] = []
    try:
        for r in _window_renderers(ren_win):
            if all(r is not t for t in traced):
                undo.set(r, "Draw", False)
        for ren, scene in zip(traced, window.scenes, strict=True):
            undo.set(ren, "PreserveColorBuffer", False)
            undo.set(ren, "PreserveDepthBuffer", False)
            for p in _props(ren):
                if p.GetVisibility():
                    undo.set(p, "Visibility", False)
            for actor in scene.traced_props:
                rest, _ = _lines_apart(actor)
                matte = _stand_in(actor, 1.0, rest, edges=False)
                prop = matte.GetProperty()
                prop.LightingOn()  # ambient 1 of white: 1, with the normals in the shader
                prop.SetAmbient(1.0)
                prop.SetAmbientColor(1.0, 1.0, 1.0)
                prop.SetDiffuse(0.0)
                ren.AddActor(matte)
                added.append((ren, matte))
        shaded = read_window(ren_win, scale).astype(np.float64)
        for ren in traced:
            if ren.GetPass() is not None:
                undo.set(ren, "Pass", None)
        plain = read_window(ren_win, scale).astype(np.float64)
    finally:
        for ren, actor in added:
            ren.RemoveActor(actor)
        undo.undo()
    return np.where(plain > 0.0, np.clip(shaded / np.maximum(plain, 1.0), 0.0, 1.0), 1.0)


def blending_order(plotter: Any, window: Any) -> list[str]:
    """Warn where VTK blends a traced translucent surface in drawing order; the names.

    The tracer blends translucent surfaces in depth order along each ray. VTK without
    depth peeling draws them in the order of their actors and cells, each over what
    was drawn before (``glDepthMask(GL_FALSE)``, no sorting), which is the depth order
    only where the farther fragment happens to be drawn first. For each traced renderer
    with a translucent traced surface and no depth peeling, the window is rendered as
    it is and with depth peeling (no limit on the peels: depth order), both at the
    window's size; where they differ by more than 2/255 anywhere in the renderer, an
    :class:`~vislight.ApproximationWarning` names the renderer's translucent surfaces.
    Two GL renders per such renderer, none otherwise. Returns the names warned about.
    """
    from vislight.plots.actors import actor_name

    ren_win = plotter.ren_win
    out: list[str] = []
    for i, (ren, scene) in enumerate(zip(window.renderers, window.scenes, strict=True)):
        if ren.GetUseDepthPeeling():
            continue
        names = []
        for p in scene.traced_props:
            name = actor_name(p)
            mine = [
                m for m in scene.meshes if m.name == name or m.name.startswith(name + " block")
            ]
            if any(m.translucent for m in mine):
                names.append(name)
        if not names:
            continue
        undo = _Undo()
        try:
            x0, y0, w, h = window.pixel_box(i, 1)
            drawn = read_window(ren_win)[y0 : y0 + h, x0 : x0 + w].astype(np.int16)
            undo.set(ren, "UseDepthPeeling", True)
            undo.set(ren, "MaximumNumberOfPeels", 0)
            undo.set(ren, "OcclusionRatio", 0.0)
            sorted_ = read_window(ren_win)[y0 : y0 + h, x0 : x0 + w].astype(np.int16)
        finally:
            undo.undo()
        if np.abs(drawn - sorted_).max(initial=0) > 2:
            warnings.warn(
                f"{', '.join(names)} (renderer {i}): translucent surfaces blended in depth "
                "order; VTK without depth peeling blends them in drawing order (its "
                "picture changes with enable_depth_peeling())",
                ApproximationWarning,
                stacklevel=2,
            )
            out.extend(names)
    return out


def overlay_layer(plotter: Any, window: Any, *, scale: int = 1) -> Layer | None:
    """The 2D layer of the plotter's window, or ``None`` where it draws nothing.

    ``window`` is the :class:`vislight.plots.scene.Window` traced: its renderers lose their
    3D props and their backgrounds for the two renders; every other renderer of the
    window (the axes widget's, PyVista's border) is drawn as it is.
    """
    ren_win = plotter.ren_win
    traced = list(window.renderers)
    has_2d = any(
        p.GetVisibility() and not p.IsA("vtkProp3D") for ren in traced for p in _props(ren)
    )
    others = [
        r
        for r in _window_renderers(ren_win)
        if all(r is not t for t in traced) and r.GetDraw() and _props(r)
    ]
    if not has_2d and not others:
        return None
    with _state(plotter, traced) as undo:
        mattes: list[Any] = []
        for ren, scene in zip(traced, window.scenes, strict=True):
            for p in _props(ren):
                if p.GetVisibility() and p.IsA("vtkProp3D"):
                    undo.set(p, "Visibility", False)
            # the traced props' depth, in the background's colour (nothing of them is
            # seen): 2D actors that read the depth buffer (point labels through
            # vtkSelectVisiblePoints) then hide what the traced geometry hides
            for actor in scene.traced_props:
                matte = _stand_in(actor, 0.0, _lines_apart(actor)[0], edges=False)
                ren.AddActor(matte)
                mattes.append(matte)
                undo.add(lambda r=ren, a=matte: r.RemoveActor(a))
        _backgrounds(undo, traced, 0.0)
        black = read_window(ren_win, scale)
        for ren in traced:
            ren.SetBackground(1.0, 1.0, 1.0)
        for a in mattes:
            a.GetProperty().SetColor(1.0, 1.0, 1.0)
        white = read_window(ren_win, scale)
    layer = Layer.from_pair(black, white)
    return None if layer.empty else layer


def _blocks_visibility(mapper: Any, data: Any) -> Any | None:
    """A composite mapper's block visibilities alone, for its stand-in; ``None`` if none.

    The block attributes of ``vtkCompositePolyDataMapper`` (``mapper.block_attr``: colour,
    opacity, visibility) override the stand-in's own colour and opacity per block; a
    shallow copy of the mapper shares them, so a block given a colour kept it in the
    stand-in (drawn over the traced block). Only the visibility is the stand-in's: a
    hidden block is not traced and must not hide what lies behind it.
    """
    get = getattr(mapper, "GetCompositeDataDisplayAttributes", None)
    attrs = get() if get is not None else None
    if attrs is None or not data.IsA("vtkDataObjectTree"):
        return None
    from vtkmodules.vtkCommonDataModel import vtkDataObjectTreeIterator
    from vtkmodules.vtkRenderingCore import vtkCompositeDataDisplayAttributes

    own = vtkCompositeDataDisplayAttributes()
    nodes = [data]
    it = vtkDataObjectTreeIterator()
    it.SetDataSet(data)
    it.VisitOnlyLeavesOff()
    it.TraverseSubTreeOn()
    it.SkipEmptyNodesOn()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        nodes.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    for node in nodes:
        if node is not None and attrs.HasBlockVisibility(node):
            own.SetBlockVisibility(node, attrs.GetBlockVisibility(node))
    return own


def _stand_in(actor: Any, value: float, data: Any, *, edges: bool = True) -> Any:
    """A matte copy of a traced actor: same data, matrix and sizes, unlit ``value`` grey.

    With ``edges`` the actor's ``show_edges`` edges are drawn on it (the 3D GL layer's
    edges); without, the stand-in is its depth and its colour alone (the 2D layer and the
    pass factor, which must not draw the edges a second time). A composite mapper's block
    colours and opacities are not copied (:func:`_blocks_visibility`).
    """
    from vtkmodules.vtkCommonMath import vtkMatrix4x4
    from vtkmodules.vtkRenderingCore import vtkActor, vtkProperty

    mapper = actor.GetMapper()
    m2 = mapper.NewInstance()
    m2.ShallowCopy(mapper)
    m2.SetInputDataObject(data)
    m2.ScalarVisibilityOff()
    own = _blocks_visibility(mapper, data)
    if own is not None:
        m2.SetCompositeDataDisplayAttributes(own)
    p2 = vtkProperty()
    p2.DeepCopy(actor.GetProperty())
    p2.LightingOff()
    if not edges:
        p2.EdgeVisibilityOff()
    p2.SetColor(value, value, value)
    p2.SetAmbient(0.0)
    p2.SetDiffuse(1.0)
    p2.SetSpecular(0.0)
    p2.SetOpacity(1.0)
    p2.RemoveAllTextures()
    a2 = vtkActor()
    a2.SetMapper(m2)
    a2.SetProperty(p2)
    mat = vtkMatrix4x4()
    mat.DeepCopy(actor.GetMatrix())
    a2.SetUserMatrix(mat)
    return a2


def _lines_apart(actor: Any) -> tuple[Any, Any | None]:
    """``(traced part, plain-lines part or None)`` of a traced actor's data."""
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData

    prop = actor.GetProperty()
    data = actor.GetMapper().GetInputDataObject(0, 0)
    if prop.GetRenderLinesAsTubes() or prop.GetRepresentation() != 2:
        return data, None
    # read through VTK: PyVista's wrap names the plot's unnamed arrays, and a renamed
    # array is no longer its data's active scalars
    if data is None or not data.IsA("vtkPolyData") or data.GetNumberOfLines() == 0:
        return data, None
    rest = vtkPolyData()
    rest.ShallowCopy(data)
    rest.SetLines(vtkCellArray())
    lines = vtkPolyData()
    lines.ShallowCopy(data)
    lines.SetPolys(vtkCellArray())
    lines.SetVerts(vtkCellArray())
    lines.SetStrips(vtkCellArray())
    return rest, lines


def _additive(prop: Any) -> bool:
    """An emissive ``vtkPointGaussianMapper`` actor: VTK draws its splats with additive
    blending (``glBlendFunc(GL_SRC_ALPHA, GL_ONE)``, ``vtkOpenGLPointGaussianMapper``)."""
    if not prop.IsA("vtkActor"):
        return False
    mapper = prop.GetMapper()
    return bool(
        mapper is not None and mapper.IsA("vtkPointGaussianMapper") and mapper.GetEmissive()
    )


def gl_layer(plotter: Any, window: Any, lighting: Any = None, *, scale: int = 1) -> Layer | None:
    """The 3D props the tracer leaves to GL, occluded by traced geometry; ``None`` if none.

    Drawn only where a scene names GL props (:attr:`vislight.plots.scene.Scene.gl_props`) or
    a traced surface shows its edges. With ``lighting`` and nothing applied to the
    plotter yet, the props are lit by it through the ``"shader"`` backend for the two
    renders (VTK's lights where that backend does not shade, e.g. lines), then the
    plotter is restored.
    """
    from vtkmodules.vtkRenderingCore import vtkActor

    ren_win = plotter.ren_win
    traced = list(window.renderers)
    edges = any(
        p.GetProperty().GetEdgeVisibility() and p.GetProperty().GetRepresentation() == 2
        for s in window.scenes
        for p in s.traced_props
    )
    if not edges and not any(s.gl_props for s in window.scenes):
        return None
    from vislight.plots.actors import actor_name

    for s in window.scenes:
        for p in s.traced_props:
            prop = p.GetProperty()
            name = actor_name(p)
            if not (prop.GetEdgeVisibility() and prop.GetRepresentation() == 2):
                continue
            mine = [m for m in s.meshes if m.name == name or m.name.startswith(name + " block")]
            if any(m.translucent for m in mine):
                warnings.warn(
                    f"{name}: the edges (show_edges) of a translucent traced surface are drawn "
                    "opaque over it (GL blends them with the surface's opacity)",
                    ApproximationWarning,
                    stacklevel=2,
                )
        if s.gl_props and any(m.translucent for m in s.meshes):
            warnings.warn(
                f"{', '.join(s.gl_props)}: seen through a translucent traced surface, "
                "GL props are hidden by it (the stand-ins are opaque)",
                ApproximationWarning,
                stacklevel=2,
            )
    for ren in traced:
        for p in _props(ren):
            if p.GetVisibility() and _additive(p):
                warnings.warn(
                    f"{actor_name(p)}: emissive points_gaussian splats are added to what "
                    "lies under them, as GL adds them, but give no alpha (coverage): in "
                    "a figure with alpha they show only over what lies under them",
                    ApproximationWarning,
                    stacklevel=2,
                )
    handle = None
    if lighting is not None and lighting.applied_to(plotter) is None:
        try:
            handle = lighting.apply(plotter, backend="shader")
        except Exception:  # noqa: BLE001 - fall back to VTK's lights, said below
            warnings.warn(
                "GL props are lit by VTK's own lights (the shader backend did not apply)",
                ApproximationWarning,
                stacklevel=2,
            )
    try:
        with _state(plotter, traced) as undo:
            for r in _window_renderers(ren_win):
                if all(r is not t for t in traced):
                    undo.set(r, "Draw", False)
            stand_ins: list[tuple[Any, Any]] = []
            mattes: list[Any] = []
            additive: list[Any] = []
            for ren, scene in zip(traced, window.scenes, strict=True):
                for p in _props(ren):
                    if p.GetVisibility() and not p.IsA("vtkProp3D"):
                        undo.set(p, "Visibility", False)
                    elif p.GetVisibility() and _additive(p):  # their own render, below
                        undo.set(p, "Visibility", False)
                        additive.append(p)
                for actor in scene.traced_props:
                    rest, lines = _lines_apart(actor)
                    undo.set(actor, "Visibility", False)
                    matte = _stand_in(actor, 0.0, rest)
                    ren.AddActor(matte)
                    stand_ins.append((ren, matte))
                    mattes.append(matte)
                    if lines is not None:
                        copy = vtkActor()
                        copy.ShallowCopy(actor)
                        copy.SetVisibility(True)
                        m2 = actor.GetMapper().NewInstance()
                        m2.ShallowCopy(actor.GetMapper())
                        m2.SetInputDataObject(lines)
                        copy.SetMapper(m2)
                        ren.AddActor(copy)
                        stand_ins.append((ren, copy))
            undo.add(lambda: [r.RemoveActor(a) for r, a in stand_ins])
            _backgrounds(undo, traced, 0.0)
            black = read_window(ren_win, scale)
            for ren in traced:
                ren.SetBackground(1.0, 1.0, 1.0)
            for a in mattes:
                a.GetProperty().SetColor(1.0, 1.0, 1.0)
            white = read_window(ren_win, scale)
            added = None
            if additive:  # what they add, over black stand-ins (their depth) and black
                for ren in traced:
                    ren.SetBackground(0.0, 0.0, 0.0)
                    for p in _props(ren):
                        if p.GetVisibility() and all(p is not m for m in mattes):
                            undo.set(p, "Visibility", False)
                for a in mattes:
                    a.GetProperty().SetColor(0.0, 0.0, 0.0)
                for p in additive:
                    p.SetVisibility(True)
                added = read_window(ren_win, scale).astype(np.float64) / 255.0
    finally:
        if handle is not None:
            lighting.remove(plotter)
    layer = Layer.from_pair(black, white)
    if added is not None:
        # VTK blends them with glBlendFunc(GL_SRC_ALPHA, GL_ONE): I = under + added
        layer = Layer(layer.color + added, layer.transmittance)
    return None if layer.empty else layer
