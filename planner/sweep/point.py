"""One point of a sweep, run where a Dask worker runs it: write the point's
spec, then run the library's ``plan``, ``check`` and ``simulate`` pipelines
(:mod:`planner.pipelines`, the ones the command line runs) in this process, into a
private temporary folder, and return one row of the table.

Everything a point needs travels with it (the spec as a mapping, the options),
so a worker on another machine needs the package but none of the files.
"""

from __future__ import annotations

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
    engine: str = "mujoco"  # the trials' engine (simulate --engine)


def _call(job, request) -> tuple[int, str]:
    """Run one library pipeline; (exit code, the one-line error the command would print)."""
    from contacts.errors import InputError, MechanicsError

    try:
        return int(job(request).exit_code), ""
    except (InputError, MechanicsError) as exc:
        return 2, f"chamferless: error: {exc}"


def _load(path: Path) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with path.open(encoding="utf-8") as fh:
        return yaml.load(fh, Loader=loader)


def _strategy(report: dict) -> dict:
    """Found / step count / the strategy's smallest margin, for either dimension."""
    from planner.pipelines.types import strategy_exists

    st = report.get("strategy") or {}
    found = strategy_exists(report)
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


def _first_engine(choice: str) -> str:
    """The engine whose counts fill the strategy columns (the first of ``--engine``)."""
    from planner.feasibility.sim.engines import EngineChoice

    return str(EngineChoice(choice).engines[0])


def empty_row(task: PointTask) -> dict:
    row = {"point": task.index, **task.params, "seed": task.seed, "status": "", "message": "",
           "path": "", "strategy_found": False, "steps": 0, "margin": None,
           "certified": None, "trials": task.trials,
           "engine": _first_engine(task.engine)}
    for short in (*STRATEGY_NAMES.values(), "drake"):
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
    from contacts.errors import InputError
    from contacts.spec import load_spec
    from planner.pipelines.plan import plan
    from planner.pipelines.types import PlanRequest

    with tempfile.TemporaryDirectory(prefix="chamferless-sweep-") as tmp:
        spec_path = Path(tmp) / "spec.yaml"
        spec_path.write_text(yaml.safe_dump(task.spec, sort_keys=False), encoding="utf-8")
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        try:
            spec = load_spec(spec_path)
        except InputError as exc:
            row["plan_s"] = time.perf_counter() - t0
            row["status"], row["message"] = "invalid", f"chamferless: error: {exc}"
            return
        # the point's own --trials measure the rate: no default verification on top
        rc, msg = _call(plan, PlanRequest(spec, str(out), figures=False, progress=False,
                                          verify=0))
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
            # the corner-first 3-D plan: the plan certified its pivot densely (pivot_check);
            # check would add only that, and its steps 2-3 are measured by the trials here
            row["message"] = "3-D corner-first plan: pivot certified at plan time, check not run"
        if row["strategy_found"] and not pose_feedback:
            _check(task, out, row)
        if task.trials > 0:
            _simulate(task, out, row)
        row["status"] = "ok" if row["strategy_found"] else "no strategy"


def _check(task: PointTask, out: Path, row: dict) -> None:
    """The point's dense check, its verdict and time in the row."""
    from planner.pipelines.check import check
    from planner.pipelines.types import CheckRequest

    t0 = time.perf_counter()
    rc_check, msg_check = _call(check, CheckRequest(str(out), task.samples, progress=False,
                                                    verbose=False))
    row["check_s"] = time.perf_counter() - t0
    cert = _load(out / "report.yaml").get("certification") or {}
    verdict = cert.get("verdict")
    row["certified"] = None if verdict is None else verdict == "certified"
    if rc_check == 2:
        row["message"] = msg_check


def _simulate(task: PointTask, out: Path, row: dict) -> None:
    """The point's simulated trials, each strategy's count and rate in the row."""
    from planner.pipelines.simulate import simulate
    from planner.pipelines.types import SimulateRequest

    t0 = time.perf_counter()
    rc_sim, msg_sim = _call(simulate, SimulateRequest(str(out), task.trials, task.seed, 1,
                                                      progress=False, engine=task.engine))
    row["simulate_s"] = time.perf_counter() - t0
    section = _load(out / "report.yaml").get("simulation") or {}
    summary = section.get("summary") or {}
    for name, short in STRATEGY_NAMES.items():
        s = summary.get(name)
        if s:
            row[f"{short}_inserted"] = int(s["inserted"])
            row[f"{short}_rate"] = float(s["success_rate"])
    second = section.get("second_engine")
    if second:  # --engine both: Drake's count of the planner's strategy on the same starts
        row["drake_inserted"] = int(second["inserted"])
        row["drake_rate"] = float(second["success_rate"])
    if rc_sim == 2 and not row["message"]:
        row["message"] = msg_sim
