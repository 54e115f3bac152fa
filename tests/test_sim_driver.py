"""The simulation driver's fast path against its per-step reference, and the vectorised
penetration check against the vertex-based separating-axis test."""

from __future__ import annotations

import numpy as np
import pytest

from contacts.planar.model import planar_state
from contacts.spec import load_spec

SPEC = load_spec("configs/planar-thesis.yaml")


def test_actuator_wrench_equals_per_step_xfrc():
    # The site-actuator wrench (mj_step in blocks) and the wrench rotated into
    # xfrc_applied between mj_step1 and mj_step2 give the same trajectory.
    pytest.importorskip("mujoco")
    from planner.feasibility.sim.driver import Driver, WrenchStep
    from planner.feasibility.sim.geometry import planar_state_world
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.settings import SimSettings

    s = SPEC.replace(mu=0.6)
    g = geometry(s)
    p, R = planar_state_world(planar_state("3", 0.2, s))
    dr = Driver(g, SimSettings(timeout=0.2))
    out = []
    for per_step in (True, False):
        dr.set_pose(p, R)
        res = dr.run([WrenchStep.planar(0.0, 0.0)], goal_depth=s.d, per_step=per_step)
        out.append(res)
    a, b = out
    assert a.nsteps == b.nsteps
    turned = np.abs(a.R - R).max()
    assert turned > 2e-3  # it slid (mu = 0.6): the comparison is not of two resting pegs
    assert np.abs(a.R - b.R).max() < 1e-4 * turned
    assert np.linalg.norm(a.p - b.p) < 1e-9
    assert np.allclose(a.trace.depth, b.trace.depth, rtol=0, atol=1e-9)


@pytest.mark.parametrize("cfg", ["configs/planar-thesis.yaml", "configs/thesis-3d.yaml"])
def test_penetration_vectorised_equals_vertex_sat(cfg):
    from planner.feasibility.sim.geometry import penetration, penetration_reference
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.trials import rotation_about

    g = geometry(load_spec(cfg))
    rng = np.random.default_rng(1)
    hits = 0
    for _ in range(300):
        R = (rotation_about(0, rng.uniform(-.3, .3)) @ rotation_about(1, rng.uniform(-.3, .3))
             @ rotation_about(2, rng.uniform(-.3, .3)))
        p = np.array([rng.uniform(-2e-3, g.opening[0] + 2e-3),
                      rng.uniform(-2e-3, g.opening[1] + 2e-3), g.L + rng.uniform(-0.02, 0.005)])
        ref = penetration_reference(g, p, R)
        hits += ref > 0
        assert penetration(g, p, R) == pytest.approx(ref, abs=1e-15)
    assert hits > 50


def test_branch_inserts_from_the_top_surface_and_is_skipped_from_configuration_3(tmp_path):
    """Outcome test of the planar branch (seed 0, planar-thesis): from a start the ε box puts
    on the top surface (configuration 1) the planned strategy inserts, and its main steps
    alone (no branch) do not; from a start in 3 the branch steps are skipped at once."""
    pytest.importorskip("mujoco")
    from planner.cli import main
    from planner.feasibility.sim.geometry import start_configuration
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.settings import settings_from_spec
    from planner.feasibility.sim.trials import TrialPlan, perturbed_start, run_trial, trial_driver

    out = tmp_path / "p"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", "configs/planar-thesis.yaml", "-o", str(out), "--quiet", "--no-figures"]) == 3
    rep = load_report(str(out))
    assert [s.skip_at_start for s in rep.steps] == [True, True, False, False]
    geom = geometry(rep.spec, rep.goal_depth)
    main_steps = tuple(s for s in rep.steps if not s.skip_at_start)
    plan = TrialPlan(geom, settings_from_spec(rep.spec),
                     (("planned", tuple(rep.steps)), ("no branch", main_steps)), rep.start,
                     rep.goal_depth, rep.spec.uncertainty, rep.spec.uncertainty / rep.spec.d, 0)
    cfg = {i: start_configuration(geom, *perturbed_start(plan, i)[:2]) for i in range(30)}
    one = next(i for i, c in cfg.items() if c == "1")
    three = next(i for i, c in cfg.items() if c == "3")
    r1 = run_trial(plan, one)["runs"]
    assert r1["planned"]["outcome"] == "inserted" and r1["planned"]["depth"] >= rep.goal_depth
    assert r1["no branch"]["outcome"] != "inserted"
    dr = trial_driver(plan)
    p0, R0, _ = perturbed_start(plan, three)
    dr.set_pose(p0, R0)
    from planner.feasibility.sim.driver import peg_contacts, peg_pose
    from planner.feasibility.sim.geometry import bottom_corners
    from planner.policy.runtime import Policy

    # the slide is skipped (the low corner is below the rim); the drop ends as soon as MuJoCo
    # reports FB on CL (the lifted start may touch at FR/CR only), and the trial inserts
    names = {c.name for c in peg_contacts(dr.model, dr.data, geom, dr.body, dr.peg_geom)}
    first = Policy(rep.steps, bottom_corners(geom)).start(*peg_pose(dr.model, dr.data, dr.body),
                                                          names)
    assert first.step >= 2 and first.switched
    assert run_trial(plan, three)["runs"]["planned"]["outcome"] == "inserted"


def test_drop_ends_at_once_for_a_start_past_the_corner_crossing(tmp_path):
    """With a 0.02 in clearance the start box (0.2 ± 0.02 rad) reaches below the corner-
    crossing tilt θc = 0.2003 rad, where FB cannot meet CL: the drop's switch also ends it
    when the sensed tilt is below θc, so such a start goes on to the turn and inserts
    (measured: 60 % -> 97 % over 100 trials; without the alternative the drop sank it
    into the wedging zone of 5)."""
    pytest.importorskip("mujoco")
    import yaml

    from contacts.planar.model import corner_crossing_tilt
    from planner.cli import main
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.settings import settings_from_spec
    from planner.feasibility.sim.trials import TrialPlan, perturbed_start, pose_summary, run_trial

    raw = yaml.safe_load(open("configs/planar-thesis.yaml"))
    raw["hole"] = {"width": 1.015}
    f = tmp_path / "c02.yaml"
    f.write_text(yaml.safe_dump(raw))
    out = tmp_path / "p"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", str(f), "-o", str(out), "--quiet", "--no-figures"]) == 3
    rep = load_report(str(out))
    tc = corner_crossing_tilt(rep.spec)
    assert rep.steps[1].until.or_tilt_below == pytest.approx(tc)
    geom = geometry(rep.spec, rep.goal_depth)
    plan = TrialPlan(geom, settings_from_spec(rep.spec), (("planned", tuple(rep.steps)),),
                     rep.start, rep.goal_depth, rep.spec.uncertainty,
                     rep.spec.uncertainty / rep.spec.d, 0)
    past = next(i for i in range(40)
                if abs(pose_summary(geom, *perturbed_start(plan, i)[:2])["tilt"]) < tc)
    run = run_trial(plan, past)["runs"]["planned"]
    assert run["outcome"] == "inserted" and run["depth"] >= rep.goal_depth
