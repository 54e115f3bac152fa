"""Benchmark: the fault corpus (tests/corpus) case by case, against a complete plan.

Every case of tests/corpus/cases.yaml is run in-process as tests/test_corpus.py runs it
(same inputs, same prepared folders) and timed; the baseline, measured in the same run,
is a complete `chamferless plan` of the corpus's good planar spec (planar_ok.yaml).
Prints the slowest cases, each as a ratio to that baseline and against the 10 s target
per case; then the mu = 0 thesis-formulation plan (it used to bisect configuration 5 to
the depth limit: 20 s) against the same plan at the spec's own mu = 0.9.

    .venv/bin/python benchmarks/bench_corpus.py [--slowest 10] [--only ID_SUBSTRING]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_corpus import CASES, CORPUS, _prepare, make_sources  # noqa: E402

from planner.cli import main as cli  # noqa: E402

TARGET_S = 10.0


def _timed(argv: list[str]) -> float:
    """Wall time of one in-process CLI run, its output swallowed."""
    sink = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        try:
            cli(argv)
        except SystemExit:  # argparse
            pass
    return time.perf_counter() - t0


def _plan(spec: str, out: Path, *extra: str) -> float:
    """Time of planning a corpus spec (quiet, no figures) into a fresh folder."""
    return _timed(["plan", str(CORPUS / "specs" / f"{spec}.yaml"), "--out", str(out),
                   "--quiet", "--no-figures", *extra])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slowest", type=int, default=10)
    ap.add_argument("--only", default="", help="run only the cases whose id contains this")
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-corpus-"))
    try:
        src = make_sources(work / "src")
        _plan("planar_ok", work / "warm")  # imports and first-call costs out of the timings
        base = _plan("planar_ok", work / "base")
        times = []
        for i, case in enumerate(c for c in CASES if a.only in c["id"]):
            tmp = work / f"case{i}"
            tmp.mkdir()
            argv, _ = _prepare(case["argv"], tmp, src)
            times.append((_timed(argv), case["id"]))
            shutil.rmtree(tmp)
        thesis = ("--formulation", "thesis")
        t_mu9 = _plan("planar_ok", work / "mu9", *thesis)
        t_mu0 = _plan("ok_planar_mu_0", work / "mu0", *thesis)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    times.sort(reverse=True)
    print(f"baseline, a complete plan of planar_ok.yaml: {base:.3f} s "
          f"(load average {os.getloadavg()[0]:.2f})")
    if times:
        total = sum(t for t, _ in times)
        print(f"{len(times)} corpus cases: {total:.1f} s in all, {total / base:.1f} x baseline; "
              f"slowest {times[0][0]:.2f} s = {times[0][0] / base:.2f} x baseline = "
              f"{times[0][0] / TARGET_S:.2f} x the 10 s target")
        for t, cid in times[: a.slowest]:
            print(f"  {cid}: {t:.3f} s = {t / base:.2f} x baseline")
    print(f"thesis-formulation plan at mu = 0: {t_mu0:.3f} s = {t_mu0 / t_mu9:.2f} x the same plan "
          f"at mu = 0.9 ({t_mu9:.3f} s) = {t_mu0 / TARGET_S:.2f} x the 10 s target")


if __name__ == "__main__":
    main()
