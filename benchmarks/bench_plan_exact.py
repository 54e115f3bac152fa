"""Planar plan with exact-model regions, against the thesis-formulation plan in the same run.

Prints both times and their ratio.  Target (issue 10): the exact plan < 1 s.
Run: .venv/bin/python benchmarks/bench_plan_exact.py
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


def main() -> None:
    spec = load_spec(ROOT / "configs/planar-thesis.yaml")
    plan_exact(spec, with_range=False)  # imports and first-call costs out of the timings
    t0 = time.perf_counter()
    plan_planar(spec)
    t_thesis = time.perf_counter() - t0
    cold()
    t0 = time.perf_counter()
    plan_exact(spec, with_range=False)
    t_exact = time.perf_counter() - t0
    cold()
    t0 = time.perf_counter()
    plan_exact(spec)
    t_full = time.perf_counter() - t0
    print(f"thesis-formulation plan (baseline): {t_thesis:.3f} s")
    print(f"exact plan (regions, search, robust wrenches): {t_exact:.3f} s = {t_exact / t_thesis:.2f} x "
          f"baseline; target 1 s: {t_exact:.2f} x target")
    print(f"exact plan with the damping-length sweep: {t_full:.3f} s = {t_full / t_thesis:.2f} x baseline")
    print(f"(load average {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
