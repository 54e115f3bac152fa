"""Planar synthesis robust over the declared robot envelope (planner.planar.exact.robust).

Hand-computed and property checks of the pieces: the envelope's corners and their
shrinking, the switch rule's scaling with the turn's speed, the push's tilt feedback
(per-state wrench; the robot-side rule's frame and sign), the simulator applying a
fraction of the force, the report round trip, and plan's exit code when the declared
envelope is not certified.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import shipped_spec
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.robot import robot_from_spec
from planner.planar.exact.robust import (
    SPEED_LADDER,
    RobustEnvelope,
    choose_speed,
    rule_from_run_ons,
)


# --------------------------------------------------------------------------- the envelope's robots
def test_full_envelope_has_the_single_and_joint_mechanics_corners():
    renv = RobustEnvelope.from_robot(robot_from_spec(shipped_spec()), 1.0)
    assert renv.conditions[0] == (1.0, 1.0)
    # nominal, 2 friction ends, 2 damping ends, 4 joint corners
    assert len(renv.conditions) == 9
    assert set(renv.conditions) >= {(0.7, 1.0), (1.3, 1.0), (1.0, 0.5), (1.0, 2.0), (0.7, 0.5), (1.3, 2.0)}
    assert renv.latencies == (0.0, 0.010)
    assert renv.response_times == (0.001, 0.016)
    assert renv.noise == 0.003 and renv.jitter == pytest.approx(0.009)


def test_fraction_zero_is_the_nominal_robot_and_half_is_geometric():
    env = robot_from_spec(shipped_spec())
    nom = RobustEnvelope.from_robot(env, 0.0)
    assert nom.conditions == ((1.0, 1.0),) and nom.latencies == (0.0,) and nom.noise == 0.0
    half = RobustEnvelope.from_robot(env, 0.5, 1.0)
    mus = sorted({c[0] for c in half.conditions})
    assert mus == pytest.approx([math.sqrt(0.7), 1.0, math.sqrt(1.3)])
    assert half.latencies == (0.0, 0.010)  # the switch ranges kept whole


# --------------------------------------------------------------------------- the turn's speed
def _runs(overs, lows, rates):
    return ([np.array([x]) for x in overs], [np.array([x]) for x in lows], [np.array([x]) for x in rates])


@settings(max_examples=40, deadline=None)
@given(lo=st.floats(0.0, 0.05), width=st.floats(0.0, 0.1), speed=st.sampled_from(SPEED_LADDER))
def test_the_switch_band_scales_with_the_turn_speed(lo, width, speed):
    spec = shipped_spec()
    from planner.planar.exact.steps import ExactOptions

    opts = replace(ExactOptions.from_spec(spec), switch_tilt=0.0)
    runs = _runs([lo, lo + width], [lo + width / 2, lo + width + 1e-3], [1.0, 1.0])
    r1 = rule_from_run_ons(runs, spec, opts, 1.0)
    rs = rule_from_run_ons(runs, spec, opts, speed)
    w1 = r1["band"][1][0] - r1["band"][0][0]
    ws = rs["band"][1][0] - rs["band"][0][0]
    # the band is the spread of the run-ons, centred on upright: it scales with the speed
    assert ws == pytest.approx(speed * w1, abs=1e-12)
    assert rs["band"][0][0] == pytest.approx(-rs["band"][1][0], abs=1e-12)


def test_choose_speed_takes_the_fastest_that_fits():
    from planner.planar.exact.steps import ExactOptions
    from planner.planar.exact.switch import residual_bound

    spec = shipped_spec()
    opts = replace(ExactOptions.from_spec(spec), switch_tilt=0.0)
    b = residual_bound(spec, opts)
    # a spread of run-ons 3 bounds wide: its band is 1.5 b at full speed, s × 1.5 b slower
    runs = _runs([0.0, 3 * b], [1e-9, 3 * b + 1e-9], [1.0, 1.0])
    speed, fits = choose_speed(runs, spec, opts, 0.0)
    band = [speed * 3 * b / 2]
    assert fits[0] and band[0] < b
    assert speed == max(s for s in SPEED_LADDER if s * 3 * b / 2 < b)
    # the sensed tilt's noise widens the band on both sides
    speed_n, _ = choose_speed(runs, spec, opts, 0.5 * b)
    assert speed_n <= speed


# --------------------------------------------------------------------------- the push's feedback
@settings(max_examples=30, deadline=None)
@given(tilt=st.floats(-0.3, 0.3), m0=st.floats(-0.05, 0.05), k=st.floats(0.0, 2.0))
def test_tilt_feedback_rule_frame_and_sign(tilt, m0, k):
    from planner.feasibility.sim.geometry import planar_pose_world
    from planner.policy.planar import TiltFeedback, planar_tilt

    _, R = planar_pose_world(0.0, 0.0, tilt)
    assert planar_tilt(R) == pytest.approx(tilt, abs=1e-12)
    f, m = TiltFeedback(0.3, m0, k).wrench(R)
    assert f == pytest.approx([math.sin(0.3), 0.0, -math.cos(0.3)])
    # planar M/F (CCW +) is -m[1] in the peg frame; it turns the peg back toward upright
    assert -m[1] == pytest.approx(m0 - k * tilt)


def test_push_states_are_certified_each_with_its_own_wrench():
    """The grid margin with a gain is the per-state margin at M/F shifted by −k·θ."""
    from contacts.planar.exact import admittance_from_spec, state_margin, wrench_rows
    from planner.planar.exact.segments import _grid_margin, push_states
    from planner.planar.exact.steps import ExactOptions

    spec = shipped_spec()
    opts = ExactOptions.from_spec(spec)
    adm = admittance_from_spec(spec)
    W = wrench_rows(np.array([0.5, 0.7]), np.array([0.02, 0.025]))
    k = 0.3
    sts = push_states(spec, opts, opts.min_push_depth)
    got = _grid_margin(sts, None, spec, adm, W, opts.contact_margin, gain=k)
    want = np.full(2, np.inf)
    for es, mot in sts:
        Ws = W.copy()
        Ws[:, 2] = W[:, 2] - k * es.signed_tilt
        want = np.minimum(want, state_margin(es, mot, spec, adm, Ws, opts.contact_margin))
    assert got == pytest.approx(want)
    # the funnel: the flat state on the right wall is among them, and inner states need not turn back
    assert any(es.label == "flat-R" for es, _ in sts)
    assert any(not mot.tilt_must_fall for _, mot in sts)


# --------------------------------------------------------------------------- the simulator and the report
def test_report_round_trip_of_force_fraction_and_tilt_gain():
    from planner.feasibility.sim.report_io import _planar_step
    from planner.policy.planar import TiltFeedback

    st_ = _planar_step({"alpha": 0.4, "m_over_f": 0.5, "force_fraction": 0.25, "tilt_gain": 10.0},
                       "w", None, False, 0.0254)
    assert st_.fraction == 0.25 and st_.rule is None or isinstance(st_.rule, TiltFeedback)
    assert isinstance(st_.rule, TiltFeedback)
    assert st_.rule.k == pytest.approx(0.254) and st_.rule.m0 == pytest.approx(0.5 * 0.0254)
    plain = _planar_step({"alpha": 0.4, "m_over_f": 0.5}, "w", None, False, 0.0254)
    assert plain.fraction == 1.0 and plain.rule is None


@pytest.mark.parametrize("bad, field", [({"force_fraction": 0}, "force_fraction"),
                                        ({"force_fraction": 1.5}, "force_fraction"),
                                        ({"tilt_gain": -1}, "tilt_gain"),
                                        ({"tilt_gain": float("nan")}, "tilt_gain")])
def test_bad_drive_fields_name_the_field(bad, field):
    from contacts.errors import InputError
    from planner.feasibility.sim.report_io import _planar_step

    with pytest.raises(InputError) as exc:
        _planar_step({"alpha": 0.4, "m_over_f": 0.5, **bad}, "strategy.steps[3].wrench", None, False, 1.0)
    assert field in str(exc.value)


def test_a_step_at_a_fraction_of_the_force_moves_the_free_peg_that_much_slower():
    pytest.importorskip("mujoco")
    from contacts.spatial.rotation import rpy_matrix
    from planner.feasibility.sim.driver import Driver, WrenchStep
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.settings import SimSettings

    spec = shipped_spec()
    moved = {}
    for frac in (1.0, 0.25):
        s = SimSettings(ramp=1e-4, timeout=0.12, lost_time=10.0, stall_time=10.0, response_time=0.001)
        dr = Driver(geometry(spec), s)
        g = dr.geom
        dr.set_pose(np.array([g.opening[0] / 2, 0.0, g.L + 0.05]), rpy_matrix(0.0, 0.0, 0.0))
        res = dr.run([replace(WrenchStep.planar(0.0, 0.0), fraction=frac)], goal_depth=1.0,
                     check_penetration=False)
        t = np.asarray(res.trace.t)
        dep = np.asarray(res.trace.depth)
        k = int(np.searchsorted(t, 0.1))
        moved[frac] = dep[k] - dep[0]
        # the timeout scales with the slowest fraction: the slow run lasts 4 times as long
        assert res.time == pytest.approx(0.12 / frac, rel=0.02)
    # free damped motion: speed fraction × F / c (the lag of 1 ms and the ramp are the same fraction)
    assert moved[0.25] == pytest.approx(0.25 * moved[1.0], rel=1e-3)


# --------------------------------------------------------------------------- plan's exit code
NOMINAL_ONLY = {"latency": 0.0, "response_time": 0.008, "damping_length_factor": 1.0,
                "friction_factor": 1.0, "tilt_noise": 0.0}


def test_plan_exits_3_naming_the_factor_when_the_declared_envelope_is_not_certified(tmp_path):
    from planner.pipelines.plan import plan
    from planner.pipelines.types import PlanRequest

    lines: list[str] = []
    res = plan(PlanRequest(shipped_spec(), str(tmp_path / "wide"), figures=False, progress=False),
               echo=lines.append)
    assert res.exit_code == 3
    text = "\n".join(lines)
    assert "friction_factor" in text and "exit 3" in text
    assert (tmp_path / "wide" / "report.yaml").is_file()  # the strategy is still written


def test_plan_exits_0_on_a_robot_declared_at_its_nominal(tmp_path):
    from planner.pipelines.plan import plan
    from planner.pipelines.types import PlanRequest

    res = plan(PlanRequest(shipped_spec(NOMINAL_ONLY), str(tmp_path / "nominal"), figures=False,
                           progress=False),
               echo=lambda line: None)
    assert res.exit_code == 0


def test_the_controller_damping_length_range_is_certified_as_conditions():
    """controller.rotational_damping_length_range folds into the robots every segment is
    certified on: each length of the range as a damping-length factor, nominal first."""
    from contacts.planar.exact import Admittance, admittance_from_spec
    from planner.planar.exact.steps import plan_exact, strategy_margin

    spec = shipped_spec(NOMINAL_ONLY, "tab-slot-mm")  # default ℓ = L + d = 40 mm
    spec.extra["controller"] = {"rotational_damping_length_range": [30.0, 60.0]}
    adm = admittance_from_spec(spec)
    plan = plan_exact(spec, robust=True)
    assert plan.opts.conditions[0] == (1.0, 1.0)
    assert {(1.0, 0.75), (1.0, 1.5)} <= set(plan.opts.conditions)
    assert plan.steps is not None
    for ell in np.linspace(30.0, 60.0, 5) * spec.scale:
        assert strategy_margin(plan, Admittance(ell, adm.centre)) > 0, ell
    # far outside the range the strategy is not certified: the range is what was checked
    assert strategy_margin(plan, Admittance(0.1 * spec.scale, adm.centre)) <= 0
