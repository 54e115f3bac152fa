"""Benchmark: the robot-envelope check (``simulate --envelope``) of a 3-D strategy.

Target (issue 20): a 10-condition, 30-trial envelope check of a 3-D strategy in
under 2 minutes on 2 cores.  Prints the wall time of the check, its ratio to the
target, the time per trial, and, measured in the same run on the same model, the
bare MuJoCo floor (``mj_step`` only, as many steps as the trials took) and the
ratio of a trial to it.

    .venv/bin/python benchmarks/bench_envelope.py [--trials 30] [--joint 30] [--workers 2]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 120.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--joint", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--spec", default=str(ROOT / "configs/thesis-3d.yaml"))
    a = ap.parse_args()
    import mujoco

    from contacts.robot import robot_from_spec
    from planner.cli import main as cli
    from planner.feasibility.sim.envelope import run_envelope
    from planner.feasibility.sim.model import build_model
    from planner.feasibility.sim.report_io import load_report
    from planner.pipelines.simulate import _trial_plan

    tmp = Path(tempfile.mkdtemp(prefix="bench-env-"))
    try:
        out = tmp / "r"
        assert cli(["plan", a.spec, "--out", str(out), "--no-figures", "--quiet"]) == 0
        rep = load_report(str(out))
        plan = _trial_plan(rep, 0)
        env = robot_from_spec(rep.spec)
        t0 = time.perf_counter()
        rows = run_envelope(plan, env, a.trials, a.joint, a.workers, progress=False)
        wall = time.perf_counter() - t0
        n = sum(r.trials for r in rows)
        # the floor: bare mj_step on the nominal model, as many steps as a trial's timeout allows
        model = build_model(plan.geom, plan.settings)
        data = mujoco.MjData(model)
        steps = 5000
        t1 = time.perf_counter()
        mujoco.mj_step(model, data, steps)
        per_step = (time.perf_counter() - t1) / steps
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"envelope check: {len(rows)} conditions, {n} trials, {a.workers} workers: {wall:.1f} s "
          f"(target {TARGET_S:.0f} s: ratio {wall / TARGET_S:.2f})")
    print(f"per trial (wall x workers / trials): {wall * a.workers / n * 1e3:.0f} ms; bare mj_step "
          f"{per_step * 1e6:.2f} us; a trial costs as much as {wall * a.workers / n / per_step:.0f} "
          f"bare steps")


if __name__ == "__main__":
    main()
