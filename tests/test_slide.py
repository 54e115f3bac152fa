"""The slide branch (issue 21 item 1, "the corner on the top face"): its poses, its
certificate, where the policy runs it, and what it does in simulation."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from contacts.spatial.kinematics import build_configuration, solve_pose
from contacts.spec import load_spec, spec_from_dict
from planner.feasibility.check.spatial import damping_metric
from planner.feasibility.sim.driver import Driver, TrialStatus
from planner.feasibility.sim.geometry import lift_to_contact
from planner.feasibility.sim.model import geometry
from planner.feasibility.sim.refinement import steps_of
from planner.feasibility.sim.settings import settings_from_spec
from planner.policy.pose import PoseRule
from planner.policy.runtime import Policy
from planner.policy.steps import SwitchKind
from planner.spatial.corner.slide import (
    low_corner_depth,
    needs_slide,
    reach,
    slide_margin,
    slide_poses,
)
from planner.spatial.corner.starts import CornerStart, thesis_angles
from planner.spatial.corner.strategy import (
    SKIP_FRACTION,
    SLIDE_PARAMS,
    orientation_uncertainty,
    plan_corner,
    strategy_steps,
)

BASE = load_spec("configs/thesis-3d.yaml")
# thesis-3d with its start box tripled (issue 21: +-0.06 in)
WIDE = spec_from_dict({"kind": "spatial", "name": "thesis-3d-x3", "units": "in",
                       "peg": {"length": 1.25, "width": 1.0}, "hole": {"length": 1.255, "width": 1.005},
                       "force_distance": 2.0, "mu": 0.5, "uncertainty": 0.06})
START = CornerStart("C00", 0.6, 0.06 * BASE.scale)


@functools.cache
def _plan():
    """The wide box's corner plan (the start search takes seconds: once per process)."""
    return plan_corner(WIDE, damping_metric(WIDE))


def _vt_pose(spec, x: float, y: float, R: np.ndarray, valid: bool = True):
    cfg = build_configuration((("V--", "T"),), spec)
    tx, ty, tz = thesis_angles(R)
    return solve_pose(cfg, independent={"tx": tx, "ty": ty, "tz": tz, "ap1": x, "ap2": y},
                      require_valid=valid)


@settings(max_examples=25, deadline=None)
@given(hs.floats(1e-4, 0.01), hs.floats(-0.01, 0.03))
def test_a_corner_on_the_top_face_is_a_valid_pose_and_one_below_it_is_not(d, y):
    """V/T outside the opening touches the top face; it used to be refused as penetrating
    because the check counted points *on* the rim plane as below it.  Pushed 1e-6 m further
    down at the same place it penetrates, and is still refused."""
    R = START.pose(BASE)[1]
    pose = _vt_pose(BASE, -d, y, R)
    assert pose.valid and abs(pose.points_hole()[0][2]) < 1e-12
    from contacts.spatial.kinematics import _penetration  # the check itself, one level down

    x = pose.x.copy()
    C = pose.C
    x[3:6] = x[3:6] + C @ np.array([0.0, 0.0, 1e-6])  # the hole 1 um up = the peg 1 um down
    assert _penetration(BASE, C, x[3:6], 1e-9 * BASE.l)


def test_the_slide_is_needed_only_when_the_box_reaches_past_the_offset():
    unc = orientation_uncertainty(WIDE)
    assert needs_slide(WIDE, START, unc)
    far = CornerStart("C00", 0.6, 1.2 * reach(WIDE, unc))  # offset beyond the box's reach
    assert not needs_slide(WIDE, far, unc)


def test_the_slide_certificate_refuses_a_push_away_from_the_hole():
    """The certified slide: the corner keeps the face, moves into the opening along both
    axes, and the tilt drifts by less than half over the longest slide.  The pivot's own
    rule (force toward the hole corner) is refused, and so is a push too steep to slide."""
    unc = orientation_uncertainty(WIDE)
    C = damping_metric(WIDE)
    poses = slide_poses(WIDE, START, unc)
    assert len(poses) == 9
    good = slide_margin(WIDE, poses, PoseRule(-1.1, -0.25 * WIDE.L), C, START, unc)
    assert good["margin"] > 0 and good["slide"] > 0 and good["drift"] > 0
    away = slide_margin(WIDE, poses, PoseRule(1.0, 2.0 * WIDE.L), C, START, unc)
    assert away["margin"] <= 0 and away["slide"] <= 0
    steep = slide_margin(WIDE, poses, PoseRule(-0.2, 0.0), C, START, unc)  # inside the cone
    assert steep["slide"] <= 1e-9


def test_plan_adds_a_certified_slide_as_a_branch_and_keeps_it_first():
    cp = _plan()
    assert cp.slide is not None and cp.slide["certified"]
    assert set(SLIDE_PARAMS) <= set(cp.params) and cp.params["alpha_0"] < 0
    depth = low_corner_depth(WIDE, cp.start)
    assert 0 < cp.params["slide_depth"] < depth
    steps = strategy_steps(cp.params, WIDE)
    assert [s["name"] for s in steps] == ["slide", "pivot", "re-aim", "free push"]
    assert steps[0]["branch"] and steps[0]["certified_by"] == "mechanics"
    sim = steps_of(cp.params, WIDE)
    assert sim[0].skip_at_start and sim[0].until.kind == SwitchKind.LOW_DEPTH
    assert not any(s.skip_at_start for s in sim[1:])
    # a box that keeps the corner in the opening: no slide, the three steps as before
    loose = load_spec("configs/loose-3d.yaml")
    small = plan_corner(loose, damping_metric(loose))
    assert small.slide is None and not set(SLIDE_PARAMS) & set(small.params)


def _start(spec, p, R, dx: float, dy: float):
    """The start shifted by (dx, dy) (m) and lowered onto the hole, as the trials start."""
    g = geometry(spec, min(spec.l, spec.w) / 2)
    return lift_to_contact(g, p + np.array([dx, dy, 0.0]), R), R


def test_the_policy_skips_the_slide_in_the_opening_and_runs_it_on_the_face():
    cp = _plan()
    p, R, _ = cp.start.pose(WIDE)
    sim = steps_of(cp.params, WIDE)
    loc = np.array([[sx * WIDE.l / 2, sy * WIDE.w / 2, -WIDE.L] for sx in (1, -1) for sy in (1, -1)])
    pol = Policy(sim, loc)
    assert pol.start(*_start(WIDE, p, R, 0.0, 0.0)).step == 2  # the planned start: the pivot
    off = 2 * cp.start.offset  # the low corner past both walls, on the top face
    assert pol.start(*_start(WIDE, p, R, -off, -off)).step == 1
    # in the opening but shallower than the slide's end depth: skipped all the same (the
    # slide is certified on the top face only); on the rim plane within 1 % of its skip
    # depth: not skipped
    end = cp.params["slide_depth"]
    depth = low_corner_depth(WIDE, cp.start)
    for below, step in ((0.5 * end, 2), (0.01 * SKIP_FRACTION * end, 1)):
        assert pol.start(p + np.array([0.0, 0.0, depth - below]), R).step == step
    # the robot's document keeps the skip condition
    from planner.policy.document import policy_document, policy_from_document

    back = policy_from_document(policy_document(pol, "spatial"))
    assert back.steps[0].skip_when == sim[0].skip_when and sim[0].skip_when is not None


@pytest.mark.parametrize("dx, dy", [(-0.12, -0.12), (-0.1, 0.0), (0.0, -0.1)])
def test_a_start_on_the_top_face_inserts_with_the_slide_and_is_lost_without(dx, dy):
    """Outcome test (inserted = every corner in the opening at the goal depth): from a start
    whose low corner is on the top face past one wall or both, the plan with its slide
    inserts; the same steps without it push the peg away from the hole."""
    cp = _plan()
    p, R, _ = cp.start.pose(WIDE)
    goal = min(WIDE.l, WIDE.w) / 2
    p0, R0 = _start(WIDE, p, R, dx * WIDE.scale, dy * WIDE.scale)
    dr = Driver(geometry(WIDE, goal), settings_from_spec(WIDE))
    with_slide = list(steps_of(cp.params, WIDE))
    dr.set_pose(p0, R0)
    assert dr.run(with_slide, goal).status == TrialStatus.INSERTED
    dr.set_pose(p0, R0)
    assert dr.run(with_slide[1:], goal).status != TrialStatus.INSERTED


def test_refinement_keeps_the_slide_it_does_not_tune(monkeypatch):
    from planner.feasibility.sim import refinement as oracle

    seen = []

    def fake(spec, start, pop, accepted, pool=None, workers=1, tick=None, robots=None, fixed=None):
        seen.append(dict(fixed))
        return [len(robots or [None] * oracle.K_STARTS)] * len(pop)  # every candidate passes

    monkeypatch.setattr(oracle, "_score_population", fake)
    cp = _plan()
    params, _ = oracle.refine(WIDE, cp.start.pose(WIDE)[:2], cp.params, [], workers=1)
    assert {k: params[k] for k in SLIDE_PARAMS} == {k: cp.params[k] for k in SLIDE_PARAMS}
    # kept as they are too: the recovery's lean direction (the family's hole corner)
    assert seen and all(set(s) == {*SLIDE_PARAMS, "toward_x", "toward_y"} for s in seen)
    assert (params["toward_x"], params["toward_y"]) == (cp.params["toward_x"], cp.params["toward_y"])


def test_a_report_slide_reads_back_as_a_branch(tmp_path):
    from planner.feasibility.sim.report_io import _wrench_step

    cp = _plan()
    st = strategy_steps(cp.params, WIDE)[0]
    step = _wrench_step(st, 0, WIDE)
    assert step.skip_at_start and step.until.kind == SwitchKind.LOW_DEPTH
    assert step.until.depth == pytest.approx(cp.params["slide_depth"])
    from contacts.errors import InputError

    with pytest.raises(InputError, match="branch step must have a switch condition"):
        _wrench_step({**st, "switch_condition": None}, 0, WIDE)


def test_the_report_says_which_starts_of_the_box_have_a_step():
    """Coverage by geometry (issue 21 item 4): the tripled box puts many starts' low corner
    on the top face; with the slide every class has a step, without it those are named as
    uncovered, and the fractions add up to the samples drawn."""
    from planner.feasibility.sim.coverage import spatial_start_coverage

    cp = _plan()
    p, R, _ = cp.start.pose(WIDE)
    unc = orientation_uncertainty(WIDE)
    cov = spatial_start_coverage(WIDE, (p, R), unc, True, n=120)
    assert sum(cov["by_configuration"].values()) == 120
    assert cov["by_configuration"]["corner on top surface"] > 20 and cov["covered_fraction"] == 1
    bare = spatial_start_coverage(WIDE, (p, R), unc, False, n=120)
    top = bare["by_configuration"]["corner on top surface"]
    assert bare["uncovered_fraction"] == pytest.approx(top / 120, abs=1e-9)
    assert list(bare["uncovered"]) == ["corner on top surface"]


def test_a_box_wider_than_any_covering_offset_falls_back_to_the_clearance_and_the_slide():
    """industreal at 1 mm and 0.02 rad (issue 21's FORGE box): no family whose offset covers
    the box has a valid, certified pivot in an 8.144 mm hole, so the offsets are scaled by
    the clearance, and the plan is kept because its slide is certified for the starts that
    then land on the top face.  The shipped boxes never take this path."""
    forge = spec_from_dict({"kind": "spatial", "name": "industreal-forge", "units": "mm",
                            "peg": {"length": 7.964, "width": 6.910},
                            "hole": {"length": 8.144, "width": 7.090}, "force_distance": 50.0,
                            "mu": 0.3, "uncertainty": 1.0, "orientation_uncertainty": 0.02})
    from planner.spatial.corner.starts import choose_start

    C = damping_metric(forge)
    assert choose_start(forge, C, forge.uncertainty, 0.02) is None
    cp = plan_corner(forge, C)
    assert cp is not None and cp.offsets_by_clearance and cp.slide["certified"]
    assert cp.start.offset < forge.uncertainty and cp.margin["margin"] > 0
    assert not _plan().offsets_by_clearance
    from planner.spatial.corner.strategy import build_corner_report, corner_markdown

    rep = build_corner_report(forge, cp, C)
    assert rep["initial_condition"]["offsets_scaled_by"] == "clearance"
    assert "multiples of the clearance" in corner_markdown(rep)
    from planner.pipelines.spatial_corner import _coverage

    rep["start_coverage"] = _coverage(forge, cp, 0.02)
    assert rep["start_coverage"]["by_configuration"]["corner on top surface"] > 0
    assert "with the low corner on the top face (the slide)" in corner_markdown(rep)
