"""Verification over the declared robot envelope (``simulate --envelope``).

Dynamics randomisation used to verify, not to train: the report's strategy
is run, unchanged, on the robots of the spec's ``robot:`` envelope
(:mod:`contacts.robot`):

* every single-factor corner (each entry at each end of its range, the
  others nominal), ``n`` trials each, all from the same ``n`` starts (so
  that the rows differ only by the robot);
* ``n_joint`` trials with every entry drawn at random over its range, one
  robot per trial.

The starts come from a stream of their own (``TrialPlan.stream``): for any
seed they are not the starts ``plan --verify`` (seed 1), its refinement or a
plain ``simulate --seed S`` draw, so the strategy is accepted on starts and
robots its selection never saw.  Every rate is given with its n and a
one-sided 95 % Wilson lower bound (scipy's ``binomtest`` interval).

The verdict: the strategy is *verified over the envelope* when the nominal
row inserts in at least ``NOMINAL_RATE`` and every corner and the joint
draws in at least ``CORNER_RATE``.  Otherwise the failing rows are named,
with the largest box of single-factor ranges whose corners all pass.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from contacts.robot import RobotCondition, RobotEnvelope
from planner.feasibility.sim.trials import TrialPlan, run_jobs

NOMINAL_RATE = 0.95
CORNER_RATE = 0.90
CORNER_STREAM = 2  # the corners' starts
JOINT_STREAM = 3  # the joint draws' starts
JOINT_ROBOT = 4  # the joint draws' robots
CONFIDENCE = 0.95  # one-sided


def wilson_lower(k: int, n: int) -> float:
    """One-sided 95 % Wilson score lower bound of the rate k / n (0 when n is 0)."""
    if n <= 0:
        return 0.0
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=1 - 2 * (1 - CONFIDENCE), method="wilson")
    return float(max(0.0, ci.low))


@dataclass(frozen=True)
class EnvelopeRow:
    """One row of the robustness table: a robot (or the joint draws) and its outcomes."""

    name: str
    robot: RobotCondition | None  # None: the joint draws (one robot per trial)
    trials: int
    outcomes: dict[str, int]
    required: float
    recovered: int = 0  # trials in which the policy began a recovery (strategy.recovery)

    @property
    def inserted(self) -> int:
        return self.outcomes.get("inserted", 0)

    @property
    def rate(self) -> float:
        return self.inserted / self.trials if self.trials else 0.0

    @property
    def lower(self) -> float:
        return wilson_lower(self.inserted, self.trials)

    @property
    def passed(self) -> bool:
        return self.rate >= self.required

    def describe(self) -> dict:
        return {"condition": self.name, "robot": None if self.robot is None else self.robot.describe(),
                "trials": self.trials, "inserted": self.inserted, "success_rate": self.rate,
                "lower_bound_95": self.lower, "required": self.required, "passed": self.passed,
                "outcomes": dict(self.outcomes), "recovered": self.recovered}


def on_robot(plan: TrialPlan, cond: RobotCondition, base_mu: float, stream: int) -> TrialPlan:
    """The trial plan on robot ``cond``: friction factor on the geometry's mu, the rest in
    the settings; the starts from ``stream``."""
    geom = replace(plan.geom, mu=base_mu * cond.friction_factor)
    return replace(plan, geom=geom, settings=plan.settings.with_robot(cond), stream=stream)


def envelope_jobs(plan: TrialPlan, env: RobotEnvelope, n: int, n_joint: int
                  ) -> tuple[list[tuple[str, RobotCondition | None]], list[tuple[TrialPlan, int]]]:
    """The rows (name, robot) and the jobs: n per corner, then n_joint joint draws."""
    mu = plan.geom.mu
    rows: list[tuple[str, RobotCondition | None]] = []
    jobs: list[tuple[TrialPlan, int]] = []
    for name, cond in env.corners():
        rows.append((name, cond))
        p = on_robot(plan, cond, mu, CORNER_STREAM)
        jobs += [(p, i) for i in range(n)]
    if n_joint:
        rows.append(("joint random draws", None))
        for i in range(n_joint):
            cond = env.draw(np.random.default_rng([plan.seed, i, JOINT_ROBOT]))
            jobs.append((on_robot(plan, cond, mu, JOINT_STREAM), i))
    return rows, jobs


def run_envelope(plan: TrialPlan, env: RobotEnvelope, n: int, n_joint: int, workers: int = 1,
                 progress: bool = True, strategy: str = "planner strategy") -> list[EnvelopeRow]:
    """The robustness table of ``strategy`` (only it is run) over the envelope."""
    only = replace(plan, strategies=tuple(s for s in plan.strategies if s[0] == strategy))
    rows, jobs = envelope_jobs(only, env, n, n_joint)
    results = run_jobs(jobs, workers, progress, what="envelope")
    out, at = [], 0
    for name, cond in rows:
        k = n if cond is not None else n_joint
        chunk = results[at:at + k]
        at += k
        counts: dict[str, int] = {}
        for r in chunk:
            o = str(r["runs"][strategy]["outcome"])
            counts[o] = counts.get(o, 0) + 1
        need = NOMINAL_RATE if name == "nominal" else CORNER_RATE
        rec = sum(1 for r in chunk if r["runs"][strategy].get("recoveries", 0) > 0)
        out.append(EnvelopeRow(name, cond, k, counts, need, rec))
    return out


def covered_box(env: RobotEnvelope, rows: list[EnvelopeRow]) -> dict[str, list[float]]:
    """Per entry, the range its measured single-factor points cover: from the nominal outward
    on each side, up to the last point that passed before the first that failed (the
    declared end when all passed; never wider than what was measured)."""
    nom = env.nominal()
    out = {}
    for k, e in env.entries().items():
        pts = {}
        for r in rows:
            if r.robot is None or r.name == "nominal":
                continue
            others = {f: v for f, v in r.robot.describe().items() if f != k}
            if others == {f: v for f, v in nom.describe().items() if f != k}:
                pts[getattr(r.robot, k)] = r.passed
        lo = hi = e.nominal
        for x in sorted(x for x in pts if x > e.nominal):
            if not pts[x]:
                break
            hi = x
        for x in sorted((x for x in pts if x < e.nominal), reverse=True):
            if not pts[x]:
                break
            lo = x
        out[k] = [lo, hi]
    return out
