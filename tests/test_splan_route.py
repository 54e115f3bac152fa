"""3-D planner route into the hole: the thesis path's strategy recomputed from the mechanics.

Every claim is recomputed from contacts.* (poses, normals, statics), not read from the
report: the multi-step chain covers the whole path, each wrench slides every state of its
segment, the switch conditions hold, and no state of the path is a degenerate (parallel
edge) contact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from contacts.spatial.contact_frames import contact_frames
from contacts.spatial.kinematics import check_validity, rpy_matrix
from contacts.spatial.statics import statics_state, thesis_point
from contacts.spec import load_spec
from planner.spatial.graph import (
    MIN_EDGE_ANGLE,
    bottom_vertex_heights,
    canonical,
    fast,
    model,
    node_id,
)
from planner.spatial.graph.route import Options, plan

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def thesis():
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    # the thesis's route and its delta-model strategy (the default exact formulation
    # certifies no complete strategy from Case 1: tests/test_spatial_exact.py)
    opts = Options.from_spec(spec, {"formulation": "thesis"})
    return spec, opts, plan(spec, opts)


def _slides(state, phi, w) -> dict:
    st = statics_state(state.pose, state.rates, phi)
    return thesis_point(st, w.alpha, w.beta, w.moments)


def test_vectorised_equations_match_the_mechanics():
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    rng = np.random.default_rng(0)
    for contacts in ((("SE-+", "TEx0"), ("SE--", "C00"), ("V++", "Syw")),
                     (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "C0w"))):
        cfg = model(canonical(contacts), spec)
        for _ in range(5):
            x = rng.normal(size=len(cfg.unknowns)) * 0.3
            r, J = fast(cfg).both(x)
            assert np.allclose(r, cfg.residual(x), atol=1e-15)
            assert np.allclose(J, cfg.jacobian(x), atol=1e-15)


def test_thesis_strategy_complete_and_every_wrench_slides_its_segment(thesis):
    spec, opts, (_, _, plans, _) = thesis
    p = plans[0]
    assert p.single is None  # the report's "no single step": recomputed below
    assert p.steps and p.steps[0].first == 0 and p.steps[-1].last == len(p.states) - 1
    for a, b in zip(p.steps, p.steps[1:], strict=False):
        assert b.first == a.last + 1  # segments tile the path
    for s in p.steps:
        for i in range(s.first, s.last + 1):
            res = _slides(p.states[i], p.regions[i].phi, s.wrench)
            assert res["contacts_kept"], (i, res["forces"])
            assert res["slides"], (i, res["rows"])


def test_no_single_wrench_slides_every_state(thesis):
    """Each step's own wrench fails somewhere outside its segment (else one step would do)."""
    _, _, (_, _, plans, _) = thesis
    p = plans[0]
    for s in p.steps:
        outside = [i for i in range(len(p.states)) if not s.first <= i <= s.last]
        assert any(not (r := _slides(p.states[i], p.regions[i].phi, s.wrench))["slides"]
                   or not r["contacts_kept"] for i in outside)


def test_switch_conditions_recomputed(thesis):
    """§3.5.4: at a switch state the closing wrench keeps every contact (primary);
    the reported jam flag is what the statics say there."""
    _, _, (_, _, plans, _) = thesis
    p = plans[0]
    for s in p.steps[:-1]:
        k = s.switch_state
        assert k == s.last + 1
        res = _slides(p.states[k], p.regions[k].phi, s.wrench)
        assert res["contacts_kept"] == s.switch_keeps_contacts
        assert s.switch_keeps_contacts  # the planner found a contact-keeping switch
        assert (not res["slides"]) == s.switch_jams


def test_path_states_are_non_degenerate_and_enter_the_hole(thesis):
    spec, _, (_, _, plans, _) = thesis
    p = plans[0]
    for st in p.states:
        cfg = st.pose.config
        assert check_validity(cfg, st.pose.x) == ()
        C = rpy_matrix(*st.pose.x[:3])
        for c in cfg.contacts:
            if c.kind == "edge-edge":
                s = np.linalg.norm(np.cross(c.peg.direction, C @ c.hole.direction))
                assert s >= MIN_EDGE_ANGLE, (st.config_id, c.peg.name, c.hole.name)
        contact_frames(st.pose)  # every normal defined (raises on parallel edges)
    # the path's last transition turns an edge-edge contact into vertex-face with the
    # vertex below the rim (issue 4 item 1)
    last = p.path.transitions[-1]
    new = set(last.target) - set(last.source)
    assert any(a.startswith("V") and b.startswith("S") for a, b in new)
    assert all(z < 0 for z in bottom_vertex_heights(spec, last.target_x).values())


def test_thesis_case_sets_on_the_chosen_path(thesis):
    """Cases 1, 2, 3 and 4 (Appendix C contact sets) appear in order on the chosen path."""
    _, _, (_, _, plans, _) = thesis
    ids = list(plans[0].path.configurations)
    cases = [canonical(c) for c in (
        (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "TEx0")),
        (("BEy-", "TExl"), ("SE--", "TEy0"), ("BEx-", "C0w")),
        (("BEy-", "TExl"), ("SE--", "C00"), ("BEx-", "C0w")),
        (("SE--", "C00"), ("SE-+", "TEx0"), ("V++", "Syw")))]
    pos = [ids.index(node_id(c)) for c in cases]
    assert pos == sorted(pos)


def test_square_peg_route_slides_validly_into_the_hole():
    """configs/square-peg.yaml (no code specific to it): a path reaches the goal, and each
    bound event's pose is reached by a valid sliding path from the entry pose -- re-followed
    here at twice the planner's resolution, every pose checked by the mechanics."""
    from planner.spatial.graph import GraphBuilder, project, valid_pose
    from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS
    from planner.spatial.graph.route import start_state
    from planner.spatial.graph.search import k_best_paths

    spec = load_spec(ROOT / "configs" / "square-peg.yaml")
    start, x0 = start_state(spec)
    res = k_best_paths(GraphBuilder(spec), start, x0, 1, DEFAULT_WEIGHTS)
    assert res.paths, "no route into the hole for the square peg"
    p = res.paths[0]
    assert all(z < 0 for z in bottom_vertex_heights(spec, p.transitions[-1].target_x).values())
    # the last move (V++ reaching TEyw) needs the event-set continuation (two unknowns)
    assert any(len(t.extra.get("continuation", ())) == 2 for t in p.transitions)
    x = p.start_x
    for t in p.transitions:
        cfg = model(t.source, spec)
        if t.bound is not None:
            k, bound, _ = t.bound
            assert abs(t.event_x[k] - bound) < 1e-9 * spec.l
            # the continuation the planner followed (unknowns moved linearly), if any
            held = t.extra.get("continuation", ())
            xc = x.copy()
            for n in range(1, 41 if held else 1):
                f = n / 40
                xc = project(cfg, xc, {kk: x[kk] + (t.event_x[kk] - x[kk]) * f for kk in held})
                assert xc is not None and valid_pose(cfg, xc) == (), (node_id(t.source), n)
        assert check_validity(model(t.target, spec), t.target_x) == ()
        x = t.target_x


def test_pending_events_lower_bound_their_transitions(thesis):
    """Lazy events are queued at a lower bound of their cost: every transition a resolved
    pending event gave scores at least that bound (so the search pops real labels in the
    order of eager expansion), and the A* estimate is consistent along every found path
    (h(u) <= score(u -> v) + h(v), h = 0 at the goal)."""
    from planner.spatial.graph.heuristics import score
    from planner.spatial.graph.search import cost_to_go, pending_lower_bound

    spec, opts, (builder, _, _, _) = thesis
    checked = 0
    for _out, pending in builder._cache.values():
        for p in pending:
            if not p.resolved:
                continue
            lb = pending_lower_bound(p, spec, opts.weights, (), (), 1)
            for t in p.resolved:
                assert t.move >= p.min_move - 1e-12
                assert score(t, spec, opts.weights)["total"] + cost_to_go(t.target, opts.weights) \
                    >= lb - 1e-12
                checked += 1
    assert checked > 0
    for p in _plans_of(thesis):
        for t in p.path.transitions:
            assert cost_to_go(t.source, opts.weights) <= score(t, spec, opts.weights)["total"] + \
                cost_to_go(t.target, opts.weights) + 1e-12
        assert cost_to_go(p.path.contacts[-1], opts.weights) == 0


def _plans_of(thesis):
    return thesis[2][2]
