"""The corner path (planner.spatial.corner.path): the configuration-graph search from the
corner-first start, the margin score and the wedge filter."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from contacts import elements as E
from contacts.spec import load_spec
from planner.feasibility.check.spatial import damping_metric
from planner.policy.pose import PoseRule
from planner.spatial.corner.path import (
    FREE,
    active_step,
    search_corner_path,
    state_margin,
    wedge_reason,
    world_rotation,
)
from planner.spatial.corner.starts import CornerStart, config_pose, pivot_margin
from planner.spatial.corner.strategy import plan_corner
from planner.spatial.graph import Transition, canonical, model, project, valid_pose
from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS, margin_cost, score
from planner.spatial.graph.witness import witness

SPEC = load_spec("configs/thesis-3d.yaml")
C = damping_metric(SPEC)


@pytest.fixture(scope="module")
def found():
    cp = plan_corner(SPEC, C)
    return cp, search_corner_path(SPEC, cp.start, cp.params, C)


def test_search_from_the_corner_start_finds_pivot_flush_free(found):
    cp, (graph, res, (start, _x0)) = found
    assert res.paths, "no path from the corner start"
    p = res.paths[0]
    confs = [c or FREE for c in p.configurations]
    side, corner = start[0]
    assert confs[0] == f"{side}/{corner}"  # the side edge in the hole corner
    assert confs[-1] == FREE and p.transitions[-1].kind in ("in the hole", "released upright")
    # every state before the free peg keeps the side edge in the corner (the pivot)
    assert all((side, corner) in c for c in p.contacts[:-1])
    # some state has a second side edge flush on a near top edge of that corner
    near = {te.name for te in E.top_edges_at(corner)}
    flush = [c for c in p.contacts if any(pe.startswith("SE") and pe != side and he in near
                                          for pe, he in c)]
    assert flush
    # the strategy's steps in order along the path: pivot first, then re-aim, free push last
    steps = [t.extra["step"] for t in p.transitions]
    assert p.transitions[0].extra["steps_along"] == ["pivot"]
    assert "re-aim" in steps
    assert steps.index("re-aim") > 0
    # every transition carries its exact margin and a non-negative margin score
    for t, s in zip(p.transitions, p.scores, strict=True):
        assert "margin" in t.extra and 0.0 <= s["margin"] <= 1.0
    assert res.forbidden == ()


def test_state_margin_of_the_corner_state_is_the_pivot_margin(found):
    cp, _ = found
    _, R, t = cp.start.pose(SPEC)
    pose = config_pose(SPEC, cp.start.corner, R, t)
    rule = active_step(R, cp.params)[1]
    mine = state_margin(SPEC, canonical((("SE--", cp.start.corner),)), pose.x, rule, C)
    theirs = pivot_margin(SPEC, [(R, pose)], rule, C)
    assert mine["margin"] == pytest.approx(theirs["margin"], rel=1e-9, abs=1e-12)


def test_margin_term_prefers_the_larger_certified_margin():
    src = canonical((("SE--", "C00"),))
    x = np.zeros(7)

    def t(m):
        return Transition(src, src, "contact made", "", x, x, 0.0, extra={"margin": m})

    big, small, bad = t(0.6), t(0.1), t(-0.2)
    assert margin_cost(big, SPEC) < margin_cost(small, SPEC) < margin_cost(bad, SPEC) == 1.0
    assert score(big, SPEC, DEFAULT_WEIGHTS)["total"] < score(small, SPEC, DEFAULT_WEIGHTS)["total"]
    # the weight scales it, and no margin (the thesis search) costs nothing
    w = {**DEFAULT_WEIGHTS, "margin": 0.0}
    assert score(big, SPEC, w)["total"] == score(small, SPEC, w)["total"]
    assert margin_cost(Transition(src, src, "contact made", "", x, x, 0.0), SPEC) == 0.0


def _two_point_state(spec):
    """The peg deep in the hole, tilted about the clearance: its bottom vertex V-- on the
    near wall Sx0, its side edge SE++ on the far top edge TExl (opposite walls)."""
    c = canonical((("SE++", "TExl"), ("V--", "Sx0")))
    cfg = model(c, spec)
    names = cfg.unknowns
    g = witness(c, spec)
    g[:3] = (0.003, 0.0, 0.0)
    y = project(cfg, g, {0: 0.003, 2: 0.0, names.index("bp1"): spec.wp - (spec.wp - spec.w) / 2,
                         names.index("bp2"): 0.3 * spec.scale})
    assert y is not None and not valid_pose(cfg, y)
    return c, y


def test_wedge_filter_forbids_a_wedge_and_allows_a_non_wedge():
    spec = dataclasses.replace(SPEC, mu=1.0)  # a friction large enough to wedge there
    c, y = _two_point_state(spec)
    tilt = math.acos(world_rotation(y)[2, 2])
    push = PoseRule(-tilt, 0.0)  # pushed down the peg's own axis
    why = wedge_reason(spec, c, y, push)
    assert why and why.startswith("wedged") and "x0/xl" in why
    # the same state pulled up is not held: allowed
    assert wedge_reason(spec, c, y, PoseRule(math.pi, 0.0)) is None
    # at the thesis's friction the same push is not held either
    c2, y2 = _two_point_state(SPEC)
    assert wedge_reason(SPEC, c2, y2, PoseRule(-tilt, 0.0)) is None
    # a corner state (walls x0 and y0, not opposite) is never a wedge candidate
    s = CornerStart("C00", 0.5, 0.05 * SPEC.scale)
    _, R, t = s.pose(SPEC)
    assert wedge_reason(SPEC, canonical((("SE--", "C00"),)),
                        config_pose(SPEC, "C00", R, t).x, push) is None


def test_the_search_does_not_expand_a_forbidden_state(found, monkeypatch):
    import planner.spatial.corner.path as cpath

    cp, (_g, res0, _s) = found
    first = res0.paths[0].contacts[1]  # the first state the pivot reaches
    monkeypatch.setattr(cpath, "wedge_reason", lambda spec, contacts, x, rule: (
        "wedged (test)" if contacts == first else None))
    _g2, res, _s2 = search_corner_path(SPEC, cp.start, cp.params, C)
    assert [w for _t, w in res.forbidden] == ["wedged (test)"]
    assert all(first not in p.contacts for p in res.paths)


def test_corner_report_has_the_path_and_maps_the_steps(found):
    from planner.spatial.corner.strategy import build_corner_report, corner_markdown

    cp, _ = found
    r = build_corner_report(SPEC, cp, C)
    assert {"initial_condition", "start_search", "strategy", "status"} <= set(r)  # kept
    path = r["path"]
    assert path["found"] and path["configurations"][0] == r["initial_condition"]["configuration"]
    assert path["configurations"][-1] == FREE
    assert len(path["transitions"]) == len(path["configurations"]) - 1
    for row in path["transitions"]:
        assert {"kind", "event", "scores", "margin", "step_at_target"} <= set(row)
        assert set(row["scores"]) == set(DEFAULT_WEIGHTS) | {"total"}
    steps = path["steps"]
    assert steps["pivot"][0] == {"index": 0, "configuration": path["configurations"][0]}
    assert steps["free push"][-1]["configuration"] == FREE
    assert steps["re-aim"] and all(
        a["index"] <= b["index"] for a, b in zip(steps["pivot"], steps["re-aim"], strict=False))
    md = corner_markdown(r)
    assert "## Path found by the search" in md and f"| `{FREE}` |" in md
