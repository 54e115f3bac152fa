"""planner.policy: the robot-side runtime (issue 23 item 3).  The simulator drives its trials
through the same Policy; the documented 1 kHz loop inserts in the exported model with
nothing of the planner in the loop but the Policy."""

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from planner.cli import main
from planner.policy import Policy
from planner.policy.planar import TiltFeedback
from planner.policy.pose import PoseRule, PoseSwitch
from planner.policy.steps import SwitchCondition, WrenchStep

LOC = np.array([[sx * 0.01, sy * 0.01, -0.05] for sx in (-1, 1) for sy in (-1, 1)])


def _tilted(theta: float) -> np.ndarray:
    """A rotation about world -y by the planar CCW tilt theta (planar.planar_tilt's sign)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def test_branch_steps_are_skipped_at_the_start_when_their_switch_already_holds():
    low = SwitchCondition("low_depth", depth=0.001)
    steps = [WrenchStep.planar(-1.0, 0.0, low, skip_at_start=True, label={}),
             WrenchStep.planar(0.1, 0.0, SwitchCondition("tilt", tilt_below=0.05)),
             WrenchStep.planar(0.0, 0.0)]
    above = Policy(steps, LOC)
    assert above.start(np.array([0.0, 0.0, 0.06]), np.eye(3)).step == 1  # corners above the rim
    below = Policy(steps, LOC)
    cmd = below.start(np.array([0.0, 0.0, 0.04]), np.eye(3))  # lowest corner 1 cm deep
    assert cmd.step == 2 and cmd.switched


def test_a_tilt_switch_and_the_contacts_it_names_are_read_only_when_asked():
    asked = []

    def contacts():
        asked.append(1)
        return {"FB/CL"}

    steps = [WrenchStep.planar(0.1, 0.0, SwitchCondition("tilt", tilt_below=0.05)),
             WrenchStep.planar(0.2, 0.0, SwitchCondition("contacts", contacts=("FB/CL",))),
             WrenchStep.planar(0.0, 0.0)]
    pol = Policy(steps, LOC)
    pol.start(np.zeros(3), _tilted(0.2))
    assert pol.command(np.zeros(3), _tilted(0.1), contacts) is None and not asked
    cmd = pol.command(np.zeros(3), _tilted(0.04), contacts)
    assert cmd.step == 2 and cmd.force == pytest.approx((math.sin(0.2), 0.0, -math.cos(0.2)))
    assert pol.command(np.zeros(3), _tilted(0.04), contacts).step == 3 and asked == [1]
    assert pol.command(np.zeros(3), _tilted(0.04), contacts) is None  # the last step holds


def test_a_continuous_rule_is_re_evaluated_at_every_sensing_and_a_held_one_is_not():
    push = TiltFeedback(0.3, 0.002, 0.05)
    pol = Policy([WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), None, rule=push)], LOC)
    pol.start(np.zeros(3), _tilted(0.0))
    for theta in (0.01, -0.02):
        cmd = pol.command(np.zeros(3), _tilted(theta))
        assert not cmd.switched and cmd.moment[1] == pytest.approx(-(0.002 - 0.05 * theta))
    held = Policy([WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), PoseSwitch(lean_below=0.01),
                              rule=PoseRule(0.5, 0.01)),
                   WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0))], LOC)
    first = held.start(np.zeros(3), _tilted(0.2))
    assert held.command(np.zeros(3), _tilted(0.1)) is None  # held in the tool frame
    assert first.force != pytest.approx((0.0, 0.0, -1.0))  # evaluated when the step began
    assert held.command(np.zeros(3), _tilted(0.005)).step == 2


def test_from_report_names_the_steps_as_the_report_does(tmp_path):
    out = tmp_path / "p"
    assert main(["plan", "industreal", "-o", str(out), "--quiet", "--no-figures",
                 "--no-verify"]) == 0
    pol = Policy.from_report(out)
    # industreal's start box can put the low corner on the top face: the slide branch first
    assert [s.name for s in pol.steps] == ["slide", "pivot", "re-aim", "free push"]
    assert [s.skip_at_start for s in pol.steps] == [True, False, False, False]
    assert pol.loc.shape == (4, 3)


def test_the_documented_loop_inserts_in_the_exported_model(tmp_path):
    """docs/policy.md's example: plan, export --mjcf, then the 1 kHz loop of
    docs/examples/policy_loop.py, which imports nothing of the planner but Policy."""
    out = tmp_path / "out3d"
    assert main(["plan", "thesis-3d", "-o", str(out), "--quiet", "--no-figures",
                 "--no-verify"]) == 0
    assert main(["export", str(out), "--mjcf", "--quiet"]) == 0
    script = ROOT / "docs" / "examples" / "policy_loop.py"
    imports = [ln for ln in script.read_text().splitlines() if ln.startswith(("import", "from"))]
    assert [ln for ln in imports if "planner" in ln] == ["from planner.policy import Policy"]
    r = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    # the nominal start is in the opening: the slide (step 1) is skipped, the pivot runs
    assert "step 3 (re-aim)" in r.stdout and "inserted at t =" in r.stdout


def test_the_documented_loop_refuses_a_folder_without_its_files_in_one_line(tmp_path):
    """A report with no exported model, or no report at all: one line naming the file and
    the command that makes it, exit 2, no traceback; a planar report is refused too (the
    loop senses the pose only, docs/policy.md)."""
    script = ROOT / "docs" / "examples" / "policy_loop.py"

    def run(folder):
        return subprocess.run([sys.executable, str(script), str(folder)], capture_output=True,
                              text=True, timeout=120)

    r = run(tmp_path / "nowhere")
    assert r.returncode == 2 and "report.yaml: no such file" in r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    out = tmp_path / "p"
    (out).mkdir()
    (out / "report.yaml").write_text("kind: planar\n")
    r = run(out)
    assert r.returncode == 2 and "export" in r.stderr and "--mjcf" in r.stderr
    (out / "setup.xml").write_text("<mujoco/>")
    r = run(out)
    assert r.returncode == 2 and "planar report" in r.stderr and r.stderr.count("\n") == 1


def _poses(p0, R0, n=240):
    """A pose sequence from (p0, R0): the peg turned upright about its lean axis and lowered
    by 1.5 x its length over n sensings (exercises tilt, lean and depth switches)."""
    from planner.policy.pose import UP

    a = R0[:, 2]
    axis = np.cross(a, UP)
    tilt0 = math.acos(min(1.0, float(a[2])))
    axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-12 else np.array([1.0, 0, 0])
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    for i in range(n + 1):
        s = i / n
        ang = tilt0 * min(1.0, 1.3 * s)  # upright before the end, then held
        Rot = np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K
        yield p0 - np.array([0.0, 0.0, 0.08 * s]), Rot @ R0


@pytest.mark.parametrize("name", ["planar-thesis", "thesis-3d"])
def test_policy_json_executed_by_plain_python_gives_the_policys_commands(name, tmp_path):
    """export --policy: the document read by docs/examples/policy_json.py (numpy only) and
    by Policy.from_document commands exactly what Policy.from_report does, switch by switch."""
    import importlib.util
    import json

    out = tmp_path / "p"
    main(["plan", name, "-o", str(out), "--quiet", "--no-figures", "--no-verify"])
    assert main(["export", str(out), "--policy", "--quiet"]) == 0
    doc = json.loads((out / "policy.json").read_text())
    assert doc["schema"] == "chamferless-policy" and doc["version"] == 1
    spec = importlib.util.spec_from_file_location("policy_json", ROOT / "docs/examples/policy_json.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    from planner.feasibility.sim.report_io import load_report

    p0, R0 = load_report(str(out)).start
    ref, back, plain = Policy.from_report(out), Policy.from_document(doc), mod.JsonPolicy(doc)
    seen = set()
    for i, (p, R) in enumerate(_poses(p0, R0)):
        contacts = {"FB/CL"} if i > 150 else set()
        if i == 0:
            got = [ref.start(p, R, contacts), back.start(p, R, contacts), plain.start(p, R, contacts)]
        else:
            got = [ref.command(p, R, contacts), back.command(p, R, contacts),
                   plain.command(p, R, contacts)]
        a, b, c = got
        assert (a is None) == (b is None) == (c is None)
        if a is None:
            continue
        seen.add(a.step)
        for cmd in (b, (c[0], c[1], c[2], c[3], c[4])):
            force, moment, frac, step, switched = (cmd.force, cmd.moment, cmd.fraction, cmd.step,
                                                   cmd.switched) if hasattr(cmd, "force") else cmd
            assert np.allclose(force, a.force, atol=1e-12) and np.allclose(moment, a.moment, atol=1e-12)
            assert (frac, step, switched) == (a.fraction, a.step, a.switched)
    assert len(seen) >= 3  # the sequence went through three steps (skip, tilt, lean switches)


def _finite(lo=-2.0, hi=2.0):
    from hypothesis import strategies as st

    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _step_strategy():
    from hypothesis import strategies as st

    until = st.one_of(
        st.none(),
        st.builds(lambda d: SwitchCondition("depth", depth=d), _finite(0, 0.1)),
        st.builds(lambda d: SwitchCondition("low_depth", depth=d), _finite(0, 0.1)),
        st.builds(lambda t: SwitchCondition("tilt", tilt_below=t), _finite(0, 0.5)),
        st.builds(lambda t: SwitchCondition("contacts", contacts=("FB/CL",), or_tilt_below=t),
                  _finite(0, 0.5)),
        st.builds(lambda a, b: PoseSwitch(lean_below=a, any_lean_below=b), _finite(0, 0.2),
                  _finite(0, 0.2)))
    rule = st.one_of(st.none(),
                     st.builds(PoseRule, _finite(), _finite(0, 0.1), _finite(0, 0.1),
                               _finite(0, 0.1), st.booleans()),
                     st.builds(TiltFeedback, _finite(), _finite(-0.1, 0.1), _finite(0, 0.1)))
    return st.builds(_any_step, _finite(), _finite(-0.1, 0.1), until, rule, st.booleans(),
                     _finite(0.1, 1.0), st.text(max_size=8))


def _any_step(alpha, m, until, rule, skip, fraction, name) -> WrenchStep:
    import dataclasses

    return dataclasses.replace(WrenchStep.planar(alpha, m, until), rule=rule, skip_at_start=skip,
                               fraction=fraction, name=name)


def test_a_policy_document_round_trips_to_the_same_steps():
    """Hypothesis: any step list written as policy.json and read back is the same policy
    (the steps compare equal, with their rules and switch conditions)."""
    import json

    from hypothesis import given, settings
    from hypothesis import strategies as st

    from planner.policy.document import policy_document, policy_from_document

    @settings(max_examples=60, deadline=None)
    @given(st.lists(_step_strategy(), min_size=1, max_size=4))
    def check(steps):
        pol = Policy(steps, LOC)
        doc = json.loads(json.dumps(policy_document(pol, "planar")))
        back = policy_from_document(doc)
        for a, b in zip(pol.steps, back.steps, strict=True):
            assert (a.until, a.rule, a.skip_at_start, a.fraction, a.name) == \
                (b.until, b.rule, b.skip_at_start, b.fraction, b.name)
            if a.rule is None:
                assert np.allclose(a.force, b.force) and np.allclose(a.moment, b.moment)

    check()


def test_policy_json_says_whether_the_strategy_works(tmp_path, capsys):
    """A controller can tell: policy.json carries the report's verdict, and exporting a
    strategy the plan did not accept warns on stderr (here the planar-thesis plan, which
    the mechanics certifies at the nominal robot only: plan exits 3)."""
    import json

    out = tmp_path / "p"
    assert main(["plan", "planar-thesis", "-o", str(out), "--quiet", "--no-figures"]) == 3
    capsys.readouterr()
    assert main(["export", str(out), "--policy", "--quiet"]) == 0
    doc = json.loads((out / "policy.json").read_text())
    assert doc["status"]["works"] is False and "nominal robot only" in doc["status"]["verdict"]
    assert "warning" in capsys.readouterr().err
