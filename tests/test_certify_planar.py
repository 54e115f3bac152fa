"""Dense planar certification (planner.feasibility.check.planar)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.spec import load_spec
from planner.feasibility.check.planar import certify_planar, damped_sliding, evaluate_state, failed_tests

SPEC = load_spec("configs/planar-thesis.yaml")
TC = corner_crossing_tilt(SPEC)


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(-1.4, 1.4), m=st.floats(-0.15, 0.15), tilt=st.floats(TC + 1e-3, 0.5))
def test_sliding_solution_dissipates(alpha, m, tilt):
    # A consistent damped sliding mode: the applied wrench does positive work, equal to
    # the damping plus friction dissipation, and normal velocities vanish.
    state = planar_state("3", tilt, SPEC)
    res = damped_sliding(state, SPEC, alpha, m)
    if res["singular"]:
        return
    V = np.array(res["twist"])
    W = np.array([math.sin(alpha), -math.cos(alpha), m])
    C = np.diag([1.0, 1.0, (SPEC.L + SPEC.d) ** 2])
    fric = sum(SPEC.mu * f * s for f, s in zip(res["forces"], res["speeds"], strict=True))
    assert math.isclose(W @ V, V @ C @ V + fric, rel_tol=1e-7, abs_tol=1e-12)
    if res["slides"]:
        assert W @ V > 0


def test_straight_push_fails_all_the_way():
    res = certify_planar(SPEC, ["3", "5", "inserted"], [(0.0, 0.0)], 0.2, 0.005, samples=40)
    assert res["verdict"] == "not certified"
    first = res["segments"][0]["first_failure"]
    assert first["state"].startswith("3@0.2") and "no_hold" in first["failed"]


def test_first_failure_is_first_along_the_path():
    # The planner's wrench for the thesis spec: the dense check finds the static hold at
    # the very first state of configuration 3 (the delta test said it slides).
    a, m = 0.7853981634, 3.940738587 * SPEC.scale
    mg = evaluate_state(planar_state("3", 0.2, SPEC), SPEC, a, m)
    assert mg["delta"] > 0 and "no_hold" in failed_tests(mg)
    res = certify_planar(SPEC, ["3", "5", "inserted"], [(a, m)], 0.2, 0.005, samples=40)
    seg3 = res["segments"][0]
    assert seg3["first_failure"]["state"] == "3@0.2"
    assert seg3["margins"]["no_hold"]["min"] < 0
