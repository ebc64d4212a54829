"""Light types: immutable, validated, each exposing the course's 3x3 matrix.

A light is a 3x3 matrix ``L`` (docs/model.md, "Light and material matrices"):
rows ambient, diffuse, specular; columns R, G, B; entries >= 0, possibly above
1; ``intensity`` scales all of them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.diagnostics import plain
from vislight.core.geometry import as_direction
from vislight.core.limits import MAX_LIGHT_SAMPLES, ResourceLimitError
from vislight.core.validate import as_bool, as_color, as_scalar, as_vec3, frozen

__all__ = [
    "FRAMES",
    "AmbientLight",
    "DistantLight",
    "Light",
    "PointLight",
    "SpotLight",
    "camera_light_matrix",
    "resolve_lights",
]

WHITE = (1.0, 1.0, 1.0)
BLACK = (0.0, 0.0, 0.0)

#: The frames a light's position and direction may be given in: ``"world"``
#: coordinates, or ``"camera"`` coordinates that move with the camera (docs/model.md,
#: "Lights in the camera's frame"; VTK's camera lights and headlight).
FRAMES = ("world", "camera")


def _check_frame(kind: str, value: Any) -> str:
    if not isinstance(value, str) or value.lower() not in FRAMES:
        raise ValueError(f"{kind}.frame must be one of {FRAMES}, got {value!r}")
    return value.lower()


def _camera_vectors(camera: Any) -> tuple[NDArray, NDArray, NDArray]:
    """Position, focal point and view-up of a ``vtkCamera`` or a scene's ``Camera``."""
    if hasattr(camera, "GetPosition"):
        return (
            np.array(camera.GetPosition(), dtype=np.float64),
            np.array(camera.GetFocalPoint(), dtype=np.float64),
            np.array(camera.GetViewUp(), dtype=np.float64),
        )
    try:
        return (
            np.asarray(camera.position, dtype=np.float64),
            np.asarray(camera.focal_point, dtype=np.float64),
            np.asarray(camera.view_up, dtype=np.float64),
        )
    except AttributeError:
        raise TypeError(
            f"camera must be a vtkCamera or have position, focal_point and view_up, "
            f"got {type(camera).__name__}"
        ) from None


def camera_light_matrix(camera: Any) -> NDArray[np.float64]:
    """The 4x4 map from camera-frame light coordinates to world coordinates.

    It is VTK's ``vtkCamera::GetCameraLightTransformMatrix``: the inverse view
    transform, scaled by the camera distance ``d`` and shifted by ``(0, 0, -1)``, so
    that ``(0, 0, 1)`` is the camera position, ``(0, 0, 0)`` the focal point, ``+y``
    the view-up and ``+x`` the right of the image (docs/model.md, "Lights in the
    camera's frame").

    Examples
    --------
    >>> import pyvista as pv
    >>> cam = pv.Camera()
    >>> cam.position, cam.focal_point = (0, 0, 10), (0, 0, 0)
    >>> m = camera_light_matrix(cam)
    >>> (m @ [0, 0, 1, 1])[:3].round(6).tolist()
    [0.0, 0.0, 10.0]
    """
    pos, focal, up = _camera_vectors(camera)
    w = pos - focal
    d = float(np.linalg.norm(w))
    if not d > 0:
        raise ValueError(f"camera position and focal point coincide at {tuple(pos.tolist())}")
    w = w / d
    x = np.cross(up, w)
    nx = float(np.linalg.norm(x))
    if not nx > 0:
        raise ValueError(f"camera view_up {tuple(up.tolist())} is parallel to the view direction")
    x = x / nx
    y = np.cross(w, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = d * x, d * y, d * w  # R^T scaled by d
    m[:3, 3] = pos - d * w  # then the shift (0, 0, -1): the origin is the focal point
    return m


def resolve_lights(lights: Any, camera: Any) -> tuple[Light, ...]:
    """The lights with every camera-frame light placed in the world at ``camera``.

    World-frame lights are returned as they are.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import DistantLight
    >>> cam = pv.Camera()
    >>> cam.position, cam.focal_point = (10, 0, 0), (0, 0, 0)
    >>> cam.up = (0, 0, 1)
    >>> (head,) = resolve_lights([DistantLight((0, 0, -1), frame="camera")], cam)
    >>> head.direction.round(6).tolist(), head.frame
    ([-1.0, 0.0, 0.0], 'world')
    """
    out = []
    matrix = None
    for light in lights:
        if getattr(light, "frame", "world") == "camera":
            if matrix is None:
                matrix = camera_light_matrix(camera)
            light = light.in_world(matrix)
        out.append(light)
    return tuple(out)


def _rows(
    kind: str, color: Any, ambient: Any, diffuse: Any, specular: Any
) -> tuple[NDArray, NDArray, NDArray]:
    """Resolve ``color=`` and the explicit rows (explicit rows win)."""
    base = as_color(WHITE if color is None else color, f"{kind}.color")
    a = np.zeros(3) if ambient is None else as_color(ambient, f"{kind}.ambient")
    d = base if diffuse is None else as_color(diffuse, f"{kind}.diffuse")
    s = base if specular is None else as_color(specular, f"{kind}.specular")
    return a, d, s


class SpectraMap(dict):
    """Read-only row name -> spectral colour mapping (``Light.spectra``, ``Material.spectra``).

    A ``dict`` subclass so that lights and materials stay picklable and copyable.
    """

    def _read_only(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("spectra is read-only")

    __setitem__ = __delitem__ = __ior__ = _read_only
    clear = pop = popitem = setdefault = update = _read_only

    def __reduce__(self):
        return (SpectraMap, (dict(self),))


def _spectral(value: Any) -> Any:
    """The :class:`vislight.spectral.SpectralColor` behind a colour argument, else None."""
    return value if getattr(type(value), "is_spectral", False) is True else None


def plain_data(value: Any) -> Any:
    """A constructor argument as plain data (lists, floats, dicts) for ``to_dict``.

    Spectral colours become their own dict (``SpectralColor.to_dict``).
    """
    if _spectral(value) is not None:
        return value.to_dict()
    if isinstance(value, np.ndarray | tuple | list):
        return [plain_data(v) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def decode_colour(value: Any, field: str) -> Any:
    """A colour from its plain form: a dict is a spectral colour, anything else as is."""
    if isinstance(value, Mapping):
        from vislight.core.spectra import SpectralColor

        try:
            return SpectralColor.from_dict(dict(value), field=field)
        except (ValueError, TypeError) as exc:
            msg = str(exc)
            raise type(exc)(msg if msg.startswith(field) else f"{field}: {msg}") from None
    return value


def check_keys(data: Any, allowed: Any, who: str) -> dict[str, Any]:
    """``data`` as a dict whose keys are all in ``allowed``; else a ValueError naming the key."""
    if not isinstance(data, Mapping):
        raise TypeError(f"{who}.from_dict needs a dict, got {type(data).__name__}")
    for key in data:
        if key not in allowed:
            raise ValueError(
                f"{who}.{key}: unknown key {key!r}; valid: {', '.join(sorted(allowed))}"
            )
    return dict(data)


def _samples(kind: str, value: Any) -> int:
    """A shadow-ray sample count: an integer in 1..``limits.MAX_LIGHT_SAMPLES``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{kind}.samples must be an integer >= 1, got {value!r}")
    if value > MAX_LIGHT_SAMPLES:
        raise ResourceLimitError(
            f"{kind}.samples must be at most {MAX_LIGHT_SAMPLES} shadow rays per point "
            f"(vislight.core.limits.MAX_LIGHT_SAMPLES; docs/reliability.md), got {int(value)}"
        )
    return int(value)


def _attenuation(kind: str, value: ArrayLike) -> tuple[float, float, float]:
    att = as_vec3(value, f"{kind}.attenuation")
    if np.any(att < 0):
        raise ValueError(f"{kind}.attenuation (a, b, c) must be >= 0, got {plain(att)}")
    if not np.any(att > 0):
        raise ValueError(
            f"{kind}.attenuation (a, b, c) must not be all zero, got {plain(att)}: "
            "1/(a + b d + c d^2) would be infinite"
        )
    return (float(att[0]), float(att[1]), float(att[2]))


@dataclasses.dataclass(frozen=True, eq=False, init=False)
class Light:
    """Base class of the four light types (not instantiated directly).

    Attributes
    ----------
    ambient, diffuse, specular : ndarray of shape (3,)
        The rows of the light matrix before ``intensity``.
    intensity : float
        Scales every row (>= 0).
    shadows : bool
        Whether the ray tracer casts shadow rays for this light.
    shadow_strength : float
        ``s`` in [0, 1]: a point in this light's shadow keeps ``1 - s`` of the light's
        diffuse and specular terms (docs/model.md, "Shadows"; VTK's
        ``shadow_attenuation``). 1, the default, is a full shadow.
    frame : {"world", "camera"}
        Whether position and direction are world coordinates or move with the camera
        (docs/model.md, "Lights in the camera's frame"). Always ``"world"`` for an
        :class:`AmbientLight`.
    spectra : mapping
        Row name (``"ambient"``, ``"diffuse"``, ``"specular"``) to the
        :class:`~vislight.spectral.SpectralColor` the row was made from, or
        None for a row given as RGB. Used by :mod:`vislight.spectral`; not part
        of equality or the hash (they compare the RGB rows).
    """

    ambient: NDArray[np.float64]
    diffuse: NDArray[np.float64]
    specular: NDArray[np.float64]
    intensity: float
    shadows: bool
    shadow_strength: float
    frame: str
    spectra: Mapping[str, Any]

    def _init_common(
        self,
        color,
        ambient,
        diffuse,
        specular,
        intensity,
        shadows,
        *,
        kind: str,
        shadow_strength: Any = 1.0,
        frame: Any = "world",
    ) -> None:
        a, d, s = _rows(kind, color, ambient, diffuse, specular)
        set_ = object.__setattr__
        set_(self, "ambient", frozen(a))
        set_(self, "diffuse", frozen(d))
        set_(self, "specular", frozen(s))
        set_(self, "intensity", as_scalar(intensity, f"{kind}.intensity", minimum=0.0))
        with np.errstate(over="ignore"):
            peak = self.intensity * max(float(a.max()), float(d.max()), float(s.max()))
        if not np.isfinite(peak):
            raise ValueError(
                f"{kind}.intensity x colour must be finite in float64, got {self.intensity!r} "
                f"x {max(float(a.max()), float(d.max()), float(s.max()))!r}"
            )
        set_(self, "shadows", as_bool(shadows, f"{kind}.shadows"))
        strength = as_scalar(shadow_strength, f"{kind}.shadow_strength", minimum=0.0, maximum=1.0)
        set_(self, "shadow_strength", strength)
        set_(self, "frame", _check_frame(kind, frame))
        spectra = {
            "ambient": _spectral(ambient),
            "diffuse": _spectral(color if diffuse is None else diffuse),
            "specular": _spectral(color if specular is None else specular),
        }
        set_(self, "spectra", SpectraMap(spectra))

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The 3x3 light matrix ``L`` (rows ambient, diffuse, specular), intensity applied."""
        m = self.intensity * np.stack([self.ambient, self.diffuse, self.specular])
        m.setflags(write=False)
        return m

    @property
    def kind(self) -> str:
        """``"ambient"``, ``"point"``, ``"spot"`` or ``"distant"``."""
        return self._KIND  # type: ignore[attr-defined]

    @property
    def attenuation(self) -> tuple[float, float, float]:
        """``(a, b, c)`` of ``1/(a + b d + c d^2)``; ``(1, 0, 0)`` for lights without it."""
        return (1.0, 0.0, 0.0)

    @property
    def is_attenuated(self) -> bool:
        """True when ``f_att`` is not identically 1 (docs/model.md, "The colour of a point")."""
        return self.attenuation != (1.0, 0.0, 0.0)

    def shadow_factor(self, visibility: ArrayLike) -> NDArray[np.float64]:
        """The factor on this light's diffuse and specular terms for a visibility ``V``.

        ``1 - s (1 - V)`` with ``s`` the :attr:`shadow_strength` (docs/model.md,
        "Shadows"): ``V = 1`` (lit) gives 1, ``V = 0`` (in shadow) gives ``1 - s``;
        it is VTK's ``1 - attenuation + attenuation * V`` (``vtkShadowMapPass``).

        Examples
        --------
        >>> from vislight import PointLight
        >>> PointLight(shadow_strength=0.5).shadow_factor([0.0, 1.0]).tolist()
        [0.5, 1.0]
        """
        vis = np.asarray(visibility, dtype=np.float64)
        s = self.shadow_strength
        return vis if s == 1.0 else 1.0 - s * (1.0 - vis)

    def in_world(self, matrix: ArrayLike) -> Light:
        """This light in world coordinates, for a camera-frame light.

        ``matrix`` maps camera-frame coordinates to the world
        (:func:`camera_light_matrix`); a world-frame light is returned unchanged.
        """
        return self

    def replace(self, **changes: Any) -> Light:
        """Return a copy with some constructor arguments changed.

        Examples
        --------
        >>> from vislight import PointLight
        >>> PointLight((0, 0, 5)).replace(position=(1, 0, 5)).position.tolist()
        [1.0, 0.0, 5.0]
        """
        kwargs = self._kwargs()
        if "color" in changes and "color" not in kwargs:  # color= sets the rows it sets
            kwargs.pop("diffuse")
            kwargs.pop("specular")
        for key in ("ambient", "diffuse", "specular", "color"):  # keep unchanged spectra
            spectral = self.spectra.get("ambient" if key == "color" else key)
            if key in kwargs and key not in changes and spectral is not None:
                kwargs[key] = spectral
        return type(self)(**{**kwargs, **changes})

    def _kwargs(self) -> dict[str, Any]:
        return dict(
            ambient=self.ambient,
            diffuse=self.diffuse,
            specular=self.specular,
            intensity=self.intensity,
            shadows=self.shadows,
            shadow_strength=self.shadow_strength,
            frame=self.frame,
        )

    def to_dict(self) -> dict[str, Any]:
        """The light as plain data (``kind`` plus its constructor arguments).

        Rows made from a spectrum are written as the spectrum's dict (by name, or
        its samples), so that :meth:`from_dict` rebuilds an equal light, spectra
        included.

        Examples
        --------
        >>> from vislight import Light, PointLight
        >>> d = PointLight((0, 0, 5), intensity=0.5).to_dict()
        >>> d["kind"], d["position"], Light.from_dict(d) == PointLight((0, 0, 5), intensity=0.5)
        ('point', [0.0, 0.0, 5.0], True)
        """
        kwargs = self._kwargs()
        for row in ("ambient", "diffuse", "specular"):
            key = "color" if isinstance(self, AmbientLight) else row
            if key in kwargs and self.spectra.get(row) is not None:
                kwargs[key] = self.spectra[row]
        return {"kind": self.kind, **{k: plain_data(v) for k, v in kwargs.items()}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Light:
        """Build a light from :meth:`to_dict`'s form (``kind`` names the type).

        Colours may be RGB (a list, a name, a grey level) or a spectral colour's dict
        (``{"illuminant": "A"}``, ``{"blackbody": 2700}``, ``{"samples": [...]}``);
        ``color`` sets the diffuse and specular rows as in the constructors.

        Examples
        --------
        >>> from vislight import Light
        >>> Light.from_dict({"kind": "spot", "position": [0, 0, 5], "cutoff": 20}).cutoff
        20.0
        """
        import inspect

        if not isinstance(data, Mapping):
            raise TypeError(f"Light.from_dict needs a dict, got {type(data).__name__}")
        kinds = {k._KIND: k for k in (AmbientLight, PointLight, SpotLight, DistantLight)}
        kind = data.get("kind")
        if kind not in kinds:
            raise ValueError(f"Light.kind: must be one of {tuple(kinds)}, got {kind!r}")
        klass = kinds[kind]
        if cls is not Light and not issubclass(klass, cls):
            raise ValueError(f"{cls.__name__}.from_dict: kind {kind!r} is not a {cls.__name__}")
        params = set(inspect.signature(klass.__init__).parameters) - {"self", "kwargs"}
        if klass is SpotLight:
            params |= set(inspect.signature(PointLight.__init__).parameters) - {"self"}
        kwargs = check_keys(data, params | {"kind"}, klass.__name__)
        kwargs.pop("kind")
        for key in ("color", "ambient", "diffuse", "specular"):
            if key in kwargs:
                kwargs[key] = decode_colour(kwargs[key], f"{klass.__name__}.{key}")
        light = klass(**kwargs)
        if "direction" in kwargs:  # a unit direction (as to_dict writes) is kept bit for bit:
            given = np.asarray(kwargs["direction"], dtype=np.float64)  # v/|v| is not idempotent
            if abs(float(np.linalg.norm(given)) - 1.0) <= 4e-16:
                object.__setattr__(light, "direction", frozen(given.copy()))
        return light

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        a, b = self._kwargs(), other._kwargs()  # type: ignore[attr-defined]
        return all(np.array_equal(a[k], b[k]) for k in a)

    def __hash__(self) -> int:
        return hash(
            (type(self).__name__, *(np.asarray(v).tobytes() for v in self._kwargs().values()))
        )

    def _repr_kwargs(self) -> dict[str, Any]:
        return self._kwargs()

    def __repr__(self) -> str:
        parts = []
        for key, value in self._repr_kwargs().items():
            if isinstance(value, np.ndarray):
                value = tuple(round(float(x), 6) for x in value)
            elif isinstance(value, tuple):
                value = tuple(float(x) for x in value)
            parts.append(f"{key}={value!r}")
        return f"{type(self).__name__}({', '.join(parts)})"


@dataclasses.dataclass(frozen=True, eq=False, init=False, repr=False)
class AmbientLight(Light):
    """Global ambient light ``I_a``: adds ``R_a * I_a`` to every point.

    Its matrix has only the ambient row. With ``occlusion=True`` the term becomes
    ``R_a * I_a * A(p)``, ``A`` the ambient occlusion of docs/model.md, "Ambient
    occlusion": the cosine-weighted fraction of the hemisphere above ``p`` that no
    surface hides within ``occlusion_distance``, estimated with ``samples``
    directions (:func:`vislight.kernel.hemisphere.hemisphere_samples`).

    Parameters
    ----------
    color : colour
        The ambient row.
    intensity : float
        Scales the row (>= 0).
    occlusion : bool
        Whether the term is occluded (``False``, the default: today's term).
    occlusion_distance : float
        ``d`` > 0: a surface farther than this from ``p`` does not occlude
        (``math.inf``, the default: any surface).
    samples : int
        Directions per point (>= 1), 16 by default.

    Examples
    --------
    >>> from vislight import AmbientLight
    >>> AmbientLight((0.2, 0.2, 0.2)).matrix[0].tolist()
    [0.2, 0.2, 0.2]
    >>> AmbientLight(0.2, occlusion=True, occlusion_distance=2.0).occlusion_distance
    2.0
    """

    _KIND = "ambient"
    occlusion: bool
    occlusion_distance: float
    samples: int

    def __init__(
        self,
        color: Any = (0.1, 0.1, 0.1),
        *,
        intensity: float = 1.0,
        occlusion: bool = False,
        occlusion_distance: float = math.inf,
        samples: int = 16,
    ) -> None:
        self._init_common(BLACK, color, BLACK, BLACK, intensity, False, kind="AmbientLight")
        occlusion = as_bool(occlusion, "AmbientLight.occlusion")
        if isinstance(occlusion_distance, bool) or not isinstance(
            occlusion_distance, int | float | np.integer | np.floating
        ):
            raise TypeError(
                f"AmbientLight.occlusion_distance must be a number, got {occlusion_distance!r}"
            )
        dist = float(occlusion_distance)
        if not dist > 0.0:  # NaN, 0 and negative
            raise ValueError(
                f"AmbientLight.occlusion_distance must be > 0 (math.inf: unlimited), got {dist!r}"
            )
        set_ = object.__setattr__
        set_(self, "occlusion", bool(occlusion))
        set_(self, "occlusion_distance", dist)
        set_(self, "samples", _samples("AmbientLight", samples))

    def _kwargs(self) -> dict[str, Any]:
        return dict(
            color=self.ambient,
            intensity=self.intensity,
            occlusion=self.occlusion,
            occlusion_distance=self.occlusion_distance,
            samples=self.samples,
        )

    def _repr_kwargs(self) -> dict[str, Any]:
        kwargs = self._kwargs()
        defaults = {"occlusion": False, "occlusion_distance": math.inf, "samples": 16}
        return {k: v for k, v in kwargs.items() if k not in defaults or v != defaults[k]}

    def to_dict(self) -> dict[str, Any]:
        """The light as plain data; the occlusion fields only where they are not the
        defaults (so a plain ambient light's dict is what it always was).

        Examples
        --------
        >>> from vislight import AmbientLight
        >>> AmbientLight(0.2, occlusion=True).to_dict()["occlusion"]
        True
        >>> "samples" in AmbientLight(0.2).to_dict()
        False
        """
        out = super().to_dict()
        if not self.occlusion:
            out.pop("occlusion")
        if math.isinf(self.occlusion_distance):
            out.pop("occlusion_distance")
        if self.samples == 16:
            out.pop("samples")
        return out


@dataclasses.dataclass(frozen=True, eq=False, init=False, repr=False)
class PointLight(Light):
    """A point light at ``position`` with distance attenuation.

    ``color`` sets the diffuse and specular rows (default white); the ambient
    row defaults to black; explicit ``ambient``/``diffuse``/``specular`` win.
    ``attenuation = (a, b, c)`` gives ``f_att = 1/(a + b d + c d^2)``
    (docs/model.md, "The colour of a point");
    ``(0, 0, 1)`` is the inverse-square law, the default ``(1, 0, 0)`` is none.
    ``shadow_strength`` (in [0, 1]) is how dark its shadows are (docs/model.md,
    "Shadows"); ``frame="camera"`` gives ``position`` in the camera's frame, where
    ``(0, 0, 1)`` is the camera and ``(0, 0, 0)`` the focal point (VTK's camera lights).
    ``radius > 0`` makes it a sphere of that radius (world units) that casts soft
    shadows, sampled with ``samples`` shadow rays per point (docs/model.md, "Lights with
    a size"); ``radius=0`` (the default) is the point light and its hard shadow.

    Examples
    --------
    >>> from vislight import PointLight
    >>> light = PointLight((0, 0, 5), color="white", attenuation=(0, 0, 1))
    >>> light.matrix[1].tolist()
    [1.0, 1.0, 1.0]
    """

    position: NDArray[np.float64]
    _attenuation: tuple[float, float, float]
    radius: float
    samples: int
    _KIND = "point"

    def __init__(
        self,
        position: ArrayLike = (0.0, 0.0, 1.0),
        *,
        color: Any = None,
        ambient: Any = None,
        diffuse: Any = None,
        specular: Any = None,
        intensity: float = 1.0,
        attenuation: ArrayLike = (1.0, 0.0, 0.0),
        shadows: bool = True,
        shadow_strength: float = 1.0,
        frame: str = "world",
        radius: float = 0.0,
        samples: int = 16,
    ) -> None:
        kind = type(self).__name__
        self._init_common(
            color, ambient, diffuse, specular, intensity, shadows, kind=kind,
            shadow_strength=shadow_strength, frame=frame,
        )  # fmt: skip
        object.__setattr__(self, "position", frozen(as_vec3(position, f"{kind}.position")))
        object.__setattr__(self, "_attenuation", _attenuation(kind, attenuation))
        object.__setattr__(self, "radius", as_scalar(radius, f"{kind}.radius", minimum=0.0))
        object.__setattr__(self, "samples", _samples(kind, samples))

    @property
    def attenuation(self) -> tuple[float, float, float]:
        return self._attenuation

    def in_world(self, matrix: ArrayLike) -> Light:
        if self.frame == "world":
            return self
        m = np.asarray(matrix, dtype=np.float64)
        return self.replace(position=m[:3, :3] @ self.position + m[:3, 3], frame="world")

    def _kwargs(self) -> dict[str, Any]:
        kw = dict(position=self.position, **super()._kwargs(), attenuation=self._attenuation)
        if self.radius > 0:  # a light with a size (the keywords only where they matter)
            kw.update(radius=self.radius, samples=self.samples)
        return kw


@dataclasses.dataclass(frozen=True, eq=False, init=False, repr=False)
class SpotLight(PointLight):
    """A spotlight: a point light limited to a cone around ``direction``.

    ``cutoff`` is the half-angle ``theta_c`` in degrees, ``0 < cutoff <= 90``;
    inside the cone ``f_spot = cos(theta) ** exponent`` (docs/model.md, "The colour of a point").

    Examples
    --------
    >>> from vislight import SpotLight
    >>> spot = SpotLight((0, 0, 5), (0, 0, -1), cutoff=20, exponent=8)
    >>> round(spot.cos_cutoff, 4)
    0.9397
    """

    direction: NDArray[np.float64]
    cutoff: float
    exponent: float
    _KIND = "spot"

    def __init__(
        self,
        position: ArrayLike = (0.0, 0.0, 1.0),
        direction: ArrayLike = (0.0, 0.0, -1.0),
        *,
        cutoff: float = 30.0,
        exponent: float = 1.0,
        **kwargs: Any,
    ) -> None:
        super().__init__(position, **kwargs)
        object.__setattr__(
            self, "direction", frozen(as_direction(direction, "SpotLight.direction"))
        )
        cut = as_scalar(cutoff, "SpotLight.cutoff", minimum=0.0, exclusive_minimum=True)
        if cut > 90.0:
            raise ValueError(f"SpotLight.cutoff must be in (0, 90] degrees, got {cut!r}")
        object.__setattr__(self, "cutoff", cut)
        object.__setattr__(
            self, "exponent", as_scalar(exponent, "SpotLight.exponent", minimum=0.0)
        )

    @property
    def cos_cutoff(self) -> float:
        """``cos(theta_c)``."""
        return float(np.cos(np.radians(self.cutoff)))

    def in_world(self, matrix: ArrayLike) -> Light:
        if self.frame == "world":
            return self
        m = np.asarray(matrix, dtype=np.float64)
        return self.replace(
            position=m[:3, :3] @ self.position + m[:3, 3],
            direction=m[:3, :3] @ self.direction,  # normalised by the constructor
            frame="world",
        )

    def _kwargs(self) -> dict[str, Any]:
        kw = super()._kwargs()
        return dict(
            position=kw.pop("position"),
            direction=self.direction,
            cutoff=self.cutoff,
            exponent=self.exponent,
            **kw,
        )


@dataclasses.dataclass(frozen=True, eq=False, init=False, repr=False)
class DistantLight(Light):
    """A distant (directional) light; ``direction`` is the way the light travels.

    ``l = -normalize(direction)`` at every point and ``f_att = 1`` (docs/model.md, "Notation").
    ``frame="camera"`` gives the direction in the camera's frame, ``(0, 0, -1)``
    pointing from the camera to the focal point: a headlight.
    ``angle > 0`` (degrees, below 180) makes it a sun of that angular diameter that
    casts soft shadows, sampled with ``samples`` shadow rays per point (docs/model.md,
    "Lights with a size"; the sun seen from the earth: about 0.53).

    Examples
    --------
    >>> from vislight import DistantLight
    >>> DistantLight((0, 0, -2)).direction.tolist()
    [0.0, 0.0, -1.0]
    >>> DistantLight((0, 0, -1), frame="camera").frame  # a headlight
    'camera'
    """

    direction: NDArray[np.float64]
    angle: float
    samples: int
    _KIND = "distant"

    def __init__(
        self,
        direction: ArrayLike = (0.0, 0.0, -1.0),
        *,
        color: Any = None,
        ambient: Any = None,
        diffuse: Any = None,
        specular: Any = None,
        intensity: float = 1.0,
        shadows: bool = True,
        shadow_strength: float = 1.0,
        frame: str = "world",
        angle: float = 0.0,
        samples: int = 16,
    ) -> None:
        self._init_common(
            color, ambient, diffuse, specular, intensity, shadows, kind="DistantLight",
            shadow_strength=shadow_strength, frame=frame,
        )  # fmt: skip
        object.__setattr__(
            self, "direction", frozen(as_direction(direction, "DistantLight.direction"))
        )
        angle = as_scalar(angle, "DistantLight.angle", minimum=0.0)
        if angle >= 180.0:
            raise ValueError(f"DistantLight.angle must be in [0, 180) degrees, got {angle!r}")
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "samples", _samples("DistantLight", samples))

    def in_world(self, matrix: ArrayLike) -> Light:
        if self.frame == "world":
            return self
        m = np.asarray(matrix, dtype=np.float64)
        return self.replace(direction=m[:3, :3] @ self.direction, frame="world")

    def _kwargs(self) -> dict[str, Any]:
        kw = dict(direction=self.direction, **super()._kwargs())
        if self.angle > 0:  # a sun with a size (the keywords only where they matter)
            kw.update(angle=self.angle, samples=self.samples)
        return kw
