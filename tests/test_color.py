"""vislight.core.color: encodings, tone mapping and CIEDE2000 differences, against published data.

CIEDE2000 is checked against the test pairs of Sharma, Wu and Dalal, "The CIEDE2000
color-difference formula: implementation notes, supplementary test data, and
mathematical observations", Color Res. Appl. 30 (2005), table 1: each pair's Lab values
are turned into linear sRGB (D65) and ``delta_e`` must give back the published
difference (4 decimals, as published). The sRGB encoding is checked against IEC
61966-2-1's formula.
"""

from __future__ import annotations

import colour
import numpy as np
import pytest

from vislight.core.color import delta_e, delta_e_stats, encode, to_uint8, tonemap

# (L1, a1, b1, L2, a2, b2, dE00): Sharma, Wu and Dalal (2005), table 1.
SHARMA = [
    (50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425),
    (50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615),
    (50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412),
    (50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000),
    (50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669),
    (50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195),
    (50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045),
    (50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461),
    (50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065),
    (50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492),
    (50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977),
    (50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030),
    (50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000),
    (50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000),
    (60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644),
    (63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630),
    (61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731),
    (35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645),
    (22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373),
    (36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146),
    (90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441),
    (90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381),
    (6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377),
    (2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082),
]


def _linear_srgb(lab: np.ndarray) -> np.ndarray:
    """Linear sRGB whose XYZ under ``delta_e``'s own RGB -> XYZ matrix is ``lab``'s.

    The inverse of that matrix, not colour-science's ``XYZ_to_RGB`` matrix: the
    standard rounds the two separately, and the round trip would move the Lab values
    by ~1e-4, enough to flip the pairs Sharma places at a hue difference of 180 degrees.
    """
    space = colour.RGB_COLOURSPACES["sRGB"]
    xyz = colour.Lab_to_XYZ(lab, space.whitepoint)
    return np.linalg.solve(space.matrix_RGB_to_XYZ, xyz.T).T


def test_sharma_pairs_are_the_published_table():
    """The table as typed here: colour-science's CIEDE2000 on the Lab values agrees."""
    data = np.array(SHARMA)
    got = colour.delta_E(data[:, :3], data[:, 3:6], method="CIE 2000")
    np.testing.assert_allclose(got, data[:, 6], atol=5e-5)


def test_delta_e_reproduces_sharma_on_every_pair_inside_srgb():
    data = np.array(SHARMA)
    rgb1, rgb2 = _linear_srgb(data[:, :3]), _linear_srgb(data[:, 3:6])
    inside = ((rgb1 >= 0) & (rgb1 <= 1) & (rgb2 >= 0) & (rgb2 <= 1)).all(axis=1)
    assert inside.sum() >= 20  # the near-neutral pairs and most of the last ten
    got = delta_e(rgb1[inside], rgb2[inside])
    np.testing.assert_allclose(got, data[inside, 6], atol=5e-5)


def test_delta_e_is_symmetric_zero_on_equal_colours_and_reads_uint8():
    rng = np.random.default_rng(3)
    a, b = rng.random((50, 3)), rng.random((50, 3))
    np.testing.assert_allclose(delta_e(a, b), delta_e(b, a), atol=1e-12)
    assert np.all(delta_e(a, a) == 0)
    u = (a * 255).round().astype(np.uint8)
    np.testing.assert_allclose(delta_e(u, u.astype(float) / 255), 0.0, atol=1e-9)
    # sRGB-encoded input is decoded first: the same colours give the same difference
    enc = colour.cctf_encoding(np.stack([a, b]), function="sRGB")
    np.testing.assert_allclose(delta_e(enc[0], enc[1], encoding="srgb"), delta_e(a, b))


def test_delta_e_stats_summarise_the_per_pixel_differences():
    a = np.zeros((4, 4, 3))
    b = a.copy()
    b[0, 0] = 1.0  # one white pixel in black: CIEDE2000 100
    stats = delta_e_stats(a, b)
    assert stats["delta_e_mean"] == pytest.approx(100.0 / 16, rel=1e-6)
    assert stats["delta_e_p95"] > 0.0
    assert delta_e_stats(a, a)["delta_e_mean"] == 0.0


def test_srgb_encoding_is_iec_61966_2_1_and_clamps():
    x = np.array([0.0, 0.002, 0.0031308, 0.18, 0.5, 1.0, 1.5, -0.2])
    c = np.clip(x, 0.0, 1.0)
    expected = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    got = encode(np.stack([x, x, x], axis=-1), "srgb")
    np.testing.assert_allclose(got[:, 0], expected, atol=1e-12)
    np.testing.assert_allclose(encode([[2.0, -1.0, 0.25]]), [[1.0, 0.0, 0.25]])


def test_to_uint8_rounds_to_nearest_after_encoding():
    got = to_uint8(np.array([[[0.0, 0.5, 1.0]]]), "linear")
    assert got.dtype == np.uint8 and got.tolist() == [[[0, 128, 255]]]
    assert to_uint8(np.array([[[0.5, 0.5, 0.5]]]), "srgb")[0, 0, 0] == 188  # 0.7354 * 255


def test_tonemaps_follow_their_formulas():
    x = np.array([[0.5, 1.0, 2.0]])
    y = float((x @ np.array([0.2126, 0.7152, 0.0722]))[0])
    np.testing.assert_allclose(tonemap(x, "reinhard"), x * (1 / (1 + y)), rtol=1e-12)
    w = 4.0
    np.testing.assert_allclose(
        tonemap(x, "reinhard", white=w), x * ((1 + y / w**2) / (1 + y)), rtol=1e-12
    )
    aces = np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0, 1)
    np.testing.assert_allclose(tonemap(x, "aces"), aces, rtol=1e-12)
    np.testing.assert_allclose(tonemap(x, None, exposure=2.0), 2 * x)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: encode([[0.1, 0.2, 0.3]], "gamma"), "encoding"),
        (lambda: delta_e([0.1, 0.2, 0.3], [[0.1, 0.2, 0.3], [0, 0, 0]]), "same shape"),
        (lambda: tonemap([[1.0, 1.0, 1.0]], "filmic"), "tonemap"),
        (lambda: encode([[np.nan, 0.0, 0.0]]), "rgb"),
    ],
)
def test_bad_input_is_a_clear_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
