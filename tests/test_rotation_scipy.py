"""The thesis's RPY matrix (3.39)/(3.41) and its exact partials, cross-checked against
scipy.spatial.transform.Rotation (intrinsic Z-Y'-X'' = Rz Ry Rx).  The hand-written one stays
(contacts/spatial/rotation.py says why): these tests hold it to the library's."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from contacts.spatial.rotation import rpy_matrix, rpy_partials

ANGLE = st.floats(-3.0, 3.0, allow_nan=False)


def _scipy(tx, ty, tz):
    return Rotation.from_euler("ZYX", [tz, ty, tx]).as_matrix()


@settings(max_examples=200, deadline=None)
@given(ANGLE, ANGLE, ANGLE)
def test_the_rpy_matrix_is_scipys_zyx_rotation(tx, ty, tz):
    # 1e-15: a few roundings of products of sines and cosines of magnitude <= 1
    assert np.allclose(rpy_matrix(tx, ty, tz), _scipy(tx, ty, tz), rtol=0, atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(ANGLE, ANGLE, ANGLE)
def test_the_exact_partials_are_the_derivatives_of_scipys_rotation(tx, ty, tz):
    h = 1e-6  # central differences: error ~h^2 = 1e-12 against entries of order 1
    x = np.array([tx, ty, tz])
    for k, dC in enumerate(rpy_partials(tx, ty, tz)):
        e = np.zeros(3)
        e[k] = h
        fd = (_scipy(*(x + e)) - _scipy(*(x - e))) / (2 * h)
        assert np.allclose(dC, fd, rtol=0, atol=1e-8)
