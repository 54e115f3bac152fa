"""Honest simulated outcomes: geometry of 'inserted' and start classification (no MuJoCo)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from contacts.planar.model import planar_state
from contacts.spec import load_spec
from planner.feasibility.sim.driver import corners_inside_opening
from planner.feasibility.sim.geometry import planar_pose_world, planar_state_world, start_configuration
from planner.feasibility.sim.model import geometry

ROOT = Path(__file__).resolve().parents[1]
SPEC = load_spec(ROOT / "configs/planar-thesis.yaml")
GEOM = geometry(SPEC, SPEC.d)


def test_inserted_needs_every_corner_inside_the_opening():
    L = SPEC.L
    # upright, centred, tip 1 in deep: inside
    p, R = planar_pose_world(SPEC.D / 2, L - SPEC.d, 0.0)
    assert corners_inside_opening(GEOM, p, R)
    # the same depth but beside the opening (fallen off the block): not inside
    p, R = planar_pose_world(-3 * SPEC.D, L - SPEC.d, 0.0)
    assert not corners_inside_opening(GEOM, p, R)
    # above the rim: not inside
    p, R = planar_pose_world(SPEC.D / 2, L + 0.01, 0.0)
    assert not corners_inside_opening(GEOM, p, R)


def test_start_configuration_of_plan_start_and_top_surface():
    p, R = planar_state_world(planar_state("3", 0.2, SPEC))
    assert start_configuration(GEOM, p, R) == "3"
    p, R = planar_state_world(planar_state("1", 0.2, SPEC, SPEC.D + 0.3 * SPEC.d))
    assert start_configuration(GEOM, p, R) == "1"
    p, R = planar_state_world(planar_state("3'", 0.2, SPEC))
    assert start_configuration(GEOM, p, R) == "3'"
    p, R = planar_pose_world(SPEC.D / 2, SPEC.L - SPEC.d, 0.0)
    assert start_configuration(GEOM, p, R) == "inside"


def test_summary_splits_by_start_configuration():
    from planner.feasibility.sim.trials import summarise

    results = [{"start_configuration": c, "runs": {"s": {"outcome": o, "time": 0.1,
                                                        "max_penetration": 0.0}}}
               for c, o in [("3", "inserted"), ("3", "jammed"), ("1", "jammed"), ("1", "inserted")]]
    s = summarise(results, ["s"], "3")["s"]
    assert s["inserted"] == 2 and s["trials"] == 4
    assert s["in_plan_start"] == {"trials": 2, "inserted": 1, "jammed": 1, "contact lost": 0,
                                  "timeout": 0, "success_rate": 0.5}
    assert s["by_start_configuration"]["1"]["inserted"] == 1
    assert np.isclose(s["success_rate"], 0.5)
