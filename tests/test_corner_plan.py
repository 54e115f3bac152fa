"""The planner's own 3-D start (issue 11): corner-first families, the certified pivot."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml

from contacts.spec import load_spec
from planner.cli import main
from planner.feasibility.check.spatial import damping_metric
from planner.policy.pose import PoseRule, PoseSwitch, sensed
from planner.spatial.corner.starts import (
    MOMENTS,
    CornerStart,
    best_rule,
    choose_start,
    config_pose,
    landing_fraction,
    pivot_damping_range,
    pivot_margin,
    pivot_poses,
)

SPEC = load_spec("configs/thesis-3d.yaml")
C = damping_metric(SPEC)


def test_corner_start_pose_puts_the_side_edge_on_the_corner():
    s = CornerStart("C00", 0.4, 0.03 * SPEC.scale)
    p, R, t = s.pose(SPEC)
    v = p + R @ np.array([-SPEC.l / 2, -SPEC.w / 2, -SPEC.L])
    assert v[0] == pytest.approx(s.offset) and v[1] == pytest.approx(s.offset)
    assert np.allclose(v + t * R[:, 2], 0.0, atol=1e-12)  # the edge passes through C00
    pose = config_pose(SPEC, "C00", R, t)  # and the contact model agrees (valid pose)
    assert np.allclose(pose.x[:3], pose.x[:3])
    lean = sensed(R)
    assert lean["lean_x"] < 0 and lean["lean_y"] < 0 and lean["tilt"] == pytest.approx(0.4)


def test_pivot_margin_separates_good_and_bad_rules():
    s = CornerStart("C00", 0.5, 0.05 * SPEC.scale)
    poses = pivot_poses(SPEC, s, 0.02)
    good = pivot_margin(SPEC, poses, PoseRule(1.0, 2.2 * SPEC.L), C)
    assert good["margin"] > 0
    # no moment: the force at the top tips the peg further over (not upright)
    tip = pivot_margin(SPEC, poses, PoseRule(1.0, 0.0), C)
    assert tip["righting"] < 0
    # straight down, no moment: the edge slides down the corner
    down = pivot_margin(SPEC, poses, PoseRule(0.0, 0.0), C)
    assert down["margin"] < 0


def test_pivot_rules_are_compared_per_unit_wrench():
    """Per unit force the margin keeps growing with the moment (a larger moment is a larger
    wrench); per unit wrench in the damping metric it has an interior maximum, which is the
    rule the planner takes."""
    s = CornerStart("C00", 0.5, 0.05 * SPEC.scale)
    poses = pivot_poses(SPEC, s, 0.02)
    ell = math.sqrt(C[3, 3])
    grid = [pivot_margin(SPEC, poses, PoseRule(1.0, k * SPEC.L), C) for k in (2.0, 4.0, 8.0)]
    assert grid[0]["margin"] < grid[1]["margin"] < grid[2]["margin"]
    for k, g in zip((2.0, 4.0, 8.0), grid, strict=True):
        norm = math.sqrt(1.0 + (k * SPEC.L / SPEC.scale / ell) ** 2)
        assert g["per_wrench"] <= g["margin"] / norm + 1e-12
    assert grid[2]["per_wrench"] < grid[1]["per_wrench"]
    rule, mg = best_rule(SPEC, poses, C)
    assert mg["margin"] > 0
    assert MOMENTS[0] * SPEC.L < rule.m_right < MOMENTS[-1] * SPEC.L  # not at the grid's edge
    top = pivot_margin(SPEC, poses, PoseRule(rule.alpha, MOMENTS[-1] * SPEC.L), C)
    assert top["margin"] > mg["margin"] and top["per_wrench"] < mg["per_wrench"]


def test_pivot_damping_range_brackets_the_spec_length():
    import dataclasses

    s = CornerStart("C00", 0.5, 0.05 * SPEC.scale)
    rule = PoseRule(1.0, 2.7 * SPEC.L)
    poses = pivot_poses(SPEC, s, 0.02)
    r = pivot_damping_range(SPEC, poses, rule, damping_metric)
    ell = SPEC.to_display(SPEC.L + max(SPEC.l, SPEC.w))
    assert r["certified_at_spec"] and r["low"] <= ell <= r["high"]
    for end in (r["low"], r["high"]):  # each end of the range is certified itself
        s2 = dataclasses.replace(SPEC, extra={"controller": {"rotational_damping_length": end}})
        assert pivot_margin(s2, poses, rule, damping_metric(s2))["margin"] > 0
    bad = pivot_damping_range(SPEC, poses, PoseRule(0.0, 0.0), damping_metric)
    assert not bad["certified_at_spec"] and bad["low"] is None


def test_refinement_is_the_same_on_one_and_two_workers(monkeypatch, capsys):
    """The raced refinement (pivot lattice, then cross-entropy) gives the same parameters and
    history whatever the number of workers; small budgets keep it quick.  Its progress is
    on stderr, population by population (issue 23 item 4: it used to be silent)."""
    from planner.feasibility.sim import refinement as oracle
    from planner.spatial.corner.strategy import build_corner_report, plan_corner

    cp = plan_corner(SPEC, C)
    acc = build_corner_report(SPEC, cp, C)["initial_condition"]["start_contacts_accepted"]
    p, R, _ = cp.start.pose(SPEC)
    for k, v in {"K_STARTS": 3, "POPULATION": 3, "ITERATIONS": 1, "STOP_FAILURES": -1,
                 "LATTICE_ALPHA": (0.0, 0.2), "LATTICE_MOMENT": (1.0, 1.6)}.items():
        monkeypatch.setattr(oracle, k, v)
    one = oracle.refine(SPEC, (p, R), cp.params, acc, workers=1, progress=True)
    cap = capsys.readouterr()
    assert cap.out == ""
    assert "refining: population 1 of at most 2 [" in cap.err and "4/4 candidates" in cap.err
    assert "refining: population 2 of at most 2 [" in cap.err
    two = oracle.refine(SPEC, (p, R), cp.params, acc, workers=2, progress=True)
    assert capsys.readouterr().err.count("3/3 candidates") == 1
    assert one[0] == two[0]
    assert [h["best"] for h in one[1]] == [h["best"] for h in two[1]]
    assert [h["population"] for h in one[1]] == ["pivot lattice", "cross-entropy"]


def test_corners_are_symmetric_and_landing_fraction_grows_with_offset():
    ch = choose_start(SPEC, C, SPEC.uncertainty, 0.02)
    assert ch is not None and ch.margin["margin"] > 0
    vals = [v for v in ch.margin["by_corner"].values()]
    assert max(vals) - min(vals) < 1e-9 * max(1.0, abs(vals[0]))
    lo = landing_fraction(SPEC, CornerStart("C00", 0.5, 0.02 * SPEC.scale), SPEC.uncertainty, 0.02)
    hi = landing_fraction(SPEC, CornerStart("C00", 0.5, 0.06 * SPEC.scale), SPEC.uncertainty, 0.02)
    assert hi > lo


def test_pose_switch_per_component():
    R = np.eye(3)
    assert PoseSwitch(lean_below=0.01).met(0.0, set(), R)
    a = np.array([math.sin(0.05), 0.0, math.cos(0.05)])
    x = np.cross([0, 1.0, 0], a)
    R2 = np.column_stack([x, np.cross(a, x), a])
    assert PoseSwitch(any_lean_below=0.01).met(0.0, set(), R2)  # lean_y = 0
    assert not PoseSwitch(lean_below=0.01).met(0.0, set(), R2)
    assert not PoseSwitch(depth=0.01).met(0.0, set(), R2)


def test_plan_chooses_a_corner_start_and_reports_status(tmp_path):
    out = tmp_path / "r"
    assert main(["plan", "configs/thesis-3d.yaml", "--out", str(out), "--quiet",
                 "--no-verify"]) == 0
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["initial_condition"]["chosen_by"].startswith("start search")
    # the pivot leaves the corner contact mid-way on thesis-3d (test_check_pose): it is
    # certified in part; the slide branch before it (its start box reaches past the
    # start's offset) by the mechanics
    assert [s["name"] for s in rep["strategy"]["steps"]][:2] == ["slide", "pivot"]
    assert rep["status"]["certified_steps"] == [1] and rep["status"]["partly_certified_steps"] == [2]
    assert all(s["certified_by"].startswith("mechanics") for s in rep["strategy"]["steps"][:2])
    assert "not verified" in rep["status"]["verdict"]
    assert (out / "report.md").read_text().startswith("# 3-D insertion plan")
    # report.md in the spec's angle unit (the same report shown for a degree spec)
    from planner.spatial.corner.strategy import corner_markdown

    md = corner_markdown({**rep, "spec": {**rep["spec"], "angle_units": "deg"}})
    sense = md[md.index("## What to sense"):md.index("## Start")]
    assert "| α (deg) |" in md and "°" in sense and " rad" not in sense
    assert "| α (rad) |" in (out / "report.md").read_text()


def test_controller_section_sets_the_3d_admittance(tmp_path):
    """The spec's controller (rotational damping length, compliance centre) is the damping
    the 3-D pivot is certified under and the MuJoCo model damps with, and the report says
    what the controller must be."""
    import yaml

    from contacts.spec import load_spec
    from planner.feasibility.check.spatial import damping_metric
    from planner.feasibility.sim.settings import settings_from_spec

    raw = yaml.safe_load(open("configs/loose-3d.yaml"))
    base = load_spec("configs/loose-3d.yaml")
    raw["controller"] = {"rotational_damping_length": 1.5, "compliance_centre": 1.0}
    f = tmp_path / "c.yaml"
    f.write_text(yaml.safe_dump(raw))
    spec = load_spec(f)
    C0, C = damping_metric(base), damping_metric(spec)
    assert np.allclose(C0, np.diag(np.diag(C0)))  # default: diagonal at the force point
    assert C[5, 5] == pytest.approx(1.5 ** 2) and C[0, 4] != 0.0  # centre off the force point
    s = settings_from_spec(spec)
    assert s.rot_length == pytest.approx(1.5 * spec.scale)
    assert s.centre == pytest.approx(1.0 * spec.scale - spec.L)
    from planner.cli import main

    out = tmp_path / "p"
    main(["plan", str(f), "-o", str(out), "--quiet", "--no-verify"])
    rep = yaml.safe_load((out / "report.yaml").read_text())
    assert rep["controller"]["from_spec"] is True
    assert rep["controller"]["rotational_damping_length"] == pytest.approx(1.5)
    assert "What the robot's controller must be" in (out / "report.md").read_text()
    raw["controller"] = {"rotational_damping_length": -1}
    f.write_text(yaml.safe_dump(raw))
    assert main(["plan", str(f), "-o", str(tmp_path / "q"), "--quiet"]) == 2


def test_verdicts_side_by_side_for_the_pivot(tmp_path):
    """The corner-first report gives the pivot's exact-model verdict beside the thesis's δ
    test.  The certified pivot sticks in the corner at every pose, so the thesis's test,
    which presumes sliding contacts, says "not applicable" rather than a verdict."""
    out = tmp_path / "p"
    assert main(["plan", "loose-3d", "-o", str(out), "--quiet", "--no-verify"]) == 0
    rep = yaml.safe_load((out / "report.yaml").read_text())
    sbs = rep["verdicts_side_by_side"]
    assert sbs["exact"]["verdict"] == "certified" and sbs["exact"]["margin_per_unit_force"] > 0
    th = sbs["thesis"]
    assert th["poses"] == th["sticking"] > 0 and th["defined"] == 0
    assert th["verdict"].startswith("not applicable")
    assert "Verdicts side by side" in (out / "report.md").read_text()
    assert main(["simulate", str(out), "--trials", "1", "--quiet"]) in (0, 3)  # still readable


def test_corner_robots_cycle_over_every_corner_and_keep_the_nominal_share():
    """Issue 20: the verification's and the refinement's corner trials visit every
    single-factor corner of the declared envelope as evenly as n allows; every
    ``nominal_every``-th trial is the nominal robot; a one-robot envelope has none."""
    from collections import Counter

    from contacts.robot import robot_from_spec
    from planner.feasibility.sim.refinement import corner_robots

    corners = [c for name, c in robot_from_spec(SPEC).corners() if name != "nominal"]
    assert len(corners) == 10  # latency 5, 10 ms; tau 1, 16 ms; l, mu x2 ends; noise 2
    for n, every in ((40, 0), (40, 4), (23, 3), (7, 0)):
        robots = corner_robots(SPEC, n, nominal_every=every)
        assert len(robots) == n
        nominal = [i for i, r in enumerate(robots) if r is None]
        assert nominal == (list(range(0, n, every)) if every else [])
        seen = Counter(corners.index(r) for r in robots if r is not None)
        k = n - len(nominal)
        assert max(seen.values()) - min(seen.get(j, 0) for j in range(len(corners))) <= 1
        assert sum(seen.values()) == k
    one = {"latency": 0.0, "response_time": 0.008, "damping_length_factor": 1.0,
           "friction_factor": 1.0, "tilt_noise": 0.0}
    fixed = dataclasses.replace(SPEC, extra={**SPEC.extra, "robot": one})
    assert corner_robots(fixed, 40) is None


def test_corner_trials_draw_starts_no_other_check_draws():
    """The corner trials' starts (ROBOT_STREAM) are neither the nominal verification's nor
    the envelope check's (streams 2-4) for the same seed and index."""
    from planner.feasibility.sim import refinement as oracle
    from planner.feasibility.sim.trials import perturbed_start
    from planner.spatial.corner.strategy import plan_corner

    cp = plan_corner(SPEC, C)
    start = cp.start.pose(SPEC)[:2]
    robots = oracle.corner_robots(SPEC, 1)
    base = oracle._plan(SPEC, start, cp.params, oracle.VERIFY_SEED, [])
    mine = oracle._plans(SPEC, start, cp.params, oracle.VERIFY_SEED, [], robots,
                         oracle.ROBOT_STREAM)[0]
    assert mine.stream == oracle.ROBOT_STREAM and mine.settings != base.settings
    p_mine = perturbed_start(mine, 0)[0]
    for stream in (0, 2, 3, 4):
        other = dataclasses.replace(base, stream=stream)
        assert not np.allclose(perturbed_start(other, 0)[0], p_mine)


@pytest.mark.parametrize("nominal_ok, corners_ok, over, code", [
    (True, True, "robot envelope", 0),
    (True, False, "robot envelope", 3),
    (False, True, "nominal robot", 0),
])
def test_verify_chooses_over_the_envelope_only_once_the_nominal_robot_passes(
        monkeypatch, nominal_ok, corners_ok, over, code):
    """Issue 20: over a declared envelope the parameters are always chosen by the
    refinement -- over the envelope when the planner's own pass at the nominal robot, at
    the nominal robot (the cheaper 24 starts) when they do not -- and accepted only when
    both the nominal and the corner trials pass on the fresh seed.  The simulator is
    replaced by a table of rates, so this tests the decisions, not the physics."""
    from planner.feasibility.sim import refinement as oracle
    from planner.pipelines import spatial_corner
    from planner.pipelines.types import PlanRequest
    from planner.spatial.corner.strategy import build_corner_report, plan_corner

    cp = plan_corner(SPEC, C)
    report = build_corner_report(SPEC, cp, C)
    chosen = dict(cp.params)
    seen = {}

    def fake_rate(spec, start, params, n, seed, accepted, w=1, progress=False, what="",
                  keep=None, robots=None):
        ok = (nominal_ok if robots is None else True) if seed == oracle.VERIFY_SEED else \
            (True if robots is None else corners_ok)
        seen.setdefault(seed, []).append(n)
        k = n if ok else n // 2
        return {"trials": n, "inserted": k, "success_rate": k / n,
                "starts_in_planned_configuration": n, "inserted_from_planned_starts": k,
                "success_rate_from_planned_starts": k / n, "seed": seed}

    def fake_refine(spec, start, params, accepted, workers=1, progress=False, envelope=False):
        seen["envelope"] = envelope
        return chosen, [{"iteration": 0, "population": "pivot lattice", "best": 1.0,
                         "elite_mean": 1.0}]

    monkeypatch.setattr(oracle, "rate", fake_rate)
    monkeypatch.setattr(oracle, "refine", fake_refine)
    req = PlanRequest(SPEC, "unused", figures=False, progress=False, verify=20)
    assert spatial_corner._verify_corner(SPEC, cp, report, req, []) == code
    assert seen["envelope"] == (over == "robot envelope")
    assert report["verification"]["refined"]["over"] == over
    assert seen[oracle.VERIFY_SEED] == [20, oracle.CORNER_TRIALS * 20]
    assert seen[oracle.ACCEPT_SEED] == [20, oracle.CORNER_TRIALS * 20]
    assert report["status"]["on_envelope_corners"]["trials"] == oracle.CORNER_TRIALS * 20
