"""Reading a plan report back through validation (``check``, ``simulate``, ``--refine-from``).

A report folder is user input like a spec: it may have been edited, cut
short or damaged.  :func:`read_report` reads ``report.yaml`` with the same
strict, bounded reader as specs (larger size limit) and :func:`validate`
checks the layout that the readers rely on (:mod:`planner.sim_io`,
:mod:`planner.cmd_check`, :mod:`planner.certify_spatial`) before any of them
looks inside, so that a damaged report is a one-line ``field: value: rule``
error (exit 2).  The spec inside the report goes through the spec schema
(:func:`contacts.spec.spec_from_dict`) as every spec does.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from contacts import yaml_strict
from contacts.errors import InputError
from planner.integrity import KEY as INTEGRITY_KEY
from planner.integrity import check_mark

MAX_REPORT_BYTES = 64_000_000
MAX_REPORT_DEPTH = 64
MAX_SIMULATION_BYTES = 512_000_000
MAX_REPORT_NODES = 20_000_000  # aliases expanded


def read_report(path: Path) -> dict:
    """report.yaml's data, less its integrity mark, once the mark matches
    (:mod:`planner.integrity`) and the file is a plan report."""
    text = yaml_strict.read_text(path, what="REPORT", max_bytes=MAX_REPORT_BYTES)
    data = yaml_strict.loads(text, source="REPORT", max_depth=MAX_REPORT_DEPTH,
                             max_nodes=MAX_REPORT_NODES, aliases=True)
    if not isinstance(data, dict) or data.get("command") != "plan":
        raise InputError("REPORT", str(path), "is not a report written by 'chamferless plan'")
    check_mark(text, path)
    data.pop(INTEGRITY_KEY, None)
    return data


def read_simulation(path: Path) -> Any:
    return yaml_strict.load_file(path, what="simulation.yaml", max_bytes=MAX_SIMULATION_BYTES,
                                 max_depth=MAX_REPORT_DEPTH, max_nodes=10 * MAX_REPORT_NODES,
                                 aliases=True)


def _at(data: dict, dotted: str) -> Any:
    cur: Any = data
    walked = []
    for k in dotted.split("."):
        if not isinstance(cur, dict):
            raise InputError(".".join(walked) or "REPORT", cur, "must be a mapping")
        if k not in cur:
            raise InputError(dotted, None, "is missing from the report")
        walked.append(k)
        cur = cur[k]
    return cur


def _mapping(v: Any, where: str) -> dict:
    if not isinstance(v, dict):
        raise InputError(where, v, "must be a mapping")
    return v


def _list(v: Any, where: str) -> list:
    if not isinstance(v, list):
        raise InputError(where, v, "must be a list")
    return v


def _number(d: dict, key: str, where: str) -> float:
    v = d.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{where}.{key}", v, "must be a finite number")
    return float(v)


def _string(d: dict, key: str, where: str) -> str:
    v = d.get(key)
    if not isinstance(v, str):
        raise InputError(f"{where}.{key}", v, "must be a string")
    return v


def _numbers(v: Any, where: str) -> None:
    for k, x in _mapping(v, where).items():
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(f"{where}.{k}", x, "must be a finite number")


def validate(data: dict) -> None:
    """Check the layout of a report's data (raises InputError naming the field)."""
    spec = _mapping(_at(data, "spec"), "spec")
    kind = spec.get("kind")
    if kind not in ("planar", "spatial"):
        raise InputError("spec.kind", kind, "must be one of planar, spatial")
    strategy = _mapping(_at(data, "strategy"), "strategy")
    if "exists" in strategy and not isinstance(strategy["exists"], bool):
        raise InputError("strategy.exists", strategy["exists"], "must be true or false")
    steps = _list(strategy.get("steps", []), "strategy.steps")
    keys = ("alpha", "m_over_f") if kind == "planar" else \
        ("alpha", "beta", "mx_over_f", "my_over_f", "mz_over_f")
    for i, st in enumerate(steps):
        _validate_step(st, f"strategy.steps[{i}]", kind, keys)
    ic = _mapping(_at(data, "initial_condition"), "initial_condition")
    options = data.get("options", {})
    if options is not None:
        _mapping(options, "options")
    if strategy.get("exists") is False and data.get("chosen_path") is None:
        return  # a plan that found no strategy: valid, and the commands that need one say so
    path = _mapping(data.get("chosen_path", {}), "chosen_path")
    if kind == "planar":
        _validate_planar_path(data, ic, path)
    else:
        _validate_spatial_path(ic, path)


def _validate_step(st: Any, where: str, kind: str, keys: tuple[str, ...]) -> None:
    """One step of ``strategy.steps``: its wrench (``keys``) or pose rule, switch, branch, segment."""
    st = _mapping(st, where)
    if kind == "spatial" and "rule" in st:
        _validate_rule(st, where)
    else:
        w = _mapping(st.get("wrench"), f"{where}.wrench")
        for k in keys:
            _number(w, k, f"{where}.wrench")
    sw = st.get("switch_condition")
    if sw is not None:
        _mapping(sw, f"{where}.switch_condition")
    if "branch" in st and not isinstance(st["branch"], bool):
        raise InputError(f"{where}.branch", st["branch"], "must be true or false")
    seg = st.get("segment")
    if kind == "spatial" and seg is not None and (not isinstance(seg, list) or len(seg) != 2 or not all(
            isinstance(x, int) and not isinstance(x, bool) for x in seg)):
        raise InputError(f"{where}.segment", seg, "must be [first, last] state indices")


def _validate_rule(st: dict, where: str) -> None:
    """The rule of a pose-feedback step (a 3-D step whose wrench is computed from the pose
    sensed when the step begins, :mod:`planner.policy.pose`)."""
    rule = _mapping(st.get("rule"), f"{where}.rule")
    for k in ("alpha", "m_right"):
        _number(rule, k, f"{where}.rule")
    for k in ("k_yaw", "k_lean"):
        if k in rule:
            _number(rule, k, f"{where}.rule")
    if "continuous" in rule and not isinstance(rule["continuous"], bool):
        raise InputError(f"{where}.rule.continuous", rule["continuous"], "must be true or false")


def _validate_planar_path(data: dict, ic: dict, path: dict) -> None:
    """The planar start (configuration, tilt), goal depth and chosen path's states."""
    _string(ic, "configuration", "initial_condition")
    _number(ic, "tilt", "initial_condition")
    _number(_mapping(_at(data, "options"), "options"), "goal_depth", "options")
    if "configurations" in path:
        for i, c in enumerate(_list(path["configurations"], "chosen_path.configurations")):
            if not isinstance(c, str):
                raise InputError(f"chosen_path.configurations[{i}]", c, "must be a string")
    for i, st in enumerate(_list(path.get("state_list", []), "chosen_path.state_list")):
        st = _mapping(st, f"chosen_path.state_list[{i}]")
        _string(st, "configuration", f"chosen_path.state_list[{i}]")
        _number(st, "tilt", f"chosen_path.state_list[{i}]")


def _validate_spatial_path(ic: dict, path: dict) -> None:
    """The 3-D start pose and the chosen path's states (position, rates, phi, angles)."""
    pose = _mapping(ic.get("pose"), "initial_condition.pose")
    for k in ("tx", "ty", "tz", "Rx", "Ry", "Rz"):
        _number(pose, k, "initial_condition.pose")
    for i, st in enumerate(_list(path.get("states", []), "chosen_path.states")):
        where = f"chosen_path.states[{i}]"
        st = _mapping(st, where)
        _string(st, "configuration", where)
        _numbers(st.get("position"), f"{where}.position")
        if "unit_velocity" in st:
            _numbers(st["unit_velocity"], f"{where}.unit_velocity")
        for opt in ("phi", "angles"):
            if st.get(opt) is not None:
                _numbers(st[opt], f"{where}.{opt}")
