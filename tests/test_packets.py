"""Embree's ray packets from numba kernels: the same hits as the same rays one by one.

``rtcIntersect4/8/16`` and ``rtcOccluded4/8/16`` (:mod:`vislight.rays._rtc_jit`) against
``rtcIntersect1`` / ``rtcOccluded1`` (:func:`vislight.rays.rtc.nearest`,
:func:`~vislight.rays.rtc.occluded`): primitive, geometry and, on every hit, ``t``,
``u``, ``v`` as float32 bits; the occlusion flags; lanes left invalid untouched.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from numba import njit

from vislight.rays import abi, rtc

WIDTHS = abi.PACKET_WIDTHS


def _mesh_scene(shadowless_floor: bool = False):
    sphere = pv.Sphere(radius=1.0, theta_resolution=40, phi_resolution=40).triangulate()
    floor = pv.Plane(center=(0, 0, -1.2), i_size=6, j_size=6, i_resolution=3, j_resolution=3)
    floor = floor.triangulate()
    scene = rtc.RtcScene()
    for mesh, casts in ((sphere, True), (floor, not shadowless_floor)):
        scene.add_triangles(np.asarray(mesh.points, np.float32),
                            mesh.faces.reshape(-1, 4)[:, 1:].astype(np.uint32),
                            casts_shadows=casts)  # fmt: skip
    scene.commit()
    n_sphere = sphere.n_cells
    return scene, np.array([0, n_sphere], np.int64)


def _camera(n_side: int = 48):
    """Rays from one eye through a grid of pixels (some miss everything), packets of
    neighbouring pixels next to each other."""
    ys, xs = np.meshgrid(np.linspace(-0.6, 0.6, n_side), np.linspace(-0.8, 0.8, n_side),
                         indexing="ij")  # fmt: skip
    d = np.stack([xs.ravel(), ys.ravel(), -np.ones(xs.size)], axis=1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.tile([0.1, -0.2, 3.5], (d.shape[0], 1))
    return o.astype(np.float32), d.astype(np.float32)


def _packets(scene, o, d, t, any_hit, width, lanes, base, coherent=True, exact=True):
    n = o.shape[0]
    out = (
        np.full(n, -7, np.int64), np.full(n, -7, np.int32), np.full(n, 7, np.float32),
        np.full(n, 7, np.float32), np.full(n, 7, np.float32), np.zeros(n, np.bool_),
    )  # fmt: skip
    args = rtc.query_arguments(coherent and not any_hit)
    rtc._cast_packets(scene.handle, args, o, d, t, any_hit, width, lanes, exact, base, *out)
    return out


def _bits(x):
    return np.asarray(x, np.float32).view(np.uint32)


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("fraction", [1.0, 0.6, 0.1])
def test_packet_hits_are_the_single_ray_hits(width, fraction):
    scene, base = _mesh_scene()
    o, d = _camera()
    n = o.shape[0]
    t = np.full(n, np.inf, np.float32)
    lanes = np.random.default_rng(width).random(n) < fraction
    lanes[: 2 * width] = False  # whole packets without a valid lane, too
    ref = rtc.nearest(scene, o, d, t, geom_base=base, coherent=True)
    prim, geom, u, v, tf, _ = _packets(scene, o, d, t, False, width, lanes, base)
    assert (ref.prim < 0).any() and (ref.prim >= 0).any() and (ref.geom == 1).any()
    np.testing.assert_array_equal(prim[lanes], ref.prim[lanes])
    np.testing.assert_array_equal(geom[lanes], ref.geom[lanes])
    hit = lanes & (ref.prim >= 0)
    for got, want in ((tf, ref.tfar), (u, ref.u), (v, ref.v)):
        np.testing.assert_array_equal(_bits(got[hit]), _bits(want[hit]))
    # lanes left invalid: nothing written
    assert (prim[~lanes] == -7).all() and (tf[~lanes] == 7).all()


@pytest.mark.parametrize("width", WIDTHS)
def test_coherent_packets_alone_differ_only_where_a_ray_meets_two_triangles(width):
    """Without :func:`lane_hit`'s second cast: the other triangle of a shared edge, at
    the same ``t`` to the bit, near that edge (within ``EDGE`` in barycentrics)."""
    scene, base = _mesh_scene()
    o, d = _camera()
    t = np.full(o.shape[0], np.inf, np.float32)
    every = np.ones(o.shape[0], np.bool_)
    ref = rtc.nearest(scene, o, d, t, geom_base=base, coherent=True)
    prim, _, u, v, tf, _ = _packets(scene, o, d, t, False, width, every, base, exact=False)
    differ = prim != ref.prim
    assert (ref.prim[differ] >= 0).all() and (prim[differ] >= 0).all()
    np.testing.assert_array_equal(_bits(tf[differ]), _bits(ref.tfar[differ]))
    for a, b in ((u, v), (ref.u, ref.v)):
        near = np.minimum(np.minimum(a, b), np.float32(1) - a - b)[differ]
        assert (near < rtc.EDGE).all()
    same = ~differ & (prim >= 0)
    np.testing.assert_array_equal(_bits(u[same]), _bits(ref.u[same]))


@pytest.mark.parametrize("width", WIDTHS)
def test_packet_hits_with_incoherent_flag(width):
    scene, base = _mesh_scene()
    o, d = _camera(24)
    t = np.full(o.shape[0], np.inf, np.float32)
    every = np.ones(o.shape[0], np.bool_)
    ref = rtc.nearest(scene, o, d, t, geom_base=base)
    prim, _, u, v, tf, _ = _packets(scene, o, d, t, False, width, every, base, False, False)
    hit = ref.prim >= 0
    np.testing.assert_array_equal(prim, ref.prim)
    np.testing.assert_array_equal(_bits(tf[hit]), _bits(ref.tfar[hit]))
    np.testing.assert_array_equal(_bits(u[hit]), _bits(ref.u[hit]))


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("shadowless_floor", [False, True])
def test_packet_occlusion_is_the_single_ray_occlusion(width, shadowless_floor):
    scene, base = _mesh_scene(shadowless_floor)
    o, d = _camera()
    n = o.shape[0]
    rng = np.random.default_rng(3)
    t = rng.uniform(1.0, 6.0, n).astype(np.float32)  # some segments end before a hit
    lanes = rng.random(n) < 0.7
    ref = rtc.occluded(scene, o, d, t)
    occ = _packets(scene, o, d, t, True, width, lanes, base)[5]
    assert ref[lanes].any() and not ref[lanes].all()
    np.testing.assert_array_equal(occ[lanes], ref[lanes])
    assert not occ[~lanes].any()
    if shadowless_floor:  # shadow rays pass through a floor that casts no shadow
        full = _packets(_mesh_scene(False)[0], o, d, t, True, width, lanes, base)[5]
        assert (full[lanes] & ~occ[lanes]).any()


@pytest.mark.parametrize("width", WIDTHS)
def test_packet_hits_on_discs_and_curves(width):
    rng = np.random.default_rng(1)
    xyzr = np.c_[rng.uniform(-1, 1, (300, 3)), np.full(300, 0.06)].astype(np.float32)
    scene = rtc.RtcScene()
    scene.add_points(rtc.ORIENTED_DISC_POINT, xyzr, np.tile([0, 0, 1.0], (300, 1)))
    curve = np.c_[rng.uniform(-1, 1, (300, 3)), np.full(300, 0.01)].astype(np.float32)
    scene.add_curves(curve, np.arange(0, 298, 2, dtype=np.uint32))
    scene.commit()
    base = np.array([0, 300], np.int64)
    o, d = _camera(32)
    t = np.full(o.shape[0], np.inf, np.float32)
    lanes = rng.random(o.shape[0]) < 0.8
    ref = rtc.nearest(scene, o, d, t, geom_base=base, coherent=True)
    prim, geom, u, v, tf, _ = _packets(scene, o, d, t, False, width, lanes, base)
    hit = lanes & (ref.prim >= 0)
    assert (ref.geom[hit] == 0).any() and (ref.geom[hit] == 1).any()
    np.testing.assert_array_equal(prim[lanes], ref.prim[lanes])
    for got, want in ((tf, ref.tfar), (u, ref.u), (v, ref.v)):
        np.testing.assert_array_equal(_bits(got[hit]), _bits(want[hit]))


@pytest.mark.parametrize("width", WIDTHS)
def test_packet_hits_on_spheres_differ_in_t_only_by_rounding(width):
    """Embree's sphere points: the same spheres hit, ``t`` a few float32 steps apart
    (the packet code's own arithmetic): why the packets serve triangle scenes only."""
    rng = np.random.default_rng(1)
    xyzr = np.c_[rng.uniform(-1, 1, (300, 3)), np.full(300, 0.06)].astype(np.float32)
    scene = rtc.RtcScene()
    scene.add_points(rtc.SPHERE_POINT, xyzr)
    scene.commit()
    base = np.zeros(1, np.int64)
    o, d = _camera(32)
    t = np.full(o.shape[0], np.inf, np.float32)
    every = np.ones(o.shape[0], np.bool_)
    ref = rtc.nearest(scene, o, d, t, coherent=True)
    prim, _, _, _, tf, _ = _packets(scene, o, d, t, False, width, every, base)
    hit = ref.prim >= 0
    np.testing.assert_array_equal(prim, ref.prim)
    steps = np.abs(tf[hit].view(np.int32).astype(np.int64) - ref.tfar[hit].view(np.int32))
    assert steps.max() <= 8


@njit
def _layout(width):
    f, u, addr, valid, vaddr = rtc.packet(width)
    for lane in range(width):
        if lane % 2:
            rtc.set_lane(f, u, valid, width, lane, 1.0 + lane, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)
    words = np.empty(u.shape[0], np.uint32)
    words[:] = u
    flags = np.empty(width, np.int32)
    flags[:] = valid
    rtc.clear_lanes(valid)
    return addr, vaddr, words, flags, valid.sum()


@pytest.mark.parametrize("width", WIDTHS)
def test_packet_layout(width):
    addr, vaddr, words, flags, cleared = _layout(width)
    assert addr % abi.PACKET_ALIGN[width] == 0 and addr % 64 == 0
    assert vaddr == addr + abi._WORDS * width * 4 and vaddr % abi.PACKET_ALIGN[width] == 0
    f = words.view(np.float32).reshape(abi._WORDS, width)
    u = words.reshape(abi._WORDS, width)
    odd = np.arange(width) % 2 == 1
    np.testing.assert_array_equal(flags, np.where(odd, -1, 0))
    assert cleared == 0
    np.testing.assert_array_equal(f[0, odd], 1.0 + np.flatnonzero(odd))
    np.testing.assert_array_equal(f[abi._TFAR, odd], 7.0)
    assert (f[3, odd] == 0).all() and (f[6, odd] == 6.0).all()
    assert (u[abi._MASK, odd] == abi._INVALID).all() and (u[abi._GEOM, odd] == abi._INVALID).all()
    assert (words.reshape(abi._WORDS, width)[:, ~odd] == 0).all()  # other lanes untouched
