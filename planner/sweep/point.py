"""One point of a sweep, run where a Dask worker runs it: write the point's
spec, then ``plan``, ``check`` and ``simulate`` exactly as the command line
runs them (in this process, into a private temporary folder), and return one
row of the table.

Everything a point needs travels with it (the spec as a mapping, the options),
so a worker on another machine needs the package but none of the files.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

STRATEGY_NAMES = {"planner strategy": "planner", "thesis robot wrench": "robot",
                  "straight push": "push"}


@dataclass(frozen=True)
class PointTask:
    index: int
    params: dict  # {column name: value}
    spec: dict  # the point's spec, as written
    trials: int
    samples: int | None  # check's states per segment (None: its default)
    seed: int  # this point's simulation seed (grid.point_seed)


def _cli(argv: list[str]) -> tuple[int, str]:
    """Run one ``chamferless`` command in-process; (exit code, last stderr line)."""
    from planner.cli.entry import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
    return rc, (lines[-1] if lines else "")


def _load(path: Path) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with path.open(encoding="utf-8") as fh:
        return yaml.load(fh, Loader=loader)


def _strategy(report: dict) -> dict:
    """Found / step count / the strategy's smallest margin, for either dimension."""
    st = report.get("strategy") or {}
    found = bool(st.get("exists", st.get("complete", False)))
    steps = st.get("steps") or []
    margins = []
    m = st.get("margin")
    if isinstance(m, dict) and isinstance(m.get("inscribed_radius_scaled"), int | float):
        margins.append(float(m["inscribed_radius_scaled"]))
    for s in steps:
        if isinstance(s, dict) and isinstance(s.get("margin"), int | float):
            margins.append(float(s["margin"]))
    path = (report.get("chosen_path") or {}).get("configurations") or []
    return {"strategy_found": found, "steps": len(steps) if found else 0,
            "margin": min(margins) if found and margins else None,
            "path": " -> ".join(str(c) for c in path)}


def empty_row(task: PointTask) -> dict:
    row = {"point": task.index, **task.params, "seed": task.seed, "status": "", "message": "",
           "path": "", "strategy_found": False, "steps": 0, "margin": None,
           "certified": None, "trials": task.trials}
    for short in STRATEGY_NAMES.values():
        row[f"{short}_inserted"] = None
        row[f"{short}_rate"] = None
    row.update({"plan_s": 0.0, "check_s": 0.0, "simulate_s": 0.0})
    return row


def run_point(task: PointTask) -> dict:
    row = empty_row(task)
    try:
        _run(task, row)
    except Exception as exc:  # a bug at one point must not end the sweep: it is reported
        row["status"] = "error"
        row["message"] = f"{type(exc).__name__}: {str(exc)[:200]}"
    return row


def _run(task: PointTask, row: dict) -> None:
    with tempfile.TemporaryDirectory(prefix="chamferless-sweep-") as tmp:
        spec_path = Path(tmp) / "spec.yaml"
        spec_path.write_text(yaml.safe_dump(task.spec, sort_keys=False), encoding="utf-8")
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        rc, msg = _cli(["plan", str(spec_path), "--out", str(out), "--no-figures", "--quiet"])
        row["plan_s"] = time.perf_counter() - t0
        if rc == 2:
            row["status"], row["message"] = "invalid", msg
            return
        report_path = out / "report.yaml"
        if not report_path.is_file():
            row["status"], row["message"] = "error", msg or f"plan exited {rc} without a report"
            return
        report = _load(report_path)
        row.update(_strategy(report))
        pose_feedback = (report.get("strategy") or {}).get("kind") == "pose feedback"
        if pose_feedback:
            # the corner-first 3-D plan: its pivot is certified when planned; the dense check
            # follows searched paths only, so it has no verdict to give here
            row["message"] = "3-D corner-first plan: pivot certified at plan time, check n/a"
        if row["strategy_found"] and not pose_feedback:
            t0 = time.perf_counter()
            argv = ["check", str(out)] + ([] if task.samples is None
                                          else ["--samples", str(task.samples)])
            rc_check, msg_check = _cli(argv)
            row["check_s"] = time.perf_counter() - t0
            cert = _load(report_path).get("certification") or {}
            verdict = cert.get("verdict")
            row["certified"] = None if verdict is None else verdict == "certified"
            if rc_check == 2:
                row["message"] = msg_check
        if task.trials > 0:
            t0 = time.perf_counter()
            rc_sim, msg_sim = _cli(["simulate", str(out), "--trials", str(task.trials),
                                    "--seed", str(task.seed), "--workers", "1", "--quiet"])
            row["simulate_s"] = time.perf_counter() - t0
            summary = (_load(report_path).get("simulation") or {}).get("summary") or {}
            for name, short in STRATEGY_NAMES.items():
                s = summary.get(name)
                if s:
                    row[f"{short}_inserted"] = int(s["inserted"])
                    row[f"{short}_rate"] = float(s["success_rate"])
            if rc_sim == 2 and not row["message"]:
                row["message"] = msg_sim
        row["status"] = "ok" if row["strategy_found"] else "no strategy"
