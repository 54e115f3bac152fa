"""Benchmark: the 3-D plan with start search (thesis-3d), and what --verify 20 adds.

Prints each time as a ratio against its target (10 s each, issue 11) and against a
baseline measured in the same run: the thesis-pipeline plan (`--start thesis`).  Run:
``python benchmarks/bench_corner3d.py`` (2 workers for the verification).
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
        plan, _ = timed(["plan", spec, "--out", f"{d}/c", "--quiet"])
        ver, rc = timed(["plan", spec, "--out", f"{d}/v", "--quiet", "--verify", "20",
                         "--workers", "2"])
    print(f"baseline (thesis pipeline plan): {base:.2f} s")
    print(f"plan with start search: {plan:.2f} s = {plan / 10:.2f} x target 10 s "
          f"= {plan / base:.2f} x baseline")
    add = ver - plan
    print(f"--verify 20 adds {add:.2f} s = {add / 10:.2f} x target 10 s (exit code {rc}; "
          "a failed first verification adds the refinement)")
