"""Benchmark: the 3-D plan with start search (thesis-3d), and what its default verification adds.

Prints each time as a ratio against its target and against a baseline measured in the
same run, the thesis-pipeline plan (`--start thesis`): the plan without verification
(`--no-verify`) against 10 s (issue 11), and the plan with its default verification (20
trials at the nominal robot, 40 on the robot envelope's corners, the parameters chosen
over the envelope and accepted on fresh starts; 2 workers) against 120 s (issues 20 and
21: every 3-D plan, verification included, under 2 minutes).  Run:
``python benchmarks/bench_corner3d.py``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.cli import main  # noqa: E402


def timed(args) -> tuple[float, int]:
    t = time.perf_counter()
    rc = main(args)
    return time.perf_counter() - t, rc


if __name__ == "__main__":
    spec = str(ROOT / "configs/thesis-3d.yaml")
    with tempfile.TemporaryDirectory() as d:
        base, _ = timed(["plan", spec, "--out", f"{d}/t", "--start", "thesis", "--formulation",
                         "thesis", "--no-figures", "--quiet"])
        plan, _ = timed(["plan", spec, "--out", f"{d}/c", "--quiet", "--no-verify"])
        ver, rc = timed(["plan", spec, "--out", f"{d}/v", "--quiet", "--workers", "2"])
    print(f"baseline (thesis pipeline plan): {base:.2f} s")
    print(f"plan with start search, --no-verify: {plan:.2f} s = {plan / 10:.2f} x target 10 s "
          f"= {plan / base:.2f} x baseline")
    print(f"plan with its default verification: {ver:.2f} s = {ver / 120:.2f} x target 120 s "
          f"= {ver / base:.2f} x baseline (exit code {rc}); the verification adds "
          f"{ver - plan:.2f} s")
