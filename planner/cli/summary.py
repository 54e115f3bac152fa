"""``--format json`` for ``plan``, ``check``, ``simulate``, ``sweep``, ``study`` and ``export``
(``enumerate`` has its own ``--format``): one JSON object on
stdout instead of the text summary, built from the files the command wrote (so
it says exactly what the report says), for scripts.

Keys: ``command``, ``exit_code`` (0 working / certified, 3 no working strategy /
not certified / below ``--min-rate``), ``folder``, and per command:

* plan: ``kind``, ``strategy`` (``exists``, ``steps``: each step's ``wrench`` and
  ``switch_condition``; a 3-D pose-feedback step has its ``name`` and ``rule``, the
  command the wrench is computed from at every sensing, and ``wrench`` null),
  ``status`` when the report has one, and ``why`` when the exit code is 3;
* check: ``verdict`` and per segment ``configuration``, ``certified``;
* simulate: ``summary`` (per strategy: trials, inserted, jammed, contact lost,
  timeout, success_rate);
* sweep: ``by_status`` (points per status) and ``points``, one object per row of
  ``table.csv`` (the varied values, status, each strategy's inserted count and rate
  of ``trials``, certified, message);
* study: ``parameter``, ``units``, ``m_over_f_cap`` and ``values`` (per value: θc,
  the α-limits and area of the overlap) as in ``study.yaml``;
* export: ``written``, the files it wrote into ``folder``.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import yaml

from planner.pipelines.types import strategy_exists

FORMATS = ("text", "json")


def add_format(p) -> None:
    p.add_argument("--format", choices=FORMATS, default="text",
                   help="text summary (default) or one JSON object on stdout (for scripts)")


def _yaml(path: Path) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.load(path.read_text(encoding="utf-8"), Loader=loader) if path.is_file() else {}


def _report(folder: Path) -> dict:
    return _yaml(folder / "report.yaml" if folder.is_dir() else folder)


def _cell(text: str):
    """A CSV cell as JSON: empty is null, numbers are numbers, the rest text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            v = kind(text)
        except ValueError:
            continue
        return v if kind is int or math.isfinite(v) else None
    return text


def _sweep(folder: Path) -> dict:
    path = folder / "table.csv"
    if not path.is_file():
        return {"by_status": {}, "points": []}
    with path.open(encoding="utf-8", newline="") as fh:
        rows = [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(fh)]
    status: dict[str, int] = {}
    for r in rows:
        status[str(r.get("status"))] = status.get(str(r.get("status")), 0) + 1
    return {"by_status": dict(sorted(status.items())), "points": rows}


EXPORTS = (("mjcf", ("setup.xml",)), ("graphml", ("graph.graphml", "graph.png")),
           ("policy", ("policy.json",)))
JSON_COMMANDS = ("plan", "check", "simulate", "sweep", "study", "export")


def summary(command: str, args, rc: int) -> dict:
    folder = Path(getattr(args, "out", None) or getattr(args, "report", ""))
    if folder.name == "report.yaml":
        folder = folder.parent
    rep = _report(folder)
    out: dict = {"command": command, "exit_code": rc, "folder": str(folder)}
    if command == "sweep":
        return {**out, **_sweep(folder)}
    if command == "study":
        doc = _yaml(folder / "study.yaml")
        return {**out, **{k: doc.get(k) for k in ("parameter", "units", "m_over_f_cap", "values")}}
    if command == "export":
        out["written"] = [f for flag, files in EXPORTS if getattr(args, flag, False)
                          for f in files if (folder / f).is_file()]
        return out
    if command == "plan":
        st = rep.get("strategy") or {}
        out["kind"] = rep.get("kind")
        if "status" in rep:
            out["status"] = rep["status"]
        out["strategy"] = {
            "exists": strategy_exists(rep),
            "steps": [_step(s) for s in st.get("steps") or [] if isinstance(s, dict)],
        }
        if st.get("why"):
            out["strategy"]["why"] = st["why"]
        if rc == 3:  # why the answer is no, in the report's words
            out["why"] = st.get("why") or report_status(rep)["verdict"]
    elif command == "check":
        cert = rep.get("certification") or {}
        out["verdict"] = cert.get("verdict")
        out["segments"] = [_segment(s) for s in cert.get("segments") or []]
    elif command == "simulate":
        keys = ("trials", "inserted", "jammed", "contact lost", "timeout", "success_rate")
        sim = rep.get("simulation") or {}
        out["summary"] = {n: {k: row.get(k) for k in keys}
                          for n, row in (sim.get("summary") or {}).items()}
        out["engine"] = sim.get("engine", "mujoco")
        second = sim.get("second_engine")
        if second:  # --engine both: Drake's counts of the planner's strategy, same starts
            out["second_engine"] = {"engine": second["engine"], "strategy": second["strategy"],
                                    **{k: second.get(k) for k in keys},
                                    "same_outcome": second["same_outcome"],
                                    "disagreeing_trials": [d["trial"] for d in second["disagreements"]]}
    return out


def _segment(seg: dict) -> dict:
    """A checked segment as the summary states it: its configuration, its verdict and, for
    a 3-D pose step (no configuration of its own), its step, name and what certifies it."""
    out = {"configuration": seg.get("configuration"), "certified": seg.get("certified")}
    for key in ("step", "name", "certified_by", "verified_in_simulation"):
        if key in seg:
            out[key] = seg[key]
    return out


def report_status(data: dict) -> dict:
    """``works`` (the plan's exit 0: a strategy exists and, in 3-D, its verification did not
    fail) and the report's own verdict words."""
    st = data.get("status") or {}
    verdict = st.get("verdict") or (data.get("certification") or {}).get("verdict")
    works = strategy_exists(data) and not str(verdict or "").startswith("not at all")
    rob = data.get("robot_envelope") or {}
    if works and rob.get("covers_declared") is False:
        works, verdict = False, "certified at the nominal robot only, not over the declared envelope"
    return {"works": works, "verdict": verdict or ("a strategy" if works else "no working strategy")}


def dumps(data: dict) -> str:
    return json.dumps(data, indent=2, allow_nan=False)


def _step(s: dict) -> dict:
    """One step as the JSON gives it: its command (the constant wrench, or the pose rule
    of a 3-D pose-feedback step) and its switch condition."""
    out = {"wrench": s.get("wrench"), "switch_condition": s.get("switch_condition")}
    if s.get("rule") is not None:
        out = {"name": s.get("name"), "rule": s["rule"], **out}
    return out
