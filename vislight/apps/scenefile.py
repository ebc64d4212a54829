"""Scene files: a figure described in TOML (meshes, lights, model, camera, size, backend).

A scene file is a declarative, versionable description of one figure, or of a
family of figures with a ``[sweep]`` table (``docs/batch.md`` has the format and
examples). :func:`load_scene` reads and validates one (a bad file raises a
:class:`SceneFileError` naming the key, its line and its value),
:func:`build_plotter` turns the validated form into a PyVista plotter and a
:class:`~vislight.Lighting`, :func:`render_scene` renders it, and
:func:`save_scene` writes one from a live plot.

The validated form (:class:`SceneSpec`) is plain data (dicts, lists, floats,
strings) so that it can be hashed, written into a manifest and shipped to a
worker process.

Examples
--------
>>> import os, tempfile
>>> import pyvista as pv
>>> from vislight.apps.scenefile import loads_scene
>>> d = tempfile.mkdtemp()
>>> pv.Sphere().save(os.path.join(d, "ball.vtk"))
>>> spec = loads_scene('size = [64, 48]\\n[[meshes]]\\npath = "ball.vtk"\\nmaterial = "gold"\\n',
...                    base=d)
>>> spec.settings["size"], spec.settings["meshes"][0]["material"]["name"]
([64, 48], 'gold')
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import itertools
import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.core.limits import MAX_NESTING, MAX_SAMPLES, MAX_SWEEP_FIGURES, ZOOM_RANGE
from vislight.renderers import registry

__all__ = [
    "SceneFileError",
    "SceneSpec",
    "build_plotter",
    "dumps_toml",
    "expand_sweep",
    "load_scene",
    "loads_scene",
    "render_scene",
    "save_scene",
    "scene_from_mesh",
]

#: Scene-file format version written by :func:`save_scene`.
VERSION = 1

#: Renderers a scene may ask for: those of :func:`vislight.render` (the registry's plotter
#: and image backends, and "auto").
RENDERERS = registry.choices("plotter", "image")

#: Camera views a scene may name (PyVista's ``camera_position`` strings).
VIEWS = ("iso", "xy", "xz", "yz", "yx", "zx", "zy")

#: The defaults of ``vislight render`` for a bare mesh file.
DEFAULTS: dict[str, Any] = {
    "size": [1600, 1200],
    "backend": "auto",
    "samples": 4,
    "max_depth": 2,
    "seed": 0,
    "shadows": True,
    "encoding": "linear",
    "background": [1.0, 1.0, 1.0],
}
DEFAULT_MATERIAL = {"ambient": 0.3, "diffuse": 0.7, "specular": 0.3, "shininess": 30.0}
CAMERA_DEFAULTS: dict[str, Any] = {
    "view": "iso",
    "azimuth": 0.0,
    "elevation": 0.0,
    "roll": 0.0,
    "zoom": 1.0,
}

_TOP = (*DEFAULTS, "version", "camera", "lighting", "lights", "meshes", "sweep")
_MESH = ("path", "dataset", "scalars", "cmap", "clim", "color", "material", "interpolation",
         "opacity", "scalar_bar", "show_edges", "edge_color", "style", "point_size",
         "points_as_spheres", "line_width", "texture", "casts_shadows")  # fmt: skip
#: Ways a mesh is drawn (PyVista's ``style``).
STYLES = ("surface", "wireframe", "points")
_CAMERA = ("view", "position", "focal_point", "view_up", "view_angle", "parallel_projection",
           "parallel_scale", "azimuth", "elevation", "roll", "zoom", "bounds")  # fmt: skip
_LIGHTING = ("model", "blinn_scale", "interpolation", "two_sided", "preset")


# --------------------------------------------------------------------------- errors
class SceneFileError(ValueError):
    """A scene file that cannot be used, with the key, line and value at fault.

    Attributes
    ----------
    source : str
        The file (or ``"<string>"``).
    key : str
        Dotted key path, e.g. ``"lights[1].intensity"`` (empty for a syntax error).
    line : int or None
        1-based line of the key in the file.
    value : Any
        The offending value.
    reason : str
    """

    def __init__(self, source: str, key: str, line: int | None, value: Any, reason: str):
        self.source, self.key, self.line = source, key, line
        self.value, self.reason = value, reason
        where = f"{source}:{line}" if line else source
        shown = "" if value is _NOTHING else f" = {_short(value)}"
        head = f"{where}: {key}{shown}: " if key else f"{where}: "
        super().__init__(head + reason)


_NOTHING = object()


def _short(value: Any) -> str:
    text = json.dumps(value, default=repr) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _keyname(path: Sequence[Any]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


# --------------------------------------------------------------------------- key lines
def key_lines(text: str) -> dict[tuple, int]:
    """Line (1-based) of every key path of a TOML document.

    ``tomllib`` reports lines only for syntax errors; this scans the text for table
    headers (``[a.b]``, ``[[a]]``, counting array elements), ``key = value`` lines
    (dotted and quoted keys) and the keys of inline tables, so that an error in a
    value can name its line. Keys inside a multi-line value get the line of the
    value's key.

    Examples
    --------
    >>> from vislight.apps.scenefile import key_lines
    >>> lines = key_lines('a = 1\\n[[lights]]\\nkind = "point"\\n[[lights]]\\nintensity = 2\\n')
    >>> lines[("lights", 1, "intensity")], lines[("a",)]
    (5, 1)
    """
    out: dict[tuple, int] = {}
    arrays: dict[tuple, int] = {}  # resolved array-of-tables path -> current index
    current: tuple = ()
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        raw = lines[i]
        lineno = i + 1
        i += 1
        stripped = _strip_comment(raw).strip()
        if not stripped:
            continue
        is_array = stripped.startswith("[[")
        m = re.fullmatch(r"\[\[(.+)\]\]" if is_array else r"\[(.+)\]", stripped)
        if stripped.startswith("[") and m:
            keys = _split_key(m.group(1))
            resolved: tuple = ()
            for j, k in enumerate(keys):
                resolved = (*resolved, k)
                last = j == len(keys) - 1
                if last and is_array:
                    arrays[resolved] = arrays.get(resolved, -1) + 1
                    out.setdefault(resolved, lineno)
                    resolved = (*resolved, arrays[resolved])
                elif resolved in arrays:
                    resolved = (*resolved, arrays[resolved])
            current = resolved
            out[current] = lineno
            continue
        eq = _find_eq(stripped)
        if eq is None:
            continue
        keys = _split_key(stripped[:eq])
        path = (*current, *keys)
        out[path] = lineno
        value_text = stripped[eq + 1 :].strip()
        # A multi-line value: gather its lines, then record nested keys at this line.
        depth = _bracket_depth(value_text)
        while (depth > 0 or _open_multiline(value_text)) and i < len(lines):
            value_text += "\n" + _strip_comment(lines[i])
            i += 1
            depth = _bracket_depth(value_text)
        try:
            value = tomllib.loads("v = " + value_text)["v"]
        except tomllib.TOMLDecodeError:
            continue
        for sub in _paths(value):
            out.setdefault((*path, *sub), lineno)
    return out


def _paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    found = []
    if isinstance(value, dict):
        for k, v in value.items():
            found.append((*prefix, k))
            found.extend(_paths(v, (*prefix, k)))
    elif isinstance(value, list):
        for n, v in enumerate(value):
            found.append((*prefix, n))
            found.extend(_paths(v, (*prefix, n)))
    return found


def _strip_comment(line: str) -> str:
    quote = None
    k = 0
    while k < len(line):
        c = line[k]
        if quote:
            if c == "\\" and quote == '"':
                k += 2
                continue
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            return line[:k]
        k += 1
    return line


def _find_eq(text: str) -> int | None:
    quote = None
    for k, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "=":
            return k
        elif c in "[{":
            return None
    return None


def _split_key(text: str) -> tuple:
    keys, buf, quote = [], "", None
    for c in text.strip():
        if quote:
            if c == quote:
                quote = None
            else:
                buf += c
        elif c in "\"'":
            quote = c
        elif c == ".":
            keys.append(buf.strip())
            buf = ""
        else:
            buf += c
    keys.append(buf.strip())
    return tuple(keys)


def _bracket_depth(text: str) -> int:
    depth, quote, k = 0, None, 0
    while k < len(text):
        c = text[k]
        if quote:
            if c == "\\" and quote == '"':
                k += 2
                continue
            if c == quote:
                quote = None
        elif c in "\"'":
            if text[k : k + 3] in ('"""', "'''"):
                end = text.find(text[k : k + 3], k + 3)
                if end < 0:
                    return depth
                k = end + 3
                continue
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        k += 1
    return depth


def _open_multiline(text: str) -> bool:
    return any(text.count(q) % 2 == 1 for q in ('"""', "'''"))


# --------------------------------------------------------------------------- spec
@dataclasses.dataclass
class SceneSpec:
    """A validated scene: plain, JSON-able ``settings`` and where they came from.

    Attributes
    ----------
    settings : dict
        ``size``, ``backend``, ``samples``, ``max_depth``, ``seed``, ``shadows``,
        ``encoding``, ``background``, ``camera`` (dict), ``lighting`` (dict with
        ``lights``: a list of :meth:`vislight.Light.to_dict` dicts, or
        ``"studio"``), ``meshes`` (list of dicts with absolute ``path``).
    source : str
        The scene file (or ``"<string>"``).
    sweep : list of dict
        One entry per figure of a ``[sweep]`` (dotted key -> value); empty without one.
    variants : list of dict
        The settings of each figure of the sweep (validated), in the order of ``sweep``.
    """

    settings: dict[str, Any]
    source: str = "<string>"
    sweep: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    variants: Sequence[dict[str, Any]] = dataclasses.field(default_factory=list, repr=False)

    @property
    def input_files(self) -> list[str]:
        """The mesh files the scene reads."""
        return sorted({m["path"] for m in self.settings["meshes"]})


class _Checker:
    """Validates a raw TOML dict, raising :class:`SceneFileError` with the key's line."""

    def __init__(self, source: str, lines: Mapping[tuple, int], base: Path,
                 overrides: Mapping[tuple, int] | None = None) -> None:  # fmt: skip
        self.source, self.lines, self.base = source, lines, base
        self.overrides = dict(overrides or {})
        #: Sections already validated (key -> (raw text, result)): a sweep's figures that
        #: leave a section as it is reuse its result instead of checking it again.
        self.memo: dict[str, tuple[str, Any]] = {}

    def section(self, key: str, raw: Any, fn: Any) -> Any:
        """``fn()`` for the raw section ``raw``, or a copy of the result for the same raw."""
        tag = json.dumps(raw, sort_keys=True, default=repr)
        hit = self.memo.get(key)
        if hit is not None and hit[0] == tag:
            return copy.deepcopy(hit[1])
        value = fn()
        self.memo[key] = (tag, copy.deepcopy(value))
        return value

    def line(self, path: tuple) -> int | None:
        for n in range(len(path), 0, -1):
            for table in (self.overrides, self.lines):
                if path[:n] in table:
                    return table[path[:n]]
        return None

    def fail(self, path: tuple, value: Any, reason: str) -> SceneFileError:
        return SceneFileError(self.source, _keyname(path), self.line(path), value, reason)

    def keys(self, table: Any, allowed: Sequence[str], path: tuple) -> dict[str, Any]:
        if not isinstance(table, dict):
            raise self.fail(path, table, f"must be a table, got {type(table).__name__}")
        for key, value in table.items():
            if key not in allowed:
                near = difflib.get_close_matches(key, allowed, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else f"; valid: {', '.join(allowed)}"
                raise self.fail((*path, key), value, f"unknown key{hint}")
        return table

    def check(self, path: tuple, value: Any, fn: Any) -> Any:
        """``fn(value)``, turning its ValueError/TypeError into a SceneFileError at ``path``."""
        try:
            return fn(value)
        except SceneFileError:
            raise
        except (ValueError, TypeError, KeyError) as exc:
            raise self.fail(path, value, str(exc).strip("'\"")) from None

    def obj(self, path: tuple, table: Any, fn: Any) -> Any:
        """Build ``fn(table)``; an error naming one of the table's keys points at that key."""
        try:
            return fn(table)
        except (ValueError, TypeError) as exc:
            msg = str(exc)
            if isinstance(table, dict):
                named = [k for k in table if re.search(rf"(^|[.\s]){re.escape(k)}\b", msg)]
                if named:
                    key = max(named, key=len)
                    raise self.fail((*path, key), table[key], msg) from None
            raise self.fail(path, table, msg) from None


def _int(lo: int, hi: int | None = None):
    def fn(v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise TypeError(f"must be an integer, got {type(v).__name__}")
        if v < lo or (hi is not None and v > hi):
            raise ValueError(f"must be in {lo}..{hi}" if hi else f"must be >= {lo}")
        return int(v)

    return fn


def _float(lo: float | None = None, hi: float | None = None):
    def fn(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise TypeError(f"must be a number, got {type(v).__name__}")
        x = float(v)
        if not math.isfinite(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
            raise ValueError("must be a finite number" + (f" in [{lo}, {hi}]" if hi else
                             f" >= {lo}" if lo is not None else ""))  # fmt: skip
        return x

    return fn


def _choice(options: Sequence[str]):
    def fn(v: Any) -> str:
        if v not in options:
            raise ValueError(f"must be one of {', '.join(map(str, options))}")
        return v

    return fn


def _bool(v: Any) -> bool:
    if not isinstance(v, bool):
        raise TypeError(f"must be true or false, got {type(v).__name__}")
    return v


def _vec(n: int):
    def fn(v: Any) -> list[float]:
        if not isinstance(v, list) or len(v) != n:
            raise ValueError(f"must be a list of {n} numbers")
        return [_float()(x) for x in v]

    return fn


def _size(v: Any) -> list[int]:
    if isinstance(v, str):
        from vislight.apps.demo import parse_size

        return list(parse_size(v))
    if not isinstance(v, list) or len(v) != 2:
        raise ValueError('must be [width, height] or "WxH"')
    w, h = (_int(16, 8192)(x) for x in v)
    return [w, h]


def _colour(v: Any) -> list[float]:
    from vislight.core.validate import as_color

    return [float(x) for x in as_color(v, "colour")]


def _cmap(v: Any) -> Any:
    import matplotlib

    if isinstance(v, str):
        if v not in matplotlib.colormaps:
            raise ValueError("unknown colormap")
        return v
    if isinstance(v, list) and len(v) >= 2:
        return [_colour(c) for c in v]
    if (
        isinstance(v, dict)
        and set(v) == {"listed"}
        and isinstance(v["listed"], list)
        and v["listed"]
    ):
        return {"listed": [_colour(c) for c in v["listed"]]}
    raise ValueError("must be a colormap name, a list of colours, or {listed = [colours]}")


def _validate(raw: dict, chk: _Checker) -> dict[str, Any]:
    """The validated, normalised settings of a raw scene dict (without ``sweep``)."""
    from vislight.core.lights import Light
    from vislight.core.materials import Material
    from vislight.renderers.lighting import Lighting

    chk.keys(raw, _TOP, ())
    if "version" in raw:
        chk.check(("version",), raw["version"], _choice([VERSION]))
    out: dict[str, Any] = {}
    rules = {"size": _size, "backend": _choice(RENDERERS), "samples": _int(1, MAX_SAMPLES),
             "max_depth": _int(0, 64), "seed": _int(0), "shadows": _bool,
             "encoding": _choice(("linear", "srgb")), "background": _colour}  # fmt: skip
    for key, default in DEFAULTS.items():
        out[key] = chk.check((key,), raw[key], rules[key]) if key in raw else copy.copy(default)

    cam = chk.keys(raw.get("camera", {}), _CAMERA, ("camera",))
    camera = dict(CAMERA_DEFAULTS)
    crules = {"view": _choice(VIEWS), "position": _vec(3), "focal_point": _vec(3),
              "view_up": _vec(3), "view_angle": _float(1e-3, 179.0),
              "parallel_projection": _bool, "parallel_scale": _float(1e-12),
              "azimuth": _float(), "elevation": _float(), "roll": _float(),
              "zoom": _float(*ZOOM_RANGE), "bounds": _vec(6)}  # fmt: skip
    for key, value in cam.items():
        camera[key] = chk.check(("camera", key), value, crules[key])
    if "view_up" in cam and not np.linalg.norm(camera["view_up"]) > 0:
        raise chk.fail(("camera", "view_up"), cam["view_up"],
                       "must not be [0, 0, 0]: it says which way is up")  # fmt: skip
    if "position" in cam:
        camera["view"] = None
        for key in ("focal_point", "view_up"):
            if key not in cam:
                raise chk.fail(("camera",), cam, f"a camera position needs {key} too")
        sight = np.subtract(camera["focal_point"], camera["position"])
        if np.allclose(camera["position"], camera["focal_point"]) or not np.isfinite(
            np.linalg.norm(sight)
        ):
            raise chk.fail(("camera", "position"), cam["position"], "equals the focal point")
        up = np.asarray(camera["view_up"]) / np.max(np.abs(camera["view_up"]))
        sight = sight / np.max(np.abs(sight))
        sine = np.linalg.norm(np.cross(up, sight)) / (np.linalg.norm(up) * np.linalg.norm(sight))
        if not sine > 1e-6:
            view = [float(x) for x in np.subtract(camera["focal_point"], camera["position"])]
            raise chk.fail(
                ("camera", "view_up"),
                cam["view_up"],
                f"is parallel to the view direction (focal_point - position = {_short(view)}): "
                "no up is left; give a view_up across the view",
            )
    elif "view_up" in cam:
        raise chk.fail(("camera", "view_up"), cam["view_up"],
                       "is used with position and focal_point; a named view sets its own up "
                       "(use roll to turn it)")  # fmt: skip
    out["camera"] = camera

    def lighting_section() -> dict[str, Any]:
        lt = chk.keys(raw.get("lighting", {}), _LIGHTING, ("lighting",))
        lighting = {k: v for k, v in lt.items() if k != "preset"}
        chk.obj(("lighting",), lighting, lambda d: Lighting.from_dict(d))
        if "lights" in raw:
            if "preset" in lt:
                raise chk.fail(("lighting", "preset"), lt["preset"], "give [[lights]] or a preset")
            if not isinstance(raw["lights"], list):
                raise chk.fail(("lights",), raw["lights"], "must be an array of tables [[lights]]")
            lights = []
            for n, d in enumerate(raw["lights"]):
                light = chk.obj(("lights", n), d, Light.from_dict)
                lights.append(light.to_dict())
            lighting["lights"] = lights
        else:
            preset = lt.get("preset", "studio")
            chk.check(("lighting", "preset"), preset, _choice(("studio",)))
            lighting["lights"] = "studio"
        full = Lighting.from_dict({**lighting, "lights": []}).to_dict()
        full["lights"] = lighting["lights"]
        return full

    out["lighting"] = chk.section(
        "lighting", [raw.get("lighting", {}), raw.get("lights")], lighting_section
    )

    meshes = raw.get("meshes")
    if not isinstance(meshes, list) or not meshes:
        raise chk.fail(("meshes",), meshes if meshes is not None else _NOTHING,
                       "a scene needs at least one [[meshes]] table with a path")  # fmt: skip
    out["meshes"] = chk.section(
        "meshes", meshes, lambda: [_mesh(chk, n, m) for n, m in enumerate(meshes)]
    )
    series = [n for n, m in enumerate(out["meshes"]) if "series" in m]
    if len(series) > 1:
        raise chk.fail(("meshes", series[1], "path"), meshes[series[1]]["path"],
                       "one time series per scene: another mesh is a series already")  # fmt: skip
    _ = Material  # materials are checked by _mesh
    return out


def _mesh(chk: _Checker, n: int, m: Any) -> dict[str, Any]:
    from vislight.core.materials import Material
    from vislight.renderers.lighting import check_interpolation

    path = ("meshes", n)
    chk.keys(m, _MESH, path)
    if "path" not in m:
        raise chk.fail(path, m, "a mesh needs a path")
    p = m["path"]
    if not isinstance(p, str):
        raise chk.fail((*path, "path"), p, "must be a string")
    if "\0" in p:
        raise chk.fail((*path, "path"), p, "holds a NUL byte, which no file name can")
    from vislight.io.series import frames_of, is_series

    try:
        full = (chk.base / p).resolve() if not Path(p).is_absolute() else Path(p)
        series = None
        if is_series(full):  # a .pvd or a glob: a time series, one figure per frame
            frames = chk.check((*path, "path"), str(full), frames_of)
            series, full = str(full), Path(frames[0][1][0])
        found = full.is_file()
    except OSError as exc:  # a part longer than the system's NAME_MAX, a loop of links
        raise chk.fail((*path, "path"), p, f"cannot be used: {exc.strerror or exc}") from None
    if not found:
        raise chk.fail((*path, "path"), p, f"no such file {str(full)!r}")
    if chk.source.lower().endswith(".toml") and _same_file(full, Path(chk.source)):
        raise chk.fail((*path, "path"), p, "is the scene file itself, not a mesh file")
    mesh: dict[str, Any] = {"path": str(full)}
    if series is not None:
        mesh["series"] = series
    if "dataset" in m:
        mesh["dataset"] = chk.check((*path, "dataset"), m["dataset"], _int(0))
    if "scalars" in m:
        if not isinstance(m["scalars"], str):
            raise chk.fail((*path, "scalars"), m["scalars"], "must be an array name")
        mesh["scalars"] = m["scalars"]
    mesh["cmap"] = chk.check((*path, "cmap"), m.get("cmap", "viridis"), _cmap)
    if "clim" in m:
        clim = chk.check((*path, "clim"), m["clim"], _vec(2))
        if not clim[0] < clim[1]:
            raise chk.fail((*path, "clim"), m["clim"], "must be [low, high] with low < high")
        mesh["clim"] = clim
    if "interpolation" in m:
        mesh["interpolation"] = chk.check((*path, "interpolation"), m["interpolation"],
                                          check_interpolation)  # fmt: skip
    mesh["opacity"] = chk.check((*path, "opacity"), m.get("opacity", 1.0), _float(0.0, 1.0))
    mesh["scalar_bar"] = chk.check((*path, "scalar_bar"), m.get("scalar_bar", False), _bool)
    if mesh["scalar_bar"] and "scalars" not in m:
        raise chk.fail((*path, "scalar_bar"), True, "a scalar bar needs scalars = NAME")
    _drawing(chk, path, m, mesh)
    mesh["casts_shadows"] = chk.check(
        (*path, "casts_shadows"), m.get("casts_shadows", True), _bool
    )
    mat = m.get("material", None)
    if "color" in m:
        if "scalars" in m:
            raise chk.fail(
                (*path, "color"), m["color"], "give color or scalars, not both (scalars colour it)"
            )
        colour = chk.check((*path, "color"), m["color"], _colour)
        mesh["color"] = colour  # explicit: wins over the file's active scalars
        if mat is None:
            mat = {**DEFAULT_MATERIAL, "color": colour}
        elif isinstance(mat, dict) and "preset" not in mat and "color" not in mat:
            mat = {**mat, "color": colour}
        else:
            raise chk.fail(
                (*path, "color"),
                m["color"],
                "a preset material has its own colours; set material.color instead",
            )
    if mat is None:
        mat = dict(DEFAULT_MATERIAL)
    if not isinstance(mat, str | dict):
        raise chk.fail((*path, "material"), mat, "must be a preset name or a table")
    material = chk.obj((*path, "material"), mat, Material.from_dict)
    mesh["material"] = material.to_dict()
    return mesh


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (b.exists() and a.samefile(b))
    except OSError:
        return False


def _drawing(chk: _Checker, path: tuple, m: Mapping[str, Any], mesh: dict[str, Any]) -> None:
    """How a mesh is drawn: style, edges, point and line sizes, texture (into ``mesh``)."""
    if "style" in m:
        mesh["style"] = chk.check((*path, "style"), m["style"], _choice(STYLES))
    if "show_edges" in m:
        mesh["show_edges"] = chk.check((*path, "show_edges"), m["show_edges"], _bool)
    if "edge_color" in m:
        mesh["edge_color"] = chk.check((*path, "edge_color"), m["edge_color"], _colour)
    if "point_size" in m:
        mesh["point_size"] = chk.check((*path, "point_size"), m["point_size"], _float(0.1, 1e3))
    if "line_width" in m:
        mesh["line_width"] = chk.check((*path, "line_width"), m["line_width"], _float(0.1, 1e3))
    if "points_as_spheres" in m:
        mesh["points_as_spheres"] = chk.check((*path, "points_as_spheres"),
                                              m["points_as_spheres"], _bool)  # fmt: skip
    if "texture" in m:
        t = m["texture"]
        if not isinstance(t, str) or "\0" in t:
            raise chk.fail((*path, "texture"), t, "must be the path of an image file")
        try:
            full = (chk.base / t).resolve()
            found = full.is_file()
        except OSError as exc:
            raise chk.fail((*path, "texture"), t, f"cannot be used: {exc.strerror}") from None
        if not found:
            raise chk.fail((*path, "texture"), t, f"no such file {str(full)!r}")
        if full.suffix.lower() not in (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"):
            raise chk.fail((*path, "texture"), t, "must be an image (.png, .jpg, ...)")
        mesh["texture"] = str(full)


def _nesting(text: str) -> tuple[int, int]:
    """The deepest nesting of brackets and braces in ``text`` and the line it is reached."""
    depth = deepest = 0
    line = where = 1
    quote = None
    k = 0
    while k < len(text):
        c = text[k]
        if c == "\n":
            line += 1
            if quote in ('"', "'"):
                quote = None
        elif quote:
            if c == "\\" and quote == '"':
                k += 1
            elif c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            end = text.find("\n", k)
            k = len(text) if end < 0 else end
            continue
        elif c in "[{":
            depth += 1
            if depth > deepest:
                deepest, where = depth, line
        elif c in "]}":
            depth -= 1
        k += 1
    return deepest, where


def loads_scene(text: str, *, base: str | Path = ".", source: str = "<string>") -> SceneSpec:
    """Read a scene from TOML text; relative mesh paths are relative to ``base``.

    Raises
    ------
    SceneFileError
        Naming the key, its line and its value (or the syntax error's line).
    """
    deepest, where = _nesting(text)
    if deepest > MAX_NESTING:
        raise SceneFileError(
            source,
            "",
            where,
            _NOTHING,
            f"tables and arrays nested {deepest} deep; a scene file needs 3 and may use "
            f"{MAX_NESTING} (vislight.core.limits.MAX_NESTING)",
        )
    try:
        raw = tomllib.loads(text)
    except RecursionError:  # pragma: no cover - refused above
        raise SceneFileError(source, "", where, _NOTHING, "nested too deeply") from None
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"at line (\d+)", msg)
        line = int(m.group(1)) if m else (len(text.splitlines()) or 1)  # "at end of document"
        raise SceneFileError(source, "", line, _NOTHING,
                             f"not valid TOML: {msg}") from None  # fmt: skip
    lines = key_lines(text)
    chk = _Checker(source, lines, Path(base))
    sweep_raw = raw.pop("sweep", None)
    settings = _validate(raw, chk)
    sweep: list[dict[str, Any]] = []
    variants: Sequence[dict[str, Any]] = []
    if sweep_raw is not None:
        sweep = _sweep_variants(sweep_raw, chk)
        # Every swept value is checked here, once (a sum over the lists, not their
        # product); each figure's settings are validated when asked for (_Variants).
        checked = set()
        for values in sweep:
            for key, value in values.items():
                tag = (key, json.dumps(value, sort_keys=True, default=repr))
                if tag not in checked:
                    checked.add(tag)
                    _apply(raw, {key: value}, chk)
        variants = _Variants(raw, sweep, chk)
        variants[0]  # noqa: B018 - the first figure whole, now
    return SceneSpec(settings, source, sweep, variants)


class _Variants(Sequence):
    """The validated settings of each figure of a sweep, built when first asked for."""

    def __init__(self, raw: dict, sweep: list[dict[str, Any]], chk: _Checker) -> None:
        self.raw, self.sweep, self.chk = raw, sweep, chk
        self.done: dict[int, dict[str, Any]] = {}

    def __len__(self) -> int:
        return len(self.sweep)

    def __getitem__(self, n: Any) -> Any:
        if isinstance(n, slice):
            return [self[k] for k in range(*n.indices(len(self)))]
        n = range(len(self))[n]
        if n not in self.done:
            self.done[n] = _apply(self.raw, self.sweep[n], self.chk)
        return self.done[n]


def load_scene(path: str | Path) -> SceneSpec:
    """Read and validate a scene file (``.toml``).

    Examples
    --------
    >>> from vislight.apps.scenefile import load_scene
    >>> load_scene("/nonexistent.toml")
    Traceback (most recent call last):
    ...
    vislight.apps.scenefile.SceneFileError: /nonexistent.toml: no such scene file
    """
    if isinstance(path, str) and "\0" in path:
        raise SceneFileError(
            repr(path), "", None, _NOTHING, "holds a NUL byte, which no file name can"
        )
    p = Path(path)
    try:
        if not p.is_file():
            raise SceneFileError(str(p), "", None, _NOTHING, "no such scene file")
        data = p.read_bytes()
    except OSError as exc:
        reason = f"cannot read the scene file: {exc.strerror or exc}"
        raise SceneFileError(str(p), "", None, _NOTHING, reason) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        reason = (
            f"not UTF-8 text: byte 0x{data[exc.start]:02x} at column {column} ({exc.reason}); "
            "a scene file is TOML, which is UTF-8"
        )
        raise SceneFileError(str(p), "", line, _NOTHING, reason) from None
    return loads_scene(text, base=p.parent, source=str(p))


# --------------------------------------------------------------------------- sweeps
def _flatten(table: dict, prefix: tuple = ()) -> list[tuple[tuple, Any]]:
    out = []
    for key, value in table.items():
        path = (*prefix, key)
        if isinstance(value, dict):
            out.extend(_flatten(value, path))
        else:
            out.append((path, value))
    return out


def _sweep_variants(table: Any, chk: _Checker) -> list[dict[str, Any]]:
    if not isinstance(table, dict):
        raise chk.fail(("sweep",), table, "must be a table of key = [values]")
    combine = table.get("combine", "product")
    chk.check(("sweep", "combine"), combine, _choice(("product", "zip")))
    entries = [(p, v) for p, v in _flatten({k: v for k, v in table.items() if k != "combine"})]
    if not entries:
        raise chk.fail(("sweep",), table, "a sweep needs at least one key = [values]")
    keys, lists = [], []
    for path, values in entries:
        if not isinstance(values, list) or not values:
            raise chk.fail(("sweep", *path), values, "must be a non-empty list of values")
        keys.append(".".join(path))
        lists.append(values)
    if combine == "zip":
        n = {len(v) for v in lists}
        if len(n) != 1:
            raise chk.fail(("sweep",), {k: len(v) for k, v in zip(keys, lists, strict=True)},
                           'combine = "zip" needs lists of one length')  # fmt: skip
        count = len(lists[0])
    else:
        count = math.prod(len(v) for v in lists)
    if count > MAX_SWEEP_FIGURES:
        sizes = " x ".join(str(len(v)) for v in lists)
        raise chk.fail(("sweep",), _NOTHING,
                       f"{sizes} = {count} figures; a sweep plans at most {MAX_SWEEP_FIGURES} "
                       "(vislight.core.limits.MAX_SWEEP_FIGURES): split it into several "
                       "scene files")  # fmt: skip
    if combine == "zip":
        combos = list(zip(*lists, strict=True))
    else:
        combos = list(itertools.product(*lists))
    return [dict(zip(keys, c, strict=True)) for c in combos]


def _apply(raw: dict, values: Mapping[str, Any], chk: _Checker) -> dict[str, Any]:
    """The settings of one sweep variant: ``raw`` with the dotted keys set, validated."""
    variant = copy.deepcopy(raw)
    overrides = {}
    for dotted, value in values.items():
        parts = tuple(int(p) if p.isdigit() else p for p in dotted.split("."))
        sweep_line = chk.line(("sweep", *dotted.split(".")))
        node: Any = variant
        for depth, part in enumerate(parts[:-1]):
            here = parts[: depth + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise chk.fail(("sweep", dotted), value,
                                   f"{_keyname(here)} is not in the scene")  # fmt: skip
                node = node[part]
            else:
                if not isinstance(node, dict):
                    raise chk.fail(("sweep", dotted), value, f"{_keyname(here)} is not a table")
                if part in ("camera", "lighting") and part not in node:
                    node[part] = {}
                if part not in node:
                    raise chk.fail(("sweep", dotted), value,
                                   f"{_keyname(here)} is not in the scene")  # fmt: skip
                node = node[part]
        last = parts[-1]
        if isinstance(last, int):
            if not isinstance(node, list) or last >= len(node):
                raise chk.fail(("sweep", dotted), value, f"{_keyname(parts)} is not in the scene")
        elif not isinstance(node, dict):
            raise chk.fail(("sweep", dotted), value, f"{_keyname(parts[:-1])} is not a table")
        node[last] = value
        if sweep_line is not None:
            overrides[parts] = sweep_line
    sub = _Checker(chk.source, chk.lines, chk.base, overrides)
    sub.memo = chk.memo
    return _validate(variant, sub)


def expand_sweep(spec: SceneSpec) -> list[tuple[dict, dict]]:
    """The figures of a scene: ``[(sweep values, settings), ...]`` (one without a sweep).

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from vislight.apps.scenefile import loads_scene, expand_sweep
    >>> d = tempfile.mkdtemp()
    >>> pv.Sphere().save(os.path.join(d, "s.vtk"))
    >>> spec = loads_scene('[[meshes]]\\npath = "s.vtk"\\n[sweep]\\ncamera.azimuth = [0, 90]\\n',
    ...                    base=d)
    >>> [s["camera"]["azimuth"] for _, s in expand_sweep(spec)]
    [0.0, 90.0]
    """
    if not spec.sweep:
        return [({}, spec.settings)]
    return _Pairs(spec.sweep, spec.variants)


class _Pairs(Sequence):
    """``(sweep values, settings)`` of each figure; settings validated when asked for."""

    def __init__(self, sweep: Sequence[dict], variants: Sequence[dict]) -> None:
        self.sweep, self.variants = sweep, variants

    def __len__(self) -> int:
        return len(self.sweep)

    def __getitem__(self, n: Any) -> Any:
        if isinstance(n, slice):
            return [self[k] for k in range(*n.indices(len(self)))]
        return self.sweep[n], self.variants[n]


# --------------------------------------------------------------------------- from a mesh
def scene_from_mesh(path: str | Path, **options: Any) -> dict[str, Any]:
    """The settings ``vislight render`` uses for a bare mesh file (``options`` override).

    ``options``: ``scalars``, ``cmap``, ``clim``, ``material`` (preset name) for the
    mesh; ``size``, ``backend``, ``samples``, ... for the figure.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from vislight.apps.scenefile import scene_from_mesh
    >>> d = tempfile.mkdtemp(); p = os.path.join(d, "s.vtk"); pv.Sphere().save(p)
    >>> scene_from_mesh(p, samples=1)["samples"]
    1
    """
    mesh_keys = {"scalars", "cmap", "clim", "material", "interpolation", "dataset"}
    mesh = {"path": str(Path(path).resolve())}
    top = {}
    for key, value in options.items():
        if value is None:
            continue
        (mesh if key in mesh_keys else top)[key] = value
    if isinstance(top.get("size"), tuple):
        top["size"] = list(top["size"])
    raw = {**top, "meshes": [mesh]}
    chk = _Checker(str(path), {}, Path("."))
    return _validate(raw, chk)


# --------------------------------------------------------------------------- building
def read_mesh(path: str, dataset: int | None = None) -> Any:
    """A surface (``pyvista.PolyData``) from a mesh file; ``dataset`` picks a block.

    :func:`vislight.io.meshfile.read_mesh` with ``surface=True``: every failure is one
    :class:`~vislight.io.meshfile.MeshFileError` naming the file.
    """
    from vislight.io.meshfile import read_mesh as read

    return read(path, dataset, surface=True)


def build_plotter(settings: Mapping[str, Any], meshes: Sequence[Any] | None = None):
    """A PyVista plotter and a :class:`~vislight.Lighting` for validated ``settings``.

    ``meshes`` gives the surfaces already read (one per ``settings["meshes"]``
    entry; a worker's cache); by default they are read from their paths.

    Returns
    -------
    plotter : pyvista.Plotter
        Off-screen, with the meshes (materials set), camera and background.
    lighting : Lighting
    """
    import pyvista as pv

    from vislight.core.materials import Material
    from vislight.io.meshfile import check_drawable
    from vislight.plots.actors import set_material
    from vislight.plots.nonfinite import without_nonfinite
    from vislight.renderers.lighting import Lighting

    w, h = settings["size"]
    if meshes is None:
        meshes = [read_mesh(m["path"], m.get("dataset")) for m in settings["meshes"]]
    pl = pv.Plotter(off_screen=True, window_size=[w, h])
    pl.ren_win.SetMultiSamples(0 if settings["backend"] in ("raytrace", "auto") else 4)
    pl.set_background(tuple(settings["background"]))
    for n, (m, mesh) in enumerate(zip(settings["meshes"], meshes, strict=True)):
        name = f"meshes[{n}] {Path(m['path']).name}"
        # Non-finite points are dropped (with the warning) before the camera sees the
        # bounds: an Inf point placed the camera at garbage bounds.
        mesh = without_nonfinite(mesh, name)
        if mesh.n_cells == 0:
            raise ValueError(f"path: {m['path']!r} holds no finite points (all are NaN or Inf)")
        check_drawable(mesh, name)
        scalars = m.get("scalars")
        if scalars is not None and scalars not in mesh.array_names:
            raise ValueError(
                f"meshes[{n}].scalars: {scalars!r} is not an array of {m['path']!r}; "
                f"has {mesh.array_names}"
            )
        kw: dict[str, Any] = {"scalars": scalars, "show_scalar_bar": bool(m["scalar_bar"])}
        if scalars is not None:
            kw["cmap"] = _colormap(m["cmap"], f"mesh{n}")
            if "clim" in m:
                kw["clim"] = m["clim"]
        elif "color" in m:  # explicit: the file's active scalars do not colour it
            kw["color"] = tuple(m["color"])
        for key in ("style", "show_edges", "edge_color", "point_size", "line_width"):
            if key in m:
                kw[key] = tuple(m[key]) if key == "edge_color" else m[key]
        if m.get("points_as_spheres"):
            kw["render_points_as_spheres"] = True
        if "texture" in m:
            kw["texture"] = _texture(m["texture"], n)
        interp = m.get("interpolation") or settings["lighting"]["interpolation"] or "phong"
        actor = pl.add_mesh(mesh, smooth_shading=interp != "flat", opacity=m["opacity"],
                            name=f"mesh{n}", **kw)  # fmt: skip
        actor.prop.interpolation = {"flat": "flat", "gouraud": "gouraud",
                                    "phong": "phong"}[interp]  # fmt: skip
        set_material(actor, Material.from_dict(m["material"]),
                     casts_shadows=bool(m.get("casts_shadows", True)))  # fmt: skip
    _place_camera(pl, settings["camera"])
    light_spec = settings["lighting"]
    options = {k: v for k, v in light_spec.items() if k != "lights"}
    if light_spec["lights"] == "studio":
        from vislight.apps.figure import studio_lighting

        bounds = settings["camera"].get("bounds") or list(pl.bounds)
        lighting = studio_lighting(bounds, pl.camera.position, shadows=settings["shadows"])
        lighting = Lighting(lighting.lights, **options)
    else:
        lighting = Lighting.from_dict(light_spec)
    return pl, lighting


def _texture(path: str, n: int) -> Any:
    """A mesh's texture image, or an error naming ``meshes[n].texture`` and the file."""
    import pyvista as pv

    from vislight.io.meshfile import _first_reason, vtk_quiet

    error: BaseException | None = None
    with vtk_quiet() as messages:
        try:
            texture = pv.read_texture(path)
        except Exception as exc:  # noqa: BLE001 - every reader failure becomes one error
            error = exc
    if error is None and texture.dimensions[0] * texture.dimensions[1] > 0:
        return texture
    reason = _first_reason(messages) or (f"{type(error).__name__}: {error}" if error else "")
    raise ValueError(
        f"meshes[{n}].texture: cannot read the image {path!r}" + (f": {reason}" if reason else "")
    )


def _colormap(cmap: Any, name: str) -> Any:
    """A scene file's ``cmap``: a name, colours (a smooth map through them) or
    ``{listed = [colours]}`` (one flat colour per band, as ``ListedColormap``)."""
    if isinstance(cmap, dict):
        from matplotlib.colors import ListedColormap

        return ListedColormap(cmap["listed"], name=name)
    if isinstance(cmap, list):
        from matplotlib.colors import LinearSegmentedColormap

        return LinearSegmentedColormap.from_list(name, cmap)
    return cmap


def _place_camera(pl: Any, cam: Mapping[str, Any]) -> None:
    if cam.get("view") is not None:
        pl.camera_position = cam["view"]
        bounds = cam.get("bounds")
        if bounds is not None:
            pl.reset_camera(bounds=bounds)
        else:
            pl.reset_camera()
    else:
        pl.camera.position = tuple(cam["position"])
        pl.camera.focal_point = tuple(cam["focal_point"])
        pl.camera.up = tuple(cam["view_up"])
    if "view_angle" in cam:
        pl.camera.view_angle = cam["view_angle"]
    if cam.get("parallel_projection"):
        pl.camera.parallel_projection = True
        if "parallel_scale" in cam:
            pl.camera.parallel_scale = cam["parallel_scale"]
    if cam.get("azimuth"):
        pl.camera.Azimuth(cam["azimuth"])
    if cam.get("elevation"):
        pl.camera.Elevation(cam["elevation"])
    if cam.get("roll"):
        pl.camera.Roll(cam["roll"])
    if cam.get("zoom", 1.0) != 1.0:
        pl.camera.Zoom(cam["zoom"])
    pl.camera.OrthogonalizeViewUp()
    if cam.get("view") is not None or "view_angle" not in cam:
        pl.renderer.ResetCameraClippingRange()


def render_settings(settings: Mapping[str, Any], meshes: Sequence[Any] | None = None):
    """Render validated settings; returns ``(uint8 image (H, W, 3), info dict)``.

    ``info``: ``backend``, ``reason``, ``rays`` (total traced, 0 for the GPU
    backends), ``stats``.
    """
    from vislight.apps.figure import check_not_empty, render_errors
    from vislight.renderers.dispatch import render

    pl, lighting = build_plotter(settings, meshes)
    try:
        backend = settings["backend"]
        kw: dict[str, Any] = {}
        if backend in ("auto", "raytrace"):
            kw = {"samples": settings["samples"], "max_depth": settings["max_depth"],
                  "seed": settings["seed"]}  # fmt: skip
        names = [Path(m["path"]).name for m in settings["meshes"]]
        with render_errors(f"figure of {', '.join(names)}"):
            res = render(pl, lighting, backend=backend, shadows=None if settings["shadows"]
                         else False, **kw)  # fmt: skip
        img = res.to_uint8(settings["encoding"] if res.backend == "raytrace" else "linear")
        check_not_empty(img, settings["background"], names)
        rays = int(sum(res.stats.get("rays", {}).values())) if res.backend == "raytrace" else 0
        return img, {"backend": res.backend, "reason": res.reason, "rays": rays}
    finally:
        pl.close()


def render_scene(path: str | Path, output: str | Path | None = None) -> dict[str, Any]:
    """Render a scene file (its first figure, for a sweep) to a PNG; returns what was done.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> from vislight.apps.scenefile import render_scene
    >>> d = tempfile.mkdtemp(); pv.Sphere().save(os.path.join(d, "s.vtk"))
    >>> with open(os.path.join(d, "s.toml"), "w") as f:
    ...     _ = f.write('size = [64, 48]\\nbackend = "shader"\\n[[meshes]]\\npath = "s.vtk"\\n')
    >>> render_scene(os.path.join(d, "s.toml"))["backend"]
    'shader'
    """
    import time

    from vislight.io.output import check_output, image_path, write_image

    t0 = time.perf_counter()
    spec = load_scene(path)
    settings = expand_sweep(spec)[0][1]
    img, info = render_settings(settings)
    target = output if output is not None else Path(path).with_suffix(".png")
    out = check_output(image_path(target))
    out = write_image(out, img)
    return {"output": str(out), "size": tuple(settings["size"]),
            "seconds": time.perf_counter() - t0, **info}  # fmt: skip


# --------------------------------------------------------------------------- writing
def dumps_toml(data: Mapping[str, Any]) -> str:
    """TOML text of plain data (tables, arrays of tables, inline values).

    Lists and dicts inside lists are written inline; floats with ``repr`` (exact
    round trip through :mod:`tomllib`); ``None`` values are left out.

    Examples
    --------
    >>> import tomllib
    >>> from vislight.apps.scenefile import dumps_toml
    >>> d = {"size": [64, 48], "lights": [{"kind": "point", "position": [0.0, 0.0, 5.0]}]}
    >>> tomllib.loads(dumps_toml(d)) == d
    True
    """
    lines: list[str] = []
    _table(lines, (), data)
    return "\n".join(lines).strip() + "\n"


def _is_table(v: Any) -> bool:
    return isinstance(v, Mapping)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _table(lines: list[str], path: tuple, data: Mapping[str, Any]) -> None:
    data = {k: v for k, v in data.items() if v is not None}  # TOML has no null: key left out
    for key, value in data.items():
        if not (_is_table(value) or _is_table_array(value)):
            lines.append(f"{_key(key)} = {_value(value)}")
    for key, value in data.items():
        sub = (*path, key)
        if _is_table(value):
            lines.append("")
            lines.append(f"[{'.'.join(_key(k) for k in sub)}]")
            _table(lines, sub, value)
        elif _is_table_array(value):
            for item in value:
                lines.append("")
                lines.append(f"[[{'.'.join(_key(k) for k in sub)}]]")
                _table(lines, sub, item)


def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"TOML: cannot write {v!r}")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, np.generic):
        return _value(v.item())
    raise TypeError(f"TOML: cannot write {type(v).__name__} {v!r}")


def save_scene(
    plotter: Any,
    lighting: Any,
    path: str | Path,
    *,
    backend: str = "auto",
    samples: int = 4,
    max_depth: int = 2,
    size: tuple[int, int] | None = None,
    subplot: tuple[int, int] | None = None,
) -> Path:
    """Write a scene file from a live plot: its meshes, camera, size and ``lighting``.

    Each visible actor's dataset is written beside the scene file (``NAME.mesh0.vtp``,
    ...; the file refers to them by relative path) with its material
    (:func:`vislight.get_material`), scalar colouring (array, colormap, range,
    scalar bar), interpolation, style (surface, wireframe, points; points drawn as
    spheres; point size, line width), edges and texture (``NAME.mesh0.png``). The
    camera is written as position, focal point, view up and view angle. Returns the
    path written.

    A scene file holds one view: a plotter with several subplots is refused unless
    ``subplot=(row, col)`` picks one (its own size is written). What a scene file
    cannot hold is refused with an error naming the actor and the property (lines
    drawn as tubes, text and other 2D actors, a texture without texture coordinates),
    instead of being dropped.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    >>> _ = vl.set_material(pl.add_mesh(pv.Sphere()), vl.Material.preset("jade"))
    >>> p = vl.save_scene(pl, vl.Lighting([vl.PointLight((0, 0, 5))]),
    ...                   os.path.join(tempfile.mkdtemp(), "s.toml"))
    >>> from vislight.apps.scenefile import load_scene
    >>> load_scene(p).settings["meshes"][0]["material"]["name"]
    'jade'
    """
    import matplotlib
    import pyvista as pv

    from vislight.io.output import write_image, write_text, write_with
    from vislight.plots.actors import actor_name, get_casts_shadows, get_material
    from vislight.plots.nonfinite import mapper_input
    from vislight.renderers.lighting import Lighting

    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    if not hasattr(plotter, "renderer"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    renderer = plotter.renderer
    shape = tuple(getattr(plotter, "shape", (1, 1)))
    n_views = len(plotter.renderers)
    if subplot is not None:
        try:
            index = int(plotter.renderers.loc_to_index(tuple(subplot)))
            renderer = plotter.renderers[index]
        except (IndexError, TypeError, ValueError) as exc:
            raise ValueError(f"subplot: {subplot!r} is not a subplot of shape {shape}") from exc
    elif n_views > 1:
        raise ValueError(
            f"plotter: {n_views} subplots (shape {shape}); a scene file holds one view: "
            "save each with subplot=(row, col), one file each"
        )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    props = renderer.GetViewProps()
    props.InitTraversal()
    for _ in range(props.GetNumberOfItems()):
        prop = props.GetNextProp()
        if prop.GetVisibility() and prop.IsA("vtkActor2D") and not prop.IsA("vtkScalarBarActor"):
            raise ValueError(
                f"plotter: a {prop.GetClassName()} (text, a title or another 2D overlay) "
                "cannot be written into a scene file: remove it before saving, or save a "
                "figure (vl.render(...).save) instead"
            )

    def _address(obj: Any) -> str:
        return obj.GetAddressAsString("vtkObjectBase") if obj is not None else ""

    bars = {_address(b.GetLookupTable()) for b in getattr(plotter, "scalar_bars", {}).values()
            if b.GetVisibility()}  # fmt: skip
    meshes = []
    for actor in renderer.GetActors():
        mapper = actor.GetMapper()
        data = mapper_input(mapper)
        if not actor.GetVisibility() or data is None:
            continue
        prop = actor.GetProperty()
        name = actor_name(actor)
        data = pv.wrap(data)
        if data.n_points == 0:
            continue
        if prop.GetRenderLinesAsTubes():
            raise ValueError(
                f"actor {name!r}: lines drawn as tubes (render_lines_as_tubes) cannot be "
                "written into a scene file: turn the lines into tubes (mesh.tube()) first"
            )
        n = len(meshes)
        mesh_path = out.with_name(f"{out.stem}.mesh{n}.vtp")
        surface = data if isinstance(data, pv.PolyData) else data.extract_surface()
        scalars_on = bool(mapper.GetScalarVisibility() and getattr(mapper, "array_name", None))
        if not scalars_on:  # drawn in its colour: the copy has no active scalars to apply
            surface = surface.copy(deep=False)
            surface.point_data.active_scalars_name = None
            surface.cell_data.active_scalars_name = None
        write_with(mesh_path, lambda tmp, s=surface: s.save(str(tmp)))
        entry: dict[str, Any] = {"path": mesh_path.name}
        if scalars_on:
            entry["scalars"] = str(mapper.array_name)
            lut = mapper.GetLookupTable()
            cmap_name = getattr(getattr(lut, "cmap", None), "name", None)
            n_values = int(lut.GetNumberOfTableValues())
            if (
                isinstance(cmap_name, str)
                and cmap_name in matplotlib.colormaps
                and (n_values == 256 and not cmap_name.startswith("from_list"))
            ):
                entry["cmap"] = cmap_name
            else:  # any other map: its table, exactly (a ListedColormap's bands)
                entry["cmap"] = {"listed": [[float(c) for c in lut.GetTableValue(k)[:3]]
                                            for k in range(n_values)]}  # fmt: skip
            entry["clim"] = [float(x) for x in mapper.GetScalarRange()]
            if _address(lut) in bars:
                entry["scalar_bar"] = True
        style = {0: "points", 1: "wireframe", 2: "surface"}[prop.GetRepresentation()]
        if style != "surface":
            entry["style"] = style
        if style == "points" or prop.GetRenderPointsAsSpheres():
            entry["point_size"] = float(prop.GetPointSize())
            if prop.GetRenderPointsAsSpheres():
                entry["points_as_spheres"] = True
        if style == "wireframe" or surface.n_lines:
            entry["line_width"] = float(prop.GetLineWidth())
        if prop.GetEdgeVisibility():
            entry["show_edges"] = True
            entry["edge_color"] = [float(c) for c in prop.GetEdgeColor()]
        texture = actor.GetTexture()
        if texture is not None:
            if surface.active_texture_coordinates is None:
                raise ValueError(
                    f"actor {name!r}: a texture, but its dataset has no texture "
                    "coordinates to write"
                )
            image = pv.Texture(texture).to_array()
            tex_path = out.with_name(f"{out.stem}.mesh{n}.png")
            write_image(tex_path, np.ascontiguousarray(image[::-1]))  # row 0 at the top
            entry["texture"] = tex_path.name
        interp = prop.GetInterpolationAsString().lower()
        entry["interpolation"] = interp if interp in ("flat", "gouraud", "phong") else "phong"
        entry["opacity"] = float(prop.GetOpacity())
        entry["material"] = get_material(actor).to_dict()
        if not get_casts_shadows(actor):
            entry["casts_shadows"] = False
        meshes.append(entry)
    if not meshes:
        raise ValueError("plotter: no visible mesh to save")
    cam = renderer.GetActiveCamera()
    if size is not None:
        w, h = size
    else:
        vp = renderer.GetViewport()
        ww, wh = (int(v) for v in plotter.window_size)
        w, h = round(ww * (vp[2] - vp[0])), round(wh * (vp[3] - vp[1]))
    if renderer.GetGradientBackground():
        raise ValueError(
            "plotter: a gradient background (set_background(..., top=...)) cannot be written "
            "into a scene file, which holds one background colour"
        )
    bg = [float(x) for x in renderer.GetBackground()]
    camera = {
        "position": [float(x) for x in cam.GetPosition()],
        "focal_point": [float(x) for x in cam.GetFocalPoint()],
        "view_up": [float(x) for x in cam.GetViewUp()],
        "view_angle": float(cam.GetViewAngle()),
    }
    if cam.GetParallelProjection():
        camera["parallel_projection"] = True
        camera["parallel_scale"] = float(cam.GetParallelScale())
    ld = lighting.to_dict()
    doc = {
        "version": VERSION,
        "size": [int(w), int(h)],
        "backend": backend,
        "samples": int(samples),
        "max_depth": int(max_depth),
        "background": bg,
        "camera": camera,
        "lighting": {k: v for k, v in ld.items() if k != "lights"},
        "lights": ld["lights"],
        "meshes": meshes,
    }
    text = "# vislight scene file (docs/batch.md)\n" + dumps_toml(doc)
    write_text(out, text)
    return out
