"""Planar kinematics, mirror symmetry, the configuration graph and the passive linkage."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.linkage import linkage_length, linkage_wrench
from contacts.planar.model import (
    CONFIGS,
    LABELS,
    corner_crossing_tilt,
    penetration_area,
    planar_state,
    tilt_range,
    two_point_inside,
    two_point_outside,
)
from contacts.planar.statics import Region, state_constraints, static_hold
from contacts.spec import PlanarSpec
from planner.planar.thesis.graph import GOAL, build_graph, candidate_paths

IN = 0.0254
SP = PlanarSpec(d=0.995 * IN, D=1.0 * IN, L=2.0 * IN, mu=0.9)


def _hole_point(state, p):
    x0, y0, signed = state.pose
    c, s = math.cos(-signed), math.sin(-signed)
    R = np.array([[c, s], [-s, c]])
    return np.array([x0, y0]) + R @ p


@pytest.mark.parametrize("tilt", [0.1001, 0.2, 0.6, 1.2])
def test_eq_2_3_two_point_outside(tilt):
    """Eq. 2.3: the contacts of 3 sit on the two hole corners, D apart at the rim."""
    st3 = planar_state("3", tilt, SP)
    s, l = two_point_outside(tilt, SP.d, SP.D)
    d, D = SP.d, SP.D
    assert (d - s) * math.cos(tilt) + l * math.sin(tilt) == pytest.approx(D, abs=1e-15)
    assert (d - s) * math.sin(tilt) == pytest.approx(l * math.cos(tilt), abs=1e-15)
    np.testing.assert_allclose(_hole_point(st3, st3.contacts[0].point), [0, 0], atol=1e-15)
    np.testing.assert_allclose(_hole_point(st3, st3.contacts[1].point), [D, 0], atol=1e-15)
    assert penetration_area(st3, SP) < 1e-18


@pytest.mark.parametrize("tilt", [0.005, 0.05, 0.1])
def test_eq_2_5_two_point_inside(tilt):
    st5 = planar_state("5", tilt, SP)
    l = two_point_inside(tilt, SP.d, SP.D)
    assert l * math.sin(tilt) + SP.d * math.cos(tilt) == pytest.approx(SP.D, abs=1e-15)
    vl = _hole_point(st5, st5.contacts[0].point)
    assert vl[0] == pytest.approx(0.0, abs=1e-15) and vl[1] <= 1e-15
    np.testing.assert_allclose(_hole_point(st5, st5.contacts[1].point), [SP.D, 0], atol=1e-15)
    assert penetration_area(st5, SP) < 1e-18


def test_corner_crossing_tilt_eq_2_32():
    # 1e-12: d/D passes through the inch→metre conversion (1 ulp), and arccos near 1
    # amplifies an ulp of its argument by 1/sin θc ≈ 10.
    assert corner_crossing_tilt(SP) == pytest.approx(math.acos(0.995), abs=1e-12)
    s, _ = two_point_outside(corner_crossing_tilt(SP), SP.d, SP.D)
    assert s == pytest.approx(0.0, abs=1e-15)


def test_fourteen_configurations_with_dof():
    assert len(LABELS) == 14
    dofs = {lab: CONFIGS[lab].dof for lab in LABELS}
    assert {lab for lab, d in dofs.items() if d == 1} == {"3", "5", "3'", "5'"}
    for lab in LABELS:
        assert CONFIGS[CONFIGS[lab].mirror].mirror == lab
        assert CONFIGS[lab].dof == 3 - len(CONFIGS[lab].contacts)


@settings(max_examples=40, deadline=None)
@given(label=st.sampled_from([lab for lab in LABELS if not lab.endswith("'")]),
       frac=st.floats(0.05, 0.95), mu=st.floats(0.0, 1.5))
def test_mirror_symmetry_of_constraints(label, frac, mu):
    """The primed configuration is the mirror image: c′(α, m) = c(−α, −m)."""
    sp = SP.replace(mu=mu)
    lo, hi = tilt_range(label, sp)
    t = lo + (hi - lo) * frac
    if t <= 0:
        t = 1e-3
    c = state_constraints(planar_state(label, t, sp), mu)
    cp = state_constraints(planar_state(label + "'", t, sp), mu)
    a = np.linspace(-1.5, 1.5, 13)
    m = np.linspace(-0.1, 0.1, 13)
    for x, y in zip(c, cp, strict=True):
        np.testing.assert_allclose(x.value(a, m), y.value(-a, -m), atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(t=st.floats(0.1001, 1.4), mu=st.floats(0.05, 0.99), a=st.floats(-1.5, 1.5))
def test_normal_forces_positive_inside_contact_limits(t, mu, a):
    """f_i ≥ 0 constraints agree with the sign of the force balance solution."""
    from contacts.planar.statics import normal_forces

    sp = SP.replace(mu=mu)
    s = planar_state("3", t, sp)
    cons = state_constraints(s, mu)
    f = normal_forces(s, mu, a)[:, 0]
    for i, c in enumerate(cons[1:]):
        assert (f[i] >= -1e-12) == bool(c.value(a, 0.0) >= -1e-12)


def test_straight_push_jams_at_mu_09_slides_at_06():
    """Issue 5's CI case, in statics: α = 0, M = 0, configuration 3 at tilt 0.2."""
    for mu, holds in ((0.9, True), (0.6, False)):
        sp = SP.replace(mu=mu)
        s = planar_state("3", 0.2, sp)
        assert static_hold(s.contacts, mu, 0.0, 0.0)["holds"] is holds


def test_graph_search_finds_the_thesis_path():
    g = build_graph()
    assert g.number_of_nodes() == 15
    paths = candidate_paths(g, "3", 3)
    assert paths[0] == ["3", "5", GOAL]
    for a, b in g.edges:
        if b != GOAL:
            ma, mb = CONFIGS[a].mirror, CONFIGS[b].mirror
            assert g.has_edge(ma, mb), (a, b)


@settings(max_examples=50, deadline=None)
@given(t2=st.floats(0.1, 1.4), phi=st.floats(-0.5, 0.8))
def test_linkage_eq_4_86_is_the_law_of_cosines(t2, phi):
    """l of eq. 4.86 solves l1² = l2² + l² − 2 l l2 sin θ2 (the linkage triangle)."""
    l1, l2 = 5.5 * IN, 2.8 * IN
    l = float(linkage_length(l1, l2, t2))
    assert l1**2 == pytest.approx(l2**2 + l**2 - 2 * l * l2 * math.sin(t2), rel=1e-12)
    a, m = linkage_wrench(l1, l2, t2, phi)
    assert float(a) == pytest.approx(t2 - phi)
    assert float(m) == pytest.approx(l * math.sin(phi))


def test_region_area_exact_vs_polygon():
    """Exact integral against the shapely polygon (48 samples per smooth piece)."""
    r = Region(state_constraints(planar_state("5", 0.05, SP), SP.mu), 6 * IN)
    r = r.intersect(Region(state_constraints(planar_state("3", 0.2, SP), SP.mu), 6 * IN))
    assert r.polygon().area == pytest.approx(r.area(), rel=1e-4)


@settings(max_examples=30, deadline=None)
@given(t3=st.floats(0.1001, 0.6), t5=st.floats(0.005, 0.1), mu=st.floats(0.1, 0.95),
       pts=st.lists(st.tuples(st.floats(-1.5, 1.5), st.floats(-0.15, 0.15)), min_size=20,
                    max_size=20))
def test_simplified_region_is_the_same_set(t3, t5, mu, pts):
    """Dropping dominated constraints never changes membership or area."""
    sp = SP.replace(mu=mu)
    sets = [state_constraints(planar_state("3", t3, sp), mu),
            state_constraints(planar_state("3", 0.5 * (t3 + sp.theta_c), sp), mu),
            state_constraints(planar_state("5", t5, sp), mu),
            state_constraints(planar_state("5", sp.theta_c, sp), mu)]
    full = Region(tuple(c for s in sets for c in s), 6 * IN)
    simple = Region.of(sets, 6 * IN)
    assert len(simple.constraints) <= len(full.constraints)
    a = np.array([p[0] for p in pts])
    m = np.array([p[1] for p in pts])
    np.testing.assert_array_equal(full.contains(a, m), simple.contains(a, m))
    assert simple.area() == pytest.approx(full.area(), rel=1e-12, abs=1e-15)


@settings(max_examples=25, deadline=None)
@given(label=st.sampled_from(["3", "5", "3'", "5'", "2", "6"]), frac=st.floats(0.02, 0.98),
       mu=st.floats(0.1, 1.2), a=st.floats(-1.5, 1.5), m=st.floats(-0.15, 0.15))
def test_hold_cone_closed_form_matches_lp(label, frac, mu, a, m):
    """The closed-form hold cone against the unbounded friction-cone LP (HiGHS)."""
    from contacts.planar.statics import hold_cone

    sp = SP.replace(mu=mu)
    lo, hi = tilt_range(label, sp)
    t = max(lo + (hi - lo) * frac, 1e-3)
    s = planar_state(label, t, sp)
    lp = static_hold(s.contacts, mu, a, m, force_bound=None)
    if lp["slack"] is not None and abs(lp["slack"]) < 1e-9:
        return  # on the boundary: either answer is right to rounding
    assert bool(hold_cone(s, mu).holds(a, m)) == lp["holds"]


def test_wedging_geometry_holds_everything():
    """Configuration 5 near θc at μ = 0.9: the contact height l < μ d, the friction
    cones overlap (Fig. 2.5) and every wrench can be held; deep in the hole it cannot."""
    from contacts.planar.statics import hold_cone

    shallow = hold_cone(planar_state("5", 0.05, SP), SP.mu)
    assert bool(np.all(shallow.holds(np.linspace(-1.4, 1.4, 9), np.linspace(-0.1, 0.1, 9))))
    deep = hold_cone(planar_state("5", 0.004, SP), SP.mu)
    assert not bool(np.all(deep.holds(np.linspace(-1.4, 1.4, 9), np.linspace(-0.1, 0.1, 9))))
