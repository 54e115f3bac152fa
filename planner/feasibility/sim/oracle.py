"""Simulation in the loop for ``plan --verify N``: verify a pose-feedback strategy and,
when it fails, refine its parameters with the simulator as the oracle.

* **Verification**: ``N`` trials of :mod:`planner.feasibility.sim.trials` from the
  planned start with the spec's perturbations, seed ``VERIFY_SEED`` -- not the seed
  of the later ``chamferless simulate --seed 0`` measurement, so that the measured
  rate is not the one the planner tuned on.
* **Refinement** (cross-entropy method): a Gaussian over the step parameters
  (:data:`planner.spatial.corner_plan.PARAMS`), centred on the planner's certified
  values (the pivot rule of the start search and its seeds for the later steps),
  ``POPULATION`` samples per iteration, each scored by its insertion rate on one
  fixed set of ``K_STARTS`` perturbed starts (seed ``REFINE_SEED``); the ``ELITE``
  best move the mean and the spread.  The best sample is then re-verified on the
  verification trials.
"""

from __future__ import annotations

import numpy as np

from planner.feasibility.sim.driver import WrenchStep
from planner.feasibility.sim.feedback import rule_from_report, switch_from_report
from planner.feasibility.sim.model import geometry
from planner.feasibility.sim.settings import settings_from_spec
from planner.feasibility.sim.trials import TrialPlan, run_trials
from planner.spatial.corner_plan import PARAMS, orientation_uncertainty, strategy_steps

VERIFY_SEED = 1
REFINE_SEED = 7
POPULATION = 10
ELITE = 3
ITERATIONS = 3
K_STARTS = 24
REQUIRED = 0.9  # the success rate a strategy must reach to count as working


def steps_of(params: dict, spec) -> tuple[WrenchStep, ...]:
    out = []
    for s in strategy_steps(params, spec):
        sw = s["switch_condition"]
        out.append(WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0),
                              switch_from_report(sw, spec.scale) if sw else None, dict(s["rule"]),
                              rule=rule_from_report(s["rule"], spec.scale)))
    return tuple(out)


def _plan(spec, start, params, seed, accepted) -> TrialPlan:
    goal = min(spec.l, spec.w) / 2
    settings = settings_from_spec(spec)
    eps_t = settings.tilt_uncertainty if settings.tilt_uncertainty is not None \
        else orientation_uncertainty(spec)
    return TrialPlan(geometry(spec, goal), settings, (("planner strategy", steps_of(params, spec)),),
                     start, goal, spec.uncertainty, eps_t, seed,
                     start_configuration=",".join(accepted))


def rate(spec, start, params, n: int, seed: int, accepted, workers: int = 1) -> dict:
    res = run_trials(_plan(spec, start, params, seed, accepted), n, workers, progress=False)
    ins = [r["runs"]["planner strategy"]["outcome"] == "inserted" for r in res]
    planned = [r.get("start_in_plan", True) for r in res]
    n_pl = sum(planned)
    ins_pl = sum(1 for a, b in zip(ins, planned, strict=True) if a and b)
    return {"trials": n, "inserted": int(sum(ins)), "success_rate": sum(ins) / n,
            "starts_in_planned_configuration": n_pl, "inserted_from_planned_starts": ins_pl,
            "success_rate_from_planned_starts": ins_pl / n_pl if n_pl else 0.0, "seed": seed}


def raced_score(spec, start, params, n: int, seed: int, accepted, max_fail: int) -> int:
    """Insertions on the refinement starts 0..n-1, stopped once more than ``max_fail`` have
    failed: the candidate can then no longer reach the elite, so the rest is not simulated
    (racing; complete scores are exact, stopped ones are upper-bounded below the elite)."""
    from planner.feasibility.sim.trials import run_trial

    plan = _plan(spec, start, params, seed, accepted)
    ins = fails = 0
    for i in range(n):
        if run_trial(plan, i)["runs"]["planner strategy"]["outcome"] == "inserted":
            ins += 1
        else:
            fails += 1
            if fails > max_fail:
                break
    return ins


def refine(spec, start, params: dict, accepted, workers: int = 1) -> tuple[dict, list]:
    """Cross-entropy refinement (module docstring); returns the best parameters and the
    history (mean score per iteration)."""
    rng = np.random.default_rng(REFINE_SEED)
    x0 = np.array([params[k] for k in PARAMS])
    lo = np.array([0.0, 0.0, 0.005, 0.0, 0.0, 1e-3])
    hi = np.array([1.4, 3 * max(params["m_1"], 1e-3), 0.15, 1.2, 3 * max(params["m_1"], 1e-3), 0.05])
    sd = np.maximum(0.25 * np.abs(x0), 0.1 * (hi - lo))
    mean = x0.copy()
    best = (rate(spec, start, params, K_STARTS, REFINE_SEED, accepted, workers)["success_rate"],
            x0.copy())
    hist = [{"iteration": 0, "best": best[0]}]
    for it in range(1, ITERATIONS + 1):
        pop = np.clip(mean + sd * rng.standard_normal((POPULATION, len(x0))), lo, hi)
        scores = []
        for x in pop:
            p = dict(zip(PARAMS, map(float, x), strict=True))
            # Once ELITE candidates are scored, one that fails more often than the current
            # ELITE-th best cannot enter the elite: stop simulating it there.
            top = sorted(scores, reverse=True)
            max_fail = K_STARTS if len(top) < ELITE else int(round(K_STARTS * (1 - top[ELITE - 1])))
            scores.append(raced_score(spec, start, p, K_STARTS, REFINE_SEED, accepted, max_fail)
                          / K_STARTS)
        order = np.argsort(scores)[::-1]
        elite = pop[order[:ELITE]]
        mean, sd = elite.mean(0), np.maximum(elite.std(0), 0.02 * (hi - lo))
        if scores[order[0]] > best[0]:
            best = (scores[order[0]], pop[order[0]].copy())
        hist.append({"iteration": it, "best": float(best[0]), "mean_score": float(np.mean(scores))})
        if best[0] >= 1.0:
            break
    return dict(zip(PARAMS, map(float, best[1]), strict=True)), hist
