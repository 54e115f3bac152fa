"""Benchmark: the full 3-D plan (search, states, regions, strategy, report; no figures)
for configs/thesis-3d.yaml against the 5 s target, as a ratio measured in this run.  The
target is the thesis formulation's (``--formulation thesis``); ``--exact`` also times the
default exact formulation against its 10 s target (issue 11), with its ratio to the thesis
formulation measured in the same run.

Wall time decides; the process CPU time is printed too, because on a shared machine the
wall time also counts the time other processes hold the CPU."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from contacts.spec import load_spec
from planner.output import dump_yaml
from planner.spatial.graph.report import build_report
from planner.spatial.graph.route import Options, plan

TARGET_S = 5.0
EXACT_TARGET_S = 10.0  # the exact-region plan (issue 11)
ROOT = Path(__file__).resolve().parent.parent


def timed(spec, formulation: str) -> tuple[float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    opts = Options.from_spec(spec, {"formulation": formulation})
    builder, res, plans, start = plan(spec, opts)
    dump_yaml(build_report(spec, opts, builder, res, plans, start))
    return time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    dt, dc = timed(spec, "thesis")
    print(f"full 3-D plan (thesis formulation): {dt:.3f} s (CPU {dc:.3f} s); target "
          f"{TARGET_S:.1f} s; ratio {dt / TARGET_S:.3f} "
          f"({'meets' if dt <= TARGET_S else 'misses'} the target)")
    if "--exact" in sys.argv[1:]:
        de, dc = timed(spec, "exact")
        print(f"full 3-D plan (exact formulation, the default): {de:.3f} s (CPU {dc:.3f} s); "
              f"target {EXACT_TARGET_S:.0f} s (issue 11); ratio {de / EXACT_TARGET_S:.3f} "
              f"({'meets' if de <= EXACT_TARGET_S else 'misses'} the target); "
              f"{de / dt:.2f} x the thesis formulation in this run")


if __name__ == "__main__":
    main()
