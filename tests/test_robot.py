"""The declared robot (spec ``robot:``) and its injection into the simulator.

The injection tests are hand-computed cases on a free peg (no contact, far above
the hole): under a constant wrench the damped peg's speed relaxes to v = F / c with
time constant tau = m / c, so after the load is on, its displacement lags the
ideal v t by v tau; a wrench change decided at a switch takes effect ``latency``
later, so the peg runs on by v * latency more than without it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import shipped_spec
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.errors import InputError
from contacts.robot import RobotEnvelope, robot_from_spec
from planner.feasibility.sim.envelope import covered_box, wilson_lower


def test_defaults_are_the_issue_envelope():
    env = robot_from_spec(shipped_spec())
    assert env.sensing_period == 1e-3
    assert (env.latency.nominal, env.latency.low, env.latency.high) == (0.0, 0.0, 0.010)
    assert env.response_time.nominal == pytest.approx(0.008)
    assert (env.response_time.low, env.response_time.high) == (0.001, 0.016)
    assert (env.damping_length_factor.low, env.damping_length_factor.high) == (0.5, 2.0)
    assert (env.friction_factor.low, env.friction_factor.high) == (0.7, 1.3)
    assert (env.tilt_noise.nominal, env.tilt_noise.high) == (0.0, 0.003)
    names = [n for n, _ in env.corners()]
    # nominal + both ends of three entries + the midpoint and the upper end of the two from 0
    assert names[0] == "nominal" and len(names) == 1 + 2 * 3 + 2 * 2
    assert "latency 0.005" in names and "latency 0.01" in names


def test_a_number_fixes_an_entry_and_a_mapping_sets_nominal_and_range():
    env = robot_from_spec(shipped_spec({"latency": 0.004,
                                        "friction_factor": {"nominal": 1.0, "range": [0.9, 1.1]}}))
    assert (env.latency.nominal, env.latency.low, env.latency.high) == (0.004, 0.004, 0.004)
    assert env.latency.fixed
    assert (env.friction_factor.low, env.friction_factor.high) == (0.9, 1.1)
    assert not any(n.startswith("latency") for n, _ in env.corners())


@pytest.mark.parametrize("robot, field", [
    ({"latency": -0.001}, "robot.latency"),
    ({"latency": {"nominal": 0.02, "range": [0, 0.01]}}, "robot.latency.range"),
    ({"response_time": 0}, "robot.response_time"),
    ({"friction_factor": {"range": [1.2]}}, "robot.friction_factor.range"),
    ({"tilt_noise": {"sigma": 1}}, "robot.tilt_noise.sigma"),
    ({"nosuch": 1}, "robot.nosuch"),
    ({"sensing_period": 0.5}, "robot.sensing_period"),
    ({"damping_length_factor": float("nan")}, "robot.damping_length_factor"),
])
def test_bad_robot_entries_name_the_field(robot, field):
    with pytest.raises(InputError) as e:
        robot_from_spec(shipped_spec(robot))
    assert str(e.value).startswith(field + ":")


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 31))
def test_joint_draws_stay_inside_the_declared_ranges(seed):
    env = robot_from_spec(shipped_spec())
    cond = env.draw(np.random.default_rng(seed))
    for k, e in env.entries().items():
        assert e.low <= getattr(cond, k) <= e.high


def test_wilson_lower_bound_hand_computed():
    # one-sided 95 %: z = 1.6449; k = n gives n / (n + z^2)
    z2 = 1.6448536 ** 2
    assert wilson_lower(30, 30) == pytest.approx(30 / (30 + z2), rel=1e-6)
    # k = 27 of 30: (p + z²/2n - z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)
    p, n = 0.9, 30
    z = math.sqrt(z2)
    want = (p + z2 / (2 * n) - z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))) / (1 + z2 / n)
    assert wilson_lower(27, 30) == pytest.approx(want, rel=1e-6)
    assert wilson_lower(0, 10) == 0.0 and wilson_lower(0, 0) == 0.0


def test_covered_box_never_wider_than_measured():
    from planner.feasibility.sim.envelope import EnvelopeRow

    env: RobotEnvelope = robot_from_spec(shipped_spec())
    rows = [EnvelopeRow(n, c, 10, {"inserted": 10 if n not in ("latency 0.01", "friction_factor 0.7")
                                   else 3}, 0.9) for n, c in env.corners()]
    box = covered_box(env, rows)
    assert box["latency"] == [0.0, 0.005]  # the midpoint passed, the end did not
    assert box["friction_factor"] == [1.0, 1.3]
    assert box["response_time"] == [0.001, 0.016]


# --------------------------------------------------------------------------- injection
mujoco = pytest.importorskip("mujoco")


def _free_driver(**robot):
    from planner.feasibility.sim.driver import Driver
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.settings import SimSettings

    spec = shipped_spec()
    s = SimSettings(ramp=1e-4, timeout=0.12, lost_time=10.0, stall_time=10.0, **robot)
    return Driver(geometry(spec), s), s


def _free_run(driver, steps):
    from contacts.spatial.rotation import rpy_matrix

    # 5 cm above the hole, centred over it: no contact for the whole run
    g = driver.geom
    driver.set_pose(np.array([g.opening[0] / 2, 0.0, g.L + 0.05]), rpy_matrix(0.0, 0.0, 0.0))
    res = driver.run(steps, goal_depth=1.0, check_penetration=False)
    return res


@pytest.mark.parametrize("tau", [0.001, 0.016])
def test_response_time_lag_hand_computed(tau):
    from planner.feasibility.sim.driver import WrenchStep

    dr, s = _free_driver(response_time=tau)
    res = _free_run(dr, [WrenchStep.planar(0.0, 0.0)])
    v = s.force / (s.force / s.speed)  # F / c
    t = res.time
    # x(t) = v (t - tau (1 - exp(-t/tau))) after a load ramp of 1e-4 s (lag 5e-5 s)
    want = v * (t - 5e-5 - tau * (1 - math.exp(-t / tau)))
    moved = dr.geom.L + 0.05 - res.p[2]
    assert moved == pytest.approx(want, rel=2e-3)


def test_latency_runs_on_by_v_times_latency():
    from planner.feasibility.sim.driver import SwitchCondition, SwitchKind, WrenchStep

    steps = [WrenchStep.planar(0.0, 0.0, SwitchCondition(SwitchKind.DEPTH, depth=-0.04)),
             WrenchStep.planar(math.pi, 0.0)]
    lowest = {}
    for lat in (0.0, 0.005):
        dr, s = _free_driver(latency=lat)
        res = _free_run(dr, steps)
        lowest[lat] = max(res.trace.depth)
    v = s.speed
    # the same switch instant, then 5 ms more at v before the reversal takes effect
    assert lowest[0.005] - lowest[0.0] == pytest.approx(v * 0.005, rel=0.02)


def test_tilt_noise_has_the_declared_deviation():
    from planner.feasibility.sim.driver import sensed_rotation

    rng = np.random.default_rng(3)
    sig = 0.003
    tilts = [math.atan2(sensed_rotation(np.eye(3), rng, sig, True)[0, 2], 1.0) for _ in range(4000)]
    assert np.std(tilts) == pytest.approx(sig, rel=0.05)
    assert abs(np.mean(tilts)) < 4 * sig / math.sqrt(4000)
    spatial = np.array([sensed_rotation(np.eye(3), rng, sig, False)[:2, 2] for _ in range(4000)])
    assert np.std(spatial, axis=0) == pytest.approx([sig, sig], rel=0.06)


def test_friction_factor_reaches_the_model_and_the_hold_lp():
    from contacts.robot import RobotCondition
    from planner.feasibility.sim.envelope import on_robot
    from planner.feasibility.sim.model import build_model, geometry
    from planner.feasibility.sim.settings import SimSettings
    from planner.feasibility.sim.trials import TrialPlan

    spec = shipped_spec()
    g = geometry(spec)
    plan = TrialPlan(g, SimSettings(), (), (np.zeros(3), np.eye(3)), 0.01, 0.0, 0.0, 0)
    cond = RobotCondition(0.003, 0.002, 0.5, 1.3, 0.001)
    p2 = on_robot(plan, cond, spec.mu, 2)
    assert p2.geom.mu == pytest.approx(0.9 * 1.3)
    assert build_model(p2.geom, p2.settings).geom_friction[:, 0] == pytest.approx(0.9 * 1.3)
    assert p2.settings.latency == 0.003 and p2.settings.tau == 0.002
    assert p2.settings.tilt_noise == 0.001
    c0, a0 = SimSettings().damping(g.length_scale)
    c1, a1 = p2.settings.damping(g.length_scale)
    assert c1 == c0 and a1 == pytest.approx(a0 * 0.25)


# --------------------------------------------------------------------------- robust switches
@pytest.fixture(scope="module")
def planar_plan():
    from planner.planar.exact.steps import plan_exact

    return plan_exact(shipped_spec(), with_range=False)


def _turn(plan):
    return next(s for s in plan.steps if s.switch and "tilt_below" in s.switch)


@settings(max_examples=25, deadline=None)
@given(latency=st.floats(0.0, 0.02), tau=st.floats(0.001, 0.02))
def test_a_switch_whose_run_on_leaves_the_push_entry_set_is_refused(planar_plan, latency, tau):
    """The turn's end set (its residual band after the run-on) must lie inside the push's
    certified tilts: where it does not, the envelope certificate refuses the robot and the
    planner's switch filter refuses the wrench."""
    from contacts.planar.exact import wrench_rows
    from contacts.robot import RobotCondition
    from planner.planar.exact.envelope import holds_at
    from planner.planar.exact.robust import rule_from_run_ons
    from planner.planar.exact.steps import Latency, residual_bound, switch_holds, turn_run_ons

    plan = planar_plan
    st_ = _turn(plan)
    W = wrench_rows(st_.alpha, st_.m)
    base = Latency.from_spec(plan.spec)
    lat = Latency(base.free_speed, tau, base.inertia_length, base.sense_interval, latency)
    ok, (lo, hi) = switch_holds(st_.switch["tilt_below"], W, plan.spec, plan.opts, plan.admittance, lat,
                                speed=st_.speed)
    bound = residual_bound(plan.spec, plan.opts)
    assert ok == (max(abs(lo), abs(hi)) < bound)
    assert lo <= hi
    cond = RobotCondition(latency, tau, 1.0, 1.0, 0.0)
    assert (holds_at(plan, cond) is None) == ok
    # the planner's own rule at that robot: refused exactly when no threshold fits
    rule = rule_from_run_ons(turn_run_ons(W, plan.spec, plan.opts, plan.admittance, lat), plan.spec,
                             plan.opts, st_.speed)
    fits = rule["slack"][0] > 0
    b_lo, b_hi = rule["band"][0][0], rule["band"][1][0]
    assert fits == (max(abs(b_lo), abs(b_hi)) < bound)
    if ok:
        assert fits  # a fixed threshold that fits means the best threshold fits too


def test_run_on_grows_by_rate_times_latency(planar_plan):
    from contacts.planar.exact import wrench_rows
    from planner.planar.exact.steps import Latency, switch_holds

    plan = planar_plan
    st_ = _turn(plan)
    W = wrench_rows(st_.alpha, st_.m)
    base = Latency.from_spec(plan.spec)
    _, (lo0, _) = switch_holds(st_.switch["tilt_below"], W, plan.spec, plan.opts, plan.admittance, base)
    late = Latency(base.free_speed, base.response_time, base.inertia_length, base.sense_interval, 0.004)
    _, (lo4, _) = switch_holds(st_.switch["tilt_below"], W, plan.spec, plan.opts, plan.admittance, late)
    # the switch prediction's tilt rate, times the 4 ms more the old wrench acts
    from planner.planar.exact.steps import turn_run_ons

    _, _, rates = turn_run_ons(W, plan.spec, plan.opts, plan.admittance, base)
    assert lo0 - lo4 == pytest.approx(max(float(r[0]) for r in rates) * 0.004, rel=0.05)


def test_certified_envelope_is_within_the_declared_one(planar_plan):
    from planner.planar.exact.envelope import certified_envelope

    rob = certified_envelope(planar_plan)
    assert rob["nominal_certified"]
    for k, v in rob["entries"].items():
        (dl, dh), (cl, ch) = v["declared"], v["certified"]
        assert dl <= cl <= ch <= dh, k
        assert (v["limited_by"] is None) == ((cl, ch) == (dl, dh))


def test_plan_envelope_needs_verify(tmp_path, capsys):
    from planner.cli import main

    out = tmp_path / "o"
    assert main(["plan", "planar-thesis", "--envelope", "2", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "chamferless: error: --envelope: 2: needs --verify N" and not out.exists()


def test_the_verdict_says_when_the_envelope_falls_short():
    from planner.report_text import envelope_verdict, measured

    rows = [{"condition": "nominal", "inserted": 30, "trials": 30, "success_rate": 1.0,
             "lower_bound_95": 0.917},
            {"condition": "latency 0.01", "inserted": 0, "trials": 30, "success_rate": 0.0,
             "lower_bound_95": 0.0}]
    bad = {"envelope": {"rows": rows, "verified_over_declared_envelope": False,
                        "failing_conditions": ["latency 0.01"]}}
    assert envelope_verdict(bad).startswith("**Robot envelope: NOT verified**: latency 0.01")
    assert "NOT verified" in measured(bad)
    good = {"envelope": {"rows": rows[:1], "verified_over_declared_envelope": True}}
    assert envelope_verdict(good).startswith("**Robot envelope: verified**")
    assert envelope_verdict({}) == ""
