"""The CI case of issue 5: a straight push (alpha = 0, M = 0) on the planar thesis peg
(d = 0.995 in, D = 1.000 in) from the two-point contact outside the hole
(configuration 3) at a tilt of 0.2 rad.  Coulomb statics: it jams at mu = 0.9
and slides at mu = 0.6.  Checked with the planar LPs first, then in each simulator
(MuJoCo, Drake): the forced-jam check of both engines, with their penetration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contacts.planar.model import planar_state
from contacts.planar.statics import static_hold
from contacts.spec import load_spec
from planner.feasibility.check.planar import damped_sliding

SPEC = load_spec("configs/planar-thesis.yaml")


@pytest.mark.parametrize("mu, holds", [(0.9, True), (0.6, False)])
def test_static_hold_lp(mu, holds):
    st = planar_state("3", 0.2, SPEC.replace(mu=mu))
    res = static_hold(st.contacts, mu, 0.0, 0.0)
    assert res["holds"] is holds
    assert (res["slack"] > 0.01) if holds else (res["slack"] < -0.05)


@pytest.mark.parametrize("mu, slides", [(0.9, False), (0.6, True)])
def test_no_consistent_sliding_at_09(mu, slides):
    # Exact quasi-static sliding (damped, either sense of the 1-DOF motion) with every
    # friction force on its cone edge: a positive speed and non-negative normal forces.
    s = SPEC.replace(mu=mu)
    modes = [damped_sliding(planar_state("3", 0.2, s), s, 0.0, 0.0, sense)
             for sense in (+1, -1)]
    assert any(m["slides"] for m in modes) is slides


ENGINES = [pytest.param("mujoco", id="mujoco"), pytest.param("drake", id="drake")]


def _run(mu: float, timeout: float, engine: str = "mujoco"):
    from planner.feasibility.sim.driver import WrenchStep
    from planner.feasibility.sim.engines import Engine, make_engine
    from planner.feasibility.sim.geometry import planar_from_world, planar_state_world
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.outcome import certifier
    from planner.feasibility.sim.settings import SimSettings

    s = SPEC.replace(mu=mu)
    g = geometry(s)
    p, R = planar_state_world(planar_state("3", 0.2, s))
    dr = make_engine(Engine(engine), g, SimSettings(timeout=timeout))
    dr.set_pose(p, R)
    log: list = []
    res = dr.run([WrenchStep.planar(0.0, 0.0)], goal_depth=s.d, certify=certifier("planar", mu, log))
    tilt0 = planar_from_world(p, R)[2]
    tilt1 = planar_from_world(res.p, res.R)[2]
    return res, tilt1 - tilt0, log, g


def _needs(engine: str) -> None:
    pytest.importorskip({"mujoco": "mujoco", "drake": "pydrake"}[engine])


@pytest.mark.parametrize("engine", ENGINES)
def test_simulation_jams_at_mu_09(engine):
    _needs(engine)
    res, dtilt, log, g = _run(0.9, 0.4, engine)
    assert res.status == "jammed"
    assert log and log[-1]["holds"]
    # Drake's compliant point contacts settle into their penetration (0.6 % of the clearance)
    # as the load ramps in, which turns the peg by 1.6e-4 rad about its lower contact before
    # it holds; both bounds are below 1/15 of what the sliding run turns (5e-3).
    assert abs(dtilt) < (1e-4 if engine == "mujoco" else 3e-4)
    assert {c.name for c in res.contacts} >= {"FB/CL", "FR/CR"}
    assert res.max_penetration < 0.05 * g.clearance


@pytest.mark.parametrize("engine", ENGINES)
def test_simulation_slides_at_mu_06(engine):
    _needs(engine)
    res, dtilt, log, g = _run(0.6, 0.3, engine)
    assert res.status != "jammed"
    # It slides in the sense the sliding test finds consistent: tilt increasing
    # (signed CCW tilt more negative), the peg turning further over CL.
    assert dtilt < -5e-3
    assert res.max_penetration < 0.05 * g.clearance


def test_penetration_check_is_geometric():
    from planner.feasibility.sim.geometry import penetration, planar_pose_world
    from planner.feasibility.sim.model import geometry

    g = geometry(SPEC)
    # Upright peg, centred, its tip 1 mm into the hole: no overlap.
    p, R = planar_pose_world(SPEC.D / 2, SPEC.L - 1e-3, 0.0)
    assert penetration(g, p, R) == 0.0
    # Shifted left by half the clearance plus 2e-5 m: 2e-5 m into the left wall.
    p2, _ = planar_pose_world(SPEC.D / 2 - SPEC.clearance / 2 - 2e-5, SPEC.L - 1e-3, 0.0)
    assert math.isclose(penetration(g, p2, R), 2e-5, rel_tol=1e-6)
    # The exact configuration-3 pose touches without overlap.
    p3, R3 = planar_pose_world(*planar_state("3", 0.2, SPEC).pose)
    assert penetration(g, p3, R3) < 1e-12
    assert penetration(g, p3 - np.array([0, 0, 1e-5]), R3) > 5e-6
