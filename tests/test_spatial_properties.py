"""Property tests of the spatial mechanics on random valid states (hypothesis).

Configurations: every non-empty subset (1-4 contacts) of a pool of
contact lists that have valid poses near the thesis's states (the four cases,
case 2 and case 4 written with edge-edge contacts only); states: the parent
state's independent values perturbed at random.
"""

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from contacts.errors import MechanicsError
from contacts.spatial import thesis_cases as tc
from contacts.spatial.contact_frames import contact_frames, motion
from contacts.spatial.kinematics import build_configuration, solve_pose
from contacts.spatial.statics import StaticsState, lp_check, thesis_point, thesis_regions

SPEC = tc.thesis_spec()
PARENTS = {
    "case1": tc.CASES[1].contacts,
    "case2": tc.CASES[2].contacts,
    "case3": tc.CASES[3].contacts,
    "case4": tc.CASES[4].contacts,
    "case2ee": (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "TEx0"), ("BEx-", "TEyw")),
    "case4ee": (("SE--", "TEy0"), ("SE--", "TEx0"), ("SE-+", "TEx0"), ("V++", "Syw")),
}
PARENT_POSE = {"case2ee": "case2", "case4ee": "case4"}
POOL = []
for key, contacts in PARENTS.items():
    for k in range(1, len(contacts) + 1):
        for sub in itertools.combinations(range(len(contacts)), k):
            POOL.append((key, sub))


def _parent_point(key):
    pose = tc.state_pose(PARENT_POSE.get(key, key))
    return pose


def random_state(data):
    key, sub = data.draw(st.sampled_from(POOL))
    contacts = [PARENTS[key][i] for i in sub]
    try:
        cfg = build_configuration(contacts, SPEC)
    except MechanicsError:
        assume(False)
    parent = _parent_point(key)
    # the parent pose satisfies every subset; perturb dof of its angles/parameters
    start = parent.values if key in tc.STATES or key in PARENT_POSE else parent.values
    cands = [n for n in ("tx", "ty", "tz") + cfg.param_names]
    names = data.draw(st.permutations(cands))[: cfg.dof]
    ind = {}
    for n in names:
        base = start.get(n)
        if base is None:
            base = _value_of(cfg, parent, n)
        scale = 0.02 if n in ("tx", "ty", "tz") else 0.02 * SPEC.scale
        ind[n] = base + data.draw(st.floats(-1, 1)) * scale
    guess = {n: parent.values[n] for n in ("tx", "ty", "tz")}
    try:
        pose = solve_pose(cfg, independent=ind, guess=guess)
    except MechanicsError:
        assume(False)
    return cfg, pose


def _value_of(cfg, parent, name):
    # parameters of a sub-configuration at the parent's pose
    C, r0 = parent.C, parent.R0
    k = 0
    for c in cfg.contacts:
        for el, names in ((c.peg, c.peg_names), (c.hole, c.hole_names)):
            if name in names:
                j = names.index(name)
                # project the parent contact point onto this element
                other = c.hole if el is c.peg else c.peg
                pt = other.p0 if other.dim == 0 else None
                if pt is None:
                    return 0.01 * SPEC.scale
                p = (C @ pt + r0) if el is c.peg else C.T @ (pt - r0)
                return float(el.E[:, j] @ (p - el.p0))
        k += 1
    return 0.0


SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


def _frames(pose):
    """The contact frames, or the draw discarded where the solved pose makes a contact
    degenerate: a peg edge parallel to the hole edge it touches (SE--/C00 with SE--/TEy0 of
    case 4, unperturbed) touches along a line, and contact_frames refuses the edge-edge
    normal there (MechanicsError, "the two edges are parallel") as it should."""
    try:
        return contact_frames(pose)
    except MechanicsError as exc:
        assert "parallel" in str(exc)  # only that degeneracy is excused
        assume(False)


def _random_motion(data, cfg, pose):
    """Random independent rates (DOF of them, the first normalised to −1) and the motion."""
    names = list(("tx", "ty", "tz") + cfg.param_names)
    rate_names = data.draw(st.permutations(names))[: cfg.dof]
    rates = {n: data.draw(st.floats(-1, 1)) for n in rate_names}
    rates[rate_names[0]] = -1.0
    try:
        return motion(pose, rates)
    except MechanicsError:
        assume(False)


@SETTINGS
@given(st.data())
def test_residuals_normals_velocities(data):
    cfg, pose = random_state(data)
    assert np.abs(cfg.residual(pose.x)).max() / SPEC.scale < 1e-10
    frames = _frames(pose)
    mot = _random_motion(data, cfg, pose)
    for fr, v in zip(frames, mot.unit_velocities, strict=True):
        assert abs(np.linalg.norm(v) - 1) < 1e-12
        ns = fr.normals if fr.normals is not None else (fr.normal,)
        for n in ns:
            assert abs(np.linalg.norm(n) - 1) < 1e-12
            assert abs(float(n @ v)) < 1e-9
            # into the peg: moving the peg point along -n leaves the peg
            assert _into_peg(fr, n)


def _into_peg(fr, n):
    p = fr.point
    l, w, L = SPEC.l, SPEC.w, SPEC.L
    q = p + 1e-4 * SPEC.l * n
    inside = (abs(q[0]) <= l / 2 + 1e-12) and (abs(q[1]) <= w / 2 + 1e-12) and q[2] >= -L - 1e-12
    return inside


@SETTINGS
@given(st.data())
def test_formulations_agree_where_both_certain(data):
    cfg, pose = random_state(data)
    assume(len(cfg.contacts) == 3)
    frames = _frames(pose)
    mot = _random_motion(data, cfg, pose)
    phi = tuple(data.draw(st.floats(0, math.pi / 2)) if fr.normals else None for fr in frames)
    normals = tuple(fr.normals if fr.normals else fr.normal for fr in frames)
    state = StaticsState(np.array([f.point for f in frames]) / SPEC.scale, normals,
                         mot.unit_velocities, SPEC.mu, phi)
    A, d = state.matrices()
    assume(np.linalg.cond(A[:3]) < 1e8)
    f = np.array([data.draw(st.floats(0.01, 2)) for _ in range(3)])
    delta = data.draw(st.floats(-0.2, 0.5).filter(lambda x: abs(x) > 1e-3))
    W = -(A @ f + delta * d)
    F = W[:3]
    nF = np.linalg.norm(F)
    assume(nF > 1e-3)
    W = W / nF
    alpha = math.copysign(math.acos(max(-1, min(1, -W[2]))), 1.0)
    beta = math.atan2(W[1], W[0])
    try:
        a = thesis_point(state, alpha, beta, W[3:])
        reg = thesis_regions(state, alpha, beta, dict(zip(("Mx", "My", "Mz"), W[3:], strict=True)))
    except MechanicsError:  # delta drops out of a row: (a) claims nothing
        assume(False)
    # a row whose delta coefficient h is nearly zero amplifies rounding in delta by 1/h;
    # the 1e-9 consistency tolerance of (a) then measures conditioning, not the formulation
    assume(min(abs(s.h) for s in reg.surfaces) > 1e-6)
    b = lp_check(state, W)
    # (a) sees one common delta; (b) finds the same sliding solution iff delta >= 0
    assert a["consistent"]
    assert b.consistent == (delta >= 0)
    for r in a["rows"].values():  # (a)'s per-row deltas are the one delta
        assert r["delta"] == pytest.approx(delta / nF, abs=1e-8)
    if b.consistent:  # and (b) recovers the unique forces
        assert list(b.forces.values()) == pytest.approx(list(f / nF), abs=1e-6)
        assert all(r["delta"] >= -1e-9 for r in a["rows"].values())
    # a single delta < 0 with mu f + delta > 0 is a static hold (forces inside cones)
    if delta < 0 and np.all(SPEC.mu * f / nF + delta / nF > 1e-3):
        assert b.hold in ("yes", "uncertain")


def test_regions_vectorised_match_pointwise():
    state = tc.state_statics("case1")
    al, be = np.meshgrid(np.linspace(-1.5, 1.5, 7), np.linspace(-1.5, 1.5, 5))
    reg = thesis_regions(state, al, be)
    for i in range(al.shape[0]):
        for j in range(al.shape[1]):
            p = thesis_point(state, al[i, j], be[i, j], (0.1, -0.2, 0.3))
            assert np.allclose([p["forces"][k] for k in state.labels], reg.forces[:, i, j])
            for s in reg.surfaces:
                assert p["rows"][s.row]["surface"] == pytest.approx(reg.values[s.row][i, j])


def test_lp_and_closed_form_forces_agree_on_a_consistent_wrench():
    state = tc.state_statics("case2")
    A, d = state.matrices()
    W = -(A @ np.array([0.3, 0.5, 0.2]) + 0.1 * d)
    b = lp_check(state, W)
    assert b.consistent and b.delta == pytest.approx(0.1, abs=1e-7)
    assert list(b.forces.values()) == pytest.approx([0.3, 0.5, 0.2], abs=1e-7)


def test_an_edge_along_the_hole_corner_edge_is_refused_not_given_a_normal():
    """The draw hypothesis found (case 4's SE--/TEy0 and SE--/C00, tz, a and b at the
    parent's values): the solved pose puts the peg's side edge parallel to the hole's edge
    of that contact; the edge-edge normal is undefined there and contact_frames says so
    rather than return a NaN or arbitrary normal."""
    parent = _parent_point("case4")
    cfg = build_configuration([PARENTS["case4"][i] for i in (0, 1)], SPEC)
    ind = {n: parent.values[n] if n in parent.values else _value_of(cfg, parent, n)
           for n in ("tz", "a", "b")}
    pose = solve_pose(cfg, independent=ind, guess={n: parent.values[n] for n in ("tx", "ty", "tz")})
    with pytest.raises(MechanicsError, match="parallel"):
        contact_frames(pose)
