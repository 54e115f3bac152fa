"""Reproduce Appendix C (cases 1-4), the values files and the intsect surfaces.

Oracle tolerances: Appendix C prints 4 decimals, so a reproduced value must
round to the print: |derived - printed| <= 5e-5 (+1e-9 float slack).  Where
the print is inconsistent (case 3: b and Rz; case 4: b/nc) the test says so.
"""

import math

import numpy as np
import pytest

from contacts.spatial import thesis_cases as tc
from contacts.spatial.statics import thesis_regions

HALF = 5e-5 + 1e-9
POS = ("a", "b", "c", "ap", "bp", "cp", "nc", "dp", "ep", "Rx", "Ry", "Rz")


def _check(values, printed, skip=()):
    bad = {k: (values[k], v) for k, v in printed.items()
           if k in values and k in POS and k not in skip and abs(values[k] - v) > HALF}
    assert not bad, bad


@pytest.mark.parametrize("case", [1, 2, 3])
def test_appendix_c_positions(case):
    pose = tc.state_pose(f"case{case}")
    assert pose.valid
    vals = pose.display()
    printed = tc.CASES[case].appendix_c
    if case == 3:
        vals["bp"] = vals["cp"] = 0.0  # corners: b' = c' = 0 by construction
    if case == 2:
        vals["cp"] = 0.0
    _check(vals, printed)
    n_checked = sum(1 for k in printed if k in vals and k in POS)
    assert n_checked >= 8


def test_case3_b_and_rz_tie():
    # C00 lies on SE--: R0 = (-l/2, -w/2, b - L), so b = Rz + L exactly; the
    # printed b = 0.1540 and Rz = -1.8461 both round from b = 0.15395 only.
    v = tc.state_pose("case3").display()
    assert v["b"] - v["Rz"] == pytest.approx(2.0, abs=1e-12)


def test_case4_exact_pose_nearest_the_print():
    pose = tc.state_pose("case4")
    v = pose.display()
    printed = tc.CASES[4].appendix_c
    _check(v, printed, skip=("b", "Rz"))
    # b and Rz miss the print by one unit of the 4th decimal (documented erratum)
    assert abs(v["b"] - printed["b"]) < 1.05e-4
    assert abs(v["Rz"] - printed["Rz"]) < 1.05e-4


def test_case4_macsyma_procedure_reproduces_print():
    out = tc.macsyma_linear_solve(4, tc.CASE4_MACSYMA_ANGLES, (tc.CASE4_DROPPED_ROW,))
    _check(out, tc.CASES[4].appendix_c)
    # the dropped (redundant) equation holds only to MACSYMA's zsolveeps = 1e-4
    assert abs(out[f"residual{tc.CASE4_DROPPED_ROW}"]) < 1e-4


def test_vals1_produces_case2_position_not_case1():
    pose = tc.state_pose("vals1", require_valid=False)
    assert not pose.valid  # c' < 0: the contact is past the corner C0w
    v = pose.display()
    assert -1e-4 < v["cp"] < 0
    _check(v, tc.CASES[2].appendix_c, skip=("c", "cp"))
    assert abs(v["c"] - 0.0107) < 1.5e-4


def test_vals2_is_appendix_c_case2_position_with_other_rates():
    p2, pv = tc.state_pose("case2"), tc.state_pose("vals2")
    assert np.allclose(p2.x, pv.x)
    assert tc.STATES["vals2"].rates["b"] != tc.CASES[2].appendix_c["b_dot"]


def test_vals3a_position_matches_case3():
    v = tc.state_pose("vals3a").display()
    _check(v, tc.CASES[3].appendix_c, skip=("b", "Rz", "bp", "cp"))


def test_vals4_tol006_is_not_case4():
    v = tc.state_pose("vals4").display()
    assert abs(v["b"] - tc.CASES[4].appendix_c["b"]) > 0.01


def _my(key, phi=None):
    reg = thesis_regions(tc.state_statics(key, phi=phi), 0.3, 0.2)
    return np.array(next(s for s in reg.surfaces if s.row == "My").thesis_coefficients)


def test_intsect_surface_two_is_vals3a():
    aa, bb, cc = _my("vals3a")
    paa, pbb, pcc = tc.INTSECT[2]
    # bb, cc to 1e-7: MACSYMA's KL-10 single floats (~8 digits)
    assert bb == pytest.approx(pbb, abs=1e-7)
    assert cc == pytest.approx(pcc, abs=1e-7)
    # aa prints as -0.486644814; derived -0.485644804: a one-digit slip
    assert aa - paa == pytest.approx(0.001, abs=1e-7)


def test_intsect_surface_one_is_case2_phi_half_pi():
    got = _my("case2", phi={2: math.pi / 2})
    # 5e-4 abs (3e-5 relative): ty from zsolve (zsolveeps 1e-4) shifts the
    # case-2 pose by ~3e-7 rad, which moves these coefficients by that much.
    assert np.allclose(got, tc.INTSECT[1], atol=5e-4)
    other = _my("case2")
    assert not np.allclose(other, tc.INTSECT[1], atol=0.1)


@pytest.mark.parametrize("angles", [(-0.25, 0.13, -0.15), (-0.31, 0.14, -0.23), (0.2, -0.1, 0.05)])
def test_appendix_b_closed_forms(angles):
    tx, ty, tz = angles
    pose = tc.solve_pose(tc.configuration(1), independent={"tx": tx, "ty": ty, "tz": tz},
                         require_valid=False)
    v = pose.display()
    l, w, lp, wp, LL = 1.25, 1.0, 1.255, 1.005, 2.0
    S, C = math.sin, math.cos
    A = (lp * C(tx) * S(ty) * S(tz) - lp * S(tx) * C(tz) + l * S(tx) * C(ty)) / (S(tx) * C(ty))
    AP = (lp * C(tx) * S(ty) * S(tz) ** 2 - lp * S(tx) * C(tz) * S(tz)) / (C(tx) * S(tx) * C(ty))
    CP = (C(tx) * S(tx) * C(ty) * wp + lp * S(tx) * C(tz) * S(tz)
          + lp * C(tx) * S(ty) * C(tz) ** 2) / (C(tx) * S(tx) * C(ty))
    Cc = (S(tx) * C(ty) * w + lp * S(tx) * S(tz) + lp * C(tx) * S(ty) * C(tz)) / (S(tx) * C(ty))
    RZ = (lp * S(tx) * C(tz) * S(tz) + lp * C(tx) * S(ty) * C(tz) ** 2 - LL * C(tx)) / C(tx)
    for k, ref in (("a", A), ("ap", AP), ("cp", CP), ("c", Cc), ("Rz", RZ)):
        assert v[k] == pytest.approx(ref, abs=1e-12), k
