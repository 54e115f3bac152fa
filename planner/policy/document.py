"""A policy as a small, versioned JSON document for controllers not written in Python
(``chamferless export REPORT --policy`` writes ``policy.json``; schema in docs/policy.md).

Everything in SI units and the frames of :mod:`planner.policy.runtime`: lengths and M/F in
metres, angles in radians, the bottom corners in the peg frame, every wrench per unit
force in the peg (tool) frame.  :func:`policy_from_document` reads it back, so a document
round-trips to the same commands (tests/test_policy.py).
"""

from __future__ import annotations

from planner.policy.planar import TiltFeedback
from planner.policy.pose import POSE_KEYS, PoseRule, PoseSwitch
from planner.policy.runtime import Policy
from planner.policy.steps import Recovery, SwitchCondition, WrenchStep

SCHEMA = "chamferless-policy"
VERSION = 1
_CONDITION_KEYS = ("depth", "contacts", "tilt_below", "or_tilt_below")


def policy_document(policy: Policy, kind: str, source: str = "",
                    status: dict | None = None) -> dict:
    """The document of ``policy`` (``kind`` planar or spatial; ``source`` the report;
    ``status`` what the report says of the strategy: ``works`` and its ``verdict``, so that a
    controller can refuse one its plan did not accept)."""
    doc = {"schema": SCHEMA, "version": VERSION, "kind": kind, "source": source,
           "units": {"length": "m", "angle": "rad", "moment_over_force": "m"},
           "bottom_corners": [[float(v) for v in row] for row in policy.loc],
           "steps": [_step(s) for s in policy.steps]}
    if status is not None:
        doc["status"] = status
    return doc


def _step(s: WrenchStep) -> dict:
    out: dict = {"name": s.name, "fraction": float(s.fraction), "skip_at_start": s.skip_at_start}
    if isinstance(s.rule, PoseRule):
        r = s.rule
        out["rule"] = {"type": "pose", "alpha": r.alpha, "m_right": r.m_right, "k_yaw": r.k_yaw,
                       "k_lean": r.k_lean, "continuous": r.continuous}
        if r.toward is not None:
            out["rule"]["toward"] = [float(v) for v in r.toward]
    elif isinstance(s.rule, TiltFeedback):
        r = s.rule
        out["rule"] = {"type": "tilt_feedback", "alpha": r.alpha, "m0": r.m0, "k": r.k,
                       "continuous": r.continuous}
    else:
        out["wrench"] = {"force": list(map(float, s.force)), "moment": list(map(float, s.moment))}
    out["until"] = _until(s.until)
    if s.skip_when is not None:
        out["skip_when"] = _until(s.skip_when)
    if s.on_stall is not None:
        r = s.on_stall
        out["on_stall"] = {"move": _step(r.move), "resume": r.resume, "window": r.window,
                           "still": r.still, "above": r.above, "tries": r.tries}
    return out


def _until(c) -> dict | None:
    if c is None:
        return None
    if isinstance(c, PoseSwitch):
        keys = POSE_KEYS
    else:
        keys = _CONDITION_KEYS
    out = {"kind": str(c.kind)}
    for k in keys:
        v = getattr(c, k)
        if v is not None and v != ():
            out[k] = list(v) if k == "contacts" else float(v)
    return out


def policy_from_document(doc: dict, cls: type[Policy] = Policy) -> Policy:
    """The policy (a ``cls``) of a document (raises ValueError naming what is wrong)."""
    if doc.get("schema") != SCHEMA or doc.get("version") != VERSION:
        raise ValueError(f"not a {SCHEMA} document of version {VERSION}")
    return cls([_read_step(s) for s in doc["steps"]], doc["bottom_corners"])


def _read_step(s: dict) -> WrenchStep:
    rule = s.get("rule")
    r = None
    if rule is not None and rule["type"] == "pose":
        toward = rule.get("toward")
        r = PoseRule(rule["alpha"], rule["m_right"], rule["k_yaw"], rule["k_lean"],
                     rule["continuous"], None if toward is None else tuple(toward))
    elif rule is not None:
        r = TiltFeedback(rule["alpha"], rule["m0"], rule["k"], rule["continuous"])
    w = s.get("wrench") or {"force": (0.0, 0.0, -1.0), "moment": (0.0, 0.0, 0.0)}
    rec = s.get("on_stall")
    on_stall = None if rec is None else Recovery(
        _read_step(rec["move"]), int(rec["resume"]), float(rec["window"]), float(rec["still"]),
        float(rec["above"]), int(rec["tries"]))
    return WrenchStep(tuple(w["force"]), tuple(w["moment"]), _read_until(s["until"]), rule=r,
                      skip_at_start=s["skip_at_start"], skip_when=_read_until(s.get("skip_when")),
                      fraction=s["fraction"], name=s["name"], on_stall=on_stall)


def _read_until(u: dict | None):
    if u is None:
        return None
    args = {k: (tuple(v) if k == "contacts" else v) for k, v in u.items() if k != "kind"}
    return PoseSwitch(**args) if u["kind"] == "pose" else SwitchCondition(u["kind"], **args)
