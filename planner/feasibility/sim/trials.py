"""Randomised simulated trials, run in worker processes (``--workers``).

Each trial starts from the planner's initial state, perturbed within the
spec's uncertainty: the peg is shifted by a uniform random offset in
[-eps, eps] along each horizontal world axis and turned by a uniform random
angle in [-eps_t, eps_t] about each world axis through the force point
(planar: x and the hinge only), with ``eps_t = simulation.tilt_uncertainty``
(default eps / peg width, the tilt that moves the peg's far corner by eps).
It is then moved vertically until it just touches the hole without
penetrating (solver-independent geometry), so that every trial starts in
contact, and the strategy and both baselines are run from that same start.

Trial ``i`` draws from ``numpy.random.default_rng([seed, i])``: the results
do not depend on how trials are spread over workers.
"""

from __future__ import annotations

import logging
import math
import multiprocessing as mp
from dataclasses import dataclass

import numpy as np

from planner.feasibility.sim.driver import TrialStatus, WrenchStep
from planner.feasibility.sim.engines import Engine, make_engine
from planner.feasibility.sim.geometry import lift_to_contact, planar_from_world, start_configuration
from planner.feasibility.sim.model import Geometry
from planner.feasibility.sim.outcome import certifier
from planner.feasibility.sim.plan_starts import start_matches
from planner.feasibility.sim.settings import SimSettings
from planner.progress import Progress

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrialPlan:
    """Everything a worker needs (picklable)."""

    geom: Geometry
    settings: SimSettings
    strategies: tuple[tuple[str, tuple[WrenchStep, ...]], ...]
    start: tuple[np.ndarray, np.ndarray]
    goal_depth: float
    eps: float
    eps_tilt: float
    seed: int
    trace_dt: float = 5e-3
    start_configuration: str | None = None  # planned start contacts (honest.start_matches)
    # 0: trial i draws from default_rng([seed, i]); else from default_rng([seed, i, stream]),
    # a stream of starts no other use of the same seed draws (the envelope check's)
    stream: int = 0
    engine: Engine = Engine.MUJOCO  # runs every strategy
    also: Engine | None = None  # a second engine, run on the planner's strategy (the first)

    def rng(self, index: int, sub: int = 0) -> np.random.Generator:
        """Trial ``index``'s generator (``sub`` 1: its sensing noise, apart from its start)."""
        key = [self.seed, index] + ([self.stream] if self.stream else []) + ([sub] if sub else [])
        return np.random.default_rng(key)


def rotation_about(axis: int, a: float) -> np.ndarray:
    """The rotation by ``a`` (rad) about world axis ``axis`` (0: x, 1: y, 2: z)."""
    c, s = math.cos(a), math.sin(a)
    R = np.eye(3)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def perturbed_start(plan: TrialPlan, index: int) -> tuple[np.ndarray, np.ndarray, dict]:
    rng = plan.rng(index)
    p, R = plan.start
    if plan.geom.kind == "planar":
        dx = rng.uniform(-plan.eps, plan.eps)
        dq = rng.uniform(-plan.eps_tilt, plan.eps_tilt)
        shift = np.array([dx, 0.0, 0.0])
        rot = rotation_about(1, dq)
        pert = {"dx": dx, "dtilt": dq}
    else:
        dx, dy = rng.uniform(-plan.eps, plan.eps, size=2)
        angs = rng.uniform(-plan.eps_tilt, plan.eps_tilt, size=3)
        shift = np.array([dx, dy, 0.0])
        rot = rotation_about(2, angs[2]) @ rotation_about(1, angs[1]) @ rotation_about(0, angs[0])
        pert = {"dx": dx, "dy": dy, "rx": angs[0], "ry": angs[1], "rz": angs[2]}
    p1, R1 = p + shift, rot @ R
    p1 = lift_to_contact(plan.geom, p1, R1)
    return p1, R1, {k: float(v) for k, v in pert.items()}


_DRIVERS: dict = {}


def trial_driver(plan: TrialPlan, engine: Engine | None = None):
    """The engine (default: the plan's) on the plan's model, built once per process and
    reused across trials."""
    engine = plan.engine if engine is None else engine
    key = (plan.geom, plan.settings, engine)
    if key not in _DRIVERS:
        if len(_DRIVERS) >= 16:  # joint envelope draws: a model per trial, not kept
            _DRIVERS.clear()
        _DRIVERS[key] = make_engine(engine, plan.geom, plan.settings)
    return _DRIVERS[key]


def pose_summary(geom: Geometry, p: np.ndarray, R: np.ndarray) -> dict:
    if geom.kind == "planar":
        x, y, t = planar_from_world(p, R)
        return {"x": x, "y": y, "tilt": -t}
    from planner.feasibility.sim.spatial import rpy_of

    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2]), **rpy_of(R)}


def run_trial(plan: TrialPlan, index: int) -> dict:
    """All strategies from the same perturbed start; one record per strategy."""
    p0, R0, pert = perturbed_start(plan, index)
    dr = trial_driver(plan)
    out = {"index": index, "perturbation": pert, "start": pose_summary(plan.geom, p0, R0),
           "start_configuration": start_configuration(plan.geom, p0, R0), "runs": {}}
    dr.set_pose(p0, R0)
    # the contacts of the perturbed, lowered start: is it the planned configuration?
    out["start_contacts"] = sorted({c.name for c in dr.touching_contacts()})
    out["start_in_plan"] = start_matches(set(out["start_contacts"]), plan.start_configuration)
    for name, steps in plan.strategies:
        out["runs"][name] = run_record(plan, dr, steps, p0, R0, index)
    if plan.also is not None:
        name, steps = plan.strategies[0]
        out["also"] = {"engine": str(plan.also), "strategy": name,
                       "run": run_record(plan, trial_driver(plan, plan.also), steps, p0, R0, index)}
    return out


def run_record(plan: TrialPlan, dr, steps, p0: np.ndarray, R0: np.ndarray, index: int) -> dict:
    """One strategy's run on engine ``dr`` from the start (p0, R0) of trial ``index``."""
    dr.set_pose(p0, R0)
    log: list = []
    res = dr.run(list(steps), plan.goal_depth, certify=certifier(plan.geom.kind, plan.geom.mu, log),
                 noise_seed=plan.rng(index, 1) if plan.settings.tilt_noise > 0 else None)
    status = TrialStatus.TIMEOUT if res.status == TrialStatus.STALLED else res.status
    every = max(1, round(plan.trace_dt / 1e-3))
    return {
        "outcome": status,
        "time": res.time,
        "depth": res.depth,
        "step": res.step_index,
        "final_pose": pose_summary(plan.geom, res.p, res.R),
        "contacts": sorted({c.name for c in res.contacts}),
        "contact_points": [[*map(float, c.point), *map(float, c.normal)] for c in res.contacts],
        "hold_lp": log[-1] if log else None,
        "uncertified_stops": sum(1 for x in log if not x["holds"]),
        "max_penetration": res.max_penetration,
        "trace": [res.trace.t[::every], res.trace.depth[::every]],
        "steps_simulated": res.nsteps,
        "recoveries": res.recoveries,
    }


def _work(args):
    plan, index = args
    return run_trial(plan, index)


def _slot_work(args):
    slot, job = args
    return slot, _work(job)


def run_trials(plan: TrialPlan, n: int, workers: int = 1, progress: bool = True) -> list[dict]:
    """n trials, in index order whatever the number of workers."""
    return run_jobs([(plan, i) for i in range(n)], workers, progress)


def run_jobs(jobs: list[tuple[TrialPlan, int]], workers: int = 1, progress: bool = True,
             what: str = "simulating") -> list[dict]:
    """Trial ``i`` of plan ``p`` for every job ``(p, i)``, in the jobs' order."""
    n = len(jobs)
    results: list[dict] = [None] * n  # type: ignore[list-item]
    bar = Progress(progress)

    def show(done):
        bar.update(what, done, n, "trials")

    show(0)
    workers = min(workers, n)  # a process per trial at most: the rest would only start up
    try:
        if workers <= 1:
            for j, job in enumerate(jobs):
                results[j] = _work(job)
                _log_trial(results[j])
                show(j + 1)
        else:
            ctx = mp.get_context("spawn")
            with ctx.Pool(workers) as pool:
                for j, (slot, r) in enumerate(pool.imap_unordered(_slot_work, list(enumerate(jobs)),
                                                                  chunksize=1)):
                    results[slot] = r
                    _log_trial(r)
                    show(j + 1)
    finally:
        bar.close()
    return results


def _log_trial(r: dict) -> None:
    """``-v``: one line per finished trial (in completion order; the records keep index order)."""
    if LOG.isEnabledFor(logging.INFO):
        runs = ", ".join(f"{name} {x['outcome']} at {x['time']:.2f} s"
                         for name, x in r["runs"].items())
        LOG.info("trial %d (start %s%s): %s", r["index"], r.get("start_configuration"),
                 "" if r.get("start_in_plan", True) else ", not the planned one", runs)


OUTCOME_KEYS = ("inserted", "jammed", "contact lost", "timeout")


def _counts(runs: list[dict]) -> dict:
    counts = {k: sum(1 for x in runs if x["outcome"] == k) for k in OUTCOME_KEYS}
    return {"trials": len(runs), **counts,
            "success_rate": counts["inserted"] / len(runs) if runs else 0.0}


def summarise(results: list[dict], names: list[str], plan_start: str | None = None) -> dict:
    """Outcome counts per strategy over all trials, and split by start configuration.

    ``plan_start`` is the configuration the plan starts from (planar ``3``, 3-D
    ``start``).  ``in_plan_start`` counts only the trials whose start is in it;
    ``by_start_configuration`` gives the counts for every start configuration met,
    so that starts the plan was not made for are reported apart.
    """
    out = {}
    for name in names:
        runs = [r["runs"][name] for r in results]
        ins = [x["time"] for x in runs if x["outcome"] == "inserted"]
        row = {**_counts(runs),
               "mean_insertion_time": float(np.mean(ins)) if ins else None,
               "max_penetration": float(max(x["max_penetration"] for x in runs)) if runs else 0.0,
               # trials in which the policy began a recovery (planner.policy.steps.Recovery)
               "recovered": sum(1 for x in runs if x.get("recoveries", 0) > 0),
               "inserted_after_recovery": sum(1 for x in runs if x.get("recoveries", 0) > 0
                                              and x["outcome"] == "inserted")}
        by: dict[str, list[dict]] = {}
        for r in results:
            by.setdefault(str(r.get("start_configuration", "unknown")), []).append(r["runs"][name])
        row["by_start_configuration"] = {k: _counts(v) for k, v in sorted(by.items())}
        if plan_start is not None:
            row["plan_start_configuration"] = plan_start
            row["in_plan_start"] = _counts(by.get(plan_start, []))
        out[name] = row
    return out


def summarise_also(results: list[dict], clearance: float) -> dict | None:
    """The second engine's counts on the planner's strategy, beside the first engine's on the
    same starts, its largest penetration as a fraction of ``clearance`` (m), and the trials on
    which the two disagree (None without a second engine)."""
    pairs = [(r, r["also"]) for r in results if r.get("also")]
    if not pairs:
        return None
    name = pairs[0][1]["strategy"]
    runs = [a["run"] for _, a in pairs]
    first = [r["runs"][name] for r, _ in pairs]
    disagree = [{"trial": r["index"], "start_configuration": r.get("start_configuration"),
                 "first": _brief(r["runs"][name]), "second": _brief(a["run"])}
                for r, a in pairs if r["runs"][name]["outcome"] != a["run"]["outcome"]]
    return {"engine": pairs[0][1]["engine"], "strategy": name, **_counts(runs),
            "first_engine_on_the_same_starts": _counts(first),
            "same_outcome": len(pairs) - len(disagree),
            "max_penetration_fraction_of_clearance":
                float(max(x["max_penetration"] for x in runs)) / clearance,
            "disagreements": disagree}


def _brief(run: dict) -> dict:
    """A run's outcome, where and when it ended, and its contacts there."""
    return {"outcome": run["outcome"], "time": run["time"], "depth": run["depth"],
            "step": run["step"] + 1, "contacts": run["contacts"],
            "hold_lp_holds": (run.get("hold_lp") or {}).get("holds")}
