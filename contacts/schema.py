"""One declarative schema for every section of a spec, both kinds.

The schema says, for each key of a spec, its type, its range and whether it is
required; :func:`validate` walks a parsed spec against it (in the declared
order, unknown keys of a mapping first) and raises a one-line
:class:`~contacts.errors.SpecError` ``field: value: rule`` at the first
violation.  Cross-field rules (the hole wider than the peg after units and
rounding, a start pose that exists, ...) need the converted numbers and are
checked by :mod:`contacts.spec` right after.  ``python -m contacts.schema``
prints the JSON Schema published as ``docs/spec.schema.json`` for editors.

Lengths are written in the spec's ``units``; besides their own range every
length must lie in [:data:`MIN_LENGTH_M`, :data:`MAX_LENGTH_M`] once
converted to metres (zero where the field allows it), so that no size is so
small or so large that the arithmetic of the planner degenerates.

The component that consumes a section (the planar or 3-D planner, the
simulation) checks it again when it reads it; the key lists here are the
ones of those components (``tests/test_schema.py`` asserts that they agree).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from contacts.errors import SpecError, kind_of
from contacts.units import TO_METRE

MIN_LENGTH_M = 1e-6  # 1 µm
MAX_LENGTH_M = 100.0
MAX_MU = 10.0
MAX_NUMBER = 1e9  # any other number (weights, costs, forces)


# --------------------------------------------------------------------------- declarations
@dataclass(frozen=True)
class Num:
    doc: str
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    length: bool = False  # written in the spec's units
    integer: bool = False
    required: bool = False


@dataclass(frozen=True)
class Str:
    doc: str
    choices: tuple[str, ...] | None = None
    required: bool = False
    pattern: str | None = None  # documentation only (JSON Schema)


@dataclass(frozen=True)
class Vec:
    """A list of ``n`` numbers, each checked by ``item``; ``increasing``: low < high."""

    doc: str
    item: Any
    n: int
    increasing: bool = False
    required: bool = False
    rule: str = ""


@dataclass(frozen=True)
class Map:
    """A mapping with known keys (declared order is the checking order)."""

    doc: str
    keys: dict[str, Any]
    required: bool = False
    alt: Any = None  # another accepted form (e.g. a single clearance number)


@dataclass(frozen=True)
class Dict:
    """A mapping from free or listed names to values of one kind."""

    doc: str
    value: Any
    names: tuple[str, ...] | None = None
    unknown_rule: str = "unknown key"
    max_items: int = 64
    required: bool = False


def _len(doc: str, **kw) -> Num:
    return Num(doc, length=True, **kw)


# Keys shared with the components that own the sections (checked there again).
PLANAR_COSTS = ("corner crossing", "contact made", "depth reached", "contact broken",
                "tilt through zero")
SPATIAL_WEIGHTS = ("step", "dof", "corner", "move", "break", "margin")
SIM_KEYS = ("force", "speed", "dt", "timeout", "ramp", "tilt_uncertainty", "stall_time",
            "stall_speed", "lost_time")
ANGLE_NAMES = ("tx", "ty", "tz")

SIMULATION = Map("physics-simulated trials (chamferless simulate); SI units except lengths", {
    "force": Num("magnitude of the applied force, N", gt=0, le=1e6),
    "speed": _len("free-peg speed under the full force, spec length units per s", gt=0),
    "dt": Num("time step, s", ge=1e-6, le=1e-3),
    "timeout": Num("simulated time per trial, s", gt=0, le=60),
    "ramp": Num("linear load ramp, s (shorter than timeout)", gt=0, le=60),
    "tilt_uncertainty": Num("tilt perturbation, rad", gt=0, le=0.5),
    "stall_time": Num("time without motion before a jam is tested, s", gt=0, le=60),
    "stall_speed": _len("speed below which the peg is still, spec length units per s", gt=0),
    "lost_time": Num("time without contact before contact counts as lost, s", gt=0, le=60),
})

CONTROLLER = Map("the robot controller's admittance (check and simulate use it)", {
    "rotational_damping_length": _len("rotational damping = translational damping x length^2", gt=0),
    "compliance_centre": _len("height above the peg's tip of the point the damping is diagonal at",
                              gt=0),
    "rotational_damping_length_range": Vec(
        "certify over this range of damping lengths (planar)", _len("length", gt=0), 2,
        increasing=True, rule="must be [low, high] lengths > 0 with low < high"),
})
def _entry(doc: str, **kw) -> Map:
    """A robot envelope entry: {nominal, range} or one number (fixed)."""
    return Map(doc + " (nominal and range, or one number: fixed)", {
        "nominal": Num("nominal value", **kw),
        "range": Vec("[low, high] around the nominal", Num("value", **kw), 2,
                     rule="must be [low, high] with low <= nominal <= high"),
    }, alt=Num(doc, **kw))


# contacts.robot.KEYS (tests/test_schema.py asserts that they agree)
ROBOT_ENVELOPE = {
    "sensing_period": Num("how often the pose is sensed and a switch tested, s", gt=0, le=0.05),
    "latency": _entry("from sensing to the new wrench taking effect, s", ge=0, le=0.1),
    "response_time": _entry("the compliant loop's relaxation time mass / damping, s", gt=0, le=0.2),
    "damping_length_factor": _entry("rotational damping length as a multiple of the controller's",
                                    gt=0, le=10),
    "friction_factor": _entry("friction as a multiple of mu", gt=0, le=10),
    "tilt_noise": _entry("standard deviation of the sensed tilt's noise, rad", ge=0, le=0.1),
}
SPATIAL_CONTROLLER = Map(CONTROLLER.doc + "; the damping-length range is planar only", {
    k: v for k, v in CONTROLLER.keys.items() if k != "rotational_damping_length_range"})
ROBOT = Map("what the robot can apply and how it behaves (contacts.robot)", {
    "max_moment_over_force": _len("largest |M/F| the robot may apply (default 4 (L + D))", gt=0),
    **ROBOT_ENVELOPE,
})
SPATIAL_ROBOT = Map("how the robot behaves (contacts.robot)", ROBOT_ENVELOPE)

_COMMON_HEAD = {
    "kind": Str("spec kind", ("planar", "spatial"), required=True),
    "units": Str("length unit of every length in the spec", tuple(TO_METRE), required=True),
    "angle_units": Str("unit of angles written in the spec (default rad)", ("rad", "deg")),
}
_MU = Num("Coulomb friction coefficient (static)", ge=0, le=MAX_MU, required=True)
_EPS = _len("position uncertainty epsilon (default 0)", ge=0)
_NAME = Str("name of the spec (default: the file name)")

PLANAR = Map("planar (tab-and-slot) spec, thesis Chapter 2", {
    **_COMMON_HEAD,
    "peg": Map("the peg", {"width": _len("peg width d", gt=0, required=True)}, required=True),
    "hole": Map("the hole: width D, or clearance D - d", {
        "width": _len("hole width D (> peg width)", gt=0),
        "clearance": _len("clearance D - d", gt=0),
    }, required=True),
    "force_distance": _len("L: tip of the peg to the point where the force acts", ge=0,
                           required=True),
    "mu": _MU,
    "initial_tilt": Num("tilt of the two-point start (configuration 3), in angle_units", gt=0),
    "uncertainty": _EPS,
    "name": _NAME,
    "planner": Map("planar planner options", {
        "mf_cap": _len("|M/F| bound of every region", gt=0),
        "mf_scale": _len("M/F length equivalent to one radian of alpha", gt=0),
        "goal_depth": _len("depth of the goal below the rim", gt=0),
        "tol_m": _len("discretisation tolerance of the moment curves", gt=0),
        "tol_alpha": Num("discretisation tolerance of the alpha-limits, rad", ge=1e-6, le=0.1),
        "k_paths": Num("candidate paths evaluated", ge=1, le=50, integer=True),
        "costs": Dict("cost of each transition kind", Num("cost", ge=0, le=MAX_NUMBER),
                      names=PLANAR_COSTS, unknown_rule="unknown transition kind"),
        "contact_margin": Num("exact formulation: smallest normal force kept, per unit applied "
                              "force (default 0.02)", ge=0, le=1),
        "min_step_margin": Num("exact formulation: smallest robust margin per unit load a step's "
                               "wrench must have to count as certified (default 1e-6)", ge=0, le=1),
    }),
    "passive": Map("the passive linkage of thesis §4.1", {
        "l1": _len("linkage length l1", gt=0),
        "l2": _len("linkage length l2", gt=0),
        "theta2_deg": Vec("range of theta2, degrees", Num("degrees", ge=-360, le=360), 2,
                          increasing=True, rule="must be [low, high] in degrees with low < high"),
        "phi_deg": Vec("range of phi, degrees", Num("degrees", ge=-360, le=360), 2,
                       increasing=True, rule="must be [low, high] in degrees with low < high"),
    }),
    "simulation": SIMULATION,
    "controller": CONTROLLER,
    "robot": ROBOT,
})

SPATIAL = Map("spatial (rectangular peg) spec, thesis Chapter 3", {
    **_COMMON_HEAD,
    "peg": Map("the peg cross-section l x w", {
        "length": _len("peg length l", gt=0, required=True),
        "width": _len("peg width w", gt=0, required=True),
    }, required=True),
    "hole": Map("the hole l' x w', or its clearance", {
        "length": _len("hole length l' (> l)", gt=0),
        "width": _len("hole width w' (> w)", gt=0),
        "clearance": Map("clearance per side", {
            "length": _len("l' - l", gt=0, required=True),
            "width": _len("w' - w", gt=0, required=True),
        }, alt=_len("clearance of both sides", gt=0)),
    }, required=True),
    "force_distance": _len("L: tip of the peg to the point where the force acts", gt=0,
                           required=True),
    "mu": _MU,
    "uncertainty": _EPS,
    "orientation_uncertainty": Num("orientation uncertainty of the start, rad "
                                   "(default uncertainty / min(l, w))", ge=0, le=0.5),
    "name": _NAME,
    "planner": Map("3-D planner options", {
        "k_paths": Num("candidate paths", ge=1, le=10, integer=True),
        "weights": Dict("heuristic weights", Num("weight", ge=0, le=MAX_NUMBER),
                        names=SPATIAL_WEIGHTS, unknown_rule="unknown weight"),
        "formulation": Str("sliding model", ("exact", "thesis", "lp")),
        "grid": Num("grid of the wrench search", ge=11, le=301, integer=True),
        "exact_grid": Num("grid of the exact regions", ge=5, le=101, integer=True),
        "max_expansions": Num("search expansions", ge=10, le=100000, integer=True),
        "goal_depth": _len("depth of the goal below the rim", gt=0),
    }),
    "tool": Map("report the wrench in a tool frame", {
        "offset": Vec("tool origin in the peg frame (lengths)", _len("coordinate"), 3,
                      rule="must be a list of three lengths"),
        "axes": Vec("tool axes as signed peg axes, e.g. [-y, -x, -z]",
                    Str("signed axis", ("x", "y", "z", "+x", "+y", "+z", "-x", "-y", "-z")), 3,
                    rule="must be three signed peg axes, e.g. [-y, -x, -z]"),
        "force": Num("force magnitude the wrench is scaled to", gt=0, le=1e6),
    }),
    "start": Map("start state of the plan", {
        "configuration": Str("configuration id, contacts PEG/HOLE joined by commas",
                             pattern=r"^[A-Za-z0-9+\-]+[/:][A-Za-z0-9+\-]+(,[A-Za-z0-9+\-]+[/:]"
                             r"[A-Za-z0-9+\-]+)*$"),
        "parameters": Dict("independent unknowns of the configuration (angles rad, lengths)",
                           Num("value", ge=-1e3, le=1e3), max_items=12),
        "angles": Dict("pose angles, rad", Num("rad", ge=-math.pi, le=math.pi),
                       names=ANGLE_NAMES, unknown_rule="unknown angle"),
    }),
    "simulation": SIMULATION,
    "controller": SPATIAL_CONTROLLER,
    "robot": SPATIAL_ROBOT,
})

SCHEMAS = {"planar": PLANAR, "spatial": SPATIAL}
SECTIONS = {k: tuple(n for n, v in s.keys.items() if isinstance(v, Map) and n not in ("peg", "hole"))
            for k, s in SCHEMAS.items()}


# --------------------------------------------------------------------------- validation
def _name(path: str, key: str) -> str:
    return f"{path}.{key}" if path else str(key)


def _rng(n: Num) -> str:
    parts = []
    if n.ge is not None:
        parts.append(f">= {n.ge:g}")
    if n.gt is not None:
        parts.append(f"> {n.gt:g}")
    if n.le is not None:
        parts.append(f"<= {n.le:g}")
    if n.lt is not None:
        parts.append(f"< {n.lt:g}")
    return " and ".join(parts)


def _num(v: Any, n: Num, name: str, scale: float | None) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(name, v, "must be an integer" if n.integer else "must be a number")
    if n.integer and not isinstance(v, int):
        raise SpecError(name, v, f"must be an integer in [{n.ge:g}, {n.le:g}]")
    if isinstance(v, int) and abs(v) > 10 ** 15:
        raise SpecError(name, v, "is out of range")
    x = float(v)
    if not math.isfinite(x):
        raise SpecError(name, v, "must be finite")
    if n.integer and not (n.ge <= x <= n.le):
        raise SpecError(name, v, f"must be an integer in [{n.ge:g}, {n.le:g}]")
    if n.gt is not None and not x > n.gt:
        raise SpecError(name, v, f"must be > {n.gt:g}")
    if n.ge is not None and not x >= n.ge:
        raise SpecError(name, v, f"must be >= {n.ge:g}")
    if n.lt is not None and not x < n.lt:
        raise SpecError(name, v, f"must be < {n.lt:g}")
    if n.le is not None and not x <= n.le:
        raise SpecError(name, v, f"must be <= {n.le:g}")
    if n.length and scale is not None and x != 0:
        m = abs(x) * scale
        if m < MIN_LENGTH_M or m > MAX_LENGTH_M:
            raise SpecError(name, v, f"is implausible: a length must be between {MIN_LENGTH_M:g} m and "
                            f"{MAX_LENGTH_M:g} m (or 0 where allowed); here {m:.3g} m")
    if not n.length and abs(x) > MAX_NUMBER:
        raise SpecError(name, v, f"must be <= {MAX_NUMBER:g} in magnitude")


def _check(v: Any, node: Any, name: str, scale: float | None) -> None:
    if isinstance(node, Num):
        _num(v, node, name, scale)
    elif isinstance(node, Str):
        if node.choices is not None:
            if not isinstance(v, str) or v not in node.choices:
                raise SpecError(name, v, f"must be one of {', '.join(node.choices)}")
        elif not isinstance(v, str):
            raise SpecError(name, v, "must be a string")
        elif len(v) > 1000:
            raise SpecError(name, v, "must be at most 1000 characters")
    elif isinstance(node, Vec):
        rule = node.rule or f"must be a list of {node.n} values"
        if not isinstance(v, list) or len(v) != node.n:
            raise SpecError(name, v, rule)
        for i, x in enumerate(v):
            if isinstance(node.item, Num) and (isinstance(x, bool) or not isinstance(x, (int, float))):
                raise SpecError(name, v, rule)
            _check(x, node.item, f"{name}[{i}]", scale)
        if node.increasing and not v[0] < v[1]:
            raise SpecError(name, v, rule)
    elif isinstance(node, Map):
        if node.alt is not None and not isinstance(v, dict):
            _check(v, node.alt, name, scale)
            return
        _mapping(v, node, name, scale)
    elif isinstance(node, Dict):
        if not isinstance(v, dict):
            raise SpecError(name, v, "must be a mapping")
        if len(v) > node.max_items:
            raise SpecError(name, f"{len(v)} keys", f"at most {node.max_items} keys")
        for k, x in v.items():
            if not isinstance(k, str) or (node.names is not None and k not in node.names):
                allowed = f" (allowed: {', '.join(node.names)})" if node.names else ""
                raise SpecError(_name(name, str(k)[:40]), x, f"{node.unknown_rule}{allowed}")
            _check(x, node.value, _name(name, k), scale)
    else:  # pragma: no cover - a declaration error
        raise TypeError(node)


def _mapping(v: Any, node: Map, path: str, scale: float | None) -> None:
    if not isinstance(v, dict):
        raise SpecError(path or "spec", v, "must be a mapping")
    for k in v:
        if k not in node.keys:
            raise SpecError(_name(path, str(k)[:40]), v[k],
                            f"unknown key (allowed: {', '.join(node.keys)})")
    for k, sub in node.keys.items():
        if k not in v:
            if getattr(sub, "required", False):
                extra = f" (one of {', '.join(sub.choices)})" if isinstance(sub, Str) and sub.choices \
                    else ""
                raise SpecError(_name(path, k), None, f"is required{extra}")
            continue
        if path == "" and k == "units" and isinstance(v[k], str) and v[k] in TO_METRE:
            scale = TO_METRE[v[k]]
        _check(v[k], sub, _name(path, k), scale)


def validate(data: Any) -> None:
    """Check a parsed spec against the schema of its kind (raises SpecError)."""
    if not isinstance(data, dict):
        raise SpecError("spec", None, f"top level must be a mapping (the file holds {kind_of(data)})")
    kind = data.get("kind")
    if "kind" not in data:
        raise SpecError("kind", None, "is required (one of planar, spatial)")
    if kind not in SCHEMAS:
        raise SpecError("kind", kind, "must be one of planar, spatial")
    if "peg" in data and not isinstance(data["peg"], dict):
        raise SpecError("peg", data["peg"], "must be a mapping")
    _mapping(data, SCHEMAS[kind], "", None)


# --------------------------------------------------------------------------- JSON Schema
def _js(node: Any) -> dict:
    if isinstance(node, Num):
        out: dict = {"type": "integer" if node.integer else "number", "description": node.doc}
        for a, b in (("ge", "minimum"), ("le", "maximum"), ("gt", "exclusiveMinimum"),
                     ("lt", "exclusiveMaximum")):
            if getattr(node, a) is not None:
                out[b] = getattr(node, a)
        if node.length:
            out["description"] += " (length, in the spec's units)"
        return out
    if isinstance(node, Str):
        out = {"type": "string", "description": node.doc}
        if node.choices:
            out["enum"] = list(node.choices)
        if node.pattern:
            out["pattern"] = node.pattern
        return out
    if isinstance(node, Vec):
        item = _js(node.item)
        return {"type": "array", "description": node.doc, "items": item,
                "minItems": node.n, "maxItems": node.n}
    if isinstance(node, Dict):
        out = {"type": "object", "description": node.doc, "maxProperties": node.max_items}
        if node.names:
            out["properties"] = {n: _js(node.value) for n in node.names}
            out["additionalProperties"] = False
        else:
            out["additionalProperties"] = _js(node.value)
        return out
    out = {"type": "object", "description": node.doc,
           "properties": {k: _js(v) for k, v in node.keys.items()},
           "additionalProperties": False}
    req = [k for k, v in node.keys.items() if getattr(v, "required", False)]
    if req:
        out["required"] = req
    if node.alt is not None:
        return {"description": node.doc, "oneOf": [out, _js(node.alt)]}
    return out


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of both spec kinds."""
    kinds = []
    for kind, node in SCHEMAS.items():
        s = _js(node)
        s["properties"]["kind"] = {"const": kind, "description": "spec kind"}
        s["title"] = f"{kind} spec"
        kinds.append(s)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "chamferless/spec.schema.json",
            "title": "chamferless part spec",
            "description": "Generated by 'python -m contacts.schema' from contacts/schema.py; "
                           f"every length must also lie in [{MIN_LENGTH_M:g}, {MAX_LENGTH_M:g}] m "
                           "once converted; cross-field rules are in docs/guide.md.",
            "oneOf": kinds}


def json_schema_text() -> str:
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


if __name__ == "__main__":  # pragma: no cover
    print(json_schema_text(), end="")
