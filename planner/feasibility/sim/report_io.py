"""Reading a plan report and adding results to its folder (atomically).

The only layer that knows the report's layout.  Planar reports (planner
issue 2): ``spec``, ``initial_condition`` {configuration, tilt},
``chosen_path`` {configurations, state_list}, ``options.goal_depth`` and
``strategy.steps[].wrench`` {alpha, m_over_f} in the spec's units.  Spatial
reports (``kind: spatial``): ``strategy.steps[].wrench`` {alpha, beta,
mx_over_f, my_over_f, mz_over_f}, ``switch_condition`` and
``initial_condition`` (pose angles tx, ty, tz, Rx, Ry, Rz in spec units).

Every write goes to a temporary file in the same folder and is renamed into
place, so a failed run never leaves a partial file.
"""

from __future__ import annotations

import math
import os
import re
import stat
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from contacts.errors import InputError, SpecError
from contacts.spec import PlanarSpec, SpatialSpec, spec_from_dict
from planner.feasibility.sim.driver import SwitchCondition, SwitchKind, WrenchStep
from planner.output import dump_report
from planner.policy.pose import POSE_ANGLE_KEYS


@dataclass
class PlanReport:
    path: Path  # report.yaml
    data: dict
    spec: PlanarSpec | SpatialSpec
    kind: str
    steps: list[WrenchStep]
    start: tuple[np.ndarray, np.ndarray]  # nominal start pose (world p, R)
    goal_depth: float  # m
    start_info: dict = field(default_factory=dict)


def report_file(arg: str) -> Path:
    p = Path(arg)
    if p.is_dir():
        p = p / "report.yaml"
    if not p.is_file():
        raise InputError("REPORT", arg,
                         "must be a report folder or its report.yaml (from 'chamferless plan')")
    return p


def _get(d: dict, dotted: str):
    cur = d
    for k in dotted.split("."):
        if not isinstance(cur, dict) or k not in cur:
            raise InputError(dotted, None, "is missing from the report")
        cur = cur[k]
    return cur


def _num(d: dict, key: str, where: str) -> float:
    v = d.get(key) if isinstance(d, dict) else None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{where}.{key}", v, "must be a finite number")
    return float(v)


def load_report(arg: str) -> PlanReport:
    from planner.feasibility.report_check import read_report, validate

    path = report_file(arg)
    data = read_report(path)
    validate(data)
    try:
        spec = spec_from_dict(_get(data, "spec"), name=str(data["spec"].get("name", "")))
    except SpecError as exc:
        raise InputError(f"spec.{exc.field}", exc.value, exc.rule) from None
    kind = spec.kind
    strategy = _get(data, "strategy")
    if not strategy.get("exists", bool(strategy.get("steps"))):
        raise InputError("strategy.exists", strategy.get("exists"),
                         "the report has no strategy to test (the planner found none)")
    steps = [_named(_wrench_step(st, i, spec), st)
             for i, st in enumerate(_get(data, "strategy.steps"))]
    if not steps:
        raise InputError("strategy.steps", [], "must list at least one wrench")
    steps = with_recovery(steps, strategy.get("recovery"), spec)
    start, goal, info = _start_and_goal(data, spec)
    return PlanReport(path, data, spec, kind, steps, start, goal, info)


def _named(step: WrenchStep, st) -> WrenchStep:
    """The step with the report's name for it (a pose step's ``name``, a planar step's
    segments, ``1 slide, 2 drop``), which the policy's commands carry."""
    if not isinstance(st, dict):
        return step
    name = st.get("name")
    segs = st.get("segments")
    if not isinstance(name, str) and isinstance(segs, list):
        name = ", ".join(str(x) for x in segs)
    return replace(step, name=name) if isinstance(name, str) else step


def _wrench_step(st: dict, i: int, spec: PlanarSpec | SpatialSpec) -> WrenchStep:
    """Step ``i`` of ``strategy.steps`` as the driver applies it (SI units)."""
    kind = spec.kind
    w = st.get("wrench") if isinstance(st, dict) else None
    where = f"strategy.steps[{i}].wrench"
    until = _switch(st.get("switch_condition"), spec, f"strategy.steps[{i}].switch_condition")
    if kind == "spatial" and isinstance(st, dict) and isinstance(st.get("rule"), dict):
        from planner.feasibility.sim.feedback import rule_from_report

        for k in ("alpha", "m_right"):
            _num(st["rule"], k, f"strategy.steps[{i}].rule")
        branch = st.get("branch") is True
        if branch and until is None:
            raise InputError(f"strategy.steps[{i}].switch_condition", None,
                             "a branch step must have a switch condition")
        skip = (_switch(st["skip_when"], spec, f"strategy.steps[{i}].skip_when")
                if branch and st.get("skip_when") is not None else None)
        return WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), until, dict(st["rule"]),
                          rule=rule_from_report(st["rule"], spec.scale), skip_at_start=branch,
                          skip_when=skip)
    if kind == "planar":
        branch = isinstance(st, dict) and st.get("branch") is True
        if branch and until is None:
            raise InputError(f"strategy.steps[{i}].switch_condition", None,
                             "a branch step must have a switch condition")
        return _planar_step(w, where, until, branch, spec.scale)
    mom = [_num(w, k, where) * spec.scale for k in ("mx_over_f", "my_over_f", "mz_over_f")]
    return WrenchStep.spatial(_num(w, "alpha", where), _num(w, "beta", where), mom,
                              until, dict(w))


def _planar_step(w: dict, where: str, until, branch: bool, scale: float) -> WrenchStep:
    """A planar step: a constant wrench, or with ``tilt_gain`` (spec length per rad) the push
    with tilt feedback (:class:`planner.policy.planar.TiltFeedback`); ``force_fraction`` of the
    full force (default 1)."""
    alpha, m = _num(w, "alpha", where), _num(w, "m_over_f", where) * scale
    frac = w.get("force_fraction", 1.0)
    if isinstance(frac, bool) or not isinstance(frac, (int, float)) or not 0 < frac <= 1:
        raise InputError(f"{where}.force_fraction", frac, "must be a number in (0, 1]")
    gain = w.get("tilt_gain", 0.0)
    if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not math.isfinite(gain) or gain < 0:
        raise InputError(f"{where}.tilt_gain", gain, "must be a finite number >= 0")
    step = WrenchStep.planar(alpha, m, until, dict(w), skip_at_start=branch)
    rule = None
    if gain > 0:
        from planner.policy.planar import TiltFeedback

        rule = TiltFeedback(alpha, m, float(gain) * scale)
    return replace(step, fraction=float(frac), rule=rule)


def _start_and_goal(data: dict, spec: PlanarSpec | SpatialSpec
                    ) -> tuple[tuple[np.ndarray, np.ndarray], float, dict]:
    """The nominal start pose (world p, R), the goal depth (m) and the start's summary."""
    if spec.kind == "planar":
        from contacts.planar.model import planar_state
        from planner.feasibility.sim.geometry import planar_state_world

        ic = _get(data, "initial_condition")
        st = planar_state(str(ic["configuration"]), _num(ic, "tilt", "initial_condition"), spec)
        start = planar_state_world(st)
        goal = _num(_get(data, "options"), "goal_depth", "options") * spec.scale
        info = {"configuration": st.label, "tilt": st.tilt}
    else:
        from planner.feasibility.sim.spatial import spatial_start

        start, info = spatial_start(data, spec)
        opts = data.get("options", {}) or {}
        goal = (float(opts["goal_depth"]) * spec.scale if isinstance(opts.get("goal_depth"), (int, float))
                else spec.w)
        # A 3-D insertion counts only at least half the peg's width deep (issue 10): a shallower
        # goal would score a peg whose corners have only just passed the rim.
        goal = max(goal, 0.5 * min(spec.l, spec.w))
    return start, goal, info


def _switch(raw, spec, where: str) -> SwitchCondition | None:
    if raw is None:
        return None
    if isinstance(raw, dict):
        if "depth" in raw:
            return SwitchCondition(SwitchKind.DEPTH, depth=_num(raw, "depth", where) * spec.scale)
        if "low_corner_depth" in raw:
            h = _num(raw, "low_corner_depth", where)
            if h <= 0:
                raise InputError(f"{where}.low_corner_depth", h, "must be a depth > 0 (spec units)")
            return SwitchCondition(SwitchKind.LOW_DEPTH, depth=h * spec.scale)
        if "tilt_below" in raw:
            t = _num(raw, "tilt_below", where)
            if t <= 0:
                raise InputError(f"{where}.tilt_below", t, "must be a tilt > 0 (radians)")
            return SwitchCondition(SwitchKind.TILT, tilt_below=t)
        if "contacts" in raw and isinstance(raw["contacts"], list):
            alt = None
            if "or_tilt_below" in raw:
                alt = _num(raw, "or_tilt_below", where)
                if alt <= 0:
                    raise InputError(f"{where}.or_tilt_below", alt, "must be a tilt > 0 (radians)")
            return SwitchCondition(SwitchKind.CONTACTS, contacts=tuple(str(c) for c in raw["contacts"]),
                                   or_tilt_below=alt)
        if any(k in raw for k in POSE_ANGLE_KEYS):
            from planner.feasibility.sim.feedback import switch_from_report

            for k in POSE_ANGLE_KEYS:
                if k in raw:
                    _num(raw, k, where)
            return switch_from_report(raw, spec.scale)
    raise InputError(where, raw, "must be null, {depth: D}, {low_corner_depth: D}, {tilt_below: rad}, "
                     "{lean_below: rad}, {any_lean_below: rad}, {yaw_below: rad}, {tilt_above: rad} "
                     "or {contacts: [names]}")


def with_recovery(steps: list[WrenchStep], raw, spec, where: str = "strategy.recovery"
                  ) -> list[WrenchStep]:
    """``steps`` with a report's ``strategy.recovery`` (:mod:`planner.spatial.corner.recovery`)
    attached to the steps it is for (lengths in spec units; None: the steps as they are)."""
    if raw is None:
        return steps
    if not isinstance(raw, dict) or not isinstance(raw.get("move"), dict):
        raise InputError(where, raw, "must be a mapping with a move {rule, switch_condition}")
    from planner.feasibility.sim.feedback import rule_from_report
    from planner.policy.steps import Recovery

    move = raw["move"]
    if not isinstance(move.get("rule"), dict):
        raise InputError(f"{where}.move.rule", move.get("rule"), "must be a pose rule {alpha, m_right}")
    for k in ("alpha", "m_right"):
        _num(move["rule"], k, f"{where}.move.rule")
    until = _switch(move.get("switch_condition"), spec, f"{where}.move.switch_condition")
    if until is None:
        raise InputError(f"{where}.move.switch_condition", None, "a recovery move must end")
    n = len(steps)
    during, resume = raw.get("during_steps"), raw.get("resume_step")
    if not isinstance(during, list) or not all(_step_number(k, n) for k in during) or not during:
        raise InputError(f"{where}.during_steps", during, f"must list step numbers 1..{n}")
    if not _step_number(resume, n):
        raise InputError(f"{where}.resume_step", resume, f"must be a step number 1..{n}")
    stop = raw.get("stop") if isinstance(raw.get("stop"), dict) else {}
    window, still = _num(stop, "window_s", f"{where}.stop"), _num(stop, "still", f"{where}.stop")
    tries = raw.get("tries")
    if window <= 0 or still <= 0:
        raise InputError(f"{where}.stop", stop, "window_s and still must be > 0")
    if isinstance(tries, bool) or not isinstance(tries, int) or tries < 1:
        raise InputError(f"{where}.tries", tries, "must be an integer >= 1")
    rec = Recovery(WrenchStep((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), until, dict(move["rule"]),
                              rule=rule_from_report(move["rule"], spec.scale),
                              name=str(raw.get("name", "recover"))),
                   resume - 1, window, still * spec.scale, _num(raw, "above", where) * spec.scale, tries)
    return [replace(s, on_stall=rec) if k + 1 in during else s for k, s in enumerate(steps)]


def _step_number(k, n: int) -> bool:
    return isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= n


def write_atomic(path: Path, text: str | bytes) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:  # keep the mode of the file replaced (mkstemp makes 0600)
        os.chmod(tmp, stat.S_IMODE(path.stat().st_mode) if path.exists() else new_file_mode())
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode("utf-8") if isinstance(text, str) else text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def new_file_mode() -> int:
    """The mode a new file gets under the process's umask (``mkstemp`` makes 0600)."""
    um = os.umask(0)
    os.umask(um)
    return 0o666 & ~um


def add_to_report(rep: PlanReport, key: str, section: dict, md_title: str, md_body: str) -> None:
    """Put ``section`` under ``key`` in report.yaml and a section in report.md (replaced
    if present), each file rewritten atomically."""
    data = dict(rep.data)
    data[key] = section
    write_atomic(rep.path, dump_report(data))
    rep.data = data
    md = rep.path.with_name("report.md")
    begin, end = f"<!-- {key}: begin -->", f"<!-- {key}: end -->"
    block = f"{begin}\n## {md_title}\n\n{md_body.rstrip()}\n{end}\n"
    text = md.read_text(encoding="utf-8") if md.exists() else ""
    if begin in text and end in text:
        a, b = text.index(begin), text.index(end) + len(end)
        text = text[:a] + block.rstrip("\n") + text[b:]
    else:
        text = text.rstrip("\n") + "\n\n" + block
    write_atomic(md, text)


def rewrite_head(rep: PlanReport, head_md: str) -> None:
    """Replace report.md up to its first added section (``<!-- key: begin -->``) with
    ``head_md``: the planner's part, rebuilt after a measurement (``plan --verify``) so
    that the measured rate appears in the verdict at the top.  Added sections stay."""
    md = rep.path.with_name("report.md")
    text = md.read_text(encoding="utf-8") if md.exists() else ""
    m = re.search(r"^<!-- [A-Za-z_]+: begin -->$", text, flags=re.M)
    tail = "" if m is None else text[m.start():]
    write_atomic(md, head_md.rstrip("\n") + ("\n\n" + tail if tail else "\n"))
