"""vislight.renderers.glsl: the generated source follows the structure, never the values.

Moving a light, recolouring it or the material, changing intensities, attenuation
coefficients (not whether there is attenuation), cone angles or shininess changes uniform
values only: the spec and the source stay identical (so nothing recompiles). Adding a
light kind, attenuation, a specular row, another model, interpolation or two-sidedness
changes the structure; and each uniform the source reads has a value.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.renderers import glsl

BASE = [
    vl.AmbientLight(0.2),
    vl.PointLight((1, 2, 3), attenuation=(1.0, 0.1, 0.0), shadows=False),
    vl.SpotLight((0, 0, 5), (0, 0, -1), cutoff=30, exponent=4, shadows=False),
    vl.DistantLight((1, -1, -1), shadows=False),
]
MATERIAL = vl.Material(color=(0.8, 0.3, 0.2), shininess=20)


def _spec(lights=BASE, material=MATERIAL, **kw):
    return glsl.spec_for(vl.Lighting(lights, **kw), material)


@pytest.mark.parametrize(
    "values",
    [
        # the same structure, other values
        [
            vl.AmbientLight((0.1, 0.2, 0.3), intensity=0.7),
            vl.PointLight(
                (-4, 0, 1), attenuation=(0.2, 0.5, 0.0), color=(1.0, 0.0, 0.0), shadows=False
            ),
            vl.SpotLight(
                (3, 3, 3), (0, -1, -1), cutoff=60, exponent=1, intensity=3, shadows=False
            ),
            vl.DistantLight((0, 0, -1), color=(0.2, 0.9, 0.4), shadows=False),
        ],
    ],
)
def test_values_change_uniforms_not_the_source(values):
    a, b = _spec(), _spec(values, vl.Material(color=(0.1, 0.9, 0.5), shininess=3))
    assert a == b
    assert glsl.source(a) == glsl.source(b)
    assert glsl.uniform_types(a) == glsl.uniform_types(b)
    la = glsl.light_values(vl.Lighting(BASE), a)
    lb = glsl.light_values(vl.Lighting(values), b)
    assert la.keys() == lb.keys()
    assert any(not np.allclose(la[k], lb[k]) for k in la)


@pytest.mark.parametrize(
    ("lights", "material", "options", "what"),
    [
        (BASE[:2], MATERIAL, {}, "a light kind less"),
        ([*BASE, vl.PointLight((0, 1, 1), shadows=False)], MATERIAL, {}, "a light more"),
        (
            [BASE[0], vl.PointLight((1, 2, 3), shadows=False), *BASE[2:]],
            MATERIAL,
            {},
            "attenuation",
        ),
        (BASE, vl.Material(color=(0.8, 0.3, 0.2), specular=0.0), {}, "no specular row"),
        (BASE, MATERIAL, {"model": "blinn-phong"}, "model"),
        (BASE, MATERIAL, {"interpolation": "gouraud"}, "interpolation"),
        (BASE, MATERIAL, {"two_sided": False}, "two-sidedness"),
    ],
)
def test_structure_changes_the_source(lights, material, options, what):
    a, b = _spec(), _spec(lights, material, **options)
    assert a != b, what
    assert glsl.source(a) != glsl.source(b), what


def test_source_holds_code_only_for_what_the_scene_has():
    only_point = glsl.source(_spec([vl.PointLight((0, 0, 3), shadows=False)]))
    assert "vl_cos0" not in only_point and "vl_att0" not in only_point  # no cone, no f_att
    with_spot = glsl.source(_spec([vl.SpotLight((0, 0, 3), (0, 0, -1), shadows=False)]))
    assert "vl_cos0" in with_spot and "vl_exp0" in with_spot


def test_every_uniform_the_source_reads_is_declared_and_fed():
    lighting = vl.Lighting(BASE)
    spec = glsl.spec_for(lighting, MATERIAL)
    types = glsl.uniform_types(spec)
    code = "\n".join(glsl.replacements(spec).values())
    used = set(re.findall(r"\bvl_[A-Za-z]+\d*\b", code)) & set(types)
    assert used == set(types)  # nothing declared that the code never reads
    cam = pv.Camera()
    cam.position, cam.focal_point = (0, 0, 10), (0, 0, 0)
    fed = {
        **glsl.light_values(lighting, spec),
        **glsl.view_geometry(lighting, spec, cam),
        **glsl.material_values(lighting, MATERIAL, spec),
    }
    missing = [name for name in types if name not in fed and not name.startswith("vl_vis")]
    assert not missing, missing


def test_general_spec_has_one_general_slot_per_light():
    spec = glsl.general_spec(_spec())
    assert [s.kind for s in spec.lights] == ["general"] * 3
    assert all(s.attenuated and s.specular for s in spec.lights)
    assert glsl.source(spec) != glsl.source(_spec())


def test_bad_input_is_a_clear_error():
    with pytest.raises(TypeError, match="lighting"):
        glsl.spec_for(object())
    with pytest.raises(TypeError, match="material"):
        glsl.spec_for(vl.Lighting(BASE), material="gold")
