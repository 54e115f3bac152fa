"""The complementarity damped Coulomb mode (contacts.spatial.coulomb), cross-checked."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.spatial.coulomb import damped_mode, lemke
from contacts.spatial.statics import wrench_from
from contacts.spec import load_spec
from planner.feasibility.check.spatial import damped_sliding, damping_metric, lcp_sliding
from planner.spatial.graph import model
from planner.spatial.graph.route import start_state
from planner.spatial.graph.states import choose_independent, make_pose

C = np.diag([1.0, 1.0, 1.0, 9.0, 9.0, 9.0])


def _complementary(M, q, z):
    w = M @ z + q
    return w.min() > -1e-9 and z.min() > -1e-12 and np.abs(w * z).max() < 1e-9


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10 ** 6), n=st.integers(1, 8))
def test_lemke_solves_positive_definite_lcps(seed, n):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    M = A @ A.T + 0.1 * np.eye(n)
    q = rng.normal(size=n)
    z = lemke(M, q)
    assert z is not None and _complementary(M, q, z)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10 ** 6), n=st.integers(1, 4), mu=st.floats(0.0, 1.0))
def test_mode_power_balance_and_complementarity(seed, n, mu):
    # W . V = V^T C V + friction dissipation (-f_t . u >= 0), normal forces do no work.
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3))
    nrm = [[x / np.linalg.norm(x)] for x in rng.normal(size=(n, 3))]
    W = rng.normal(size=6)
    m = damped_mode(pts, nrm, mu, C, W)
    assert m.residual < 1e-8
    V = m.twist
    diss = sum(-float(c.friction @ c.velocity) for c in m.contacts)
    assert diss >= -1e-9
    assert W @ V == pytest.approx(V @ C @ V + diss, rel=1e-7, abs=1e-9)
    for c in m.contacts:
        assert np.linalg.norm(c.friction) <= mu * c.normal_forces.sum() + 1e-9
        if c.state == "break":
            assert c.normal_forces.sum() <= 1e-9


def test_block_on_floor_closed_form():
    # One point at (0, 0, -h) on a floor: a pure downward push sticks with g = 1 and no
    # motion but the damped free direction; a sideways push beyond the tipping/sliding
    # limit slides; a pull breaks the contact and the peg moves freely (V = C^-1 W).
    m = damped_mode([[0, 0, -2.0]], [[[0, 0, 1.0]]], 0.5, C, np.array([0, 0, -1.0, 0, 0, 0]))
    assert m.states == ["stick"] and m.normal_totals[0] == pytest.approx(1.0)
    assert np.allclose(m.twist, 0.0, atol=1e-12)
    up = np.array([0.2, 0, 1.0, 0, 0, 0])
    m = damped_mode([[0, 0, -2.0]], [[[0, 0, 1.0]]], 0.5, C, up)
    assert m.states == ["break"] and np.allclose(m.twist, np.linalg.solve(C, up))
    # Sliding without rotation: the contact force exactly cancels tipping about the
    # point only if it slides: |f_t| = mu g on the facet along the push.
    m = damped_mode([[0, 0, -2.0]], [[[0, 0, 1.0]]], 0.5, C, np.array([1.0, 0, -1.0, 0, 0, 0]))
    assert m.states == ["slide"]
    c = m.contacts[0]
    assert np.linalg.norm(c.friction) == pytest.approx(0.5 * c.normal_forces.sum(), rel=1e-9)


SPEC = load_spec("configs/thesis-3d.yaml")


def test_agrees_with_fixed_point_where_it_converges():
    # Thesis Case 1 (three one-normal contacts): where the fixed-point iteration converges
    # with every contact sliding and pressed, the complementarity mode with 64 facets gives
    # the same rates to the polyhedral approximation (cos(pi/64) = 0.9988).
    contacts, x0 = start_state(SPEC)
    cfg = model(contacts, SPEC)
    ind = choose_independent(cfg, x0)
    pose = make_pose(cfg, x0, ind)
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(200):
        W = wrench_from(rng.uniform(-1.2, 1.2), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3, 3))
        rates = dict(zip(ind, rng.uniform(-1, 1, 3), strict=True))
        fp = damped_sliding(pose, rates, SPEC, W)
        if fp["singular"] or not fp["converged"] or min(fp["normal_totals"]) < 0.05:
            continue
        if min(np.linalg.norm(v) for v in fp["contact_velocities"]) < 1e-3:
            continue
        from contacts.spatial.coulomb import pose_mode

        lm = pose_mode(pose, W, damping_metric(SPEC), SPEC.scale, facets=64)
        assert lm.states == ["slide"] * 3
        V = -np.array(fp["twist"])  # damped_sliding's twist is the hole's; the LCP's the peg's
        assert np.allclose(lm.twist, -V, atol=0.02 * np.abs(V).max()), (lm.twist, V)
        compared += 1
    assert compared >= 5


def test_edge_in_corner_alone_has_a_mode():
    # The decisive state of the corner pivot: one side edge in a hole corner, alone.  The
    # fixed-point iteration flips between the edge's two senses; the complementarity mode
    # is found and pivots the peg (the edge sticks in the corner) under a force into the
    # corner with an upright-turning moment.
    from contacts.spatial.kinematics import build_configuration, solve_pose

    cfg = build_configuration((("SE--", "C00"),), SPEC)
    ind = {"tx": -0.2, "ty": 0.2, "tz": 0.0, "a": 0.1 * SPEC.scale}
    names = [k for k in cfg.unknowns if k not in ind]
    pose = solve_pose(cfg, independent=ind)
    mode = lcp_sliding(make_pose(cfg, pose.x, tuple(ind)), {k: 1.0 for k in ind}, SPEC,
                       wrench_from(0.9, math.pi * 1.25, [0.0, 0.0, 0.0]))
    assert mode["residual"] < 1e-8 and names
    assert mode["kept"] and mode["normal_totals"][0] > 0.1
    assert mode["states"][0] in ("stick", "slide")
