"""Planar planning with the exact damped-Coulomb model: certified motions, steps, switches.

The default planar formulation (``chamferless plan --formulation exact``).

The search runs over the planar configurations (:mod:`contacts.planar`,
graph of :mod:`planner.planar.graph`) with the motions a peg really makes
there, each a *segment* whose admissible wrench set is computed on the
(α, M/F) grid with the exact model (:mod:`contacts.planar.exact`):

``3 slide``      configuration 3 (FB/CL, FR/CR), the tilt falling from the
                 top of the ε box to θc with both contacts sliding;
``5 slide``      configuration 5 (VL/WL, FR/CR), the tilt falling from θc
                 to the goal tilt (the thesis's path; its contact height is
                 below μ·d near θc — the wedging zone — where the hold LP
                 holds every wrench, so no wrench certifies it);
``2 turn``       configuration 2 (FR/CR alone), the peg turning upright
                 about the rim corner CR from the corner crossing down to
                 the switch tilt, integrated along the model's own
                 trajectory (:mod:`contacts.planar.motion`);
``upright push`` the peg nearly upright against the right wall, from the
                 depth the turn ends at down to the goal: states 2 (leaning
                 right, FR on CR) and 6′ (leaning left, VR on WR) at tilts
                 up to the switch tilt; the peg must go deeper and turn back
                 toward upright.

A segment no wrench certifies is not an edge.  A *strategy* is a path of
segments from the start to the goal cut into steps: consecutive segments
share a step when one wrench certifies all of them; a new step begins where
the robot can sense the segment boundary (the tilt).  Each step's wrench is
the most robust grid point — the one that maximises the smallest exact
margin over the step's states — refined on a finer grid around it; the
report gives the admissible M/F interval at its α.

Switch tilt θs (derived, spec units: radians).  The push must never let the
far bottom corner reach the far wall while the peg is less than μ·d deep
(configuration 5 there is the wedging zone), nor before the goal; in
configuration 5 the tilt at which the far corner is at depth h is
θ5(h) (from eqs 2.5–2.6, :func:`planner.planar.strategy.goal_tilt`), so
θg = θ5(max(μ d, goal depth)): at tilts below it the peg cannot touch both
walls above that depth; the turn is certified down to θg (``opts.switch_tilt``).
The sensed switch leads it by the turn's run-on after the wrench changes
(:class:`Latency`, :func:`switch_rule`): θs = max(θg, ω τ_eff + ω Δt / 2).

The limits on the wrench come from the spec's ``robot:`` section
(``max_moment_over_force``, spec length unit; default 4 (L + D)) — the grid
spans |M/F| up to it.  Frames and signs as in :mod:`contacts.planar`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from contacts.errors import InputError
from contacts.planar.exact import (
    Admittance,
    Grid,
    Motion,
    admittance_from_spec,
    state_from_planar,
    state_margin,
    wrench_rows,
)
from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.planar.motion import fr_cr_modes, integrate_turn
from contacts.spec import PlanarSpec
from planner.planar.strategy import goal_tilt

ALPHA_LIMIT = 1.45  # rad: the grid's force directions (the force must push the peg toward the hole)
NO_CERTIFIED_PATH = 3  # exit code of `chamferless plan` when no certified strategy exists
PUSH_TILT_FRACTION = 0.5
# Fraction of the boundary's closing rate the tilt must fall at; 0 keeps only "the tilt
# falls" (measured: at 1 no wrench certifies the push on planar-thesis, see docs/planar.md).
PUSH_SLOPE_FACTOR = 0.0
FINE_GRID = ("upright push",)  # segments that always start a step and get the fine M/F grid
SENSE_INTERVAL = 1e-3  # s: the tilt is sensed (and a switch tested) every 1 ms record
RESPONSE_STEPS = 80  # the controller's response time m/c in integration steps (the MuJoCo peg's)


@dataclass(frozen=True)
class Latency:
    """How late the robot's wrench change takes effect (SI).

    The quasi-static model has no time; a switch on sensed tilt does.  The robot
    the strategy runs on (spec ``simulation:``) moves at the free speed
    ``F/c`` (``simulation.speed``), follows a change of wrench with the
    relaxation time ``m/c`` of its mass on its damping (``RESPONSE_STEPS`` ×
    ``simulation.dt``: the MuJoCo peg), its rotational inertia is that of a
    uniform bar of length L + d (inertia length (L + d)/√12), and it senses
    the tilt every ``SENSE_INTERVAL``.
    """

    free_speed: float
    response_time: float
    inertia_length: float
    sense_interval: float = SENSE_INTERVAL

    @staticmethod
    def from_spec(spec: PlanarSpec) -> Latency:
        raw = spec.extra.get("simulation", {}) or {}
        raw = raw if isinstance(raw, dict) else {}
        speed = raw.get("speed")
        v = float(speed) * spec.scale if isinstance(speed, (int, float)) and speed > 0 else 0.2
        dt = raw.get("dt")
        dt = float(dt) if isinstance(dt, (int, float)) and dt > 0 else 1e-4
        return Latency(v, RESPONSE_STEPS * dt, (spec.L + spec.d) / math.sqrt(12.0))

    def overshoot(self, V: np.ndarray, adm: Admittance) -> tuple[float, float, float]:
        """(tilt rate rad/s, effective relaxation time s, tilt turned after the sensed switch).

        Along the turn the peg moves along the twist V (per unit free speed, at the
        force point); its effective mass over its effective damping along V is
        τ_eff = τ (v² + ℓ_I² ω²) / (v² + ℓ² ω²), and after the wrench changes the
        tilt runs on by ω τ_eff (the friction forces do not depend on the rate)."""
        V = np.asarray(V, float)
        v2 = V[..., 0] ** 2 + V[..., 1] ** 2
        om = V[..., 2]
        tau = self.response_time * (v2 + (self.inertia_length * om) ** 2) / (v2 + (adm.length * om) ** 2)
        rate = om * self.free_speed
        return rate, tau, rate * tau


def residual_bound(spec: PlanarSpec, opts: ExactOptions) -> float:
    """The largest tilt (either sign) the push is certified to bring back at the shallowest
    depth it starts from: max(θg, PUSH_TILT_FRACTION · θ5(min_push_depth))."""
    return max(opts.switch_tilt, PUSH_TILT_FRACTION * goal_tilt(spec, opts.min_push_depth))


def switch_rule(W: np.ndarray, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                lat: Latency) -> dict:
    """The sensed switch tilt of a turn step, per wrench row of W (N, 3).

    The turn is integrated from the corner crossing (θc, D sin θc) and from a
    contact 1 % lower (the spread check uses) down to θg (``opts.switch_tilt``,
    the geometric bound).  At its end the model's twist V gives the tilt rate ω
    and the run-on after the switch ω τ_eff (:meth:`Latency.overshoot`); the
    switch is sensed within one sensing interval Δt.  Rule: switch when the tilt
    falls below θs = max(θg, ω τ_eff + ω Δt / 2) (worst case over the two starts:
    the peg then comes to rest within ±ω Δt / 2 of upright); the residual band
    [θs − ω (τ_eff + Δt), θs − ω τ_eff] must lie within ± :func:`residual_bound`,
    the tilts the push is certified to bring back from both sides.
    """
    tc = corner_crossing_tilt(spec)
    lc = spec.D * math.sin(tc)
    overs, lows = [], []
    rates = []
    for l0 in (lc, 0.99 * lc):
        r = integrate_turn(W, spec, adm, [(tc, l0)], opts.switch_tilt, opts.min_push_depth,
                           opts.contact_margin, 60)
        b = fr_cr_modes(np.clip(r.end_l, 1e-9, None), W, spec, adm)
        rate, tau, over = lat.overshoot(b.V, adm)
        rate = np.where(b.found, rate, np.inf)
        over = np.where(b.found, over, np.inf)
        rates.append(rate)
        overs.append(over)
        lows.append(over + rate * lat.sense_interval)
    hi_over = np.maximum.reduce(overs)
    lo_over = np.minimum.reduce(overs)
    lo_full = np.maximum.reduce(lows)
    theta_s = np.maximum(opts.switch_tilt, 0.5 * (lo_over + lo_full))
    band_lo = theta_s - lo_full
    band_hi = theta_s - np.minimum(lo_over, hi_over)
    bound = residual_bound(spec, opts)
    # the fraction of the push's certified tilt range the residual band leaves free
    slack = 1.0 - np.maximum(np.abs(band_lo), np.abs(band_hi)) / bound
    return {"tilt_below": theta_s, "band": (band_lo, band_hi), "bound": bound, "slack": slack,
            "rate": np.maximum.reduce(rates), "over": hi_over}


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

    @staticmethod
    def from_spec(spec: PlanarSpec) -> ExactOptions:
        robot = spec.extra.get("robot", {}) or {}
        if not isinstance(robot, dict):
            raise InputError("robot", robot, "must be a mapping")
        for k in robot:
            if k != "max_moment_over_force":
                raise InputError(f"robot.{k}", robot[k], "unknown key (allowed: max_moment_over_force)")
        lim = robot.get("max_moment_over_force", None)
        if lim is None:
            m_limit = 4 * (spec.L + spec.D)
        else:
            if isinstance(lim, bool) or not isinstance(lim, (int, float)) or not math.isfinite(lim) \
                    or lim <= 0:
                raise InputError("robot.max_moment_over_force", lim, "must be a finite number > 0")
            m_limit = float(lim) * spec.scale
        from planner.planar.strategy import PlannerOptions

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
        return ExactOptions(m_limit, float(cm), goal, popts.initial_tilt, spec.uncertainty / spec.d,
                            theta_s, 0.5 * math.sqrt(spec.D ** 2 - spec.d ** 2),
                            damping_lengths=lengths)


# ----------------------------------------------------------------------------- segments
@dataclass
class SegmentEval:
    name: str
    configuration: str
    motion: str
    description: str
    margin: np.ndarray  # (N,) on the wrench rows evaluated
    states: list[str]
    extra: dict = field(default_factory=dict)

    @property
    def certifiable(self) -> bool:
        return bool(np.any(self.margin > 0))


def _states_3(spec, opts):
    tc = corner_crossing_tilt(spec)
    top = opts.initial_tilt + opts.eps_tilt
    return [state_from_planar(planar_state("3", t, spec), spec) for t in np.linspace(top, tc, 24)]


def _states_5(spec, opts):
    tc = corner_crossing_tilt(spec)
    tg = goal_tilt(spec, opts.goal_depth)
    return [state_from_planar(planar_state("5", t, spec), spec)
            for t in np.linspace(tc * (1 - 1e-6), tg, 24)]


# The push's states are in configuration 2 (leaning right) or 6' (leaning left): not one
# id, so written as a choice; "/" is the contact separator of every id (contacts.ids).
PUSH_CONFIGURATIONS = "2 or 6'"


def _states_push(spec, opts, depth_from, n_depth: int = 4, n_tilt: int = 3):
    """2 (leaning right) and 6' (leaning left) at depths from ``depth_from`` to the goal and
    tilts from near zero up to PUSH_TILT_FRACTION of the tilt at which the peg would touch
    both walls at that depth (configuration 5 / 5'): the push must bring back any tilt the
    turn may overshoot to, short of a two-point contact."""
    out = []
    for h in np.linspace(depth_from, opts.goal_depth, n_depth):
        t5 = goal_tilt(spec, h)
        # |dθ5/dh| = sin²θ / (D − d cos θ) at θ = θ5(h) (from eqs 2.5-2.6); the bound
        # PUSH_TILT_FRACTION·θ5(h) closes in at that fraction of it.
        slope = PUSH_TILT_FRACTION * math.sin(t5) ** 2 / (spec.D - spec.d * math.cos(t5))
        mot = Motion("push", tilt_per_depth=PUSH_SLOPE_FACTOR * slope)
        top = max(opts.switch_tilt, PUSH_TILT_FRACTION * t5)
        for t in np.linspace(opts.switch_tilt / 8, top, n_tilt):
            out.append((state_from_planar(planar_state("2", t, spec, h), spec), mot))
            out.append((state_from_planar(planar_state("6'", t, spec, h), spec), mot))
    return out


def _grid_margin(states, motion, spec, adm, W, cm):
    """Smallest margin over states; ``states`` items are states or (state, motion) pairs."""
    tot = np.full(len(W), np.inf)
    for item in states:
        st, mot = item if isinstance(item, tuple) else (item, motion)
        tot = np.minimum(tot, state_margin(st, mot, spec, adm, W, cm))
    return tot


def evaluate_segment(name: str, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                     W: np.ndarray, prefilter: np.ndarray | None = None) -> SegmentEval:
    """Margins of one segment at the wrench rows W (N, 3); rows where ``prefilter`` is False
    are not evaluated (margin −1)."""
    tc = corner_crossing_tilt(spec)
    cm = opts.contact_margin
    sel = np.arange(len(W)) if prefilter is None else np.where(prefilter)[0]
    margin = np.full(len(W), -1.0)
    extra: dict = {}
    if name == "3 slide":
        sts = _states_3(spec, opts)
        margin[sel] = _grid_margin(sts, Motion("tilt-down"), spec, adm, W[sel], cm)
        return SegmentEval(name, "3", "tilt-down", "both contacts slide, the tilt falls from the top "
                           f"of the start box ({opts.initial_tilt + opts.eps_tilt:.6g} rad) to θc",
                           margin, [s.name for s in sts])
    if name == "5 slide":
        sts = _states_5(spec, opts)
        margin[sel] = _grid_margin(sts, Motion("tilt-down"), spec, adm, W[sel], cm)
        return SegmentEval(name, "5", "tilt-down", "VL slides down the wall, FR over CR, the tilt "
                           "falls from θc to the goal tilt", margin, [s.name for s in sts])
    if name == "2 turn":
        lc = spec.D * math.sin(tc)
        r = integrate_turn(W[sel], spec, adm, [(tc, lc)], opts.switch_tilt, opts.min_push_depth, cm, 60)
        margin[sel] = r.margin
        end = np.zeros(len(W))
        end[sel] = r.end_depth
        why = np.full(len(W), "not evaluated", dtype=object)
        why[sel] = r.why
        extra = {"end_depth": end, "why": why}
        return SegmentEval(name, "2", "turn-upright", "one contact FR/CR: the peg turns upright about "
                           f"the rim corner CR from θc to the switch tilt {opts.switch_tilt:.6g} rad "
                           "(model trajectory)", margin,
                           [f"2 trajectory from θc, {r.samples} samples"], extra)
    if name == "upright push":
        sts = _states_push(spec, opts, opts.min_push_depth)
        margin[sel] = _grid_margin(sts, Motion("push"), spec, adm, W[sel], cm)
        return SegmentEval(name, PUSH_CONFIGURATIONS, "push", "nearly upright against the right "
                           "wall (2 leaning right, 6' leaning left, tilt up to the switch "
                           "tilt): deeper, and back toward upright, from the depth the turn "
                           "ends at to the goal",
                           margin, [s[0].name for s in sts])
    raise ValueError(name)


# The motion graph: which segment may follow which, with the sensed event between them.
MOTION_EDGES = {
    "start": [("3 slide", None)],
    "3 slide": [("5 slide", "corner crossing: VL passes CL at θc"),
                ("2 turn", "corner crossing: VL passes CL at θc, FB leaves CL")],
    "5 slide": [("goal", "depth reached")],
    "2 turn": [("upright push", "tilt falls below the switch tilt")],
    "upright push": [("goal", "depth reached")],
}
SENSED = {("2 turn", "upright push"): "tilt"}


def motion_paths() -> list[list[str]]:
    out: list[list[str]] = []

    def walk(node, path):
        for nxt, _ in MOTION_EDGES.get(node, []):
            if nxt == "goal":
                out.append(path)
            elif nxt not in path:
                walk(nxt, path + [nxt])

    walk("start", [])
    return out


# ----------------------------------------------------------------------------- plan
@dataclass
class Step:
    segments: list[str]
    alpha: float
    m: float
    margin: float
    interval: tuple[float, float] | None
    switch: dict | None


@dataclass
class ExactPlan:
    spec: PlanarSpec
    opts: ExactOptions
    admittance: Admittance
    segments: dict[str, SegmentEval]
    paths: list[dict]
    steps: list[Step] | None
    chosen_path: list[str] | None
    why_none: str | None
    damping_range: dict | None = None


def _per_load(margin: np.ndarray, m: np.ndarray, ell: float) -> np.ndarray:
    """Margins per unit wrench norm |(F, M/ℓ)| = sqrt(1 + (m/ℓ)²): robustness relative to the
    load applied, so that a larger moment does not buy a larger margin by itself."""
    return margin / np.sqrt(1.0 + (np.asarray(m) / ell) ** 2)


def _robust(W_margin: np.ndarray, grid: Grid) -> tuple[float, float, float]:
    k = int(np.argmax(W_margin))
    i, j = np.unravel_index(k, grid.shape)
    return float(grid.alpha[i]), float(grid.m[j]), float(W_margin[k])


def _step_margin_fn(segs: list[str], spec, opts, adm):
    ell = spec.L + spec.d

    def f(alpha, m):
        W = wrench_rows(np.clip(alpha, -ALPHA_LIMIT, ALPHA_LIMIT), m)
        raw = np.minimum.reduce([evaluate_segment(s, spec, opts, adm, W).margin for s in segs])
        return _per_load(raw, W[:, 2], ell)
    return f


def _refine(segs, spec, opts, adm, alpha, m, grid: Grid):
    """A finer grid (a 7 × 7 patch at a third of the spacing, twice) around the best point."""
    f = _step_margin_fn(segs, spec, opts, adm)
    da = grid.alpha[1] - grid.alpha[0]
    dm = grid.m[1] - grid.m[0]
    best = (float(f(alpha, m)[0]), alpha, m)
    for _ in range(2):
        da, dm = da / 3, dm / 3
        A, M = np.meshgrid(np.clip(best[1] + da * np.arange(-3, 4), -ALPHA_LIMIT, ALPHA_LIMIT),
                           best[2] + dm * np.arange(-3, 4), indexing="ij")
        M = np.clip(M, -opts.m_limit, opts.m_limit)
        vals = f(A.ravel(), M.ravel())
        k = int(np.argmax(vals))
        if vals[k] > best[0]:
            best = (float(vals[k]), float(A.ravel()[k]), float(M.ravel()[k]))
    return best


def _run_around(ok, j: int) -> tuple[int, int]:
    """First and last index of the run of True in ``ok`` that contains index ``j``."""
    lo = j
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = j
    while hi < len(ok) - 1 and ok[hi + 1]:
        hi += 1
    return lo, hi


def _interval(segs, spec, opts, adm, alpha, m) -> tuple[float, float] | None:
    """The admissible M/F interval at α that contains m (801 samples, then bisection)."""
    f = _step_margin_fn(segs, spec, opts, adm)
    ms = np.linspace(-opts.m_limit, opts.m_limit, 801)
    ok = f(np.full(ms.shape, alpha), ms) > 0
    j = int(np.argmin(np.abs(ms - m)))
    if not ok[j]:
        return None
    lo, hi = _run_around(ok, j)

    def edge(a_in, a_out):
        # one vectorised pass of 201 samples between the last admissible and first
        # inadmissible sample (resolution 1/200 of the coarse spacing)
        xs = np.linspace(a_in, a_out, 201)
        good = f(np.full(xs.shape, alpha), xs) > 0
        k = int(np.argmin(good)) if not good.all() else len(xs)
        return float(xs[max(k - 1, 0)])

    low = ms[lo] if lo == 0 else edge(ms[lo], ms[lo - 1])
    high = ms[hi] if hi == len(ms) - 1 else edge(ms[hi], ms[hi + 1])
    return float(low), float(high)


def _grids(spec: PlanarSpec, opts: ExactOptions) -> tuple[Grid, dict[str, Grid]]:
    """The (α, M/F) grid, and the segments evaluated on a finer one of their own."""
    grid = Grid.make(opts.m_limit, opts.n_alpha, opts.n_m, ALPHA_LIMIT)
    # The push's admissible M/F band is narrow (its width grows with the depth, about
    # sin α times the depth of the flat contact): it gets its own fine grid.
    fine = Grid.make(min(opts.m_limit, spec.L + spec.D), 59, 481, ALPHA_LIMIT)
    return grid, {name: fine for name in FINE_GRID}


def step_region(plan: ExactPlan, i: int) -> tuple[Grid, np.ndarray]:
    """Step ``i``'s grid and its margin per unit load on it (shape ``grid.shape``):
    the smallest exact-model margin over the step's segments; > 0 is certified."""
    grid, grids = _grids(plan.spec, plan.opts)
    names = plan.steps[i].segments
    g = grids.get(names[0], grid)
    margin = _per_load(np.minimum.reduce([plan.segments[s].margin for s in names]),
                       g.wrenches()[:, 2], plan.spec.L + plan.spec.d)
    return g, margin.reshape(g.shape)


def plan_exact(spec: PlanarSpec, adm: Admittance | None = None, with_range: bool = True,
               progress=None) -> ExactPlan:
    opts = ExactOptions.from_spec(spec)
    adm = adm or admittance_from_spec(spec)
    lat = Latency.from_spec(spec)
    grid, grids = _grids(spec, opts)
    W = grid.wrenches()
    segs: dict[str, SegmentEval] = {}
    lengths = opts.damping_lengths or (adm.length,)

    def seg_eval(name, pre=None):
        Wn = grids[name].wrenches() if name in grids else W
        vals = [evaluate_segment(name, spec, opts, Admittance(ell, adm.centre), Wn, pre)
                for ell in lengths]
        out = vals[0]
        out.margin = np.minimum.reduce([v.margin for v in vals])
        return out

    paths_out = []
    best = None
    names = list(dict.fromkeys(n for p in motion_paths() for n in p))  # progress(done, total)
    if progress is not None:
        progress(0, len(names))
    for path in motion_paths():
        steps: list[list[str]] = []
        ok_path = True
        why = None
        running = None
        for name in path:
            prev = path[path.index(name) - 1] if path.index(name) > 0 else None
            if name not in segs:
                # Across an unsensed boundary the same wrench must carry on: evaluate only there.
                pre_mask = (running > 0) if (running is not None and (prev, name) not in SENSED) else None
                segs[name] = seg_eval(name, pre_mask)
                if progress is not None:
                    progress(len(segs), len(names))
            ev = segs[name]
            if not ev.certifiable:
                ok_path, why = False, f"no wrench certifies segment '{name}' ({ev.description})"
                break
            if running is not None and name not in grids and np.any(np.minimum(running, ev.margin) > 0):
                running = np.minimum(running, ev.margin)
                steps[-1].append(name)
            else:
                prev = steps[-1][-1] if steps else None
                if prev is not None and (prev, name) not in SENSED:
                    ok_path, why = False, (f"no single wrench certifies '{prev}' and '{name}' and the "
                                           "boundary between them is not sensed")
                    break
                steps.append([name])
                running = ev.margin.copy()
        paths_out.append({"segments": path, "certified": ok_path, "why_not": why,
                          "steps": [list(s) for s in steps] if ok_path else None})
        if ok_path and (best is None or len(steps) < len(best[1])):
            best = (path, steps)
    if best is None:
        reasons = "; ".join(p["why_not"] for p in paths_out)
        return ExactPlan(spec, opts, adm, segs, paths_out, None, None,
                         f"no certified path from the start: {reasons}")
    path, step_segs = best
    steps_out: list[Step] = []
    for i, segnames in enumerate(step_segs):
        g = grids.get(segnames[0], grid)
        margin = _per_load(np.minimum.reduce([segs[s].margin for s in segnames]), g.wrenches()[:, 2],
                           spec.L + spec.d)
        tilt_switch = i + 1 < len(step_segs) and SENSED[(segnames[-1], step_segs[i + 1][0])] == "tilt"
        if tilt_switch:
            # Only wrenches whose residual band after the switch the push can bring back.
            ok = np.where(margin > 0)[0]
            fits = switch_rule(g.wrenches()[ok], spec, opts, adm, lat)["slack"] > 0
            margin = margin.copy()
            margin[ok[~fits]] = -1.0
            if not np.any(margin > 0):
                return ExactPlan(spec, opts, adm, segs, paths_out, None, None,
                                 "no certified path from the start: no turn wrench leaves a residual "
                                 "tilt after the switch (run-on and sensing interval) that the push "
                                 "is certified to bring back")
        a, m, _ = _robust(margin, g)
        val, a2, m2 = _refine(segnames, spec, opts, adm, a, m, g)
        if not tilt_switch or switch_rule(wrench_rows(a2, m2), spec, opts, adm, lat)["slack"][0] > 0:
            a, m = a2, m2
        else:
            val = float(margin.max())
        iv = _interval(segnames, spec, opts, adm, a, m)
        switch = None
        if i + 1 < len(step_segs):
            kind = SENSED[(segnames[-1], step_segs[i + 1][0])]
            if kind == "tilt":
                sw = switch_rule(wrench_rows(a, m), spec, opts, adm, lat)
                switch = {"tilt_below": float(sw["tilt_below"][0]),
                          "residual_band": [float(sw["band"][0][0]), float(sw["band"][1][0])],
                          "residual_bound": float(sw["bound"]), "tilt_rate": float(sw["rate"][0]),
                          "run_on": float(sw["over"][0])}
        steps_out.append(Step(segnames, a, m, val, iv, switch))
    plan = ExactPlan(spec, opts, adm, segs, paths_out, steps_out, path, None)
    if with_range:
        plan.damping_range = damping_range(plan)
    return plan


def strategy_margin(plan: ExactPlan, adm: Admittance) -> float:
    """Smallest margin of the plan's steps at their wrenches under another admittance."""
    out = math.inf
    for st in plan.steps or []:
        W = wrench_rows(st.alpha, st.m)
        for s in st.segments:
            out = min(out, float(evaluate_segment(s, plan.spec, plan.opts, adm, W).margin[0]))
    return out


def damping_range(plan: ExactPlan, factors=None) -> dict:
    """The interval of rotational damping lengths (around the plan's) over which every step
    stays certified at its wrench (sampled on a geometric sweep, edges bisected)."""
    ell0 = plan.admittance.length
    factors = np.geomspace(0.2, 5.0, 17) if factors is None else factors
    ok = [strategy_margin(plan, Admittance(ell0 * f, plan.admittance.centre)) > 0 for f in factors]
    j0 = int(np.argmin(np.abs(np.log(factors))))
    if not ok[j0]:
        return {"certified_at_spec": False, "low": None, "high": None}
    lo, hi = _run_around(ok, j0)
    return {"certified_at_spec": True, "low": float(ell0 * factors[lo]), "high": float(ell0 * factors[hi]),
            "low_is_sweep_end": lo == 0, "high_is_sweep_end": hi == len(factors) - 1}
