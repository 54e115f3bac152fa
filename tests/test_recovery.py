"""The policy's recovery (a back-transition, issue 21: "where the hold LP holds the peg, plan a
recovery: re-tilt into a configuration with a certified way on"): the runtime begins it on a
stop short of the hole and only then, the plain-Python reader of policy.json does the same,
and a report's ``strategy.recovery`` reaches the steps it names."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from contacts.errors import InputError
from planner.policy import Policy
from planner.policy.document import policy_document, policy_from_document
from planner.policy.pose import PoseRule, PoseSwitch
from planner.policy.steps import Recovery, WrenchStep

ROOT = Path(__file__).resolve().parent.parent
LOC = np.array([[sx * 0.01, sy * 0.01, -0.05] for sx in (-1, 1) for sy in (-1, 1)])
WINDOW, STILL = 0.02, 1e-5


def _leaning(tilt: float) -> np.ndarray:
    """The peg axes leaning by ``tilt`` toward world -x (a rotation about world -y)."""
    c, s = math.cos(tilt), math.sin(tilt)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _policy(tries: int = 2, above: float = 0.0) -> Policy:
    """pivot (ends when a lean component is below 0.001) -> push, the pivot and the push
    carrying a re-tilt that ends at tilt 0.1 and resumes the pivot."""
    move = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), PoseSwitch(tilt_above=0.1),
                      rule=PoseRule(1.2, -0.05), name="re-tilt")
    rec = Recovery(move, 0, WINDOW, STILL, above, tries)
    pivot = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), PoseSwitch(lean_below=0.001),
                       rule=PoseRule(1.2, 0.1), name="pivot", on_stall=rec)
    push = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), None, rule=PoseRule(0.0, 0.0),
                      name="push", on_stall=rec)
    return Policy([pivot, push], LOC)


P_ABOVE = np.array([0.0, 0.0, 0.06])  # every bottom corner above the rim (z = 0)


def _hold(pol: Policy, p, R, t0: float, n: int, timed: bool = True) -> list:
    """n sensings 1 ms apart at a still pose: the commands given."""
    return [pol.command(p, R, t=(t0 + 1e-3 * i) if timed else None) for i in range(n)]


def test_a_stop_short_of_the_hole_begins_the_recovery_after_its_window_and_only_then():
    pol = _policy()
    R = _leaning(0.03)
    assert pol.start(P_ABOVE, R).name == "pivot"
    cmds = _hold(pol, P_ABOVE, R, 1e-3, 30)
    begun = [i for i, c in enumerate(cmds) if c is not None]
    assert begun == [20] and cmds[20].name == "re-tilt" and cmds[20].switched
    assert pol.recovering and pol.recoveries == 1
    # the move is held until the tilt is past 0.1, then the pivot (resume_step) runs again
    assert pol.command(P_ABOVE, _leaning(0.05), t=0.031) is None
    back = pol.command(P_ABOVE, _leaning(0.11), t=0.032)
    assert back.name == "pivot" and back.step == 1 and back.switched and not pol.recovering


def test_no_recovery_without_time_while_moving_or_in_the_hole():
    R = _leaning(0.03)
    pol = _policy()
    pol.start(P_ABOVE, R)
    assert all(c is None for c in _hold(pol, P_ABOVE, R, 0.0, 40, timed=False))
    pol.start(P_ABOVE, R)  # moving down 2 x still per sensing: not a stop
    assert all(pol.command(P_ABOVE - np.array([0, 0, 2 * STILL * i]), R, t=1e-3 * i) is None
               for i in range(40))
    pol = _policy(above=0.0)
    deep = np.array([0.0, 0.0, 0.04])  # every bottom corner at least 5 mm below the rim
    pol.start(deep, R)
    assert all(c is None for c in _hold(pol, deep, R, 0.0, 40))
    assert pol.recoveries == 0


def test_a_run_has_at_most_tries_recoveries():
    pol = _policy(tries=2)
    R = _leaning(0.03)
    pol.start(P_ABOVE, R)
    t = 0.0
    for _ in range(2):
        cmds = _hold(pol, P_ABOVE, R, t, 25)
        assert sum(c is not None and c.name == "re-tilt" for c in cmds) == 1
        t += 0.025
        assert pol.command(P_ABOVE, _leaning(0.12), t=t).name == "pivot"
        t += 1e-3
    assert all(c is None for c in _hold(pol, P_ABOVE, R, t, 40))
    assert pol.recoveries == 2
    pol.start(P_ABOVE, R)  # a new run counts anew
    assert pol.recoveries == 0


def test_a_recovery_move_that_stops_short_of_its_lean_ends_and_the_policy_resumes():
    """A re-tilt the contacts hold below its switch lean is not held for ever: still for its
    window, the move ends and the resume step begins; a move still moving is held.  The
    plain reader of policy.json does the same at the same sensing."""
    pol = _policy(tries=3)
    spec = importlib.util.spec_from_file_location("policy_json", ROOT / "docs/examples/policy_json.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    plain = mod.JsonPolicy(json.loads(json.dumps(policy_document(pol, "spatial"))))
    R = _leaning(0.03)
    pol.start(P_ABOVE, R)
    plain.start(P_ABOVE, R)
    got, mine = [], []
    for i in range(1, 60):  # still at tilt 0.03 < 0.1 throughout
        a, c = pol.command(P_ABOVE, R, t=1e-3 * i), plain.command(P_ABOVE, R, t=1e-3 * i)
        assert (a is None) == (c is None)
        got += [] if a is None else [(i, a.name, a.step)]
        mine += [] if c is None else [(i, c[3])]
    # begun at 21 ms (a full window from 1 ms), ended a full window after its first sensing
    assert got == [(21, "re-tilt", 1), (42, "pivot", 1)]
    assert mine == [(21, 1), (42, 1)]
    assert pol.recoveries == 1 and not pol.recovering
    pol = _policy()  # a move whose force point keeps moving is held until its switch
    pol.start(P_ABOVE, R)
    _hold(pol, P_ABOVE, R, 1e-3, 21)
    assert pol.recovering
    moving = [pol.command(P_ABOVE + np.array([2 * STILL * i, 0, 0]), R, t=0.022 + 1e-3 * i)
              for i in range(40)]
    assert all(c is None for c in moving) and pol.recovering


def test_policy_json_carries_the_recovery_and_the_plain_reader_executes_it():
    """The document round-trips the recovery, and docs/examples/policy_json.py (numpy only)
    gives the runtime's commands through a stop, the recovery and the resumed pivot."""
    pol = _policy()
    doc = json.loads(json.dumps(policy_document(pol, "spatial")))
    back = policy_from_document(doc)
    assert [s.on_stall for s in back.steps] == [s.on_stall for s in pol.steps]
    spec = importlib.util.spec_from_file_location("policy_json", ROOT / "docs/examples/policy_json.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    plain = mod.JsonPolicy(doc)
    poses = ([(P_ABOVE, _leaning(0.03))] * 30 + [(P_ABOVE, _leaning(0.02 + 0.01 * i)) for i in range(12)]
             + [(P_ABOVE, _leaning(0.0005))] * 5)
    names = []
    for i, (p, R) in enumerate(poses):
        t = 1e-3 * i
        a = pol.start(p, R) if i == 0 else pol.command(p, R, t=t)
        c = plain.start(p, R) if i == 0 else plain.command(p, R, t=t)
        assert (a is None) == (c is None)
        if a is None:
            continue
        names.append(a.name)
        assert np.allclose(c[0], a.force, atol=1e-12) and np.allclose(c[1], a.moment, atol=1e-12)
        assert (c[2], c[3], c[4]) == (a.fraction, a.step, a.switched)
    assert names == ["pivot", "re-tilt", "pivot", "push"]


def test_a_fixed_direction_re_tilt_turns_an_upright_peg_and_the_resume_skips_the_branch():
    """From an upright peg the sensed lean has no direction: a rule with ``toward`` still
    gives the force along it and a moment about unit(h x e_z); back in the policy, a branch
    step whose skip condition holds is skipped as at a start."""
    from planner.policy.steps import SwitchCondition

    h = (-math.sqrt(0.5), -math.sqrt(0.5))
    rule = PoseRule(1.0, -0.05, toward=h)
    f, m = rule.wrench(np.eye(3))
    assert np.allclose(f, [math.sin(1.0) * h[0], math.sin(1.0) * h[1], -math.cos(1.0)])
    assert np.allclose(m, -0.05 * np.cross([h[0], h[1], 0.0], [0.0, 0.0, 1.0]))
    assert np.allclose(PoseRule(1.0, -0.05).wrench(np.eye(3))[1], 0.0)  # no direction: none
    move = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), PoseSwitch(tilt_above=0.1), rule=rule,
                      name="re-tilt")
    rec = Recovery(move, 0, WINDOW, STILL, 0.003, 1)  # a stop less than 3 mm in
    slide = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), SwitchCondition("low_depth", depth=0.01),
                       rule=PoseRule(-1.1, -0.01), skip_at_start=True,
                       skip_when=SwitchCondition("low_depth", depth=0.001), name="slide")
    pivot = WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), PoseSwitch(lean_below=0.001),
                       rule=PoseRule(1.2, 0.1), name="pivot", on_stall=rec)
    pol = Policy([slide, pivot], LOC)
    low = np.array([0.0, 0.0, 0.048])  # upright, the corners 2 mm in: the slide is skipped
    assert pol.start(low, np.eye(3)).name == "pivot"
    cmds = _hold(pol, low, np.eye(3), 1e-3, 25)
    assert [c.name for c in cmds if c is not None] == ["re-tilt"]
    back = pol.command(low, _leaning(0.11), t=0.03)
    assert back.name == "pivot" and back.step == 2  # the slide skipped: its corner is in


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    from planner.cli import main

    out = tmp_path_factory.mktemp("rec") / "p"
    assert main(["plan", "thesis-3d", "-o", str(out), "--quiet", "--no-figures", "--no-verify"]) == 0
    return out


def test_the_corner_plan_writes_its_recovery_and_the_simulator_reads_it(planned):
    from planner.feasibility.sim.report_io import load_report

    rep = yaml.safe_load((planned / "report.yaml").read_text())
    rec = rep["strategy"]["recovery"]
    names = [s["name"] for s in rep["strategy"]["steps"]]
    k = names.index("pivot") + 1
    assert rec["resume_step"] == 1 and rec["during_steps"] == list(range(k, len(names) + 1))
    assert rec["certified_by"] == "simulation only"
    # derived from the plan: the pivot's force toward the family's hole corner (C00: the
    # diagonal toward -x, -y), one force distance of re-tilting moment, the tilt past the
    # pivot's switch, a tenth of the clearance (thesis-3d: L 2 in, clearance 0.005 in)
    par = rep["strategy"]["parameters"]
    assert rep["initial_condition"]["family"]["corner"] == "C00"
    assert rec["move"]["rule"]["alpha"] == par["alpha_1"]
    assert rec["move"]["rule"]["toward"] == pytest.approx([-math.sqrt(0.5)] * 2)
    assert rec["move"]["rule"]["m_right"] == pytest.approx(-2.0)
    assert rec["move"]["switch_condition"]["tilt_above"] == pytest.approx(1.2 * par["switch_1"])
    assert rec["stop"]["still"] == pytest.approx(0.0005) and rec["above"] == pytest.approx(0.0005)
    steps = load_report(str(planned)).steps
    assert [s.on_stall is not None for s in steps] == [i + 1 >= k for i in range(len(steps))]
    assert steps[k - 1].on_stall.resume == 0
    assert steps[k - 1].on_stall.still == pytest.approx(0.0005 * 0.0254)
    assert steps[k - 1].on_stall.move.rule.toward == pytest.approx((-math.sqrt(0.5),) * 2)
    assert "## Recovery (re-tilt)" in (planned / "report.md").read_text()


@pytest.mark.parametrize("field, value, says", [
    ("resume_step", 9, "strategy.recovery.resume_step"),
    ("during_steps", [], "strategy.recovery.during_steps"),
    ("tries", 0, "strategy.recovery.tries"),
    ("move", None, "strategy.recovery"),
])
def test_a_bad_recovery_section_is_refused_naming_its_field(planned, tmp_path, field, value, says):
    from planner.feasibility.sim.report_io import load_report

    rep = yaml.safe_load((planned / "report.yaml").read_text())
    rep["strategy"]["recovery"][field] = value
    rep.pop("integrity", None)
    path = tmp_path / "report.yaml"
    path.write_text(yaml.safe_dump(rep, sort_keys=False) + "integrity: edited\n")
    with pytest.raises(InputError) as exc:
        load_report(str(path))
    assert exc.value.field == says
