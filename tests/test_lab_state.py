"""The lab's state: URL parameters -> Lighting and back; bad values named, never raised."""

from __future__ import annotations

import re

import numpy as np
import pytest

import vislight as vl
from vislight.apps.lab.state import PARAMETERS, LabError, LabState, parse_query


def test_issue_example_opens_phong_at_alpha_4():
    state = LabState.from_query("?model=phong&shininess=4")
    lighting, material = state.lighting(), state.material()
    assert lighting.model == "phong"
    assert material.shininess == 4.0
    assert state.to_query() == "shininess=4"  # phong is the default: not written


def test_defaults_give_an_empty_query_and_a_lit_scene():
    state = LabState()
    assert state.to_query() == ""
    kinds = [light.kind for light in state.lighting().lights]
    assert kinds == ["ambient", "point"]


def test_every_parameter_round_trips_through_the_url():
    changed = dict(
        mesh="torus", resolution=20, backend="vtk", model="blinn-phong", k=2.5,
        interpolation="gouraud", two_sided=False, global_ambient=(0.2, 0.1, 0.05),
        preset="none", ambient=(0.2, 0.2, 0.1), diffuse=(0.5, 0.25, 0.125),
        specular=(0.9, 0.8, 0.7), shininess=7.5, light="spot", position=(1, 2, 3),
        direction=(0, 0, -1), light_ambient=(0.1, 0, 0), light_diffuse=(1, 0.5, 0.25),
        light_specular=(0.5, 0.5, 1), intensity=1.5, attenuation=(1, 0.25, 0.125),
        cutoff=25, exponent=8, light2="point", position2=(-1, -2, 3), intensity2=0.5,
        attenuation2=(0, 0, 1), shadows=True, compare="model", against="phong",
        size="1024x768",
    )  # fmt: skip
    state = LabState(**changed)
    query = state.to_query()
    back = LabState.from_query(query)
    assert back == state
    for name, value in changed.items():
        assert (
            np.allclose(back[name], value) if not isinstance(value, str) else (back[name] == value)
        ), name
    # every name of the table appears in a query where it differs from its default
    written = {pair.split("=")[0] for pair in query.split("&")}
    assert written >= set(changed) - {"preset"}


def test_query_names_are_the_models_own():
    names = {p.name for p in PARAMETERS}
    for name in ("model", "shininess", "interpolation", "light", "cutoff", "exponent",
                 "attenuation", "position", "direction", "intensity", "global_ambient",
                 "k", "mesh", "resolution", "backend", "compare"):  # fmt: skip
        assert name in names


def test_lighting_and_material_are_what_the_parameters_say():
    state = LabState.from_query(
        "light=spot&position=0,0,5&direction=0,0,-2&cutoff=20&exponent=4&attenuation=1,0,0.5"
        "&light_diffuse=1,0.5,0&intensity=2&global_ambient=0.3&model=blinn-phong&k=2"
        "&interpolation=flat&diffuse=ff8000"
    )
    lighting = state.lighting()
    ambient, spot = lighting.lights
    assert isinstance(spot, vl.SpotLight)
    assert spot.cutoff == 20 and spot.exponent == 4
    assert spot.attenuation == (1.0, 0.0, 0.5)
    assert np.allclose(spot.direction, (0, 0, -1))
    assert np.allclose(spot.matrix[1], (2, 1, 0))  # intensity times the diffuse row
    assert np.allclose(ambient.matrix[0], 0.3)
    assert (lighting.model, lighting.blinn_scale, lighting.interpolation) == (
        "blinn-phong", 2.0, "flat"
    )  # fmt: skip
    assert np.allclose(state.material().diffuse, (1.0, 128 / 255, 0.0))
    # the reference evaluates the same model the parameters describe
    p, n, eye = [[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], (0.0, 0.0, 5.0)
    got = vl.shade(p, n, eye, lighting.lights, state.material(), model="blinn-phong",
                   blinn_scale=2.0)  # fmt: skip
    assert got[0, 0] > got[0, 2]  # an orange light on an orange surface


def test_from_lighting_and_back():
    lighting = vl.Lighting(
        [vl.AmbientLight(0.05), vl.AmbientLight(0.1),
         vl.DistantLight((0, 1, -1), color=(1, 0.9, 0.8), intensity=0.7),
         vl.SpotLight((1, 2, 3), (0, 0, -1), cutoff=15, exponent=3, attenuation=(0, 1, 0))],
        model="blinn-phong", blinn_scale=3, interpolation="gouraud",
    )  # fmt: skip
    material = vl.Material.preset("jade")
    state = LabState.from_lighting(lighting, material, mesh="plane")
    back = state.lighting()
    for got, want in zip(back.lights[1:], lighting.lights[2:], strict=True):
        assert type(got) is type(want)
        assert np.allclose(got.matrix, want.matrix)
        assert np.allclose(got.direction, want.direction)
    assert back.lights[2].cutoff == 15 and back.lights[2].attenuation == (0.0, 1.0, 0.0)
    assert np.allclose(back.lights[0].matrix[0], 0.15)
    assert (back.model, back.blinn_scale, back.interpolation) == ("blinn-phong", 3, "gouraud")
    assert np.allclose(state.material().matrix, material.matrix)
    assert state["mesh"] == "plane"
    assert LabState.from_query(state.to_query()) == state
    with pytest.raises(LabError, match="at most 2"):
        LabState.from_lighting(vl.Lighting([vl.PointLight()] * 3))


def test_preset_is_the_base_the_other_parameters_depart_from():
    state = LabState.from_query("preset=gold&shininess=4")
    gold = vl.Material.preset("gold")
    assert np.allclose(state.material().diffuse, gold.diffuse)
    assert state.material().shininess == 4.0
    assert state.to_query() == "preset=gold&shininess=4"
    # choosing another preset resets the rows and shininess to it
    silver = state.replace(preset="silver")
    assert silver.material().shininess == vl.Material.preset("silver").shininess
    assert silver.to_query() == "preset=silver"


def test_page_keys_round_trip():
    state = LabState(light="spot", position=(1, 2, 3), light_diffuse=(0.5, 0.25, 1))
    ui = state.to_ui()
    assert ui["position_x"] == 1 and ui["position_z"] == 3
    assert ui["light_diffuse_b"] == 1 and ui["attenuation_a"] == 1
    assert LabState.from_ui(ui) == state
    ui["shininess"] = 5
    assert LabState.from_ui(ui)["shininess"] == 5.0


def test_side_by_side_variant_changes_only_the_chosen_choice():
    state = LabState(compare="interpolation", shininess=10)
    right = state.variant()
    assert right["interpolation"] == "gouraud" and right["shininess"] == 10
    assert state.replace(compare="model").variant()["model"] == "blinn-phong"
    assert state.replace(compare="backend").variant()["backend"] == "vtk"
    res = state.replace(compare="resolution", resolution=64).variant()
    assert res["resolution"] == 16
    assert state.replace(compare="model", against="phong").variant()["model"] == "phong"
    assert LabState().variant() is None


@pytest.mark.parametrize(
    ("query", "named"),
    [
        ("shininess=-1", "shininess must be >= 0, got '-1'"),
        ("shininess=lots", "shininess must be a number, got 'lots'"),
        ("shininess=nan", "shininess must be finite, got 'nan'"),
        ("model=cook-torrance", "model must be one of phong, blinn-phong, got 'cook-torrance'"),
        ("interpolation=smooth", "interpolation must be one of flat, gouraud, phong"),
        ("light=laser", "light must be one of point, spot, distant, got 'laser'"),
        ("cutoff=100", "cutoff must be <= 90, got '100'"),
        ("cutoff=0", "cutoff must be > 0, got '0'"),
        ("exponent=-2", "exponent must be >= 0"),
        ("attenuation=0,0,0", "attenuation (a, b, c) must not be all zero, got '0,0,0'"),
        ("attenuation=1,-1,0", "attenuation must be >= 0"),
        ("position=1,2", "position must be three numbers x,y,z, got '1,2'"),
        ("direction=0,0,0", "direction must be a non-zero direction"),
        ("diffuse=1.5", "diffuse must be <= 1, got '1.5'"),
        ("diffuse=zz", "diffuse must be a number, got 'zz'"),
        ("resolution=2.5", "resolution must be a whole number, got '2.5'"),
        ("resolution=2", "resolution must be >= 3, got '2'"),
        ("k=0", "k must be > 0, got '0'"),
        ("two_sided=maybe", "two_sided must be 1 or 0"),
        ("preset=unobtainium", "preset must be one of none, black_plastic"),
        ("colour=red", "unknown parameter colour=red"),
        ("size=huge", "size must be fit or WIDTHxHEIGHT"),
        ("size=10x10", "size must be within 64..4096"),
        ("model=phong&model=blinn-phong", "model is given twice"),
        ("compare=model&against=flat", "against must be auto or one of phong, blinn-phong"),
    ],
)
def test_bad_values_are_named_and_the_rest_is_kept(query, named):
    state, problems = parse_query(query + "&mesh=torus")
    assert len(problems) == 1 and named in problems[0], problems
    assert state["mesh"] == "torus"  # the good parameter survives
    with pytest.raises(LabError, match=re.escape(named.split(",")[0])):
        LabState.from_query(query)


def test_trame_s_own_url_parameters_are_ignored():
    state, problems = parse_query("ui=main&reconnect=auto&shininess=8")
    assert problems == [] and state["shininess"] == 8.0


def test_many_bad_values_are_all_listed():
    state, problems = parse_query("shininess=x&cutoff=-3&light=laser&model=phong")
    assert len(problems) == 3
    assert state == LabState(model="phong")


def test_never_raises_on_garbage():
    rng = np.random.default_rng(1)
    names = [p.name for p in PARAMETERS]
    junk = ["", "nan", "inf", "-1e309", "1,2,3,4", "%00", "[]", "'", "0x10", "1e400", " "]
    for _ in range(300):
        pairs = [f"{rng.choice(names)}={rng.choice(junk)}" for _ in range(rng.integers(1, 5))]
        state, problems = parse_query("&".join(pairs))
        assert isinstance(state, LabState)
        assert all(isinstance(p, str) and p for p in problems)
        state.lighting()  # whatever survived builds a valid lighting
    assert parse_query(42)[1] == ["query must be a string or a mapping, got 42"]


def test_page_values_are_validated_too():
    ui = LabState().to_ui()
    ui["cutoff"] = 120
    with pytest.raises(LabError, match="cutoff must be <= 90, got 120"):
        LabState.from_ui(ui)
    with pytest.raises(LabError, match="unknown parameter"):
        LabState(colour="red")


def test_docs_table_is_the_parameter_table():
    from pathlib import Path

    from vislight.apps.lab.state import parameter_table

    doc = (Path(__file__).resolve().parents[1] / "docs" / "lab.md").read_text()
    begin, end = "<!-- parameter table: begin -->\n", "<!-- parameter table: end -->"
    table = doc[doc.index(begin) + len(begin) : doc.index(end)]
    assert table == parameter_table(), "docs/lab.md's table is stale: paste parameter_table()"
