"""GLSL for docs/model.md, generated from small snippets for exactly what a scene needs.

:func:`spec_for` reduces a :class:`~vislight.Lighting` and a material to a
:class:`ShaderSpec`: the light kinds in order, which lights are attenuated,
which have a specular term, the specular model, two-sided lighting and the
interpolation. Only these *structural* facts shape the source;
every value (colours, positions, coefficients, shininess) is a uniform, so
changing a value never recompiles (see :mod:`vislight.renderers.shader`).

:func:`replacements` turns a spec into VTK shader replacements
(``(stage, tag, replace_first) -> code``) and :func:`source` into one
readable text.  The generated code

- has no spot code without spotlights, no attenuation arithmetic for lights
  whose attenuation is ``(1, 0, 0)``, and no specular code for a light whose
  specular row is zero or a material without a specular row;
- guards every hard case of docs/model.md, "Hard cases": ``normalize(0)`` (zero normal: only the
  ambient terms), ``d = 0`` (the light at the point: only its ambient row),
  ``v + l = 0`` (``S = 0``) and ``pow(0, 0)`` (``alpha = 0``: ``S = 1`` where
  ``n.l > 0``; huge ``alpha`` underflows to 0);
- treats a *back face* (two-sided lighting) as the triangle facing away,
  ``gl_FrontFacing == false``, and flips its normal; the vertex stage of
  Gouraud, which cannot see the face, computes both orientations.

Examples
--------
>>> from vislight import Lighting, PointLight
>>> from vislight.renderers.glsl import source, spec_for
>>> text = source(spec_for(Lighting([PointLight((0, 0, 5))])))
>>> "f_spot" in text, "f_att" in text, "vl_Ls0" in text
(False, False, True)
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from vislight.core.geometry import unit_rows
from vislight.core.lights import resolve_lights
from vislight.core.limits import gl_light_scale
from vislight.core.materials import Material
from vislight.core.validate import as_bool
from vislight.kernel.specification import DISTANT, KIND_NAMES, SPOT, pack_lights, specular_exponent
from vislight.renderers.builtin import total_ambient

__all__ = [
    "ActorLighting",
    "LightSpec",
    "ShaderSpec",
    "effective",
    "general_spec",
    "glsl",
    "light_values",
    "material_values",
    "replacements",
    "occlusion_channels",
    "shadow_channels",
    "shadow_values",
    "source",
    "spec_for",
    "uniform_types",
    "view_geometry",
]

#: Below this length (relative to 1) an interpolated normal counts as zero
#: (docs/model.md, "Hard cases": zero-length normal), as in the numpy reference.
ZERO_NORMAL = 1e-12
#: ``d`` below this fraction of ``max(1, |p|)`` counts as ``d = 0`` (float32 resolution).
ZERO_DISTANCE = 1e-6
#: ``|v + l|`` below this counts as zero (``S = 0``, docs/model.md, "Hard cases").
ZERO_HALFWAY = 1e-6


@dataclasses.dataclass(frozen=True)
class LightSpec:
    """Structural facts of one non-ambient light.

    ``kind`` is ``"point"``, ``"spot"``, ``"distant"`` or ``"general"`` (one
    slot that handles every kind through uniforms: the everything-enabled
    shader the benchmark compares against).
    """

    kind: str
    attenuated: bool
    specular: bool
    #: Shadow channel ``m >= 0``: the light's diffuse and specular terms are multiplied by
    #: ``1 - s (1 - V)``, ``V`` read from component ``m % 4`` of block ``m // 4`` (the
    #: viewport-sized blocks lie side by side) of the visibility texture ``vl_vis``
    #: (docs/model.md, "Shadows"); -1: no shadow code.
    shadow: int = -1


@dataclasses.dataclass(frozen=True)
class ShaderSpec:
    """Everything that shapes the generated source (values are uniforms)."""

    lights: tuple[LightSpec, ...]
    model: str
    two_sided: bool
    interpolation: str
    #: Channels of the visibility texture holding the ambient occlusion ``A`` of each
    #: occluding ambient light, in their order in the lighting (docs/model.md, "Ambient
    #: occlusion"); empty: no occlusion code (the source of a scene without it).
    occlusion: tuple[int, ...] = ()

    @property
    def has_specular(self) -> bool:
        """Whether any light emits specular code."""
        return any(light.specular for light in self.lights)

    @property
    def has_shadows(self) -> bool:
        """Whether any light reads the visibility texture."""
        return any(light.shadow >= 0 for light in self.lights)

    @property
    def reads_texture(self) -> bool:
        """Whether the source reads the visibility texture (shadows or occlusion)."""
        return self.has_shadows or bool(self.occlusion)

    @property
    def blocks(self) -> int:
        """How many viewport-sized blocks of the visibility texture it samples (4 lights each)."""
        used = [light.shadow for light in self.lights if light.shadow >= 0]
        used += list(self.occlusion)
        return max(used) // 4 + 1 if used else 0

    @property
    def stages(self) -> tuple[str, ...]:
        """Shader stages that carry the lighting uniforms."""
        return ("vertex", "fragment") if self.interpolation == "gouraud" else ("fragment",)


@dataclasses.dataclass(frozen=True)
class ActorLighting:
    """The lighting whose rows one actor's uniforms carry (made by :func:`effective`).

    It has the attributes :func:`spec_for` and the shader's value functions
    read (``lights``, ``model``, ``blinn_scale``, ``interpolation``,
    ``two_sided``); ``spectral`` says whether the light rows are the spectral
    products of :func:`vislight.exact_lights` (then the material is white).
    """

    lights: tuple
    model: str
    blinn_scale: float
    interpolation: str
    two_sided: bool
    spectral: bool


def effective(
    lighting: Any, material: Material | None, *, scalar_colors: bool = False
) -> tuple[ActorLighting, Material | None]:
    """The light rows and material the shader feeds an actor with ``material``.

    A thin wrapper of :func:`vislight.spectral.effective_lights` (shared with
    the ray tracer) that packs the rows with the lighting's model choices.

    Where a light row or the material carries a spectrum (``.spectra``) and the
    actor is not coloured by scalars, the lights are those of
    :func:`vislight.exact_lights` (same geometry, rows = the spectral products
    ``P_i,row`` of docs/model.md's ``R_row * L_i,row``, desaturated into gamut) and
    the material is white (rows of ones, same shininess): the componentwise
    products the GLSL computes are then the spectral ones, at no cost per
    pixel. Otherwise (no spectrum, or scalar-mapped colours, which are RGB
    without a spectrum) the lighting's own rows and the material are used.

    Examples
    --------
    >>> import vislight as vl
    >>> lighting = vl.Lighting([vl.PointLight((0, 0, 5), color=vl.illuminant("A"))])
    >>> m = vl.Material(color=vl.reflectance("dark skin"))
    >>> lit, white = effective(lighting, m)
    >>> lit.spectral, white.diffuse.tolist()
    (True, [1.0, 1.0, 1.0])
    >>> effective(lighting, m, scalar_colors=True)[0].spectral
    False
    """
    if not hasattr(lighting, "lights") or not hasattr(lighting, "interpolation"):
        raise TypeError(f"lighting must be a vislight Lighting, got {type(lighting).__name__}")
    if material is not None and not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    from vislight.spectral.products import effective_lights

    lights, material, spectral = effective_lights(
        tuple(lighting.lights), material, scalar_colors=scalar_colors
    )
    lit = ActorLighting(
        lights, lighting.model, float(lighting.blinn_scale), lighting.interpolation,
        bool(lighting.two_sided), bool(spectral),
    )  # fmt: skip
    return lit, material


def shadow_channels(lighting: Any) -> dict[int, int]:
    """Index in ``lighting.lights`` -> shadow channel, for the lights whose shadows are drawn.

    The lights that cast shadows (:func:`vislight.shadows.visibility.casts_shadows`), numbered in
    order: channel ``m`` is component ``m % 4`` of block ``m // 4`` of the visibility
    texture.

    Examples
    --------
    >>> from vislight import AmbientLight, DistantLight, Lighting, PointLight
    >>> shadow_channels(Lighting([AmbientLight(), PointLight(shadows=False), DistantLight()]))
    {2: 0}
    """
    from vislight.shadows.visibility import casts_shadows

    out: dict[int, int] = {}
    for i, light in enumerate(lighting.lights):
        if casts_shadows(light):
            out[i] = len(out)
    return out


def occlusion_channels(lighting: Any, first: int = 0) -> dict[int, int]:
    """Index in ``lighting.lights`` -> texture channel, for the occluding ambient lights.

    Numbered from ``first`` (after the shadow channels, :func:`shadow_channels`), in
    order (docs/model.md, "Ambient occlusion").

    Examples
    --------
    >>> from vislight import AmbientLight, Lighting, PointLight
    >>> occlusion_channels(Lighting([PointLight(), AmbientLight(0.2, occlusion=True)]), 1)
    {1: 1}
    """
    out: dict[int, int] = {}
    for i, light in enumerate(lighting.lights):
        if light.kind == "ambient" and light.occlusion and light.matrix[0].any():
            out[i] = first + len(out)
    return out


def spec_for(
    lighting: Any, material: Material | None = None, *, shadows: Any = None
) -> ShaderSpec:
    """The structure of the shader for ``lighting`` on a ``material``.

    With ``material=None`` the material is assumed to have a specular row.
    ``shadows`` maps light indices to shadow channels; ``None`` (the default) takes
    the lighting's own, :func:`shadow_channels` (every light with ``shadows=True``)
    then :func:`occlusion_channels` (every ambient light with ``occlusion=True``),
    as the shader backend does; ``{}``: no shadow or occlusion code. An ambient
    light's index maps to the channel of its occlusion ``A``.
    The structure follows the rows given; for a spectral scene give it the
    rows the shader feeds, ``spec_for(*effective(lighting, material))``, so that
    a light gets specular code exactly when its specular product is non-zero.

    Examples
    --------
    >>> from vislight import DistantLight, Lighting, Material, SpotLight
    >>> lighting = Lighting([SpotLight((0, 0, 5)), DistantLight((0, 0, -1))])
    >>> [s.kind for s in spec_for(lighting).lights]
    ['spot', 'distant']
    >>> spec_for(lighting, Material(specular=0.0)).has_specular
    False
    """
    if not hasattr(lighting, "lights") or not hasattr(lighting, "interpolation"):
        raise TypeError(f"lighting must be a vislight Lighting, got {type(lighting).__name__}")
    if material is not None and not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    mat_spec = True if material is None else material.has_specular
    out = []
    if shadows is None:
        channels = shadow_channels(lighting)
        channels.update(occlusion_channels(lighting, len(channels)))
    else:
        channels = dict(shadows)
    occlusion = [
        channels[index]  # R_a L_a A (uniform vl_Ao{k})
        for index, light in enumerate(lighting.lights)
        if light.kind == "ambient"
        and light.occlusion
        and index in channels
        and light.matrix[0].any()
    ]
    lit = [(i, x) for i, x in enumerate(lighting.lights) if x.kind != "ambient"]  # A: vl_A
    rows = pack_lights([x for _, x in lit])  # the one light-kind dispatch
    for (index, light), row in zip(lit, rows, strict=True):
        kind = KIND_NAMES[row[0]]
        specular = bool(mat_spec and light.matrix[2].any())
        lit = specular or bool(light.matrix[1].any())  # no terms: nothing to shadow
        out.append(
            LightSpec(
                kind,
                attenuated=kind != "distant" and light.is_attenuated,
                specular=specular,
                shadow=channels.get(index, -1) if lit else -1,
            )
        )
    interpolation = lighting.interpolation or "phong"  # None: the actor's own (shader.py)
    return ShaderSpec(
        tuple(out), lighting.model, lighting.two_sided, interpolation, tuple(occlusion)
    )


def general_spec(spec: ShaderSpec) -> ShaderSpec:
    """The everything-enabled variant of ``spec``: every light slot general.

    Each slot computes position or direction, attenuation, the spot cone and
    the specular term whatever the light is (the benchmark's baseline for
    what specialisation saves).
    """
    lights = tuple(LightSpec("general", True, True, light.shadow) for light in spec.lights)
    return dataclasses.replace(spec, lights=lights)


def uniform_types(spec: ShaderSpec) -> dict[str, str]:
    """Name -> GLSL type of every uniform the spec's source reads.

    Examples
    --------
    >>> from vislight import Lighting, PointLight
    >>> sorted(uniform_types(spec_for(Lighting([PointLight()]))))[:4]
    ['vl_A', 'vl_Ld0', 'vl_Ls0', 'vl_P0']
    """
    out = {
        # I_a + sum_i L_i,a (docs/model.md, "The colour of a point": ambient rows never attenuated)
        "vl_A": "vec3",
        "vl_matA": "vec3",  # R_a
        "vl_matD": "vec3",  # R_d
        "vl_ka": "float",  # k_a: scalar colouring keeps the coefficients
        "vl_kd": "float",  # k_d
        "vl_parallel": "float",  # 1 for a parallel projection
    }
    if spec.has_specular:
        out["vl_matS"] = "vec3"  # R_s
        out["vl_shin"] = "float"  # alpha (Phong) or k alpha (Blinn-Phong)
    for i, light in enumerate(spec.lights):
        out[f"vl_Ld{i}"] = "vec3"
        if light.specular:
            out[f"vl_Ls{i}"] = "vec3"
        if light.kind == "general":
            out[f"vl_Q{i}"] = "vec4"  # (q, 1) or (l, 0)
        elif light.kind == "distant":
            out[f"vl_W{i}"] = "vec3"  # l = -normalize(w), view space
        else:
            out[f"vl_P{i}"] = "vec3"  # q, view space
        if light.attenuated:
            out[f"vl_att{i}"] = "vec3"
        if light.kind in ("spot", "general"):
            out[f"vl_U{i}"] = "vec3"  # spot axis u, view space
            out[f"vl_cos{i}"] = "float"  # cos(theta_c)
            out[f"vl_exp{i}"] = "float"  # e
        if light.shadow >= 0:
            out[f"vl_str{i}"] = "float"  # s: shadow strength
    for k in range(len(spec.occlusion)):
        out[f"vl_Ao{k}"] = "vec3"  # L_a of occluding ambient light k
    if spec.reads_texture:
        out["vl_origin"] = "vec2"  # the viewport's lower-left pixel in the framebuffer
        if spec.blocks > 1:
            out["vl_block"] = "float"  # the viewport's width: the stride between blocks
    return out


#: The visibility texture (``sampler2D``): bound by the backend, not a custom uniform
#: (VTK's uniform lists hold no samplers).
SAMPLER = "vl_vis"


# --- uniform values ----------------------------------------------------------

#: f_spot's cone for a general slot holding a light without one: always inside.
_NO_CONE = -2.0


def light_values(lighting: Any, spec: ShaderSpec) -> dict[str, Any]:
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
    occluding = _occluding(lighting.lights, spec)
    out: dict[str, Any] = {
        "vl_A": total_ambient(
            tuple(x for x in lighting.lights if all(x is not o for o in occluding))
        )
    }
    for k, light in enumerate(occluding):
        out[f"vl_Ao{k}"] = total_ambient((light,))
    lights = [x for x in lighting.lights if x.kind != "ambient"]
    rows = pack_lights(lights)
    for i, (light, ls, row) in enumerate(zip(lights, spec.lights, rows, strict=True)):
        m = light.matrix * gl_light_scale(light, f"lights[{i}]")  # float32 uniforms
        out[f"vl_Ld{i}"] = m[1]
        if ls.specular:
            out[f"vl_Ls{i}"] = m[2]
        if ls.attenuated:
            out[f"vl_att{i}"] = np.asarray(light.attenuation)  # (1, 0, 0) for a distant light
        if ls.kind in ("spot", "general"):
            is_spot = row[0] == SPOT
            out[f"vl_cos{i}"] = float(row[7]) if is_spot else _NO_CONE
            out[f"vl_exp{i}"] = float(row[8]) if is_spot else 0.0
    return out


def _occluding(lights: Any, spec: ShaderSpec) -> list:
    """The ambient lights whose term ``spec`` multiplies by ``A`` (in order)."""
    if not spec.occlusion:
        return []
    out = [x for x in lights if x.kind == "ambient" and x.occlusion and x.matrix[0].any()]
    if len(out) != len(spec.occlusion):
        raise ValueError(
            f"spec.occlusion has {len(spec.occlusion)} channel(s) for {len(out)} occluding "
            "ambient light(s)"
        )
    return out


def view_geometry(lighting: Any, spec: ShaderSpec, camera: Any) -> dict[str, Any]:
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
    rows = pack_lights(resolve_lights(lighting.lights, camera))  # ambient lights skipped
    for i, (row, ls) in enumerate(zip(rows, spec.lights, strict=True)):
        if row[0] == DISTANT:
            l_vc = unit_rows(rot @ row[1:4], 1e-12)  # l = -normalize(w)
            if ls.kind == "general":
                out[f"vl_Q{i}"] = np.append(l_vc, 0.0)
            else:
                out[f"vl_W{i}"] = l_vc
        else:
            q_vc = rot @ row[1:4] + shift
            if ls.kind == "general":
                out[f"vl_Q{i}"] = np.append(q_vc, 1.0)
            else:
                out[f"vl_P{i}"] = q_vc
        if ls.kind in ("spot", "general"):
            axis = row[4:7] if row[0] == SPOT else np.array([0.0, 0, -1])
            out[f"vl_U{i}"] = unit_rows(rot @ axis, 1e-12)
    return out


def material_values(lighting: Any, material: Material, spec: ShaderSpec) -> dict[str, Any]:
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


def shadow_values(lighting: Any, spec: ShaderSpec) -> dict[str, Any]:
    """The shadow strengths ``s`` of the shadowed lights (``vl_str{i}``).

    ``s`` is the fraction of a light's diffuse and specular terms a full shadow
    removes (docs/model.md, "Shadows").

    Examples
    --------
    >>> from vislight import Lighting, PointLight
    >>> lighting = Lighting([PointLight()])
    >>> shadow_values(lighting, spec_for(lighting, shadows=shadow_channels(lighting)))
    {'vl_str0': 1.0}
    """
    out: dict[str, Any] = {}
    lights = [x for x in lighting.lights if x.kind != "ambient"]
    for i, (light, ls) in enumerate(zip(lights, spec.lights, strict=True)):
        if ls.shadow >= 0:
            out[f"vl_str{i}"] = float(light.shadow_strength)
    return out


def _matrix(m: Any) -> np.ndarray:
    return np.array([[m.GetElement(r, c) for c in range(4)] for r in range(4)])


# --- snippets ---------------------------------------------------------------

_HELPERS = f"""\
// vislight: x^e for x >= 0 without pow(0, 0) (docs/model.md, "Hard cases": alpha = 0 gives 1)
// and without NaN for huge e (underflows to 0).
float vl_pow(float x, float e)
{{
  if (e == 0.0) return 1.0;
  return (x > 0.0) ? pow(min(x, 1.0), e) : 0.0;
}}
// normalize() that keeps a zero vector zero (docs/model.md, "Hard cases": zero normal)
vec3 vl_unit(vec3 a, float eps)
{{
  float len = length(a);
  return (len > eps) ? a / len : vec3(0.0);
}}
const float VL_ZERO_NORMAL = {ZERO_NORMAL:g};
"""


def _terms(
    i: int, light: LightSpec, model: str, factor: str, normal: str, suffix: str, acc: str = ""
) -> str:
    """Diffuse and specular of light ``i`` for the normal ``normal``.

    The terms of docs/model.md, "The colour of a point".

    They are added to ``vl_dif{acc}{suffix}`` and ``vl_spe{acc}{suffix}``.
    """
    lines = [
        f"    float vl_ndl{suffix} = dot({normal}, vl_l);",
        f"    if (vl_ndl{suffix} > 0.0) {{  // S = 0 and no diffuse where n.l <= 0",
        f"      vl_dif{acc}{suffix} += {factor}vl_Ld{i} * vl_ndl{suffix};",
    ]
    if light.specular:
        if model == "phong":
            lines.append(
                f"      float vl_S = vl_pow(max(dot(2.0 * vl_ndl{suffix} * {normal} - vl_l, vl_V),"
                " 0.0), vl_shin);  // (r.v)^alpha"
            )
        else:
            lines += [
                "      vec3 vl_h = vl_V + vl_l;",
                "      float vl_hl = length(vl_h);  // v + l = 0: S = 0",
                f"      float vl_S = (vl_hl > {ZERO_HALFWAY:g}) ? vl_pow(max(dot({normal}, vl_h)"
                " / vl_hl, 0.0), vl_shin) : 0.0;  // (n.h)^(k alpha)",
            ]
        lines.append(f"      vl_spe{acc}{suffix} += {factor}vl_Ls{i} * vl_S;")
    lines.append("    }")
    return "\n".join(lines) + "\n"


def _shadow_factor(i: int, light: LightSpec) -> str:
    """``1 - s (1 - V)`` of light ``i``, ``V`` from its channel of the visibility texture.

    :meth:`vislight.Light.shadow_factor` in GLSL (docs/model.md, "Shadows").
    """
    m = light.shadow
    px = "vl_px" if m < 4 else f"vl_px + ivec2({m // 4} * int(vl_block), 0)"
    return f"(1.0 - vl_str{i} * (1.0 - texelFetch({SAMPLER}, {px}, 0).{'rgba'[m % 4]}))"


def _light_block(
    i: int, light: LightSpec, model: str, both_sides: bool = False, stage: str = "fragment"
) -> str:
    """The terms of light ``i`` added to ``vl_dif`` and ``vl_spe``.

    The terms of docs/model.md, "The colour of a point".

    ``both_sides`` also adds the terms for the flipped normal to ``vl_difB`` and
    ``vl_speB`` (the vertex stage of two-sided Gouraud, which cannot know the
    face's orientation; the fragment stage picks one by ``gl_FrontFacing``).
    A shadowed light (``light.shadow >= 0``) multiplies its terms by
    ``1 - s (1 - V)`` (docs/model.md, "Shadows") in the fragment stage; in the
    vertex stage its terms go to their own sums ``vl_difL{i}``, ``vl_speL{i}``,
    which the fragment stage multiplies by the factor of its pixel.
    """
    lines = [f"  {{ // light {i}: {light.kind}"]
    guard = False
    if light.kind == "distant":
        lines.append(f"    vec3 vl_l = vl_W{i};")
    else:
        if light.kind == "general":
            # w = 1: q - p; w = 0: the direction l itself (d = 1)
            lines.append(f"    vec3 vl_tl = vl_Q{i}.xyz - vl_Q{i}.w * vl_pos;")
        else:
            lines.append(f"    vec3 vl_tl = vl_P{i} - vl_pos;  // q - p")
        lines += [
            "    float vl_d = length(vl_tl);",
            "    if (vl_d > vl_deps) {  // d = 0: only this light's ambient row",
            "    vec3 vl_l = vl_tl / vl_d;",
        ]
        guard = True
    factor = ""
    if light.attenuated:
        lines.append(
            f"    float vl_f = 1.0 / dot(vl_att{i}, vec3(1.0, vl_d, vl_d * vl_d));"
            "  // f_att = 1/(a + b d + c d^2)"
        )
        factor = "vl_f * "
    if light.kind in ("spot", "general"):
        if not light.attenuated:
            lines.append("    float vl_f = 1.0;")
        lines += [
            f"    float vl_ct = -dot(vl_U{i}, vl_l);  // cos(theta) = u.(-l)",
            f"    vl_f *= (vl_ct >= vl_cos{i}) ? vl_pow(vl_ct, vl_exp{i}) : 0.0;  // f_spot",
        ]
        factor = "vl_f * "
    acc = ""
    if light.shadow >= 0:
        if stage == "fragment":
            lines.append(
                f"    float vl_sh = {_shadow_factor(i, light)};  // 1 - s (1 - V): shadow"
            )
            factor += "vl_sh * "
        else:
            acc = f"L{i}"  # own sums: the fragment stage applies its pixel's factor
    text = "\n".join(lines) + "\n" + _terms(i, light, model, factor, "vl_N", "", acc)
    if both_sides:
        text += _terms(i, light, model, factor, "-vl_N", "B", acc)
    if guard:
        text += "    }\n"
    return text + "  }\n"


def _sums(spec: ShaderSpec, stage: str) -> list[str]:
    """Names of the light sums the stage accumulates (and Gouraud passes on)."""
    both = stage == "vertex" and spec.two_sided
    accs = [""]
    if stage == "vertex":
        accs += [f"L{i}" for i, light in enumerate(spec.lights) if light.shadow >= 0]
    names = []
    for acc in accs:
        names.append(f"vl_dif{acc}")
        if spec.has_specular:
            names.append(f"vl_spe{acc}")
    if both:
        names += [name + "B" for name in names]
    return names


def _model_body(spec: ShaderSpec, pos: str, raw_normal: str, stage: str = "fragment") -> str:
    """Normal, view vector and the light sum at position ``pos`` (view coordinates)."""
    both = stage == "vertex" and spec.two_sided
    out = [
        f"  vec3 vl_pos = {pos};",
        f"  vec3 vl_N = vl_unit({raw_normal}, VL_ZERO_NORMAL);  // zero normal: ambient only",
        "  vec3 vl_V = (vl_parallel > 0.5) ? vec3(0.0, 0.0, 1.0) : vl_unit(-vl_pos, 0.0);",
    ]
    if spec.two_sided and stage == "fragment":
        out.append(
            "  if (gl_FrontFacing == false) { vl_N = -vl_N; }  // two-sided: a back face's n"
            " towards the viewer"
        )
    if spec.reads_texture and stage == "fragment":
        out.append(_PIXEL)
    out += [f"  vec3 {name} = vec3(0.0);" for name in _sums(spec, stage)]
    if any(light.kind != "distant" for light in spec.lights):
        out.append(f"  float vl_deps = {ZERO_DISTANCE:g} * max(1.0, length(vl_pos));")
    text = "\n".join(out) + "\n"
    for i, light in enumerate(spec.lights):
        text += _light_block(i, light, spec.model, both, stage)
    return text


#: The pixel of this fragment in the viewport's visibility texture.
_PIXEL = "  ivec2 vl_px = ivec2(gl_FragCoord.xy - vl_origin);  // this pixel's visibility texel"


_FACE_NORMAL = """\
  // face normal from screen-space derivatives of the view-space position:
  // (p2 - p1) x (p3 - p1) of a counter-clockwise triangle (docs/model.md, "Interpolation")
  vec3 vl_nraw = cross(vl_fdx, vl_fdy);
  if (gl_FrontFacing == false) { vl_nraw = -vl_nraw; }
"""

_COLORS = """\
#ifdef VL_UNIFORM_COLOR
  vec3 vl_Ra = vl_matA;
  vec3 vl_Rd = vl_matD;
#else
  // scalar colouring: the mapped colour c replaces the material colour,
  // R_a = k_a c and R_d = k_d c (VTK gives ambientColor = k_a' c, diffuseColor = k_d' c)
  vec3 vl_c = (ambientIntensity > 0.0) ? ambientColor / ambientIntensity
    : ((diffuseIntensity > 0.0) ? diffuseColor / diffuseIntensity : vec3(0.0));
  vec3 vl_Ra = vl_ka * vl_c;
  vec3 vl_Rd = vl_kd * vl_c;
#endif
"""


def _channel(m: int) -> str:
    """Channel ``m`` of this pixel's texel of the visibility texture."""
    px = "vl_px" if m < 4 else f"vl_px + ivec2({m // 4} * int(vl_block), 0)"
    return f"texelFetch({SAMPLER}, {px}, 0).{'rgba'[m % 4]}"


def _ambient_sum(spec: ShaderSpec) -> str:
    """``R_a (I_a + sum L_i,a)``, each occluding ambient light's ``L_a`` times its pixel's
    ``A`` (docs/model.md, "Ambient occlusion")."""
    if not spec.occlusion:
        return "vl_Ra * vl_A"
    occ = " + ".join(f"vl_Ao{k} * {_channel(m)}" for k, m in enumerate(spec.occlusion))
    return f"vl_Ra * (vl_A + {occ})"


#: VTK's flat normal for its SSAO G-buffer: the face normal turned towards the viewer
_SSAO_NORMAL = """\
vec3 vl_ssao_n(vec3 n, vec3 p) {
  n = normalize(n);
  return (dot(n, p) > 0.0) ? -n : n;
}
"""

#: VTK's line for a uniform (not scalar) colour; marked so the material uniforms are used.
UNIFORM_COLOR_MARK = "vec3 ambientColor = ambientIntensity * ambientColorUniform;"


def replacements(spec: ShaderSpec) -> dict[tuple[str, str, bool], str]:
    """VTK shader replacements for ``spec``: ``(stage, original, replace_first) -> code``.

    Pre-replacements (``replace_first=True``) put vislight's code at VTK's
    tags before VTK fills them; post-replacements mark what VTK generated
    (point normals, uniform material colour) with ``#define`` s that the code
    tests, so one source serves meshes with and without point normals.
    """
    fs_total = (
        _ambient_sum(spec)
        + " + vl_Rd * vl_dif"
        + (" + vl_matS * vl_spe" if spec.has_specular else "")
    )
    out: dict[tuple[str, str, bool], str] = {}
    # marks: what VTK generated
    out[("fragment", "in vec3 normalVCVSOutput;", False)] = (
        "in vec3 normalVCVSOutput;\n#define VL_POINT_NORMALS 1"
    )
    out[("fragment", UNIFORM_COLOR_MARK, False)] = (
        UNIFORM_COLOR_MARK + "\n#define VL_UNIFORM_COLOR 1"
    )
    out[("fragment", "float emix = clamp(", False)] = "\n#define VL_EDGES 1\nfloat emix = clamp("
    # Gouraud: the light sums travel from the vertex stage as varyings
    # (both orientations when two-sided: the vertex stage cannot see the face;
    # a shadowed light's own sums, to be multiplied by its pixel's factor)
    varyings = _sums(spec, "vertex")
    gouraud = spec.interpolation == "gouraud"
    fs_dec = "//VTK::Light::Dec\n" + _HELPERS + _SSAO_NORMAL
    if spec.reads_texture:
        fs_dec += f"uniform sampler2D {SAMPLER};  // visibility V per pixel and light\n"
    if gouraud:
        fs_dec += "".join(f"in vec3 {name}VSOut;\n" for name in varyings)
    out[("fragment", "//VTK::Light::Dec", True)] = fs_dec
    out[("fragment", "//VTK::UniformFlow::Impl", True)] = (
        "#ifndef VL_POINT_NORMALS\n"
        "  // derivatives in uniform control flow, scaled to O(1) as VTK does\n"
        "  float vl_fs = 1.0 / max(length(fwidth(vertexVC.xyz)), 1e-30);\n"
        "  vec3 vl_fdx = dFdx(vertexVC.xyz) * vl_fs;\n"
        "  vec3 vl_fdy = dFdy(vertexVC.xyz) * vl_fs;\n"
        "#endif\n"
        "  //VTK::UniformFlow::Impl\n"
    )
    # the raw normal: VTK would normalise it (NaN for a zero normal) and flip back faces
    out[("fragment", "//VTK::Normal::Impl", True)] = (
        "#ifdef VL_POINT_NORMALS\n"
        "  vec3 vl_nraw = normalVCVSOutput;  // interpolated, not yet renormalised\n"
        "#else\n" + _FACE_NORMAL + "#endif\n"
    )
    if gouraud:
        picked = _PIXEL + "\n" if spec.reads_texture else ""
        for name in ["vl_dif"] + (["vl_spe"] if spec.has_specular else []):
            terms = [(name, "")] + [
                (f"{name}L{i}", f"{_shadow_factor(i, light)} * ")
                for i, light in enumerate(spec.lights)
                if light.shadow >= 0
            ]
            parts = []
            for var, factor in terms:
                if spec.two_sided:
                    parts.append(f"{factor}(gl_FrontFacing ? {var}VSOut : {var}BVSOut)")
                else:
                    parts.append(f"{factor}{var}VSOut")
            note = "  // two-sided: the back face's terms" if spec.two_sided else ""
            picked += f"  vec3 {name} = " + "\n    + ".join(parts) + f";{note}\n"
        fs_light = (
            "#ifdef VL_POINT_NORMALS\n"
            "  // Gouraud: the light terms were evaluated per vertex and interpolated\n"
            + picked
            + "#else\n"
            "  // no point normals: face normals per fragment (flat result)\n"
            + _model_body(spec, "vertexVC.xyz", "vl_nraw")
            + "#endif\n"
        )
    else:
        fs_light = _model_body(spec, "vertexVC.xyz", "vl_nraw")
    out[("fragment", "//VTK::Light::Impl", True)] = (
        "  // vislight: docs/model.md, view coordinates\n"
        + fs_light
        + _COLORS
        + f"  gl_FragData[0] = vec4({fs_total}, opacity);\n"
        + "#ifdef VL_EDGES\n"
        "  // show_edges: VTK's edge colour, unlit, over the lit surface\n"
        "  gl_FragData[0].rgb = mix(gl_FragData[0].rgb, edgeColor, emix * edgeOpacity);\n"
        "#endif\n"
        # VTK's SSAO pass adds this tag after VTK's light code and fills it with its
        # G-buffer writes (vtkSSAOPass::Pre/PostReplaceShaderValues); kept, so that
        # enable_ssao() darkens the vislight-lit picture as it does VTK's
        # (without point normals, its normalVCVSOutput is the face normal, as in VTK's
        # flat path)
        "#ifndef VL_POINT_NORMALS\n"
        "#define normalVCVSOutput vl_ssao_n(vl_nraw, vertexVC.xyz)\n"
        "#endif\n"
        "  //VTK::SSAO::Impl\n"
    )
    if gouraud:
        out[("vertex", "out vec3 normalVCVSOutput;", False)] = (
            "out vec3 normalVCVSOutput;\n#define VL_POINT_NORMALS 1"
        )
        out[("vertex", "//VTK::Light::Dec", True)] = (
            "//VTK::Light::Dec\n"
            + _HELPERS
            + "".join(f"out vec3 {name}VSOut;\n" for name in varyings)
        )
        vs = (
            "#ifdef VL_POINT_NORMALS\n"
            "  vec3 vl_nraw = normalVCVSOutput;\n"
            "#else\n"
            "  vec3 vl_nraw = vec3(0.0);  // the fragment stage uses face normals\n"
            "#endif\n"
            "  // vislight Gouraud: docs/model.md at the vertex, view coordinates\n"
            + _model_body(spec, "vertexVCVSOutput.xyz", "vl_nraw", stage="vertex")
            + "".join(f"  {name}VSOut = {name};\n" for name in varyings)
        )
        out[("vertex", "//VTK::Light::Impl", True)] = vs + "  //VTK::Light::Impl\n"
        # a geometry shader (wide lines, some picking passes) passes the varyings on
        gs_dec = "".join(f"in vec3 {n}VSOut[];\nout vec3 {n}GSOut;\n" for n in varyings)
        gs_impl = "".join(f"{n}GSOut = {n}VSOut[i];\n" for n in varyings)
        out[("geometry", "//VTK::Picking::Dec", True)] = gs_dec + "//VTK::Picking::Dec"
        out[("geometry", "//VTK::Picking::Impl", True)] = gs_impl + "//VTK::Picking::Impl"
    return out


def source(spec: ShaderSpec) -> str:
    """The generated GLSL of ``spec`` as one readable text (for reading and teaching).

    Examples
    --------
    >>> from vislight import DistantLight, Lighting
    >>> print(source(spec_for(Lighting([DistantLight()]))).splitlines()[0])
    // vislight shader: 1 light(s) [distant], model phong, interpolation phong, two-sided
    """
    kinds = ", ".join(
        light.kind + (" attenuated" if light.attenuated else "") for light in spec.lights
    )
    head = (
        f"// vislight shader: {len(spec.lights)} light(s) [{kinds}], model {spec.model}, "
        f"interpolation {spec.interpolation}, {'two-sided' if spec.two_sided else 'one-sided'}\n"
    )
    parts = [head]
    for stage in spec.stages:
        decl = "".join(f"uniform {t} {name};\n" for name, t in uniform_types(spec).items())
        parts.append(f"// ---- {stage}: uniforms (at //VTK::CustomUniforms::Dec)\n{decl}")
    for (stage, original, first), code in replacements(spec).items():
        when = "before" if first else "after"
        parts.append(f"// ---- {stage}: replaces {original!r} ({when} VTK's own)\n{code}\n")
    return "\n".join(parts)


def glsl(lighting: Any, material: Material | None = None, *, general: bool = False) -> str:
    """The generated source for ``lighting`` (and a material); see :func:`source`.

    ``general=True`` gives the everything-enabled variant (:func:`general_spec`).
    With a spectral ``material`` or spectral lights the structure follows the
    spectral products (:func:`effective`), as the shader's for an actor
    without scalar colours.

    Examples
    --------
    >>> from vislight import Lighting, PointLight
    >>> "f_att" in glsl(Lighting([PointLight((0, 0, 5), attenuation=(0, 0, 1))]))
    True
    """
    general = as_bool(general, "general")
    spec = spec_for(*effective(lighting, material))  # the rows the shader feeds
    return source(general_spec(spec) if general else spec)
