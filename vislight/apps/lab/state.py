"""The lab's state: every control, its URL query parameter, and the Lighting it means.

One table, :data:`PARAMETERS`, lists every quantity the lab controls. Each entry
is named as the model names it (``model``, ``shininess``, ``interpolation``,
``light``, ``cutoff``, ``exponent``, ``attenuation``...) and is, at once,

- a URL query parameter (``?model=phong&shininess=4``): :meth:`LabState.from_query`
  and :meth:`LabState.to_query`;
- one or three flat keys of the page's state (a vector ``position`` is
  ``position_x, position_y, position_z``): :meth:`LabState.from_ui` and
  :meth:`LabState.to_ui`;
- a field of the :class:`~vislight.Lighting` and :class:`~vislight.Material` the
  views render with: :meth:`LabState.lighting` and :meth:`LabState.material`
  (and back, :meth:`LabState.from_lighting`).

The parameters of a second light carry the suffix ``2`` (``light2=spot``,
``position2=...``); ``light2=none`` (the default) leaves it out.

Bad input never raises out of the page's callbacks: :func:`parse_query` returns
the state with every bad parameter left at its default *and* one message per
bad parameter naming it and its value, which the page shows.

Examples
--------
>>> from vislight.apps.lab.state import LabState
>>> state = LabState.from_query("?model=phong&shininess=4")
>>> state["shininess"], state.material().shininess
(4.0, 4.0)
>>> state.to_query()
'shininess=4'
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import re
from collections.abc import Iterable, Mapping
from typing import Any
from urllib.parse import parse_qsl, urlencode

import numpy as np

from vislight.core.lights import AmbientLight, DistantLight, Light, PointLight, SpotLight
from vislight.core.materials import PRESETS, Material
from vislight.kernel.model import MODELS
from vislight.renderers import registry
from vislight.renderers.lighting import INTERPOLATIONS, Lighting

__all__ = [
    "COMPARISONS",
    "IGNORED",
    "LIGHT_KINDS",
    "MAX_LIGHTS",
    "MESHES",
    "PARAMETERS",
    "RENDERERS",
    "SCENES",
    "LabError",
    "LabState",
    "Param",
    "parameter_table",
    "parse_query",
]

#: Meshes of the lab (each generated, none downloaded).
MESHES = ("sphere", "plane", "torus")
#: Renderers a view can use: the registry's plotter backends, cheapest first.
RENDERERS = tuple(n for n in registry.AUTO_ORDER if n in registry.names("plotter"))
#: What the right-hand view may change (``none``: one view).
COMPARISONS = ("none", "model", "interpolation", "backend", "resolution")
#: Kinds of a light (a second light may also be ``none``).
LIGHT_KINDS = ("point", "spot", "distant")
#: Lights the lab offers (the first always on).
MAX_LIGHTS = 2
#: Query parameters trame itself puts in the URL (ignored here).
IGNORED = frozenset(
    {"ui", "reconnect", "server", "wsproxy", "sessionurl", "sessionmanagerurl", "secret",
     "application", "remove"}
)  # fmt: skip

_COMPONENTS = {"vec3": ("x", "y", "z"), "color": ("r", "g", "b"), "triple": ("a", "b", "c")}


class LabError(ValueError):
    """One or more bad lab parameters; ``problems`` holds one message per parameter.

    Examples
    --------
    >>> from vislight.apps.lab.state import LabState
    >>> try:
    ...     LabState.from_query("shininess=-1")
    ... except LabError as exc:
    ...     print(exc.problems[0])
    shininess must be >= 0, got '-1'
    """

    def __init__(self, problems: list[str]) -> None:
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


@dataclasses.dataclass(frozen=True)
class Param:
    """One quantity of the lab: its URL name, type, default and bounds.

    ``kind`` is ``"choice"``, ``"float"``, ``"int"``, ``"bool"``, ``"vec3"``
    (``x,y,z``), ``"color"`` (``r,g,b``, or one grey level) or ``"triple"``
    (``a,b,c`` of the attenuation) or ``"size"`` (``fit`` or ``WIDTHxHEIGHT``).
    ``slider`` is the range the page's slider offers (the URL accepts anything
    within ``minimum``..``maximum``).
    ``light`` is the light the parameter belongs to (0: none).
    """

    name: str
    kind: str
    default: Any
    doc: str
    rule: str = ""
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    slider: tuple[float, float, float] = (0.0, 1.0, 0.01)
    light: int = 0
    group: str = "scene"

    @property
    def keys(self) -> tuple[str, ...]:
        """The flat keys of the page's state for this parameter."""
        comps = _COMPONENTS.get(self.kind)
        return (self.name,) if comps is None else tuple(f"{self.name}_{c}" for c in comps)

    def parse(self, value: Any) -> Any:
        """Validate a value (URL text or a page value) into its Python form.

        Raises ``ValueError`` naming the parameter and the value.
        """
        name, raw = self.name, value
        try:
            if self.kind == "choice":
                text = str(value).strip().lower()
                if text not in self.choices:
                    raise ValueError(f"{name} must be one of {', '.join(self.choices)}")
                return text
            if self.kind == "bool":
                return _as_bool(value, name)
            if self.kind == "size":
                return _size(value, name)
            if self.kind == "int":
                x = _number(value, name)
                if x != int(x):
                    raise ValueError(f"{name} must be a whole number")
                x = int(x)
                self._bounds(x)
                return x
            if self.kind == "float":
                x = _number(value, name)
                self._bounds(x)
                return x
            vec = _triple(value, name, grey=self.kind == "color")
            for x in vec:
                self._bounds(x)
            if self.kind == "vec3" and self.name.startswith("direction") and not any(vec):
                raise ValueError(f"{name} must be a non-zero direction")
            if self.kind == "triple" and not any(vec):
                raise ValueError(f"{name} (a, b, c) must not be all zero")
            return vec
        except ValueError as exc:
            text = str(exc)
            raise ValueError(f"{text}, got {_show(raw)}") from None

    def _bounds(self, x: float) -> None:
        lo, hi = self.minimum, self.maximum
        if lo is not None:
            if self.exclusive_minimum and not x > lo:
                raise ValueError(f"{self.name} must be > {_fmt(lo)}")
            if not self.exclusive_minimum and x < lo:
                raise ValueError(f"{self.name} must be >= {_fmt(lo)}")
        if hi is not None and x > hi:
            raise ValueError(f"{self.name} must be <= {_fmt(hi)}")

    def text(self, value: Any) -> str:
        """The URL form of a parsed value."""
        if self.kind in _COMPONENTS:
            if self.kind == "color" and value[0] == value[1] == value[2]:
                return _fmt(value[0])
            return ",".join(_fmt(x) for x in value)
        if self.kind == "bool":
            return "1" if value else "0"
        if self.kind == "float":
            return _fmt(value)
        return str(value)

    def ui(self, value: Any) -> dict[str, Any]:
        """The page's flat keys for a parsed value."""
        if self.kind in _COMPONENTS:
            return dict(zip(self.keys, (float(x) for x in value), strict=True))
        return {self.name: value}

    def from_ui(self, values: Mapping[str, Any]) -> Any:
        """The raw value of this parameter from the page's flat keys (``None``: absent)."""
        if self.kind in _COMPONENTS:
            parts = [values.get(k) for k in self.keys]
            return None if any(p is None for p in parts) else parts
        return values.get(self.name)


def _fmt(x: float) -> str:
    return f"{float(x):.6g}"


def _show(value: Any) -> str:
    text = repr(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "...'"


def _as_bool(value: Any, name: str) -> bool:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"{name} must be 1 or 0 (true or false)")


def _size(value: Any, name: str) -> str:
    text = str(value).strip().lower()
    if text == "fit":
        return text
    match = re.fullmatch(r"(\d+)x(\d+)", text)
    if not match:
        raise ValueError(f"{name} must be fit or WIDTHxHEIGHT in pixels (like 1024x768)")
    w, h = int(match.group(1)), int(match.group(2))
    if not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise ValueError(f"{name} must be within 64..4096 pixels each way")
    return f"{w}x{h}"


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number")
    if isinstance(value, numbers.Real):
        x = float(value)
    else:
        try:
            x = float(str(value).strip())
        except ValueError:
            raise ValueError(f"{name} must be a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite")
    return x


_HEX = re.compile(r"^#?([0-9a-fA-F]{6})$")


def _triple(value: Any, name: str, *, grey: bool) -> tuple[float, float, float]:
    if isinstance(value, str):
        text = value.strip()
        match = _HEX.match(text) if grey else None
        if match:
            h = match.group(1)
            return tuple(int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]
        parts = [p for p in re.split(r"[,\s;]+", text) if p]
    elif isinstance(value, Iterable):
        parts = list(value)
    else:
        parts = [value]
    if grey and len(parts) == 1:
        parts = parts * 3
    if len(parts) != 3:
        what = "one grey level or r,g,b" if grey else "three numbers x,y,z"
        raise ValueError(f"{name} must be {what}")
    return tuple(_number(p, name) for p in parts)  # type: ignore[return-value]


# --------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------
def _light_params(i: int) -> list[Param]:
    s = "" if i == 1 else str(i)
    first = i == 1
    kinds = LIGHT_KINDS if first else ("none", *LIGHT_KINDS)
    g = f"light {i}"
    position = (2.0, -3.0, 4.0) if first else (-3.0, -2.0, 3.0)
    direction = (-0.4, 0.6, -0.7) if first else (0.6, 0.4, -0.6)
    return [
        Param(f"light{s}", "choice", "point" if first else "none",
              f"kind of light {i}" + ("" if first else " (none: no second light)"),
              "Lights and materials as matrices", choices=kinds, light=i, group=g),
        Param(f"position{s}", "vec3", position, f"light {i}'s position q (point, spot)",
              "The colour of a point", slider=(-8.0, 8.0, 0.1), light=i, group=g),
        Param(f"direction{s}", "vec3", direction,
              f"light {i}'s direction: the spot axis u, or the way a distant light travels",
              "The colour of a point", slider=(-1.0, 1.0, 0.05), light=i, group=g),
        Param(f"light_ambient{s}", "color", (0.0, 0.0, 0.0),
              f"light {i}'s ambient row L_a", "Lights and materials as matrices",
              minimum=0.0, slider=(0.0, 1.0, 0.01), light=i, group=g),
        Param(f"light_diffuse{s}", "color", (1.0, 1.0, 1.0),
              f"light {i}'s diffuse row L_d", "Lights and materials as matrices",
              minimum=0.0, slider=(0.0, 1.0, 0.01), light=i, group=g),
        Param(f"light_specular{s}", "color", (1.0, 1.0, 1.0),
              f"light {i}'s specular row L_s", "Lights and materials as matrices",
              minimum=0.0, slider=(0.0, 1.0, 0.01), light=i, group=g),
        Param(f"intensity{s}", "float", 1.0, f"light {i}'s intensity (scales its rows)",
              "Lights and materials as matrices", minimum=0.0, maximum=1e6,
              slider=(0.0, 4.0, 0.05), light=i, group=g),
        Param(f"attenuation{s}", "triple", (1.0, 0.0, 0.0),
              f"light {i}'s a,b,c of f_att = 1/(a + b d + c d^2) (point, spot)",
              "The colour of a point", minimum=0.0, maximum=1e6, slider=(0.0, 1.0, 0.01),
              light=i, group=g),
        Param(f"cutoff{s}", "float", 30.0, f"light {i}'s spot half-angle theta_c in degrees",
              "The colour of a point", minimum=0.0, maximum=90.0, exclusive_minimum=True,
              slider=(1.0, 90.0, 1.0), light=i, group=g),
        Param(f"exponent{s}", "float", 1.0,
              f"light {i}'s spot exponent e of f_spot = cos(theta)^e",
              "The colour of a point", minimum=0.0, maximum=1e4, slider=(0.0, 64.0, 0.5),
              light=i, group=g),
    ]  # fmt: skip


PARAMETERS: tuple[Param, ...] = (
    Param("mesh", "choice", "sphere", "the surface lit (generated)", choices=MESHES),
    Param("resolution", "int", 48, "the mesh's resolution (segments around)",
          "Flat, Gouraud, Phong", minimum=3, maximum=512, slider=(3, 160, 1)),
    Param("backend", "choice", "shader",
          "renderer: vislight's GLSL (the model exactly) or VTK's built-in pipeline",
          choices=RENDERERS),
    Param("model", "choice", "phong", "specular model: (r.v)^alpha or (n.h)^(k alpha)",
          "The colour of a point", choices=MODELS, group="model"),
    Param("k", "float", 4.0, "Blinn-Phong's k in (n.h)^(k alpha)", "The colour of a point",
          minimum=0.0, exclusive_minimum=True, maximum=1e3, slider=(0.25, 8.0, 0.25),
          group="model"),
    Param("interpolation", "choice", "phong",
          "flat (per face), Gouraud (per vertex) or Phong (per pixel)",
          "Flat, Gouraud, Phong", choices=INTERPOLATIONS, group="model"),
    Param("two_sided", "bool", True, "light back faces with their normal flipped",
          "Hard cases: defined results, never NaN or Inf", group="model"),
    Param("global_ambient", "color", (0.1, 0.1, 0.1), "the global ambient light I_a",
          "The colour of a point", minimum=0.0, slider=(0.0, 1.0, 0.01), group="model"),
    Param("occlusion", "bool", False, "ambient occlusion of I_a: R_a I_a A(p)",
          "Ambient occlusion", group="model"),
    Param("occlusion_samples", "int", 16, "directions per point of the occlusion A",
          "Ambient occlusion", minimum=1, maximum=1024, slider=(1, 256, 1), group="model"),
    Param("preset", "choice", "none", "a named material (sets the rows and shininess)",
          "Lights and materials as matrices", choices=("none", *sorted(PRESETS)),
          group="material"),
    Param("ambient", "color", (0.1, 0.1, 0.1), "the material's ambient row R_a",
          "Lights and materials as matrices", minimum=0.0, maximum=1.0, group="material"),
    Param("diffuse", "color", (0.7, 0.7, 0.7), "the material's diffuse row R_d",
          "Lights and materials as matrices", minimum=0.0, maximum=1.0, group="material"),
    Param("specular", "color", (0.3, 0.3, 0.3), "the material's specular row R_s",
          "Lights and materials as matrices", minimum=0.0, maximum=1.0, group="material"),
    Param("shininess", "float", 32.0, "the specular exponent alpha", "The colour of a point",
          minimum=0.0, maximum=1e4, slider=(0.0, 256.0, 1.0), group="material"),
    *_light_params(1),
    *_light_params(2),
    Param("shadows", "bool", False,
          "shadows of every light (the shader backend draws them; vtk: named on the page)",
          group="scene"),
    Param("size", "size", "fit",
          "each view's size in pixels, WIDTHxHEIGHT (fit: share the page's width)",
          group="scene"),
    Param("compare", "choice", "none",
          "the choice the right-hand view changes (none: one view)", choices=COMPARISONS,
          group="compare"),
    Param("against", "choice", "auto",
          "the right-hand view's value of that choice (auto: the other one, or a quarter of "
          "the resolution)",
          choices=tuple(dict.fromkeys(("auto", *MODELS, *INTERPOLATIONS, *RENDERERS))),
          group="compare"),
)  # fmt: skip

_BY_NAME = {p.name: p for p in PARAMETERS}
_MATERIAL = ("ambient", "diffuse", "specular", "shininess")


def _preset_values(name: str) -> dict[str, Any]:
    a, d, s, alpha = PRESETS[name]
    return {"ambient": tuple(a), "diffuse": tuple(d), "specular": tuple(s), "shininess": alpha}


def _defaults(preset: str = "none") -> dict[str, Any]:
    out = {p.name: p.default for p in PARAMETERS}
    if preset != "none":
        out["preset"] = preset
        out.update(_preset_values(preset))
    return out


# --------------------------------------------------------------------------------------
# the state
# --------------------------------------------------------------------------------------
class LabState(Mapping):
    """A complete, valid set of lab parameters (read-only mapping name -> value).

    Build one with :meth:`from_query`, :meth:`from_ui`, :meth:`from_lighting` or
    ``LabState(**values)``; every value is validated by its :class:`Param`
    (``LabError`` lists every bad one).

    Examples
    --------
    >>> from vislight.apps.lab.state import LabState
    >>> s = LabState(light="spot", cutoff=20)
    >>> [light.kind for light in s.lighting().lights]
    ['ambient', 'spot']
    """

    def __init__(self, **values: Any) -> None:
        problems = []
        unknown = sorted(set(values) - set(_BY_NAME))
        if unknown:
            problems.append(f"unknown parameter(s) {', '.join(unknown)}")
        preset = values.get("preset", "none")
        try:
            preset = _BY_NAME["preset"].parse(preset)
        except ValueError as exc:
            problems.append(str(exc))
            preset = "none"
        out = _defaults(preset)
        for name, raw in values.items():
            param = _BY_NAME.get(name)
            if param is None or name == "preset":
                continue
            try:
                out[name] = param.parse(raw)
            except ValueError as exc:
                problems.append(str(exc))
        problems += _cross_checks(out)
        if problems:
            raise LabError(problems)
        self._values = out

    # --- mapping --------------------------------------------------------
    def __getitem__(self, name: str) -> Any:
        return self._values[name]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, LabState):
            return NotImplemented
        return all(_same(self[k], other[k]) for k in _BY_NAME)

    def __hash__(self) -> int:
        return hash(self.to_query())

    def __repr__(self) -> str:
        return f"LabState.from_query({self.to_query()!r})"

    def replace(self, **changes: Any) -> LabState:
        """A copy with some parameters changed (validated).

        Changing ``preset`` resets the material rows and shininess to the preset's
        unless they are changed too (the preset is the base the rows and
        shininess depart from, as in ``?preset=gold&shininess=4``).
        """
        values = dict(self._values)
        if "preset" in changes and changes["preset"] != values["preset"]:
            for key in _MATERIAL:
                values.pop(key)
        values.update(changes)
        return LabState(**values)

    # --- URL ------------------------------------------------------------
    @classmethod
    def from_query(cls, query: str | Mapping[str, Any]) -> LabState:
        """Parse a URL query (``"?model=phong&shininess=4"``, or a mapping).

        Unknown names and bad values raise :class:`LabError` listing each; the
        parameters trame itself uses (:data:`IGNORED`) are skipped.
        """
        state, problems = parse_query(query)
        if problems:
            raise LabError(problems)
        return state

    def to_query(self) -> str:
        """The URL query (no ``?``) holding every parameter that is not at its default.

        With a ``preset``, the rows and shininess are written only where they
        differ from the preset's.
        """
        base = _defaults(self["preset"])
        base["preset"] = "none"
        pairs = [
            (p.name, p.text(self[p.name]))
            for p in PARAMETERS
            if not _same(self[p.name], base[p.name]) and self._written(p)
        ]
        return urlencode(pairs, safe=",")

    def _written(self, p: Param) -> bool:
        # a second light's other parameters mean nothing while it is off
        if p.light == 2 and p.name != "light2" and self["light2"] == "none":
            return False
        return True

    # --- the page's flat keys ------------------------------------------
    def to_ui(self) -> dict[str, Any]:
        """The page's state: one flat key per scalar (``position_x``...)."""
        out: dict[str, Any] = {}
        for p in PARAMETERS:
            out.update(p.ui(self[p.name]))
        return out

    @classmethod
    def from_ui(cls, values: Mapping[str, Any]) -> LabState:
        """Build from the page's flat keys (missing keys keep their defaults)."""
        raw = {}
        for p in PARAMETERS:
            value = p.from_ui(values)
            if value is not None:
                raw[p.name] = value
        return cls(**raw)

    # --- the model ------------------------------------------------------
    def material(self) -> Material:
        """The material (rows ``R_a, R_d, R_s`` and ``alpha``; docs/model.md, matrices)."""
        return Material(
            ambient=self["ambient"], diffuse=self["diffuse"], specular=self["specular"],
            shininess=self["shininess"], name=None if self["preset"] == "none" else self["preset"],
        )  # fmt: skip

    def lights(self) -> list[Light]:
        """The global ambient light and the lab's lights, in order."""
        out: list[Light] = [
            AmbientLight(
                self["global_ambient"],
                occlusion=bool(self["occlusion"]),
                samples=int(self["occlusion_samples"]),
            )
        ]
        for i in range(1, MAX_LIGHTS + 1):
            light = self.light(i)
            if light is not None:
                out.append(light)
        return out

    def light(self, i: int) -> Light | None:
        """Light ``i`` (1-based) as a vislight light, or ``None`` when it is off."""
        s = "" if i == 1 else str(i)
        kind = self[f"light{s}"]
        if kind == "none":
            return None
        rows = dict(
            ambient=self[f"light_ambient{s}"],
            diffuse=self[f"light_diffuse{s}"],
            specular=self[f"light_specular{s}"],
            intensity=self[f"intensity{s}"],
            shadows=self["shadows"],
        )
        if kind == "distant":
            return DistantLight(self[f"direction{s}"], **rows)
        if kind == "spot":
            return SpotLight(
                self[f"position{s}"], self[f"direction{s}"], cutoff=self[f"cutoff{s}"],
                exponent=self[f"exponent{s}"], attenuation=self[f"attenuation{s}"], **rows,
            )  # fmt: skip
        return PointLight(self[f"position{s}"], attenuation=self[f"attenuation{s}"], **rows)

    def lighting(self) -> Lighting:
        """The :class:`~vislight.Lighting` of the left-hand (main) view."""
        return Lighting(
            self.lights(), model=self["model"], blinn_scale=self["k"],
            interpolation=self["interpolation"], two_sided=self["two_sided"],
        )  # fmt: skip

    @classmethod
    def from_lighting(
        cls, lighting: Lighting, material: Material | None = None, **scene: Any
    ) -> LabState:
        """The state showing ``lighting`` (and ``material``); ``scene`` sets the rest.

        The ambient lights are summed into ``global_ambient``; at most
        :data:`MAX_LIGHTS` other lights fit (more raise :class:`LabError`).
        Spectral rows are taken as their RGB values.
        """
        if not isinstance(lighting, Lighting):
            raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
        values: dict[str, Any] = dict(
            model=lighting.model, k=lighting.blinn_scale,
            interpolation=lighting.interpolation, two_sided=lighting.two_sided,
        )  # fmt: skip
        ambient = np.zeros(3)
        others = []
        for light in lighting.lights:
            if isinstance(light, AmbientLight):
                ambient += light.matrix[0]
                if light.occlusion and not values.get("occlusion"):
                    values["occlusion"] = True
                    values["occlusion_samples"] = light.samples
            else:
                others.append(light)
        if len(others) > MAX_LIGHTS:
            raise LabError([f"lighting has {len(others)} lights; the lab shows at most "
                            f"{MAX_LIGHTS} besides the ambient"])  # fmt: skip
        values["global_ambient"] = tuple(float(x) for x in ambient)
        for i, light in enumerate(others, start=1):
            s = "" if i == 1 else str(i)
            values[f"light{s}"] = light.kind
            values[f"light_ambient{s}"] = tuple(light.ambient)
            values[f"light_diffuse{s}"] = tuple(light.diffuse)
            values[f"light_specular{s}"] = tuple(light.specular)
            values[f"intensity{s}"] = light.intensity
            if isinstance(light, PointLight):
                values[f"position{s}"] = tuple(light.position)
                values[f"attenuation{s}"] = tuple(light.attenuation)
            if isinstance(light, SpotLight | DistantLight):
                values[f"direction{s}"] = tuple(light.direction)
            if isinstance(light, SpotLight):
                values[f"cutoff{s}"] = light.cutoff
                values[f"exponent{s}"] = light.exponent
        if material is not None:
            if not isinstance(material, Material):
                raise TypeError(f"material must be a vislight Material, got {material!r}")
            values.update(
                ambient=tuple(material.ambient), diffuse=tuple(material.diffuse),
                specular=tuple(material.specular), shininess=material.shininess,
            )  # fmt: skip
        values.update(scene)
        return cls(**values)

    # --- side by side ---------------------------------------------------
    @property
    def against_value(self) -> Any:
        """The right-hand view's value of the compared choice (``None`` without one)."""
        choice, against = self["compare"], self["against"]
        if choice == "none":
            return None
        if choice == "resolution":
            return max(3, self["resolution"] // 4)
        if against != "auto":
            return against
        if choice == "model":
            return "blinn-phong" if self["model"] == "phong" else "phong"
        if choice == "interpolation":
            return "gouraud" if self["interpolation"] == "phong" else "phong"
        return "vtk" if self["backend"] == "shader" else "shader"

    def variant(self) -> LabState | None:
        """The right-hand view's state: this one with the compared choice changed."""
        value = self.against_value
        if value is None:
            return None
        key = self["compare"]
        return self.replace(**{key: value, "compare": "none", "against": "auto"})

    def describe(self, side: str = "left") -> str:
        """A short title for a view: ``"Phong, alpha 32"``."""
        state = self if side == "left" else self.variant()
        if state is None:
            return ""
        choice = self["compare"]
        names = {"phong": "Phong", "blinn-phong": "Blinn-Phong", "gouraud": "Gouraud",
                 "flat": "flat", "shader": "shader", "vtk": "VTK built-in"}  # fmt: skip
        if choice == "resolution":
            return f"resolution {state['resolution']}"
        if choice == "none":
            return f"{names[state['model']]}, {names[state['interpolation']]} interpolation"
        value = state[choice]
        label = names.get(value, str(value))
        return {"model": f"model {label}", "interpolation": f"{label} interpolation",
                "backend": f"backend {label}"}[choice]  # fmt: skip


def _cross_checks(values: Mapping[str, Any]) -> list[str]:
    """Checks between parameters (each message names them)."""
    out = []
    choice, against = values["compare"], values["against"]
    domains = {"model": MODELS, "interpolation": INTERPOLATIONS, "backend": RENDERERS}
    if choice in domains and against != "auto" and against not in domains[choice]:
        out.append(
            f"against must be auto or one of {', '.join(domains[choice])} when compare is "
            f"{choice}, got {against!r}"
        )
    if choice == "resolution" and against != "auto":
        out.append(f"against must be auto when compare is resolution, got {against!r}")
    return out


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, tuple) or isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        # the URL keeps 6 significant digits
        return math.isclose(float(a), float(b), rel_tol=5e-6, abs_tol=1e-9)
    return a == b


#: Named starting scenes (``vislight lab --scene NAME``): URL queries, each for one lesson.
SCENES: dict[str, str] = {
    # the default: a sphere under one point light; drag shininess and watch the highlight
    "sphere": "",
    # Gouraud misses a highlight between vertices that Phong catches
    "gouraud": "resolution=10&shininess=60&position=1.5,-2.5,2.2&compare=interpolation",
    # Blinn-Phong with k = 4 matches Phong head-on, not at grazing light
    "four-alpha": "model=phong&shininess=20&compare=model&position=0.9,-2,1.5",
    # a spotlight on a plane: cutoff, exponent and attenuation
    "spot": "mesh=plane&resolution=64&light=spot&position=0,0,3&direction=0.2,0.3,-1"
    "&cutoff=25&exponent=6&attenuation=1,0,0.05&shininess=40",
    # VTK's built-in pipeline against vislight's shader
    "backends": "preset=gold&light=spot&position=2,-3,4&cutoff=12&exponent=2"
    "&light_specular=1,0.4,0.2&compare=backend",
    # a torus: no exact reference, two lights
    "torus": "mesh=torus&resolution=64&light2=distant&light_diffuse2=0.4,0.5,0.9&intensity2=0.6",
}


def parse_query(query: str | Mapping[str, Any]) -> tuple[LabState, list[str]]:
    """Parse a URL query forgivingly: the state of the good parameters, and the problems.

    Every bad parameter (unknown name, bad value, repeated) stays at its default
    and gets one message naming it and its value; the page shows the messages
    and renders the rest. Never raises for bad input.

    Examples
    --------
    >>> from vislight.apps.lab.state import parse_query
    >>> state, problems = parse_query("?model=phong&shininess=lots&colour=red")
    >>> state["model"], problems
    ('phong', ["shininess must be a number, got 'lots'", 'unknown parameter colour=red'])
    """
    if isinstance(query, Mapping):
        pairs = [(str(k), v) for k, v in query.items()]
    elif isinstance(query, str):
        pairs = parse_qsl(query.lstrip("?"), keep_blank_values=True)
    else:
        return LabState(), [f"query must be a string or a mapping, got {_show(query)}"]
    problems: list[str] = []
    raw: dict[str, Any] = {}
    good: dict[str, Any] = {}
    for name, value in pairs:
        key = name.strip().lower()
        if key in IGNORED:
            continue
        if key not in _BY_NAME:
            problems.append(f"unknown parameter {name}={_shorten(value)}")
            continue
        if key in raw:
            problems.append(f"{key} is given twice ({_show(raw[key])} and {_show(value)})")
            continue
        raw[key] = value
        try:  # each parameter alone, so that one bad value keeps the others
            good[key] = _BY_NAME[key].parse(value)
        except ValueError as exc:
            problems.append(str(exc))
    try:
        return LabState(**good), problems
    except LabError as exc:  # cross-checks: drop the comparison's value
        good.pop("against", None)
        return LabState(**good), problems + exc.problems


def parameter_table() -> str:
    """The URL parameters as one Markdown table (``docs/lab.md`` holds it verbatim).

    Examples
    --------
    >>> from vislight.apps.lab.state import parameter_table
    >>> parameter_table().splitlines()[0]
    '| parameter | values | default | what it sets | docs/model.md |'
    """
    kinds = {"vec3": "x,y,z", "color": "r,g,b or one grey level (or hex rrggbb)",
             "triple": "a,b,c", "bool": "1 or 0", "size": "fit or WIDTHxHEIGHT"}  # fmt: skip
    rows = ["| parameter | values | default | what it sets | docs/model.md |",
            "| --- | --- | --- | --- | --- |"]  # fmt: skip
    seen_light2 = False
    for p in PARAMETERS:
        if p.light == 2:
            if not seen_light2:
                rows.append(
                    "| `light2`, `position2`, ... | as for light 1 | `light2=none` | "
                    "a second light: every light parameter with the suffix 2 | |"
                )
                seen_light2 = True
            continue
        if p.kind == "choice":
            values = " \\| ".join(p.choices)
            if p.name == "preset":
                values = f"none or a preset name ({', '.join(p.choices[1:4])}, ...)"
        elif p.kind in ("float", "int"):
            lo = "" if p.minimum is None else ("> " if p.exclusive_minimum else ">= ") + _fmt(
                p.minimum)  # fmt: skip
            hi = "" if p.maximum is None else f"<= {_fmt(p.maximum)}"
            values = ("a whole number " if p.kind == "int" else "a number ") + ", ".join(
                x for x in (lo, hi) if x)  # fmt: skip
        else:
            values = kinds[p.kind]
        default = p.text(p.default)
        rows.append(f"| `{p.name}` | {values} | `{default}` | {p.doc} | {p.rule} |")
    return "\n".join(rows) + "\n"


def _shorten(value: Any) -> str:
    text = str(value)
    return text if len(text) <= 40 else text[:37] + "..."
