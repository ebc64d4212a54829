"""Embree through its C API (vislight.rays.rtc): scenes and packet queries."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from vislight.rays import rtc


def _sphere_and_floor():
    a = pv.Sphere(theta_resolution=40, phi_resolution=30).triangulate()
    b = pv.Plane(center=(0, 0, -0.6), i_size=3, j_size=3).triangulate()
    pts = np.concatenate([a.points, b.points]).astype(np.float64)
    tris = np.concatenate(
        [a.faces.reshape(-1, 4)[:, 1:], b.faces.reshape(-1, 4)[:, 1:] + a.n_points]
    )
    return pts, tris


def _rays(n=5000, seed=1):
    rng = np.random.default_rng(seed)
    o = (rng.normal(size=(n, 3)) * 0.2 + [0, 0, 3]).astype(np.float32)
    d = rng.normal(size=(n, 3)) * 0.4 + [0, 0, -1]
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    return o, d


def test_hits_are_bit_identical_to_embreex_triangle_mesh():
    """The C-API scene (robust, like embreex's) and the compiled queries on every core hit
    exactly what embreex's public TriangleMesh and run() hit (same float32 buffers, same
    Embree)."""
    from embreex import mesh_construction, rtcore_scene

    pts, tris = _sphere_and_floor()
    ours = rtc.RtcScene()
    ours.add_triangles(pts, tris)
    ours.commit()
    ref = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(ref, pts.astype(np.float32), tris.astype(np.int32))
    o, d = _rays()
    t = np.full(o.shape[0], np.inf, np.float32)
    a = rtc.nearest(ours, o, d, t)
    b = ref.run(o, d, output=1)
    hit = np.asarray(b["primID"]) >= 0
    assert 0.3 < hit.mean() < 1.0
    np.testing.assert_array_equal(a.prim, np.where(hit, b["primID"], -1))
    for ours_k, key in ((a.u, "u"), (a.v, "v"), (a.tfar, "tfar")):
        np.testing.assert_array_equal(ours_k[hit], np.asarray(b[key])[hit])
    assert np.isinf(a.tfar[~hit]).all()
    # coherent traversal is a hint: the same hits (one ray at a time)
    c = rtc.nearest(ours, o, d, t, coherent=True)
    np.testing.assert_array_equal(c.prim, a.prim)
    lengths = np.where(hit, a.tfar * 0.999, 10.0).astype(np.float32)
    occ = rtc.occluded(ours, o, d, lengths)
    ref_occ = np.asarray(ref.run(o, d, dists=lengths, query="OCCLUDED")) == 0
    np.testing.assert_array_equal(occ, ref_occ)
    assert not occ[hit].any() and not occ[~hit].any()  # short of every hit: nothing
    full = rtc.occluded(ours, o, d, np.full(o.shape[0], 10.0, np.float32))
    np.testing.assert_array_equal(full, hit)


def test_global_element_index_and_primitives():
    """Spheres after triangles: a hit's prim is geom_base[geomID] + Embree's primID."""
    scene = rtc.RtcScene()
    scene.add_triangles(np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    scene.add_points(rtc.SPHERE_POINT, np.array([[5, 0, 0, 0.5], [8, 0, 0, 0.5]]))
    scene.commit()
    o = np.array([[0, 0, 2], [5, 0, 2], [8, 0, 2], [20, 0, 2]], np.float32)
    d = np.tile(np.array([[0, 0, -1]], np.float32), (4, 1))
    hits = rtc.nearest(scene, o, d, np.inf, geom_base=np.array([0, 1]))
    assert hits.prim.tolist() == [0, 1, 2, -1]
    assert hits.geom.tolist() == [0, 1, 1, -1]
    np.testing.assert_allclose(hits.tfar[:3], [2.0, 1.5, 1.5], rtol=1e-6)


def test_empty_batches_and_misuse():
    scene = rtc.RtcScene()
    scene.add_triangles(np.zeros((3, 3)), np.array([[0, 1, 2]]))
    with pytest.raises(RuntimeError, match="commit"):
        rtc.nearest(scene, np.zeros((1, 3)), np.ones((1, 3)), np.inf)
    scene.commit()
    with pytest.raises(RuntimeError, match="after commit"):
        scene.add_triangles(np.zeros((3, 3)), np.array([[0, 1, 2]]))
    assert rtc.nearest(scene, np.zeros((0, 3)), np.zeros((0, 3)), np.inf).prim.shape == (0,)
    assert rtc.occluded(scene, np.zeros((0, 3)), np.zeros((0, 3)), 1.0).shape == (0,)
    with pytest.raises(ValueError, match="directions"):
        rtc.occluded(scene, np.zeros((2, 3)), np.zeros((3, 3)), 1.0)


def test_blocks_cover_every_ray_in_odd_batch_sizes():
    """Batches that are not a multiple of the threads' blocks lose no ray."""
    pts, tris = _sphere_and_floor()
    scene = rtc.RtcScene()
    scene.add_triangles(pts, tris)
    scene.commit()
    o, d = _rays(40_000, seed=3)
    whole = rtc.nearest(scene, o, d, np.inf)
    for n in (1, 1023, 1025, 16 * 1024 + 1, 39_999):
        part = rtc.nearest(scene, o[:n], d[:n], np.inf)
        np.testing.assert_array_equal(part.prim, whole.prim[:n])
