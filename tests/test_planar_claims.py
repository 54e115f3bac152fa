"""The thesis's planar claims (§2.4.5), recomputed from the general solver.

Tolerances: region emptiness is decided exactly (closed-form breakpoints), so
those claims are tested with no tolerance; areas are exact integrals and the
"barely changes" claims are given the explicit bounds stated in each test.
"""

import math

import numpy as np
import pytest

from contacts.planar.model import planar_state
from contacts.planar.statics import Region, state_constraints
from contacts.spec import PlanarSpec

IN = 0.0254
CAP = 6 * IN


def spec(mu=0.9, d=0.995, D=1.0, L=2.0):
    return PlanarSpec(d=d * IN, D=D * IN, L=L * IN, mu=mu)


def region(label, tilt, sp, cap=CAP):
    return Region(state_constraints(planar_state(label, tilt, sp), sp.mu), cap)


def corner(sp, cap=CAP):
    tc = sp.theta_c
    return region("3", tc, sp, cap).intersect(region("5", tc, sp, cap))


def test_opposite_tilts_outside_have_no_common_region():
    """Figs 2.17–2.18: 3 and 3′ share no (α, M/F) for any pair of tilts (sampled)."""
    sp = spec()
    tilts = np.linspace(sp.theta_c, 1.45, 12)
    for t in tilts:
        for p in tilts:
            assert region("3", t, sp, cap=1e3).intersect(region("3'", p, sp, cap=1e3)).is_empty()


def test_opposite_tilts_inside_share_a_region_growing_with_depth():
    """Figs 2.19–2.20: 5 and 5′ do share a region, larger as the tilt decreases."""
    sp = spec()
    tilts = np.linspace(0.005, 0.95 * sp.theta_c, 10)
    areas = [region("5", t, sp).intersect(region("5'", t, sp)).area() for t in tilts]
    assert all(a > 0 for a in areas)
    assert all(a1 > a2 for a1, a2 in zip(areas, areas[1:], strict=False))


def test_outside_curves_steeper_for_smaller_tilt():
    """§2.4.5.1: for a given α, |M/F| on the 3 jamming curve grows as θ decreases."""
    sp = spec()
    a = np.array([0.75, 0.8, 1.0])
    g = [region("3", t, sp).constraints[0].boundary(a) for t in (0.6, 0.3, 0.12)]
    assert np.all(g[1] > g[0]) and np.all(g[2] > g[1])


def test_corner_crossing_alpha_limits_mu_09():
    """Analytic limits at θc: α ≥ arctan μ (3, f2 ≥ 0) and α ≤ arctan(1/μ) (5, f1 ≥ 0)."""
    ext = corner(spec(0.9)).alpha_extent()
    assert ext[0] == pytest.approx(math.atan(0.9), abs=1e-12)
    assert ext[1] == pytest.approx(math.atan(1 / 0.9), abs=1e-12)


def test_corner_region_shrinks_with_mu_and_vanishes_at_one():
    mus = np.linspace(0.0, 0.95, 20)
    areas = [corner(spec(mu)).area() for mu in mus]
    assert all(a1 > a2 for a1, a2 in zip(areas, areas[1:], strict=False))
    assert corner(spec(1.0)).is_empty()
    assert corner(spec(1.0)).area() == 0.0
    assert corner(spec(1.3)).is_empty()


def test_clearance_barely_changes_corner_region():
    """Figs 2.22–2.23: clearances 0.001–0.02 in change the overlap area by < 1 %.

    The thesis says the configuration-3 jamming curve "does not change at all";
    it does, slightly (θc depends on the clearance): < 1 % at α = 0.78 over the
    same range (docs/errata.md)."""
    areas, g3 = [], []
    for c in (0.001, 0.002, 0.005, 0.01, 0.02):
        sp = spec(d=1.0 - c)
        areas.append(corner(sp).area())
        g3.append(float(region("3", sp.theta_c, sp).constraints[0].boundary(0.78)))
    assert (max(areas) - min(areas)) / max(areas) < 0.01
    assert 0 < (max(g3) - min(g3)) / max(g3) < 0.01


def test_tighter_fit_needs_more_moment_inside():
    """§2.4.5.3: the configuration-5 curve rises (slightly) for tighter clearances."""
    g = [float(region("5", spec(d=1 - c).theta_c, spec(d=1 - c)).constraints[0].boundary(0.78))
         for c in (0.02, 0.01, 0.005, 0.001)]
    assert all(b > a for a, b in zip(g, g[1:], strict=False))


def test_L_leaves_alpha_limits_and_shifts_moment_by_L_sin_alpha():
    """§2.4.5.3, Figs 2.26–2.27: L has no effect on the breaking-contact limits; the
    jamming curves move by exactly ΔL·sin α (affine in L, so "scales" is loose)."""
    a = np.linspace(-1.2, 1.2, 25)
    base = spec(L=2.0)
    for L in (0.0, 1.0, 4.0):
        sp = spec(L=L)
        assert corner(sp).alpha_extent() == pytest.approx(corner(base).alpha_extent(), abs=1e-12)
        for lab in ("3", "5"):
            t = 0.5 * base.theta_c if lab == "5" else 2 * base.theta_c
            g1 = region(lab, t, sp).constraints[0].boundary(a)
            g0 = region(lab, t, base).constraints[0].boundary(a)
            np.testing.assert_allclose(g1 - g0, (L - 2.0) * IN * np.sin(a), atol=1e-12)
    # at L = 0 the curves lie near the axis: |M/F| < d at every α
    g = region("3", base.theta_c, spec(L=0.0)).constraints[0].boundary(a)
    assert np.max(np.abs(g)) < 0.995 * IN
