"""Settings of the exact planar formulation (spec ``planner:``, ``robot:`` and
``controller:``; metres, radians), read once per plan."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError
from contacts.spec import PlanarSpec
from planner.planar.exact.switch import Latency
from planner.planar.thesis.strategy import goal_tilt

# Per unit load: a thousand times the exact tests' tolerance (1e-9), so a margin below it is the
# certified region's boundary to numerical precision.  Not a robustness margin: the envelope
# is (robust.py).  Measured: a generated peg's 9e-9 step inserted 0 of 30; steps of 8e-5 and
# 6e-4 inserted 30 of 30 (docs/generated.md); the shipped specs' least is 0.0032.
MIN_STEP_MARGIN = 1e-6


@dataclass(frozen=True)
class ExactOptions:
    """Exact-formulation settings (spec ``planner:`` and ``robot:``; metres, radians)."""

    m_limit: float  # |M/F| the robot may apply (m)
    contact_margin: float  # smallest normal force kept, per unit applied force
    goal_depth: float
    initial_tilt: float
    eps_tilt: float  # tilt uncertainty of the start (rad)
    switch_tilt: float
    min_push_depth: float  # the turn must leave the peg at least this deep
    n_alpha: int = 121
    n_m: int = 161
    damping_lengths: tuple[float, ...] = ()  # certify over these too (controller range)
    # the branch motions a start may run through before 3 (0: the plan has no branch; 2: the
    # slide and the drop; 3: and the bottom slide): each may drift the tilt (segments.slide_top)
    branch: int = 0
    # The robots every segment is certified on, (μ factor, damping-length factor), nominal
    # first: the mechanics corners of the declared envelope (planner.planar.exact.robust).
    conditions: tuple[tuple[float, float], ...] = ((1.0, 1.0),)
    push_gain: float = 0.0  # m/rad: the push's M/F is m − push_gain·θ (θ the sensed signed tilt)
    gain_jitter: float = 0.0  # rad: the sensed tilt the feedback reads is off by up to ± this
    min_step_margin: float = MIN_STEP_MARGIN  # a step's certificate must clear it (see above)
    # m: how far the top-surface slide may carry the peg past its switch before the drop's
    # wrench acts: the free speed over the declared envelope's longest latency and response
    # time (the bottom slide is certified back from that far)
    overtravel: float = 0.0

    @staticmethod
    def from_spec(spec: PlanarSpec) -> ExactOptions:
        robot = spec.extra.get("robot", {}) or {}
        if not isinstance(robot, dict):
            raise InputError("robot", robot, "must be a mapping")
        from contacts.robot import robot_from_spec

        robot_from_spec(spec)  # the envelope keys (and unknown keys) are checked there
        lim = robot.get("max_moment_over_force", None)
        if lim is None:
            m_limit = 4 * (spec.L + spec.D)
        else:
            if isinstance(lim, bool) or not isinstance(lim, (int, float)) or not math.isfinite(lim) \
                    or lim <= 0:
                raise InputError("robot.max_moment_over_force", lim, "must be a finite number > 0")
            m_limit = float(lim) * spec.scale
        from planner.planar.thesis.strategy import PlannerOptions

        popts = PlannerOptions.from_spec(spec)
        raw = spec.extra.get("planner", {}) or {}
        cm = raw.get("contact_margin", 0.02) if isinstance(raw, dict) else 0.02
        if isinstance(cm, bool) or not isinstance(cm, (int, float)) or not math.isfinite(cm) or cm < 0:
            raise InputError("planner.contact_margin", cm, "must be a finite number >= 0")
        goal = popts.goal_depth
        theta_s = goal_tilt(spec, max(spec.mu * spec.d, goal))
        rng = (spec.extra.get("controller", {}) or {}).get("rotational_damping_length_range")
        lengths: tuple[float, ...] = ()
        if rng is not None:
            if (not isinstance(rng, list) or len(rng) != 2 or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0 for x in rng)
                    or not rng[0] < rng[1]):
                raise InputError("controller.rotational_damping_length_range", rng,
                                 "must be [low, high] lengths > 0 with low < high")
            lengths = tuple(float(x) * spec.scale for x in np.linspace(rng[0], rng[1], 5))
        floor = raw.get("min_step_margin", MIN_STEP_MARGIN) if isinstance(raw, dict) else MIN_STEP_MARGIN
        return ExactOptions(m_limit, float(cm), goal, popts.initial_tilt, spec.uncertainty / spec.d,
                            theta_s, 0.5 * math.sqrt(spec.D ** 2 - spec.d ** 2),
                            damping_lengths=lengths, min_step_margin=float(floor),
                            overtravel=_overtravel(spec))


def _overtravel(spec: PlanarSpec) -> float:
    """The top-surface slide's run-on past its switch (m): at most the free speed F/c for the
    declared envelope's longest latency plus its longest response time."""
    from contacts.robot import robot_from_spec

    env = robot_from_spec(spec)
    return Latency.from_spec(spec).free_speed * (env.latency.high + env.response_time.high)
