"""The planar branch's bottom slide (issue 20: planar-passive at 10 ms of latency).

A peg left of configuration 3 (CL on FB, FR off CR: configuration 4) is where the box
puts a start shifted left, and where the top-surface slide ends when it runs on past its
switch over the robot's latency.  The turn is certified from 3 only: from 4 the peg turns
upright on CL, on the rim, and the push carries it over the hole.  The bottom slide
brings it back into 3 first (planner/planar/exact/segments.py, "4 slide").
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import shipped_spec
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.planar.exact import _J, admittance_from_spec, solve_modes, wrench_rows
from planner.planar.exact.segments import (
    BRANCH_DRIFT,
    bottom_offset,
    branch_bottom_states,
    evaluate_segment,
    slide_top,
)


@pytest.fixture(scope="module")
def passive_plan():
    from planner.planar.exact.steps import plan_exact

    return plan_exact(shipped_spec(name="planar-passive"), with_range=False)


def test_the_plan_has_the_bottom_slide_as_its_third_branch_step(passive_plan):
    p = passive_plan
    names = [s.segments for s in p.steps]
    assert names[:3] == [["1 slide"], ["2 drop"], ["4 slide"]]
    step = p.steps[2]
    assert step.branch and step.switch["contacts"] == ["FR/CR"]
    # three branch motions, each drifting the tilt by at most BRANCH_DRIFT εθ: the 3 slide is
    # certified from that much above the box
    assert p.opts.branch == 3
    assert slide_top(p.opts) == pytest.approx(p.opts.initial_tilt + p.opts.eps_tilt * (1 + 3 * BRANCH_DRIFT))


def test_the_bottom_slide_wrench_slides_the_peg_back_toward_cr_and_the_mirror_does_not(passive_plan):
    """At every certified state the mode keeping CL on FB slides (not sticks) with the peg's
    material moving right at the contact; the damped equations assembled independently
    (planner.feasibility.check.planar.damped_sliding) give the same twist.  Pushing the other
    way (α → −α, M/F → −M/F) is refused, so the certificate can fail."""
    from contacts.planar.model import planar_state
    from planner.feasibility.check.planar import damped_sliding

    p = passive_plan
    spec, step = p.spec, p.steps[2]
    adm = admittance_from_spec(spec)
    W = wrench_rows([step.alpha], [step.m])
    states = branch_bottom_states(spec, p.opts)
    assert len(states) >= 10
    for es in states:
        res = solve_modes(es, spec.mu, adm.matrix(), W)
        assert res.found[0] and res.kind[0] == 1
        c = es.contacts[0]
        assert (_J(c.point) @ res.twist[0])[0] > 0  # the peg moves right over CL
        st4 = planar_state("4", es.tilt, spec, float(c.point[0] + spec.d / 2))
        # the independent assembly is consistent (f >= 0, sliding against friction) in one
        # friction sense, with the same twist ("slides" also asks for config 4's own turn)
        refs = [damped_sliding(st4, spec, step.alpha, step.m, sense=sg) for sg in (1, -1)]
        sliding = [r for r in refs if min(r["forces"]) >= 0 and min(r["speeds"]) > 0]
        assert len(sliding) == 1 and np.allclose(sliding[0]["twist"], res.twist[0], atol=1e-9)
    mirror = wrench_rows([-step.alpha], [-step.m])
    assert evaluate_segment("4 slide", spec, p.opts, adm, mirror).margin[0] <= 0


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 0.05), st.floats(0.008, 0.05))
def test_the_bottom_slide_is_certified_from_as_far_as_the_slide_can_run_on(lat_hi, tau_hi):
    """The states reach past 3 by the top-surface slide's run-on at the free speed over the
    declared latency and response time (and at least 2ε): a longer latency, a longer reach."""
    from planner.planar.exact.steps import ExactOptions, Latency

    robot = {"latency": {"range": [0.0, lat_hi]}, "response_time": {"range": [0.001, tau_hi]}}
    spec = shipped_spec(robot, name="planar-passive")
    opts = ExactOptions.from_spec(spec)
    v = Latency.from_spec(spec).free_speed
    assert opts.overtravel == pytest.approx(v * (lat_hi + tau_hi))
    assert bottom_offset(spec, opts) == pytest.approx(max(2 * spec.uncertainty, v * (lat_hi + tau_hi)))
    o3 = replace(opts, branch=3)
    sts = branch_bottom_states(spec, o3, 2, 3)
    for es in sts:
        s3 = spec.d - spec.D * math.cos(es.tilt)
        s = float(es.contacts[0].point[0] + spec.d / 2)
        assert s3 < s <= min(s3 + bottom_offset(spec, o3), 0.98 * spec.d) + 1e-12


def test_starts_left_of_3_insert_at_10_ms_of_latency_with_the_bottom_slide_and_not_without(tmp_path):
    """Outcome test in the simulator: six starts left of 3 (tilts 0.1-0.2 rad, shifted 1.5
    and 2 ε left of the planned configuration, then lowered onto the hole) at the
    envelope's 10 ms latency corner.  With the bottom slide all six insert; the same
    strategy without it (the two-motion branch, as before) inserts at most two (measured: 0)."""
    pytest.importorskip("mujoco")
    from contacts.planar.model import planar_state
    from contacts.robot import robot_from_spec
    from planner.feasibility.sim.driver import TrialStatus
    from planner.feasibility.sim.envelope import on_robot
    from planner.feasibility.sim.geometry import lift_to_contact, planar_state_world
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.trials import run_record, trial_driver
    from planner.pipelines.plan import plan
    from planner.pipelines.simulate import _trial_plan
    from planner.pipelines.types import PlanRequest

    spec = shipped_spec(name="planar-passive")
    plan(PlanRequest(spec, str(tmp_path / "r"), figures=False, progress=False), echo=lambda s: None)
    rep = load_report(str(tmp_path / "r"))
    tp = _trial_plan(rep, 0)
    tp = on_robot(tp, replace(robot_from_spec(spec).nominal(), latency=0.01), tp.geom.mu, 0)
    steps = list(tp.strategies[0][1])
    assert [s.name for s in steps][2] == "4 slide"
    without = [s for s in steps if s.name != "4 slide"]
    ins = {"with": 0, "without": 0}
    for tilt in (0.1, 0.15, 0.2):
        p, R = planar_state_world(planar_state("3", tilt, spec))
        for k in (1.5, 2.0):
            p1 = lift_to_contact(tp.geom, p + np.array([-k * spec.uncertainty, 0.0, 0.0]), R)
            dr = trial_driver(tp)
            for name, st_ in (("with", steps), ("without", without)):
                out = run_record(tp, dr, st_, p1, R, 0)["outcome"]
                ins[name] += out == TrialStatus.INSERTED
    assert ins["with"] == 6
    assert ins["without"] <= 2
