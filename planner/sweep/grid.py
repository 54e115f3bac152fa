"""The points of a sweep: which spec fields vary, over which values, and the
spec of each point.

A variation is ``NAME=START:STOP:STEP`` (STOP included, as in ``study``) or
``NAME=V1,V2,...``.  ``NAME`` is a dotted path into the spec as written
(``mu``, ``force_distance``, ``peg.width``, ``hole.length``,
``simulation.force``, ...) whose value in the base spec is a number, or one of
the aliases: ``L`` (force_distance), ``eps`` (uncertainty) and ``clearance``
(hole size minus peg size, in the spec's length unit, on both axes for a
spatial spec: the hole is then written ``hole: {clearance: C}``).  Values are
in the units the spec is written in.

A grid is the Cartesian product of the variations, in the order given (the
last varies fastest).  A random sample (``sample=N``) draws N points with each
parameter uniform on ``[START, STOP]`` (or uniform over a list), from a
generator seeded by the sweep's seed only: the same command gives the same
points.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError

ALIASES = {"L": "force_distance", "eps": "uncertainty"}
MAX_POINTS = 100_000
MAX_VALUES = 10_000


@dataclass(frozen=True)
class Variation:
    name: str  # as the user wrote it (the table's column)
    path: str  # dotted spec path, or "clearance"
    values: tuple[float, ...]
    low: float
    high: float
    is_range: bool  # START:STOP:STEP (sampled uniformly) or a list (sampled from it)


def _finite(text: str, what: str, field: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(field, text, f"{what} must be a number") from None
    if not math.isfinite(v) or abs(v) > 1e12:
        raise InputError(field, text, f"{what} must be a finite number of magnitude <= 1e12")
    return v


def parse_variation(text: str) -> tuple[str, tuple[float, ...], float, float, bool]:
    """``NAME=START:STOP:STEP`` or ``NAME=V1,V2,...`` -> (name, values, low, high,
    is_range)."""
    field = "--vary"
    if "=" not in text:
        raise InputError(field, text[:80], "must be NAME=START:STOP:STEP or NAME=V1,V2,...")
    name, rng = text.split("=", 1)
    name = name.strip()
    if not name or not all(part.isidentifier() for part in name.split(".")):
        raise InputError(field, name[:80], "NAME must be a spec field such as mu or peg.width")
    if ":" in rng:
        parts = rng.split(":")
        if len(parts) != 3:
            raise InputError(field, rng[:80], "range must be three numbers START:STOP:STEP")
        start, stop, step = (_finite(p, "each of START, STOP, STEP", field) for p in parts)
        if step <= 0 or stop < start:
            raise InputError(field, rng[:80], "needs START <= STOP and STEP > 0")
        count = (stop - start) / step
        if count + 1 > MAX_VALUES:
            raise InputError(field, rng[:80], f"gives more than {MAX_VALUES} values")
        n = int(math.floor(count + 1e-9)) + 1
        values = tuple(float(f"{start + i * step:.12g}") for i in range(n))
        return name, values, start, stop, True
    items = rng.split(",")
    if any(not p.strip() for p in items):
        raise InputError(field, rng[:80], "list has an empty value: V1,V2,... with a number between "
                         "every two commas")
    if not items or len(items) > MAX_VALUES:
        raise InputError(field, rng[:80], f"list must have 1..{MAX_VALUES} values")
    values = tuple(_finite(p, "each value", field) for p in items)
    return name, values, min(values), max(values), False


def _get(data: dict, path: str):
    cur = data
    for part in path.split("."):
        if not isinstance(cur, dict) or part not in cur:
            return None
        cur = cur[part]
    return cur


def resolve(raw_spec: dict, texts: list[str]) -> list[Variation]:
    """Parse and check every ``--vary`` against the base spec."""
    if not texts:
        raise InputError("--vary", None, "at least one NAME=START:STOP:STEP is required")
    out: list[Variation] = []
    for text in texts:
        name, values, lo, hi, is_range = parse_variation(text)
        path = ALIASES.get(name, name)
        if any(v.name == name or v.path == path for v in out):
            raise InputError("--vary", name, "is varied twice")
        if path != "clearance":
            base = _get(raw_spec, path)
            if isinstance(base, bool) or not isinstance(base, int | float):
                raise InputError("--vary", name, "must name a numeric field of the spec "
                                 "(or clearance, L, eps)")
        out.append(Variation(name, path, values, lo, hi, is_range))
    return out


def base_value(raw_spec: dict, v: Variation) -> float | None:
    """The base spec's own value of a varied parameter (the map's marked point)."""
    if v.path != "clearance":
        return float(_get(raw_spec, v.path))
    hole, peg = raw_spec.get("hole", {}), raw_spec.get("peg", {})
    c = hole.get("clearance")
    if isinstance(c, int | float):
        return float(c)
    if isinstance(c, dict) and isinstance(c.get("width"), int | float):
        return float(c["width"])
    if isinstance(hole.get("width"), int | float) and isinstance(peg.get("width"), int | float):
        return float(f"{hole['width'] - peg['width']:.12g}")
    return None


def points(variations: list[Variation], sample: int | None = None,
           seed: int = 0) -> list[dict[str, float]]:
    """The sweep's points, each ``{name: value}``, in a fixed order."""
    if sample is None:
        total = math.prod(len(v.values) for v in variations)
        if total > MAX_POINTS:
            raise InputError("--vary", total, f"the grid has more than {MAX_POINTS} points")
        return [dict(zip((v.name for v in variations), combo, strict=True))
                for combo in itertools.product(*(v.values for v in variations))]
    if not 1 <= sample <= MAX_POINTS:
        raise InputError("--sample", sample, f"must be an integer in 1..{MAX_POINTS}")
    rng = np.random.default_rng([seed, 0x5EE9])
    out = []
    for _ in range(sample):
        p = {}
        for v in variations:
            if v.is_range:
                p[v.name] = float(f"{rng.uniform(v.low, v.high):.12g}")
            else:
                p[v.name] = float(v.values[int(rng.integers(len(v.values)))])
        out.append(p)
    return out


def point_spec(raw_spec: dict, variations: list[Variation], point: dict[str, float]) -> dict:
    """The base spec (as written) with this point's values put in."""
    spec = copy.deepcopy(raw_spec)
    for v in variations:
        value = point[v.name]
        if v.path == "clearance":
            hole = {k: x for k, x in spec.get("hole", {}).items() if k not in ("length", "width",
                                                                                 "clearance")}
            hole["clearance"] = value
            spec["hole"] = hole
            continue
        cur = spec
        parts = v.path.split(".")
        for part in parts[:-1]:
            cur = cur[part]
        old = cur[parts[-1]]
        cur[parts[-1]] = int(value) if isinstance(old, int) and float(value).is_integer() else value
    return spec


def point_seed(seed: int, index: int) -> int:
    """The simulation seed of point ``index``: from the sweep's seed and the point
    alone, so that no result depends on the number of workers or the order in
    which points finish."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] % (2**31 - 1))
