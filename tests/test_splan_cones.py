"""Velocity error cones (3.76-3.81, Fig. 3.32) recomputed from the mechanics, and their
use in the search (empty cone -> transition rejected)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from contacts.spec import load_spec
from planner.spatial.graph import GraphBuilder, model, node_id, param_index, project
from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS
from planner.spatial.graph.route import start_state
from planner.spatial.graph.search import k_best_paths
from planner.spatial.graph.states import error_cone, max_eps

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def thesis_search():
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    start, x0 = start_state(spec)
    res = k_best_paths(GraphBuilder(spec), start, x0, 3, DEFAULT_WEIGHTS,
                       eps=spec.uncertainty)
    return spec, res


def test_case1_cone_guarantees_the_corner_first_from_every_box_corner(thesis_search):
    """Case 1 -> 2 (3.77-3.80): from every corner of the +-eps box of (a', b, c') the exact
    motion at the cone's centre rates reaches c' = 0 with every other contact parameter
    still on its element (nonlinear check, not the linearized model)."""
    spec, res = thesis_search
    p = res.paths[0]
    t = p.transitions[0]
    cfg = model(t.source, spec)
    eps = spec.uncertainty
    cone = error_cone(cfg, p.start_x, t, eps)
    assert not cone["empty"] and cone["event_parameter"] == "cp"
    names = cfg.unknowns
    ind = cone["independent"]
    k = names.index("cp")
    rates = np.array([cone["center"][n] for n in ind])
    for signs in itertools.product((-1.0, 1.0), repeat=len(ind)):
        start = {names.index(n): p.start_x[names.index(n)] + s * eps
                 for n, s in zip(ind, signs, strict=True)}
        x = project(cfg, p.start_x, start)
        assert x is not None
        travel = abs(x[k] - t.bound[1])  # unit event rate: dt = c'_0 (3.78)
        for f in np.linspace(0.05, 1.0, 20):
            x = project(cfg, x, {names.index(n): v + r * travel * f for (n, v, r) in
                                 zip(ind, [start[names.index(n)] for n in ind], rates,
                                     strict=True)})
            assert x is not None
            for i, side, j, kk in param_index(cfg):
                if kk == k:
                    continue
                c = cfg.contacts[i]
                el = c.peg if side == "peg" else c.hole
                assert el.lower[j] - 1e-9 <= x[kk] <= el.upper[j] + 1e-9, (signs, f, names[kk])
        assert abs(x[k] - t.bound[1]) < 1e-9


def test_rejected_transitions_have_empty_cones_and_are_not_used(thesis_search):
    spec, res = thesis_search
    assert res.rejected  # the rule is active on this spec
    used = {(node_id(t.source), node_id(t.target), t.kind) for p in res.paths
            for t in p.transitions}
    for t, why, x in res.rejected:
        c = error_cone(model(t.source, spec), x, t, spec.uncertainty)
        assert c["empty"] and why
        # the same move may be kept from another entry pose, never with an empty cone
        if (node_id(t.source), node_id(t.target), t.kind) in used:
            for p in res.paths:
                xe = p.start_x
                for u in p.transitions:
                    if (u.source, u.target, u.kind) == (t.source, t.target, t.kind):
                        assert not error_cone(model(u.source, spec), xe, u,
                                              spec.uncertainty)["empty"]
                    xe = u.target_x


def test_every_cone_of_the_found_paths_is_non_empty_and_max_eps_is_tight(thesis_search):
    spec, res = thesis_search
    for p in res.paths:
        x = p.start_x
        for t in p.transitions:
            if t.bound is not None:
                assert not error_cone(model(t.source, spec), x, t, spec.uncertainty)["empty"]
            x = t.target_x
    p = res.paths[0]
    m = max_eps(p, spec)
    assert m >= spec.uncertainty

    def any_empty(eps):
        x = p.start_x
        out = False
        for t in p.transitions:
            if t.bound is not None:
                out |= error_cone(model(t.source, spec), x, t, eps)["empty"]
            x = t.target_x
        return out

    assert not any_empty(0.99 * m)
    if m < 0.5 * max(spec.l, spec.w):
        assert any_empty(1.01 * m + 1e-9 * spec.l)


def test_adaptive_states_bisect_where_regions_change(thesis_search):
    """refine_states: tol 1 adds nothing, tol 0 with one level adds one valid midpoint per
    same-configuration pair; every added state lies between its neighbours."""
    from contacts.spatial.kinematics import check_validity
    from planner.spatial.graph.states import refine_states, region_change, states_for_path
    from planner.spatial.thesis.strategy import alpha_beta_grid, state_region

    spec, res = thesis_search
    A, B = alpha_beta_grid(21)
    cap = 3 * spec.to_display(spec.L + max(spec.l, spec.w))
    states, _ = states_for_path(res.paths[0], spec, spec.uncertainty, 0.02 * spec.scale)
    regions = [state_region(s, A, B, cap) for s in states]

    def fn(s):
        return state_region(s, A, B, cap)

    s1, _ = refine_states(states, regions, fn, tol=1.0)
    assert len(s1) == len(states)
    s0, r0 = refine_states(states, regions, fn, tol=0.0, max_depth=1)
    pairs = sum(1 for i in range(len(states) - 1)
                if states[i].config_id == states[i + 1].config_id
                and region_change(regions[i], regions[i + 1]) > 0)
    added = [i for i, s in enumerate(s0) if s.role == "intermediate"]
    assert 0 < len(added) <= pairs
    for i in added:
        m, a, b = s0[i], s0[i - 1], s0[i + 1]
        assert a.config_id == m.config_id == b.config_id
        assert check_validity(m.pose.config, m.pose.x) == ()
        names = m.pose.config.unknowns
        for n in m.independent:
            k = names.index(n)
            assert min(a.pose.x[k], b.pose.x[k]) - 1e-12 <= m.pose.x[k] <= \
                max(a.pose.x[k], b.pose.x[k]) + 1e-12
        assert r0[i].mask.shape == A.shape


def test_corner_phi_is_a_local_area_maximum_at_pi_over_32(thesis_search):
    """§3.5.2 cross-section: the chosen phi of every edge-corner contact keeps at least the
    contact-keeping area of every PHIS grid combination and of each one-corner step of
    pi/32 from it (recomputed with the statics)."""
    import math

    from contacts.errors import InputError, MechanicsError
    from contacts.spatial.statics import statics_state
    from planner.spatial.graph.states import states_for_path
    from planner.spatial.thesis.strategy import PHIS, alpha_beta_grid, region_arrays, state_region

    spec, res = thesis_search
    A, B = alpha_beta_grid(31)
    cap = 3 * spec.to_display(spec.L + max(spec.l, spec.w))
    states, _ = states_for_path(res.paths[0], spec, spec.uncertainty, 0.02 * spec.scale)

    def area(s, phi):
        try:
            return float(region_arrays(statics_state(s.pose, s.rates, phi), A, B, cap)[0].mean())
        except (InputError, MechanicsError):
            return -1.0

    checked = 0
    for s in states:
        corner = [i for i, c in enumerate(s.pose.config.contacts) if c.kind == "edge-corner"]
        if len(corner) != 1:
            continue
        reg = state_region(s, A, B, cap)
        if reg.sectioned or reg.statics is None:
            continue
        c = corner[0]
        best = area(s, reg.phi)
        assert math.isclose(best, reg.area_fraction)
        for p in PHIS:
            assert area(s, {c: p}) <= best + 1e-12
        for d in (-math.pi / 32, math.pi / 32):
            p = min(max(reg.phi[c] + d, 0.0), math.pi / 2)
            assert area(s, {c: p}) <= best + 1e-12
        checked += 1
    assert checked >= 2


def test_case1_cone_at_zero_uncertainty_is_eq_3_80(thesis_search):
    """At eps = 0 the Case 1 cone's lower rate bounds of the independent hole parameters are
    3.80's -q0/c'0 (q0 the parameter's start value, c'0 the event parameter's), e.g.
    a' of BEy-/TExl: -0.2666/0.1478 = -1.804 (no dependent parameter binds first)."""
    spec, res = thesis_search
    p = res.paths[0]
    t = p.transitions[0]
    cfg = model(t.source, spec)
    cone = error_cone(cfg, p.start_x, t, 0.0)
    names = cfg.unknowns
    c0 = p.start_x[names.index(cone["event_parameter"])]
    for n in cone["free"]:
        q0 = p.start_x[names.index(n)]
        assert cone["bounds"][n][0] == pytest.approx(-q0 / c0, rel=1e-6), n
    assert cone["bounds"]["bp"][0] == pytest.approx(-0.2666 / 0.1478, abs=2e-3)
