"""Benchmark: ``chamferless simulate`` on the thesis 3-D spec (target: 100 trials < 60 s, 2 cores).

Prints the time per trial (all three strategies from one start), the
projected and measured time for N trials with K workers, and the ratio to
the 60 s target.  Baseline measured in the same run: a bare MuJoCo loop of
the same model (mj_step only, no per-step wrench update), so the ratio
shows what the driver costs on top of MuJoCo itself.

    .venv/bin/python benchmarks/bench_simulate.py [--trials 100] [--workers 2]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--spec", default=str(ROOT / "configs/thesis-3d.yaml"))
    a = ap.parse_args()
    import mujoco

    from planner.cli import main as cli
    from planner.feasibility.sim.model import build_model, geometry
    from planner.feasibility.sim.report_io import load_report
    from planner.feasibility.sim.settings import SimSettings
    from planner.pipelines.simulate import simulate_report

    tmp = Path(tempfile.mkdtemp(prefix="bench-sim-"))
    try:
        out = tmp / "r"
        assert cli(["plan", a.spec, "--out", str(out), "--no-figures", "--quiet"]) == 0
        rep = load_report(str(out))
        # baseline: bare MuJoCo steps of the same model
        m = build_model(geometry(rep.spec, rep.goal_depth), SimSettings())
        d = mujoco.MjData(m)
        n = 20000
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        bare = (time.perf_counter() - t0) / n
        import os
        import resource

        t0 = time.perf_counter()
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        s0 = os.times()
        section, _, _ = simulate_report(rep, a.trials, seed=0, workers=a.workers, progress=True)
        wall = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        s1 = os.times()
        cpu = (c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime
               + s1.user - s0.user + s1.system - s0.system)
        print(f"bare MuJoCo step: {1e6 * bare:.1f} us")
        print(f"{a.trials} trials x 3 strategies, {a.workers} workers: {wall:.1f} s "
              f"({wall / a.trials:.3f} s per trial); target 60 s for 100 trials: "
              f"projected {100 * wall / a.trials:.1f} s = {100 * wall / a.trials / 60:.2f} x target")
        print(f"CPU time (this process and the workers): {cpu:.1f} s = {cpu / a.trials:.3f} s per "
              f"trial; on {a.workers} free cores about {cpu / a.workers:.1f} s; load average at "
              f"the end {os.getloadavg()[0]:.2f}")
        print(f"largest penetration (geometric check): "
              f"{100 * section['max_penetration_fraction_of_clearance']:.1f} % of the clearance")
        for name, row in section["summary"].items():
            print(f"  {name}: {row['inserted']}/{row['trials']} inserted, {row['jammed']} jammed, "
                  f"{row['contact lost']} contact lost, {row['timeout']} timeout")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
