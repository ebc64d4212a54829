"""Light and material types: matrices, colour parsing, immutability, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import pyvista as pv

import vislight as vl


def test_light_matrix_rows_and_color_keyword():
    light = vl.PointLight((0, 0, 1), color=(0.5, 0.25, 1.0), intensity=2.0)
    assert light.matrix.tolist() == [[0, 0, 0], [1.0, 0.5, 2.0], [1.0, 0.5, 2.0]]
    # Explicit rows override color=.
    light = vl.PointLight((0, 0, 1), color="red", specular=(0.0, 0.0, 1.0), ambient=0.1)
    assert light.matrix.tolist() == [[0.1, 0.1, 0.1], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]


@pytest.mark.parametrize(
    ("color", "expect"),
    [("white", (1, 1, 1)), ("#ff0000", (1, 0, 0)), ((0.2, 0.4, 0.6), (0.2, 0.4, 0.6)),
     ((255, 0, 0), (1, 0, 0)), (0.5, (0.5, 0.5, 0.5)), ((3.0, 3.0, 3.0), (3, 3, 3)),
     (pv.Color("blue"), (0, 0, 1))],
)  # fmt: skip
def test_colours_accept_what_pyvista_accepts(color, expect):
    assert vl.DistantLight(color=color).diffuse == pytest.approx(expect)


def test_integer_unit_colour_is_ambiguous():
    with pytest.raises(ValueError, match=r"color.*ambiguous"):
        vl.PointLight(color=(1, 1, 1))


def test_lights_are_immutable_and_replaceable():
    light = vl.SpotLight((0, 0, 5), (0, 0, -1), cutoff=20)
    with pytest.raises(dataclasses.FrozenInstanceError):
        light.cutoff = 30
    with pytest.raises(ValueError):
        light.position[0] = 1.0  # read-only array
    moved = light.replace(position=(1, 2, 3))
    assert moved.position.tolist() == [1, 2, 3] and moved.cutoff == 20
    assert light.replace() == light
    assert light != moved


def test_kinds_and_defaults():
    lights = (vl.AmbientLight(), vl.PointLight(), vl.SpotLight(), vl.DistantLight())
    assert [x.kind for x in lights] == ["ambient", "point", "spot", "distant"]
    assert vl.PointLight().attenuation == (1.0, 0.0, 0.0)
    assert not vl.PointLight().is_attenuated
    assert vl.PointLight(attenuation=(0, 0, 1)).is_attenuated
    assert vl.SpotLight(direction=(0, 0, -3)).direction.tolist() == [0, 0, -1]


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: vl.PointLight((0, np.nan, 0)), r"PointLight\.position.*finite"),
        (lambda: vl.PointLight((0, 0)), r"PointLight\.position.*3 components"),
        (lambda: vl.PointLight(color=(1.0, np.inf, 1.0)), r"PointLight\.color"),
        (lambda: vl.PointLight(color=(-0.1, 0.0, 0.0)), r"PointLight\.color.*>= 0"),
        (lambda: vl.PointLight(color="not-a-colour"), r"PointLight\.color.*unknown"),
        (lambda: vl.PointLight(intensity=-1.0), r"PointLight\.intensity"),
        (lambda: vl.PointLight(intensity=float("nan")), r"PointLight\.intensity"),
        (lambda: vl.PointLight(attenuation=(1, -1, 0)), r"attenuation.*>= 0"),
        (lambda: vl.PointLight(attenuation=(0, 0, 0)), r"attenuation.*all zero"),
        (lambda: vl.PointLight(attenuation=(1, 0)), r"attenuation.*3 components"),
        (lambda: vl.DistantLight((0, 0, 0)), r"DistantLight\.direction.*non-zero"),
        (lambda: vl.SpotLight(direction=(0, 0, 0)), r"SpotLight\.direction.*non-zero"),
        (lambda: vl.SpotLight(cutoff=0.0), r"SpotLight\.cutoff.*> 0"),
        (lambda: vl.SpotLight(cutoff=91.0), r"SpotLight\.cutoff.*\(0, 90\]"),
        (lambda: vl.SpotLight(exponent=-1.0), r"SpotLight\.exponent"),
        (lambda: vl.SpotLight(attenuation=(0, 0, 0)), r"SpotLight\.attenuation"),
        (lambda: vl.PointLight(shadows="yes"), r"shadows"),
        (lambda: vl.AmbientLight("nope"), r"AmbientLight\.ambient.*unknown"),
        (lambda: vl.PointLight(position="origin"), r"PointLight\.position"),
    ],
)
def test_light_bad_input(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_material_matrix_and_coefficients():
    m = vl.Material(ambient=0.2, diffuse=0.5, specular=0.4, shininess=8, color=(1.0, 0.5, 0.0))
    assert m.matrix == pytest.approx(np.array([[0.2, 0.1, 0], [0.5, 0.25, 0], [0.4, 0.4, 0.4]]))
    assert (m.ambient_coefficient, m.diffuse_coefficient) == (0.2, 0.5)
    m2 = vl.Material.from_matrix(m.matrix, 8)
    assert m2 == m
    assert vl.Material().matrix.shape == (3, 3)


def test_presets_are_published_values():
    gold = vl.Material.preset("gold")
    assert gold.diffuse == pytest.approx([0.75164, 0.60648, 0.22648])
    assert gold.shininess == pytest.approx(51.2)
    assert set(vl.PRESETS) >= {"gold", "silver", "jade", "ruby", "chrome", "pearl", "brass"}
    with pytest.raises(ValueError, match="unknown name 'unobtainium'"):
        vl.Material.preset("unobtainium")


def test_property_round_trip_keeps_coefficients():
    m = vl.Material(ambient=0.3, diffuse=0.6, specular=0.2, shininess=15, color="tomato")
    prop = m.to_property(pv.Property())
    assert prop.GetAmbient() == pytest.approx(0.3)
    assert prop.GetDiffuse() == pytest.approx(0.6)
    back = vl.Material.from_property(prop)
    assert back.matrix == pytest.approx(m.matrix)
    assert back.shininess == 15
    assert back.diffuse_coefficient == pytest.approx(0.6)


def test_material_from_pyvista_add_mesh_keywords():
    pl = pv.Plotter(off_screen=True)
    actor = pl.add_mesh(pv.Sphere(), color=(0.2, 0.4, 0.8), ambient=0.25, diffuse=0.5,
                        specular=0.75, specular_power=42)  # fmt: skip
    m = vl.get_material(actor)
    assert m.ambient == pytest.approx([0.05, 0.1, 0.2])
    assert m.diffuse == pytest.approx([0.1, 0.2, 0.4])
    assert m.shininess == 42
    vl.set_material(actor, vl.Material.preset("ruby"))
    assert vl.get_material(actor).name == "ruby"
    assert actor.prop.specular_power == pytest.approx(76.8)
    vl.clear_material(actor)
    assert vl.get_material(actor).name is None
    pl.close()


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: vl.Material(ambient=1.5), r"Material\.ambient.*<= 1"),
        (lambda: vl.Material(diffuse=(0.5, 1.2, 0.0)), r"Material\.diffuse.*\[0, 1\]"),
        (lambda: vl.Material(specular=-0.1), r"Material\.specular"),
        (lambda: vl.Material(shininess=-1), r"Material\.shininess.*>= 0"),
        (lambda: vl.Material(shininess=np.nan), r"Material\.shininess.*finite"),
        (lambda: vl.Material(color=(1.0, 0.5)), r"Material\.color.*3 components"),
        (lambda: vl.Material(opacity=1.5), r"Material\.opacity"),
        (lambda: vl.Material(ior=0.0), r"Material\.ior.*> 0"),
        (lambda: vl.Material(reflectivity=0.6, transmission=0.5), r"reflectivity.*<= 1"),
        (lambda: vl.Material.from_matrix(np.eye(2)), r"Material\.matrix.*shape"),
        (lambda: vl.Material.from_matrix(2 * np.eye(3)), r"Material\.matrix.*\[0, 1\]"),
        (lambda: vl.Material.from_property("prop"), r"vtkProperty"),
        (lambda: vl.set_material("actor", vl.Material()), r"actor"),
    ],
)
def test_material_bad_input(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_face_normals_ccw_and_degenerate():
    pts = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    n = vl.face_normals(pts, [[0, 1, 2], [0, 2, 1], [0, 1, 3]])
    assert n.tolist() == [[0, 0, 1], [0, 0, -1], [0, 0, 0]]
    with pytest.raises(ValueError, match="triangles index"):
        vl.face_normals(pts, [[0, 1, 9]])
    with pytest.raises(ValueError, match="points"):
        vl.face_normals([[0, 0, np.nan]], [[0, 0, 0]])


def test_normal_matrix_rules():
    M = np.diag([2.0, 1.0, 0.5, 1.0])
    N = vl.normal_matrix(M)
    expect = np.linalg.inv(M[:3, :3]).T
    assert (N / np.linalg.norm(N)) == pytest.approx(expect / np.linalg.norm(expect))
    # A mirror (det < 0) keeps the orientation of (M^-1)^T.
    mirror = np.diag([-1.0, 1.0, 1.0])
    assert vl.normal_matrix(mirror) == pytest.approx(np.linalg.inv(mirror).T)
    # Singular: defined, finite, maps normals onto the flattened axis.
    flat = vl.transform_normals(np.diag([1.0, 1.0, 0.0]), [[0.3, 0.4, 0.5]])
    assert flat.tolist() == [[0.0, 0.0, 1.0]]
    with pytest.raises(ValueError, match=r"M must have shape"):
        vl.normal_matrix(np.eye(2))
    with pytest.raises(ValueError, match=r"M must be finite"):
        vl.normal_matrix(np.full((3, 3), np.inf))


def test_normal_matrix_fixes_non_uniform_scale():
    # The course's example: under non-uniform scale, M n is wrong and (M^-1)^T n is right.
    M = np.diag([3.0, 1.0, 1.0])
    tangent = np.array([1.0, -1.0, 0.0])  # lies in the surface x + y = 0 ...
    normal = np.array([1.0, 1.0, 0.0])  # ... whose normal is this
    wrong = M @ normal
    right = vl.normal_matrix(M) @ normal
    t2 = M @ tangent
    assert abs(np.dot(wrong, t2)) > 1.0
    assert np.dot(right, t2) == pytest.approx(0.0)
