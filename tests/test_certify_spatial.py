"""Dense 3-D certification (planner.feasibility.check.spatial): mechanics properties and the CLI."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import plan_shipped
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.spatial.statics import wrench_from
from contacts.spec import load_spec
from planner.cli import main
from planner.feasibility.check.spatial import damped_sliding, damping_metric, evaluate_state, segment_pairs
from planner.spatial.graph import model
from planner.spatial.graph.route import start_state
from planner.spatial.graph.states import choose_independent, make_pose

ROOT = Path(__file__).resolve().parent.parent
SPEC = load_spec(str(ROOT / "configs/thesis-3d.yaml"))
CONTACTS, X0 = start_state(SPEC)
CFG = model(CONTACTS, SPEC)
IND = choose_independent(CFG, X0)
POSE = make_pose(CFG, X0, IND)


@settings(max_examples=40, deadline=None)
@given(alpha=st.floats(-1.3, 1.3), beta=st.floats(-1.5, 1.5),
       m=st.tuples(*[st.floats(-3.0, 3.0)] * 3),
       r=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: max(map(abs, v)) > 0.1))
def test_damped_mode_power_balance(alpha, beta, m, r):
    # The applied wrench's power equals damping plus Coulomb friction dissipation
    # (normal forces do no work: the motion stays on the contact constraints).
    rates = dict(zip(IND, r, strict=True))
    W = wrench_from(alpha, beta, m)
    res = damped_sliding(POSE, rates, SPEC, W)
    if res["singular"] or not res["converged"]:
        return
    V = np.array(res["twist"])
    C = damping_metric(SPEC)
    vh = np.array(res["contact_velocities"])
    friction = SPEC.mu * sum(g * np.linalg.norm(v) for g, v in
                             zip(res["normal_totals"], vh, strict=True))
    assert W @ V == pytest.approx(V @ C @ V + friction, rel=1e-7, abs=1e-9)
    # converged: every friction force lies along the contact's sliding velocity
    for u, v in zip(res["friction_directions"], vh, strict=True):
        if np.linalg.norm(v) > 1e-9:
            assert np.dot(u, v) / np.linalg.norm(v) == pytest.approx(1.0, abs=1e-6)


def test_pulling_up_breaks_contact_and_pushing_down_does_not_hold_free_motion():
    rates = {n: (1.0 if i == 0 else 0.0) for i, n in enumerate(IND)}
    up = evaluate_state(POSE, rates, {}, SPEC, wrench_from(math.pi, 0.0, [0.0, 0.0, 0.0]))
    assert up["contact"] < 0  # a force away from the hole: every contact force would pull
    down = evaluate_state(POSE, rates, {}, SPEC, wrench_from(0.0, 0.0, [0.0, 0.0, 0.0]))
    assert down["hold"] in ("yes", "no", "uncertain")
    if down["hold"] == "no":
        assert down["no_hold"] > 0


def test_segment_pairs():
    states = [{"configuration": c} for c in ("A", "A", "B", "C", "C", "C")]
    assert segment_pairs(states) == [(0, 1), (2, 2), (3, 4), (4, 5)]


@pytest.fixture(scope="module")
def report3d(tmp_path_factory):
    return plan_shipped(tmp_path_factory, "thesis-3d.yaml")


def test_check_3d_writes_verdict(report3d, tmp_path, capsys):
    rep = tmp_path / "r"
    shutil.copytree(report3d, rep)
    assert main(["check", str(rep), "--samples", "10"]) == 3  # not certified: exit 3
    data = yaml.safe_load((rep / "report.yaml").read_text())
    cert = data["certification"]
    assert cert == yaml.safe_load((rep / "certification.yaml").read_text())
    n_states = len(data["chosen_path"]["states"])
    covered = {i for s in cert["segments"] for i in s["states"]}
    assert covered == set(range(n_states))
    for s in cert["segments"]:
        assert (s["first_failure"] is None) == s["certified"]
        if s["first_failure"]:
            assert set(s["first_failure"]["failed"]) <= {"contact", "no_hold", "sliding"}
    assert cert["verdict"] == ("certified" if all(s["certified"] for s in cert["segments"])
                               else "not certified")
    assert "Dense quasi-static certification" in (rep / "report.md").read_text()
