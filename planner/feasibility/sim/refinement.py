"""Simulation in the loop for ``plan --verify N``: verify a pose-feedback strategy and,
when it fails, refine its parameters with the simulator as the oracle.

* **Verification**: ``N`` trials of :mod:`planner.feasibility.sim.trials` from the
  planned start with the spec's perturbations, seed ``VERIFY_SEED`` -- not the seed
  of the later ``chamferless simulate --seed 0`` measurement, so that the measured
  rate is not the one the planner tuned on.
* **Refinement**, over the step parameters (:data:`planner.spatial.corner.strategy.PARAMS`),
  every candidate scored by its insertion rate on one fixed set of ``K_STARTS``
  perturbed starts (seed ``REFINE_SEED``), raced (stopped once it can no longer reach
  the elite), on the ``--workers`` processes:

  1. the *pivot lattice* (:func:`lattice`): the planner's certified values (the pivot
     rule of the start search and its seeds for the later steps) and the pivot rules
     around them, larger moments first among the alternatives;
  2. if no candidate is good enough yet, cross-entropy iterations: a Gaussian centred
     on the ``ELITE`` best, ``POPULATION`` samples each.

  It stops as soon as a candidate fails at most ``STOP_FAILURES`` refinement starts;
  the best candidate is then re-verified on the verification trials.

* **Over the declared robot envelope** (:func:`corner_robots`): when the spec's
  ``robot:`` envelope is not a single robot, verification runs its trials twice, at the
  nominal robot and, ``CORNER_TRIALS`` times as many, with trial ``i`` on single-factor
  corner ``i mod m`` of the envelope (its starts from a stream of their own,
  ``ROBOT_STREAM``), and both must reach ``REQUIRED``.  The refinement then always runs
  (its first candidate is the planner's own parameters, kept when they fail at most
  ``STOP_FAILURES`` of its starts).  When those parameters pass at the nominal robot it
  scores every candidate on ``K_ENVELOPE`` starts, a quarter at the nominal robot and the
  rest cycling over the corners, so the parameters are chosen for the whole envelope, not
  for the nominal robot; when they do not, it refines them at the nominal robot as above
  (``plan_spatial_corner``).  Acceptance again uses seeds that neither the trigger nor
  the refinement saw.  ``simulate --envelope`` then measures each corner on its own, on
  streams none of these use.
"""

from __future__ import annotations

import functools

import numpy as np

from planner.feasibility.sim.driver import WrenchStep
from planner.feasibility.sim.feedback import rule_from_report, switch_from_report
from planner.feasibility.sim.model import geometry
from planner.feasibility.sim.report_io import with_recovery
from planner.feasibility.sim.settings import settings_from_spec
from planner.feasibility.sim.trials import TrialPlan, run_jobs
from planner.policy.steps import SwitchCondition, SwitchKind
from planner.spatial.corner.recovery import recovery_section
from planner.spatial.corner.strategy import PARAMS, orientation_uncertainty, strategy_steps

VERIFY_SEED = 1
REFINE_SEED = 7
# the refined strategy is accepted on starts neither the trigger (VERIFY_SEED) nor the
# refinement (REFINE_SEED) saw
ACCEPT_SEED = 2
POPULATION = 10
ELITE = 3
ITERATIONS = 3
K_STARTS = 24
REQUIRED = 0.9  # the success rate a strategy must reach to count as working


def passes(nominal_rate: float, corner_rate: float | None) -> bool:
    """A verification passes: its nominal rate, and its corner rate where the envelope has
    corners, at least REQUIRED (``plan --verify`` decides with it, and ``check`` reads it)."""
    return nominal_rate >= REQUIRED and (corner_rate is None or corner_rate >= REQUIRED)

# Over the envelope: the corner trials are CORNER_TRIALS x the verification's n (4 per
# corner at n = 20 and 10 corners).  Too few to see one bad corner (thesis-3d at l x 2,
# 67 %, passed 39 of 40), so over an envelope the parameters are always chosen by the
# refinement, on K_ENVELOPE starts: a quarter at the nominal robot, the rest cycling over
# the corners (6 per corner): at 40 a 93 % candidate passed 40 of 40 by luck (square-peg).
CORNER_TRIALS = 2
K_ENVELOPE = 80
ROBOT_STREAM = 5  # the starts of the corner trials (the envelope check uses streams 2-4)


def corner_robots(spec, n: int, nominal_every: int = 0) -> list | None:
    """The robot of each of ``n`` trials, cycling over the declared envelope's single-factor
    corners (:meth:`contacts.robot.RobotEnvelope.corners`, the nominal left out), except
    that every ``nominal_every``-th trial from 0 (when given) is ``None``, the nominal
    robot; ``None`` when the envelope is one robot (nothing to cycle over)."""
    from contacts.robot import robot_from_spec

    corners = [c for name, c in robot_from_spec(spec).corners() if name != "nominal"]
    if not corners:
        return None
    out: list = []
    k = 0  # corner trials so far
    for i in range(n):
        if nominal_every and i % nominal_every == 0:
            out.append(None)
        else:
            out.append(corners[k % len(corners)])
            k += 1
    return out


def steps_of(params: dict, spec, recovery: bool = True) -> tuple[WrenchStep, ...]:
    """The steps of a parameter set as the simulator runs them (the slide a branch), with
    the plan's recovery (:mod:`planner.spatial.corner.recovery`) unless ``recovery`` is
    False (the refinement's candidates)."""
    out = []
    steps = strategy_steps(params, spec)
    for s in steps:
        until, skip = (_condition(s.get(k), spec.scale) for k in ("switch_condition", "skip_when"))
        out.append(WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), until, dict(s["rule"]),
                              rule=rule_from_report(s["rule"], spec.scale),
                              skip_at_start=bool(s.get("branch")), skip_when=skip, name=s["name"]))
    if not recovery:
        return tuple(out)
    return tuple(with_recovery(out, recovery_section(params, spec, steps), spec))


def _condition(sw: dict | None, scale: float):
    """A step's switch (or skip) condition as the policy tests it (depths in spec units)."""
    if not sw:
        return None
    if "low_corner_depth" in sw:
        return SwitchCondition(SwitchKind.LOW_DEPTH, depth=sw["low_corner_depth"] * scale)
    return switch_from_report(sw, scale)


def _plan(spec, start, params, seed, accepted, recovery: bool = True) -> TrialPlan:
    """The trials' plan at the nominal robot (``recovery``: as :func:`steps_of`)."""
    goal = min(spec.l, spec.w) / 2
    settings = settings_from_spec(spec)
    eps_t = settings.tilt_uncertainty if settings.tilt_uncertainty is not None \
        else orientation_uncertainty(spec)
    return TrialPlan(geometry(spec, goal), settings,
                     (("planner strategy", steps_of(params, spec, recovery)),),
                     start, goal, spec.uncertainty, eps_t, seed,
                     start_configuration=",".join(accepted))


def _plans(spec, start, params, seed, accepted, robots, stream: int,
           recovery: bool = True) -> list[TrialPlan]:
    """One plan per trial: nominal where ``robots[i]`` is None, else the nominal plan on that
    robot with its starts from ``stream`` (one plan per distinct robot, so that a
    candidate's 80 trials pickle as a few plans)."""
    from planner.feasibility.sim.envelope import on_robot

    nominal = _plan(spec, start, params, seed, accepted, recovery)
    on: dict = {}
    for r in robots:
        if r is not None and r not in on:
            on[r] = on_robot(nominal, r, nominal.geom.mu, stream)
    return [nominal if r is None else on[r] for r in robots]


def rate(spec, start, params, n: int, seed: int, accepted, workers: int = 1,
         progress: bool = False, what: str = "verifying in simulation",
         keep: list | None = None, robots: list | None = None) -> dict:
    """The insertion rate of ``params`` over ``n`` trials at ``seed`` (overall and from
    starts in the planned configuration); ``progress`` on stderr; the trial records are
    appended to ``keep`` when it is given (the plan's depth figure).  With ``robots``
    (:func:`corner_robots`), trial ``i`` runs on ``robots[i]``, its start from
    ``ROBOT_STREAM``."""
    if robots is None:
        plans = [_plan(spec, start, params, seed, accepted)] * n
    else:
        plans = _plans(spec, start, params, seed, accepted, robots, ROBOT_STREAM)
    res = run_jobs([(plans[i], i) for i in range(n)], workers, progress, what)
    if keep is not None:
        keep.extend(res)
    ins = [r["runs"]["planner strategy"]["outcome"] == "inserted" for r in res]
    planned = [r.get("start_in_plan", True) for r in res]
    n_pl = sum(planned)
    ins_pl = sum(1 for a, b in zip(ins, planned, strict=True) if a and b)
    return {"trials": n, "inserted": int(sum(ins)), "success_rate": sum(ins) / n,
            "starts_in_planned_configuration": n_pl, "inserted_from_planned_starts": ins_pl,
            "success_rate_from_planned_starts": ins_pl / n_pl if n_pl else 0.0, "seed": seed}


def _raced(plans: list[TrialPlan], n: int, max_fail: int) -> int:
    from planner.feasibility.sim.trials import run_trial

    ins = fails = 0
    for i in range(n):
        if run_trial(plans[i], i)["runs"]["planner strategy"]["outcome"] == "inserted":
            ins += 1
        else:
            fails += 1
            if fails > max_fail:
                break
    return ins


def _max_fail(full: list[int], k: int) -> int:
    """Failures after which a candidate cannot reach the elite of the complete scores
    ``full`` seen so far (of ``k`` starts): its complete score would be below the ELITE-th
    best."""
    top = sorted(full, reverse=True)
    return k if len(top) < ELITE else k - top[ELITE - 1]


def _score_population(spec, start, pop, accepted, pool=None, workers: int = 1,
                      tick=lambda done: None, robots: list | None = None,
                      fixed: dict | None = None) -> list[int]:
    """Raced insertion counts of every candidate (in population order), on ``pool``'s
    workers when one is given.

    A candidate's race limit comes from the complete scores known when it starts.  A
    raced (stopped) count is below the ELITE-th best complete score, so the elite and the
    best are the same for any number of workers and any completion order; only the
    stopped counts themselves may differ."""
    robots = robots or [None] * K_STARTS
    fixed = fixed or {}  # the parameters the refinement keeps (the slide's)
    k_starts = len(robots)
    # The candidates run without the recovery: the parameters are chosen for the forward
    # policy to insert on its own, the recovery being there for what it misses.  Scored
    # with it, a weaker candidate passed the race on 6 trials a corner (square-peg: tau 1 ms
    # 22/30, l x 2 24/30 against 30/30 for the candidate chosen without it, docs/planner.md).
    plans = [_plans(spec, start, {**fixed, **dict(zip(PARAMS, map(float, x), strict=True))},
                    REFINE_SEED, accepted, robots, ROBOT_STREAM, recovery=False) for x in pop]
    scores: list[int | None] = [None] * len(plans)
    full: list[int] = []
    if pool is None:
        for k, plan in enumerate(plans):
            mf = _max_fail(full, k_starts)
            scores[k] = _raced(plan, k_starts, mf)
            if k_starts - scores[k] <= mf:
                full.append(scores[k])
            tick(k + 1)
        return scores
    pending: dict[int, tuple] = {}
    nxt = 0
    while nxt < len(plans) or pending:
        while nxt < len(plans) and len(pending) < workers:
            mf = _max_fail(full, k_starts)
            pending[nxt] = (pool.apply_async(_raced, (plans[nxt], k_starts, mf)), mf)
            nxt += 1
        done = [k for k, (r, _) in pending.items() if r.ready()]
        if not done:
            next(iter(pending.values()))[0].wait(0.02)
            continue
        for k in done:
            r, mf = pending.pop(k)
            scores[k] = r.get()
            if k_starts - scores[k] <= mf:
                full.append(scores[k])
            tick(sum(s is not None for s in scores))
    return scores


LATTICE_ALPHA = (0.0, -0.2, 0.2)  # rad, added to the pivot's force angle
LATTICE_MOMENT = (1.0, 1.25, 1.6)  # x the pivot's moment
STOP_FAILURES = 1  # refinement stops once a candidate fails at most this many of K_STARTS


def lattice(x0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The first population: the planner's own parameters and the pivot rules around them
    (force angle +-0.2 rad, moment x1.25 and x1.6: the certified pivot set is wide in
    both, and its margin grows with the moment, which the mechanics cannot bound), each
    with the later steps seeded in the same proportion to the pivot as the planner's."""
    out = []
    for km in LATTICE_MOMENT:
        for da in LATTICE_ALPHA:
            x = x0.copy()
            x[0] = float(np.clip(x0[0] + da, lo[0], hi[0]))
            x[1] = x0[1] * km
            x[3] = x0[3] * (x[0] / x0[0]) if x0[0] > 0 else x0[3]
            x[4] = x0[4] * km
            out.append(np.clip(x, lo, hi))
    return np.array(out)


def _tick(bar, label: str, total: int, done: int) -> None:
    bar.update(label, done, total, "candidates")


def refine(spec, start, params: dict, accepted, workers: int = 1,
           progress: bool = False, envelope: bool = False) -> tuple[dict, list]:
    """Refinement (module docstring): the pivot-rule lattice first (:func:`lattice`), then
    cross-entropy iterations from its elite, stopped as soon as a candidate fails at most
    ``STOP_FAILURES`` of the refinement starts; returns the best parameters and the
    history (best score per iteration).  With ``envelope``, it scores on ``K_ENVELOPE``
    starts, every fourth at the nominal robot and the others on the envelope's corners in
    turn (:func:`corner_robots`)."""
    import contextlib
    import multiprocessing as mp

    rng = np.random.default_rng(REFINE_SEED)
    x0 = np.array([params[k] for k in PARAMS])
    fixed = {k: v for k, v in params.items() if k not in PARAMS}
    lo = np.array([0.0, 0.0, 0.005, 0.0, 0.0, 1e-3])
    hi = np.array([1.4, 3 * max(params["m_1"], 1e-3), 0.15, 1.2, 3 * max(params["m_1"], 1e-3), 0.05])
    mean, sd = x0.copy(), np.maximum(0.25 * np.abs(x0), 0.1 * (hi - lo))
    robots = corner_robots(spec, K_ENVELOPE, nominal_every=4) if envelope else None
    k_starts = len(robots) if robots else K_STARTS
    stop = (k_starts - STOP_FAILURES) / k_starts - 1e-12
    best = (-1.0, x0.copy())
    hist = []
    pool_cm = (mp.get_context("spawn").Pool(workers) if workers > 1
               else contextlib.nullcontext())
    from planner.progress import Progress

    bar = Progress(progress)
    with pool_cm as pool, contextlib.closing(bar):
        for it in range(ITERATIONS + 1):
            if it == 0:
                pop = lattice(x0, lo, hi)
            else:
                pop = np.clip(mean + sd * rng.standard_normal((POPULATION, len(x0))), lo, hi)
            label = f"refining: population {it + 1} of at most {ITERATIONS + 1}"
            bar.update(label, 0, len(pop), "candidates")
            tick = functools.partial(_tick, bar, label, len(pop))
            counts = _score_population(spec, start, pop, accepted, pool, workers, tick, robots,
                                       fixed)
            scores = [c / k_starts for c in counts]
            # stable: ties keep population order, whatever the raced counts below the elite
            order = np.argsort(-np.asarray(scores), kind="stable")
            elite = pop[order[:ELITE]]
            mean, sd = elite.mean(0), np.maximum(elite.std(0), 0.02 * (hi - lo))
            if scores[order[0]] > best[0]:
                best = (scores[order[0]], pop[order[0]].copy())
            hist.append({"iteration": it, "population": "pivot lattice" if it == 0
                         else "cross-entropy", "best": float(best[0]),
                         "elite_mean": float(np.mean([scores[k] for k in order[:ELITE]]))})
            if best[0] >= stop:
                break
    return {**fixed, **dict(zip(PARAMS, map(float, best[1]), strict=True))}, hist
