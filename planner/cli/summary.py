"""``--format json`` for ``plan``, ``check``, ``simulate`` and ``export``: one JSON object on
stdout instead of the text summary, built from the files the command wrote (so
it says exactly what the report says), for scripts.

Keys: ``command``, ``exit_code`` (0 working / certified, 3 no working strategy /
not certified / below ``--min-rate``), ``folder``, and per command:

* plan: ``kind``, ``strategy`` (``exists``, ``steps``: each step's ``wrench`` and
  ``switch_condition``; a 3-D pose-feedback step has its ``name`` and ``rule``, the
  command the wrench is computed from at every sensing, and ``wrench`` null),
  ``status`` when the report has one;
* check: ``verdict`` and per segment ``configuration``, ``certified``;
* simulate: ``summary`` (per strategy: trials, inserted, jammed, contact lost,
  timeout, success_rate);
* export: ``written``, the files it wrote into ``folder``.
"""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from planner.pipelines.types import strategy_exists

FORMATS = ("text", "json")


def add_format(p) -> None:
    p.add_argument("--format", choices=FORMATS, default="text",
                   help="text summary (default) or one JSON object on stdout (for scripts)")


def _report(folder: Path) -> dict:
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    path = folder / "report.yaml" if folder.is_dir() else folder
    return yaml.load(path.read_text(encoding="utf-8"), Loader=loader) if path.is_file() else {}


EXPORTS = (("mjcf", ("setup.xml",)), ("graphml", ("graph.graphml", "graph.png")),
           ("policy", ("policy.json",)))
JSON_COMMANDS = ("plan", "check", "simulate", "export")


def summary(command: str, args, rc: int) -> dict:
    folder = Path(getattr(args, "out", None) or getattr(args, "report", ""))
    if folder.name == "report.yaml":
        folder = folder.parent
    rep = _report(folder)
    out: dict = {"command": command, "exit_code": rc, "folder": str(folder)}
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
    elif command == "check":
        cert = rep.get("certification") or {}
        out["verdict"] = cert.get("verdict")
        out["segments"] = [{"configuration": s.get("configuration"), "certified": s.get("certified")}
                           for s in cert.get("segments") or []]
    elif command == "simulate":
        keys = ("trials", "inserted", "jammed", "contact lost", "timeout", "success_rate")
        out["summary"] = {n: {k: row.get(k) for k in keys}
                          for n, row in ((rep.get("simulation") or {}).get("summary") or {}).items()}
    return out


def dumps(data: dict) -> str:
    return json.dumps(data, indent=2, allow_nan=False)


def _step(s: dict) -> dict:
    """One step as the JSON gives it: its command (the constant wrench, or the pose rule
    of a 3-D pose-feedback step) and its switch condition."""
    out = {"wrench": s.get("wrench"), "switch_condition": s.get("switch_condition")}
    if s.get("rule") is not None:
        out = {"name": s.get("name"), "rule": s["rule"], **out}
    return out
