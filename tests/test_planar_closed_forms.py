"""The general planar solver against the closed forms 2.10–2.31 (derived versions).

Tolerance 1e-9: both sides are exact expressions evaluated in double
precision; the solver goes through 3×3 inverses whose condition numbers stay
below ~1e4 over the sampled ranges, so 1e-9 leaves a wide margin over
rounding while still catching any wrong coefficient.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.planar.closed_forms import closed_form, delta_coefficient_3, delta_coefficient_5
from contacts.planar.model import LABELS, planar_state, tilt_range
from contacts.planar.statics import Region, state_constraints
from contacts.spec import PlanarSpec

ALPHA = np.linspace(-1.5, 1.5, 41)


def _spec(mu, L, clearance, d=0.995):
    return PlanarSpec(d=d, D=d + clearance, L=L, mu=mu)


def _param(label, spec, frac):
    base = label.rstrip("'")
    if base == "4":
        return frac * spec.d
    if base == "2":
        return frac * (spec.L + spec.d)
    return None


def _check(label, spec, frac_tilt, frac_param):
    lo, hi = tilt_range(label, spec)
    tilt = lo + (hi - lo) * (0.02 + 0.96 * frac_tilt)
    base = label.rstrip("'")
    if base in ("7", "1") and tilt + math.atan(spec.mu) >= math.pi / 2 - 1e-3:
        tilt = 0.5 * (math.pi / 2 - math.atan(spec.mu))  # keep the printed arctan on its branch
    if base == "6" and tilt < 1e-3:
        tilt = 1e-3
    par = _param(label, spec, frac_param)
    state = planar_state(label, tilt, spec, par)
    cons = state_constraints(state, spec.mu)
    cf = closed_form(label, tilt, spec.mu, spec.d, spec.D, spec.L, par)
    # alpha limits
    region = Region(cons, cap=1e9)
    lo_cf = max((-math.pi / 2,) + cf.alpha_lower)
    hi_cf = min((math.pi / 2,) + cf.alpha_upper)
    iv = region.alpha_interval()
    if lo_cf < hi_cf:
        assert iv is not None, label
        assert iv[0] == pytest.approx(lo_cf, abs=1e-9), (label, tilt)
        assert iv[1] == pytest.approx(hi_cf, abs=1e-9), (label, tilt)
    else:
        assert iv is None
    # moment boundary and its side
    mcons = [c for c in cons if c.on_moment]
    assert len(mcons) == 1
    g = mcons[0].boundary(ALPHA)
    np.testing.assert_allclose(g, cf.m_boundary(ALPHA), atol=1e-9, rtol=0)
    assert mcons[0].sense == cf.m_sense, label


@pytest.mark.parametrize("label", LABELS)
def test_solver_matches_closed_forms_thesis_spec(label):
    for ft in (0.0, 0.3, 0.7, 1.0):
        _check(label, _spec(0.9, 2.0, 0.005), ft, 0.4)


@settings(max_examples=60, deadline=None)
@given(label=st.sampled_from(LABELS), mu=st.floats(0.05, 0.99), L=st.floats(0.0, 5.0),
       clearance=st.floats(1e-4, 0.2), ft=st.floats(0, 1), fp=st.floats(0.05, 0.95))
def test_solver_matches_closed_forms_everywhere(label, mu, L, clearance, ft, fp):
    _check(label, _spec(mu, L, clearance), ft, fp)


@settings(max_examples=40, deadline=None)
@given(th=st.floats(0.01, 1.5), mu=st.floats(0.05, 2.0))
def test_delta_coefficient_sign_condition_2_14(th, mu):
    """δ's coefficient in 2.13 is positive exactly when θ > arctan((μ−1)/(μ+1))."""
    c = delta_coefficient_3(th, mu, 1.0)
    assert (c > 0) == (th > math.atan((mu - 1) / (mu + 1)))


def test_delta_coefficient_5_matches_solver():
    """The δ coefficient of 2.16 equals 1/(∂δ/∂M) of the general solver."""
    spec = _spec(0.6, 2.0, 0.005)
    for th in (0.02, 0.05, 0.09):
        state = planar_state("5", th, spec)
        c = state_constraints(state, spec.mu)[0]
        # raw δ = scale·(m − m*), so M = M* + δ/scale: the printed coefficient is 1/scale
        assert 1 / (c.scale * c.cm) == pytest.approx(
            delta_coefficient_5(th, spec.mu, spec.d, spec.D), rel=1e-9)


def test_delta_coefficient_3_matches_solver():
    spec = _spec(0.9, 2.0, 0.005)
    for th in (0.11, 0.3, 0.8):
        c = state_constraints(planar_state("3", th, spec), spec.mu)[0]
        assert 1 / (c.scale * c.cm) == pytest.approx(
            delta_coefficient_3(th, spec.mu, spec.D), rel=1e-9)


def test_mu_above_one_condition_is_reversed_in_print():
    """§2.4.4 after 2.17 (and 2.29): for μ > 1 the f-limits keep their μ < 1 sense for
    θ *below* arctan(2μ/(μ² − 1)) and reverse above it (printed: "θ ≥"; errata)."""
    mu = 2.0
    crit = math.atan(2 * mu / (mu**2 - 1))
    spec = PlanarSpec(d=0.5, D=1.0, L=2.0, mu=mu)  # θc = 60° > crit, so both sides exist
    below = state_constraints(planar_state("5", crit - 0.1, spec), mu)
    above = state_constraints(planar_state("5", crit + 0.1, spec), mu)
    assert [c.sense for c in below[1:]] == ["<=", ">="]  # as for μ < 1 (2.17)
    assert [c.sense for c in above[1:]] == [">=", "<="]  # reversed
