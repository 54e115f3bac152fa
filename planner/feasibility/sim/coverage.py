"""Which configuration the ε box of start poses actually puts the peg in.

The simulation perturbs the planned start by ±ε in position and ±ε_tilt in
tilt and lowers the peg until it touches (:mod:`planner.feasibility.sim.trials`);
some of those starts are not in the plan's start configuration (the low corner
rests on the top surface, configuration 1, for example).  This classifies a
fixed sample of such starts by geometry alone, so the report can say which
fraction of the box its strategy covers.
"""

from __future__ import annotations

import numpy as np


def _r(x: float) -> float:
    return float(f"{x:.10g}")


def start_coverage(spec, opts, n: int = 400, covered: tuple[str, ...] = ("3",)) -> dict:
    """Fraction of ε-box starts in the plan's start configuration (geometry only, seed 0),
    classified as :func:`planner.feasibility.sim.geometry.start_configuration` does."""
    from contacts.planar.model import planar_state
    from planner.feasibility.sim.geometry import lift_to_contact, planar_state_world, start_configuration
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.trials import rotation_about

    geom = geometry(spec, opts.goal_depth)
    p, R = planar_state_world(planar_state("3", opts.initial_tilt, spec))
    rng = np.random.default_rng(0)
    counts: dict[str, int] = {}
    for _ in range(n):
        dx = rng.uniform(-spec.uncertainty, spec.uncertainty)
        dq = rng.uniform(-opts.eps_tilt, opts.eps_tilt)
        R1 = rotation_about(1, dq) @ R
        p1 = lift_to_contact(geom, p + np.array([dx, 0.0, 0.0]), R1, iterations=30)
        c = start_configuration(geom, p1, R1)
        counts[c] = counts.get(c, 0) + 1
    k = sum(counts.get(c, 0) for c in covered)
    return {"samples": n, "by_configuration": dict(sorted(counts.items())),
            "covered_configurations": list(covered),
            "covered_fraction": _r(k / n), "uncovered_fraction": _r(1 - k / n)}


# What covers each 3-D start class (planner.feasibility.sim.geometry.start_configuration)
SPATIAL_STEPS = {"start": "the pivot", "corner on top surface": "the slide"}


def spatial_start_coverage(spec, start: tuple[np.ndarray, np.ndarray], eps_tilt: float,
                           has_slide: bool, n: int = 400) -> dict:
    """The 3-D start box (shift +-uncertainty along x and y, turns +-``eps_tilt`` about the
    world axes through the force point, lowered onto the hole: the trials' draw, seed 0)
    classified by geometry, and which of its classes have a step: starts in the opening go
    to the pivot, those with the low corner on the top face to the slide when the plan has
    one."""
    from planner.feasibility.sim.geometry import lift_to_contact, start_configuration
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.trials import rotation_about

    geom = geometry(spec, min(spec.l, spec.w) / 2)
    p, R = start
    rng = np.random.default_rng(0)
    counts: dict[str, int] = {}
    for _ in range(n):
        dx, dy = rng.uniform(-spec.uncertainty, spec.uncertainty, size=2)
        a = rng.uniform(-eps_tilt, eps_tilt, size=3)
        R1 = rotation_about(2, a[2]) @ rotation_about(1, a[1]) @ rotation_about(0, a[0]) @ R
        p1 = lift_to_contact(geom, p + np.array([dx, dy, 0.0]), R1, iterations=30)
        c = start_configuration(geom, p1, R1)
        counts[c] = counts.get(c, 0) + 1
    covered = ["start"] + (["corner on top surface"] if has_slide else [])
    k = sum(counts.get(c, 0) for c in covered)
    uncovered = {c: "no step: the plan has no certified slide for it (slide.why_not)"
                 for c in counts if c not in covered}
    return {"samples": n, "by_configuration": dict(sorted(counts.items())),
            "covered_configurations": covered,
            "steps": {c: SPATIAL_STEPS[c] for c in covered},
            "covered_fraction": _r(k / n), "uncovered_fraction": _r(1 - k / n),
            "uncovered": uncovered}
