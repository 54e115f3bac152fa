"""Benchmark: the full 3-D plan (search, states, regions, strategy, report; no figures)
for configs/thesis-3d.yaml against the 5 s target, as a ratio measured in this run.

Wall time decides; the process CPU time is printed too, because on a shared machine the
wall time also counts the time other processes hold the CPU."""

from __future__ import annotations

import time
from pathlib import Path

from contacts.spec import load_spec
from planner.output import dump_yaml
from planner.spatial.plan import Options, plan
from planner.spatial.report import build_report

TARGET_S = 5.0
ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    spec = load_spec(ROOT / "configs" / "thesis-3d.yaml")
    t0, c0 = time.perf_counter(), time.process_time()
    opts = Options.from_spec(spec)
    builder, res, plans, start = plan(spec, opts)
    dump_yaml(build_report(spec, opts, builder, res, plans, start))
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    print(f"full 3-D plan: {dt:.3f} s (CPU {dc:.3f} s); target {TARGET_S:.1f} s; ratio "
          f"{dt / TARGET_S:.3f} ({'meets' if dt <= TARGET_S else 'misses'} the target)")


if __name__ == "__main__":
    main()
