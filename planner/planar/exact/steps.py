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

Before them, for starts the ε box puts off configuration 3, the branch
(:data:`planner.planar.exact.segments.BRANCH`; each step skipped when its
switch condition holds at the start): ``1 slide`` (VR on TR toward the
hole, until the low corner is below the rim), ``2 drop`` (down FR over CR
until FB meets CL) and, when a wrench certifies it, ``4 slide`` (a peg left
of 3, CL on FB with FR off CR: the bottom face slides right over CL until FR
meets CR; also where the top-surface slide ran on past its switch over the
robot's latency and response time, ``ExactOptions.overtravel``).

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

from contacts.planar.exact import Admittance, Grid, admittance_from_spec, wrench_rows
from contacts.planar.model import corner_crossing_tilt
from contacts.spec import PlanarSpec
from planner.planar.exact.options import MIN_STEP_MARGIN, ExactOptions  # noqa: F401  (re-exported)
from planner.planar.exact.robust import (
    FRACTIONS,
    SPEED_LADDER,
    RobustEnvelope,
    best_gain,
    crossing_escape,
    robust_options,
    switch_at,
    switch_fits,
    tilt_switch,
)
from planner.planar.exact.segments import (
    BRANCH,
    REQUIRED_BRANCH,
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

ALPHA_LIMIT = 1.45  # rad: the grid's force directions (the force must push the peg toward the hole)
NO_CERTIFIED_PATH = 3  # exit code of `chamferless plan` when no certified strategy exists
FINE_GRID = ("upright push",)  # segments that always start a step and get the fine M/F grid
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
    # the fraction of the full force the step is driven with: a slower turn runs on less after
    # its switch (the quasi-static certificate depends on the wrench's direction only)
    speed: float = 1.0
    tilt_gain: float = 0.0  # m/rad: the step's M/F is m − tilt_gain·θ, re-read at every sensing
    # a step through the corner crossing: whether its wrench escapes the two-point state there
    # (robust.crossing_escape; None: the step does not cross it)
    crossing_escapes: bool | None = None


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
    envelope: dict | None = None  # the robots it is certified on (RobustEnvelope.describe)
    failed_on: str | None = None  # what failed when no steps: "mechanics", "switch" or "avoid"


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
# When no certified turn escapes the two-point state at the corner crossing, the turn is
# chosen among those within this of the best escape value (per unit load).
CROSSING_NEAR = 0.05


def _evaluate_branch(spec: PlanarSpec, opts: ExactOptions, adm: Admittance, W: np.ndarray,
                     segs: dict[str, SegmentEval]) -> ExactOptions | None:
    """The branch's segments evaluated into ``segs``, and the options the plan goes on with
    (``branch`` the number of its motions), or None when the slide and the drop do not certify.

    The bottom slide first, at the tilts its own drift widens; where it certifies, the slide
    and the drop there too, and the plan has all three.  Otherwise the slide and the drop at
    their two drifts, the two-motion plan (an uncertified bottom slide listed as such)."""
    # Without position uncertainty (ε = 0) no start lands off configuration 3: no branch.
    if spec.uncertainty <= 0:
        return None
    three = replace(opts, branch=len(BRANCH))
    bottom = evaluate_segment("4 slide", spec, three, adm, W)
    if bottom.certifiable:
        full = {name: evaluate_segment(name, spec, three, adm, W) for name in REQUIRED_BRANCH}
        if all(ev.certifiable for ev in full.values()):
            segs.update({**full, "4 slide": bottom})
            return three
    two = replace(opts, branch=len(REQUIRED_BRANCH))
    for name in REQUIRED_BRANCH:
        segs[name] = evaluate_segment(name, spec, two, adm, W)
    if not bottom.certifiable:
        segs["4 slide"] = bottom
    return two if all(segs[name].certifiable for name in REQUIRED_BRANCH) else None


def _branch_names(opts: ExactOptions) -> list[str]:
    """The branch steps of a plan with a branch: its first ``opts.branch`` motions."""
    return list(BRANCH[:opts.branch])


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
                  grids: dict[str, Grid], segs: dict[str, SegmentEval],
                  progress: Callable | None) -> tuple[list[dict], tuple[list[str], list[list[str]]] | None]:
    """Every motion path with its steps or why not; the certified one with the fewest steps."""
    def seg_eval(name: str, pre: np.ndarray | None = None) -> SegmentEval:
        Wn = grids[name].wrenches() if name in grids else W
        if name == "upright push":  # the tilt feedback gain with the largest robust margin
            def ev(o, every):
                sub = np.zeros(len(Wn), bool)
                sub[::every] = True
                return evaluate_segment(name, spec, o, adm, Wn, sub if pre is None else sub & pre)
            return best_gain(ev, spec, opts, lambda mg: _per_load(mg, Wn[:, 2], spec.L + spec.d))[1]
        return evaluate_segment(name, spec, opts, adm, Wn, pre)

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
    """The branch's steps, for starts off configuration 3, each with its switch condition."""
    out = []
    for name in _branch_names(opts):
        a, m, _ = _robust(_per_load(segs[name].margin, W[:, 2], spec.L + spec.d), grid)
        val, a, m = _refine([name], spec, opts, adm, a, m, grid)
        # FB meets CL only above the corner-crossing tilt: a peg already past it (a start
        # of the ε box beyond θc) ends the drop at once instead of sinking into 5.
        # The bottom slide ends in 3 (FR meets CR), or below θc, where VL passes CL.
        switch = ({"low_corner_depth": drop_switch_depth(spec, opts)} if name == "1 slide"
                  else {"contacts": ["FB/CL" if name == "2 drop" else "FR/CR"],
                        "or_tilt_below": corner_crossing_tilt(spec)})
        out.append(Step([name], a, m, val, _interval([name], spec, opts, adm, a, m),
                        switch, branch=True))
    return out


def _away_from(margin: np.ndarray, g: Grid, avoided: tuple[float, ...]) -> np.ndarray:
    """The margin with the wrenches within AVOID_ALPHA in α of an avoided force set to -1."""
    rows_alpha = np.repeat(g.alpha, len(g.m))
    near = np.zeros(len(rows_alpha), bool)
    for a_prev in avoided:
        near |= np.abs(rows_alpha - a_prev) < AVOID_ALPHA
    return np.where(near, -1.0, margin)


def _step_wrench(segnames: list[str], margin: np.ndarray, g: Grid, switch: tuple | None,
                 avoided: tuple[float, ...], spec: PlanarSpec, opts: ExactOptions,
                 adm: Admittance) -> tuple[float, float, float]:
    """A step's (α, M/F, margin): the most robust grid point, refined if that keeps the rules.
    ``switch``: (lat, renv, speed) of a step that ends at a tilt switch."""
    a, m, _ = _robust(margin, g)
    val, a2, m2 = _refine(segnames, spec, opts, adm, a, m, g)
    if any(abs(a2 - a_prev) < AVOID_ALPHA for a_prev in avoided):
        # the refinement may not step back next to an avoided force
        a2, m2 = a, m
        val = float(step_margin_fn(segnames, spec, opts, adm)(a, m)[0])
    if switch is None or switch_at(a2, m2, spec, opts, adm, *switch)["slack"][0] > 0:
        a, m = a2, m2
    else:
        val = float(margin.max())
    return a, m, val


def _main_step(i: int, step_segs: list[list[str]], spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
               lat: Latency, renv: RobustEnvelope, segs: dict[str, SegmentEval], grid: Grid,
               grids: dict[str, Grid], avoid: tuple[tuple[float, ...], ...]
               ) -> tuple[Step | None, str | None]:
    """Main step ``i`` of the chosen path, or why it has no wrench (None, the reason)."""
    segnames = step_segs[i]
    g = grids.get(segnames[0], grid)
    margin = _per_load(np.minimum.reduce([segs[s].margin for s in segnames]), g.wrenches()[:, 2],
                       spec.L + spec.d)
    at_tilt = i + 1 < len(step_segs) and SENSED[(segnames[-1], step_segs[i + 1][0])] == "tilt"
    switch_args = None
    escapes = None
    if "2 turn" in segnames:
        # Only the wrenches the two-point state at the corner crossing cannot hold; when none
        # does even on the nominal robot alone, the others, and the report says so.
        esc = crossing_escape(spec, opts, g.wrenches())
        escapes = bool(np.any((margin > 0) & (esc > 0)))
        if escapes:
            margin = np.where(esc > 0, np.minimum(margin, esc), -1.0)
        elif renv.fraction > 0:
            return None, ("no wrench that certifies the turn over the envelope's friction and "
                          "damping range escapes the two-point state at the corner crossing "
                          "(the hold LP of configuration 5 at θc can hold every one)")
        elif np.any(margin > 0):
            # none escapes: those nearest to escaping (measured: the farthest from it wedge)
            best = float(np.max(esc[margin > 0]))
            margin = np.where(esc >= best - CROSSING_NEAR, margin, -1.0)
    if at_tilt:
        # Only wrenches whose residual band after the switch the push can bring back on every
        # robot of the envelope, at the fastest turn speed that allows one.
        margin, speed = switch_fits(margin, g, grid, segs[segnames[-1]], spec, opts, adm, lat, renv)
        if not np.any(margin > 0):
            return None, ("no certified path from the start: no turn wrench, even at "
                          f"{SPEED_LADDER[-1]:g} of the full force, leaves a residual tilt after the "
                          "switch (run-on over the robot's latency and response time, sensing "
                          "interval, tilt noise) that the push is certified to bring back")
        switch_args = (lat, renv, speed)
    if i < len(avoid) and avoid[i]:
        margin = _away_from(margin, g, avoid[i])
        if not np.any(margin > 0):
            return None, (f"no further candidate: every certified wrench of step "
                          f"{', '.join(segnames)} is within {AVOID_ALPHA} rad in α of one "
                          "already measured not to work")
    a, m, val = _step_wrench(segnames, margin, g, switch_args, avoid[i] if i < len(avoid) else (),
                             spec, opts, adm)
    if val < opts.min_step_margin:
        return None, (f"the best wrench of step {', '.join(segnames)} clears its tests by only "
                      f"{val:.3g} per unit load, below planner.min_step_margin "
                      f"{opts.min_step_margin:g}: it sits on the certified region's boundary")
    iv = _interval(segnames, spec, opts, adm, a, m)
    switch = tilt_switch(a, m, spec, opts, adm, *switch_args) if switch_args else None
    gain = opts.push_gain if "upright push" in segnames else 0.0
    return Step(segnames, a, m, val, iv, switch, speed=switch_args[2] if switch_args else 1.0,
                tilt_gain=gain, crossing_escapes=escapes), None


def plan_exact(spec: PlanarSpec, adm: Admittance | None = None, with_range: bool = True,
               progress=None, avoid: tuple[tuple[float, ...], ...] = (), robust: bool = True) -> ExactPlan:
    """The exact-formulation plan, certified over the declared robot envelope
    (:mod:`planner.planar.exact.robust`), or over the largest fraction of it that allows
    one (``plan.envelope``); ``robust=False``: over the nominal robot only.  ``avoid[i]``:
    force angles α (rad) that main step i (after the branch steps) must stay AVOID_ALPHA
    away from, for the next candidate when ``plan --verify`` measures that a strategy does
    not work."""
    from contacts.robot import robot_from_spec

    env = robot_from_spec(spec)
    k_mech, k_switch = (0, 0) if robust else (len(FRACTIONS) - 1,) * 2
    first = None
    while True:
        renv = RobustEnvelope.from_robot(env, FRACTIONS[k_mech], FRACTIONS[k_switch])
        plan = _plan_over(spec, adm, renv, progress, avoid)
        first = first or plan
        last = len(FRACTIONS) - 1
        # shrink the ranges that decide what failed: the switch's, or the mechanics'
        if plan.steps is not None or (k_switch if plan.failed_on == "switch" else k_mech) == last:
            break
        if plan.failed_on == "switch":
            k_switch += 1
        else:
            k_mech += 1
    plan.envelope = {**renv.describe(), "certified": plan.steps is not None,
                     "full_envelope_why_not": None if first is plan else first.why_none}
    if with_range and plan.steps is not None:
        plan.damping_range = damping_range(plan)
    return plan


def _plan_over(spec: PlanarSpec, adm: Admittance | None, renv: RobustEnvelope, progress,
               avoid: tuple[tuple[float, ...], ...]) -> ExactPlan:
    """The plan certified on every robot of ``renv`` (None steps, and why, when none is)."""
    adm = adm or admittance_from_spec(spec)
    opts = robust_options(ExactOptions.from_spec(spec), renv, adm)
    lat = Latency.from_spec(spec)
    grid, grids = _grids(spec, opts)
    W = grid.wrenches()
    segs: dict[str, SegmentEval] = {}
    # The branch for starts off configuration 3 first: when it certifies, the 3 slide must
    # also take the tilts it may land at (ExactOptions.branch widens its top).
    ob = _evaluate_branch(spec, opts, adm, W, segs)
    branch_ok = ob is not None
    if branch_ok:
        opts = ob
    paths_out, best = _search_paths(spec, opts, adm, W, grids, segs, progress)
    if best is None:
        return ExactPlan(spec, opts, adm, segs, paths_out, None, None,
                         _no_path_why(paths_out, segs, spec), failed_on="mechanics")
    path, step_segs = best
    opts = replace(opts, push_gain=segs["upright push"].extra.get("push_gain", 0.0)
                   if "upright push" in segs else 0.0)
    steps_out: list[Step] = []
    if branch_ok:
        steps_out += _branch_steps(spec, opts, adm, segs, W, grid)
        path = _branch_names(opts) + list(path)
    for i in range(len(step_segs)):
        step, why = _main_step(i, step_segs, spec, opts, adm, lat, renv, segs, grid, grids, avoid)
        if step is None:
            kind = ("switch" if "switch" in why else
                    "mechanics" if "corner crossing" in why or "min_step_margin" in why else "avoid")
            return ExactPlan(spec, opts, adm, segs, paths_out, None, None, why, failed_on=kind)
        steps_out.append(step)
    return ExactPlan(spec, opts, adm, segs, paths_out, steps_out, path, None)


def strategy_margin(plan: ExactPlan, adm: Admittance) -> float:
    """Smallest margin of the plan's steps at their wrenches under another admittance."""
    out = math.inf
    one = replace(plan.opts, conditions=((1.0, 1.0),))  # this admittance alone
    for st in plan.steps or []:
        W = wrench_rows(st.alpha, st.m)
        for s in st.segments:
            out = min(out, float(evaluate_segment(s, plan.spec, one, adm, W).margin[0]))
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
