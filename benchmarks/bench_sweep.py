"""Benchmark: ``chamferless sweep`` on a local Dask cluster (targets: 2 workers at
least 1.7x faster than 1 on 2 cores; scheduler overhead small beside the task).

Runs the same sweep (planar-thesis, 4 mu x 3 clearance = 12 points, plan +
check + simulate at each) twice in this run: on a 1-worker and on a 2-worker
local cluster, each timed from the first task submitted to the table written
(cluster start-up excluded: it is paid once per sweep, not per point).  Prints
both wall times, the speed-up, and the scheduler overhead per task: the
1-worker wall time minus the sum of the tasks' own times (measured inside each
task), per task, as a fraction of the mean task time.  Run it on an otherwise
idle machine: another load on the two cores makes the speed-up meaningless.

    .venv/bin/python benchmarks/bench_sweep.py [--trials 2]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VARY = ["mu=0.3,0.5,0.7,0.9", "clearance=0.005,0.01,0.02"]


def _time_sweep(workers: int, trials: int, tmp: Path) -> tuple[float, float, int]:
    from contacts.spec import load_yaml
    from planner.cluster import dask_client
    from planner.sweep import grid
    from planner.sweep.point import PointTask, run_point

    raw = load_yaml(ROOT / "configs" / "planar-thesis.yaml")
    vs = grid.resolve(raw, VARY)
    tasks = [PointTask(i, p, grid.point_spec(raw, vs, p), trials, 10, grid.point_seed(0, i))
             for i, p in enumerate(grid.points(vs))]
    with dask_client(None, workers) as client:
        client.run(lambda: __import__("planner.cli.entry"))  # imports out of the timing
        t0 = time.perf_counter()
        rows = client.gather([client.submit(run_point, t, pure=False) for t in tasks])
        wall = time.perf_counter() - t0
    own = sum(r["plan_s"] + r["check_s"] + r["simulate_s"] for r in rows)
    assert all(r["status"] in ("ok", "no strategy") for r in rows), [r["message"] for r in rows]
    return wall, own, len(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=2)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        w1, own1, n = _time_sweep(1, a.trials, tmp)
        w2, _, _ = _time_sweep(2, a.trials, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    mean_task = own1 / n
    overhead = (w1 - own1) / n
    print(f"{n} points (plan + check + simulate {a.trials} trials x 3 strategies each), "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    print(f"1 worker: {w1:.1f} s; 2 workers: {w2:.1f} s; speed-up {w1 / w2:.2f}x (target >= 1.7x)")
    print(f"scheduler overhead per task: {1000 * overhead:.0f} ms = {100 * overhead / mean_task:.1f} % "
          f"of the mean task time {mean_task:.2f} s")


if __name__ == "__main__":
    main()
