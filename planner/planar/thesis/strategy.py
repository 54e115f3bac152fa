"""States along a planar path, their constraint regions, and the single wrench.

Thesis §2.4.5–2.4.6.  A path is a list of configurations ending at the goal.
Each configuration is discretised into states (tilt values, plus the free
parameter of one-point states); the transition states (θc at corner
crossing, the goal tilt) are always included.  Between two neighbouring
states of a two-point configuration the constraint coefficients are smooth
in the tilt; the discretisation is refined by bisection until every
constraint curve moves by less than ``tol_m`` (in M/F) and every α-limit by
less than ``tol_alpha`` between neighbours, so the region is known to be
stable between states to that tolerance.

The wrench is chosen at the centre of the largest circle inscribed in the
intersection of all regions, in scaled axes (α in radians, M/F divided by
``mf_scale``): one radian of α weighs as much as ``mf_scale`` of M/F.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from contacts.errors import InputError
from contacts.planar.model import (
    CONFIGS,
    PlanarState,
    corner_crossing_tilt,
    planar_state,
    tilt_range,
)
from contacts.planar.statics import LinearConstraint, Region, state_constraints
from contacts.spec import PlanarSpec
from planner.planar.thesis.graph import GOAL

ALPHA_PROBE = np.linspace(-1.55, 1.55, 63)


@dataclass(frozen=True)
class PlannerOptions:
    """Planar planner settings (spec section ``planner:``); lengths in metres."""

    mf_cap: float  # |M/F| ≤ mf_cap bounds every region
    mf_scale: float  # M/F length equivalent to one radian of α when measuring margins
    goal_depth: float  # depth of the peg's upper bottom corner below the rim at the goal
    initial_tilt: float  # rad
    tol_m: float
    tol_alpha: float
    k_paths: int = 5
    costs: dict = field(default_factory=dict)

    @staticmethod
    def from_spec(spec: PlanarSpec) -> PlannerOptions:
        opts = dict(spec.extra.get("planner", {}))
        allowed = ("mf_cap", "mf_scale", "goal_depth", "tol_m", "tol_alpha", "k_paths", "costs",
                   "contact_margin", "min_step_margin")  # the exact formulation's (planar/exact/steps)
        for k in opts:
            if k not in allowed:
                raise InputError(f"planner.{k}", opts[k],
                                 f"unknown key (allowed: {', '.join(allowed)})")
        s = spec.scale

        def length(key: str, default: float) -> float:
            if key not in opts:
                return default
            v = opts[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v <= 0:
                raise InputError(f"planner.{key}", v, "must be a finite number > 0")
            return float(v) * s

        tc = corner_crossing_tilt(spec)
        tilt = spec.initial_tilt if spec.initial_tilt is not None else min(2 * tc, tc + 0.2)
        if tilt <= tc:
            raise InputError("initial_tilt", tilt,
                             f"must exceed the corner-crossing tilt θc = arccos(d/D) = {tc:.6g} rad "
                             "so that the start is the two-point contact outside the hole")
        k = opts.get("k_paths", 5)
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 50:
            raise InputError("planner.k_paths", k, "must be an integer in 1..50")
        costs = opts.get("costs", {})
        if not isinstance(costs, dict):
            raise InputError("planner.costs", costs, "must be a mapping")
        from planner.planar.thesis.graph import DEFAULT_COSTS

        for key, v in costs.items():
            if key not in DEFAULT_COSTS:
                raise InputError(f"planner.costs.{key}", v,
                                 f"unknown transition kind (allowed: {', '.join(DEFAULT_COSTS)})")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
                raise InputError(f"planner.costs.{key}", v, "must be a number >= 0")
        mf_scale = length("mf_scale", spec.L + spec.D)
        return PlannerOptions(
            mf_cap=length("mf_cap", 2 * (spec.L + spec.D)),
            mf_scale=mf_scale,
            goal_depth=length("goal_depth", spec.d),
            initial_tilt=tilt,
            tol_m=length("tol_m", 1e-2 * mf_scale),
            tol_alpha=float(opts.get("tol_alpha", 1e-3)),
            k_paths=k,
            costs={k2: float(v) for k2, v in costs.items()},
        )


@dataclass(frozen=True)
class EvaluatedState:
    state: PlanarState
    constraints: tuple[LinearConstraint, ...]
    region: Region
    role: str  # "start", "transition", "goal", "interior"


def goal_tilt(spec: PlanarSpec, depth: float) -> float:
    """Tilt of configuration 5 at which the upper bottom corner is ``depth`` below the rim.

    Depth of VL in configuration 5: (D cos θ − d)/sin θ (from eqs 2.5–2.6),
    decreasing from +∞ at θ → 0 to 0 at θc.
    """
    tc = corner_crossing_tilt(spec)

    def f(t):
        return (spec.D * math.cos(t) - spec.d) / math.sin(t) - depth

    return brentq(f, 1e-12, tc, xtol=1e-15)


def _curve_distance(a: tuple[LinearConstraint, ...], b: tuple[LinearConstraint, ...],
                    cap: float = math.inf, scale: float | None = None) -> tuple:
    """Largest move of any moment curve (over the α where either state is admissible)
    and of any α-limit between two states of the same configuration.

    A curve's move is measured inside the band |M/F| <= ``cap`` that bounds every
    region (values clipped to it): beyond the cap a curve cannot change a region.
    Without the clip, a curve that runs off to infinity (configuration 5 near the goal
    at mu = 0, where the admissible alpha span reaches +-pi/2) never meets the
    tolerance, and the bisection went to its depth limit: 4000 states, 20 s and a
    10 MB report for one path."""
    ia, ib = Region(a, math.inf).alpha_interval(), Region(b, math.inf).alpha_interval()
    spans = [iv for iv in (ia, ib) if iv is not None]
    if spans:
        lo, hi = min(s[0] for s in spans), max(s[1] for s in spans)
        probe = np.linspace(lo, hi, 33)
    else:
        probe = ALPHA_PROBE
    dm, da = 0.0, 0.0
    for ca, cb in zip(a, b, strict=True):
        if ca.on_moment:
            ma, mb = ca.boundary(probe), cb.boundary(probe)
            if cap < math.inf:
                ma, mb = np.clip(ma, -cap, cap), np.clip(mb, -cap, cap)
            gap = np.abs(ma - mb)
            if scale is not None and len(probe) > 1:
                # a curve steeper than 1 in the axes where one radian of alpha weighs mf_scale
                # is measured perpendicularly (to within a factor sqrt 2), not vertically: a
                # steep curve moved sideways by a hair is not moved far
                slope = np.minimum(np.abs(np.gradient(ma, probe)), np.abs(np.gradient(mb, probe)))
                gap = gap / np.maximum(1.0, slope / scale)
            dm = max(dm, float(np.max(gap)))
        else:
            la, lb = ca.alpha_limit(), cb.alpha_limit()
            if la is not None and lb is not None:
                da = max(da, abs(la - lb))
    return dm, da


def discretise(label: str, t_from: float, t_to: float, spec: PlanarSpec,
               opts: PlannerOptions) -> list[PlanarState]:
    """Adaptive tilt samples of a two-point configuration between two tilts (inclusive)."""

    def cons(t):
        return state_constraints(planar_state(label, t, spec), spec.mu)

    tilts = {t_from: cons(t_from), t_to: cons(t_to)}
    stack = [(t_from, t_to, 0)]
    while stack:
        a, b, depth = stack.pop()
        m = 0.5 * (a + b)
        tilts[m] = cons(m)
        dm1, da1 = _curve_distance(tilts[a], tilts[m], opts.mf_cap, opts.mf_scale)
        dm2, da2 = _curve_distance(tilts[m], tilts[b], opts.mf_cap, opts.mf_scale)
        if depth < 14 and (max(dm1, dm2) > opts.tol_m or max(da1, da2) > opts.tol_alpha):
            stack.append((a, m, depth + 1))
            stack.append((m, b, depth + 1))
    order = sorted(tilts, reverse=t_from > t_to)
    return [planar_state(label, t, spec) for t in order]


def one_point_states(label: str, spec: PlanarSpec, tilts: list[float]) -> list[PlanarState]:
    """A coarse grid of a one-point configuration: the given tilts × 3 parameter values."""
    base = CONFIGS[label].base
    lo, hi = tilt_range(label, spec)
    out = []
    for t in tilts:
        t = min(max(t, lo + 1e-9), hi)
        if base == "4":
            params = [0.1 * spec.d, 0.5 * spec.d, 0.9 * spec.d]
        elif base == "2":
            params = [0.25 * spec.L + 0.1 * spec.d, 0.5 * spec.L + 0.5 * spec.d,
                      0.75 * spec.L + spec.d]
        elif base == "6":
            params = [0.5 * spec.d, spec.d, 2 * spec.d]
        else:
            params = [None]
        out.extend(planar_state(label, t, spec, p) for p in params)
    return out


def path_states(path: list[str], spec: PlanarSpec, opts: PlannerOptions,
                extra_tilts: dict[str, list[float]] | None = None) -> list[EvaluatedState]:
    """Discretise every configuration of a path into evaluated states.

    ``extra_tilts`` maps a two-point configuration to tilts that must be states
    too (e.g. where a simulated trial failed, ``--refine-from``); those inside
    the configuration's stretch of the path are merged in tilt order.
    """
    extra_tilts = extra_tilts or {}
    tc = corner_crossing_tilt(spec)
    t_goal = goal_tilt(spec, opts.goal_depth)
    t0 = opts.initial_tilt
    states: list[EvaluatedState] = []
    configs = [c for c in path if c != GOAL]
    for i, label in enumerate(configs):
        base = CONFIGS[label].base
        if base == "3":
            seq = discretise(label, t0 if i == 0 else max(t0, tc), tc, spec, opts)
        elif base == "5":
            seq = discretise(label, tc, t_goal, spec, opts)
        else:
            seq = one_point_states(label, spec, [t0, 0.5 * (t0 + tc), tc] if base in "1247"
                                   else [tc, 0.5 * (tc + t_goal), t_goal])
        if base in ("3", "5") and extra_tilts.get(label):
            lo, hi = sorted((seq[0].tilt, seq[-1].tilt))
            have = {s.tilt for s in seq}
            add = [planar_state(label, t, spec) for t in extra_tilts[label]
                   if lo < t < hi and t not in have]
            seq = sorted(seq + add, key=lambda s: s.tilt, reverse=True)  # tilt falls along the path
        for j, st in enumerate(seq):
            if i == 0 and j == 0:
                role = "start"
            elif (base == "3" and j == len(seq) - 1) or (base == "5" and j == 0):
                role = "transition"
            elif base == "5" and j == len(seq) - 1 and path[-1] == GOAL:
                role = "goal"
            else:
                role = "interior"
            cons = state_constraints(st, spec.mu)
            states.append(EvaluatedState(st, cons, Region(cons, opts.mf_cap), role))
    return states


@dataclass(frozen=True)
class Wrench:
    alpha: float  # rad
    m: float  # M/F, metres
    radius: float  # inscribed-circle radius in scaled units (rad-equivalent)
    cap_binding: bool


def choose_wrench(region: Region, opts: PlannerOptions) -> Wrench | None:
    """Centre of the largest inscribed circle, axes scaled (α, m / mf_scale)."""
    import shapely
    from shapely.affinity import scale as shp_scale

    poly = region.polygon(per_segment=96)
    if poly.is_empty or poly.area <= 0:
        return None
    k = 1.0 / opts.mf_scale
    scaled = shp_scale(poly, xfact=1.0, yfact=k, origin=(0, 0))
    if scaled.geom_type == "MultiPolygon":
        scaled = max(scaled.geoms, key=lambda g: g.area)
    line = shapely.maximum_inscribed_circle(scaled, tolerance=1e-7)
    (cx, cy), (bx, by) = line.coords[0], line.coords[1]
    radius = math.hypot(bx - cx, by - cy)
    alpha, m = float(cx), float(cy / k)
    cap_binding = abs(abs(by / k) - region.cap) < 1e-6 * region.cap
    return Wrench(alpha, m, radius, cap_binding)


def margins(states: list[EvaluatedState], w: Wrench, spec: PlanarSpec) -> list[dict]:
    """Per state, the tightest constraint at the wrench: α distance or M/F distance."""
    out = []
    for es in states:
        worst = None
        for c in es.constraints:
            if c.on_moment:
                gap = (w.m - float(c.boundary(w.alpha))) * (1 if c.cm > 0 else -1)
                item = ("M/F", spec.to_display(gap), c)
                key = gap / (spec.L + spec.D)
            else:
                lim = c.alpha_limit()
                if lim is None:
                    continue
                gap = (w.alpha - lim) * (1 if c.sense == ">=" else -1)
                item = ("alpha", gap, c)
                key = gap
            if worst is None or key < worst[0]:
                worst = (key, item)
        _, (axis, gap, c) = worst
        out.append({"state": f"{es.state.label}@{es.state.tilt:.6g}", "tightest": c.name,
                    "axis": axis, "margin": gap})
    return out


def empty_reasons(states: list[EvaluatedState], cap: float) -> dict:
    """Why no single region exists: the first state at which the running
    intersection (in path order) empties, and the earlier states whose regions
    are disjoint from that state's on their own (empty when only the
    combination of several earlier states excludes it)."""
    def prefix_empty(n: int) -> bool:
        return Region.of([s.constraints for s in states[:n]], cap).is_empty()

    first_empty = None
    if prefix_empty(len(states)):
        lo, hi = 1, len(states)  # prefix emptiness is monotone in its length: bisect
        while lo < hi:
            mid = (lo + hi) // 2
            if prefix_empty(mid):
                hi = mid
            else:
                lo = mid + 1
        first_empty = lo - 1
    disjoint = []
    if first_empty is not None:
        last = states[first_empty].region
        disjoint = [(j, first_empty) for j in range(first_empty)
                    if states[j].region.intersect(last).is_empty()]
    return {"first_empty_index": first_empty, "disjoint_pairs": disjoint}
