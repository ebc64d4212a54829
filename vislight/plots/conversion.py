"""PyVista's and VTK's lights as vislight lights: taking over the plots people already have.

:func:`from_pyvista` converts one ``pyvista.Light`` or ``vtkLight``;
:func:`plotter_lights` (behind ``vl.Lighting.from_plotter``) takes over every light of
a plotter's renderer. Both follow what VTK's OpenGL2 pipeline draws
(``vtkOpenGLRenderer::UpdateLightingUniforms``, ``vtkGLSLModLight``), so that the
converted lighting, applied with ``backend="vtk"`` or ``"shader"``, leaves the picture
as VTK drew it wherever VTK follows the model (docs/pyvista.md):

- the light's type: a *scene light* is in world coordinates; a *camera light* in the
  camera's frame (``frame="camera"``, VTK's ``vtkCamera::GetCameraLightTransformMatrix``:
  the camera at ``(0, 0, 1)``, the focal point at the origin); a *headlight* sits at the
  camera and looks at the focal point, whatever its position says;
- not positional: a :class:`~vislight.DistantLight` travelling from the position to the
  focal point; positional with a cone angle below 90 degrees: a
  :class:`~vislight.SpotLight` with that cut-off and exponent; positional otherwise: a
  :class:`~vislight.PointLight`; attenuation values ``(a, b, c)`` kept;
- colour: VTK's shader receives ``diffuse colour * intensity`` and uses it for both
  the diffuse and the specular term, and ignores the light's ambient colour, so the
  light's diffuse and specular rows are its diffuse colour and its ambient row is black
  (``pv.Light(color=...)`` also sets an ambient colour, which VTK never draws);
- ``shadow_attenuation`` is the light's ``shadow_strength`` (docs/model.md, "Shadows").

A material's ``ambient=`` is drawn by VTK as if a white ambient light of 1 were present
(``ambientColor = ambientIntensity * ambientColorUniform``, whatever the lights or
``vtkRenderer::SetAmbient`` say): :func:`plotter_lights` adds that light,
``AmbientLight(1.0)``, so ``ambient=0.5`` keeps its effect.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from vislight.core.diagnostics import ApproximationWarning
from vislight.core.lights import AmbientLight, DistantLight, Light, PointLight, SpotLight
from vislight.core.validate import as_bool

__all__ = ["from_pyvista", "has_shadows", "plotter_lights", "ssao_pass", "vtk_lights"]

#: VTK's light types (vtkLight.h).
_HEADLIGHT, _CAMERA_LIGHT, _SCENE_LIGHT = 1, 2, 3


def _check_vtk_light(light: Any) -> None:
    from vtkmodules.vtkRenderingCore import vtkLight

    if not isinstance(light, vtkLight):
        raise TypeError(f"light must be a pyvista.Light or vtkLight, got {type(light).__name__}")


def from_pyvista(light: Any, *, shadows: bool = False) -> Light:
    """The vislight light that draws what VTK draws for a ``pyvista.Light`` or ``vtkLight``.

    Parameters
    ----------
    light : pyvista.Light or vtkLight
        A scene light, camera light or headlight; positional or not.
    shadows : bool
        Whether the converted light casts shadows (``Light.shadows``). Off by
        default, as a VTK light casts none unless the plot has a shadow pass
        (:func:`plotter_lights` turns it on exactly then).

    Returns
    -------
    Light
        A :class:`~vislight.DistantLight`, :class:`~vislight.PointLight` or
        :class:`~vislight.SpotLight`; ``frame="camera"`` for camera lights and the
        headlight. Its diffuse and specular rows are the light's diffuse colour, its
        ambient row black, as VTK draws them; ``intensity`` and ``shadow_strength``
        (VTK's ``shadow_attenuation``) are kept.

    Raises
    ------
    TypeError
        If ``light`` is not a ``vtkLight``.
    ValueError
        If a directional or spot light's position and focal point coincide (no
        direction), or a spot's cone angle is 0 (it lights nothing).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> spot = pv.Light(position=(0, 0, 5), focal_point=(0, 0, 0), positional=True,
    ...                 cone_angle=20, exponent=4, color="red")
    >>> light = vl.from_pyvista(spot)
    >>> type(light).__name__, light.cutoff, light.diffuse.tolist(), light.ambient.tolist()
    ('SpotLight', 20.0, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    >>> vl.from_pyvista(pv.Light(light_type="headlight")).frame
    'camera'
    """
    _check_vtk_light(light)
    shadows = as_bool(shadows, "shadows")
    kind = int(light.GetLightType())
    if kind == _HEADLIGHT:  # VTK places it at the camera, looking at the focal point
        position, focal = np.array([0.0, 0.0, 1.0]), np.zeros(3)
    elif kind == _CAMERA_LIGHT:  # in the camera-light frame, as given
        position = np.array(light.GetPosition(), dtype=np.float64)
        focal = np.array(light.GetFocalPoint(), dtype=np.float64)
    else:  # a scene light, with its own transform if it has one
        transformed = light.GetTransformMatrix() is not None
        position = np.array(
            light.GetTransformedPosition() if transformed else light.GetPosition(),
            dtype=np.float64,
        )
        focal = np.array(
            light.GetTransformedFocalPoint() if transformed else light.GetFocalPoint(),
            dtype=np.float64,
        )
    frame = "world" if kind == _SCENE_LIGHT else "camera"
    color = np.array(light.GetDiffuseColor(), dtype=np.float64)  # VTK's lightColor
    common = dict(
        color=color,
        ambient=(0.0, 0.0, 0.0),  # VTK ignores a light's ambient colour
        intensity=float(light.GetIntensity()),
        shadows=shadows,
        shadow_strength=float(np.clip(light.GetShadowAttenuation(), 0.0, 1.0)),
        frame=frame,
    )
    axis = focal - position
    type_name = {_HEADLIGHT: "headlight", _CAMERA_LIGHT: "camera light"}.get(kind, "scene light")
    name = f"{type(light).__name__} ({type_name})"
    if not light.GetPositional():
        if not np.linalg.norm(axis) > 0:
            raise ValueError(
                f"{name}: a directional light needs a focal point apart from its position, "
                f"got both at {tuple(position.tolist())}"
            )
        return DistantLight(axis, **common)
    att = tuple(float(x) for x in light.GetAttenuationValues())
    cone = float(light.GetConeAngle())
    if cone >= 90.0:  # VTK: no cone
        return PointLight(position, attenuation=att, **common)
    if cone <= 0.0:
        raise ValueError(f"{name}: cone_angle {cone:g} lights nothing; use 90 for no cone")
    if not np.linalg.norm(axis) > 0:
        raise ValueError(
            f"{name}: a spotlight (cone_angle {cone:g} < 90) needs a focal point apart from "
            f"its position, got both at {tuple(position.tolist())}"
        )
    return SpotLight(
        position, axis, cutoff=cone, exponent=float(light.GetExponent()), attenuation=att,
        **common,
    )  # fmt: skip


def has_shadows(renderer: Any) -> bool:
    """Whether a renderer draws shadows (``plotter.enable_shadows()``: a shadow-map pass).

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)
    >>> has_shadows(pl.renderer)
    False
    >>> pl.enable_shadows()
    >>> has_shadows(pl.renderer)
    True
    """
    passes = getattr(renderer, "_render_passes", None)
    if getattr(passes, "_shadow_map_pass", None) is not None:
        return True
    if getattr(renderer, "_shadow_pass", None) is not None:
        return True
    top = renderer.GetPass() if hasattr(renderer, "GetPass") else None
    return _contains_shadow_pass(top, depth=0)


def _contains_shadow_pass(node: Any, depth: int) -> bool:
    from vtkmodules.vtkRenderingOpenGL2 import vtkShadowMapPass

    if node is None or depth > 8:
        return False
    if isinstance(node, vtkShadowMapPass):
        return True
    for getter in ("GetDelegatePass", "GetOpaquePass", "GetShadowMapBakerPass"):
        child = getattr(node, getter, None)
        if child is not None and _contains_shadow_pass(child(), depth + 1):
            return True
    passes = node.GetPasses() if hasattr(node, "GetPasses") else None
    if passes is not None:
        for i in range(passes.GetNumberOfItems()):
            if _contains_shadow_pass(passes.GetItemAsObject(i), depth + 1):
                return True
    return False


def vtk_lights(renderer: Any) -> list[Any]:
    """The ``vtkLight`` s a renderer draws with: those switched on, or VTK's own headlight.

    A renderer with no light switched on and automatic light creation on (PyVista's
    ``lighting=None``) gets a headlight from VTK on its first render
    (``vtkRenderer::CreateLight``); it is returned here even before that render.
    """
    from vtkmodules.vtkRenderingCore import vtkLight

    lights = [x for x in renderer.GetLights() if x.GetSwitch()]
    if not lights and renderer.GetAutomaticLightCreation():
        head = vtkLight()
        head.SetLightTypeToHeadlight()
        lights = [head]
    return lights


def plotter_lights(plotter: Any, *, renderer: Any = None) -> tuple[list[Light], bool]:
    """Every light a plotter's renderer draws with, as vislight lights (``Lighting.from_plotter``).

    Parameters
    ----------
    plotter : pyvista.Plotter
    renderer : vtkRenderer, optional
        Which renderer's lights to take (the active one by default).

    Returns
    -------
    lights : list of Light
        ``AmbientLight(1.0)`` (VTK's implicit ambient light: every material's
        ``ambient`` is drawn as if lit by white of 1), then every light switched on,
        converted by :func:`from_pyvista` (the light kit's key, fill, two back lights
        and headlight; ``lighting="three lights"``'s camera lights; a lone headlight,
        also VTK's automatic one; lights added by hand). Lights cast shadows only if
        the renderer draws shadows (``plotter.enable_shadows()``); with
        ``plotter.enable_ssao(radius, kernel_size=k)`` the ambient light is occluded
        (``occlusion_distance=radius``, ``samples=k``). With the
        renderer's ``LightFollowCamera`` off, camera lights are placed where the
        current camera puts them, in world coordinates, as VTK leaves them.
    two_sided : bool
        The renderer's two-sided lighting.

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)  # PyVista's default light kit
    >>> lights, two_sided = plotter_lights(pl)
    >>> [type(x).__name__ for x in lights][:3], len(lights)
    (['AmbientLight', 'DistantLight', 'DistantLight'], 6)
    >>> {x.frame for x in lights[1:]}
    {'camera'}
    """
    if not hasattr(plotter, "renderers"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    ren = plotter.renderer if renderer is None else renderer
    lights = _renderer_lights(ren)
    if len(lights) == 1:
        warnings.warn(
            "the renderer has no light (lighting='none', automatic light creation off): "
            "VTK draws its surfaces unlit, ambient + diffuse colour; the taken-over "
            "lighting gives only the ambient term until lights are added",
            ApproximationWarning,
            stacklevel=3,
        )
    for i, other in enumerate(plotter.renderers):
        if other is not ren and _renderer_lights(other) != lights:
            warnings.warn(
                f"renderer {i} of the plotter has other lights than the renderer taken "
                "over; applied to the plotter, the lighting lights every renderer with "
                "the same lights (pass renderer= to take over another)",
                ApproximationWarning,
                stacklevel=3,
            )
            break
    return lights, bool(ren.GetTwoSidedLighting())


def ssao_pass(renderer: Any) -> Any:
    """The renderer's SSAO pass (``plotter.enable_ssao()``; PyVista keeps it on the
    renderer's render passes), or ``None``.

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)
    >>> ssao_pass(pl.renderer) is None
    True
    >>> pl.enable_ssao(radius=0.3, kernel_size=32)
    >>> ssao_pass(pl.renderer).GetKernelSize()
    32
    """
    passes = getattr(renderer, "_render_passes", None)
    return getattr(passes, "_ssao_pass", None)


def _renderer_lights(ren: Any) -> list[Light]:
    shadows = has_shadows(ren)
    ssao = ssao_pass(ren)
    if ssao is None:
        lights: list[Light] = [AmbientLight(1.0)]
    else:  # the plot's SSAO: occluded ambient light (docs/model.md, "Ambient occlusion")
        lights = [
            AmbientLight(
                1.0,
                occlusion=True,
                occlusion_distance=float(ssao.GetRadius()),
                samples=int(ssao.GetKernelSize()),
            )
        ]
    follow = bool(ren.GetLightFollowCamera())
    for light in vtk_lights(ren):
        converted = from_pyvista(light, shadows=shadows)
        if converted.frame == "camera" and not follow:
            converted = converted.in_world(_camera_matrix(ren))
        lights.append(converted)
    return lights


def _camera_matrix(renderer: Any) -> Any:
    from vislight.core.lights import camera_light_matrix

    return camera_light_matrix(renderer.GetActiveCamera())
