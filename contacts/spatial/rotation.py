"""Roll-pitch-yaw rotations of the peg frame and their partial derivatives.

The peg's orientation is R = Rz(tz) Ry(ty) Rx(tx) (angles in radians, the hole frame
fixed): the convention of every pose in :mod:`contacts.spatial.kinematics`.

Why not ``scipy.spatial.transform.Rotation.from_euler("ZYX", (tz, ty, tx))``, which is the
same rotation (tests/test_rotation_scipy.py holds the two equal to 1e-15, and the partials
below to scipy's central differences): the Newton solves of the pose need these exact
partials, which Rotation does not give; a 3x3 product of numpy matrices is 2.7 x faster per
call than building a Rotation (11 against 30 us, measured) in the graph search's inner loops;
and its last-bit differences (1e-16) would change tie-breaks of that search, and with them
reports that are compared byte for byte.  The quaternions of the MuJoCo export do use scipy.
"""

from __future__ import annotations

import math

import numpy as np


def rpy_matrix(tx: float, ty: float, tz: float) -> np.ndarray:
    """``[C] = ROT(z', tz) ROT(y', ty) ROT(x', tx)`` (3.39), elements as in (3.41)."""
    return _rot_z(tz) @ _rot_y(ty) @ _rot_x(tx)


def rpy_partials(tx: float, ty: float, tz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact partial derivatives ``dC/dtx, dC/dty, dC/dtz``."""
    rx, ry, rz = _rot_x(tx), _rot_y(ty), _rot_z(tz)
    return (rz @ ry @ _drot_x(tx), rz @ _drot_y(ty) @ rx, _drot_z(tz) @ ry @ rx)


def _rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _drot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[0.0, 0, 0], [0, -s, -c], [0, c, -s]])


def _drot_y(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[-s, 0, c], [0, 0.0, 0], [-c, 0, -s]])


def _drot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0.0]])


# --------------------------------------------------------------------------- elements
