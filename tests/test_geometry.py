"""geometry.py robustness: a normal's direction does not depend on the matrix's scale."""

from __future__ import annotations

import numpy as np
import pytest

import vislight as vl

SCALES = [1e-300, 1e-150, 1e-12, 1.0, 1e78, 1e150, 1e200, 1e300]


@pytest.mark.parametrize("scale", SCALES)
def test_transform_normals_uniform_scale(scale):
    M = np.diag([1.0, 2.0, 0.5])
    normals = np.array([[0.0, 1.0, 1.0], [1.0, 0.0, 0.0], [0.3, -0.4, 0.5]])
    base = vl.transform_normals(M, normals)
    got = vl.transform_normals(scale * M, normals)
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, base, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, rtol=1e-12)


@pytest.mark.parametrize("scale", SCALES)
def test_normal_matrix_uniform_scale(scale):
    rng = np.random.default_rng(7)
    M = rng.normal(size=(3, 3))
    base = vl.normal_matrix(M)
    got = vl.normal_matrix(scale * M)
    assert np.any(got != 0) and np.all(np.isfinite(got))
    np.testing.assert_allclose(got, base, rtol=1e-10, atol=1e-14)
    inv_t = np.linalg.inv(M).T
    ratio = got / inv_t
    assert np.allclose(ratio, ratio.flat[0], rtol=1e-8) and ratio.flat[0] > 0


@pytest.mark.parametrize("length", [1e-300, 1e-160, 1e160, 1e300])
def test_transform_normals_normal_length(length):
    got = vl.transform_normals(np.eye(4), [[0.0, 3.0 * length, 4.0 * length]])
    np.testing.assert_allclose(got, [[0.0, 0.6, 0.8]], rtol=1e-12)


def test_zero_matrix_and_zero_normal_stay_zero():
    assert np.all(vl.normal_matrix(np.zeros((3, 3))) == 0)
    assert np.all(vl.transform_normals(np.eye(3), [[0.0, 0.0, 0.0]]) == 0)
