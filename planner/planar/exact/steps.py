"""Planar planning with the exact damped-Coulomb model: certified motions, steps, switches.

The default planar formulation (``chamferless plan --formulation exact``).

The search runs over the planar configurations (:mod:`contacts.planar`,
graph of :mod:`planner.planar.thesis.graph`) with the motions a peg really makes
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
θ5(h) (from eqs 2.5–2.6, :func:`planner.planar.thesis.strategy.goal_tilt`), so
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
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from contacts.errors import InputError
from contacts.planar.exact import Admittance, Grid, admittance_from_spec, wrench_rows
from contacts.planar.model import corner_crossing_tilt
from contacts.spec import PlanarSpec
from planner.planar.exact.segments import (
    BRANCH,
    SENSED,
    SegmentEval,
    drop_switch_depth,
    evaluate_segment,
    motion_paths,
)
from planner.planar.exact.switch import (  # noqa: F401  (the switch model, re-exported)
    RESPONSE_STEPS,
    SENSE_INTERVAL,
    Latency,
    residual_bound,
    switch_holds,
    switch_rule,
    turn_run_ons,
)
from planner.planar.thesis.strategy import goal_tilt

ALPHA_LIMIT = 1.45  # rad: the grid's force directions (the force must push the peg toward the hole)
NO_CERTIFIED_PATH = 3  # exit code of `chamferless plan` when no certified strategy exists
FINE_GRID = ("upright push",)  # segments that always start a step and get the fine M/F grid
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
    branch: bool = False  # the plan has the branch for starts in configuration 1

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
        return ExactOptions(m_limit, float(cm), goal, popts.initial_tilt, spec.uncertainty / spec.d,
                            theta_s, 0.5 * math.sqrt(spec.D ** 2 - spec.d ** 2),
                            damping_lengths=lengths)


# ----------------------------------------------------------------------------- plan
@dataclass
class Step:
    segments: list[str]
    alpha: float
    m: float
    margin: float
    interval: tuple[float, float] | None
    switch: dict | None
    branch: bool = False  # skipped when its switch condition holds at the start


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


def step_margin_fn(segs: list[str], spec, opts, adm) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The step's margin per unit load at wrenches (alpha, M/F): the least over its segments."""
    ell = spec.L + spec.d

    def f(alpha, m):
        W = wrench_rows(np.clip(alpha, -ALPHA_LIMIT, ALPHA_LIMIT), m)
        raw = np.minimum.reduce([evaluate_segment(s, spec, opts, adm, W).margin for s in segs])
        return _per_load(raw, W[:, 2], ell)
    return f


def _refine(segs, spec, opts, adm, alpha, m, grid: Grid):
    """A finer grid (a 7 × 7 patch at a third of the spacing, twice) around the best point."""
    f = step_margin_fn(segs, spec, opts, adm)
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
    f = step_margin_fn(segs, spec, opts, adm)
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


AVOID_ALPHA = 0.15  # rad: a next candidate's step force differs at least this much in α


def _min_over_lengths(name: str, spec: PlanarSpec, opts: ExactOptions, adm: Admittance, W: np.ndarray,
                      lengths: tuple[float, ...], pre: np.ndarray | None = None) -> SegmentEval:
    """The segment at the wrench rows W, its margin the least over the damping ``lengths``."""
    vals = [evaluate_segment(name, spec, opts, Admittance(ell, adm.centre), W, pre) for ell in lengths]
    out = vals[0]
    out.margin = np.minimum.reduce([v.margin for v in vals])
    return out


def _evaluate_branch(spec: PlanarSpec, ob: ExactOptions, adm: Admittance, W: np.ndarray,
                     lengths: tuple[float, ...], segs: dict[str, SegmentEval]) -> bool:
    """The branch's segments evaluated into ``segs``; whether every one of them certifies."""
    # Without position uncertainty (ε = 0) no start lands on the top surface: no branch.
    for name in BRANCH if spec.uncertainty > 0 else ():
        segs[name] = _min_over_lengths(name, spec, ob, adm, W, lengths)
    return spec.uncertainty > 0 and all(segs[name].certifiable for name in BRANCH)


def _path_steps(path: list[str], segs: dict[str, SegmentEval], seg_eval: Callable, grids: dict[str, Grid],
                progress: Callable | None, total: int) -> tuple[list[list[str]], str | None]:
    """One motion path cut into steps one wrench each certifies, and why not (None: certified)."""
    steps: list[list[str]] = []
    running = None
    for name in path:
        prev = path[path.index(name) - 1] if path.index(name) > 0 else None
        if name not in segs:
            # Across an unsensed boundary the same wrench must carry on: evaluate only there.
            pre_mask = (running > 0) if (running is not None and (prev, name) not in SENSED) else None
            segs[name] = seg_eval(name, pre_mask)
            if progress is not None:
                progress(len(segs), total)
        ev = segs[name]
        if not ev.certifiable:
            return steps, f"no wrench certifies segment '{name}' ({ev.description})"
        if running is not None and name not in grids and np.any(np.minimum(running, ev.margin) > 0):
            running = np.minimum(running, ev.margin)
            steps[-1].append(name)
        else:
            prev = steps[-1][-1] if steps else None
            if prev is not None and (prev, name) not in SENSED:
                return steps, (f"no single wrench certifies '{prev}' and '{name}' and the "
                               "boundary between them is not sensed")
            steps.append([name])
            running = ev.margin.copy()
    return steps, None


def _search_paths(spec: PlanarSpec, opts: ExactOptions, adm: Admittance, W: np.ndarray,
                  grids: dict[str, Grid], lengths: tuple[float, ...], segs: dict[str, SegmentEval],
                  progress: Callable | None) -> tuple[list[dict], tuple[list[str], list[list[str]]] | None]:
    """Every motion path with its steps or why not; the certified one with the fewest steps."""
    def seg_eval(name: str, pre: np.ndarray | None = None) -> SegmentEval:
        Wn = grids[name].wrenches() if name in grids else W
        return _min_over_lengths(name, spec, opts, adm, Wn, lengths, pre)

    paths_out = []
    best = None
    names = list(BRANCH) + list(dict.fromkeys(n for p in motion_paths() for n in p))
    if progress is not None:  # progress(done, total) in segments evaluated
        progress(len(segs), len(names))
    for path in motion_paths():
        steps, why = _path_steps(path, segs, seg_eval, grids, progress, len(names))
        ok_path = why is None
        paths_out.append({"segments": path, "certified": ok_path, "why_not": why,
                          "steps": [list(s) for s in steps] if ok_path else None})
        if ok_path and (best is None or len(steps) < len(best[1])):
            best = (path, steps)
    return paths_out, best


def _no_path_why(paths_out: list[dict], segs: dict[str, SegmentEval], spec: PlanarSpec) -> str:
    """Why no motion path is certified, from each path's reason."""
    reasons = "; ".join(dict.fromkeys(p["why_not"] for p in paths_out))
    if not segs["3 slide"].certifiable:
        reasons += (f"; so no certified strategy reaches the corner crossing (at μ = {spec.mu:g} "
                    "each test alone admits wrenches at every state of configuration 3, but no "
                    "wrench keeps both contacts, lowers the tilt and escapes the hold LP at once)")
    return f"no certified path from the start: {reasons}"


def _branch_steps(spec: PlanarSpec, opts: ExactOptions, adm: Admittance, segs: dict[str, SegmentEval],
                  W: np.ndarray, grid: Grid) -> list[Step]:
    """The branch's steps, for starts in configuration 1, each with its switch condition."""
    out = []
    for name in BRANCH:
        a, m, _ = _robust(_per_load(segs[name].margin, W[:, 2], spec.L + spec.d), grid)
        val, a, m = _refine([name], spec, opts, adm, a, m, grid)
        # FB meets CL only above the corner-crossing tilt: a peg already past it (a start
        # of the ε box beyond θc) ends the drop at once instead of sinking into 5.
        switch = ({"low_corner_depth": drop_switch_depth(spec, opts)} if name == "1 slide"
                  else {"contacts": ["FB/CL"], "or_tilt_below": corner_crossing_tilt(spec)})
        out.append(Step([name], a, m, val, _interval([name], spec, opts, adm, a, m),
                        switch, branch=True))
    return out


def _switch_fits(margin: np.ndarray, g: Grid, grid: Grid, last: SegmentEval, spec: PlanarSpec,
                 opts: ExactOptions, adm: Admittance, lat: Latency) -> np.ndarray:
    """The margin, -1 at wrenches whose residual band after the switch the push cannot bring back."""
    ok = np.where(margin > 0)[0]
    ends = last.extra.get("end_l")
    reuse = ends is not None and not opts.damping_lengths and g is grid
    fits = switch_rule(g.wrenches()[ok], spec, opts, adm, lat,
                       ends[ok] if reuse else None)["slack"] > 0
    margin = margin.copy()
    margin[ok[~fits]] = -1.0
    return margin


def _away_from(margin: np.ndarray, g: Grid, avoided: tuple[float, ...]) -> np.ndarray:
    """The margin with the wrenches within AVOID_ALPHA in α of an avoided force set to -1."""
    rows_alpha = np.repeat(g.alpha, len(g.m))
    near = np.zeros(len(rows_alpha), bool)
    for a_prev in avoided:
        near |= np.abs(rows_alpha - a_prev) < AVOID_ALPHA
    return np.where(near, -1.0, margin)


def _step_wrench(segnames: list[str], margin: np.ndarray, g: Grid, tilt_switch: bool,
                 avoided: tuple[float, ...], spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                 lat: Latency) -> tuple[float, float, float]:
    """A step's (α, M/F, margin): the most robust grid point, refined if that keeps the rules."""
    a, m, _ = _robust(margin, g)
    val, a2, m2 = _refine(segnames, spec, opts, adm, a, m, g)
    if any(abs(a2 - a_prev) < AVOID_ALPHA for a_prev in avoided):
        # the refinement may not step back next to an avoided force
        a2, m2 = a, m
        val = float(step_margin_fn(segnames, spec, opts, adm)(a, m)[0])
    if not tilt_switch or switch_rule(wrench_rows(a2, m2), spec, opts, adm, lat)["slack"][0] > 0:
        a, m = a2, m2
    else:
        val = float(margin.max())
    return a, m, val


def _tilt_switch(a: float, m: float, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                 lat: Latency) -> dict:
    """The sensed tilt switch at the end of a step with wrench (α, M/F), and its prediction."""
    sw = switch_rule(wrench_rows(a, m), spec, opts, adm, lat)
    return {"tilt_below": float(sw["tilt_below"][0]),
            "residual_band": [float(sw["band"][0][0]), float(sw["band"][1][0])],
            "residual_bound": float(sw["bound"]), "tilt_rate": float(sw["rate"][0]),
            "run_on": float(sw["over"][0])}


def _main_step(i: int, step_segs: list[list[str]], spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
               lat: Latency, segs: dict[str, SegmentEval], grid: Grid, grids: dict[str, Grid],
               avoid: tuple[tuple[float, ...], ...]) -> tuple[Step | None, str | None]:
    """Main step ``i`` of the chosen path, or why it has no wrench (None, the reason)."""
    segnames = step_segs[i]
    g = grids.get(segnames[0], grid)
    margin = _per_load(np.minimum.reduce([segs[s].margin for s in segnames]), g.wrenches()[:, 2],
                       spec.L + spec.d)
    tilt_switch = i + 1 < len(step_segs) and SENSED[(segnames[-1], step_segs[i + 1][0])] == "tilt"
    if tilt_switch:
        # Only wrenches whose residual band after the switch the push can bring back.
        margin = _switch_fits(margin, g, grid, segs[segnames[-1]], spec, opts, adm, lat)
        if not np.any(margin > 0):
            return None, ("no certified path from the start: no turn wrench leaves a residual "
                          "tilt after the switch (run-on and sensing interval) that the push "
                          "is certified to bring back")
    if i < len(avoid) and avoid[i]:
        margin = _away_from(margin, g, avoid[i])
        if not np.any(margin > 0):
            return None, (f"no further candidate: every certified wrench of step "
                          f"{', '.join(segnames)} is within {AVOID_ALPHA} rad in α of one "
                          "already measured not to work")
    a, m, val = _step_wrench(segnames, margin, g, tilt_switch, avoid[i] if i < len(avoid) else (),
                             spec, opts, adm, lat)
    iv = _interval(segnames, spec, opts, adm, a, m)
    switch = None
    if i + 1 < len(step_segs):
        kind = SENSED[(segnames[-1], step_segs[i + 1][0])]
        if kind == "tilt":
            switch = _tilt_switch(a, m, spec, opts, adm, lat)
    return Step(segnames, a, m, val, iv, switch), None


def plan_exact(spec: PlanarSpec, adm: Admittance | None = None, with_range: bool = True,
               progress=None, avoid: tuple[tuple[float, ...], ...] = ()) -> ExactPlan:
    """The exact-formulation plan.  ``avoid[i]``: force angles α (rad) that main step i
    (after the branch steps) must stay AVOID_ALPHA away from, for the next candidate when
    ``plan --verify`` measures that a strategy does not work."""
    opts = ExactOptions.from_spec(spec)
    adm = adm or admittance_from_spec(spec)
    # the wrenches are chosen for the nominal robot; the envelope they hold over is
    # reported (planner.planar.exact.envelope), not assumed
    lat = Latency.from_spec(spec)
    grid, grids = _grids(spec, opts)
    W = grid.wrenches()
    segs: dict[str, SegmentEval] = {}
    lengths = opts.damping_lengths or (adm.length,)
    # The branch for starts in configuration 1 first: when it certifies, the 3 slide must
    # also take the tilts it may land at (ExactOptions.branch widens its top).
    ob = replace(opts, branch=True)
    branch_ok = _evaluate_branch(spec, ob, adm, W, lengths, segs)
    if branch_ok:
        opts = ob
    paths_out, best = _search_paths(spec, opts, adm, W, grids, lengths, segs, progress)
    if best is None:
        return ExactPlan(spec, opts, adm, segs, paths_out, None, None,
                         _no_path_why(paths_out, segs, spec))
    path, step_segs = best
    steps_out: list[Step] = []
    if branch_ok:
        steps_out += _branch_steps(spec, opts, adm, segs, W, grid)
        path = list(BRANCH) + list(path)
    for i in range(len(step_segs)):
        step, why = _main_step(i, step_segs, spec, opts, adm, lat, segs, grid, grids, avoid)
        if step is None:
            return ExactPlan(spec, opts, adm, segs, paths_out, None, None, why)
        steps_out.append(step)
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

    def ok(j: int) -> bool:
        return strategy_margin(plan, Admittance(ell0 * factors[j], plan.admittance.centre)) > 0

    from contacts.controller import certified_run

    # the same run _run_around finds on the full sweep, without evaluating beyond it
    run = certified_run(ok, factors)
    if run is None:
        return {"certified_at_spec": False, "low": None, "high": None}
    lo, hi = run
    return {"certified_at_spec": True, "low": float(ell0 * factors[lo]), "high": float(ell0 * factors[hi]),
            "low_is_sweep_end": lo == 0, "high_is_sweep_end": hi == len(factors) - 1}
