"""Planar plan with exact-model regions, against the thesis-formulation plan in the same run.

Prints the times and their ratios.  Targets: the exact plan on the nominal robot < 1 s
(issue 10); the exact plan certified over the declared robot envelope (the default, with
its fall-back to shrunk envelopes) < 10 s (issue 20), also as a ratio to the nominal-only
plan doing the same search on one robot.
Run: .venv/bin/python benchmarks/bench_plan_exact.py [SPEC ...]
"""

import os
import time
from pathlib import Path

from contacts.spec import load_spec
from planner.planar.exact.steps import plan_exact
from planner.planar.thesis.single_wrench import plan_planar

ROOT = Path(__file__).resolve().parents[1]


def cold() -> None:
    """Empty the per-plan caches (states, Coulomb modes), so that each timed plan does
    all of its work, as a fresh `chamferless plan` process does."""
    import contacts.planar.exact as exact
    import planner.planar.exact.segments as segments

    for f in (segments.branch_slide_states, segments.branch_drop_states, segments._states_3,
              segments._states_5, segments.push_states):
        f.cache_clear()
    exact._MODE_CACHE.clear()


def _timed(fn) -> float:
    cold()
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def bench(name: str) -> None:
    spec = load_spec(ROOT / f"configs/{name}.yaml")
    plan_exact(spec, with_range=False, robust=False)  # imports and first-call costs out of the timings
    t_thesis = _timed(lambda: plan_planar(spec))
    t_exact = _timed(lambda: plan_exact(spec, with_range=False, robust=False))
    t_robust = _timed(lambda: plan_exact(spec, with_range=False))
    plan = plan_exact(spec, with_range=False)
    print(f"{name}: thesis-formulation plan (baseline): {t_thesis:.3f} s")
    print(f"{name}: exact plan, nominal robot only: {t_exact:.3f} s = {t_exact / t_thesis:.2f} x "
          f"baseline; target 1 s: {t_exact:.2f} x target")
    frac = plan.envelope["fraction_of_declared"]
    print(f"{name}: exact plan over the declared envelope: {t_robust:.3f} s = {t_robust / t_exact:.2f} x "
          f"the nominal-only plan; target 10 s: {t_robust / 10:.2f} x target (certified over "
          f"{frac['mechanics']:g} of the friction/damping ranges, {frac['switch']:g} of the switch ranges)")


def main() -> None:
    import sys

    for name in sys.argv[1:] or ["planar-thesis", "planar-mu05", "planar-passive", "tab-slot-mm"]:
        bench(name)
    print(f"(load average {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
