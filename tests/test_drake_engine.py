"""The Drake engine (``simulate --engine drake|both``): the same peg, pose and controller as
the MuJoCo model, short trials in both engines, and the report of the two side by side.
The forced-jam and penetration checks of both engines are in tests/test_sim_ci_case.py."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.errors import InputError
from contacts.spec import load_spec

pytest.importorskip("pydrake")
pytest.importorskip("mujoco")

from planner.feasibility.sim.drake.engine import DrakeEngine  # noqa: E402
from planner.feasibility.sim.driver import WrenchStep  # noqa: E402
from planner.feasibility.sim.engines import Engine, EngineChoice, require  # noqa: E402
from planner.feasibility.sim.model import geometry  # noqa: E402
from planner.feasibility.sim.settings import SimSettings  # noqa: E402
from planner.feasibility.sim.trials import (  # noqa: E402
    TrialPlan,
    rotation_about,
    run_trial,
    summarise_also,
)

PLANAR = load_spec("configs/planar-thesis.yaml")
SPATIAL = load_spec("configs/thesis-3d.yaml")
_ENGINES: dict = {}


def _engine(spec, centre: float = 0.0) -> DrakeEngine:
    key = (spec.kind, centre)
    if key not in _ENGINES:
        _ENGINES[key] = DrakeEngine(geometry(spec), SimSettings(timeout=0.6, centre=centre))
    return _ENGINES[key]


@settings(max_examples=25, deadline=None)
@given(x=st.floats(-0.01, 0.04), z=st.floats(0.0, 0.08), ax=st.floats(-0.4, 0.4),
       ay=st.floats(-0.4, 0.4), az=st.floats(-0.4, 0.4), centre=st.sampled_from([0.0, -0.03]))
def test_set_pose_reads_back_the_same_pose(x, z, ax, ay, az, centre):
    # The joint sits at the compliance centre, not at the force point: setting a pose and
    # reading the peg body back must give the force point and axes given, in both joints.
    R = rotation_about(2, az) @ rotation_about(1, ay) @ rotation_about(0, ax)
    p = np.array([x, 0.01, z])
    eng = _engine(SPATIAL, centre)
    eng.set_pose(p, R)
    p1, R1 = eng.pose()
    assert np.allclose(p1, p, atol=1e-12) and np.allclose(R1, R, atol=1e-12)
    Rp = rotation_about(1, ay)  # the planar peg turns about world y only, in y = 0
    pp = np.array([x, 0.0, z])
    eng = _engine(PLANAR, centre)
    eng.set_pose(pp, Rp)
    p2, R2 = eng.pose()
    assert np.allclose(p2, pp, atol=1e-12) and np.allclose(R2, Rp, atol=1e-12)


def _upright_start(spec, shift: float = 0.0):
    """The peg upright over the middle of the opening, ``shift`` (m) to +x, touching the rim
    or the hole's walls nowhere: lowered to the rim height."""
    g = geometry(spec)
    p = np.array([g.opening[0] / 2 + shift, g.opening[1] / 2, g.L + 1e-4])
    return g, p, np.eye(3)


@pytest.mark.parametrize("spec", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_a_centred_straight_push_inserts_in_both_engines(spec):
    # Upright and centred in the clearance, a push down the axis meets no contact until the
    # base: both engines insert it, at the same time to within a record, without overlap.
    g, p, R = _upright_start(spec)
    push = (WrenchStep.planar(0.0, 0.0) if spec.kind == "planar"
            else WrenchStep.spatial(0.0, 0.0, (0.0, 0.0, 0.0)))
    plan = TrialPlan(g, SimSettings(timeout=0.6), (("push", (push,)),), (p, R), g.peg_half[0] * 2,
                     0.0, 0.0, 0, also=Engine.DRAKE)
    rec = run_trial(plan, 0)
    a, b = rec["runs"]["push"], rec["also"]["run"]
    assert a["outcome"] == "inserted" and b["outcome"] == "inserted"
    assert abs(a["time"] - b["time"]) < 2e-3
    assert b["max_penetration"] == 0.0
    assert rec["also"]["engine"] == "drake"


def test_a_touching_start_is_read_with_its_contacts():
    # A planar peg tilted on the left rim corner (configuration 3 of the thesis) at its exact
    # touching pose: Drake's point contact sees only overlaps, so the start's contacts are read
    # by a probe 1e-3 of the clearance deep, and the pose is restored.  (Under load both
    # engines name these contacts alike: tests/test_sim_ci_case.py.)
    from contacts.planar.model import planar_state
    from planner.feasibility.sim.geometry import planar_state_world

    g = geometry(PLANAR)
    p, R = planar_state_world(planar_state("3", 0.2, PLANAR))
    eng = DrakeEngine(g, SimSettings(timeout=0.1))
    eng.set_pose(p, R)
    assert eng.contacts() == [] or all(c.name in {"FB/CL", "FR/CR"} for c in eng.contacts())
    assert {c.name for c in eng.touching_contacts()} == {"FB/CL", "FR/CR"}
    q, Rq = eng.pose()
    assert np.allclose(q, p, atol=1e-15) and np.allclose(Rq, R, atol=1e-15)
    # lifted clear by 1 % of the clearance, it touches nothing
    eng.set_pose(p + np.array([0.0, 0.0, 0.01 * g.clearance]), R)
    assert eng.touching_contacts() == []


def test_summarise_also_lists_the_trials_the_engines_disagree_on():
    run = {"outcome": "inserted", "time": 0.4, "depth": 0.02, "step": 0, "contacts": [],
           "hold_lp": None, "max_penetration": 1e-7}
    jam = {**run, "outcome": "jammed", "contacts": ["FB/CL", "FR/CR"], "hold_lp": {"holds": True}}
    results = [{"index": i, "start_configuration": "3", "runs": {"s": run},
                "also": {"engine": "drake", "strategy": "s", "run": jam if i == 1 else run}}
               for i in range(3)]
    out = summarise_also(results, 1e-4)
    assert out["inserted"] == 2 and out["jammed"] == 1 and out["trials"] == 3
    assert out["first_engine_on_the_same_starts"]["inserted"] == 3
    assert out["same_outcome"] == 2
    [d] = out["disagreements"]
    assert d["trial"] == 1 and d["second"]["outcome"] == "jammed" and d["second"]["hold_lp_holds"]
    assert summarise_also([{**r, "also": None} for r in results], 1e-4) is None


def test_a_missing_extra_is_one_line_naming_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "pydrake", None)  # import pydrake now raises ImportError
    with pytest.raises(InputError) as e:
        require(Engine.DRAKE)
    assert "--engine" in str(e.value) and "pip install .[drake]" in str(e.value)
    assert EngineChoice("both").engines == (Engine.MUJOCO, Engine.DRAKE)

