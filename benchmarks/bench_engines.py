"""Benchmark: the cost of a simulated trial in Drake against MuJoCo, on the same strategy
and the same starts, measured in the same run (issue 24).

Plans a shipped spec (default planar-thesis and thesis-3d), then runs the planner's
strategy from the same N perturbed starts in each engine on one process, and prints each
engine's time per trial, its simulated steps per second, and the ratio Drake / MuJoCo.
Where the time goes in Drake is printed too: the share of a trial spent in the Python
system that turns the wrench into the world at every step (its cost per call, timed
apart, times the steps simulated).

    .venv/bin/python benchmarks/bench_engines.py [--trials 10] [--spec planar-thesis ...]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path


def _time_trials(plan, engine, n: int) -> tuple[float, int, int]:
    """(wall s, simulated steps, insertions) of the planner's strategy from trials 0..n-1's
    starts."""
    from planner.feasibility.sim.trials import perturbed_start, run_record, trial_driver

    dr = trial_driver(plan, engine)  # built outside the timing
    steps = plan.strategies[0][1]
    t0 = time.perf_counter()
    total = inserted = 0
    for i in range(n):
        p0, R0, _ = perturbed_start(plan, i)
        rec = run_record(plan, dr, steps, p0, R0, i)
        total += rec["steps_simulated"]
        inserted += rec["outcome"] == "inserted"
    return time.perf_counter() - t0, total, inserted


def _wrench_cost(plan) -> float:
    """Seconds per call of the wrench system's Python callback (called once a time step)."""
    from pydrake.common.value import AbstractValue
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce

    from planner.feasibility.sim.engines import Engine
    from planner.feasibility.sim.trials import trial_driver

    dr = trial_driver(plan, Engine.DRAKE)
    value = AbstractValue.Make([ExternallyAppliedSpatialForce()])
    calls = 2000
    t0 = time.perf_counter()
    for _ in range(calls):
        dr.m.wrench._calc(dr.wctx, value)
    return (time.perf_counter() - t0) / calls


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--spec", nargs="+", default=["planar-thesis", "thesis-3d"])
    a = ap.parse_args()
    from planner.cli import main as cli
    from planner.feasibility.sim.engines import Engine
    from planner.feasibility.sim.report_io import load_report
    from planner.pipelines.simulate import _trial_plan

    tmp = Path(tempfile.mkdtemp(prefix="bench-engines-"))
    try:
        for name in a.spec:
            out = tmp / name
            rc = cli(["plan", name, "--out", str(out), "--no-figures", "--quiet", "--no-verify"]
                     if "3d" in name else ["plan", name, "--out", str(out), "--no-figures", "--quiet"])
            assert rc in (0, 3), f"plan {name} exited {rc}"
            plan = _trial_plan(load_report(str(out)), 0)
            res = {e: _time_trials(plan, e, a.trials) for e in (Engine.MUJOCO, Engine.DRAKE)}
            print(f"{name}: {a.trials} trials of the planner's strategy, one process")
            for e, (w, st, ins) in res.items():
                print(f"  {e.title:>6}: {w / a.trials * 1e3:7.1f} ms a trial, {st / a.trials:7.0f} "
                      f"steps a trial, {st / w:7.0f} steps/s, inserted {ins}/{a.trials}")
            (wm, sm, _), (wd, sd, _) = res[Engine.MUJOCO], res[Engine.DRAKE]
            cost = _wrench_cost(plan)
            print(f"  ratio Drake / MuJoCo: {wd / wm:.1f} per trial, {(wd / sd) / (wm / sm):.1f} per "
                  f"step; Drake's Python wrench callback {cost * 1e6:.1f} us a step, "
                  f"{100 * cost * sd / wd:.0f} % of its trial time")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
